//! DataArray payloads: the bytes of one array as the file stores them (ASCII numbers, base64
//! inline, raw or base64 appended; with their byte-count or compression header; zlib, LZ4 or
//! LZMA blocks; either byte order) in, the array's values out (`Float32` as `f32`, every other
//! type as `f64`, or `i64` for cell arrays).
//!
//! Every count read from the file (header words, block sizes, compressed sizes) is checked
//! against the bytes that remain before anything is allocated, and decompression writes into a
//! buffer of exactly the declared size, so a hostile file cannot make the reader allocate more
//! than about 1032 times its own size (zlib's largest possible ratio) plus 1 MiB.

use crate::mesh::ScalarType;
use crate::storage::{try_vec, Values};
use std::borrow::Cow;
use std::collections::TryReserveError;
use std::ops::Range;

/// A decoding error: what went wrong and the file byte offset where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeError {
    /// Byte offset in the file (for base64: of the character) where the problem was found.
    pub offset: usize,
    /// What is wrong, for a reader error's message.
    pub message: String,
}

fn fail<T>(offset: usize, message: impl Into<String>) -> Result<T, DecodeError> {
    Err(DecodeError {
        offset,
        message: message.into(),
    })
}

/// The block compressors VTK writes (`compressor=` of `<VTKFile>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compressor {
    /// `vtkZLibDataCompressor`: each block a zlib stream.
    ZLib,
    /// `vtkLZ4DataCompressor`: each block raw LZ4 (no frame header).
    Lz4,
    /// `vtkLZMADataCompressor`: each block an `.xz` stream.
    Lzma,
}

impl Compressor {
    /// From VTK's class name.
    pub fn from_name(name: &str) -> Option<Compressor> {
        match name {
            "vtkZLibDataCompressor" => Some(Compressor::ZLib),
            "vtkLZ4DataCompressor" => Some(Compressor::Lz4),
            "vtkLZMADataCompressor" => Some(Compressor::Lzma),
            _ => None,
        }
    }

    /// A short name for `DataSet::format`.
    pub fn short_name(self) -> &'static str {
        match self {
            Compressor::ZLib => "zlib",
            Compressor::Lz4 => "lz4",
            Compressor::Lzma => "lzma",
        }
    }
}

/// How binary data of a file is laid out (from the `<VTKFile>` attributes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Encoding {
    /// `header_type="UInt64"` (else UInt32).
    pub header_u64: bool,
    /// `byte_order="BigEndian"` (else LittleEndian): the order of header words and values.
    pub big_endian: bool,
    /// The `compressor=` attribute; `None`: the binary data is not compressed.
    pub compressor: Option<Compressor>,
}

impl Encoding {
    fn header_size(&self) -> usize {
        if self.header_u64 {
            8
        } else {
            4
        }
    }

    fn word(&self, b: &[u8]) -> u64 {
        match (self.header_u64, self.big_endian) {
            (true, false) => u64::from_le_bytes(b[..8].try_into().unwrap_or([0; 8])),
            (true, true) => u64::from_be_bytes(b[..8].try_into().unwrap_or([0; 8])),
            (false, false) => u32::from_le_bytes(b[..4].try_into().unwrap_or([0; 4])) as u64,
            (false, true) => u32::from_be_bytes(b[..4].try_into().unwrap_or([0; 4])) as u64,
        }
    }
}

/// The type of a DataArray from its `type=` name (`None`: a type the reader skips, such as
/// `String` or `Bit`). `vtkIdType` is `Int64` in files with 64-bit headers, else `Int32`.
pub fn scalar_type(name: &str, header_u64: bool) -> Option<ScalarType> {
    Some(match name {
        "Int8" | "Char" => ScalarType::I8,
        "UInt8" | "UnsignedChar" => ScalarType::U8,
        "Int16" => ScalarType::I16,
        "UInt16" => ScalarType::U16,
        "Int32" => ScalarType::I32,
        "UInt32" => ScalarType::U32,
        "Int64" => ScalarType::I64,
        "UInt64" => ScalarType::U64,
        "Float32" => ScalarType::F32,
        "Float64" => ScalarType::F64,
        "vtkIdType" if header_u64 => ScalarType::I64,
        "vtkIdType" => ScalarType::I32,
        _ => return None,
    })
}

// ---------------------------------------------------------------------------------------------
// Byte sources: raw bytes of the file, or base64 text decoded on the way.

/// Where an array's bytes come from.
pub enum Source<'a> {
    /// Raw bytes `file[pos..end]` (appended raw data).
    Raw {
        /// The whole file.
        file: &'a [u8],
        /// Offset of the next byte to read.
        pos: usize,
        /// Offset just past the last byte of this source.
        end: usize,
    },
    /// Base64 text in these byte ranges of the file (inline binary, or appended base64).
    Base64(Base64<'a>),
}

impl<'a> Source<'a> {
    /// The file offset of the next byte (base64: of the next character).
    pub fn offset(&self) -> usize {
        match self {
            Source::Raw { pos, .. } => *pos,
            Source::Base64(b) => b.offset(),
        }
    }

    /// An upper bound of the bytes that remain.
    fn remaining(&self) -> usize {
        match self {
            Source::Raw { pos, end, .. } => end - pos,
            Source::Base64(b) => b.remaining_bound(),
        }
    }

    /// The next `n` bytes (borrowed for raw data).
    fn take(&mut self, n: usize, what: &str) -> Result<Cow<'a, [u8]>, DecodeError> {
        let at = self.offset();
        if n > self.remaining() {
            return fail(
                at,
                format!(
                    "{what}: needs {n} bytes, only {} remain",
                    match self {
                        Source::Raw { .. } => format!("{}", self.remaining()),
                        Source::Base64(_) => format!("about {}", self.remaining()),
                    }
                ),
            );
        }
        match self {
            Source::Raw { file, pos, .. } => {
                let s = &file[*pos..*pos + n];
                *pos += n;
                Ok(Cow::Borrowed(s))
            }
            Source::Base64(b) => {
                let mut out = Vec::new();
                out.try_reserve_exact(n).map_err(|_| DecodeError {
                    offset: at,
                    message: format!("{what}: cannot allocate {n} bytes"),
                })?;
                b.read(n, &mut out, what)?;
                Ok(Cow::Owned(out))
            }
        }
    }
}

/// A streaming base64 decoder over byte ranges of the file: blanks are skipped, and a padded
/// quantum (`xx==`, `xxx=`) ends one base64 stream and another may follow (VTK encodes the
/// compression header and the blocks as separate streams).
pub struct Base64<'a> {
    file: &'a [u8],
    ranges: Vec<Range<usize>>,
    /// Current range and position in the file.
    ri: usize,
    pos: usize,
    /// Decoded bytes not yet taken (from a quantum that straddled a request).
    pending: [u8; 3],
    n_pending: usize,
    p_pending: usize,
}

const INVALID: u8 = 0xff;
const PAD: u8 = 0xfe;
const BLANK: u8 = 0xfd;

const B64: [u8; 256] = {
    let mut t = [INVALID; 256];
    let a = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut i = 0;
    while i < 64 {
        t[a[i] as usize] = i as u8;
        i += 1;
    }
    t[b'=' as usize] = PAD;
    t[b' ' as usize] = BLANK;
    t[b'\t' as usize] = BLANK;
    t[b'\r' as usize] = BLANK;
    t[b'\n' as usize] = BLANK;
    t
};

impl<'a> Base64<'a> {
    /// A decoder over `ranges` of `file`, in order.
    pub fn new(file: &'a [u8], ranges: Vec<Range<usize>>) -> Base64<'a> {
        let pos = ranges.first().map_or(0, |r| r.start);
        Base64 {
            file,
            ranges,
            ri: 0,
            pos,
            pending: [0; 3],
            n_pending: 0,
            p_pending: 0,
        }
    }

    fn offset(&self) -> usize {
        self.pos
    }

    fn remaining_bound(&self) -> usize {
        let mut chars = 0usize;
        for (i, r) in self.ranges.iter().enumerate().skip(self.ri) {
            chars += if i == self.ri {
                r.end - self.pos
            } else {
                r.len()
            };
        }
        chars / 4 * 3 + 3 + (self.n_pending - self.p_pending)
    }

    /// The next significant character's table value and its offset, or `None` at the end.
    fn next_char(&mut self) -> Option<(u8, usize)> {
        loop {
            let r = self.ranges.get(self.ri)?;
            if self.pos >= r.end {
                self.ri += 1;
                self.pos = self.ranges.get(self.ri).map_or(self.pos, |r| r.start);
                continue;
            }
            let at = self.pos;
            let v = B64[self.file[at] as usize];
            self.pos += 1;
            if v != BLANK {
                return Some((v, at));
            }
        }
    }

    /// Decodes one quantum of four characters into `pending`; false at the end of the text.
    fn quantum(&mut self, what: &str) -> Result<bool, DecodeError> {
        let mut v = [0u8; 4];
        let mut n = 0;
        let mut first = self.pos;
        while n < 4 {
            match self.next_char() {
                None if n == 0 => return Ok(false),
                None => return fail(self.pos, format!("{what}: base64 text ends mid-quantum")),
                Some((c, at)) => {
                    if n == 0 {
                        first = at;
                    }
                    if c == INVALID {
                        return fail(
                            at,
                            format!(
                                "{what}: `{}` is not a base64 character",
                                super::xml::show(&self.file[at..at + 1])
                            ),
                        );
                    }
                    v[n] = c;
                    n += 1;
                }
            }
        }
        let bytes = match (v[0], v[1], v[2], v[3]) {
            (a, b, PAD, PAD) if a < 64 && b < 64 => 1,
            (a, b, c, PAD) if a < 64 && b < 64 && c < 64 => 2,
            (a, b, c, d) if a < 64 && b < 64 && c < 64 && d < 64 => 3,
            _ => return fail(first, format!("{what}: misplaced `=` in base64 text")),
        };
        let x = (v[0] as u32 & 63) << 18
            | (v[1] as u32 & 63) << 12
            | (v[2] as u32 & 63) << 6
            | (v[3] as u32 & 63);
        self.pending = [(x >> 16) as u8, (x >> 8) as u8, x as u8];
        self.n_pending = bytes;
        self.p_pending = 0;
        Ok(true)
    }

    /// Appends the next `n` decoded bytes to `out`.
    fn read(&mut self, n: usize, out: &mut Vec<u8>, what: &str) -> Result<(), DecodeError> {
        let first = out.len();
        let goal = first + n;
        out.resize(goal, 0);
        let mut w = first;
        while w < goal {
            if self.p_pending < self.n_pending {
                let k = (self.n_pending - self.p_pending).min(goal - w);
                out[w..w + k].copy_from_slice(&self.pending[self.p_pending..self.p_pending + k]);
                self.p_pending += k;
                w += k;
                continue;
            }
            // Fast path: whole groups of 8 characters (6 bytes) inside the current range.
            if let Some(r) = self.ranges.get(self.ri) {
                let groups = ((r.end - self.pos) / 8).min((goal - w) / 6);
                let text = &self.file[self.pos..self.pos + 8 * groups];
                let mut done = 0;
                for c in text.chunks_exact(8) {
                    let mut acc: u64 = 0;
                    let mut bad = 0u8;
                    for &ch in c {
                        let v = B64[ch as usize];
                        bad |= v;
                        acc = (acc << 6) | (v as u64 & 63);
                    }
                    if bad & 0xc0 != 0 {
                        break; // a blank, `=` or bad character: the slow path says which
                    }
                    let bytes = (acc << 16).to_be_bytes();
                    if w + 8 <= goal {
                        out[w..w + 8].copy_from_slice(&bytes);
                    } else {
                        out[w..w + 6].copy_from_slice(&bytes[..6]);
                    }
                    w += 6;
                    done += 1;
                }
                self.pos += 8 * done;
                if done > 0 {
                    continue;
                }
            }
            if !self.quantum(what)? {
                out.truncate(w);
                return fail(
                    self.pos,
                    format!("{what}: base64 text ends after {} of {n} bytes", w - first),
                );
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Headers and compression

/// Largest ratio of declared decompressed bytes to compressed bytes accepted (zlib's
/// theoretical maximum is about 1032:1), plus this slack.
const MAX_RATIO: usize = 1032;
const RATIO_SLACK: usize = 1 << 20;

/// Reads one array's binary payload from `src`: its header (byte count, or the compression
/// header `[nblocks, blocksize, lastblocksize, compressed sizes...]`) and its data, decompressed.
pub fn read_payload<'a>(
    src: &mut Source<'a>,
    enc: &Encoding,
) -> Result<Cow<'a, [u8]>, DecodeError> {
    let hs = enc.header_size();
    let Some(comp) = enc.compressor else {
        let at = src.offset();
        let h = src.take(hs, "the byte-count header")?;
        let n = enc.word(&h);
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        if n > src.remaining() {
            return fail(
                at,
                format!(
                    "the header declares {n} bytes of data, only {} remain",
                    src.remaining()
                ),
            );
        }
        return src.take(n, "the data");
    };
    let at = src.offset();
    let h = src.take(3 * hs, "the compression header")?;
    let nb = enc.word(&h[..hs]);
    let bs = enc.word(&h[hs..2 * hs]);
    let lbs = enc.word(&h[2 * hs..]);
    if nb == 0 {
        return Ok(Cow::Borrowed(&[]));
    }
    let words = usize::try_from(nb)
        .ok()
        .and_then(|n| n.checked_mul(hs))
        .filter(|&w| w <= src.remaining());
    let Some(words) = words else {
        return fail(
            at,
            format!(
                "the compression header declares {nb} blocks, more than the {} bytes left can hold",
                src.remaining()
            ),
        );
    };
    let sizes = src.take(words, "the compressed block sizes")?;
    let sizes: Vec<u64> = sizes.chunks_exact(hs).map(|w| enc.word(w)).collect();
    let total_c = sizes
        .iter()
        .try_fold(0u64, |a, &s| a.checked_add(s))
        .and_then(|t| usize::try_from(t).ok())
        .filter(|&t| t <= src.remaining());
    let Some(total_c) = total_c else {
        return fail(
            at,
            format!(
                "the compressed blocks add up to more than the {} bytes left",
                src.remaining()
            ),
        );
    };
    if lbs > bs || bs == 0 {
        return fail(
            at,
            format!("the compression header's block sizes are inconsistent (block size {bs}, last block {lbs})"),
        );
    }
    let last = if lbs == 0 { bs } else { lbs };
    let total_u = (nb - 1)
        .checked_mul(bs)
        .and_then(|t| t.checked_add(last))
        .and_then(|t| usize::try_from(t).ok());
    let limit = total_c
        .saturating_mul(MAX_RATIO)
        .saturating_add(RATIO_SLACK);
    let Some(total_u) = total_u.filter(|&t| t <= limit) else {
        return fail(
            at,
            format!(
                "the compression header declares {nb} blocks of {bs} bytes from {total_c} compressed \
                 bytes: more than {MAX_RATIO} times as much, refused"
            ),
        );
    };
    let bs = bs as usize; // <= total_u
    let mut out: Vec<u8> = Vec::new();
    out.try_reserve_exact(total_u).map_err(|_| DecodeError {
        offset: at,
        message: format!("cannot allocate {total_u} bytes for the decompressed data"),
    })?;
    out.resize(total_u, 0);
    for (i, &cs) in sizes.iter().enumerate() {
        let block_at = src.offset();
        let what = format!("compressed block {i} of {nb}");
        let data = src.take(cs as usize, &what)?;
        let start = i * bs;
        let end = if i + 1 == sizes.len() {
            total_u
        } else {
            start + bs
        };
        decompress(comp, &data, &mut out[start..end]).map_err(|m| DecodeError {
            offset: block_at,
            message: format!("{what} ({} compressed bytes): {m}", data.len()),
        })?;
    }
    Ok(Cow::Owned(out))
}

/// Decompresses one block into exactly `out` (its declared size).
fn decompress(comp: Compressor, data: &[u8], out: &mut [u8]) -> Result<(), String> {
    match comp {
        Compressor::ZLib => {
            let mut d = flate2::Decompress::new(true);
            let st = d
                .decompress(data, out, flate2::FlushDecompress::Finish)
                .map_err(|e| format!("zlib: {e}"))?;
            let produced = d.total_out() as usize;
            match st {
                flate2::Status::StreamEnd if produced == out.len() => Ok(()),
                flate2::Status::StreamEnd => Err(format!(
                    "zlib: {produced} bytes, the header declares {}",
                    out.len()
                )),
                _ if produced == out.len() => Err(format!(
                    "zlib: the stream holds more than the {} bytes declared (or is truncated)",
                    out.len()
                )),
                _ => Err(format!(
                    "zlib: the stream ends early ({produced} of {} bytes)",
                    out.len()
                )),
            }
        }
        Compressor::Lz4 => match lz4_flex::block::decompress_into(data, out) {
            Ok(n) if n == out.len() => Ok(()),
            Ok(n) => Err(format!("lz4: {n} bytes, the header declares {}", out.len())),
            Err(e) => Err(format!("lz4: {e}")),
        },
        Compressor::Lzma => xz_decompress(data, out),
    }
}

/// Decompresses an `.xz` stream (what `lzma_easy_buffer_encode` writes: stream header, LZMA2
/// blocks, index, footer) into exactly `out`. The container is parsed here so that the LZMA2
/// dictionary is never larger than the output (a header may declare up to 4 GiB).
fn xz_decompress(data: &[u8], out: &mut [u8]) -> Result<(), String> {
    const MAGIC: &[u8] = b"\xfd7zXZ\x00";
    if data.len() < 12 || &data[..6] != MAGIC {
        return Err("lzma: not an xz stream (bad magic bytes)".into());
    }
    if crc32fast::hash(&data[6..8]).to_le_bytes() != data[8..12] {
        return Err("lzma: the xz stream header's CRC32 does not match".into());
    }
    let check = data[7] & 0x0f;
    let check_len = match check {
        0 => 0,
        1 => 4,
        4 => 8,
        10 => 32,
        c => [0, 4, 4, 4, 8, 8, 8, 16, 16, 16, 32, 32, 32, 64, 64, 64][c as usize],
    };
    let mut p = 12;
    let mut produced = 0;
    loop {
        let Some(&hb) = data.get(p) else {
            return Err("lzma: the xz stream ends before its index".into());
        };
        if hb == 0 {
            break; // the index: no more blocks
        }
        let hlen = (hb as usize + 1) * 4;
        let Some(h) = data.get(p..p + hlen) else {
            return Err("lzma: an xz block header is cut off".into());
        };
        if crc32fast::hash(&h[..hlen - 4]).to_le_bytes() != h[hlen - 4..] {
            return Err("lzma: an xz block header's CRC32 does not match".into());
        }
        let flags = h[1];
        if flags & 0x3c != 0 || flags & 0x03 != 0 {
            return Err("lzma: only single-filter (LZMA2) xz blocks are supported".into());
        }
        let mut q = 2;
        let varint = |q: &mut usize| -> Result<u64, String> {
            let mut v = 0u64;
            for i in 0..9 {
                let Some(&b) = h.get(*q) else {
                    return Err("lzma: an xz block header is malformed".to_string());
                };
                *q += 1;
                v |= ((b & 0x7f) as u64) << (7 * i);
                if b & 0x80 == 0 {
                    return Ok(v);
                }
            }
            Err("lzma: an xz block header is malformed".to_string())
        };
        if flags & 0x40 != 0 {
            varint(&mut q)?;
        }
        if flags & 0x80 != 0 {
            varint(&mut q)?;
        }
        let id = varint(&mut q)?;
        let props = varint(&mut q)?;
        if id != 0x21 || props != 1 {
            return Err(format!(
                "lzma: xz filter {id:#x} is not supported (only LZMA2)"
            ));
        }
        let Some(&dict_byte) = h.get(q) else {
            return Err("lzma: an xz block header is malformed".into());
        };
        if dict_byte > 40 {
            return Err("lzma: the LZMA2 dictionary size is invalid".into());
        }
        let dict: u64 = if dict_byte == 40 {
            u32::MAX as u64
        } else {
            (2 | (dict_byte as u64 & 1)) << (dict_byte / 2 + 11)
        };
        // Back references never reach beyond the output, so a dictionary as large as the output
        // decodes every valid stream.
        let need = (out.len() - produced).max(4096) as u64;
        let dict = dict.min(need).min(u32::MAX as u64 - 16) as u32;
        let block_start = p;
        let mut input: &[u8] = &data[p + hlen..];
        let before = input.len();
        let mut reader = lzma_rust2::Lzma2Reader::new(&mut input, dict, None);
        let mut n = 0;
        let target = &mut out[produced..];
        loop {
            if n == target.len() {
                let mut one = [0u8; 1];
                match std::io::Read::read(&mut reader, &mut one) {
                    Ok(0) => break,
                    Ok(_) => {
                        return Err(format!(
                            "lzma: the stream holds more than the {} bytes declared",
                            out.len()
                        ))
                    }
                    Err(e) => return Err(format!("lzma: {e}")),
                }
            }
            match std::io::Read::read(&mut reader, &mut target[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) => return Err(format!("lzma: {e}")),
            }
        }
        drop(reader);
        let used = before - input.len();
        produced += n;
        // Block padding to a multiple of four, then the check.
        let mut e = block_start + hlen + used;
        while !(e - block_start).is_multiple_of(4) {
            if data.get(e) != Some(&0) {
                return Err("lzma: bad xz block padding".into());
            }
            e += 1;
        }
        let Some(chk) = data.get(e..e + check_len) else {
            return Err("lzma: the xz block check is cut off".into());
        };
        if check == 1 {
            let crc = crc32fast::hash(&out[produced - n..produced]);
            if crc.to_le_bytes() != chk {
                return Err("lzma: the data's CRC32 does not match".into());
            }
        }
        p = e + check_len;
        if n == 0 && produced < out.len() {
            return Err(format!(
                "lzma: the stream ends early ({produced} of {} bytes)",
                out.len()
            ));
        }
    }
    if produced != out.len() {
        return Err(format!(
            "lzma: {produced} bytes, the header declares {}",
            out.len()
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Values

/// Converts raw values of type `ty` to their storage: `Float32` stays `f32`, every other type
/// becomes `f64` (64-bit integers beyond 2^53 round to nearest). The output's allocation may
/// fail (an error, not an abort).
pub fn to_values(raw: &[u8], ty: ScalarType, big_endian: bool) -> Result<Values, TryReserveError> {
    fn conv<T, const N: usize>(
        raw: &[u8],
        f: impl Fn([u8; N]) -> T,
    ) -> Result<Vec<T>, TryReserveError> {
        let mut out = try_vec(raw.len() / N)?;
        out.extend(
            raw.chunks_exact(N)
                .map(|c| f(c.try_into().unwrap_or([0; N]))),
        );
        Ok(out)
    }
    macro_rules! num {
        ($t:ty, $n:expr) => {
            Values::F64(if big_endian {
                conv::<f64, $n>(raw, |c| <$t>::from_be_bytes(c) as f64)?
            } else {
                conv::<f64, $n>(raw, |c| <$t>::from_le_bytes(c) as f64)?
            })
        };
    }
    Ok(match ty {
        ScalarType::Bit => Values::F64(Vec::new()),
        ScalarType::I8 => Values::F64(conv::<f64, 1>(raw, |c| f64::from(c[0] as i8))?),
        ScalarType::U8 => Values::F64(conv::<f64, 1>(raw, |c| f64::from(c[0]))?),
        ScalarType::I16 => num!(i16, 2),
        ScalarType::U16 => num!(u16, 2),
        ScalarType::I32 => num!(i32, 4),
        ScalarType::U32 => num!(u32, 4),
        ScalarType::I64 => num!(i64, 8),
        ScalarType::U64 => num!(u64, 8),
        ScalarType::F32 => Values::F32(if big_endian {
            conv::<f32, 4>(raw, f32::from_be_bytes)?
        } else {
            conv::<f32, 4>(raw, f32::from_le_bytes)?
        }),
        ScalarType::F64 => num!(f64, 8),
    })
}

/// Converts raw integer values of type `ty` to `i64`; `Err(index)` of the first value that is
/// not an integer in `i64` (a float type, or a `UInt64` beyond `i64::MAX`).
pub fn to_i64(raw: &[u8], ty: ScalarType, big_endian: bool) -> Result<Vec<i64>, usize> {
    macro_rules! conv {
        ($t:ty, $n:expr) => {{
            let it = raw.chunks_exact($n);
            if big_endian {
                it.map(|c| <$t>::from_be_bytes(c.try_into().unwrap_or([0; $n])) as i64)
                    .collect()
            } else {
                it.map(|c| <$t>::from_le_bytes(c.try_into().unwrap_or([0; $n])) as i64)
                    .collect()
            }
        }};
    }
    Ok(match ty {
        ScalarType::I8 => raw.iter().map(|&b| b as i8 as i64).collect(),
        ScalarType::U8 => raw.iter().map(|&b| b as i64).collect(),
        ScalarType::I16 => conv!(i16, 2),
        ScalarType::U16 => conv!(u16, 2),
        ScalarType::I32 => conv!(i32, 4),
        ScalarType::U32 => conv!(u32, 4),
        ScalarType::I64 => conv!(i64, 8),
        ScalarType::U64 => {
            let mut v = Vec::with_capacity(raw.len() / 8);
            for (i, c) in raw.chunks_exact(8).enumerate() {
                let b: [u8; 8] = c.try_into().unwrap_or([0; 8]);
                let x = if big_endian {
                    u64::from_be_bytes(b)
                } else {
                    u64::from_le_bytes(b)
                };
                v.push(i64::try_from(x).map_err(|_| i)?);
            }
            v
        }
        ScalarType::Bit | ScalarType::F32 | ScalarType::F64 => return Err(0),
    })
}

/// A point id that is out of range: its index and value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BadId {
    /// Position of the id in the array (0-based, in values, not bytes).
    pub index: usize,
    /// The id as stored (negative ids keep their sign).
    pub value: i128,
}

/// Converts raw integer point ids of type `ty` to `u32`, each checked to be below `n_points`
/// (and below 2^32): one pass, the first bad id found in a second pass only on failure.
pub fn to_ids(
    raw: &[u8],
    ty: ScalarType,
    big_endian: bool,
    n_points: usize,
) -> Result<Vec<u32>, BadId> {
    let limit = n_points.min(u32::MAX as usize + 1) as u64;
    // Every value as u64 (negative ones wrap to >= 2^63, so they fail the check too).
    macro_rules! ids {
        ($t:ty, $n:expr, $wide:ty) => {{
            let get = |c: &[u8]| -> $t {
                let b: [u8; $n] = c.try_into().unwrap_or([0; $n]);
                if big_endian {
                    <$t>::from_be_bytes(b)
                } else {
                    <$t>::from_le_bytes(b)
                }
            };
            let mut max = 0u64;
            let v: Vec<u32> = raw
                .chunks_exact($n)
                .map(|c| {
                    let x = get(c) as $wide as u64;
                    max = max.max(x);
                    x as u32
                })
                .collect();
            if max >= limit {
                let (index, value) = raw
                    .chunks_exact($n)
                    .enumerate()
                    .map(|(i, c)| (i, get(c)))
                    .find(|&(_, x)| x as $wide as u64 >= limit)
                    .map(|(i, x)| (i, x as i128))
                    .unwrap_or((0, 0));
                return Err(BadId { index, value });
            }
            v
        }};
    }
    Ok(match ty {
        ScalarType::I8 => ids!(i8, 1, i64),
        ScalarType::U8 => ids!(u8, 1, u64),
        ScalarType::I16 => ids!(i16, 2, i64),
        ScalarType::U16 => ids!(u16, 2, u64),
        ScalarType::I32 => ids!(i32, 4, i64),
        ScalarType::U32 => ids!(u32, 4, u64),
        ScalarType::I64 => ids!(i64, 8, i64),
        ScalarType::U64 => ids!(u64, 8, u64),
        ScalarType::Bit | ScalarType::F32 | ScalarType::F64 => {
            return Err(BadId { index: 0, value: 0 })
        }
    })
}

/// An ASCII array that cannot be read: a number not valid for its type, or fewer numbers than
/// the array declares.
#[derive(Debug)]
pub struct AsciiError {
    /// Byte offset of the bad token in the file (for too few numbers: the end of the text).
    pub offset: usize,
    /// What is wrong, for a reader error's message.
    pub message: String,
}

/// The ASCII tokens of an element's character data (split at blanks), with their offsets.
pub struct Tokens<'a> {
    file: &'a [u8],
    ranges: &'a [Range<usize>],
    ri: usize,
    pos: usize,
}

impl<'a> Tokens<'a> {
    /// The tokens of the text in `ranges` of `file` (an element's character data ranges).
    pub fn new(file: &'a [u8], ranges: &'a [Range<usize>]) -> Tokens<'a> {
        Tokens {
            file,
            ranges,
            ri: 0,
            pos: ranges.first().map_or(0, |r| r.start),
        }
    }

    /// An upper bound of the tokens left (for allocation).
    pub fn bound(&self) -> usize {
        let mut n = 0;
        for (i, r) in self.ranges.iter().enumerate().skip(self.ri) {
            n += if i == self.ri {
                r.end - self.pos
            } else {
                r.len()
            };
        }
        n / 2 + 1
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = (&'a [u8], usize);
    fn next(&mut self) -> Option<(&'a [u8], usize)> {
        loop {
            let r = self.ranges.get(self.ri)?;
            let b = &self.file[..r.end];
            let mut p = self.pos;
            while p < r.end && b[p].is_ascii_whitespace() {
                p += 1;
            }
            if p == r.end {
                self.ri += 1;
                self.pos = self.ranges.get(self.ri).map_or(r.end, |r| r.start);
                continue;
            }
            let s = p;
            while p < r.end && !b[p].is_ascii_whitespace() {
                p += 1;
            }
            self.pos = p;
            return Some((&b[s..p], s));
        }
    }
}

/// Parses an integer token (optional sign, decimal digits).
pub fn parse_int(tok: &[u8]) -> Option<i128> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() || digits.len() > 30 {
        return None;
    }
    let mut v: i128 = 0;
    for &c in digits {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (c - b'0') as i128;
    }
    Some(if neg { -v } else { v })
}

/// The range of an integer type.
fn int_range(ty: ScalarType) -> (i128, i128) {
    match ty {
        ScalarType::Bit => (0, 1),
        ScalarType::I8 => (i8::MIN as i128, i8::MAX as i128),
        ScalarType::U8 => (0, u8::MAX as i128),
        ScalarType::I16 => (i16::MIN as i128, i16::MAX as i128),
        ScalarType::U16 => (0, u16::MAX as i128),
        ScalarType::I32 => (i32::MIN as i128, i32::MAX as i128),
        ScalarType::U32 => (0, u32::MAX as i128),
        ScalarType::I64 => (i64::MIN as i128, i64::MAX as i128),
        ScalarType::U64 | ScalarType::F32 | ScalarType::F64 => (0, u64::MAX as i128),
    }
}

/// Parses one ASCII value of type `ty` (a `Float32` token is parsed as `f32`, as VTK does).
pub fn parse_ascii(ty: ScalarType, tok: &[u8]) -> Option<f64> {
    match ty {
        ScalarType::F32 => std::str::from_utf8(tok)
            .ok()?
            .parse::<f32>()
            .ok()
            .map(f64::from),
        ScalarType::F64 => std::str::from_utf8(tok).ok()?.parse::<f64>().ok(),
        _ => {
            let v = parse_int(tok)?;
            let (lo, hi) = int_range(ty);
            (lo..=hi).contains(&v).then_some(v as f64)
        }
    }
}

/// Parses `count` ASCII values (or all, when `None`) of type `ty`: `Float32` tokens as `f32`
/// (kept as `f32`), others as `f64`.
pub fn ascii_values(
    tokens: &mut Tokens<'_>,
    ty: ScalarType,
    count: Option<usize>,
) -> Result<Values, AsciiError> {
    if ty == ScalarType::F32 {
        let parse = |tok: &[u8]| std::str::from_utf8(tok).ok()?.parse::<f32>().ok();
        return ascii_run(tokens, ty, count, parse).map(Values::F32);
    }
    ascii_run(tokens, ty, count, |tok| parse_ascii(ty, tok)).map(Values::F64)
}

/// `count` values (or all) parsed by `parse`; `ty` names the type in messages.
fn ascii_run<T>(
    tokens: &mut Tokens<'_>,
    ty: ScalarType,
    count: Option<usize>,
    parse: impl Fn(&[u8]) -> Option<T>,
) -> Result<Vec<T>, AsciiError> {
    let mut out = Vec::with_capacity(count.unwrap_or(0).min(tokens.bound()));
    let end = tokens.ranges.last().map_or(0, |r| r.end);
    while count.is_none_or(|n| out.len() < n) {
        let Some((tok, at)) = tokens.next() else {
            if let Some(n) = count {
                return Err(AsciiError {
                    offset: end,
                    message: format!("{} values, {n} expected", out.len()),
                });
            }
            break;
        };
        let Some(v) = parse(tok) else {
            return Err(AsciiError {
                offset: at,
                message: format!(
                    "`{}` is not a valid {} value",
                    super::xml::show(tok),
                    ty.xml_name()
                ),
            });
        };
        out.push(v);
    }
    Ok(out)
}

/// Parses ASCII integers (all of them) of type `ty` as `i64`.
pub fn ascii_i64(tokens: &mut Tokens<'_>, ty: ScalarType) -> Result<Vec<i64>, AsciiError> {
    let mut out = Vec::new();
    for (tok, at) in tokens.by_ref() {
        let v = parse_int(tok)
            .filter(|v| {
                let (lo, hi) = int_range(ty);
                !ty.is_float() && (lo..=hi).contains(v) && *v <= i64::MAX as i128
            })
            .ok_or_else(|| AsciiError {
                offset: at,
                message: format!(
                    "`{}` is not a valid {} integer",
                    super::xml::show(tok),
                    ty.xml_name()
                ),
            })?;
        out.push(v as i64);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b64(text: &[u8], n: usize) -> Result<Vec<u8>, DecodeError> {
        let mut d = Base64::new(text, std::iter::once(0..text.len()).collect());
        let mut out = Vec::new();
        d.read(n, &mut out, "t")?;
        Ok(out)
    }

    #[test]
    fn base64_streams_concatenate_and_skip_blanks() {
        // "AQAAAA==" is [1,0,0,0]; "aGVsbG8=" is "hello".
        assert_eq!(b64(b"AQAAAA==aGVsbG8=", 9).unwrap(), b"\x01\0\0\0hello");
        assert_eq!(b64(b" aGVs\nbG8gd29y bGQ=", 11).unwrap(), b"hello world");
        assert_eq!(
            b64(b"aGVsbG8gd29ybGQhISEh", 15).unwrap(),
            b"hello world!!!!"
        );
        assert!(b64(b"aGVsbG8", 5).is_err());
        assert!(b64(b"aG=sbG8=", 5).is_err());
        assert_eq!(b64(b"aGV*bG8=", 5).unwrap_err().offset, 3);
    }

    #[test]
    fn ascii_types_and_ranges() {
        assert_eq!(parse_ascii(ScalarType::U8, b"255"), Some(255.0));
        assert_eq!(parse_ascii(ScalarType::U8, b"256"), None);
        assert_eq!(parse_ascii(ScalarType::I8, b"-128"), Some(-128.0));
        assert_eq!(
            parse_ascii(ScalarType::F32, b"0.1"),
            Some(f64::from(0.1f32))
        );
        assert_eq!(parse_ascii(ScalarType::I32, b"1.5"), None);
    }

    #[test]
    fn compressed_header_counts_are_checked_before_allocating() {
        let enc = Encoding {
            header_u64: false,
            big_endian: false,
            compressor: Some(Compressor::ZLib),
        };
        // 1 block of 4 GiB - 1 from a 10-byte block: refused by the ratio limit.
        let mut file = Vec::new();
        for w in [1u32, u32::MAX, 0, 10] {
            file.extend_from_slice(&w.to_le_bytes());
        }
        file.extend_from_slice(&[0; 10]);
        let mut src = Source::Raw {
            file: &file,
            pos: 0,
            end: file.len(),
        };
        let e = read_payload(&mut src, &enc).unwrap_err();
        assert!(e.message.contains("refused"), "{}", e.message);
        // A block count the bytes cannot hold.
        let mut file = Vec::new();
        for w in [u32::MAX, 16, 0] {
            file.extend_from_slice(&w.to_le_bytes());
        }
        let mut src = Source::Raw {
            file: &file,
            pos: 0,
            end: file.len(),
        };
        assert!(read_payload(&mut src, &enc)
            .unwrap_err()
            .message
            .contains("blocks"));
    }
}
