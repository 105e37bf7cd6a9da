//! Legacy VTK reader: the bytes of a `.vtk` file (ASCII or BINARY, versions 2.0–5.1, any of the
//! five DATASET kinds) in, its [`DataSet`] ([`parse_dataset`]) or, through [`crate::geometry`],
//! its [`Mesh`] ([`parse_vtk`]) out, or one [`ReadError`] naming file, section and place.
//!
//! # What is read
//! - The header (`# vtk DataFile Version x.y`), the title line, `ASCII` / `BINARY` (big-endian),
//!   `DATASET` `POLYDATA`, `UNSTRUCTURED_GRID`, `STRUCTURED_POINTS`, `STRUCTURED_GRID` or
//!   `RECTILINEAR_GRID`. Keywords are case-insensitive.
//! - `POINTS n type` of any numeric type.
//! - POLYDATA: `VERTICES`, `LINES`, `POLYGONS` and `TRIANGLE_STRIPS`, kept as cells (VTK's
//!   order: vertices, lines, polygons, strips; one-point vertices are `VERTEX`, two-point lines
//!   `LINE`, three-corner polygons `TRIANGLE`). Both cell layouts: classic `n size` +
//!   `count i j k ...`, and the 5.x `n_offsets n_conn` + `OFFSETS type` + `CONNECTIVITY type`
//!   arrays.
//! - `UNSTRUCTURED_GRID`: `CELLS` (either layout) + `CELL_TYPES`; every cell is kept with its
//!   type code, a `POLYHEDRON`'s face stream in [`crate::dataset::Cells::polyhedron_faces`].
//!   What is drawn is [`crate::geometry`]'s decision.
//! - Structured kinds: `DIMENSIONS` with `ORIGIN` + `SPACING`, the `X/Y/Z_COORDINATES` arrays, or
//!   `POINTS`, expanded into [`DataSet::points`].
//! - `FIELD` blocks at dataset level ([`Mesh::field_arrays`]) and inside `POINT_DATA` /
//!   `CELL_DATA`; `SCALARS` (optional component count, optional `LOOKUP_TABLE name`),
//!   `COLOR_SCALARS`, `NORMALS`, `VECTORS`, `TEXTURE_COORDINATES`, `TENSORS`, `TENSORS6`,
//!   `GLOBAL_IDS`, `PEDIGREE_IDS`; `LOOKUP_TABLE name n` sections are read and dropped;
//!   `METADATA` blocks (wherever they appear) are skipped through the next blank line.
//!
//! # Choices (where the format is loose)
//! - Types: `bit` (ASCII 0/1 tokens; BINARY packed MSB-first, `ceil(n/8)` bytes),
//!   `char`/`signed_char`, `unsigned_char`, `short`, `unsigned_short`, `int`, `unsigned_int`,
//!   `long`, `unsigned_long`, `vtktypeint8` ... `vtktypeuint64`, `float`, `double`, `vtkIdType`.
//!   In BINARY files `long` / `unsigned_long` are 8 bytes (what VTK on LP64 systems writes) and
//!   `vtkIdType` is 4 bytes: VTK's legacy writer writes `vtkIdType` arrays as `int`, and its
//!   reader reads them as `int`. String arrays are not supported (an error).
//! - ASCII values take their declared type: a `float` token is parsed as `f32` (as VTK does) and
//!   widened, a `double` as `f64`, integers must be integers in the type's range.
//!   `COLOR_SCALARS` are floats in ASCII (kept as parsed, `f64`) and bytes / 255 in BINARY.
//! - In BINARY files a block starts after the end of its header line (spaces, `\r` and one
//!   `\n` are skipped; a missing `\n` is tolerated) and anything blank after it is skipped.
//! - Cells are not judged here: polygon / strip cells with fewer than three corners, and
//!   triangles with a NaN or infinite corner coordinate, are the geometry stage's to count
//!   ([`crate::mesh::ReadStats::degenerate_cells`],
//!   [`crate::mesh::ReadStats::nonfinite_triangles`]); they are not errors.
//! - Counts are checked against the bytes left before anything is allocated.
//! - Cell lists are kept compact ([`crate::dataset::Cells`]: a list of triangles is 12 bytes a
//!   cell; classic BINARY lists are walked in place, not decoded first), and one list is moved,
//!   not copied, into the data set. A mapped file ([`read_datasets_mapped`]) has each BINARY
//!   block faulted in one call and its pages given back once the sections before the current
//!   one are decoded, so the file is never all resident.
//!
//! Errors are one line: `file: SECTION at byte N: what` (BINARY) or `file: SECTION at line N:
//! what` (ASCII and the header of any file).

use crate::dataset::{CellType, DataSet, DataSetKind};
use crate::mesh::{ArrayKind, Coords, DataArray, ScalarType, Values};
use crate::storage::try_vec;
use crate::Mesh;
use std::collections::TryReserveError;
use std::path::Path;

pub use crate::io::error::{Location, ReadError};

/// The legacy reader's errors are the library's one [`ReadError`].
pub type VtkError = ReadError;

/// Reads a legacy VTK file and draws it through the geometry stage (no check that anything is
/// drawn: [`crate::io::read_mesh`] adds that).
pub fn read_vtk_file(path: &Path) -> Result<Mesh, ReadError> {
    let bytes = crate::io::read_file_bytes(path)?;
    let set = Parser::new(&bytes, &path.display().to_string())
        .releasing(&bytes)
        .parse()?;
    Ok(crate::geometry::mesh_of(set))
}

/// Parses the bytes of a legacy VTK file into its drawn mesh; `name` is used in error messages.
pub fn parse_vtk(bytes: &[u8], name: &str) -> Result<Mesh, ReadError> {
    Ok(crate::geometry::mesh_of(parse_dataset(bytes, name)?))
}

/// Parses the bytes of a legacy VTK file into its data set, cells as the file gives them.
pub fn parse_dataset(bytes: &[u8], name: &str) -> Result<DataSet, ReadError> {
    Parser::new(bytes, name).parse()
}

/// True when the head of a file is a legacy VTK header (`# vtk DataFile Version`).
pub fn sniff(head: &[u8]) -> bool {
    let h = head.strip_prefix(&[0xef, 0xbb, 0xbf]).unwrap_or(head);
    let start = h
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(h.len());
    let words: Vec<Vec<u8>> = h[start..h.len().min(start + 64)]
        .split(|&c| is_ws(c))
        .filter(|w| !w.is_empty())
        .take(3)
        .map(|w| w.to_ascii_lowercase())
        .collect();
    words.len() >= 2 && words[0] == b"#" && words[1] == b"vtk"
}

/// The format table's entry: the file's one data set.
pub fn read_datasets(bytes: &[u8], path: &Path) -> Result<Vec<DataSet>, ReadError> {
    Ok(vec![parse_dataset(bytes, &path.display().to_string())?])
}

/// [`read_datasets`] of a file as [`crate::io::read_file_bytes`] gives it: a mapped file's
/// pages are given back to the kernel as the parser leaves them behind
/// ([`crate::io::FileBytes::release`]), so the file is not all resident at once.
pub fn read_datasets_mapped(
    bytes: &crate::io::FileBytes,
    path: &Path,
) -> Result<Vec<DataSet>, ReadError> {
    let name = path.display().to_string();
    Ok(vec![Parser::new(bytes, &name).releasing(bytes).parse()?])
}

// ---------------------------------------------------------------------------------------------
// Data types

/// A legacy VTK data type, as named in a file (the one name table; the writer uses it too).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DType {
    Bit,
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    /// `vtkIdType`: 4 bytes in BINARY files (VTK writes and reads it as `int`).
    IdType,
    F32,
    F64,
}

impl DType {
    pub(crate) fn from_name(tok: &[u8]) -> Option<DType> {
        const NAMES: &[(&str, DType)] = &[
            ("bit", DType::Bit),
            ("char", DType::I8),
            ("signed_char", DType::I8),
            ("vtktypeint8", DType::I8),
            ("unsigned_char", DType::U8),
            ("vtktypeuint8", DType::U8),
            ("short", DType::I16),
            ("vtktypeint16", DType::I16),
            ("unsigned_short", DType::U16),
            ("vtktypeuint16", DType::U16),
            ("int", DType::I32),
            ("vtktypeint32", DType::I32),
            ("unsigned_int", DType::U32),
            ("vtktypeuint32", DType::U32),
            ("long", DType::I64),
            ("long_long", DType::I64),
            ("vtktypeint64", DType::I64),
            ("unsigned_long", DType::U64),
            ("unsigned_long_long", DType::U64),
            ("vtktypeuint64", DType::U64),
            ("vtkidtype", DType::IdType),
            ("float", DType::F32),
            ("vtktypefloat32", DType::F32),
            ("double", DType::F64),
            ("vtktypefloat64", DType::F64),
        ];
        NAMES
            .iter()
            .find(|(n, _)| tok.eq_ignore_ascii_case(n.as_bytes()))
            .map(|&(_, t)| t)
    }

    /// Bytes per value in a BINARY file (`Bit` is packed, see [`DType::binary_len`]).
    fn size(self) -> usize {
        match self {
            DType::Bit | DType::I8 | DType::U8 => 1,
            DType::I16 | DType::U16 => 2,
            DType::I32 | DType::U32 | DType::IdType | DType::F32 => 4,
            DType::I64 | DType::U64 | DType::F64 => 8,
        }
    }

    fn binary_len(self, count: usize) -> Option<usize> {
        match self {
            DType::Bit => Some(count.div_ceil(8)),
            _ => count.checked_mul(self.size()),
        }
    }

    fn is_float(self) -> bool {
        matches!(self, DType::F32 | DType::F64)
    }

    /// The library's type for values of this type (`vtkIdType` values may be 64-bit in ASCII).
    pub(crate) fn scalar_type(self) -> ScalarType {
        match self {
            DType::Bit => ScalarType::Bit,
            DType::I8 => ScalarType::I8,
            DType::U8 => ScalarType::U8,
            DType::I16 => ScalarType::I16,
            DType::U16 => ScalarType::U16,
            DType::I32 => ScalarType::I32,
            DType::U32 => ScalarType::U32,
            DType::I64 | DType::IdType => ScalarType::I64,
            DType::U64 => ScalarType::U64,
            DType::F32 => ScalarType::F32,
            DType::F64 => ScalarType::F64,
        }
    }

    /// `(bits, signed)` of an integer type.
    fn int_bits(self) -> (u32, bool) {
        match self {
            DType::Bit => (1, false),
            DType::I8 => (8, true),
            DType::U8 => (8, false),
            DType::I16 => (16, true),
            DType::U16 => (16, false),
            DType::I32 => (32, true),
            DType::U32 => (32, false),
            DType::I64 | DType::IdType => (64, true),
            DType::U64 => (64, false),
            DType::F32 | DType::F64 => (0, false),
        }
    }
}

/// Decodes `count` big-endian values (`data.len() == dt.binary_len(count)`) as `f64` (cell
/// lists of the integer types other than 32-bit); the output's allocation may fail.
fn decode_be(dt: DType, data: &[u8], count: usize) -> Result<Vec<f64>, TryReserveError> {
    decode_values(dt, data, count).map(Values::into_f64_vec)
}

/// Below this many bytes an array is decoded on the calling thread.
const PAR_DECODE_BYTES: usize = 1 << 20;

/// `f` of every `n`-byte chunk of `data`, in order: in parallel (rayon, each value written in
/// place) for large arrays. Each value depends on its own bytes only, so the result is the
/// same either way. The output's allocation may fail (an error, not an abort): the room is
/// reserved first, and rayon's `collect_into_vec` writes into it without reallocating.
fn try_map_chunks<T: Send>(
    data: &[u8],
    n: usize,
    f: impl Fn(&[u8]) -> T + Sync + Send,
) -> Result<Vec<T>, TryReserveError> {
    use rayon::prelude::*;
    let mut out = try_vec(data.len() / n)?;
    if data.len() < PAR_DECODE_BYTES {
        out.extend(data.chunks_exact(n).map(f));
    } else {
        data.par_chunks_exact(n)
            .with_min_len(PAR_DECODE_BYTES / 16 / n)
            .map(f)
            .collect_into_vec(&mut out);
    }
    Ok(out)
}

#[inline(always)]
fn be_f32(c: &[u8]) -> f32 {
    f32::from_be_bytes([c[0], c[1], c[2], c[3]])
}

#[inline(always)]
fn be_f64(c: &[u8]) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(c);
    f64::from_be_bytes(a)
}

/// Decodes `count` big-endian values (`data.len() == dt.binary_len(count)`) into their storage:
/// `float` stays `f32`, every other type becomes `f64`; the output's allocation may fail.
fn decode_values(dt: DType, data: &[u8], count: usize) -> Result<Values, TryReserveError> {
    macro_rules! conv {
        ($t:ty, $n:literal) => {
            try_map_chunks(data, $n, |c| {
                let mut a = [0u8; $n];
                a.copy_from_slice(c);
                <$t>::from_be_bytes(a) as f64
            })?
        };
    }
    let small = |f: &dyn Fn(usize) -> f64| -> Result<Vec<f64>, TryReserveError> {
        let mut v = try_vec(count)?;
        v.extend((0..count).map(f));
        Ok(v)
    };
    Ok(match dt {
        DType::F32 => Values::F32(try_map_chunks(data, 4, be_f32)?),
        DType::F64 => Values::F64(try_map_chunks(data, 8, be_f64)?),
        DType::Bit => Values::F64(small(&|i| f64::from((data[i / 8] >> (7 - i % 8)) & 1))?),
        DType::I8 => Values::F64(small(&|i| f64::from(data[i] as i8))?),
        DType::U8 => Values::F64(small(&|i| f64::from(data[i]))?),
        DType::I16 => Values::F64(conv!(i16, 2)),
        DType::U16 => Values::F64(conv!(u16, 2)),
        DType::I32 | DType::IdType => Values::F64(conv!(i32, 4)),
        DType::U32 => Values::F64(conv!(u32, 4)),
        DType::I64 => Values::F64(conv!(i64, 8)),
        DType::U64 => Values::F64(conv!(u64, 8)),
    })
}

/// Decodes BINARY points straight into triples: `float` points stay `f32`, every other type
/// becomes `f64`; the output's allocation may fail.
fn decode_points(dt: DType, data: &[u8], count: usize) -> Result<Coords, TryReserveError> {
    Ok(match dt {
        DType::F32 => Coords::F32(try_map_chunks(data, 12, |c| {
            [be_f32(&c[0..4]), be_f32(&c[4..8]), be_f32(&c[8..12])]
        })?),
        DType::F64 => Coords::F64(try_map_chunks(data, 24, |c| {
            [be_f64(&c[0..8]), be_f64(&c[8..16]), be_f64(&c[16..24])]
        })?),
        _ => {
            let flat = decode_values(dt, data, count)?.into_f64_vec();
            let mut pts = try_vec(count / 3)?;
            pts.extend(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
            Coords::F64(pts)
        }
    })
}

/// An ASCII integer token: `(negative, magnitude)`.
fn parse_int(tok: &[u8]) -> Option<(bool, u64)> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: u64 = 0;
    for &c in digits {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v.checked_mul(10)?.checked_add(u64::from(d))?;
    }
    Some((neg, v))
}

/// An ASCII token as a value of type `dt` (`None` when it is not one).
fn parse_ascii(dt: DType, tok: &[u8]) -> Option<f64> {
    match dt {
        DType::F32 => std::str::from_utf8(tok)
            .ok()?
            .parse::<f32>()
            .ok()
            .map(f64::from),
        DType::F64 => std::str::from_utf8(tok).ok()?.parse::<f64>().ok(),
        DType::Bit => {
            // VTK reads a bit as an integer and stores "nonzero".
            let (_, mag) = parse_int(tok)?;
            Some(if mag != 0 { 1.0 } else { 0.0 })
        }
        _ => {
            let (neg, mag) = parse_int(tok)?;
            let (bits, signed) = dt.int_bits();
            let ok = if neg {
                mag == 0 || (signed && mag <= 1u64 << (bits - 1))
            } else if signed {
                mag < 1u64 << (bits - 1)
            } else {
                bits == 64 || mag < 1u64 << bits
            };
            if !ok {
                return None;
            }
            Some(if neg { -(mag as f64) } else { mag as f64 })
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The parser

#[inline]
fn is_ws(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)
}

/// A token for an error message: quoted, lossy, at most 40 characters.
fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(tok);
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push_str("...");
    }
    format!("'{}'", out.escape_debug())
}

/// A name as VTK writes it: `%XX` escapes decoded.
fn decode_name(tok: &[u8]) -> String {
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let mut out = Vec::with_capacity(tok.len());
    let mut i = 0;
    while i < tok.len() {
        if tok[i] == b'%' && i + 2 < tok.len() {
            if let (Some(h), Some(l)) = (hex(tok[i + 1]), hex(tok[i + 2])) {
                out.push(h * 16 + l);
                i += 3;
                continue;
            }
        }
        out.push(tok[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Where a block of values starts, so that value `i` can be located in an error.
#[derive(Debug, Clone, Copy)]
struct Block {
    start: usize,
    /// Bytes per value (BINARY).
    elem: usize,
}

/// The values of a cell list: decoded, or (classic BINARY lists) the raw big-endian `int` bytes,
/// walked in place.
enum Conn<'a> {
    Decoded(Vec<u32>),
    RawI32(&'a [u8]),
}

/// A cell list in either layout.
struct Cells<'a> {
    cells: usize,
    /// 5.x layout: `cells + 1` offsets into `conn` (checked). `None`: classic `count ids...`.
    offsets: Option<Vec<u32>>,
    conn: Conn<'a>,
    block: Block,
    /// The list is `int` (negative values wrap to >= 2^31: shown signed in messages).
    signed32: bool,
}

/// Which section a cell list comes from (POLYDATA's four lists, or CELLS with its types).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Vertices,
    Lines,
    Polygons,
    Strips,
    /// UNSTRUCTURED_GRID: the type of each cell comes from CELL_TYPES.
    Typed,
}

/// The cells read so far, kept as the file gives them: POLYDATA's four lists separately (VTK
/// orders its cells, and CELL_DATA, as vertices, lines, polygons, strips), a grid's in one list.
#[derive(Default)]
struct Builder {
    verts: crate::dataset::Cells,
    lines: crate::dataset::Cells,
    polys: crate::dataset::Cells,
    strips: crate::dataset::Cells,
    grid: crate::dataset::Cells,
    /// Cells of every kind (what CELL_DATA counts).
    total_cells: usize,
    /// Where each list (grid, verts, lines, polys, strips) first came from: its section and
    /// the start of its values, for an error in [`Builder::into_cells`].
    starts: [Option<(&'static str, usize)>; 5],
    /// Largest index of cells read before POINTS: (value, section, block), checked at the end.
    deferred: Option<(u32, &'static str, Block, bool)>,
}

/// Why [`Builder::add`] refused a cell.
enum AddError {
    /// Value `k` of the cell's list is a point index not below the limit (or, in a polyhedron's
    /// face stream, the value where the stream goes wrong).
    Index(usize),
    /// The list could not grow: no memory for it.
    Memory(TryReserveError),
}

impl Builder {
    /// Adds one cell; [`AddError::Index`]`(k)` when corner `k` is not below `limit`. Returns the
    /// largest index.
    fn add(&mut self, shape: Shape, ty: u32, pts: &[u32], limit: u32) -> Result<u32, AddError> {
        let ct = match shape {
            Shape::Vertices if pts.len() == 1 => CellType::VERTEX,
            Shape::Vertices => CellType::POLY_VERTEX,
            Shape::Lines if pts.len() == 2 => CellType::LINE,
            Shape::Lines => CellType::POLY_LINE,
            Shape::Polygons if pts.len() == 3 => CellType::TRIANGLE,
            Shape::Polygons => CellType::POLYGON,
            Shape::Strips => CellType::TRIANGLE_STRIP,
            Shape::Typed => CellType(u8::try_from(ty).unwrap_or(u8::MAX)),
        };
        if ct == CellType::POLYHEDRON {
            return self.polyhedron(pts, limit);
        }
        if let Some(k) = pts.iter().position(|&v| v >= limit) {
            return Err(AddError::Index(k));
        }
        let list = match shape {
            Shape::Vertices => &mut self.verts,
            Shape::Lines => &mut self.lines,
            Shape::Polygons => &mut self.polys,
            Shape::Strips => &mut self.strips,
            Shape::Typed => &mut self.grid,
        };
        list.try_push(ct, pts).map_err(AddError::Memory)?;
        Ok(pts.iter().copied().max().unwrap_or(0))
    }

    /// A POLYHEDRON cell: its list is a face stream `nfaces, n0, ids.., n1, ids..`; the cell's
    /// points are the distinct ids in order of first use. A malformed stream is `Err(0)`-like:
    /// the position of the bad value.
    fn polyhedron(&mut self, stream: &[u32], limit: u32) -> Result<u32, AddError> {
        let nfaces = *stream.first().ok_or(AddError::Index(0))? as usize;
        let mut faces = Vec::new();
        let mut i = 1;
        for _ in 0..nfaces {
            let n = *stream
                .get(i)
                .ok_or(AddError::Index(i.min(stream.len().saturating_sub(1))))?
                as usize;
            let ids = stream.get(i + 1..i + 1 + n).ok_or(AddError::Index(i))?;
            if let Some(k) = ids.iter().position(|&v| v >= limit) {
                return Err(AddError::Index(i + 1 + k));
            }
            faces.push(ids.to_vec());
            i += 1 + n;
        }
        if i != stream.len() {
            return Err(AddError::Index(i.min(stream.len().saturating_sub(1))));
        }
        let mut pts: Vec<u32> = Vec::new();
        for f in &faces {
            for &p in f {
                if !pts.contains(&p) {
                    pts.push(p);
                }
            }
        }
        let c = self.grid.len();
        self.grid
            .try_push(CellType::POLYHEDRON, &pts)
            .map_err(AddError::Memory)?;
        self.grid.polyhedron_faces.insert(c, faces);
        Ok(pts.iter().copied().max().unwrap_or(0))
    }

    /// Every cell in VTK's order. A file with one kind of list (the common case) has its list
    /// moved as it is; several are appended one after the other, each dropped once copied (so
    /// never two full copies of all cells). On no memory: the error's section and byte (the
    /// start of the list that could not be appended).
    fn into_cells(self) -> Result<crate::dataset::Cells, (TryReserveError, &'static str, usize)> {
        let mut out = crate::dataset::Cells::new();
        let lists = [self.grid, self.verts, self.lines, self.polys, self.strips];
        for (list, start) in lists.into_iter().zip(self.starts) {
            let (section, at) = start.unwrap_or(("CELLS", 0));
            out.try_append(list).map_err(|e| (e, section, at))?;
        }
        Ok(out)
    }
}

/// The attribute section being read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Attr {
    None,
    Point { n: usize, at: usize },
    Cell { n: usize, at: usize },
}

/// The UNSTRUCTURED_GRID cells, kept until their types are known.
struct Grid<'a> {
    cells: Cells<'a>,
    types: Option<Vec<u32>>,
}

/// What [`Parser::parse`] has gathered so far.
struct ParseState<'a> {
    /// The DATASET keyword (`POLYDATA`, ...), for messages.
    dataset: String,
    set: DataSet,
    out: Builder,
    /// Where DIMENSIONS was (structured kinds).
    dims_at: Option<usize>,
    origin: [f64; 3],
    spacing: [f64; 3],
    /// RECTILINEAR_GRID's X/Y/Z_COORDINATES.
    coords: [Vec<f64>; 3],
    points_at: Option<usize>,
    grid: Option<Grid<'a>>,
    attr: Attr,
    point_data_at: Option<(usize, usize)>,
    cell_data_at: Option<(usize, usize)>,
}

#[derive(Clone, Copy)]
struct Parser<'a> {
    b: &'a [u8],
    pos: usize,
    file: &'a str,
    binary: bool,
    /// The mapped file `b` is, whose consumed pages are given back ([`Parser::release_consumed`]).
    pages: Option<&'a crate::io::FileBytes>,
    /// Bytes before this have been given back.
    released: usize,
}

/// Consumed bytes are given back in steps of at least this (one `madvise` call each).
const RELEASE_STEP: usize = 4 << 20;

type R<T> = Result<T, VtkError>;

impl<'a> Parser<'a> {
    fn new(b: &'a [u8], file: &'a str) -> Parser<'a> {
        Parser {
            b,
            pos: 0,
            file,
            binary: false,
            pages: None,
            released: 0,
        }
    }

    /// The same parser, giving back the pages of `pages` (the bytes it parses) as it goes.
    fn releasing(self, pages: &'a crate::io::FileBytes) -> Parser<'a> {
        Parser {
            pages: Some(pages),
            ..self
        }
    }

    /// Gives the pages before `keep` (at most the current position) back to the kernel once a
    /// step's worth has been consumed: every section before has been decoded into the data set,
    /// so they are not read again unless an error message counts lines (a released page is read
    /// back from the file then).
    fn release_consumed(&mut self, keep: usize) {
        let Some(pages) = self.pages else {
            return;
        };
        let end = keep.min(self.pos);
        if end >= self.released + RELEASE_STEP {
            pages.release(self.released..end);
            self.released = end;
        }
    }

    // --- errors -------------------------------------------------------------------------------

    fn err(&self, section: &str, at: usize, message: impl Into<String>) -> VtkError {
        let at = at.min(self.b.len());
        let location = if self.binary {
            Location::Byte(at)
        } else {
            Location::Line(1 + self.b[..at].iter().filter(|&&c| c == b'\n').count())
        };
        ReadError::invalid(self.file, section, location, message)
    }

    fn eof(&self, section: &str, what: &str) -> VtkError {
        self.err(
            section,
            self.b.len(),
            format!("unexpected end of file: expected {what}"),
        )
    }

    /// Position of value `i` of a block (for ASCII, found again by counting tokens).
    fn value_pos(&self, block: Block, i: usize) -> usize {
        if self.binary {
            return block.start.saturating_add(block.elem.saturating_mul(i));
        }
        let mut p = Parser {
            pos: block.start,
            binary: false,
            ..*self
        };
        let mut last = block.start;
        for _ in 0..=i {
            match p.next_token() {
                Some((at, _)) => last = at,
                None => return self.b.len(),
            }
        }
        last
    }

    // --- tokens -------------------------------------------------------------------------------

    fn skip_ws(&mut self) {
        while self.pos < self.b.len() && is_ws(self.b[self.pos]) {
            self.pos += 1;
        }
    }

    fn next_token(&mut self) -> Option<(usize, &'a [u8])> {
        self.skip_ws();
        if self.pos >= self.b.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < self.b.len() && !is_ws(self.b[self.pos]) {
            self.pos += 1;
        }
        Some((start, &self.b[start..self.pos]))
    }

    fn peek_token(&self) -> Option<(usize, &'a [u8])> {
        let mut p = Parser { ..*self };
        p.next_token()
    }

    /// The next token if it is on the current line.
    fn peek_token_on_line(&self) -> Option<(usize, &'a [u8])> {
        let mut p = self.pos;
        while p < self.b.len() && matches!(self.b[p], b' ' | b'\t' | b'\r' | 0x0b | 0x0c) {
            p += 1;
        }
        if p >= self.b.len() || self.b[p] == b'\n' {
            return None;
        }
        self.peek_token()
    }

    fn expect_token(&mut self, section: &str, what: &str) -> R<(usize, &'a [u8])> {
        self.next_token().ok_or_else(|| self.eof(section, what))
    }

    fn expect_count(&mut self, section: &str, what: &str) -> R<usize> {
        let (at, tok) = self.expect_token(section, what)?;
        match parse_int(tok) {
            Some((false, v)) => usize::try_from(v)
                .map_err(|_| self.err(section, at, format!("{what} {} is too large", show(tok)))),
            Some((true, 0)) => Ok(0),
            Some((true, _)) => Err(self.err(
                section,
                at,
                format!("{what} cannot be negative: {}", show(tok)),
            )),
            None => Err(self.err(
                section,
                at,
                format!("expected {what} (a whole number), found {}", show(tok)),
            )),
        }
    }

    /// A number written as text (ORIGIN, SPACING: text even in BINARY files).
    fn expect_f64(&mut self, section: &str, what: &str) -> R<f64> {
        let (at, tok) = self.expect_token(section, what)?;
        std::str::from_utf8(tok)
            .ok()
            .and_then(|t| t.parse::<f64>().ok())
            .ok_or_else(|| self.err(section, at, format!("expected {what}, found {}", show(tok))))
    }

    fn expect_dtype(&mut self, section: &str) -> R<(DType, String)> {
        let (at, tok) = self.expect_token(section, "a data type")?;
        match DType::from_name(tok) {
            Some(dt) => Ok((dt, String::from_utf8_lossy(tok).into_owned())),
            None => Err(self.err(section, at, format!("unsupported data type {}", show(tok)))),
        }
    }

    fn expect_name(&mut self, section: &str) -> R<String> {
        let (_, tok) = self.expect_token(section, "a name")?;
        Ok(decode_name(tok))
    }

    /// Moves past the end of the current line.
    fn skip_line(&mut self) {
        while self.pos < self.b.len() {
            let c = self.b[self.pos];
            self.pos += 1;
            if c == b'\n' {
                break;
            }
        }
    }

    /// BINARY: moves to the first data byte (past blanks and one `\n` ending the header line).
    fn begin_binary(&mut self) {
        while self.pos < self.b.len() && matches!(self.b[self.pos], b' ' | b'\t' | b'\r') {
            self.pos += 1;
        }
        if self.pos < self.b.len() && self.b[self.pos] == b'\n' {
            self.pos += 1;
        }
    }

    /// Skips a `METADATA` block if one comes next: through the first blank line after it.
    fn skip_metadata(&mut self) {
        match self.peek_token() {
            Some((_, t)) if t.eq_ignore_ascii_case(b"metadata") => {}
            _ => return,
        }
        let _ = self.next_token();
        self.skip_line();
        while self.pos < self.b.len() {
            let start = self.pos;
            self.skip_line();
            if self.b[start..self.pos].iter().all(|&c| is_ws(c)) {
                break;
            }
        }
    }

    // --- values -------------------------------------------------------------------------------

    /// ASCII: refuses counts that cannot fit in the bytes left (before allocating).
    fn check_room_ascii(&self, section: &str, count: usize) -> R<()> {
        let rem = self.b.len() - self.pos;
        if count > rem.div_ceil(2) {
            return Err(self.err(
                section,
                self.pos,
                format!("{count} values cannot fit in the {rem} bytes left"),
            ));
        }
        Ok(())
    }

    /// BINARY: the `need` bytes of a block, checked against what is left.
    fn take_binary(&mut self, section: &str, dt: DType, count: usize) -> R<(usize, &'a [u8])> {
        self.begin_binary();
        let start = self.pos;
        let rem = self.b.len() - start;
        let need = match dt.binary_len(count) {
            Some(n) if n <= rem => n,
            Some(n) => {
                return Err(self.err(
                    section,
                    start,
                    format!("{count} values need {n} bytes, only {rem} are left"),
                ))
            }
            None => {
                return Err(self.err(
                    section,
                    start,
                    format!("{count} values need more bytes than any file holds"),
                ))
            }
        };
        self.pos += need;
        if let Some(pages) = self.pages {
            pages.prefault(start..start + need);
        }
        Ok((start, &self.b[start..start + need]))
    }

    /// The error for an output allocation the allocator refused.
    fn no_memory(&self, section: &str, at: usize, count: usize) -> VtkError {
        self.err(
            section,
            at,
            format!("not enough memory for {count} values of {section}"),
        )
    }

    /// Reads `count` values of type `dt` (COLOR_SCALARS aside): `float` values as `f32` (a
    /// BINARY file's bits, an ASCII token parsed as `f32`, as VTK does), others as `f64`.
    fn read_values(&mut self, section: &str, dt: DType, count: usize) -> R<Values> {
        if self.binary {
            let (start, data) = self.take_binary(section, dt, count)?;
            return decode_values(dt, data, count)
                .map_err(|_| self.no_memory(section, start, count));
        }
        self.check_room_ascii(section, count)?;
        if dt == DType::F32 {
            let parse = |tok: &[u8]| std::str::from_utf8(tok).ok()?.parse::<f32>().ok();
            return self
                .read_ascii(section, count, "number", parse)
                .map(Values::F32);
        }
        let kind = if dt.is_float() {
            "number"
        } else {
            "integer of its type"
        };
        self.read_ascii(section, count, kind, |tok| parse_ascii(dt, tok))
            .map(Values::F64)
    }

    /// `count` ASCII tokens parsed by `parse` (a token it refuses is "not a valid `kind`"), into
    /// a vector allocated fallibly.
    fn read_ascii<T>(
        &mut self,
        section: &str,
        count: usize,
        kind: &str,
        parse: impl Fn(&[u8]) -> Option<T>,
    ) -> R<Vec<T>> {
        let mut out = try_vec(count).map_err(|_| self.no_memory(section, self.pos, count))?;
        for i in 0..count {
            let Some((at, tok)) = self.next_token() else {
                return Err(self.err(
                    section,
                    self.b.len(),
                    format!("unexpected end of file after {i} of {count} values"),
                ));
            };
            match parse(tok) {
                Some(v) => out.push(v),
                None => {
                    return Err(self.err(
                        section,
                        at,
                        format!("value {i} of {count}: {} is not a valid {kind}", show(tok)),
                    ));
                }
            }
        }
        Ok(out)
    }

    /// Reads `count` non-negative integers (cell lists, cell types) as `u32`.
    fn read_ints(&mut self, section: &str, dt: DType, count: usize) -> R<(Vec<u32>, Block)> {
        if dt.is_float() || dt == DType::Bit {
            return Err(self.err(section, self.pos, "cell lists must have an integer type"));
        }
        if self.binary {
            let (start, data) = self.take_binary(section, dt, count)?;
            let block = Block {
                start,
                elem: dt.size(),
            };
            let out: Vec<u32> = match dt {
                // Negative values wrap to >= 2^31: out of range as counts and indices anyway.
                DType::I32 | DType::IdType => data
                    .chunks_exact(4)
                    .map(|c| i32::from_be_bytes([c[0], c[1], c[2], c[3]]) as u32)
                    .collect(),
                DType::U32 => data
                    .chunks_exact(4)
                    .map(|c| u32::from_be_bytes([c[0], c[1], c[2], c[3]]))
                    .collect(),
                _ => {
                    let vals = decode_be(dt, data, count)
                        .map_err(|_| self.no_memory(section, start, count))?;
                    let mut out = Vec::with_capacity(count);
                    for (i, v) in vals.into_iter().enumerate() {
                        if !(0.0..=f64::from(u32::MAX)).contains(&v) {
                            return Err(self.err(
                                section,
                                start + i * dt.size(),
                                format!("value {v} is out of range for a cell list"),
                            ));
                        }
                        out.push(v as u32);
                    }
                    out
                }
            };
            return Ok((out, block));
        }
        self.check_room_ascii(section, count)?;
        self.skip_ws();
        let block = Block {
            start: self.pos,
            elem: 0,
        };
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let Some((at, tok)) = self.next_token() else {
                return Err(self.err(
                    section,
                    self.b.len(),
                    format!("unexpected end of file after {i} of {count} values"),
                ));
            };
            match parse_int(tok) {
                Some((false, v)) if v <= u64::from(u32::MAX) => out.push(v as u32),
                Some((true, 0)) => out.push(0),
                _ => {
                    return Err(self.err(
                        section,
                        at,
                        format!(
                            "value {i} of {count}: {} is not a non-negative integer below 2^32",
                            show(tok)
                        ),
                    ))
                }
            }
        }
        Ok((out, block))
    }

    // --- sections -----------------------------------------------------------------------------

    /// `KEYWORD n m` and its data, in the classic or the 5.x layout.
    fn read_cells(&mut self, section: &'static str) -> R<Cells<'a>> {
        let n = self.expect_count(section, "the number of cells")?;
        let m = self.expect_count(section, "the size of the cell list")?;
        let is_offsets =
            matches!(self.peek_token(), Some((_, t)) if t.eq_ignore_ascii_case(b"offsets"));
        if !is_offsets {
            if n > m {
                return Err(self.err(
                    section,
                    self.pos,
                    format!("{n} cells cannot fit in a list of {m} values"),
                ));
            }
            let (conn, block) = if self.binary {
                let (start, data) = self.take_binary(section, DType::I32, m)?;
                (Conn::RawI32(data), Block { start, elem: 4 })
            } else {
                let (v, block) = self.read_ints(section, DType::I32, m)?;
                (Conn::Decoded(v), block)
            };
            self.skip_metadata();
            return Ok(Cells {
                cells: n,
                offsets: None,
                conn,
                block,
                signed32: true,
            });
        }
        // 5.x: OFFSETS type (n values), CONNECTIVITY type (m values).
        let _ = self.next_token();
        let (dt, _) = self.expect_dtype(section)?;
        let (offsets, oblock) = self.read_ints(section, dt, n)?;
        self.skip_metadata();
        let (at, tok) = self.expect_token(section, "CONNECTIVITY")?;
        if !tok.eq_ignore_ascii_case(b"connectivity") {
            return Err(self.err(
                section,
                at,
                format!("expected CONNECTIVITY, found {}", show(tok)),
            ));
        }
        let (dt, _) = self.expect_dtype(section)?;
        let (conn, block) = self.read_ints(section, dt, m)?;
        self.skip_metadata();
        let signed32 = matches!(dt, DType::I32 | DType::IdType);
        if n == 0 {
            if m != 0 {
                return Err(self.err(
                    section,
                    block.start,
                    format!("no offsets but {m} connectivity values"),
                ));
            }
        } else {
            if offsets[0] != 0 {
                return Err(self.err(
                    section,
                    self.value_pos(oblock, 0),
                    format!("the first offset must be 0, found {}", offsets[0]),
                ));
            }
            for i in 1..n {
                if offsets[i] < offsets[i - 1] {
                    return Err(self.err(
                        section,
                        self.value_pos(oblock, i),
                        format!(
                            "offset {i} ({}) is smaller than offset {} ({})",
                            offsets[i],
                            i - 1,
                            offsets[i - 1]
                        ),
                    ));
                }
            }
            if offsets[n - 1] as usize != m {
                return Err(self.err(
                    section,
                    self.value_pos(oblock, n - 1),
                    format!(
                        "the last offset ({}) must equal the connectivity size ({m})",
                        offsets[n - 1]
                    ),
                ));
            }
        }
        Ok(Cells {
            cells: n.saturating_sub(1),
            offsets: Some(offsets),
            conn: Conn::Decoded(conn),
            block,
            signed32,
        })
    }

    /// The error for point index `v` (value `i` of `block`) out of range.
    fn index_err(
        &self,
        section: &str,
        block: Block,
        i: usize,
        v: u32,
        signed32: bool,
        npts: Option<usize>,
    ) -> VtkError {
        let shown = if signed32 && v > i32::MAX as u32 {
            (v as i32).to_string()
        } else {
            v.to_string()
        };
        let why = match npts {
            Some(n) => format!("the file has {n} points"),
            None => "it cannot be a point index".into(),
        };
        self.err(
            section,
            self.value_pos(block, i),
            format!("point index {shown} is out of range ({why})"),
        )
    }

    /// The error for a cell list that memory cannot hold, at the start of its values.
    fn no_room(&self, section: &str, cells: &Cells, e: TryReserveError) -> VtkError {
        self.err(
            section,
            self.value_pos(cells.block, 0),
            format!("not enough memory for {} cells: {e}", cells.cells),
        )
    }

    /// Turns cells into triangles (`types` gives each cell's VTK type; `None`: all `shape`).
    /// `npts`: the number of points, when POINTS has been read (indices are checked here then,
    /// at the end otherwise).
    fn emit(
        &self,
        cells: &Cells,
        section: &'static str,
        shape: Shape,
        types: Option<&[u32]>,
        npts: Option<usize>,
        out: &mut Builder,
    ) -> R<()> {
        out.total_cells += cells.cells;
        let which = match shape {
            Shape::Typed => 0,
            Shape::Vertices => 1,
            Shape::Lines => 2,
            Shape::Polygons => 3,
            Shape::Strips => 4,
        };
        out.starts[which].get_or_insert((section, cells.block.start));
        let limit = npts.map_or(u32::MAX, |n| u32::try_from(n).unwrap_or(u32::MAX));
        let max = match (&cells.offsets, &cells.conn) {
            (Some(off), Conn::Decoded(conn)) => {
                let mut max = 0;
                for c in 0..cells.cells {
                    let (s, e) = (off[c] as usize, off[c + 1] as usize);
                    let pts = &conn[s..e];
                    match out.add(shape, types.map_or(0, |t| t[c]), pts, limit) {
                        Ok(m) => max = max.max(m),
                        Err(AddError::Index(k)) => {
                            let (b, sg) = (cells.block, cells.signed32);
                            return Err(self.index_err(section, b, s + k, pts[k], sg, npts));
                        }
                        Err(AddError::Memory(e)) => return Err(self.no_room(section, cells, e)),
                    }
                }
                max
            }
            (Some(_), Conn::RawI32(_)) => 0, // not produced by read_cells
            (None, Conn::Decoded(conn)) => self.walk_classic(
                cells,
                section,
                shape,
                types,
                npts,
                limit,
                conn.len(),
                |i| conn[i],
                out,
            )?,
            (None, Conn::RawI32(data)) => self.walk_classic(
                cells,
                section,
                shape,
                types,
                npts,
                limit,
                data.len() / 4,
                |i| {
                    let b = &data[4 * i..4 * i + 4];
                    u32::from_be_bytes([b[0], b[1], b[2], b[3]])
                },
                out,
            )?,
        };
        if npts.is_none() && out.deferred.is_none_or(|d| max > d.0) {
            out.deferred = Some((max, section, cells.block, cells.signed32));
        }
        Ok(())
    }

    /// Walks a classic `count ids...` list of `len` values (`get(i)` is value `i`). Returns the
    /// largest point index used.
    #[allow(clippy::too_many_arguments)]
    fn walk_classic(
        &self,
        cells: &Cells,
        section: &'static str,
        shape: Shape,
        types: Option<&[u32]>,
        npts: Option<usize>,
        limit: u32,
        len: usize,
        get: impl Fn(usize) -> u32,
        out: &mut Builder,
    ) -> R<u32> {
        let fast = shape == Shape::Polygons && types.is_none();
        if fast {
            // Every cell's type, its end offset (after the list's leading 0: without the `+ 1`
            // the last push doubled a 160 MB offset list at 20M triangles) and 3 corners; a
            // list too large for the memory there is is an error, not an abort.
            if let Err(e) = out.polys.try_reserve(cells.cells, 3 * cells.cells) {
                return Err(self.no_room(section, cells, e));
            }
        }
        let mut buf: Vec<u32> = Vec::new();
        let mut max = 0u32;
        let mut i = 0usize;
        for c in 0..cells.cells {
            if i >= len {
                return Err(self.err(
                    section,
                    self.value_pos(cells.block, len),
                    format!("the cell list ends after {c} of {} cells", cells.cells),
                ));
            }
            let k = get(i) as usize;
            if k > len - i - 1 {
                let shown = if cells.signed32 {
                    (get(i) as i32).to_string()
                } else {
                    k.to_string()
                };
                return Err(self.err(
                    section,
                    self.value_pos(cells.block, i),
                    format!(
                        "cell {c} has {shown} corners but only {} values are left in the list",
                        len - i - 1
                    ),
                ));
            }
            if fast && k == 3 {
                let t = [get(i + 1), get(i + 2), get(i + 3)];
                let m = t[0].max(t[1]).max(t[2]);
                if m >= limit {
                    let j = t.iter().position(|&v| v >= limit).unwrap_or(0);
                    return Err(self.index_err(
                        section,
                        cells.block,
                        i + 1 + j,
                        t[j],
                        cells.signed32,
                        npts,
                    ));
                }
                max = max.max(m);
                if let Err(e) = out.polys.try_push(CellType::TRIANGLE, &t) {
                    return Err(self.no_room(section, cells, e));
                }
            } else {
                buf.clear();
                buf.extend((i + 1..i + 1 + k).map(&get));
                match out.add(shape, types.map_or(0, |t| t[c]), &buf, limit) {
                    Ok(m) => max = max.max(m),
                    Err(AddError::Memory(e)) => return Err(self.no_room(section, cells, e)),
                    Err(AddError::Index(j)) => {
                        return Err(self.index_err(
                            section,
                            cells.block,
                            i + 1 + j,
                            buf[j],
                            cells.signed32,
                            npts,
                        ))
                    }
                }
            }
            i += 1 + k;
        }
        if i != len {
            return Err(self.err(
                section,
                self.value_pos(cells.block, i),
                format!(
                    "the {} cells use {i} values but the list has {len}",
                    cells.cells
                ),
            ));
        }
        Ok(max)
    }

    /// `FIELD name n` and its arrays.
    fn read_field(&mut self, kind_section: &str) -> R<Vec<DataArray>> {
        let section = format!("{kind_section}FIELD");
        let _name = self.expect_name(&section)?;
        let n = self.expect_count(&section, "the number of arrays")?;
        let mut arrays = Vec::new();
        for _ in 0..n {
            let (_, tok) = self.expect_token(&section, "an array name")?;
            if tok == b"NULL_ARRAY" {
                continue;
            }
            let name = decode_name(tok);
            let sec = format!("{section} array {}", name.escape_debug());
            let ncomp = self.expect_count(&sec, "the number of components")?;
            let ntuples = self.expect_count(&sec, "the number of tuples")?;
            let (dt, _) = self.expect_dtype(&sec)?;
            let count = ncomp
                .checked_mul(ntuples)
                .ok_or_else(|| self.err(&sec, self.pos, "the array size overflows"))?;
            let values = self.read_values(&sec, dt, count)?;
            self.skip_metadata();
            arrays.push(DataArray {
                name,
                kind: ArrayKind::Field,
                data_type: dt.scalar_type(),
                components: ncomp,
                values,
            });
        }
        Ok(arrays)
    }

    /// One attribute of POINT_DATA / CELL_DATA (`kw` already read, lower case), `n` tuples.
    fn read_attribute(&mut self, kw: &str, n: usize) -> R<Option<DataArray>> {
        let upper = kw.to_ascii_uppercase();
        if kw == "lookup_table" {
            let name = self.expect_name(&upper)?;
            let sec = format!("LOOKUP_TABLE {}", name.escape_debug());
            let size = self.expect_count(&sec, "the table size")?;
            let count = size
                .checked_mul(4)
                .ok_or_else(|| self.err(&sec, self.pos, "the table size overflows"))?;
            let dt = if self.binary { DType::U8 } else { DType::F32 };
            self.read_values(&sec, dt, count)?;
            return Ok(None);
        }
        let name = self.expect_name(&upper)?;
        let sec = format!("{upper} {}", name.escape_debug());
        let (kind, dt, type_name, ncomp) = match kw {
            "scalars" => {
                let (dt, tn) = self.expect_dtype(&sec)?;
                let mut ncomp = 1;
                if let Some((at, tok)) = self.peek_token_on_line() {
                    if !tok.eq_ignore_ascii_case(b"lookup_table") {
                        match parse_int(tok) {
                            Some((false, v)) if v >= 1 => {
                                let _ = self.next_token();
                                ncomp = usize::try_from(v)
                                    .map_err(|_| self.err(&sec, at, "too many components"))?;
                            }
                            _ => {
                                return Err(self.err(
                                    &sec,
                                    at,
                                    format!(
                                        "expected a component count or LOOKUP_TABLE, found {}",
                                        show(tok)
                                    ),
                                ))
                            }
                        }
                    }
                }
                if matches!(self.peek_token(), Some((_, t)) if t.eq_ignore_ascii_case(b"lookup_table"))
                {
                    let _ = self.next_token();
                    self.expect_name(&sec)?;
                } else if self.binary {
                    // VTK's reader requires the line; in a BINARY file without it the values'
                    // bytes would be taken for a keyword, so refuse rather than guess.
                    let at = self.peek_token().map_or(self.b.len(), |(at, _)| at);
                    return Err(self.err(
                        &sec,
                        at,
                        "expected a LOOKUP_TABLE line after SCALARS (VTK requires it; write \
                         `LOOKUP_TABLE default`)",
                    ));
                }
                (ArrayKind::Scalars, dt, tn, ncomp)
            }
            "color_scalars" => {
                let ncomp = self.expect_count(&sec, "the number of components")?;
                if self.binary {
                    (
                        ArrayKind::ColorScalars,
                        DType::U8,
                        "unsigned_char".into(),
                        ncomp,
                    )
                } else {
                    (ArrayKind::ColorScalars, DType::F64, "float".into(), ncomp)
                }
            }
            "normals" | "vectors" => {
                let (dt, tn) = self.expect_dtype(&sec)?;
                let kind = if kw == "normals" {
                    ArrayKind::Normals
                } else {
                    ArrayKind::Vectors
                };
                (kind, dt, tn, 3)
            }
            "texture_coordinates" => {
                let (at, _) = self.peek_token().unwrap_or((self.pos, b""));
                let dim = self.expect_count(&sec, "the dimension")?;
                if !(1..=3).contains(&dim) {
                    return Err(self.err(
                        &sec,
                        at,
                        format!("texture coordinates have 1 to 3 components, not {dim}"),
                    ));
                }
                let (dt, tn) = self.expect_dtype(&sec)?;
                (ArrayKind::Other, dt, tn, dim)
            }
            "tensors" | "tensors6" => {
                let (dt, tn) = self.expect_dtype(&sec)?;
                (
                    ArrayKind::Other,
                    dt,
                    tn,
                    if kw == "tensors" { 9 } else { 6 },
                )
            }
            _ => {
                // global_ids, pedigree_ids
                let (dt, tn) = self.expect_dtype(&sec)?;
                (ArrayKind::Other, dt, tn, 1)
            }
        };
        let count = n
            .checked_mul(ncomp)
            .ok_or_else(|| self.err(&sec, self.pos, "the array size overflows"))?;
        let mut values = self.read_values(&sec, dt, count)?;
        if kind == ArrayKind::ColorScalars && self.binary {
            // Bytes (`f64` storage): divided in place.
            for v in values.make_f64_mut() {
                *v /= 255.0;
            }
        }
        self.skip_metadata();
        Ok(Some(DataArray {
            name,
            kind,
            data_type: DType::from_name(type_name.as_bytes())
                .map_or(dt.scalar_type(), DType::scalar_type),
            components: ncomp,
            values,
        }))
    }

    /// The header: version line, title, ASCII/BINARY, DATASET type. Returns (version, type).
    fn header(&mut self) -> R<(String, String)> {
        const WANT: &str = "the first line must be `# vtk DataFile Version x.y`";
        if self.b.is_empty() {
            return Err(self.err("header", 0, format!("empty file: {WANT}")));
        }
        let end = self
            .b
            .iter()
            .position(|&c| c == b'\n')
            .unwrap_or(self.b.len());
        let line = &self.b[..end];
        let words: Vec<&[u8]> = line
            .split(|&c| is_ws(c))
            .filter(|w| !w.is_empty())
            .take(6)
            .collect();
        let ok = words.len() >= 5
            && words[0] == b"#"
            && words[1].eq_ignore_ascii_case(b"vtk")
            && words[2].eq_ignore_ascii_case(b"datafile")
            && words[3].eq_ignore_ascii_case(b"version");
        if !ok {
            return Err(self.err(
                "header",
                0,
                format!("not a legacy VTK file: {WANT}, found {}", show(line)),
            ));
        }
        let version = String::from_utf8_lossy(words[4]).into_owned();
        let major = version
            .split('.')
            .next()
            .and_then(|m| m.parse::<u32>().ok());
        match major {
            Some(1..=5) => {}
            _ => {
                return Err(self.err(
                    "header",
                    0,
                    format!(
                        "unsupported file version {} (2.0 to 5.1 are read)",
                        show(words[4])
                    ),
                ))
            }
        }
        self.pos = end;
        self.skip_line(); // the version line
        if self.pos >= self.b.len() {
            return Err(self.eof("header", "a title line"));
        }
        self.skip_line(); // the title
        let (at, tok) = self.expect_token("header", "ASCII or BINARY")?;
        if tok.eq_ignore_ascii_case(b"binary") {
            self.binary = true;
        } else if !tok.eq_ignore_ascii_case(b"ascii") {
            return Err(self.err(
                "header",
                at,
                format!("expected ASCII or BINARY, found {}", show(tok)),
            ));
        }
        let (at, tok) = self.expect_token("DATASET", "DATASET")?;
        if tok.eq_ignore_ascii_case(b"field") {
            return Err(ReadError::no_geometry(
                self.file,
                "only FIELD data (no DATASET section, so no points or cells)",
            ));
        }
        if !tok.eq_ignore_ascii_case(b"dataset") {
            return Err(self.err(
                "DATASET",
                at,
                format!("expected DATASET, found {}", show(tok)),
            ));
        }
        let (at, tok) = self.expect_token("DATASET", "a dataset type")?;
        let known = [
            "POLYDATA",
            "UNSTRUCTURED_GRID",
            "STRUCTURED_POINTS",
            "STRUCTURED_GRID",
            "RECTILINEAR_GRID",
        ];
        let ty = if let Some(k) = known
            .iter()
            .find(|k| tok.eq_ignore_ascii_case(k.as_bytes()))
        {
            *k
        } else {
            return Err(self.err(
                "DATASET",
                at,
                format!(
                    "unsupported dataset type {} (POLYDATA, UNSTRUCTURED_GRID, STRUCTURED_POINTS, \
                     STRUCTURED_GRID and RECTILINEAR_GRID are read)",
                    show(tok)
                ),
            ));
        };
        Ok((version, ty.to_string()))
    }

    /// The points of a structured data set, checked against DIMENSIONS: expanded from ORIGIN
    /// and SPACING, from the coordinate arrays, or (STRUCTURED_GRID) as read.
    fn structured_points(
        &self,
        set: &mut DataSet,
        dims_at: Option<usize>,
        origin: [f64; 3],
        spacing: [f64; 3],
        coords: [Vec<f64>; 3],
    ) -> R<()> {
        let section = set.kind.name();
        let Some(at) = dims_at else {
            return Err(self.err(section, self.b.len(), "no DIMENSIONS section"));
        };
        let [nx, ny, nz] = set.dims;
        let n = nx * ny * nz;
        match set.kind {
            DataSetKind::ImageData => {
                let mut pts: Vec<[f64; 3]> = Vec::new();
                pts.try_reserve_exact(n).map_err(|_| {
                    self.err("DIMENSIONS", at, format!("{n} points do not fit in memory"))
                })?;
                for k in 0..nz {
                    for j in 0..ny {
                        for i in 0..nx {
                            pts.push([
                                origin[0] + i as f64 * spacing[0],
                                origin[1] + j as f64 * spacing[1],
                                origin[2] + k as f64 * spacing[2],
                            ]);
                        }
                    }
                }
                set.points = Coords::F64(pts);
            }
            DataSetKind::RectilinearGrid => {
                for (axis, c) in coords.iter().enumerate() {
                    if c.len() != set.dims[axis] {
                        return Err(self.err(
                            ["X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"][axis],
                            at,
                            format!("{} coordinates for dimension {}", c.len(), set.dims[axis]),
                        ));
                    }
                }
                let mut pts: Vec<[f64; 3]> = Vec::new();
                pts.try_reserve_exact(n).map_err(|_| {
                    self.err("DIMENSIONS", at, format!("{n} points do not fit in memory"))
                })?;
                for &z in &coords[2] {
                    for &y in &coords[1] {
                        for &x in &coords[0] {
                            pts.push([x, y, z]);
                        }
                    }
                }
                set.points = Coords::F64(pts);
            }
            _ => {
                if set.points.len() != n {
                    return Err(self.err(
                        "POINTS",
                        at,
                        format!(
                            "{} points for DIMENSIONS {nx} {ny} {nz} ({n} points)",
                            set.points.len()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// DIMENSIONS, ORIGIN, SPACING and the coordinate arrays of the structured kinds.
    fn structured_section(&mut self, st: &mut ParseState<'a>, at: usize, kw: &str) -> R<()> {
        match kw {
            "dimensions" => {
                st.attr = Attr::None;
                let mut d = [0usize; 3];
                for v in &mut d {
                    *v = self.expect_count("DIMENSIONS", "a dimension")?;
                }
                if d.iter()
                    .try_fold(1usize, |a, &n| a.checked_mul(n))
                    .is_none_or(|n| n > u32::MAX as usize)
                {
                    return Err(self.err("DIMENSIONS", at, format!("{d:?} points are too many")));
                }
                st.dims_at = Some(at);
                st.set.dims = d;
            }
            "origin" => {
                st.attr = Attr::None;
                for v in &mut st.origin {
                    *v = self.expect_f64("ORIGIN", "a coordinate")?;
                }
            }
            "spacing" | "aspect_ratio" => {
                st.attr = Attr::None;
                for v in &mut st.spacing {
                    *v = self.expect_f64("SPACING", "a spacing")?;
                }
            }
            _ => {
                st.attr = Attr::None;
                let axis = (kw.as_bytes()[0] - b'x') as usize;
                let section = ["X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"][axis];
                let n = self.expect_count(section, "the number of coordinates")?;
                let (dt, _) = self.expect_dtype(section)?;
                st.coords[axis] = self.read_values(section, dt, n)?.into_f64_vec();
                self.skip_metadata();
            }
        }
        Ok(())
    }

    /// POINTS n type and its values.
    fn points_section(&mut self, st: &mut ParseState<'a>, at: usize) -> R<()> {
        st.attr = Attr::None;
        if st.points_at.is_some() {
            return Err(self.err("POINTS", at, "a second POINTS section"));
        }
        st.points_at = Some(at);
        let n = self.expect_count("POINTS", "the number of points")?;
        if u32::try_from(n).is_err() {
            return Err(self.err("POINTS", at, format!("{n} points are too many")));
        }
        let (dt, _) = self.expect_dtype("POINTS")?;
        let count = n
            .checked_mul(3)
            .ok_or_else(|| self.err("POINTS", at, "the size overflows"))?;
        st.set.points = if self.binary {
            let (start, data) = self.take_binary("POINTS", dt, count)?;
            decode_points(dt, data, count).map_err(|_| self.no_memory("POINTS", start, count))?
        } else {
            let at = self.pos;
            let values = self.read_values("POINTS", dt, count)?;
            let no_memory = |_| self.no_memory("POINTS", at, count);
            match values {
                Values::F32(v) => {
                    let mut pts = try_vec(n).map_err(no_memory)?;
                    pts.extend(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                    Coords::F32(pts)
                }
                Values::F64(v) => {
                    let mut pts = try_vec(n).map_err(no_memory)?;
                    pts.extend(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                    Coords::F64(pts)
                }
            }
        };
        self.skip_metadata();
        Ok(())
    }

    /// A POLYDATA cell list (VERTICES, LINES, POLYGONS, TRIANGLE_STRIPS).
    fn polydata_cells(&mut self, st: &mut ParseState<'a>, _at: usize, kw: &str) -> R<()> {
        st.attr = Attr::None;
        let (section, shape) = match kw {
            "polygons" => ("POLYGONS", Shape::Polygons),
            "triangle_strips" => ("TRIANGLE_STRIPS", Shape::Strips),
            "vertices" => ("VERTICES", Shape::Vertices),
            _ => ("LINES", Shape::Lines),
        };
        let cells = self.read_cells(section)?;
        let npts = st.points_at.map(|_| st.set.points.len());
        self.emit(&cells, section, shape, None, npts, &mut st.out)?;
        Ok(())
    }

    /// An UNSTRUCTURED_GRID's CELLS (kept until CELL_TYPES gives their types).
    fn grid_cells(&mut self, st: &mut ParseState<'a>, at: usize) -> R<()> {
        st.attr = Attr::None;
        if st.grid.is_some() {
            return Err(self.err("CELLS", at, "a second CELLS section"));
        }
        let cells = self.read_cells("CELLS")?;
        st.grid = Some(Grid { cells, types: None });
        Ok(())
    }

    /// An UNSTRUCTURED_GRID's CELL_TYPES.
    fn grid_types(&mut self, st: &mut ParseState<'a>, at: usize) -> R<()> {
        st.attr = Attr::None;
        let n = self.expect_count("CELL_TYPES", "the number of cells")?;
        let Some(g) = st.grid.as_mut() else {
            return Err(self.err("CELL_TYPES", at, "CELL_TYPES before CELLS"));
        };
        if g.types.is_some() {
            return Err(self.err("CELL_TYPES", at, "a second CELL_TYPES section"));
        }
        if n != g.cells.cells {
            return Err(self.err(
                "CELL_TYPES",
                at,
                format!("{n} cell types for {} cells", g.cells.cells),
            ));
        }
        let (types, _) = self.read_ints("CELL_TYPES", DType::I32, n)?;
        g.types = Some(types);
        self.skip_metadata();
        Ok(())
    }

    /// POINT_DATA n / CELL_DATA n: the attribute section that follows.
    fn data_header(&mut self, st: &mut ParseState<'a>, at: usize, kw: &str) -> R<()> {
        let point = kw == "point_data";
        let section = if point { "POINT_DATA" } else { "CELL_DATA" };
        let n = self.expect_count(section, "the number of tuples")?;
        let slot = if point {
            &mut st.point_data_at
        } else {
            &mut st.cell_data_at
        };
        match *slot {
            Some((m, _)) if m != n => {
                return Err(self.err(section, at, format!("{section} {n} after {section} {m}")))
            }
            _ => *slot = Some((n, at)),
        }
        st.attr = if point {
            Attr::Point { n, at }
        } else {
            Attr::Cell { n, at }
        };
        Ok(())
    }

    /// A FIELD block: at data set level, or inside POINT_DATA / CELL_DATA.
    fn field_section(&mut self, st: &mut ParseState<'a>, at: usize) -> R<()> {
        let (prefix, n_expected) = match st.attr {
            Attr::None => ("", None),
            Attr::Point { n, .. } => ("POINT_DATA/", Some(n)),
            Attr::Cell { n, .. } => ("CELL_DATA/", Some(n)),
        };
        let arrays = self.read_field(prefix)?;
        if let Some(n) = n_expected {
            if let Some(a) = arrays.iter().find(|a| a.components > 0 && a.tuples() != n) {
                return Err(self.err(
                    &format!("{prefix}FIELD"),
                    at,
                    format!(
                        "array {} has {} tuples, the section has {n}",
                        a.name.escape_debug(),
                        a.tuples()
                    ),
                ));
            }
        }
        match st.attr {
            Attr::None => st.set.field_arrays.extend(arrays),
            Attr::Point { .. } => st.set.point_arrays.extend(arrays),
            Attr::Cell { .. } => st.set.cell_arrays.extend(arrays),
        }
        Ok(())
    }

    /// One attribute (SCALARS, NORMALS, ...) of the current POINT_DATA / CELL_DATA.
    fn attribute_section(&mut self, st: &mut ParseState<'a>, at: usize, kw: &str) -> R<()> {
        let n = match st.attr {
            Attr::Point { n, .. } | Attr::Cell { n, .. } => n,
            Attr::None => {
                return Err(self.err(
                    &kw.to_ascii_uppercase(),
                    at,
                    "attribute data outside POINT_DATA / CELL_DATA",
                ))
            }
        };
        if let Some(a) = self.read_attribute(kw, n)? {
            match st.attr {
                Attr::Point { .. } => st.set.point_arrays.push(a),
                _ => st.set.cell_arrays.push(a),
            }
        }
        Ok(())
    }

    /// The error for a keyword that is unknown or not valid here.
    fn unknown_keyword(&self, st: &ParseState<'a>, at: usize, kw: &str, tok: &[u8]) -> ReadError {
        let section = match st.attr {
            Attr::None => st.dataset.as_str(),
            Attr::Point { .. } => "POINT_DATA",
            Attr::Cell { .. } => "CELL_DATA",
        };
        let known = [
            "polygons",
            "triangle_strips",
            "vertices",
            "lines",
            "cells",
            "cell_types",
        ];
        let msg = if known.contains(&kw) {
            format!("{} is not valid in {}", show(tok), st.dataset)
        } else {
            format!("unknown keyword {}", show(tok))
        };
        self.err(section, at, msg)
    }

    /// The checks that need the whole file: cell types, structured points, counts.
    fn finish(&mut self, mut st: ParseState<'a>) -> R<DataSet> {
        if let Some(g) = st.grid {
            let Some(types) = g.types.as_deref() else {
                return Err(self.err("CELLS", g.cells.block.start, "CELLS without CELL_TYPES"));
            };
            let npts = st.points_at.map(|_| st.set.points.len());
            self.emit(
                &g.cells,
                "CELLS",
                Shape::Typed,
                Some(types),
                npts,
                &mut st.out,
            )?;
        }

        if st.set.kind.is_structured() {
            self.structured_points(&mut st.set, st.dims_at, st.origin, st.spacing, st.coords)?;
            st.out.total_cells = st.set.cell_count();
        }
        let npts = st.set.points.len();
        if let Some((v, section, block, signed32)) = st.out.deferred {
            if v as usize >= npts {
                // Cells came before POINTS: located at the start of their list.
                let shown = if signed32 && v > i32::MAX as u32 {
                    (v as i32).to_string()
                } else {
                    v.to_string()
                };
                return Err(self.err(
                    section,
                    block.start,
                    format!("point index {shown} is out of range (the file has {npts} points)"),
                ));
            }
        }
        if let Some((n, at)) = st.point_data_at {
            if n != npts {
                return Err(self.err(
                    "POINT_DATA",
                    at,
                    format!("POINT_DATA {n} but the file has {npts} points"),
                ));
            }
        }
        if let Some((n, at)) = st.cell_data_at {
            if n != st.out.total_cells {
                return Err(self.err(
                    "CELL_DATA",
                    at,
                    format!(
                        "CELL_DATA {n} but the file has {} cells",
                        st.out.total_cells
                    ),
                ));
            }
        }

        st.set.cells = st.out.into_cells().map_err(|(e, section, at)| {
            self.err(
                section,
                at,
                format!("not enough memory to gather the cells: {e}"),
            )
        })?;
        Ok(st.set)
    }

    /// The whole file: the header, then one section at a time, then the checks of the whole.
    fn parse(mut self) -> R<DataSet> {
        let (version, dataset) = self.header()?;
        let set = DataSet {
            format: format!(
                "legacy VTK {version}, {}, {dataset}",
                if self.binary { "BINARY" } else { "ASCII" }
            ),
            kind: match dataset.as_str() {
                "POLYDATA" => DataSetKind::PolyData,
                "UNSTRUCTURED_GRID" => DataSetKind::UnstructuredGrid,
                "STRUCTURED_POINTS" => DataSetKind::ImageData,
                "STRUCTURED_GRID" => DataSetKind::StructuredGrid,
                _ => DataSetKind::RectilinearGrid,
            },
            cells: crate::dataset::Cells::new(),
            ..DataSet::default()
        };
        let mut st = ParseState {
            dataset,
            set,
            out: Builder::default(),
            dims_at: None,
            origin: [0.0; 3],
            spacing: [1.0; 3],
            coords: Default::default(),
            points_at: None,
            grid: None,
            attr: Attr::None,
            point_data_at: None,
            cell_data_at: None,
        };
        while let Some((at, tok)) = self.next_token() {
            let mut buf = [0u8; 24];
            let kw: &str = if tok.len() <= buf.len() {
                buf[..tok.len()].copy_from_slice(tok);
                buf[..tok.len()].make_ascii_lowercase();
                std::str::from_utf8(&buf[..tok.len()]).unwrap_or("")
            } else {
                ""
            };
            let kind = st.set.kind;
            let structured_keyword = match kw {
                "dimensions" => kind.is_structured(),
                "origin" | "spacing" | "aspect_ratio" => kind == DataSetKind::ImageData,
                "x_coordinates" | "y_coordinates" | "z_coordinates" => {
                    kind == DataSetKind::RectilinearGrid
                }
                _ => false,
            };
            match kw {
                _ if structured_keyword => self.structured_section(&mut st, at, kw)?,
                "points" if kind.is_structured() && kind != DataSetKind::StructuredGrid => {
                    return Err(self.err(
                        kind.name(),
                        at,
                        format!("POINTS is not valid in {}", st.dataset),
                    ));
                }
                "points" => self.points_section(&mut st, at)?,
                "polygons" | "triangle_strips" | "vertices" | "lines"
                    if kind == DataSetKind::PolyData =>
                {
                    self.polydata_cells(&mut st, at, kw)?
                }
                "cells" if kind == DataSetKind::UnstructuredGrid => self.grid_cells(&mut st, at)?,
                "cell_types" if kind == DataSetKind::UnstructuredGrid => {
                    self.grid_types(&mut st, at)?
                }
                "point_data" | "cell_data" => self.data_header(&mut st, at, kw)?,
                "field" => self.field_section(&mut st, at)?,
                "metadata" => {
                    self.pos = at;
                    self.skip_metadata();
                }
                "scalars"
                | "color_scalars"
                | "normals"
                | "vectors"
                | "texture_coordinates"
                | "tensors"
                | "tensors6"
                | "lookup_table"
                | "global_ids"
                | "pedigree_ids" => self.attribute_section(&mut st, at, kw)?,
                _ => return Err(self.unknown_keyword(&st, at, kw, tok)),
            }
            // UNSTRUCTURED_GRID's CELLS are walked (in place, BINARY) once CELL_TYPES is read:
            // kept resident until then.
            let keep = st.grid.as_ref().map_or(self.pos, |g| g.cells.block.start);
            self.release_consumed(keep);
        }
        self.finish(st)
    }
}

#[cfg(test)]
mod parallel_decode_tests {
    use super::*;

    /// Big-endian arrays above the parallel threshold decode to what each value's own bytes
    /// say, element by element (`from_be_bytes` on each chunk, independently of `try_map_chunks`).
    #[test]
    fn large_arrays_decode_value_by_value() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let bytes: Vec<u8> = (0..3 * PAR_DECODE_BYTES + 24)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 56) as u8
            })
            .collect();
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        let f32s: Vec<f64> = bytes
            .chunks_exact(4)
            .map(|c| f64::from(f32::from_be_bytes([c[0], c[1], c[2], c[3]])))
            .collect();
        assert!(same(
            &decode_be(DType::F32, &bytes, f32s.len()).unwrap(),
            &f32s
        ));
        let f64s: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_be_bytes(c.try_into().unwrap()))
            .collect();
        assert!(same(
            &decode_be(DType::F64, &bytes, f64s.len()).unwrap(),
            &f64s
        ));
        let i32s: Vec<f64> = bytes
            .chunks_exact(4)
            .map(|c| f64::from(i32::from_be_bytes(c.try_into().unwrap())))
            .collect();
        assert!(same(
            &decode_be(DType::I32, &bytes, i32s.len()).unwrap(),
            &i32s
        ));
        assert!(decode_values(DType::F32, &bytes, 4).unwrap().is_f32());
        for (dt, width) in [(DType::F32, 4), (DType::F64, 8)] {
            let flat = decode_be(dt, &bytes, bytes.len() / width).unwrap();
            let points = decode_points(dt, &bytes, bytes.len() / width).unwrap();
            assert_eq!(points.is_f32(), dt == DType::F32);
            let want: Vec<f64> = flat[..flat.len() / 3 * 3].to_vec();
            let got: Vec<f64> = points.iter().flatten().collect();
            assert!(same(&got, &want), "{dt:?} points");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ints_parse_with_ranges() {
        assert_eq!(parse_ascii(DType::U8, b"255"), Some(255.0));
        assert_eq!(parse_ascii(DType::U8, b"256"), None);
        assert_eq!(parse_ascii(DType::I8, b"-128"), Some(-128.0));
        assert_eq!(parse_ascii(DType::I8, b"-129"), None);
        assert_eq!(parse_ascii(DType::U32, b"-1"), None);
        assert_eq!(
            parse_ascii(DType::U64, b"18446744073709551615"),
            Some(u64::MAX as f64)
        );
        assert_eq!(
            parse_ascii(DType::I64, b"-9223372036854775808"),
            Some(i64::MIN as f64)
        );
        assert_eq!(parse_ascii(DType::Bit, b"7"), Some(1.0));
        assert_eq!(parse_ascii(DType::I32, b"3.0"), None);
        assert_eq!(parse_ascii(DType::F32, b"0.1"), Some(f64::from(0.1f32)));
        assert_eq!(parse_ascii(DType::F64, b"0.1"), Some(0.1));
        assert!(parse_ascii(DType::F64, b"nan").unwrap().is_nan());
    }

    #[test]
    fn names_decode() {
        assert_eq!(decode_name(b"a%20b"), "a b");
        assert_eq!(decode_name(b"100%"), "100%");
        assert_eq!(decode_name(b"%4"), "%4");
        assert_eq!(decode_name(b"x%zz"), "x%zz");
    }

    #[test]
    fn bits_unpack_msb_first() {
        assert_eq!(
            decode_be(DType::Bit, &[0b1010_0000], 3).unwrap(),
            vec![1.0, 0.0, 1.0]
        );
        assert_eq!(
            decode_values(DType::Bit, &[0b1010_0000], 3).unwrap(),
            vec![1.0, 0.0, 1.0]
        );
    }
}
