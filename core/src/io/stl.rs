//! STL (ASCII and binary): a file's bytes in, one PolyData [`DataSet`] of shared points and
//! TRIANGLE cells out; and a mesh's triangles out as a binary STL file.
//!
//! # What the reader does (VTK's `vtkSTLReader` with its defaults: merging on, scalar tags off)
//! - Coordinates are single precision, as the format defines them (ASCII numbers are parsed
//!   straight to `f32`, correctly rounded) and stored as `f64`.
//! - Corners with exactly equal coordinates become one point (`-0.0` equals `0.0`); points are
//!   numbered in order of first occurrence and keep that occurrence's value. Connectivity then
//!   gives smooth vertex normals.
//! - A triangle with two corners merged into one point is dropped (its points stay), as VTK
//!   drops it. Facet normals and binary attribute bytes are ignored, as VTK ignores them.
//! - A non-finite corner coordinate is an error naming the facet, as VTK refuses it too.
//!
//! # Binary or ASCII
//! A file that does not start with `solid`, or that holds a byte text does not (NUL, a control
//! character other than a blank), is binary: binary files whose 80-byte header starts with
//! `solid` exist. A text file is ASCII, unless its length is exactly `84 + 50 n` for the count
//! `n` in bytes 80..84 and its text does not parse as facets. A binary file whose count
//! disagrees with its length is an error naming both.

use crate::dataset::{Cells, DataSet};
use crate::io::error::{Location, ReadError};
use crate::math::{cross, normalize, sub};
use crate::Mesh;
use std::path::Path;

const HEADER: usize = 80;
const FACET: usize = 50;

/// True for the start of an ASCII STL (`solid`, after optional blanks). Binary STL has no magic
/// number: it is recognised by its `.stl` extension.
pub fn sniff(head: &[u8]) -> bool {
    starts_with_solid(head)
}

fn starts_with_solid(b: &[u8]) -> bool {
    let b = &b[b.iter().take_while(|c| c.is_ascii_whitespace()).count()..];
    b.len() >= 5 && b[..5].eq_ignore_ascii_case(b"solid")
}

/// The format table's entry: the file's one data set.
pub fn read_datasets(bytes: &[u8], path: &Path) -> Result<Vec<DataSet>, ReadError> {
    Ok(vec![parse_stl(bytes, &path.display().to_string())?])
}

/// The triangle count a binary STL's length implies, when it matches the count in its header.
fn binary_count_matches(b: &[u8]) -> bool {
    if b.len() < HEADER + 4 {
        return false;
    }
    let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as u64;
    (HEADER as u64 + 4).checked_add(n * FACET as u64) == Some(b.len() as u64)
}

/// Parses an STL file (ASCII or binary, decided as the module documentation says); `name` is
/// used in errors.
pub fn parse_stl(b: &[u8], name: &str) -> Result<DataSet, ReadError> {
    if !starts_with_solid(b) {
        return parse_binary(b, name);
    }
    // ASCII STL is text; binary facets almost always hold a NUL or control byte.
    let is_text = !b
        .iter()
        .any(|&c| (c < 0x20 && !matches!(c, b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)) || c == 0x7f);
    if !is_text {
        return parse_binary(b, name);
    }
    match parse_ascii(b, name) {
        // A text file that is also a binary STL of n > 0 facets: one that holds no facet as
        // text is the binary one.
        Ok(set) if set.points.is_empty() && binary_count_matches(b) && b.len() > HEADER + 4 => {
            parse_binary(b, name)
        }
        Ok(set) => Ok(set),
        Err(e) if binary_count_matches(b) => parse_binary(b, name).map_err(|_| e),
        Err(e) => Err(e),
    }
}

/// Exact-coordinate point merging: an open-addressing table from `f32` bit patterns (with
/// `-0.0` folded onto `0.0`) to point ids, which are handed out in first-occurrence order.
///
/// A small direct-mapped cache of recent points sits in front of the table: STL writers emit
/// neighbouring facets together, so most corners were seen a few hundred facets ago and are
/// found without touching the (large, cache-missing) table.
struct PointMerger {
    slots: Vec<Slot>,
    mask: usize,
    recent: Vec<Slot>,
    /// The distinct points, as the file's `f32`s.
    points: Vec<[f32; 3]>,
}

/// Entries of the recent-point cache (16 bytes each: 256 KiB).
const RECENT: usize = 1 << 14;

#[derive(Clone, Copy)]
struct Slot {
    key: [u32; 3],
    id: u32,
}

const EMPTY: u32 = u32::MAX;

impl PointMerger {
    /// A merger sized for `expected` distinct points (it grows past them).
    fn new(expected: usize) -> Result<PointMerger, String> {
        let n = expected
            .saturating_mul(2)
            .clamp(1024, 1 << 30)
            .next_power_of_two();
        let mut slots = Vec::new();
        slots.try_reserve_exact(n).map_err(|e| e.to_string())?;
        slots.resize(
            n,
            Slot {
                key: [0; 3],
                id: EMPTY,
            },
        );
        Ok(PointMerger {
            slots,
            mask: n - 1,
            recent: vec![
                Slot {
                    key: [0; 3],
                    id: EMPTY
                };
                RECENT
            ],
            points: Vec::new(),
        })
    }

    /// MurmurHash3's 64-bit finaliser over the three coordinates: nearby values (a grid's
    /// coordinates differ in their low bits only) land far apart.
    #[inline]
    fn hash(k: [u32; 3]) -> usize {
        let mut h =
            ((k[0] as u64) << 32 | k[1] as u64) ^ (k[2] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        h = (h ^ (h >> 33)).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h = (h ^ (h >> 33)).wrapping_mul(0xC4CE_B9FE_1A85_EC53);
        (h ^ (h >> 33)) as usize
    }

    /// Reads the table slot of each point (a prefetch that works without `unsafe`).
    fn warm(&self, points: &[[f32; 3]]) -> u32 {
        points.iter().fold(0, |acc, p| {
            let h = Self::hash(Self::key(*p));
            acc ^ self.slots[h & self.mask].id
        })
    }

    /// The table key of a point: its bit patterns, `-0.0` folded onto `0.0` (they are equal).
    #[inline]
    fn key(p: [f32; 3]) -> [u32; 3] {
        let bits = |v: f32| if v == 0.0 { 0 } else { v.to_bits() };
        [bits(p[0]), bits(p[1]), bits(p[2])]
    }

    /// The id of point `p` (a new one when no earlier corner had these coordinates).
    #[inline]
    fn insert(&mut self, p: [f32; 3]) -> Result<u32, String> {
        let key = Self::key(p);
        let h = Self::hash(key);
        let r = (h >> 48) & (RECENT - 1);
        let cached = self.recent[r];
        if cached.key == key && cached.id != EMPTY {
            return Ok(cached.id);
        }
        let mut i = h & self.mask;
        loop {
            let s = self.slots[i];
            if s.id == EMPTY {
                break;
            }
            if s.key == key {
                self.recent[r] = s;
                return Ok(s.id);
            }
            i = (i + 1) & self.mask;
        }
        let id = self.points.len();
        if id >= EMPTY as usize {
            return Err("more than 4294967294 distinct points".into());
        }
        self.slots[i] = Slot { key, id: id as u32 };
        self.recent[r] = self.slots[i];
        self.points.try_reserve(1).map_err(|e| e.to_string())?;
        self.points.push(p);
        if self.points.len() * 2 > self.slots.len() {
            self.grow()?;
        }
        Ok(id as u32)
    }

    fn grow(&mut self) -> Result<(), String> {
        let n = self.slots.len() * 2;
        let mut slots = Vec::new();
        slots.try_reserve_exact(n).map_err(|e| e.to_string())?;
        slots.resize(
            n,
            Slot {
                key: [0; 3],
                id: EMPTY,
            },
        );
        let mask = n - 1;
        for s in self.slots.iter().filter(|s| s.id != EMPTY) {
            let mut i = Self::hash(s.key) & mask;
            while slots[i].id != EMPTY {
                i = (i + 1) & mask;
            }
            slots[i] = *s;
        }
        self.slots = slots;
        self.mask = mask;
        Ok(())
    }
}

/// Triangles being collected: merged corners in, cells out (degenerate ones dropped).
struct Builder {
    merger: PointMerger,
    /// The triangles kept (moved as they are into the data set's cells).
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    fn new(triangles_hint: usize) -> Result<Builder, String> {
        let mut triangles = Vec::new();
        triangles
            .try_reserve_exact(triangles_hint)
            .map_err(|e| e.to_string())?;
        // A closed triangle mesh has about half as many points as triangles.
        Ok(Builder {
            merger: PointMerger::new(triangles_hint / 2)?,
            triangles,
        })
    }

    #[inline]
    fn triangle(&mut self, c: [[f32; 3]; 3]) -> Result<(), String> {
        let a = self.merger.insert(c[0])?;
        let b = self.merger.insert(c[1])?;
        let d = self.merger.insert(c[2])?;
        if a != b && a != d && b != d {
            self.triangles.try_reserve(1).map_err(|e| e.to_string())?;
            self.triangles.push([a, b, d]);
        }
        Ok(())
    }

    fn finish(self, format: String, block_name: String) -> Result<DataSet, String> {
        Ok(DataSet {
            format,
            points: crate::mesh::Coords::F32(self.merger.points),
            cells: Cells::from_triangles(self.triangles),
            block_name,
            ..DataSet::default()
        })
    }
}

fn parse_binary(b: &[u8], name: &str) -> Result<DataSet, ReadError> {
    if b.len() < HEADER + 4 {
        return Err(ReadError::invalid(
            name,
            "header",
            Location::Byte(0),
            format!(
                "a binary STL starts with an 80-byte header and a 4-byte triangle count; the \
                 file has only {} bytes (and is not ASCII STL: it does not start with `solid`)",
                b.len()
            ),
        ));
    }
    let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as u64;
    let need = HEADER as u64 + 4 + n * FACET as u64;
    if need != b.len() as u64 {
        return Err(ReadError::invalid(
            name,
            "header",
            Location::Byte(HEADER),
            format!(
                "binary STL: the header says {n} triangles, which take 84 + 50 x {n} = {need} \
                 bytes, but the file has {} bytes{}",
                b.len(),
                if (b.len() as u64) < need {
                    " (truncated?)"
                } else {
                    ""
                }
            ),
        ));
    }
    let n = n as usize;
    let alloc = |e: String| ReadError::invalid(name, "triangles", Location::File, e);
    let mut builder = Builder::new(n).map_err(alloc)?;
    // Facets in batches: decode a batch, touch the table slots of all its corners at once (the
    // loads are independent, so their cache misses overlap), then merge corner by corner.
    const BATCH: usize = 32;
    let mut corners = [[0f32; 3]; 3 * BATCH];
    for (bi, batch) in b[HEADER + 4..].chunks(FACET * BATCH).enumerate() {
        let facets = batch.len() / FACET;
        for (f, facet) in batch.chunks_exact(FACET).enumerate() {
            for k in 0..3 {
                for (j, out) in corners[3 * f + k].iter_mut().enumerate() {
                    let o = 12 + 12 * k + 4 * j;
                    let v =
                        f32::from_le_bytes([facet[o], facet[o + 1], facet[o + 2], facet[o + 3]]);
                    if !v.is_finite() {
                        let t = bi * BATCH + f;
                        return Err(ReadError::invalid(
                            name,
                            format!("facet {t}"),
                            Location::Byte(HEADER + 4 + t * FACET + o),
                            format!(
                                "vertex {k} has a non-finite coordinate ({v}); STL readers \
                                 (VTK's too) refuse these"
                            ),
                        ));
                    }
                    *out = v;
                }
            }
        }
        std::hint::black_box(builder.merger.warm(&corners[..3 * facets]));
        for f in 0..facets {
            let c = [corners[3 * f], corners[3 * f + 1], corners[3 * f + 2]];
            builder.triangle(c).map_err(|e| {
                ReadError::invalid(name, format!("facet {}", bi * BATCH + f), Location::File, e)
            })?;
        }
    }
    builder
        .finish("STL binary".into(), String::new())
        .map_err(alloc)
}

/// ASCII STL tokens: blank-separated words with their 1-based line.
struct Lexer<'a> {
    b: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lexer<'a> {
    #[inline]
    fn skip_blanks(&mut self) {
        while let Some(&c) = self.b.get(self.pos) {
            if c == b'\n' {
                self.line += 1;
            } else if !c.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
    }

    /// The next word and its line, `None` at the end.
    #[inline]
    fn next(&mut self) -> Option<(&'a [u8], usize)> {
        self.skip_blanks();
        let start = self.pos;
        while self
            .b
            .get(self.pos)
            .is_some_and(|c| !c.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        (self.pos > start).then(|| (&self.b[start..self.pos], self.line))
    }

    /// The rest of the current line (a solid's name), trimmed.
    fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos;
        while self.b.get(self.pos).is_some_and(|&c| c != b'\n') {
            self.pos += 1;
        }
        self.b[start..self.pos].trim_ascii()
    }
}

fn parse_ascii(b: &[u8], name: &str) -> Result<DataSet, ReadError> {
    let mut lx = Lexer { b, pos: 0, line: 1 };
    // Each facet takes at least ~60 bytes of text; a hint, not a promise.
    let mut builder = Builder::new(b.len() / 256)
        .map_err(|e| ReadError::invalid(name, "facets", Location::File, e))?;
    let mut solid_name = String::new();
    let mut facet = 0usize;
    let err = |section: String, line: usize, msg: String| {
        ReadError::invalid(name, section, Location::Line(line), msg)
    };
    let show = |t: &[u8]| String::from_utf8_lossy(&t[..t.len().min(40)]).into_owned();
    let mut solids = 0usize;
    loop {
        // `solid [name]`, or the end of the file after at least one solid.
        let Some((tok, line)) = lx.next() else {
            if solids == 0 {
                return Err(err("header".into(), lx.line, "empty file".into()));
            }
            break;
        };
        if !tok.eq_ignore_ascii_case(b"solid") {
            return Err(err(
                "solid".into(),
                line,
                format!("expected `solid`, found `{}`", show(tok)),
            ));
        }
        let nm = lx.rest_of_line();
        if solids == 0 {
            solid_name = String::from_utf8_lossy(nm).into_owned();
        }
        solids += 1;
        // A missing `endsolid` at the very end is forgiven (some writers omit it).
        while let Some((tok, line)) = lx.next() {
            if tok.eq_ignore_ascii_case(b"endsolid") {
                lx.rest_of_line();
                break;
            }
            let sec = || format!("facet {facet}");
            if !tok.eq_ignore_ascii_case(b"facet") {
                return Err(err(
                    sec(),
                    line,
                    format!("expected `facet` or `endsolid`, found `{}`", show(tok)),
                ));
            }
            let expect = |want: &str, lx: &mut Lexer| -> Result<(), ReadError> {
                match lx.next() {
                    Some((t, _)) if t.eq_ignore_ascii_case(want.as_bytes()) => Ok(()),
                    Some((t, l)) => Err(err(
                        sec(),
                        l,
                        format!("expected `{want}`, found `{}`", show(t)),
                    )),
                    None => Err(err(
                        sec(),
                        lx.line,
                        format!("unexpected end of file: expected `{want}`"),
                    )),
                }
            };
            let number = |lx: &mut Lexer, what: &str| -> Result<f32, ReadError> {
                match lx.next() {
                    Some((t, l)) => std::str::from_utf8(t)
                        .ok()
                        .and_then(|s| s.parse::<f32>().ok())
                        .ok_or_else(|| {
                            err(sec(), l, format!("{what}: `{}` is not a number", show(t)))
                        }),
                    None => Err(err(
                        sec(),
                        lx.line,
                        format!("unexpected end of file: expected {what}"),
                    )),
                }
            };
            // `facet normal nx ny nz` (the normal is checked and ignored) or a bare `facet`.
            match lx.next() {
                Some((t, _)) if t.eq_ignore_ascii_case(b"normal") => {
                    for _ in 0..3 {
                        number(&mut lx, "a facet normal component")?;
                    }
                    expect("outer", &mut lx)?;
                }
                Some((t, _)) if t.eq_ignore_ascii_case(b"outer") => {}
                Some((t, l)) => {
                    return Err(err(
                        sec(),
                        l,
                        format!("expected `normal` or `outer`, found `{}`", show(t)),
                    ))
                }
                None => {
                    return Err(err(
                        sec(),
                        lx.line,
                        "unexpected end of file: expected `normal`".into(),
                    ))
                }
            }
            expect("loop", &mut lx)?;
            let mut c = [[0f32; 3]; 3];
            for (k, corner) in c.iter_mut().enumerate() {
                match lx.next() {
                    Some((t, _)) if t.eq_ignore_ascii_case(b"vertex") => {}
                    Some((t, l)) => {
                        return Err(err(
                            sec(),
                            l,
                            format!(
                                "expected `vertex` (corner {k} of 3), found `{}`{}",
                                show(t),
                                if t.eq_ignore_ascii_case(b"endloop") {
                                    " (a facet has exactly 3 vertices)"
                                } else {
                                    ""
                                }
                            ),
                        ))
                    }
                    None => {
                        return Err(err(
                            sec(),
                            lx.line,
                            "unexpected end of file: expected `vertex`".into(),
                        ))
                    }
                }
                let vline = lx.line;
                for v in corner.iter_mut() {
                    *v = number(&mut lx, "a vertex coordinate")?;
                    if !v.is_finite() {
                        return Err(err(
                            sec(),
                            vline,
                            format!(
                                "vertex {k} has a non-finite coordinate ({v}); STL readers \
                                 (VTK's too) refuse these"
                            ),
                        ));
                    }
                }
            }
            match lx.next() {
                Some((t, _)) if t.eq_ignore_ascii_case(b"endloop") => {}
                Some((t, l)) => {
                    return Err(err(
                        sec(),
                        l,
                        format!(
                            "expected `endloop`, found `{}` (a facet has exactly 3 vertices)",
                            show(t)
                        ),
                    ))
                }
                None => {
                    return Err(err(
                        sec(),
                        lx.line,
                        "unexpected end of file: expected `endloop`".into(),
                    ))
                }
            }
            expect("endfacet", &mut lx)?;
            builder.triangle(c).map_err(|e| err(sec(), line, e))?;
            facet += 1;
        }
    }
    let format = if solids > 1 {
        format!("STL ASCII ({solids} solids)")
    } else {
        "STL ASCII".to_string()
    };
    builder
        .finish(format, solid_name)
        .map_err(|e| ReadError::invalid(name, "facets", Location::File, e))
}

/// Writes `mesh`'s triangles as a binary STL (through [`crate::io::atomic::write_atomic`]):
/// corners as `f32`, each facet normal `normalize((B - A) x (C - A))` (zero for a degenerate
/// triangle), attribute bytes zero. Lines and points are not written (STL has none). A corner
/// that is not a finite `f32` is an error (STL readers refuse them).
pub fn write_stl(mesh: &Mesh, path: &Path) -> std::io::Result<()> {
    let n = u32::try_from(mesh.triangles.len()).map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "more than 4294967295 triangles do not fit in a binary STL",
        )
    })?;
    let p = &mesh.positions;
    if let Some(i) = mesh.triangles.iter().flatten().find(|&&i| {
        p.try_get(i as usize)
            .is_some_and(|q| q.iter().any(|v| !(*v as f32).is_finite()))
    }) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "point {i} ({:?}) has a coordinate that is not a finite f32",
                p.get(*i as usize)
            ),
        ));
    }
    if let Some(t) = mesh
        .triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= p.len()))
    {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("triangle {t:?} refers past the {} points", p.len()),
        ));
    }
    crate::io::atomic::write_atomic(path, |w| {
        let mut header = [b' '; HEADER];
        let text = b"binary STL written by meshshot";
        header[..text.len()].copy_from_slice(text);
        w.write_all(&header)?;
        w.write_all(&n.to_le_bytes())?;
        let mut rec = [0u8; FACET];
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| p.get(i as usize));
            let nrm = normalize(cross(sub(b, a), sub(c, a)));
            for (k, v) in [nrm, a, b, c].iter().enumerate() {
                for (j, x) in v.iter().enumerate() {
                    let o = 12 * k + 4 * j;
                    rec[o..o + 4].copy_from_slice(&(*x as f32).to_le_bytes());
                }
            }
            w.write_all(&rec)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(tris: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut b = header.to_vec();
        b.resize(80, b' ');
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for c in t {
                for v in c {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0, 0]);
        }
        b
    }

    #[test]
    fn merges_corners_and_drops_triangles_that_collapse() {
        // Hand-worked: 0,0,0 / 1,0,0 / 0,1,0 are points 0..2; the second triangle has two
        // equal corners (dropped, but its new point 3 stays); -0.0 merges with 0.0.
        let b = binary(
            &[
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
                [[-0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, 0.5]],
            ],
            b"test",
        );
        let s = parse_stl(&b, "t.stl").unwrap();
        assert_eq!(
            s.points,
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.5, 0.5, 0.5]
            ]
        );
        assert_eq!(s.cells.connectivity(), [0, 1, 2, 0, 2, 4]);
        assert_eq!(
            s.cells.uniform(),
            Some((crate::dataset::CellType::TRIANGLE, 3))
        );
        assert_eq!(
            (s.cells.len(), s.cells.offset(1), s.cells.offset(2)),
            (2, 3, 6)
        );
        assert_eq!(s.format, "STL binary");
    }

    #[test]
    fn binary_with_solid_header_and_count_errors() {
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let b = binary(&[tri], b"solid but binary");
        let s = parse_stl(&b, "t.stl").unwrap();
        assert_eq!((s.format.as_str(), s.points.len()), ("STL binary", 3));
        let mut short = binary(&[tri, tri], b"x");
        short.truncate(short.len() - 1);
        let e = parse_stl(&short, "t.stl").unwrap_err();
        assert_eq!(e.location, Location::Byte(80));
        assert!(e.message().contains("2 triangles") && e.message().contains("183 bytes"));
        let mut solid_short = binary(&[tri, tri], b"solid x");
        solid_short.truncate(150);
        let e = parse_stl(&solid_short, "t.stl").unwrap_err();
        assert!(e.message().contains("2 triangles"), "{e}");
    }

    #[test]
    fn ascii_errors_name_the_facet_and_line() {
        let t =
            b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
                  endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 x 0\n";
        let e = parse_stl(t, "a.stl").unwrap_err();
        assert_eq!(
            (e.section.as_str(), e.location),
            ("facet 1", Location::Line(12))
        );
        let ok =
            b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
                   endloop\nendfacet\nendsolid a\n";
        let s = parse_stl(ok, "a.stl").unwrap();
        assert_eq!((s.points.len(), s.cells.len()), (3, 1));
        assert_eq!(s.block_name, "a");
    }
}
