//! PLY (ascii, binary_little_endian, binary_big_endian): a file's bytes in, one PolyData
//! [`DataSet`] out (points, faces as TRIANGLE / POLYGON cells, edges as LINE cells, point and
//! cell arrays); and a mesh out as a PLY file.
//!
//! # What the reader keeps
//! - `vertex` element: `x y z` (any numeric type, kept exactly; VTK's reader rounds them to
//!   `float`) are the points; `nx ny nz` become the point
//!   array `Normals` (kind Normals); `red green blue [alpha]` become `RGB` / `RGBA` (kind
//!   ColorScalars, VTK's names): `uchar` colours keep `data_type` U8 and are stored divided by
//!   255, as the legacy VTK reader stores binary COLOR_SCALARS (the scene uses ColorScalars
//!   values as they are), float colours keep their type and values. Every other scalar property
//!   becomes a one-component point array of kind Field named after the property.
//! - `face` element: the `vertex_indices` (or `vertex_index`) list, of any integer count and
//!   index type, gives one cell per face, exactly as listed: 3 corners TRIANGLE, any other
//!   number POLYGON (fewer than 3 corners draw nothing; the geometry stage counts them). Face
//!   `red green blue` become the cell array `RGB`; other scalar face properties cell arrays.
//! - `edge` element: `vertex1 vertex2` give LINE cells (VTK's reader ignores edges). Cells are in
//!   element order; when a file has both faces and edges, face arrays hold NaN for edge cells.
//! - Every other element, and list properties other than the face indices, are skipped by
//!   their declared layout. Bytes after the last element are ignored.
//!
//! # Robustness
//! Every element count is checked against the bytes that remain (each element has a minimum
//! size: its fixed fields and list counts in binary, one character and a blank per value in
//! ascii) before anything is allocated; indices are checked against the vertex count. Errors
//! name the header line, or the element (`face 12`) and its byte offset (binary) or line.

use crate::dataset::{CellType, Cells, DataSet};
use crate::io::error::{Location, ReadError};
use crate::mesh::{ArrayKind, Coords, DataArray, ScalarType};
use crate::storage::Values as Stored;
use crate::Mesh;
use std::collections::TryReserveError;
use std::path::Path;

/// True for a PLY file's first line (`ply`).
pub fn sniff(head: &[u8]) -> bool {
    head.starts_with(b"ply\n") || head.starts_with(b"ply\r\n") || head == b"ply"
}

/// The format table's entry: the file's one data set.
pub fn read_datasets(bytes: &[u8], path: &Path) -> Result<Vec<DataSet>, ReadError> {
    Ok(vec![parse_ply(bytes, &path.display().to_string())?])
}

/// A PLY value type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(s: &str) -> Option<Ty> {
        Some(match s {
            "char" | "int8" => Ty::I8,
            "uchar" | "uint8" => Ty::U8,
            "short" | "int16" => Ty::I16,
            "ushort" | "uint16" => Ty::U16,
            "int" | "int32" => Ty::I32,
            "uint" | "uint32" => Ty::U32,
            "float" | "float32" => Ty::F32,
            "double" | "float64" => Ty::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Ty::F32 | Ty::F64)
    }

    fn scalar_type(self) -> ScalarType {
        match self {
            Ty::I8 => ScalarType::I8,
            Ty::U8 => ScalarType::U8,
            Ty::I16 => ScalarType::I16,
            Ty::U16 => ScalarType::U16,
            Ty::I32 => ScalarType::I32,
            Ty::U32 => ScalarType::U32,
            Ty::F32 => ScalarType::F32,
            Ty::F64 => ScalarType::F64,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Ty::I8 => "char",
            Ty::U8 => "uchar",
            Ty::I16 => "short",
            Ty::U16 => "ushort",
            Ty::I32 => "int",
            Ty::U32 => "uint",
            Ty::F32 => "float",
            Ty::F64 => "double",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

#[derive(Debug, Clone)]
enum PropKind {
    Scalar(Ty),
    List { count: Ty, item: Ty },
}

#[derive(Debug, Clone)]
struct Prop {
    name: String,
    kind: PropKind,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
    /// The header line that declares it.
    line: usize,
}

impl Element {
    /// The fewest bytes one element can take: its fixed fields and list counts (binary), or one
    /// character and one blank per value (ascii).
    fn min_size(&self, enc: Encoding) -> usize {
        self.props
            .iter()
            .map(|p| match (enc, &p.kind) {
                (Encoding::Ascii, _) => 2,
                (_, PropKind::Scalar(t)) => t.size(),
                (_, PropKind::List { count, .. }) => count.size(),
            })
            .sum()
    }
}

struct Header {
    encoding: Encoding,
    version: String,
    elements: Vec<Element>,
    /// Where the body starts.
    body: usize,
    /// Lines in the header (the body's first line is `lines + 1`).
    lines: usize,
}

fn parse_header(b: &[u8], name: &str) -> Result<Header, ReadError> {
    let err =
        |line: usize, msg: String| ReadError::invalid(name, "header", Location::Line(line), msg);
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut version = String::new();
    let mut elements: Vec<Element> = Vec::new();
    loop {
        line_no += 1;
        let Some(len) = b[pos..].iter().position(|&c| c == b'\n') else {
            return Err(err(
                line_no,
                "the header does not end (no `end_header` line)".into(),
            ));
        };
        let raw = &b[pos..pos + len];
        pos += len + 1;
        let text =
            std::str::from_utf8(raw).map_err(|_| err(line_no, "the header is not text".into()))?;
        let text = text.trim_end_matches('\r');
        let mut words = text.split_ascii_whitespace();
        let Some(first) = words.next() else {
            continue;
        };
        if line_no == 1 {
            if text.trim() != "ply" {
                return Err(err(1, "the first line must be `ply`".into()));
            }
            continue;
        }
        match first {
            "comment" | "obj_info" => {}
            "format" => {
                let enc = words.next().unwrap_or("");
                encoding = Some(match enc {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::LittleEndian,
                    "binary_big_endian" => Encoding::BigEndian,
                    _ => {
                        return Err(err(
                            line_no,
                            format!(
                                "unknown format `{enc}` (ascii, binary_little_endian or \
                                 binary_big_endian)"
                            ),
                        ))
                    }
                });
                version = words.next().unwrap_or("").to_string();
            }
            "element" => {
                let (Some(el), Some(count)) = (words.next(), words.next()) else {
                    return Err(err(line_no, "expected `element NAME COUNT`".into()));
                };
                let count: usize = count
                    .parse()
                    .map_err(|_| err(line_no, format!("element {el}: `{count}` is not a count")))?;
                elements.push(Element {
                    name: el.to_string(),
                    count,
                    props: Vec::new(),
                    line: line_no,
                });
            }
            "property" => {
                let Some(el) = elements.last_mut() else {
                    return Err(err(line_no, "a property before any element".into()));
                };
                let ty = |s: Option<&str>| -> Result<Ty, ReadError> {
                    let s = s.unwrap_or("");
                    Ty::parse(s).ok_or_else(|| err(line_no, format!("unknown type `{s}`")))
                };
                let t = words.next();
                let kind = if t == Some("list") {
                    let count = ty(words.next())?;
                    let item = ty(words.next())?;
                    if count.is_float() {
                        return Err(err(
                            line_no,
                            format!(
                                "a list's count type must be an integer, not {}",
                                count.name()
                            ),
                        ));
                    }
                    PropKind::List { count, item }
                } else {
                    PropKind::Scalar(ty(t)?)
                };
                let Some(pname) = words.next() else {
                    return Err(err(line_no, "a property without a name".into()));
                };
                el.props.push(Prop {
                    name: pname.to_string(),
                    kind,
                });
            }
            "end_header" => break,
            other => {
                return Err(err(
                    line_no,
                    format!("unknown header keyword `{}`", &other[..other.len().min(40)]),
                ))
            }
        }
    }
    let Some(encoding) = encoding else {
        return Err(err(line_no, "the header has no `format` line".into()));
    };
    Ok(Header {
        encoding,
        version,
        elements,
        body: pos,
        lines: line_no,
    })
}

/// A value could not be read: where and why.
type ValueError = (Location, String);

/// The body's values, one at a time, in the file's encoding.
trait Values: Sized {
    /// The next value of type `t`, as `f64` (exact for every PLY type).
    fn value(&mut self, t: Ty) -> Result<f64, ValueError>;
    /// Bytes left.
    fn remaining(&self) -> usize;
    /// Where the next value starts (for errors about a whole element).
    fn location(&mut self) -> Location;

    /// Reads a list of point indices (each below `limit`) onto `out`; returns its length.
    fn index_list(
        &mut self,
        count: Ty,
        item: Ty,
        limit: usize,
        out: &mut Vec<u32>,
    ) -> Result<usize, ValueError> {
        let n = list_count(self, count)?;
        for k in 0..n {
            let at = self.location();
            let v = self.value(item)?;
            if !(v >= 0.0 && v < limit as f64) {
                return Err((at, bad_index(k, v, limit)));
            }
            out.push(v as u32);
        }
        Ok(n)
    }

    /// [`faces_generic`]; binary readers have a faster path for the common layout.
    fn index_faces(
        &mut self,
        count_ty: Ty,
        item: Ty,
        count: usize,
        limit: usize,
        cells: &mut Cells,
    ) -> Result<(), (usize, ValueError)> {
        faces_generic(self, count_ty, item, count, limit, cells)
    }
}

/// A face's cell type: three corners a triangle, any other number a polygon.
fn face_type(n: usize) -> CellType {
    if n == 3 {
        CellType::TRIANGLE
    } else {
        CellType::POLYGON
    }
}

/// The message for a cell list that memory cannot hold.
fn no_room(count: usize, e: std::collections::TryReserveError) -> String {
    format!("not enough memory for {count} cells: {e}")
}

/// Reads `count` faces whose only property is their index list onto `cells`; errors carry the
/// face number.
fn faces_generic<V: Values>(
    src: &mut V,
    count_ty: Ty,
    item: Ty,
    count: usize,
    limit: usize,
    cells: &mut Cells,
) -> Result<(), (usize, ValueError)> {
    let mut buf = Vec::new();
    for i in 0..count {
        buf.clear();
        let at = src.location();
        src.index_list(count_ty, item, limit, &mut buf)
            .map_err(|e| (i, e))?;
        cells
            .try_push(face_type(buf.len()), &buf)
            .map_err(|e| (i, (at, no_room(count, e))))?;
    }
    Ok(())
}

fn bad_index(k: usize, v: f64, limit: usize) -> String {
    format!("corner {k} is vertex {v}, but there are {limit} vertices")
}

struct Binary<'a, const BIG: bool> {
    b: &'a [u8],
    pos: usize,
}

impl<const BIG: bool> Binary<'_, BIG> {
    #[inline]
    fn take<const N: usize>(&mut self) -> Result<[u8; N], ValueError> {
        match self.b.get(self.pos..self.pos + N) {
            Some(s) => {
                let mut a = [0u8; N];
                a.copy_from_slice(s);
                self.pos += N;
                Ok(a)
            }
            None => Err((
                Location::Byte(self.pos),
                format!(
                    "unexpected end of file ({} bytes left, a value needs {N})",
                    self.b.len() - self.pos
                ),
            )),
        }
    }
}

macro_rules! decode {
    ($self:ident, $t:ty, $n:literal) => {{
        let a = $self.take::<$n>()?;
        (if BIG {
            <$t>::from_be_bytes(a)
        } else {
            <$t>::from_le_bytes(a)
        }) as f64
    }};
}

impl<const BIG: bool> Values for Binary<'_, BIG> {
    #[inline]
    fn value(&mut self, t: Ty) -> Result<f64, ValueError> {
        Ok(match t {
            Ty::I8 => decode!(self, i8, 1),
            Ty::U8 => decode!(self, u8, 1),
            Ty::I16 => decode!(self, i16, 2),
            Ty::U16 => decode!(self, u16, 2),
            Ty::I32 => decode!(self, i32, 4),
            Ty::U32 => decode!(self, u32, 4),
            Ty::F32 => decode!(self, f32, 4),
            Ty::F64 => decode!(self, f64, 8),
        })
    }

    fn remaining(&self) -> usize {
        self.b.len() - self.pos
    }

    fn location(&mut self) -> Location {
        Location::Byte(self.pos)
    }

    /// The whole list at once: its bytes checked, then decoded in one loop per type.
    fn index_list(
        &mut self,
        count: Ty,
        item: Ty,
        limit: usize,
        out: &mut Vec<u32>,
    ) -> Result<usize, ValueError> {
        let start = self.pos;
        let n = list_count(self, count)?;
        let size = item.size();
        let bytes = n
            .checked_mul(size)
            .filter(|&b| b <= self.remaining())
            .ok_or_else(|| {
                (
                    Location::Byte(start),
                    format!(
                        "a list of {n} {}s does not fit in the {} bytes left",
                        item.name(),
                        self.remaining()
                    ),
                )
            })?;
        out.try_reserve(n)
            .map_err(|e| (Location::Byte(start), e.to_string()))?;
        let data = &self.b[self.pos..self.pos + bytes];
        let base = self.pos;
        self.pos += bytes;
        macro_rules! each {
            ($t:ty, $n:literal) => {
                for (k, c) in data.chunks_exact($n).enumerate() {
                    let mut a = [0u8; $n];
                    a.copy_from_slice(c);
                    let v = if BIG {
                        <$t>::from_be_bytes(a)
                    } else {
                        <$t>::from_le_bytes(a)
                    } as i64;
                    if v < 0 || v as u64 >= limit as u64 {
                        return Err((Location::Byte(base + k * $n), bad_index(k, v as f64, limit)));
                    }
                    out.push(v as u32);
                }
            };
        }
        match item {
            Ty::I8 => each!(i8, 1),
            Ty::U8 => each!(u8, 1),
            Ty::I16 => each!(i16, 2),
            Ty::U16 => each!(u16, 2),
            Ty::I32 => each!(i32, 4),
            Ty::U32 => each!(u32, 4),
            // Float indices are refused by the header check; decode them generically anyway.
            Ty::F32 | Ty::F64 => {
                self.pos = base;
                for k in 0..n {
                    let at = self.location();
                    let v = self.value(item)?;
                    if !(v >= 0.0 && v < limit as f64) {
                        return Err((at, bad_index(k, v, limit)));
                    }
                    out.push(v as u32);
                }
            }
        }
        Ok(n)
    }

    /// Faces with a `uchar` count and 4-byte indices (what nearly every writer uses) in one
    /// tight loop; other layouts through [`faces_generic`].
    fn index_faces(
        &mut self,
        count_ty: Ty,
        item: Ty,
        count: usize,
        limit: usize,
        cells: &mut Cells,
    ) -> Result<(), (usize, ValueError)> {
        if count_ty != Ty::U8 || !matches!(item, Ty::I32 | Ty::U32) {
            return faces_generic(self, count_ty, item, count, limit, cells);
        }
        let b = self.b;
        let mut buf: Vec<u32> = Vec::new();
        for i in 0..count {
            buf.clear();
            let at = self.pos;
            let Some(&n) = b.get(at) else {
                return Err((i, (Location::Byte(at), "unexpected end of file".into())));
            };
            let n = n as usize;
            let Some(data) = b.get(at + 1..at + 1 + 4 * n) else {
                return Err((
                    i,
                    (
                        Location::Byte(at),
                        format!(
                            "a list of {n} {}s does not fit in the {} bytes left",
                            item.name(),
                            b.len() - at - 1
                        ),
                    ),
                ));
            };
            for (k, c) in data.chunks_exact(4).enumerate() {
                let a = [c[0], c[1], c[2], c[3]];
                let v = match (item, BIG) {
                    (Ty::I32, false) => i32::from_le_bytes(a) as i64,
                    (Ty::I32, true) => i32::from_be_bytes(a) as i64,
                    (_, false) => u32::from_le_bytes(a) as i64,
                    (_, true) => u32::from_be_bytes(a) as i64,
                };
                if v < 0 || v as u64 >= limit as u64 {
                    return Err((
                        i,
                        (
                            Location::Byte(at + 1 + 4 * k),
                            bad_index(k, v as f64, limit),
                        ),
                    ));
                }
                buf.push(v as u32);
            }
            self.pos = at + 1 + 4 * n;
            cells
                .try_push(face_type(n), &buf)
                .map_err(|e| (i, (Location::Byte(at), no_room(count, e))))?;
        }
        Ok(())
    }
}

struct Ascii<'a> {
    b: &'a [u8],
    pos: usize,
    line: usize,
}

impl Ascii<'_> {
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
}

impl Values for Ascii<'_> {
    #[inline]
    fn value(&mut self, t: Ty) -> Result<f64, ValueError> {
        self.skip_blanks();
        let start = self.pos;
        while self
            .b
            .get(self.pos)
            .is_some_and(|c| !c.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        let tok = &self.b[start..self.pos];
        let at = Location::Line(self.line);
        if tok.is_empty() {
            return Err((
                at,
                format!("unexpected end of file: expected a {}", t.name()),
            ));
        }
        let bad = || {
            let shown = String::from_utf8_lossy(&tok[..tok.len().min(40)]).into_owned();
            (at, format!("`{shown}` is not a {} value", t.name()))
        };
        let s = std::str::from_utf8(tok).map_err(|_| bad())?;
        let v = match t {
            Ty::F32 => s.parse::<f32>().map_err(|_| bad())? as f64,
            Ty::F64 => s.parse::<f64>().map_err(|_| bad())?,
            _ => {
                let v: i64 = s.parse().map_err(|_| bad())?;
                let (lo, hi) = match t {
                    Ty::I8 => (i8::MIN as i64, i8::MAX as i64),
                    Ty::U8 => (0, u8::MAX as i64),
                    Ty::I16 => (i16::MIN as i64, i16::MAX as i64),
                    Ty::U16 => (0, u16::MAX as i64),
                    Ty::I32 => (i32::MIN as i64, i32::MAX as i64),
                    _ => (0, u32::MAX as i64),
                };
                if !(lo..=hi).contains(&v) {
                    return Err((at, format!("{v} is out of range for {}", t.name())));
                }
                v as f64
            }
        };
        Ok(v)
    }

    fn remaining(&self) -> usize {
        self.b.len() - self.pos
    }

    fn location(&mut self) -> Location {
        self.skip_blanks();
        Location::Line(self.line)
    }
}

/// Where a property's values go.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Dest {
    Coord(usize),
    Normal(usize),
    Color(usize),
    /// Index into the point (vertex element) or cell (face element) field arrays.
    Field(usize),
    FaceIndices,
    EdgeEnd(usize),
    Skip,
}

/// An array being filled: name, type, components and values.
struct Collect {
    name: String,
    kind: ArrayKind,
    ty: ScalarType,
    components: usize,
    divide: f64,
    values: Vec<f64>,
}

impl Collect {
    /// The array, `f32` storage for a `float` property (its values came from `f32`s, so the
    /// narrowing is exact).
    fn into_array(self) -> Result<DataArray, TryReserveError> {
        let values = if self.ty == ScalarType::F32 && self.divide == 1.0 {
            Stored::F32(narrow(&self.values, |&v| v as f32)?)
        } else {
            Stored::F64(self.values)
        };
        Ok(DataArray {
            name: self.name,
            kind: self.kind,
            data_type: self.ty,
            components: self.components,
            values,
        })
    }
}

/// `f` of every element, in a vector whose allocation may fail.
fn narrow<A, B>(v: &[A], f: impl Fn(&A) -> B) -> Result<Vec<B>, TryReserveError> {
    let mut out = crate::storage::try_vec(v.len())?;
    out.extend(v.iter().map(f));
    Ok(out)
}

/// The role of each property of a vertex or face element: the colour triple (or quadruple) when
/// `red green blue` share a colour type, then the other scalar properties as fields.
fn plan_colors(el: &Element) -> Option<(Ty, usize)> {
    let ty_of = |n: &str| {
        el.props.iter().find_map(|p| match p.kind {
            PropKind::Scalar(t) if p.name == n => Some(t),
            _ => None,
        })
    };
    let (r, g, b) = (ty_of("red")?, ty_of("green")?, ty_of("blue")?);
    if r != g || g != b || !matches!(r, Ty::U8 | Ty::F32 | Ty::F64) {
        return None;
    }
    let comps = if ty_of("alpha") == Some(r) { 4 } else { 3 };
    Some((r, comps))
}

fn try_vec<T: Clone>(n: usize, fill: T) -> Result<Vec<T>, String> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|e| e.to_string())?;
    v.resize(n, fill);
    Ok(v)
}

/// Parses a PLY file; `name` is used in errors.
pub fn parse_ply(b: &[u8], name: &str) -> Result<DataSet, ReadError> {
    let h = parse_header(b, name)?;
    let body = &b[h.body..];
    match h.encoding {
        Encoding::Ascii => read_body(
            &h,
            Ascii {
                b: body,
                pos: 0,
                line: h.lines + 1,
            },
            name,
        ),
        // Binary readers see the whole file, so that their offsets are the file's.
        Encoding::LittleEndian => read_body(&h, Binary::<false> { b, pos: h.body }, name),
        Encoding::BigEndian => read_body(&h, Binary::<true> { b, pos: h.body }, name),
    }
    .map(|mut set| {
        let enc = match h.encoding {
            Encoding::Ascii => "ascii",
            Encoding::LittleEndian => "binary_little_endian",
            Encoding::BigEndian => "binary_big_endian",
        };
        set.format = format!("PLY {enc} {}", h.version).trim_end().to_string();
        set
    })
}

fn read_body<V: Values>(h: &Header, mut src: V, name: &str) -> Result<DataSet, ReadError> {
    let head_err = |el: &Element, msg: String| {
        ReadError::invalid(name, "header", Location::Line(el.line), msg)
    };
    // The vertex count bounds every index, whichever element comes first.
    let vertex_elements: Vec<&Element> = h.elements.iter().filter(|e| e.name == "vertex").collect();
    if vertex_elements.len() > 1 {
        return Err(head_err(
            vertex_elements[1],
            "a second `vertex` element".into(),
        ));
    }
    if h.elements.iter().filter(|e| e.name == "face").count() > 1 {
        return Err(head_err(
            h.elements
                .iter()
                .filter(|e| e.name == "face")
                .nth(1)
                .unwrap_or(&h.elements[0]),
            "a second `face` element".into(),
        ));
    }
    let n_vertices = vertex_elements.first().map_or(0, |e| e.count);

    let mut points: Vec<[f64; 3]> = Vec::new();
    // Every coordinate property is `float`: the points are kept as `f32`.
    let mut points_f32 = false;
    let mut point_arrays: Vec<Collect> = Vec::new();
    let mut face_arrays: Vec<Collect> = Vec::new();
    let mut cells = Cells::new();

    for el in &h.elements {
        let min = el.min_size(h.encoding);
        let fits = el
            .count
            .checked_mul(min)
            .is_some_and(|need| need <= src.remaining().saturating_add(1));
        if !fits {
            return Err(ReadError::invalid(
                name,
                format!("element {}", el.name),
                src.location(),
                format!(
                    "{} {} elements take at least {} bytes each, but only {} bytes are left",
                    el.count,
                    el.name,
                    min,
                    src.remaining()
                ),
            ));
        }
        if min == 0 {
            continue; // no properties: nothing to read, whatever the count
        }
        let alloc =
            |e: String| ReadError::invalid(name, format!("element {}", el.name), Location::File, e);
        // Plan where each property goes.
        let mut dests = Vec::with_capacity(el.props.len());
        let mut arrays: Vec<Collect> = Vec::new();
        match el.name.as_str() {
            "vertex" => {
                for axis in ["x", "y", "z"] {
                    if !el
                        .props
                        .iter()
                        .any(|p| p.name == axis && matches!(p.kind, PropKind::Scalar(_)))
                    {
                        return Err(head_err(
                            el,
                            format!("the vertex element has no `{axis}` property"),
                        ));
                    }
                }
                points_f32 = ["x", "y", "z"].iter().all(|axis| {
                    el.props
                        .iter()
                        .filter(|p| p.name == *axis)
                        .all(|p| matches!(p.kind, PropKind::Scalar(Ty::F32)))
                });
                let colors = plan_colors(el);
                let has_normals = ["nx", "ny", "nz"].iter().all(|n| {
                    el.props
                        .iter()
                        .any(|p| p.name == *n && matches!(p.kind, PropKind::Scalar(_)))
                });
                let mut normal_ty: Option<Ty> = None;
                let mut normal_at = None;
                let mut color_at = None;
                for p in &el.props {
                    let PropKind::Scalar(t) = p.kind else {
                        dests.push(Dest::Skip);
                        continue;
                    };
                    let d = match p.name.as_str() {
                        "x" => Dest::Coord(0),
                        "y" => Dest::Coord(1),
                        "z" => Dest::Coord(2),
                        "nx" | "ny" | "nz" if has_normals => {
                            normal_ty = Some(match normal_ty {
                                None => t,
                                Some(u) if u == t => t,
                                Some(_) => Ty::F64,
                            });
                            Dest::Normal(match p.name.as_str() {
                                "nx" => 0,
                                "ny" => 1,
                                _ => 2,
                            })
                        }
                        "red" | "green" | "blue" | "alpha"
                            if colors.is_some_and(|(_, c)| c == 4 || p.name != "alpha") =>
                        {
                            Dest::Color(match p.name.as_str() {
                                "red" => 0,
                                "green" => 1,
                                "blue" => 2,
                                _ => 3,
                            })
                        }
                        _ => {
                            arrays.push(Collect {
                                name: p.name.clone(),
                                kind: ArrayKind::Field,
                                ty: t.scalar_type(),
                                components: 1,
                                divide: 1.0,
                                values: Vec::new(),
                            });
                            Dest::Field(arrays.len() - 1)
                        }
                    };
                    dests.push(d);
                }
                if let Some(t) = normal_ty {
                    arrays.push(Collect {
                        name: "Normals".into(),
                        kind: ArrayKind::Normals,
                        ty: t.scalar_type(),
                        components: 3,
                        divide: 1.0,
                        values: Vec::new(),
                    });
                    normal_at = Some(arrays.len() - 1);
                }
                if let Some((t, c)) = colors {
                    arrays.push(Collect {
                        name: if c == 4 { "RGBA" } else { "RGB" }.into(),
                        kind: ArrayKind::ColorScalars,
                        ty: t.scalar_type(),
                        components: c,
                        divide: if t == Ty::U8 { 255.0 } else { 1.0 },
                        values: Vec::new(),
                    });
                    color_at = Some(arrays.len() - 1);
                }
                for a in &mut arrays {
                    a.values = try_vec(el.count * a.components, 0.0).map_err(alloc)?;
                }
                points = try_vec(el.count, [0.0; 3]).map_err(alloc)?;
                for (i, point) in points.iter_mut().enumerate() {
                    let mut nrm = [0.0; 3];
                    let mut col = [0.0; 4];
                    for (p, d) in el.props.iter().zip(&dests) {
                        let at = |e: ValueError| {
                            ReadError::invalid(
                                name,
                                format!("vertex {i}"),
                                e.0,
                                format!("property {}: {}", p.name, e.1),
                            )
                        };
                        match (*d, &p.kind) {
                            (Dest::Coord(k), PropKind::Scalar(t)) => {
                                point[k] = src.value(*t).map_err(at)?
                            }
                            (Dest::Normal(k), PropKind::Scalar(t)) => {
                                nrm[k] = src.value(*t).map_err(at)?
                            }
                            (Dest::Color(k), PropKind::Scalar(t)) => {
                                col[k] = src.value(*t).map_err(at)?
                            }
                            (Dest::Field(j), PropKind::Scalar(t)) => {
                                arrays[j].values[i] = src.value(*t).map_err(at)?
                            }
                            _ => skip(&mut src, &p.kind).map_err(at)?,
                        }
                    }
                    if let Some(j) = normal_at {
                        arrays[j].values[3 * i..3 * i + 3].copy_from_slice(&nrm);
                    }
                    if let Some(j) = color_at {
                        let a = &mut arrays[j];
                        let c = a.components;
                        for (dst, &v) in a.values[c * i..c * i + c].iter_mut().zip(&col) {
                            *dst = if a.divide == 1.0 { v } else { v / a.divide };
                        }
                    }
                }
                point_arrays = arrays;
            }
            "face" => {
                let mut has_indices = false;
                let colors = plan_colors(el);
                let mut color_at = None;
                for p in &el.props {
                    let d = match (&p.kind, p.name.as_str()) {
                        (PropKind::List { item, .. }, "vertex_indices" | "vertex_index")
                            if !has_indices =>
                        {
                            if item.is_float() {
                                return Err(head_err(
                                    el,
                                    format!("face indices must be integers, not {}", item.name()),
                                ));
                            }
                            has_indices = true;
                            Dest::FaceIndices
                        }
                        (PropKind::Scalar(_), "red" | "green" | "blue" | "alpha")
                            if colors.is_some_and(|(_, c)| c == 4 || p.name != "alpha") =>
                        {
                            Dest::Color(match p.name.as_str() {
                                "red" => 0,
                                "green" => 1,
                                "blue" => 2,
                                _ => 3,
                            })
                        }
                        (PropKind::Scalar(t), _) => {
                            arrays.push(Collect {
                                name: p.name.clone(),
                                kind: ArrayKind::Field,
                                ty: t.scalar_type(),
                                components: 1,
                                divide: 1.0,
                                values: Vec::new(),
                            });
                            Dest::Field(arrays.len() - 1)
                        }
                        _ => Dest::Skip,
                    };
                    dests.push(d);
                }
                if !has_indices {
                    return Err(head_err(
                        el,
                        "the face element has no `vertex_indices` list".into(),
                    ));
                }
                if let Some((t, c)) = colors {
                    arrays.push(Collect {
                        name: if c == 4 { "RGBA" } else { "RGB" }.into(),
                        kind: ArrayKind::ColorScalars,
                        ty: t.scalar_type(),
                        components: c,
                        divide: if t == Ty::U8 { 255.0 } else { 1.0 },
                        values: Vec::new(),
                    });
                    color_at = Some(arrays.len() - 1);
                }
                let first = cells.len();
                if let (
                    [p @ Prop {
                        kind: PropKind::List { count, item },
                        ..
                    }],
                    true,
                ) = (&el.props[..], arrays.is_empty())
                {
                    // Only the index list: the fast path. Reserve for triangles (a hint, never
                    // more than the bytes left could hold; it grows).
                    let (count, item) = (*count, *item);
                    let hint = (3 * el.count).min(src.remaining() / item.size().max(1));
                    cells
                        .try_reserve(el.count, hint)
                        .map_err(|e| alloc(e.to_string()))?;
                    src.index_faces(count, item, el.count, n_vertices, &mut cells)
                        .map_err(|(i, e)| {
                            ReadError::invalid(
                                name,
                                format!("face {i}"),
                                e.0,
                                format!("property {}: {}", p.name, e.1),
                            )
                        })?;
                    continue;
                }
                for a in &mut arrays {
                    a.values = try_vec(first * a.components, f64::NAN).map_err(alloc)?;
                    a.values
                        .try_reserve_exact(el.count * a.components)
                        .map_err(|e| alloc(e.to_string()))?;
                }
                cells
                    .try_reserve(el.count, 0)
                    .map_err(|e| alloc(e.to_string()))?;
                let mut buf: Vec<u32> = Vec::new();
                for i in 0..el.count {
                    let mut col = [0.0; 4];
                    for (p, d) in el.props.iter().zip(&dests) {
                        let at = |e: ValueError| {
                            ReadError::invalid(
                                name,
                                format!("face {i}"),
                                e.0,
                                format!("property {}: {}", p.name, e.1),
                            )
                        };
                        match (*d, &p.kind) {
                            (Dest::FaceIndices, PropKind::List { count, item }) => {
                                let loc = src.location();
                                buf.clear();
                                src.index_list(*count, *item, n_vertices, &mut buf)
                                    .map_err(at)?;
                                cells
                                    .try_push(face_type(buf.len()), &buf)
                                    .map_err(|e| at((loc, no_room(el.count, e))))?;
                            }
                            (Dest::Color(k), PropKind::Scalar(t)) => {
                                col[k] = src.value(*t).map_err(at)?
                            }
                            (Dest::Field(j), PropKind::Scalar(t)) => {
                                let v = src.value(*t).map_err(at)?;
                                arrays[j].values.push(v);
                            }
                            _ => skip(&mut src, &p.kind).map_err(at)?,
                        }
                    }
                    if let Some(j) = color_at {
                        let a = &mut arrays[j];
                        for &v in &col[..a.components] {
                            a.values
                                .push(if a.divide == 1.0 { v } else { v / a.divide });
                        }
                    }
                }
                face_arrays = arrays;
            }
            "edge"
                if el.props.iter().any(|p| p.name == "vertex1")
                    && el.props.iter().any(|p| p.name == "vertex2") =>
            {
                for p in &el.props {
                    dests.push(match (&p.kind, p.name.as_str()) {
                        (PropKind::Scalar(t), "vertex1" | "vertex2") if !t.is_float() => {
                            Dest::EdgeEnd(if p.name == "vertex1" { 0 } else { 1 })
                        }
                        (PropKind::Scalar(t), "vertex1" | "vertex2") => {
                            return Err(head_err(
                                el,
                                format!("edge ends must be integers, not {}", t.name()),
                            ))
                        }
                        _ => Dest::Skip,
                    });
                }
                cells
                    .try_reserve(el.count, 2 * el.count)
                    .map_err(|e| alloc(e.to_string()))?;
                for i in 0..el.count {
                    let mut ends = [0u32; 2];
                    for (p, d) in el.props.iter().zip(&dests) {
                        let at = |e: ValueError| {
                            ReadError::invalid(
                                name,
                                format!("edge {i}"),
                                e.0,
                                format!("property {}: {}", p.name, e.1),
                            )
                        };
                        match (*d, &p.kind) {
                            (Dest::EdgeEnd(k), PropKind::Scalar(t)) => {
                                let loc = src.location();
                                let v = src.value(*t).map_err(at)?;
                                if !(v >= 0.0 && v < n_vertices as f64) {
                                    return Err(ReadError::invalid(
                                        name,
                                        format!("edge {i}"),
                                        loc,
                                        format!(
                                            "{} is vertex {v}, but there are {n_vertices} vertices",
                                            p.name
                                        ),
                                    ));
                                }
                                ends[k] = v as u32;
                            }
                            _ => skip(&mut src, &p.kind).map_err(at)?,
                        }
                    }
                    cells
                        .try_push(CellType::LINE, &ends)
                        .map_err(|e| alloc(e.to_string()))?;
                }
            }
            _ => {
                for i in 0..el.count {
                    for p in &el.props {
                        skip(&mut src, &p.kind).map_err(|e| {
                            ReadError::invalid(
                                name,
                                format!("{} {i}", el.name),
                                e.0,
                                format!("property {}: {}", p.name, e.1),
                            )
                        })?;
                    }
                }
            }
        }
    }
    // Face arrays: NaN for the edge cells after the faces (those before were padded already).
    let n_cells = cells.len();
    for a in &mut face_arrays {
        a.values.resize(n_cells * a.components, f64::NAN);
    }
    let no_memory = |what: &str| {
        ReadError::invalid(
            name,
            "vertex",
            Location::File,
            format!("not enough memory for the {what} as f32"),
        )
    };
    let points = if points_f32 {
        Coords::F32(narrow(&points, |p| p.map(|v| v as f32)).map_err(|_| no_memory("points"))?)
    } else {
        Coords::F64(points)
    };
    let arrays = |v: Vec<Collect>| -> Result<Vec<DataArray>, ReadError> {
        v.into_iter()
            .map(|c| {
                let what = c.name.clone();
                c.into_array().map_err(|_| no_memory(&what))
            })
            .collect()
    };
    Ok(DataSet {
        points,
        cells,
        point_arrays: arrays(point_arrays)?,
        cell_arrays: arrays(face_arrays)?,
        ..DataSet::default()
    })
}

/// A list's length (a non-negative integer that the remaining bytes can hold).
#[inline]
fn list_count<V: Values>(src: &mut V, t: Ty) -> Result<usize, ValueError> {
    let loc = src.location();
    let n = src.value(t)?;
    if n < 0.0 {
        return Err((loc, format!("a list of {n} values")));
    }
    Ok(n as usize)
}

/// Reads past one property's values.
fn skip<V: Values>(src: &mut V, kind: &PropKind) -> Result<(), ValueError> {
    match kind {
        PropKind::Scalar(t) => src.value(*t).map(|_| ()),
        PropKind::List { count, item } => {
            let n = list_count(src, *count)?;
            for _ in 0..n {
                src.value(*item)?;
            }
            Ok(())
        }
    }
}

/// The PLY type that holds an array's values.
fn ply_type(t: ScalarType) -> Ty {
    match t {
        ScalarType::I8 => Ty::I8,
        ScalarType::U8 | ScalarType::Bit => Ty::U8,
        ScalarType::I16 => Ty::I16,
        ScalarType::U16 => Ty::U16,
        ScalarType::I32 => Ty::I32,
        ScalarType::U32 => Ty::U32,
        ScalarType::F32 => Ty::F32,
        // PLY has no 64-bit integers: doubles hold them exactly up to 2^53.
        ScalarType::I64 | ScalarType::U64 | ScalarType::F64 => Ty::F64,
    }
}

/// One vertex property of the writer: its PLY type and name, and how to get point `i`'s value.
struct OutProp<'a> {
    ty: Ty,
    name: String,
    array: Option<(&'a DataArray, usize, f64)>,
    coord: usize,
}

/// Writes `mesh` as a PLY file (through [`crate::io::atomic::write_atomic`]), `binary`:
/// little-endian binary, else ascii. Points as `double x y z`; point arrays with one tuple per
/// point as properties (a 3-component Normals array as `nx ny nz`; a 3- or 4-component colour
/// array as `red green blue [alpha]`, `uchar` bytes `round(255 v)` when its type is U8, else
/// floats; other arrays one property per component, `name` or `name_k`); triangles as the
/// `face` element (`vertex_indices`, `uchar` count and `uint` indices); line segments as the
/// `edge` element. Points drawn as vertices and cell arrays are not written (PLY has no
/// element for the first; the mesh's triangles no longer match its cells one to one).
pub fn write_ply(mesh: &Mesh, path: &Path, binary: bool) -> std::io::Result<()> {
    let n = mesh.positions.len();
    let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, m);
    if mesh
        .triangles
        .iter()
        .flatten()
        .chain(mesh.lines.iter().flatten())
        .any(|&i| i as usize >= n)
    {
        return Err(bad(format!(
            "a triangle or line refers past the {n} points"
        )));
    }
    let mut props: Vec<OutProp> = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, a)| OutProp {
            ty: Ty::F64,
            name: a.to_string(),
            array: None,
            coord: k,
        })
        .collect();
    let clean = |s: &str| -> String {
        let s: String = s
            .chars()
            .map(|c| if c.is_whitespace() { '_' } else { c })
            .collect();
        if s.is_empty() {
            "array".into()
        } else {
            s
        }
    };
    let mut have_normals = false;
    let mut have_colors = false;
    for a in mesh
        .point_arrays
        .iter()
        .filter(|a| a.components > 0 && a.tuples() == n && a.values.len() == n * a.components)
    {
        if a.kind == ArrayKind::Normals && a.components == 3 && !have_normals {
            have_normals = true;
            for (k, c) in ["nx", "ny", "nz"].iter().enumerate() {
                props.push(OutProp {
                    ty: ply_type(a.data_type),
                    name: c.to_string(),
                    array: Some((a, k, 1.0)),
                    coord: 0,
                });
            }
        } else if a.kind == ArrayKind::ColorScalars
            && (a.components == 3 || a.components == 4)
            && !have_colors
        {
            have_colors = true;
            let (ty, mul) = if a.data_type == ScalarType::U8 {
                (Ty::U8, 255.0)
            } else {
                (ply_type(a.data_type), 1.0)
            };
            for (k, c) in ["red", "green", "blue", "alpha"]
                .iter()
                .take(a.components)
                .enumerate()
            {
                props.push(OutProp {
                    ty,
                    name: c.to_string(),
                    array: Some((a, k, mul)),
                    coord: 0,
                });
            }
        } else {
            for k in 0..a.components {
                let nm = if a.components == 1 {
                    clean(&a.name)
                } else {
                    format!("{}_{k}", clean(&a.name))
                };
                props.push(OutProp {
                    ty: ply_type(a.data_type),
                    name: nm,
                    array: Some((a, k, 1.0)),
                    coord: 0,
                });
            }
        }
    }
    crate::io::atomic::write_atomic(path, |w| {
        let mut head = String::from("ply\n");
        head += if binary {
            "format binary_little_endian 1.0\n"
        } else {
            "format ascii 1.0\n"
        };
        head += "comment written by meshshot\n";
        head += &format!("element vertex {n}\n");
        for p in &props {
            head += &format!("property {} {}\n", p.ty.name(), p.name);
        }
        head += &format!(
            "element face {}\nproperty list uchar uint vertex_indices\n",
            mesh.triangles.len()
        );
        if !mesh.lines.is_empty() {
            head += &format!(
                "element edge {}\nproperty uint vertex1\nproperty uint vertex2\n",
                mesh.lines.len()
            );
        }
        head += "end_header\n";
        w.write_all(head.as_bytes())?;
        let value = |p: &OutProp, i: usize| -> f64 {
            match p.array {
                None => mesh.positions.get(i)[p.coord],
                Some((a, k, mul)) => {
                    let v = a.values.get(i * a.components + k);
                    if mul == 1.0 {
                        v
                    } else {
                        (v * mul).round().clamp(0.0, 255.0)
                    }
                }
            }
        };
        if binary {
            let mut buf: Vec<u8> = Vec::with_capacity(64);
            for i in 0..n {
                buf.clear();
                for p in &props {
                    let v = value(p, i);
                    match p.ty {
                        Ty::I8 => buf.extend_from_slice(&(v as i8).to_le_bytes()),
                        Ty::U8 => buf.extend_from_slice(&(v as u8).to_le_bytes()),
                        Ty::I16 => buf.extend_from_slice(&(v as i16).to_le_bytes()),
                        Ty::U16 => buf.extend_from_slice(&(v as u16).to_le_bytes()),
                        Ty::I32 => buf.extend_from_slice(&(v as i32).to_le_bytes()),
                        Ty::U32 => buf.extend_from_slice(&(v as u32).to_le_bytes()),
                        Ty::F32 => buf.extend_from_slice(&(v as f32).to_le_bytes()),
                        Ty::F64 => buf.extend_from_slice(&v.to_le_bytes()),
                    }
                }
                w.write_all(&buf)?;
            }
            for t in &mesh.triangles {
                let mut rec = [0u8; 13];
                rec[0] = 3;
                for k in 0..3 {
                    rec[1 + 4 * k..5 + 4 * k].copy_from_slice(&t[k].to_le_bytes());
                }
                w.write_all(&rec)?;
            }
            for l in &mesh.lines {
                w.write_all(&l[0].to_le_bytes())?;
                w.write_all(&l[1].to_le_bytes())?;
            }
        } else {
            let mut line = String::new();
            for i in 0..n {
                line.clear();
                for (k, p) in props.iter().enumerate() {
                    if k > 0 {
                        line.push(' ');
                    }
                    let v = value(p, i);
                    // Shortest text that reads back as the same value of the property's type.
                    match p.ty {
                        Ty::F32 => line += &format!("{}", v as f32),
                        Ty::F64 => line += &format!("{v}"),
                        _ => line += &format!("{}", v as i64),
                    }
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
            for t in &mesh.triangles {
                writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            }
            for l in &mesh.lines {
                writeln!(w, "{} {}", l[0], l[1])?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_faces_colours_and_skipped_elements() {
        let t = b"ply\nformat ascii 1.0\ncomment c\nelement vertex 4\nproperty float x\nproperty float y\n\
property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty float q\n\
element other 2\nproperty list uchar int junk\nproperty int k\n\
element face 2\nproperty list uchar int vertex_indices\nproperty int tag\nend_header\n\
0 0 0 255 0 0 0.5\n1 0 0 0 255 0 1.5\n1 1 0 0 0 255 2.5\n0 1 0 51 51 51 3.5\n\
2 7 8 1\n0 3\n3 0 1 2 10\n4 0 1 2 3 20\n";
        let s = parse_ply(t, "t.ply").unwrap();
        assert_eq!(s.format, "PLY ascii 1.0");
        assert_eq!(s.points.get(3), [0.0, 1.0, 0.0]);
        assert_eq!(
            s.cells.types().collect::<Vec<_>>(),
            [CellType::TRIANGLE, CellType::POLYGON]
        );
        assert_eq!(s.cells.connectivity(), [0, 1, 2, 0, 1, 2, 3]);
        let rgb = s.point_arrays.iter().find(|a| a.name == "RGB").unwrap();
        assert_eq!(
            (rgb.kind, rgb.data_type, rgb.components),
            (ArrayKind::ColorScalars, ScalarType::U8, 3)
        );
        assert_eq!(rgb.values.slice(9..12), [0.2, 0.2, 0.2]);
        let q = s.point_arrays.iter().find(|a| a.name == "q").unwrap();
        assert_eq!(q.values, vec![0.5, 1.5, 2.5, 3.5]);
        assert_eq!(s.cell_arrays[0].values, vec![10.0, 20.0]);
    }

    #[test]
    fn counts_are_checked_before_allocating() {
        let t =
            b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n\
property float y\nproperty float z\nend_header\n\0\0\0\0";
        let e = parse_ply(t, "t.ply").unwrap_err();
        assert!(
            e.message()
                .contains("4000000000 vertex elements take at least 12 bytes"),
            "{e}"
        );
        let t = b"ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n\
\0\0\0\0\0\0\0\0\0\0\0\0\xff\xff\xff\xff";
        let e = parse_ply(t, "t.ply").unwrap_err();
        assert_eq!(e.section, "face 0");
        assert!(
            e.message()
                .contains("a list of 4294967295 ints does not fit"),
            "{e}"
        );
    }

    #[test]
    fn big_endian_values_and_bad_indices() {
        let mut t = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n\
property double z\nelement face 1\nproperty list uchar ushort vertex_indices\nend_header\n"
            .to_vec();
        for v in [0.1f64, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            t.extend_from_slice(&v.to_be_bytes());
        }
        t.push(3);
        for i in [0u16, 1, 2] {
            t.extend_from_slice(&i.to_be_bytes());
        }
        let s = parse_ply(&t, "t.ply").unwrap();
        assert_eq!(s.points.get(0), [0.1, 0.0, 0.0]);
        assert_eq!(s.cells.connectivity(), [0, 1, 2]);
        let n = t.len();
        t[n - 1] = 3;
        let e = parse_ply(&t, "t.ply").unwrap_err();
        // The offending index: the last two bytes of the file.
        assert_eq!(
            (e.section.as_str(), e.location),
            ("face 0", Location::Byte(n - 2))
        );
    }
}
