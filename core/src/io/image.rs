//! Images in and out: a [`Framebuffer`] (row 0 at the bottom) to PNG / binary PNM (top row
//! first), and PNG / PNM (binary P6 and P5, ASCII P3 and P2) files back to RGB8 pixels.

pub use crate::io::atomic::Durability;
use crate::io::atomic::{write_atomic, write_atomic_as};
use crate::io::png_encode::encode_png_fast;
pub use crate::io::png_encode::{PngRows, RowOrder};
use crate::Framebuffer;
use std::io::Write;
use std::path::Path;

/// An RGB8 image in file order: row 0 is the **top** row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height * 3` bytes: R, G, B per pixel, rows top to bottom, each left to right.
    pub rgb: Vec<u8>,
}

impl RgbImage {
    /// The framebuffer's pixels with the rows flipped (its row 0 is the bottom).
    pub fn from_framebuffer(fb: &Framebuffer) -> RgbImage {
        RgbImage {
            width: fb.width,
            height: fb.height,
            rgb: flip_rows(&fb.rgb, fb.width, fb.height),
        }
    }

    /// The RGB bytes at column `col` (from the left) and row `row` (from the top). Panics when
    /// the pixel is outside the image.
    #[inline]
    pub fn get(&self, col: usize, row: usize) -> [u8; 3] {
        let i = 3 * (row * self.width + col);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

/// Rows of an RGB8 buffer in the opposite order.
pub fn flip_rows(rgb: &[u8], width: usize, height: usize) -> Vec<u8> {
    let stride = width * 3;
    let mut out = Vec::with_capacity(rgb.len());
    for row in (0..height).rev() {
        out.extend_from_slice(&rgb[row * stride..(row + 1) * stride]);
    }
    out
}

/// Errors reading or writing an image file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file could not be read, or written (and renamed into place).
    #[error("{file}")]
    Io {
        /// The path, as displayed.
        file: String,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A PNG that is malformed, or whose header claims more pixels than its data could hold.
    #[error("{file}: PNG: {message}")]
    Png {
        /// The path, as displayed.
        file: String,
        /// The decoder's complaint, or why the header's size is refused.
        message: String,
    },
    /// A PNM whose header or pixel data is malformed or truncated.
    #[error("{file}: PNM header: {message}")]
    Pnm {
        /// The path, as displayed.
        file: String,
        /// What is wrong: a header field, the maxval (only 255), or a pixel sample.
        message: String,
    },
    /// Neither PNG nor PNM: by extension when writing, by the first bytes when reading.
    #[error("{file}: unknown image format (expected .png or .pnm/.ppm)")]
    UnknownFormat {
        /// The path, as displayed.
        file: String,
    },
    /// The pixel buffer could not be allocated.
    #[error("{file}: a {width}x{height} image needs {bytes} bytes, which cannot be allocated")]
    TooLarge {
        /// The path, as displayed.
        file: String,
        /// Width in pixels, from the header.
        width: usize,
        /// Height in pixels, from the header.
        height: usize,
        /// The buffer size asked for.
        bytes: usize,
    },
}

/// The image file formats meshshot writes and reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG: 8-bit RGB (or RGBA for a transparent picture).
    Png,
    /// Binary PNM (`P6`) when written; P6, P5, P3 and P2 are read.
    Pnm,
}

impl ImageFormat {
    /// From the file's extension: `.png`, or `.pnm` / `.ppm`.
    pub fn from_path(path: &Path) -> Option<ImageFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(ImageFormat::Png),
            "pnm" | "ppm" => Some(ImageFormat::Pnm),
            _ => None,
        }
    }
}

/// PNG compression effort. `Fast` is the default everywhere: a 1000x1000 movie frame encodes in
/// ~1.7 ms on one thread against ~30 ms for `Default` (files ~1.4x as large), so encoding never
/// dominates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// meshshot's own encoder ([`crate::io::png_encode`]): rows filtered `Up` or `Sub`, runs and
    /// a Huffman code per chunk of rows, chunks deflated in parallel for big pictures.
    #[default]
    Fast,
    /// zlib level 6 with the Paeth filter: about half the size, ~15x slower.
    Default,
    /// The png crate's highest zlib level with the Paeth filter: the smallest files, the slowest.
    Best,
}

/// Encodes an image (top row first) as PNG bytes into `w`.
pub fn encode_png(
    img: &RgbImage,
    compression: PngCompression,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    encode_png_rows(
        &PngRows {
            width: img.width,
            height: img.height,
            channels: 3,
            pixels: &img.rgb,
            order: RowOrder::TopFirst,
        },
        compression,
        w,
    )
}

/// Encodes 8-bit RGB or RGBA rows, in either order, as PNG bytes: `Fast` with meshshot's own
/// encoder (chunked, parallel in the caller's rayon pool for big pictures; see
/// [`crate::io::png_encode`]), `Default` and `Best` with the png crate's zlib.
pub fn encode_png_rows(
    rows: &PngRows,
    compression: PngCompression,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let (level, filter) = match compression {
        PngCompression::Fast => return encode_png_fast(rows, w),
        PngCompression::Default => (png::Compression::Default, png::FilterType::Paeth),
        PngCompression::Best => (png::Compression::Best, png::FilterType::Paeth),
    };
    let top_first;
    let bytes = match rows.order {
        RowOrder::TopFirst => rows.pixels,
        RowOrder::BottomFirst => {
            top_first = flip_rows_of(rows.pixels, rows.width * rows.channels, rows.height);
            &top_first
        }
    };
    let mut enc = png::Encoder::new(w, rows.width as u32, rows.height as u32);
    enc.set_color(if rows.channels == 4 {
        png::ColorType::Rgba
    } else {
        png::ColorType::Rgb
    });
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(level);
    enc.set_filter(filter);
    enc.set_adaptive_filter(png::AdaptiveFilterType::NonAdaptive);
    let encoded = (|| {
        let mut writer = enc.write_header()?;
        writer.write_image_data(bytes)?;
        writer.finish()
    })();
    encoded.map_err(std::io::Error::other)
}

/// Rows of `stride` bytes in the opposite order.
fn flip_rows_of(bytes: &[u8], stride: usize, height: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len());
    if stride > 0 {
        for row in bytes.chunks_exact(stride).take(height).rev() {
            out.extend_from_slice(row);
        }
    }
    out
}

/// Encodes an image as binary PNM (P6, the 2023 course's `P6\n W H\n255\n` header).
pub fn encode_pnm(img: &RgbImage, w: &mut dyn Write) -> std::io::Result<()> {
    write!(w, "P6\n{} {}\n255\n", img.width, img.height)?;
    w.write_all(&img.rgb)
}

/// Writes a framebuffer to `path` atomically, PNG or PNM by extension (its rows are encoded
/// bottom row last, without a flipped copy).
pub fn write_framebuffer(
    fb: &Framebuffer,
    path: &Path,
    compression: PngCompression,
) -> Result<(), ImageError> {
    let rows = PngRows {
        width: fb.width,
        height: fb.height,
        channels: 3,
        pixels: &fb.rgb,
        order: RowOrder::BottomFirst,
    };
    write_rows(&rows, path, compression, Durability::Synced)
}

/// Writes 8-bit RGB or RGBA rows (in either order) to `path` atomically, PNG or PNM by
/// extension (PNM for RGB only), flushed to the disk or not as `durability` says.
pub fn write_rows(
    rows: &PngRows,
    path: &Path,
    compression: PngCompression,
    durability: Durability,
) -> Result<(), ImageError> {
    let file = path.display().to_string();
    let format = ImageFormat::from_path(path)
        .ok_or_else(|| ImageError::UnknownFormat { file: file.clone() })?;
    write_atomic_as(path, durability, |w| match format {
        ImageFormat::Png => encode_png_rows(rows, compression, w),
        ImageFormat::Pnm if rows.channels == 3 => {
            write!(w, "P6\n{} {}\n255\n", rows.width, rows.height)?;
            let stride = 3 * rows.width;
            match rows.order {
                RowOrder::TopFirst => w.write_all(rows.pixels),
                _ if stride == 0 => Ok(()),
                RowOrder::BottomFirst => rows
                    .pixels
                    .chunks_exact(stride)
                    .rev()
                    .try_for_each(|row| w.write_all(row)),
            }
        }
        ImageFormat::Pnm => Err(std::io::Error::other(
            "PNM has no alpha channel: write a .png for a transparent background",
        )),
    })
    .map_err(|source| ImageError::Io { file, source })
}

/// Writes an image to `path` atomically (temporary file in the same folder, then rename).
pub fn write_image(
    img: &RgbImage,
    path: &Path,
    compression: PngCompression,
) -> Result<(), ImageError> {
    let file = path.display().to_string();
    let format = ImageFormat::from_path(path)
        .ok_or_else(|| ImageError::UnknownFormat { file: file.clone() })?;
    write_atomic(path, |w| match format {
        ImageFormat::Png => encode_png(img, compression, w),
        ImageFormat::Pnm => encode_pnm(img, w),
    })
    .map_err(|source| ImageError::Io { file, source })
}

/// Reads a PNG or PNM file (by content, not extension) into RGB8, top row first.
/// Grey, palette, 16-bit and alpha PNGs are converted to RGB8 (alpha dropped).
pub fn read_image(path: &Path) -> Result<RgbImage, ImageError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| ImageError::Io {
        file: file.clone(),
        source,
    })?;
    decode_image(&bytes, &file)
}

/// Decodes PNG or PNM bytes (P6 and P5 binary, P3 and P2 ASCII; grey becomes RGB); `file`
/// names the source in errors.
pub fn decode_image(bytes: &[u8], file: &str) -> Result<RgbImage, ImageError> {
    if bytes.starts_with(b"\x89PNG") {
        decode_png(bytes, file)
    } else if bytes.len() >= 2 && bytes[0] == b'P' && matches!(bytes[1], b'2' | b'3' | b'5' | b'6')
    {
        decode_pnm(bytes, file)
    } else {
        Err(ImageError::UnknownFormat { file: file.into() })
    }
}

/// deflate's largest expansion: one compressed byte decodes to at most 1032 bytes (RFC 1951's
/// longest match, 258 bytes, costs at least two bits), so a PNG whose header claims more pixels
/// than its file could hold is refused before anything is allocated.
const DEFLATE_MAX_RATIO: usize = 1032;

/// An empty buffer of `bytes` capacity, or the error that names the image.
fn try_buffer(
    bytes: usize,
    file: &str,
    width: usize,
    height: usize,
) -> Result<Vec<u8>, ImageError> {
    let mut v = Vec::new();
    v.try_reserve_exact(bytes)
        .map_err(|_| ImageError::TooLarge {
            file: file.into(),
            width,
            height,
            bytes,
        })?;
    Ok(v)
}

fn decode_png(bytes: &[u8], file: &str) -> Result<RgbImage, ImageError> {
    let err = |e: png::DecodingError| ImageError::Png {
        file: file.into(),
        message: e.to_string(),
    };
    let mut dec = png::Decoder::new(bytes);
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(err)?;
    let (hw, hh) = (reader.info().width as usize, reader.info().height as usize);
    let size = reader.output_buffer_size();
    if size / DEFLATE_MAX_RATIO > bytes.len() {
        return Err(ImageError::Png {
            file: file.into(),
            message: format!(
                "the header claims {hw}x{hh} pixels ({size} bytes), more than its {} bytes of data can hold",
                bytes.len()
            ),
        });
    }
    let mut buf = try_buffer(size, file, hw, hh)?;
    buf.resize(size, 0);
    let info = reader.next_frame(&mut buf).map_err(err)?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => {
            return Err(ImageError::Png {
                file: file.into(),
                message: "palette not expanded".into(),
            })
        }
    };
    let mut rgb = try_buffer(w * h * 3, file, w, h)?;
    for px in buf[..info.buffer_size()].chunks_exact(channels) {
        match channels {
            1 | 2 => rgb.extend_from_slice(&[px[0], px[0], px[0]]),
            _ => rgb.extend_from_slice(&px[..3]),
        }
    }
    Ok(RgbImage {
        width: w,
        height: h,
        rgb,
    })
}

fn decode_pnm(bytes: &[u8], file: &str) -> Result<RgbImage, ImageError> {
    let bad = |m: &str| ImageError::Pnm {
        file: file.into(),
        message: m.into(),
    };
    let kind = bytes[1];
    // Header: "Pn", width, height, maxval, separated by whitespace (and # comments), then (in
    // binary files) one whitespace byte before the pixels.
    let mut pos = 2;
    let mut fields = [0usize; 3];
    for field in &mut fields {
        *field = pnm_number(bytes, &mut pos).map_err(|m| bad(&m))?;
    }
    let [w, h, maxval] = fields;
    if maxval != 255 {
        return Err(bad(&format!("maxval {maxval} is not supported (only 255)")));
    }
    let grey = matches!(kind, b'2' | b'5');
    let samples = w
        .checked_mul(h)
        .and_then(|n| n.checked_mul(if grey { 1 } else { 3 }))
        .ok_or_else(|| bad("size overflows"))?;
    let remaining = bytes.len().saturating_sub(pos + 1);
    let ascii = matches!(kind, b'2' | b'3');
    // A binary sample is one byte, an ASCII one at least two (a digit and a separator, the last
    // one's separator aside): check against the bytes left before allocating anything.
    let need = if ascii {
        samples.saturating_mul(2).saturating_sub(1)
    } else {
        samples
    };
    if remaining < need {
        return Err(bad(&format!(
            "{w}x{h} needs {need} bytes of pixels, the file has {remaining}"
        )));
    }
    let mut rgb = try_buffer(w * h * 3, file, w, h)?;
    if ascii {
        for i in 0..samples {
            let v = pnm_number(bytes, &mut pos)
                .map_err(|m| bad(&format!("pixel data, sample {i}: {m}")))?;
            let v = u8::try_from(v)
                .map_err(|_| bad(&format!("sample {i} is {v}, above maxval 255")))?;
            if grey {
                rgb.extend_from_slice(&[v, v, v]);
            } else {
                rgb.push(v);
            }
        }
    } else {
        pos += 1; // the single whitespace byte after maxval
        let data = bytes
            .get(pos..pos.saturating_add(samples))
            .ok_or_else(|| bad("the header must end with one whitespace byte before the pixels"))?;
        if grey {
            for &v in data {
                rgb.extend_from_slice(&[v, v, v]);
            }
        } else {
            rgb.extend_from_slice(data);
        }
    }
    Ok(RgbImage {
        width: w,
        height: h,
        rgb,
    })
}

/// The next decimal number of a PNM header or ASCII body, skipping whitespace and `#` comments.
fn pnm_number(bytes: &[u8], pos: &mut usize) -> Result<usize, String> {
    loop {
        match bytes.get(*pos) {
            Some(b'#') => {
                while *pos < bytes.len() && bytes[*pos] != b'\n' {
                    *pos += 1;
                }
            }
            Some(c) if c.is_ascii_whitespace() => *pos += 1,
            Some(_) => break,
            None => return Err(format!("truncated at byte {}", *pos)),
        }
    }
    let start = *pos;
    while *pos < bytes.len() && bytes[*pos].is_ascii_digit() {
        *pos += 1;
    }
    if start == *pos || *pos - start > 9 {
        return Err(format!("expected a number at byte {start}"));
    }
    std::str::from_utf8(&bytes[start..*pos])
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("bad number at byte {start}"))
}

/// Whether the file at `path` is a whole PNG or binary PNM as this module writes them: a PNG
/// that starts with the signature and ends with its `IEND` chunk, a P6 PNM whose length is its
/// header's. Cheap (two short reads); for `--resume`, which must not keep a frame that a power
/// loss cut short or left empty ([`Durability::Unsynced`]). Not a full check of the contents.
pub fn is_whole_image_file(path: &Path) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    const IEND: &[u8] = b"\0\0\0\0IEND\xaeB`\x82";
    let Ok(mut f) = std::fs::File::open(path) else {
        return false;
    };
    let Ok(len) = f.metadata().map(|m| m.len()) else {
        return false;
    };
    let mut head = [0u8; 64];
    let n = match f.read(&mut head) {
        Ok(n) => n,
        Err(_) => return false,
    };
    let head = &head[..n];
    if head.starts_with(PNG_SIGNATURE) {
        let mut tail = [0u8; 12];
        return len >= 8 + 25 + 12
            && f.seek(SeekFrom::End(-12)).is_ok()
            && f.read_exact(&mut tail).is_ok()
            && tail == IEND;
    }
    pnm_whole(head, len)
}

/// `head` (a file's first bytes) is a P6 header `P6 W H 255` followed by one whitespace byte,
/// and `len` is that header's length plus `3 W H`.
fn pnm_whole(head: &[u8], len: u64) -> bool {
    let mut fields = Vec::with_capacity(4);
    let mut i = 0;
    while fields.len() < 4 && i < head.len() {
        while i < head.len() && head[i].is_ascii_whitespace() {
            i += 1;
        }
        let start = i;
        while i < head.len() && !head[i].is_ascii_whitespace() {
            i += 1;
        }
        if start == i || i == head.len() {
            return false;
        }
        fields.push(&head[start..i]);
    }
    if fields.len() != 4 || fields[0] != b"P6" || fields[3] != b"255" {
        return false;
    }
    let num = |b: &[u8]| std::str::from_utf8(b).ok()?.parse::<u64>().ok();
    let (Some(w), Some(h)) = (num(fields[1]), num(fields[2])) else {
        return false;
    };
    let header = i as u64 + 1;
    w.checked_mul(h)
        .and_then(|p| p.checked_mul(3))
        .and_then(|p| p.checked_add(header))
        == Some(len)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_binary_pnm_that_ends_at_its_maxval_is_an_error_not_a_panic() {
        // Found by the fuzzer: a comment, a 2x0 image, and no byte after "255".
        let e = decode_image(b"P5#0R3\n2 0\n255", "f")
            .unwrap_err()
            .to_string();
        assert!(e.contains("one whitespace byte"), "{e}");
        assert!(decode_image(b"P5 2 0 255\n", "f").is_ok());
    }

    use super::*;

    fn sample() -> RgbImage {
        RgbImage {
            width: 3,
            height: 2,
            rgb: (0..18).map(|i| (i * 13) as u8).collect(),
        }
    }

    #[test]
    fn png_and_pnm_round_trip() {
        let img = sample();
        for c in [
            PngCompression::Fast,
            PngCompression::Default,
            PngCompression::Best,
        ] {
            let mut bytes = Vec::new();
            encode_png(&img, c, &mut bytes).unwrap();
            assert_eq!(decode_image(&bytes, "t").unwrap(), img);
        }
        let mut bytes = Vec::new();
        encode_pnm(&img, &mut bytes).unwrap();
        assert!(bytes.starts_with(b"P6\n3 2\n255\n"));
        assert_eq!(decode_image(&bytes, "t").unwrap(), img);
    }

    #[test]
    fn whole_image_files_are_told_from_cut_short_ones() {
        let dir = std::env::temp_dir().join(format!("meshshot-whole-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let check = |name: &str, bytes: &[u8]| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            is_whole_image_file(&p)
        };
        let img = sample();
        for c in [PngCompression::Fast, PngCompression::Default] {
            let mut png = Vec::new();
            encode_png(&img, c, &mut png).unwrap();
            assert!(check("a.png", &png));
            assert!(!check("a.png", &png[..png.len() - 1]));
            assert!(!check("a.png", &png[..8]));
        }
        let mut pnm = Vec::new();
        encode_pnm(&img, &mut pnm).unwrap();
        // 11 header bytes ("P6\n3 2\n255\n") + 18 pixel bytes.
        assert_eq!(pnm.len(), 29);
        assert!(check("a.pnm", &pnm));
        assert!(!check("a.pnm", &pnm[..28]));
        let mut longer = pnm.clone();
        longer.push(0);
        assert!(!check("a.pnm", &longer));
        assert!(check("b.pnm", b"P6 1 1 255\n\x01\x02\x03"));
        assert!(!check("b.pnm", b"P6 1 1 255"));
        assert!(!check("b.pnm", b"P5 1 1 255\n\x01"));
        assert!(!check("e.png", b""));
        assert!(!check("t.png", b"marker"));
        assert!(!is_whole_image_file(&dir.join("missing.png")));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn framebuffer_row_zero_is_the_bottom() {
        let mut fb = Framebuffer::new(2, 2);
        fb.set(0, 0, [255, 0, 0]);
        let img = RgbImage::from_framebuffer(&fb);
        assert_eq!(img.get(0, 1), [255, 0, 0]);
        assert_eq!(img.get(0, 0), [0, 0, 0]);
    }

    #[test]
    fn ascii_and_grey_pnm_read_as_rgb() {
        // Worked by hand: row-major samples, comments skipped, any whitespace between numbers.
        let p3 = b"P3\n# comment\n2 2\n255\n255 0 0  0 255 0\n0 0 255  7 8 9\n";
        let img = decode_image(p3, "t").unwrap();
        assert_eq!((img.width, img.height), (2, 2));
        assert_eq!(img.rgb, [255, 0, 0, 0, 255, 0, 0, 0, 255, 7, 8, 9]);
        let p2 = b"P2 2 1 255 3 200";
        assert_eq!(decode_image(p2, "t").unwrap().rgb, [3, 3, 3, 200, 200, 200]);
        let p5 = b"P5\n2 1\n255\n\x03\xc8";
        assert_eq!(decode_image(p5, "t").unwrap().rgb, [3, 3, 3, 200, 200, 200]);
        assert!(
            decode_image(b"P3 1 1 255 1 2", "t").is_err(),
            "a missing sample"
        );
        assert!(
            decode_image(b"P3 1 1 255 1 2 300", "t").is_err(),
            "above maxval"
        );
        assert!(
            decode_image(b"P3 100000 100000 255 1 2 3", "t").is_err(),
            "header lies"
        );
    }

    #[test]
    fn a_png_header_claiming_more_than_its_data_holds_is_refused_unallocated() {
        let mut png = Vec::new();
        encode_png(&sample(), PngCompression::Fast, &mut png).unwrap();
        // IHDR's width and height (bytes 16..24) set to 60000x60000; fix the CRC.
        png[16..20].copy_from_slice(&60000u32.to_be_bytes());
        png[20..24].copy_from_slice(&60000u32.to_be_bytes());
        let crc = crc32fast::hash(&png[12..29]);
        png[29..33].copy_from_slice(&crc.to_be_bytes());
        let e = decode_image(&png, "t").unwrap_err().to_string();
        assert!(e.contains("60000x60000") && e.contains("more than"), "{e}");
    }

    #[test]
    fn truncated_pnm_is_an_error() {
        assert!(decode_image(b"P6\n1000 1000\n255\n\x00\x00", "t").is_err());
        assert!(decode_image(b"P6\n99999999999 1\n255\n", "t").is_err());
        assert!(decode_image(b"P6\n", "t").is_err());
    }
}

crate::named::named_enum!(PngCompression, "PNG compression", {
    Fast => "fast",
    Default => "default",
    Best => "best",
});

/// Writes a finished picture to `path` atomically: PNG (RGB or RGBA), or PNM for an RGB one.
pub fn write_picture(
    pic: &crate::postprocess::Picture,
    path: &Path,
    compression: PngCompression,
) -> Result<(), ImageError> {
    write_rows(&pic.rows(), path, compression, Durability::Synced)
}
