//! Fast PNG encoding: 8-bit RGB or RGBA rows (top or bottom row first) in, PNG bytes out.
//!
//! The rows are deflated in fixed-size chunks compressed independently (in parallel when the
//! caller's rayon pool has threads to spare) and joined into one zlib stream.
//!
//! What our pictures are decides the method. A render is mostly constant background with
//! smoothly shaded patches: each row is filtered `Up` when it equals the row above (all
//! zeros), else `Sub` (zeros across flat spans, small values across shading). Deflate then
//! needs only two things: runs of a repeated byte (matches at distance 1, as zlib's `Z_RLE`)
//! and a Huffman code fitted to the chunk's bytes (one dynamic block per chunk). Finding
//! matches at other distances is what makes general deflaters slow, and it gains little here.
//!
//! The chunking depends only on the image's row size, and each chunk's bytes only on its
//! rows, so the file is the same whatever the number of threads. Each chunk but the last ends
//! with an empty stored block (a "sync flush": byte-aligned, not final), so the compressed
//! chunks are simply concatenated; their Adler-32 checksums are combined arithmetically.

use rayon::prelude::*;
use std::cell::RefCell;
use std::io::{self, Write};

/// Which way a pixel buffer's rows run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowOrder {
    /// Row 0 of the buffer is the picture's top row (file order).
    TopFirst,
    /// Row 0 of the buffer is the picture's bottom row (a [`crate::Framebuffer`]'s order).
    BottomFirst,
}

/// An 8-bit picture to encode: `channels` (3: RGB, 4: RGBA) bytes per pixel, rows in `order`.
#[derive(Debug, Clone, Copy)]
pub struct PngRows<'a> {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// 3 (RGB) or 4 (RGBA).
    pub channels: usize,
    /// `width * height * channels` bytes.
    pub pixels: &'a [u8],
    /// Which way `pixels`' rows run.
    pub order: RowOrder,
}

impl PngRows<'_> {
    fn stride(&self) -> usize {
        self.width * self.channels
    }

    /// Row `y` of the picture counted from the top.
    #[inline]
    fn row(&self, y: usize) -> &[u8] {
        let stride = self.stride();
        let r = match self.order {
            RowOrder::TopFirst => y,
            RowOrder::BottomFirst => self.height - 1 - y,
        };
        &self.pixels[r * stride..(r + 1) * stride]
    }
}

/// Filtered bytes per chunk (whole rows, at least one): large enough that a chunk's Huffman
/// header (~100 bytes) and flush (5 bytes) cost nothing, small enough that the buffer stays in
/// the cache and a 1000x1000 picture makes a dozen chunks for the pool to share.
const CHUNK_BYTES: usize = 256 * 1024;

/// Shortest repeat written as a match: a shorter one is about as cheap as literals (the
/// repeated byte, usually 0, has the shortest code) and costs a match's bookkeeping.
const MIN_RUN: usize = 8;

/// Rows per chunk for rows of `stride` bytes (a function of the image's width only).
fn rows_per_chunk(stride: usize) -> usize {
    (CHUNK_BYTES / (stride + 1)).max(1)
}

/// Writes `rows` as a PNG (8-bit RGB or RGBA, no interlace) to `w`.
///
/// Errors: an empty picture, a size PNG cannot hold (each side at most 2³¹ − 1), a buffer of
/// the wrong length, or the writer's error.
pub fn encode_png_fast(rows: &PngRows, w: &mut dyn Write) -> io::Result<()> {
    let invalid = |m: String| io::Error::new(io::ErrorKind::InvalidInput, m);
    if !matches!(rows.channels, 3 | 4) {
        return Err(invalid(format!(
            "PNG: {} channels (expected 3 or 4)",
            rows.channels
        )));
    }
    let limit = i32::MAX as usize;
    if rows.width == 0 || rows.height == 0 || rows.width > limit || rows.height > limit {
        return Err(invalid(format!(
            "PNG: a {}x{} picture (each side must be 1 to 2^31-1)",
            rows.width, rows.height
        )));
    }
    let need = rows
        .width
        .checked_mul(rows.height)
        .and_then(|n| n.checked_mul(rows.channels));
    if need != Some(rows.pixels.len()) {
        return Err(invalid(format!(
            "PNG: a {}x{}x{} picture with {} bytes of pixels",
            rows.width,
            rows.height,
            rows.channels,
            rows.pixels.len()
        )));
    }
    let per_chunk = rows_per_chunk(rows.stride());
    let chunks = rows.height.div_ceil(per_chunk);
    let encode_chunk = |c: usize| {
        let first = c * per_chunk;
        let last = (first + per_chunk).min(rows.height);
        compress_chunk(rows, first, last, last == rows.height)
    };
    let compressed: Vec<Compressed> = if chunks > 1 && rayon::current_num_threads() > 1 {
        (0..chunks).into_par_iter().map(encode_chunk).collect()
    } else {
        (0..chunks).map(encode_chunk).collect()
    };

    w.write_all(b"\x89PNG\r\n\x1a\n")?;
    let mut ihdr = [0u8; 13];
    ihdr[0..4].copy_from_slice(&(rows.width as u32).to_be_bytes());
    ihdr[4..8].copy_from_slice(&(rows.height as u32).to_be_bytes());
    ihdr[8] = 8; // bit depth
    ihdr[9] = if rows.channels == 4 { 6 } else { 2 }; // colour type: RGBA or RGB
    write_chunk(w, b"IHDR", &[&ihdr])?;
    // The zlib stream: header (deflate, 32K window, fastest level; 0x7801 % 31 == 0), the
    // chunks' deflate data, the Adler-32 of everything uncompressed. One IDAT per chunk keeps
    // every IDAT far below PNG's 2³¹ − 1 bytes.
    let mut adler = 1u32;
    let n = compressed.len();
    for (i, c) in compressed.iter().enumerate() {
        adler = adler32_combine(adler, c.adler, c.raw_len);
        let head: &[u8] = if i == 0 { &[0x78, 0x01] } else { &[] };
        let tail = adler.to_be_bytes();
        let tail: &[u8] = if i + 1 == n { &tail } else { &[] };
        write_chunk(w, b"IDAT", &[head, &c.bytes, tail])?;
    }
    write_chunk(w, b"IEND", &[])
}

/// One PNG chunk: length, type, data (in parts), CRC-32 of type and data.
fn write_chunk(w: &mut dyn Write, kind: &[u8; 4], parts: &[&[u8]]) -> io::Result<()> {
    let len: usize = parts.iter().map(|p| p.len()).sum();
    let len = u32::try_from(len)
        .ok()
        .filter(|&l| l <= i32::MAX as u32)
        .ok_or_else(|| io::Error::other("PNG: a chunk larger than 2^31-1 bytes"))?;
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    for p in parts {
        crc.update(p);
    }
    w.write_all(&len.to_be_bytes())?;
    w.write_all(kind)?;
    for p in parts {
        w.write_all(p)?;
    }
    w.write_all(&crc.finalize().to_be_bytes())
}

/// zlib's `adler32_combine`: the Adler-32 of `A ++ B` from those of `A` and `B` (`len_b` bytes).
fn adler32_combine(adler_a: u32, adler_b: u32, len_b: usize) -> u32 {
    const BASE: u64 = 65521;
    let rem = len_b as u64 % BASE;
    let a1 = u64::from(adler_a & 0xffff);
    let b1 = u64::from(adler_a >> 16);
    let a2 = u64::from(adler_b & 0xffff);
    let b2 = u64::from(adler_b >> 16);
    let sum1 = (a1 + a2 + BASE - 1) % BASE;
    let sum2 = (rem * a1 + b1 + b2 + BASE - rem) % BASE;
    (sum1 | (sum2 << 16)) as u32
}

/// One chunk's deflate data and what the zlib trailer needs of it.
struct Compressed {
    bytes: Vec<u8>,
    adler: u32,
    raw_len: usize,
}

thread_local! {
    /// The filtered bytes of the chunk being compressed (reused: a fresh large buffer is a
    /// fresh mapping, page faults and all).
    static FILTERED: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// Filters rows `first..last` (counted from the top) and deflates them as one block, ending
/// in a sync flush unless `is_last` (then the block is final).
fn compress_chunk(rows: &PngRows, first: usize, last: usize, is_last: bool) -> Compressed {
    FILTERED.with(|buf| {
        let mut buf = buf.borrow_mut();
        filter_rows(rows, first, last, &mut buf);
        let bytes = deflate_block(&buf, is_last);
        Compressed {
            bytes,
            adler: simd_adler32::adler32(&buf.as_slice()),
            raw_len: buf.len(),
        }
    })
}

/// PNG filter types (the byte before each row).
const FILTER_SUB: u8 = 1;
const FILTER_UP: u8 = 2;

/// The filtered rows `first..last`: each row equal to the one above is `Up` (all zeros), any
/// other is `Sub` (each byte minus the one a pixel to its left).
fn filter_rows(rows: &PngRows, first: usize, last: usize, out: &mut Vec<u8>) {
    let stride = rows.stride();
    let bpp = rows.channels;
    // Every byte is written below: the buffer's old contents need no clearing.
    out.resize((last - first) * (stride + 1), 0);
    for (y, dst) in (first..last).zip(out.chunks_exact_mut(stride + 1)) {
        let row = rows.row(y);
        let (filter, dst) = dst.split_first_mut().expect("a row has its filter byte");
        if y > 0 && row == rows.row(y - 1) {
            *filter = FILTER_UP;
            dst.fill(0);
            continue;
        }
        *filter = FILTER_SUB;
        dst[..bpp].copy_from_slice(&row[..bpp]);
        for ((d, &cur), &left) in dst[bpp..].iter_mut().zip(&row[bpp..]).zip(row) {
            *d = cur.wrapping_sub(left);
        }
    }
}

/// A run of `len` bytes starting at `start`, each equal to the byte before it.
#[derive(Clone, Copy)]
struct Run {
    start: usize,
    len: usize,
}

/// Deflate's length symbols: for a match length 3..=258, its symbol (257..=285), its extra
/// bits' count and their value (RFC 1951, 3.2.5).
fn length_code(len: usize) -> (usize, u32, u32) {
    const BASE: [u16; 29] = [
        3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
        131, 163, 195, 227, 258,
    ];
    const EXTRA: [u8; 29] = [
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
    ];
    let i = BASE.partition_point(|&b| usize::from(b) <= len) - 1;
    (
        257 + i,
        u32::from(EXTRA[i]),
        (len - usize::from(BASE[i])) as u32,
    )
}

/// Splits a run's length into match lengths of 3..=258 (none shorter than 3).
fn match_pieces(mut len: usize, mut each: impl FnMut(usize)) {
    while len >= 3 {
        let mut take = len.min(258);
        let rest = len - take;
        if rest > 0 && rest < 3 {
            take -= 3 - rest;
        }
        each(take);
        len -= take;
    }
}

/// The runs of `data` (bytes equal to the byte before, at least [`MIN_RUN`] long).
fn find_runs(data: &[u8], runs: &mut Vec<Run>) {
    runs.clear();
    let n = data.len();
    let word = |i: usize| u64::from_le_bytes(data[i..i + 8].try_into().unwrap());
    let mut i = 1;
    while i + 8 <= n {
        let diff = word(i) ^ word(i - 1);
        if diff != 0 {
            // No run of 8 can start at or before the last byte that differs from its left.
            i += 8 - (diff.leading_zeros() as usize / 8);
            continue;
        }
        let start = i;
        i += 8;
        // The run repeats one byte: compare 32 at a time with it, then 8, then 1.
        let same = [data[start]; 32];
        while i + 32 <= n && data[i..i + 32] == same {
            i += 32;
        }
        while i + 8 <= n && word(i) == word(i - 1) {
            i += 8;
        }
        if i + 8 <= n {
            // The run ends at the first byte of this word that differs from its left.
            i += (word(i) ^ word(i - 1)).trailing_zeros() as usize / 8;
        } else {
            while i < n && data[i] == data[i - 1] {
                i += 1;
            }
        }
        runs.push(Run {
            start,
            len: i - start,
        });
    }
    debug_assert!(runs.iter().all(|r| r.len >= MIN_RUN));
}

/// Literal/length symbols (0..=285) and the end-of-block symbol.
const LITLEN_SYMBOLS: usize = 286;
const END_OF_BLOCK: usize = 256;

/// `data` as one dynamic-Huffman deflate block of literals and distance-1 matches, then an
/// empty stored block (a byte-aligned sync flush) unless `is_final`.
fn deflate_block(data: &[u8], is_final: bool) -> Vec<u8> {
    let mut runs = Vec::new();
    find_runs(data, &mut runs);

    // Symbol counts: literals between runs (four tables, so that a long stretch of one byte
    // value does not wait on one counter), then each run's match lengths.
    let mut hist = [[0u32; 256]; 4];
    let mut count_literals = |lits: &[u8]| {
        let mut quads = lits.chunks_exact(4);
        for q in &mut quads {
            hist[0][usize::from(q[0])] += 1;
            hist[1][usize::from(q[1])] += 1;
            hist[2][usize::from(q[2])] += 1;
            hist[3][usize::from(q[3])] += 1;
        }
        for &b in quads.remainder() {
            hist[0][usize::from(b)] += 1;
        }
    };
    let mut freq = [0u32; LITLEN_SYMBOLS];
    let mut pos = 0;
    for r in &runs {
        count_literals(&data[pos..r.start]);
        let mut covered = 0;
        match_pieces(r.len, |l| {
            freq[length_code(l).0] += 1;
            covered += l;
        });
        // A run's tail shorter than 3 is literal bytes.
        count_literals(&data[r.start + covered..r.start + r.len]);
        pos = r.start + r.len;
    }
    count_literals(&data[pos..]);
    for (b, f) in freq.iter_mut().take(256).enumerate() {
        *f = hist[0][b] + hist[1][b] + hist[2][b] + hist[3][b];
    }
    freq[END_OF_BLOCK] = 1;

    let mut lit_len = [0u8; LITLEN_SYMBOLS];
    huffman_lengths(&freq, MAX_LITLEN_BITS, &mut lit_len);
    let lit_codes = canonical_codes(&lit_len);
    // Two distance codes of one bit each (a complete code, which every inflater accepts):
    // code 0 is distance 1, the only one used; code 1 (distance 2) is never written.
    let dist_len = [1u8, 1];

    OUTPUT.with(|buf| {
        let mut buf = buf.borrow_mut();
        let mut out = BitWriter::new(&mut buf);
        out.put(u64::from(is_final), 1);
        out.put(2, 2); // dynamic Huffman codes
        write_code_lengths(&mut out, &lit_len, &dist_len);

        // Each byte value's code, and each match length's symbol, extra bits and distance
        // code (code 0: one bit of value 0), ready to be written in one go.
        let lit_table: [u32; 256] =
            std::array::from_fn(|b| lit_codes[b] | (u32::from(lit_len[b]) << 16));
        let mut match_table = [(0u64, 0u32); 259];
        for (l, entry) in match_table.iter_mut().enumerate().skip(3) {
            let (sym, extra_bits, extra) = length_code(l);
            let n = u32::from(lit_len[sym]);
            *entry = (u64::from(lit_codes[sym] | (extra << n)), n + extra_bits + 1);
        }
        let mut pos = 0;
        for r in &runs {
            out.put_literals(&data[pos..r.start], &lit_table);
            let mut covered = 0;
            match_pieces(r.len, |l| {
                let (code, n) = match_table[l];
                out.put(code, n);
                covered += l;
            });
            out.put_literals(&data[r.start + covered..r.start + r.len], &lit_table);
            pos = r.start + r.len;
        }
        out.put_literals(&data[pos..], &lit_table);
        out.put(
            u64::from(lit_codes[END_OF_BLOCK]),
            u32::from(lit_len[END_OF_BLOCK]),
        );
        let len = if is_final {
            out.finish()
        } else {
            // An empty stored block: its header bits, then to the byte boundary, LEN 0, NLEN.
            out.put(0, 3);
            let len = out.finish();
            if buf.len() < len + 4 {
                buf.resize(len + 4, 0);
            }
            buf[len..len + 4].copy_from_slice(&[0, 0, 0xff, 0xff]);
            len + 4
        };
        buf[..len].to_vec()
    })
}

thread_local! {
    /// The chunk's deflate data as it is written (reused like [`FILTERED`]).
    static OUTPUT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// Deflate's bit order: codes least significant bit first, Huffman codes bit-reversed. Each
/// write stores the whole 64-bit accumulator and advances by its complete bytes, so at most 7
/// bits wait and any write of up to 57 bits fits (four literals of at most 14 bits).
struct BitWriter<'a> {
    buf: &'a mut Vec<u8>,
    /// Bytes complete in `buf`.
    pos: usize,
    acc: u64,
    used: u32,
}

/// The longest literal/length code: four of them and 7 waiting bits fit in 64.
const MAX_LITLEN_BITS: u8 = 14;

impl<'a> BitWriter<'a> {
    /// Writes into `buf` from its start (its length is kept: old bytes are overwritten).
    fn new(buf: &'a mut Vec<u8>) -> BitWriter<'a> {
        BitWriter {
            buf,
            pos: 0,
            acc: 0,
            used: 0,
        }
    }

    /// Room for `bytes` more complete bytes plus the accumulator's 8.
    #[inline]
    fn reserve(&mut self, bytes: usize) {
        let need = self.pos + bytes + 16;
        if need > self.buf.len() {
            self.buf.resize(need.max(2 * self.buf.len()), 0);
        }
    }

    /// Appends the low `n` bits of `bits` (`n` <= 57, nothing above them set).
    #[inline]
    fn put(&mut self, bits: u64, n: u32) {
        self.reserve(8);
        self.put_unreserved(bits, n);
    }

    #[inline]
    fn put_unreserved(&mut self, bits: u64, n: u32) {
        self.acc |= bits << self.used;
        self.used += n;
        self.buf[self.pos..self.pos + 8].copy_from_slice(&self.acc.to_le_bytes());
        let whole = self.used / 8;
        self.pos += whole as usize;
        // `used` <= 63 after the add, so the shift is at most 56.
        self.acc >>= 8 * whole;
        self.used -= 8 * whole;
    }

    /// Appends the codes of `lits`, four at a time; `table` holds each byte's code in its low
    /// 16 bits and the code's length above.
    #[inline]
    fn put_literals(&mut self, lits: &[u8], table: &[u32; 256]) {
        // At most 14 bits a literal: 2 bytes each.
        self.reserve(2 * lits.len());
        let split = |e: u32| (u64::from(e & 0xffff), e >> 16);
        let mut quads = lits.chunks_exact(4);
        for q in &mut quads {
            let (c0, n0) = split(table[usize::from(q[0])]);
            let (c1, n1) = split(table[usize::from(q[1])]);
            let (c2, n2) = split(table[usize::from(q[2])]);
            let (c3, n3) = split(table[usize::from(q[3])]);
            let bits = c0 | (c1 << n0) | (c2 << (n0 + n1)) | (c3 << (n0 + n1 + n2));
            self.put_unreserved(bits, n0 + n1 + n2 + n3);
        }
        for &b in quads.remainder() {
            let (c, n) = split(table[usize::from(b)]);
            self.put_unreserved(c, n);
        }
    }

    /// Pads with zero bits to a byte boundary; returns the length written.
    fn finish(mut self) -> usize {
        if self.used > 0 {
            self.put(0, 8 - self.used);
        }
        self.pos
    }
}

/// Huffman code lengths for `freq` (0: unused symbol), none longer than `limit`. Too long a
/// code is cured by halving the counts (rounding up, so no used symbol drops out) and
/// merging again; at worst every count is 1 and the code is balanced. Halving keeps the
/// symbols' order by count, so they are sorted once.
fn huffman_lengths(freq: &[u32], limit: u8, lengths: &mut [u8]) {
    lengths.fill(0);
    let mut leaves: Vec<(u32, usize)> = freq
        .iter()
        .enumerate()
        .filter(|(_, &f)| f > 0)
        .map(|(s, &f)| (f, s))
        .collect();
    match leaves.len() {
        0 => return,
        1 => {
            lengths[leaves[0].1] = 1;
            return;
        }
        _ => {}
    }
    leaves.sort_unstable();
    let mut weights: Vec<u64> = leaves.iter().map(|&(f, _)| u64::from(f)).collect();
    let mut depth = Vec::new();
    while huffman_depths(&weights, &mut depth) > limit {
        for w in &mut weights {
            *w = w.div_ceil(2);
        }
    }
    for (&(_, sym), &d) in leaves.iter().zip(&depth) {
        lengths[sym] = d;
    }
}

/// The depth of each leaf of Huffman's tree over `weights` (sorted, at least two) into
/// `depth`; returns the deepest. Two queues: the sorted leaves and the merged nodes, which
/// are made in increasing weight order.
fn huffman_depths(weights: &[u64], depth: &mut Vec<u8>) -> u8 {
    let n = weights.len();
    // Nodes 0..n are the leaves, n..2n-1 the merged ones; parent[] points up.
    let mut weight = weights.to_vec();
    weight.reserve(n - 1);
    let mut parent = vec![0usize; 2 * n - 1];
    let (mut next_leaf, mut next_node) = (0, n);
    for made in n..2 * n - 1 {
        let mut pick = || {
            let take_leaf =
                next_leaf < n && (next_node >= made || weight[next_leaf] <= weight[next_node]);
            if take_leaf {
                next_leaf += 1;
                next_leaf - 1
            } else {
                next_node += 1;
                next_node - 1
            }
        };
        let (a, b) = (pick(), pick());
        weight.push(weight[a] + weight[b]);
        parent[a] = made;
        parent[b] = made;
    }
    depth.clear();
    depth.resize(2 * n - 1, 0);
    for node in (0..2 * n - 2).rev() {
        depth[node] = depth[parent[node]] + 1;
    }
    depth.truncate(n);
    depth.iter().copied().max().unwrap_or(0)
}

/// Canonical Huffman codes for `lengths` (RFC 1951, 3.2.2), bit-reversed for deflate's
/// least-significant-bit-first order.
fn canonical_codes(lengths: &[u8]) -> Vec<u32> {
    let mut count = [0u32; 16];
    for &l in lengths {
        count[usize::from(l)] += 1;
    }
    count[0] = 0;
    let mut next = [0u32; 16];
    let mut code = 0;
    for bits in 1..16 {
        code = (code + count[bits - 1]) << 1;
        next[bits] = code;
    }
    lengths
        .iter()
        .map(|&l| {
            if l == 0 {
                return 0;
            }
            let c = next[usize::from(l)];
            next[usize::from(l)] += 1;
            c.reverse_bits() >> (32 - u32::from(l))
        })
        .collect()
}

/// The dynamic block's header after BFINAL and BTYPE: HLIT, HDIST, HCLEN, the code-length
/// code and the literal/length and distance code lengths in it (RFC 1951, 3.2.7).
fn write_code_lengths(out: &mut BitWriter, lit_len: &[u8; LITLEN_SYMBOLS], dist_len: &[u8]) {
    let hlit = lit_len
        .iter()
        .rposition(|&l| l > 0)
        .map_or(257, |p| p + 1)
        .max(257);
    let seq: Vec<u8> = lit_len[..hlit].iter().chain(dist_len).copied().collect();
    // (symbol 0..=18, extra bits' count, their value)
    let mut items: Vec<(usize, u32, u32)> = Vec::new();
    let mut i = 0;
    while i < seq.len() {
        let l = seq[i];
        let run = seq[i..].iter().take_while(|&&x| x == l).count();
        let mut left = run;
        if l == 0 {
            while left >= 11 {
                let r = left.min(138);
                items.push((18, 7, (r - 11) as u32));
                left -= r;
            }
            if left >= 3 {
                items.push((17, 3, (left - 3) as u32));
                left = 0;
            }
        } else {
            items.push((usize::from(l), 0, 0));
            left -= 1;
            while left >= 3 {
                let r = left.min(6);
                items.push((16, 2, (r - 3) as u32));
                left -= r;
            }
        }
        items.extend(std::iter::repeat_n((usize::from(l), 0, 0), left));
        i += run;
    }
    let mut freq = [0u32; 19];
    for &(s, _, _) in &items {
        freq[s] += 1;
    }
    // The code-length code must be complete: with one symbol used, give it a partner.
    if freq.iter().filter(|&&f| f > 0).count() < 2 {
        let spare = if freq[0] == 0 { 0 } else { 1 };
        freq[spare] = 1;
    }
    let mut cl_len = [0u8; 19];
    huffman_lengths(&freq, 7, &mut cl_len);
    let cl_codes = canonical_codes(&cl_len);
    const ORDER: [usize; 19] = [
        16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
    ];
    let hclen = ORDER
        .iter()
        .rposition(|&s| cl_len[s] > 0)
        .map_or(4, |p| p + 1)
        .max(4);
    out.put((hlit - 257) as u64, 5);
    out.put((dist_len.len() - 1) as u64, 5);
    out.put((hclen - 4) as u64, 4);
    for &s in &ORDER[..hclen] {
        out.put(u64::from(cl_len[s]), 3);
    }
    for (s, n, v) in items {
        out.put(u64::from(cl_codes[s]), u32::from(cl_len[s]));
        out.put(u64::from(v), n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adler_combine_matches_the_whole() {
        let data: Vec<u8> = (0..200_000u32).map(|i| (i * 7 + i / 13) as u8).collect();
        for split in [0, 1, 65520, 65521, 100_000, 200_000] {
            let (a, b) = data.split_at(split);
            let whole = simd_adler32::adler32(&data.as_slice());
            let joined = adler32_combine(
                simd_adler32::adler32(&a),
                simd_adler32::adler32(&b),
                b.len(),
            );
            assert_eq!(joined, whole, "split at {split}");
        }
    }

    #[test]
    fn match_pieces_cover_the_run_with_lengths_3_to_258() {
        for len in 0..2000 {
            let mut total = 0;
            match_pieces(len, |l| {
                assert!((3..=258).contains(&l), "{len}: {l}");
                total += l;
            });
            assert_eq!(total, if len >= 3 { len } else { 0 }, "{len}");
        }
    }

    #[test]
    fn length_codes_follow_rfc_1951() {
        // RFC 1951 3.2.5's table, by hand: 10 -> 264 (no extra), 11 -> 265 + 0, 12 -> 265 + 1,
        // 18 -> 268 + 1, 227 -> 284 + 0, 257 -> 284 + 30, 258 -> 285.
        assert_eq!(length_code(3), (257, 0, 0));
        assert_eq!(length_code(10), (264, 0, 0));
        assert_eq!(length_code(11), (265, 1, 0));
        assert_eq!(length_code(12), (265, 1, 1));
        assert_eq!(length_code(18), (268, 1, 1));
        assert_eq!(length_code(227), (284, 5, 0));
        assert_eq!(length_code(257), (284, 5, 30));
        assert_eq!(length_code(258), (285, 0, 0));
    }

    #[test]
    fn huffman_lengths_are_complete_and_limited() {
        // Fibonacci counts make the deepest possible tree: 30 symbols would need 29 bits.
        let mut freq = vec![1u32, 1];
        while freq.len() < 30 {
            let n = freq.len();
            freq.push(freq[n - 1] + freq[n - 2]);
        }
        let mut lengths = vec![0u8; 30];
        huffman_lengths(&freq, 15, &mut lengths);
        assert!(lengths.iter().all(|&l| (1..=15).contains(&l)));
        let kraft: f64 = lengths.iter().map(|&l| 0.5f64.powi(i32::from(l))).sum();
        assert_eq!(kraft, 1.0);
    }
}
