//! Pictures in, the fast PNG encoder's files out, decoded by the png crate and Python.
//!
//! The decoders are the png crate's and Python's (PIL, and zlib with the chunks parsed and
//! unfiltered by hand, CRCs checked); the pictures random, constant, skewed and odd-sized, RGB
//! and RGBA, rows either way up. The bytes written on one thread are checked against several.

use meshshot_core::io::image::{encode_png_rows, PngCompression, PngRows, RowOrder};
use std::path::PathBuf;

/// xorshift64*: reproducible pictures without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn byte(&mut self) -> u8 {
        (self.next() >> 56) as u8
    }
}

/// A named test picture, rows top first.
struct Case {
    name: String,
    width: usize,
    height: usize,
    channels: usize,
    pixels: Vec<u8>,
}

fn cases() -> Vec<Case> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut out = Vec::new();
    let mut add = |name: &str,
                   width: usize,
                   height: usize,
                   channels: usize,
                   f: &mut dyn FnMut(usize, usize, usize) -> u8| {
        let mut pixels = Vec::with_capacity(width * height * channels);
        for y in 0..height {
            for x in 0..width {
                for c in 0..channels {
                    pixels.push(f(x, y, c));
                }
            }
        }
        out.push(Case {
            name: name.to_string(),
            width,
            height,
            channels,
            pixels,
        });
    };
    for channels in [3, 4] {
        add(
            &format!("one_pixel_{channels}"),
            1,
            1,
            channels,
            &mut |_, _, c| 40 + c as u8,
        );
        add(
            &format!("random_{channels}"),
            37,
            23,
            channels,
            &mut |_, _, _| rng.byte(),
        );
        add(
            &format!("constant_{channels}"),
            64,
            48,
            channels,
            &mut |_, _, c| 200 - c as u8,
        );
        add(
            &format!("zero_{channels}"),
            301,
            7,
            channels,
            &mut |_, _, _| 0,
        );
        // Several chunks (256 KiB of rows each), the last one short; an odd width.
        add(
            &format!("multi_chunk_{channels}"),
            997,
            301,
            channels,
            &mut |x, y, c| {
                if (x / 50 + y / 40) % 3 == 0 {
                    (x * 3 + y * 5 + c * 70) as u8 // a gradient: small Sub residues
                } else {
                    17 * c as u8 // background
                }
            },
        );
        // Rows wider than a chunk: one row per chunk.
        add(
            &format!("wide_{channels}"),
            70_001,
            3,
            channels,
            &mut |x, y, c| ((x >> 8) as u8).wrapping_mul(3) ^ (y as u8) ^ (c as u8),
        );
        // A background with noisy blobs: runs of every length, stopping anywhere in a word.
        add(
            &format!("runs_{channels}"),
            211,
            97,
            channels,
            &mut |x, y, _| {
                if (x * x + y * 7) % 23 < 3 {
                    0
                } else {
                    u8::from((x + y) % 29 == 0)
                }
            },
        );
    }
    // One column: Sub leaves the samples as they are, so these are the bytes deflated. Byte k
    // appears with probability about 2^-k: a Huffman code that needs more than 15 bits.
    add("skewed_codes", 1, 60_000, 3, &mut |_, _, _| {
        let r = rng.next();
        (r.trailing_zeros().min(40) * 6) as u8
    });
    // Rows equal to the row above (filter Up) between different ones.
    add("repeated_rows", 50, 200, 3, &mut |x, y, c| {
        ((y / 10) * 31 + x * (c + 1)) as u8
    });
    out
}

fn encode(case: &Case, order: RowOrder) -> Vec<u8> {
    let stride = case.width * case.channels;
    let flipped: Vec<u8>;
    let pixels = match order {
        RowOrder::TopFirst => &case.pixels,
        RowOrder::BottomFirst => {
            flipped = case
                .pixels
                .chunks_exact(stride)
                .rev()
                .flatten()
                .copied()
                .collect();
            &flipped
        }
    };
    let rows = PngRows {
        width: case.width,
        height: case.height,
        channels: case.channels,
        pixels,
        order,
    };
    let mut out = Vec::new();
    encode_png_rows(&rows, PngCompression::Fast, &mut out).unwrap();
    out
}

/// The png crate's decoder: the pixels exactly as stored (no transformations).
fn decode_with_png_crate(bytes: &[u8]) -> (usize, usize, usize, Vec<u8>) {
    let mut dec = png::Decoder::new(bytes);
    dec.set_transformations(png::Transformations::IDENTITY);
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("colour type {other:?}"),
    };
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, channels, buf)
}

#[test]
fn the_png_crate_decodes_the_pixels_either_way_up() {
    for case in cases() {
        for order in [RowOrder::TopFirst, RowOrder::BottomFirst] {
            let png = encode(&case, order);
            let (w, h, c, px) = decode_with_png_crate(&png);
            assert_eq!(
                (w, h, c),
                (case.width, case.height, case.channels),
                "{}",
                case.name
            );
            assert!(
                px == case.pixels,
                "{} ({order:?}): pixels differ",
                case.name
            );
        }
    }
}

#[test]
fn the_bytes_do_not_depend_on_the_thread_count() {
    // 1500x700 RGB makes 13 chunks; with 1 thread they are deflated in turn, with 4 in parallel.
    let mut rng = Rng(7);
    let case = Case {
        name: "threads".into(),
        width: 1500,
        height: 700,
        channels: 3,
        pixels: (0..1500 * 700 * 3)
            .map(|i| {
                if (i / 4500) % 5 == 0 {
                    rng.byte()
                } else {
                    (i / 3000) as u8
                }
            })
            .collect(),
    };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| encode(&case, RowOrder::TopFirst))
    };
    let one = on(1);
    assert_eq!(decode_with_png_crate(&one).3, case.pixels);
    for threads in [2, 4] {
        assert!(on(threads) == one, "{threads} threads wrote other bytes");
    }
    // Either row order gives the same file.
    assert!(encode(&case, RowOrder::BottomFirst) == one);
}

#[test]
fn bad_sizes_are_errors_not_panics() {
    let px = [0u8; 12];
    for (w, h, c, len) in [
        (0, 1, 3, 0),
        (1, 0, 3, 0),
        (2, 2, 3, 11),
        (2, 2, 2, 8),
        (1, 1, 3, 12),
    ] {
        let rows = PngRows {
            width: w,
            height: h,
            channels: c,
            pixels: &px[..len],
            order: RowOrder::TopFirst,
        };
        let e = encode_png_rows(&rows, PngCompression::Fast, &mut Vec::new()).unwrap_err();
        assert_eq!(
            e.kind(),
            std::io::ErrorKind::InvalidInput,
            "{w}x{h}x{c} {len}: {e}"
        );
    }
}

/// Checks every case file with PIL (when installed) and with a decoder written here in
/// Python: chunks parsed, each CRC checked, IDATs joined, inflated by zlib (which checks the
/// Adler-32), rows unfiltered by the PNG specification's rules.
const PY_CHECK: &str = r#"
import sys, struct, zlib, json
try:
    from PIL import Image
except ImportError:
    Image = None
def unfilter(raw, w, h, bpp):
    stride = w * bpp
    out = bytearray()
    prev = bytearray(stride)
    pos = 0
    for y in range(h):
        ft = raw[pos]; line = bytearray(raw[pos + 1:pos + 1 + stride]); pos += 1 + stride
        assert len(line) == stride, "short row"
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ft == 0: p = 0
            elif ft == 1: p = a
            elif ft == 2: p = b
            elif ft == 3: p = (a + b) // 2
            elif ft == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            else: raise ValueError("filter type %d" % ft)
            line[i] = (line[i] + p) & 255
        out += line; prev = line
    assert pos == len(raw), "trailing data"
    return bytes(out)
def by_hand(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, ihdr, kinds = 8, b"", None, []
    while pos < len(data):
        n, = struct.unpack(">I", data[pos:pos + 4]); kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]; crc, = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + body) == crc, "CRC of %r" % kind
        kinds.append(kind); pos += 12 + n
        if kind == b"IHDR": ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT": idat += body
    assert kinds[0] == b"IHDR" and kinds[-1] == b"IEND" and pos == len(data)
    w, h, depth, ctype, comp, filt, inter = ihdr
    assert (depth, comp, filt, inter) == (8, 0, 0, 0) and ctype in (2, 6)
    d = zlib.decompressobj()
    raw = d.decompress(idat)
    assert d.eof and not d.unused_data, "zlib stream must end exactly"
    bpp = 3 if ctype == 2 else 4
    return w, h, bpp, unfilter(raw, w, h, bpp)
cases = json.load(open(sys.argv[1]))
for c in cases:
    data = open(c["png"], "rb").read(); want = open(c["raw"], "rb").read()
    w, h, bpp, px = by_hand(data)
    assert (w, h, bpp) == (c["width"], c["height"], c["channels"]), c["png"]
    assert px == want, "by hand: " + c["png"]
    if Image is not None:
        im = Image.open(c["png"]); im.load()
        assert im.mode == ("RGB" if bpp == 3 else "RGBA"), c["png"]
        assert im.tobytes() == want, "PIL: " + c["png"]
print("checked %d files%s" % (len(cases), " with PIL too" if Image else ""))
"#;

#[test]
fn python_decodes_the_pixels() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        eprintln!("skipped: MESHSHOT_PYTHON not set (needed to decode the PNGs with PIL and zlib)");
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("png_encode");
    std::fs::create_dir_all(&dir).unwrap();
    let mut list = Vec::new();
    for case in cases() {
        // The by-hand unfiltering is slow in Python: the large cases are checked one way up.
        let orders: &[RowOrder] = if case.pixels.len() > 100_000 {
            &[RowOrder::TopFirst]
        } else {
            &[RowOrder::TopFirst, RowOrder::BottomFirst]
        };
        for &order in orders {
            let png = dir.join(format!("{}_{order:?}.png", case.name));
            let raw = dir.join(format!("{}.raw", case.name));
            std::fs::write(&png, encode(&case, order)).unwrap();
            std::fs::write(&raw, &case.pixels).unwrap();
            list.push(format!(
                r#"{{"png": {:?}, "raw": {:?}, "width": {}, "height": {}, "channels": {}}}"#,
                png.display().to_string(),
                raw.display().to_string(),
                case.width,
                case.height,
                case.channels
            ));
        }
    }
    let json = dir.join("cases.json");
    std::fs::write(&json, format!("[{}]", list.join(", "))).unwrap();
    let script = dir.join("check.py");
    std::fs::write(&script, PY_CHECK).unwrap();
    let out = std::process::Command::new(python)
        .arg(&script)
        .arg(&json)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{}", String::from_utf8_lossy(&out.stdout).trim());
}
