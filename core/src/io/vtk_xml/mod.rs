//! VTK XML reader: the bytes of a `.vti .vtr .vts .vtp .vtu` file, of a parallel summary file
//! (`.pvti .pvtr .pvts .pvtp .pvtu`) or of a `.vtm` multiblock file in, its [`DataSet`]s out
//! (one per piece or block, in order), or one [`ReadError`] naming file, section and place.
//!
//! # What is read
//! - Serial files of the five kinds: `ImageData` (`WholeExtent`, `Origin`, `Spacing` and VTK 9's
//!   `Direction`; the lattice is expanded into points, `i` fastest), `RectilinearGrid`
//!   (`Coordinates`: three arrays), `StructuredGrid` (`Points`), `PolyData` (`Verts`, `Lines`,
//!   `Polys`, `Strips`: connectivity + offsets) and `UnstructuredGrid` (connectivity, offsets,
//!   types; polyhedra in the old `faces` / `faceoffsets` layout and in VTK 9.4's
//!   `face_connectivity` / `face_offsets` / `polyhedron_to_faces` / `polyhedron_offsets`).
//! - Every `<Piece>` of a file becomes its own data set, in file order (VTK's reader would append
//!   the pieces of one file; the geometry stage does the same with blocks).
//! - Parallel summary files: each `<Piece Source="...">`, relative to the summary file's folder,
//!   is read in order and becomes its own data set (named by its `Source`). `.vtm` (and the
//!   partitioned-data-set collections, which share its layout): every `<DataSet file="...">` in
//!   document order, nested `<Block>`s flattened, its `name` attribute as
//!   [`DataSet::block_name`]. A file that refers to itself (directly or not) or nests deeper than
//!   [`MAX_NESTING`] levels is an error, and so is referring to more than [`MAX_FILES`] files in
//!   all; an error in a piece names the piece and the file that refers to it.
//! - DataArrays in `ascii`, `binary` (base64, with its header) and `appended` format (raw after
//!   the `_` marker, or base64 when `<AppendedData encoding="base64">`), at their `offset`;
//!   `header_type` `UInt32` / `UInt64`; `byte_order` `LittleEndian` / `BigEndian`; the
//!   compressors `vtkZLibDataCompressor`, `vtkLZ4DataCompressor` and `vtkLZMADataCompressor` (see
//!   [`decode`]); types `Int8` ... `UInt64`, `Float32`, `Float64` (and `vtkIdType`, `Int64` when
//!   the header is 64-bit, else `Int32`), any `NumberOfComponents`.
//! - `<PointData Scalars="a" Normals="n" Vectors="v" Tensors="t" TCoords="c">`: the named arrays
//!   get [`ArrayKind::Scalars`], `Normals`, `Vectors` or `Other`; the rest are
//!   [`ArrayKind::Field`]. The data set's `<FieldData>` arrays go to the first piece's
//!   [`DataSet::field_arrays`] (a piece's own `<FieldData>`, if any, to that piece).
//!
//! # Choices
//! - Values become `f64`: every type up to 32 bits and `Float32` converts exactly; `Int64` /
//!   `UInt64` values beyond 2^53 are rounded to the nearest `f64` (connectivity is read as
//!   integers and is exact). ASCII `Float32` tokens are parsed as `f32` and widened, as VTK does.
//! - `String`, `Bit` and unknown array types are skipped (not an error), unless the array is one
//!   the geometry needs (points, coordinates, connectivity).
//! - PolyData cells are in vtkPolyData's order — verts, lines, polys, strips — which is the order
//!   of their cell data: a vert with one point is a `VERTEX` (else `POLY_VERTEX`), a line with two
//!   a `LINE` (else `POLY_LINE`), a poly with three corners a `TRIANGLE` (else `POLYGON`; VTK
//!   itself calls four-corner polys `QUAD`, which the geometry stage draws the same way).
//! - ImageData points are computed as VTK 9.7 computes them, bit for bit: `origin + i * spacing`
//!   per axis without a direction matrix; with one, `x_r = m_r0 i + m_r1 j + m_r2 k + origin_r`
//!   where `m_rc = direction_rc * ((origin_c + spacing_c) - origin_c)` (VTK derives the spacing
//!   from its two-value coordinate arrays) and `i, j, k` are extent indices.
//! - A lattice's points are not backed by bytes in the file, so the image and rectilinear pieces
//!   of a file may have at most 2^24 points plus 1032 per byte of the file in all (what their
//!   point arrays could hold). Likewise the binary arrays of one file may decode to at most 1032
//!   bytes per byte of the file plus 64 MiB in all (appended arrays can share an offset).
//! - Point ids are checked against the piece's points. Offsets must start at or above 0, never
//!   decrease and not pass the end of the connectivity.
//!
//! Errors are one line: `file: Piece 0 / PointData / DataArray "p" at byte N: what` (binary
//! data) or `... at line N: what` (the XML text and ASCII data).

pub mod decode;
pub mod xml;

use crate::dataset::{CellType, Cells, DataSet, DataSetKind};
use crate::io::error::{Location, ReadError, ReadErrorKind};
use crate::mesh::{ArrayKind, Coords, DataArray, ScalarType};
use decode::{Base64, Compressor, Encoding, Source};
use std::borrow::Cow;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use xml::{Document, Element};

/// How deep summary and multiblock files may refer to one another.
pub const MAX_NESTING: usize = 16;

/// How many files one read may open in all (pieces and blocks, at any depth).
pub const MAX_FILES: usize = 100_000;

/// True when the head of a file is VTK XML: `<VTKFile` after an optional byte-order mark, blanks,
/// an `<?xml ...?>` declaration and comments.
pub fn sniff(head: &[u8]) -> bool {
    let mut h = head.strip_prefix(b"\xef\xbb\xbf").unwrap_or(head);
    loop {
        let start = h
            .iter()
            .position(|c| !c.is_ascii_whitespace())
            .unwrap_or(h.len());
        h = &h[start..];
        let close: &[u8] = if h.starts_with(b"<?") {
            b"?>"
        } else if h.starts_with(b"<!--") {
            b"-->"
        } else {
            return h.starts_with(b"<VTKFile");
        };
        match h.windows(close.len()).position(|w| w == close) {
            Some(p) => h = &h[p + close.len()..],
            None => return false,
        }
    }
}

/// The format table's entry: every data set of the file (pieces, blocks), in order.
pub fn read_datasets(bytes: &[u8], path: &Path) -> Result<Vec<DataSet>, ReadError> {
    let ctx = Context {
        files: Cell::new(0),
    };
    let chain = vec![std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())];
    read_nested(bytes, path, &chain, &ctx)
}

/// State shared by one read and the files it refers to.
struct Context {
    files: Cell<usize>,
}

fn read_nested(
    bytes: &[u8],
    path: &Path,
    chain: &[PathBuf],
    ctx: &Context,
) -> Result<Vec<DataSet>, ReadError> {
    let file = path.display().to_string();
    let doc = xml::parse(bytes).map_err(|e| {
        ReadError::invalid(
            &file,
            "XML",
            Location::Line(xml::line_of(bytes, e.offset)),
            e.message,
        )
    })?;
    let r = FileReader::new(bytes, &file, &doc, path)?;
    r.read(chain, ctx)
}

/// The kinds of `<VTKFile type=...>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FileType {
    Serial(DataSetKind),
    Parallel(DataSetKind),
    Composite,
}

fn file_type(name: &str) -> Option<FileType> {
    let kind = |n: &str| match n {
        "ImageData" => Some(DataSetKind::ImageData),
        "RectilinearGrid" => Some(DataSetKind::RectilinearGrid),
        "StructuredGrid" => Some(DataSetKind::StructuredGrid),
        "PolyData" => Some(DataSetKind::PolyData),
        "UnstructuredGrid" => Some(DataSetKind::UnstructuredGrid),
        _ => None,
    };
    match name {
        "vtkMultiBlockDataSet"
        | "vtkMultiPieceDataSet"
        | "vtkPartitionedDataSet"
        | "vtkPartitionedDataSetCollection" => Some(FileType::Composite),
        _ => match name.strip_prefix('P') {
            Some(rest) if kind(rest).is_some() => kind(rest).map(FileType::Parallel),
            _ => kind(name).map(FileType::Serial),
        },
    }
}

/// One file being read.
struct FileReader<'a> {
    bytes: &'a [u8],
    file: &'a str,
    doc: &'a Document,
    path: &'a Path,
    enc: Encoding,
    version: String,
    type_name: String,
    ftype: FileType,
    /// Bytes of binary data the file's arrays may still decode to, in all: appended arrays may
    /// share offsets, so without this a small file could decode one block many times.
    decoded_budget: Cell<usize>,
    /// Lattice points (not backed by bytes) the file's structured pieces may still have.
    points_budget: Cell<usize>,
}

/// The values of a data array, in their storage width, and where they are.
struct Stored {
    values: crate::storage::Values,
    location: Where,
}

/// Values of a DataArray and where they are (for later messages, e.g. a bad point id).
struct Values<T> {
    values: Vec<T>,
    location: Where,
}

/// Where an array is: its element's start in the XML text (reported as a line, computed only
/// for a message), or the file offset of its binary data.
#[derive(Debug, Clone, Copy)]
enum Where {
    Text(usize),
    Byte(usize),
}

impl<'a> FileReader<'a> {
    fn new(
        bytes: &'a [u8],
        file: &'a str,
        doc: &'a Document,
        path: &'a Path,
    ) -> Result<FileReader<'a>, ReadError> {
        let root = &doc.elements[0];
        let at = |el: &Element| Location::Line(xml::line_of(bytes, el.start));
        let bad = |m: String| ReadError::invalid(file, "VTKFile", at(root), m);
        if root.name != "VTKFile" {
            return Err(bad(format!(
                "the root element is <{}>, not <VTKFile>",
                root.name
            )));
        }
        let type_name = root
            .attr("type")
            .ok_or_else(|| bad("no type= attribute".into()))?
            .to_string();
        let ftype = file_type(&type_name).ok_or_else(|| {
            bad(format!(
                "type=\"{type_name}\" is not a data set type meshshot reads (ImageData, \
                 RectilinearGrid, StructuredGrid, PolyData, UnstructuredGrid, their parallel \
                 P... summaries, vtkMultiBlockDataSet)"
            ))
        })?;
        let big_endian = match root.attr("byte_order") {
            None | Some("LittleEndian") => false,
            Some("BigEndian") => true,
            Some(o) => {
                return Err(bad(format!(
                    "byte_order=\"{o}\" is neither LittleEndian nor BigEndian"
                )))
            }
        };
        let header_u64 = match root.attr("header_type") {
            None | Some("UInt32") => false,
            Some("UInt64") => true,
            Some(h) => {
                return Err(bad(format!(
                    "header_type=\"{h}\" is neither UInt32 nor UInt64"
                )))
            }
        };
        let compressor = match root.attr("compressor") {
            None | Some("") => None,
            Some(c) => Some(Compressor::from_name(c).ok_or_else(|| {
                bad(format!(
                    "compressor=\"{c}\" is not one meshshot reads (vtkZLibDataCompressor, \
                     vtkLZ4DataCompressor, vtkLZMADataCompressor)"
                ))
            })?),
        };
        Ok(FileReader {
            bytes,
            file,
            doc,
            path,
            enc: Encoding {
                header_u64,
                big_endian,
                compressor,
            },
            version: root.attr("version").unwrap_or("0.1").to_string(),
            type_name,
            ftype,
            decoded_budget: Cell::new(bytes.len().saturating_mul(1032).saturating_add(1 << 26)),
            points_budget: Cell::new(bytes.len().saturating_mul(1032).saturating_add(1 << 24)),
        })
    }

    fn el(&self, i: usize) -> &'a Element {
        &self.doc.elements[i]
    }

    fn children<'s>(
        &'s self,
        el: &'a Element,
        name: &'s str,
    ) -> impl Iterator<Item = &'a Element> + 's {
        let doc: &'a Document = self.doc;
        el.children
            .iter()
            .map(move |&c| &doc.elements[c])
            .filter(move |c| c.name == name)
    }

    fn child(&self, el: &'a Element, name: &str) -> Option<&'a Element> {
        self.children(el, name).next()
    }

    fn line(&self, el: &Element) -> Location {
        Location::Line(xml::line_of(self.bytes, el.start))
    }

    fn loc(&self, w: Where) -> Location {
        match w {
            Where::Text(offset) => Location::Line(xml::line_of(self.bytes, offset)),
            Where::Byte(offset) => Location::Byte(offset),
        }
    }

    fn invalid(&self, section: &str, location: Location, message: impl Into<String>) -> ReadError {
        ReadError::invalid(self.file, section, location, message)
    }

    fn at_el(&self, section: &str, el: &Element, message: impl Into<String>) -> ReadError {
        self.invalid(section, self.line(el), message)
    }

    /// An attribute of non-negative integers (`Extent`, `NumberOfPoints`, ...).
    fn attr_usize(
        &self,
        el: &Element,
        name: &str,
        section: &str,
    ) -> Result<Option<usize>, ReadError> {
        let Some(v) = el.attr(name) else {
            return Ok(None);
        };
        v.trim()
            .parse::<usize>()
            .map(Some)
            .map_err(|_| self.at_el(section, el, format!("{name}=\"{v}\" is not a count")))
    }

    /// An attribute of `n` numbers.
    fn attr_numbers<T: std::str::FromStr>(
        &self,
        el: &Element,
        name: &str,
        n: usize,
        section: &str,
    ) -> Result<Option<Vec<T>>, ReadError> {
        let Some(v) = el.attr(name) else {
            return Ok(None);
        };
        let parsed: Option<Vec<T>> = v.split_ascii_whitespace().map(|t| t.parse().ok()).collect();
        match parsed {
            Some(p) if p.len() == n => Ok(Some(p)),
            _ => Err(self.at_el(section, el, format!("{name}=\"{v}\" is not {n} numbers"))),
        }
    }

    /// `VTK XML 1.0 UnstructuredGrid, appended raw, zlib`.
    fn format_name(&self) -> String {
        let mut formats: Vec<&str> = Vec::new();
        let mut binary = false;
        for el in &self.doc.elements {
            if el.name != "DataArray" {
                continue;
            }
            let f = match el.attr("format") {
                Some("ascii") => "ascii",
                Some("binary") => "binary",
                Some("appended") => match self.doc.appended {
                    Some(a) if a.base64 => "appended base64",
                    _ => "appended raw",
                },
                _ => continue,
            };
            binary |= f != "ascii";
            if !formats.contains(&f) {
                formats.push(f);
            }
        }
        let mut s = format!("VTK XML {} {}", self.version, self.type_name);
        if !formats.is_empty() {
            s.push_str(", ");
            s.push_str(&formats.join(" + "));
        }
        if let (true, Some(c)) = (binary, self.enc.compressor) {
            s.push_str(", ");
            s.push_str(c.short_name());
        }
        if self.enc.big_endian && binary {
            s.push_str(", big-endian");
        }
        s
    }

    fn read(&self, chain: &[PathBuf], ctx: &Context) -> Result<Vec<DataSet>, ReadError> {
        let root = self.el(0);
        let Some(main) = self.child(root, &self.type_name) else {
            return Err(self.at_el(
                "VTKFile",
                root,
                format!("no <{}> element inside <VTKFile>", self.type_name),
            ));
        };
        match self.ftype {
            FileType::Serial(kind) => self.read_serial(kind, main),
            FileType::Parallel(_) => self.read_summary(main, chain, ctx),
            FileType::Composite => self.read_composite(main, chain, ctx),
        }
    }

    // -----------------------------------------------------------------------------------------
    // Serial files

    fn read_serial(&self, kind: DataSetKind, main: &'a Element) -> Result<Vec<DataSet>, ReadError> {
        let format = self.format_name();
        let field_arrays = match self.child(main, "FieldData") {
            Some(fd) => self.field_arrays(fd, "FieldData")?,
            None => Vec::new(),
        };
        let mut out = Vec::new();
        for (p, piece) in self.children(main, "Piece").enumerate() {
            let section = format!("Piece {p}");
            let mut set = match kind {
                DataSetKind::PolyData | DataSetKind::UnstructuredGrid => {
                    self.explicit_piece(kind, piece, &section)?
                }
                _ => self.structured_piece(kind, main, piece, &section)?,
            };
            set.format = format.clone();
            if p == 0 {
                set.field_arrays = field_arrays.clone();
            }
            if let Some(fd) = self.child(piece, "FieldData") {
                set.field_arrays
                    .extend(self.field_arrays(fd, &format!("{section} / FieldData"))?);
            }
            let n_points = set.points.len();
            let n_cells = set.cell_count();
            if let Some(pd) = self.child(piece, "PointData") {
                set.point_arrays =
                    self.attribute_arrays(pd, &format!("{section} / PointData"), n_points)?;
            }
            if let Some(cd) = self.child(piece, "CellData") {
                set.cell_arrays =
                    self.attribute_arrays(cd, &format!("{section} / CellData"), n_cells)?;
            }
            out.push(set);
        }
        Ok(out)
    }

    fn count_attr(&self, el: &Element, name: &str, section: &str) -> Result<usize, ReadError> {
        Ok(self.attr_usize(el, name, section)?.unwrap_or(0))
    }

    /// The one DataArray of `el` (the first with a type), e.g. of `<Points>`.
    fn points(&self, piece: &'a Element, n: usize, section: &str) -> Result<Coords, ReadError> {
        let section = format!("{section} / Points");
        let Some(pts) = self.child(piece, "Points") else {
            if n == 0 {
                return Ok(Coords::new());
            }
            return Err(self.at_el(&section, piece, format!("{n} points but no <Points>")));
        };
        let Some(arr) = self.child(pts, "DataArray") else {
            if n == 0 {
                return Ok(Coords::new());
            }
            return Err(self.at_el(&section, pts, "no <DataArray> in <Points>"));
        };
        let head = self.head(arr, &section)?;
        let section = format!("{section} / DataArray \"{}\"", head.name);
        let Some(ty) = head.ty else {
            return Err(self.at_el(
                &section,
                arr,
                format!("points of type {} cannot be read", head.type_name),
            ));
        };
        if head.components != 3 {
            return Err(self.at_el(
                &section,
                arr,
                format!("points have {} components, not 3", head.components),
            ));
        }
        let count = n
            .checked_mul(3)
            .ok_or_else(|| self.at_el(&section, arr, "too many points"))?;
        let v = self.array_values(arr, &section, ty, Some(count))?;
        let no_memory = |_| {
            self.invalid(
                &section,
                self.loc(v.location),
                format!("not enough memory for {count} values of {section}"),
            )
        };
        Ok(crate::with_values!(&v.values, |flat| {
            let mut pts = crate::storage::try_vec(n).map_err(no_memory)?;
            pts.extend(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
            Coords::from(pts)
        }))
    }

    fn explicit_piece(
        &self,
        kind: DataSetKind,
        piece: &'a Element,
        section: &str,
    ) -> Result<DataSet, ReadError> {
        let n_points = self.count_attr(piece, "NumberOfPoints", section)?;
        let points = self.points(piece, n_points, section)?;
        let mut cells = Cells::new();
        if kind == DataSetKind::PolyData {
            let parts: [(&str, &str, CellTypeOf); 4] = [
                ("Verts", "NumberOfVerts", |n| {
                    if n == 1 {
                        CellType::VERTEX
                    } else {
                        CellType::POLY_VERTEX
                    }
                }),
                ("Lines", "NumberOfLines", |n| {
                    if n == 2 {
                        CellType::LINE
                    } else {
                        CellType::POLY_LINE
                    }
                }),
                ("Polys", "NumberOfPolys", |n| {
                    if n == 3 {
                        CellType::TRIANGLE
                    } else {
                        CellType::POLYGON
                    }
                }),
                ("Strips", "NumberOfStrips", |_| CellType::TRIANGLE_STRIP),
            ];
            for (tag, attr, type_of) in parts {
                let n = self.count_attr(piece, attr, section)?;
                if n == 0 {
                    continue;
                }
                let sec = format!("{section} / {tag}");
                let Some(el) = self.child(piece, tag) else {
                    return Err(self.at_el(&sec, piece, format!("{attr}=\"{n}\" but no <{tag}>")));
                };
                let (conn, offs) = self.conn_offsets(el, &sec, n, n_points)?;
                let no_room = |e: std::collections::TryReserveError| {
                    self.at_el(&sec, el, format!("not enough memory for {n} cells: {e}"))
                };
                let used = offs.last().copied().unwrap_or(0);
                cells.try_reserve(n, used).map_err(no_room)?;
                let mut start = 0;
                for &end in &offs {
                    let pts = &conn[start..end];
                    cells.try_push(type_of(pts.len()), pts).map_err(no_room)?;
                    start = end;
                }
            }
        } else {
            let n = self.count_attr(piece, "NumberOfCells", section)?;
            if n > 0 {
                let sec = format!("{section} / Cells");
                let Some(el) = self.child(piece, "Cells") else {
                    return Err(self.at_el(
                        &sec,
                        piece,
                        format!("NumberOfCells=\"{n}\" but no <Cells>"),
                    ));
                };
                let (conn, offs) = self.conn_offsets(el, &sec, n, n_points)?;
                let (tarr, tsec) = self.named_array(el, "types", &sec)?;
                let t = self.array_i64(tarr, &tsec)?;
                if t.values.len() != n {
                    return Err(self.invalid(
                        &tsec,
                        self.loc(t.location),
                        format!("{} cell types for {n} cells", t.values.len()),
                    ));
                }
                let mut types = Vec::new();
                types.try_reserve_exact(n).map_err(|e| {
                    self.at_el(&sec, el, format!("not enough memory for {n} cells: {e}"))
                })?;
                for (c, &v) in t.values.iter().enumerate() {
                    let Ok(ty) = u8::try_from(v) else {
                        return Err(self.invalid(
                            &tsec,
                            self.loc(t.location),
                            format!("cell {c} has type {v}, not a VTK cell type (0-255)"),
                        ));
                    };
                    types.push(CellType(ty));
                }
                let used = offs.last().copied().unwrap_or(0);
                let no_room = |e: std::collections::TryReserveError| {
                    self.at_el(&sec, el, format!("not enough memory for {n} cells: {e}"))
                };
                cells.try_reserve(n, used).map_err(no_room)?;
                let mut start = 0;
                for (&end, &ty) in offs.iter().zip(&types) {
                    cells.try_push(ty, &conn[start..end]).map_err(no_room)?;
                    start = end;
                }
                drop(conn);
                cells.polyhedron_faces = self.polyhedra(el, &sec, &types, n_points)?;
            }
        }
        Ok(DataSet {
            kind,
            points,
            cells,
            ..DataSet::default()
        })
    }

    /// The DataArray of `el` with `Name="name"` and its section.
    fn named_array(
        &self,
        el: &'a Element,
        name: &str,
        section: &str,
    ) -> Result<(&'a Element, String), ReadError> {
        self.find_named(el, name)
            .map(|a| (a, format!("{section} / DataArray \"{name}\"")))
            .ok_or_else(|| self.at_el(section, el, format!("no DataArray named \"{name}\"")))
    }

    fn find_named(&self, el: &'a Element, name: &str) -> Option<&'a Element> {
        let norm = |s: &str| s.replace('_', "").to_ascii_lowercase();
        let want = norm(name);
        self.children(el, "DataArray")
            .find(|a| a.attr("Name") == Some(name))
            .or_else(|| {
                self.children(el, "DataArray")
                    .find(|a| a.attr("Name").is_some_and(|n| norm(n) == want))
            })
    }

    /// `connectivity` (checked against `n_points`) and `offsets` (end offsets, `n` of them,
    /// checked) of a cell block.
    fn conn_offsets(
        &self,
        el: &'a Element,
        section: &str,
        n: usize,
        n_points: usize,
    ) -> Result<(Vec<u32>, Vec<usize>), ReadError> {
        let (oarr, osec) = self.named_array(el, "offsets", section)?;
        let o = self.array_i64(oarr, &osec)?;
        if o.values.len() != n {
            return Err(self.invalid(
                &osec,
                self.loc(o.location),
                format!("{} offsets for {n} cells", o.values.len()),
            ));
        }
        let (carr, csec) = self.named_array(el, "connectivity", section)?;
        let c = self.array_ids(carr, &csec, n_points)?;
        let offs = check_offsets(&o.values, c.values.len())
            .map_err(|m| self.invalid(&osec, self.loc(o.location), m))?;
        Ok((c.values, offs))
    }

    /// Faces of the polyhedron cells, from either layout.
    fn polyhedra(
        &self,
        el: &'a Element,
        section: &str,
        types: &[CellType],
        n_points: usize,
    ) -> Result<BTreeMap<usize, Vec<Vec<u32>>>, ReadError> {
        let mut out = BTreeMap::new();
        let n = types.len();
        if let Some(fc) = self.find_named(el, "face_connectivity") {
            // VTK >= 9.4: faces as cells, polyhedra as lists of faces.
            let get = |name: &str| -> Result<(Values<i64>, String), ReadError> {
                let (a, s) = self.named_array(el, name, section)?;
                Ok((self.array_i64(a, &s)?, s))
            };
            let fcsec = format!("{section} / DataArray \"face_connectivity\"");
            let fconn = self.array_i64(fc, &fcsec)?;
            let (foffs, fosec) = get("face_offsets")?;
            let (p2f, p2fsec) = get("polyhedron_to_faces")?;
            let (poffs, posec) = get("polyhedron_offsets")?;
            let fconn_ids = point_ids(&fconn.values, n_points)
                .map_err(|m| self.invalid(&fcsec, self.loc(fconn.location), m))?;
            let fo = check_offsets(&foffs.values, fconn_ids.len())
                .map_err(|m| self.invalid(&fosec, self.loc(foffs.location), m))?;
            let n_faces = fo.len();
            if poffs.values.len() != n {
                return Err(self.invalid(
                    &posec,
                    self.loc(poffs.location),
                    format!("{} polyhedron offsets for {n} cells", poffs.values.len()),
                ));
            }
            let po = check_offsets(&poffs.values, p2f.values.len())
                .map_err(|m| self.invalid(&posec, self.loc(poffs.location), m))?;
            let mut start = 0;
            for (c, &end) in po.iter().enumerate() {
                if end > start && types[c] == CellType::POLYHEDRON {
                    let mut faces = Vec::with_capacity(end - start);
                    for (k, &f) in p2f.values[start..end].iter().enumerate() {
                        let Some(f) = usize::try_from(f).ok().filter(|&f| f < n_faces) else {
                            return Err(self.invalid(
                                &p2fsec,
                                self.loc(p2f.location),
                                format!("face id {f} (value {}) is out of range: there are {n_faces} faces", start + k),
                            ));
                        };
                        let s = if f == 0 { 0 } else { fo[f - 1] };
                        faces.push(fconn_ids[s..fo[f]].to_vec());
                    }
                    out.insert(c, faces);
                }
                start = end;
            }
        } else if let Some(fa) = self.find_named(el, "faces") {
            // VTK < 9.4: per polyhedron `nfaces, (npts, ids...)*`; faceoffsets: end or -1.
            let fsec = format!("{section} / DataArray \"faces\"");
            let faces = self.array_i64(fa, &fsec)?;
            let (foarr, fosec) = self.named_array(el, "faceoffsets", section)?;
            let fo = self.array_i64(foarr, &fosec)?;
            if fo.values.len() != n {
                return Err(self.invalid(
                    &fosec,
                    self.loc(fo.location),
                    format!("{} face offsets for {n} cells", fo.values.len()),
                ));
            }
            let stream = &faces.values;
            let bad = |m: String| self.invalid(&fsec, self.loc(faces.location), m);
            let mut start = 0usize;
            for (c, &end) in fo.values.iter().enumerate() {
                if end < 0 {
                    continue;
                }
                let end = end as usize;
                if end < start || end > stream.len() {
                    return Err(self.invalid(
                        &fosec,
                        self.loc(fo.location),
                        format!("face offset {end} of cell {c} is out of order or past the {} face values", stream.len()),
                    ));
                }
                let s = &stream[start..end];
                let mut list = Vec::new();
                let nf = s.first().copied().unwrap_or(0);
                let mut p = 1usize;
                for _ in 0..nf.max(0) {
                    let Some(&np) = s.get(p) else {
                        return Err(bad(format!("the face stream of cell {c} ends early")));
                    };
                    let np = usize::try_from(np).unwrap_or(usize::MAX);
                    let Some(ids) = s.get(p + 1..p.saturating_add(1).saturating_add(np)) else {
                        return Err(bad(format!("the face stream of cell {c} ends early")));
                    };
                    list.push(point_ids(ids, n_points).map_err(&bad)?);
                    p += 1 + np;
                }
                if types[c] == CellType::POLYHEDRON {
                    out.insert(c, list);
                }
                start = end;
            }
        }
        Ok(out)
    }

    fn structured_piece(
        &self,
        kind: DataSetKind,
        main: &'a Element,
        piece: &'a Element,
        section: &str,
    ) -> Result<DataSet, ReadError> {
        let ext: Vec<i64> = match self.attr_numbers::<i64>(piece, "Extent", 6, section)? {
            Some(e) => e,
            None => self
                .attr_numbers::<i64>(main, "WholeExtent", 6, &main.name)?
                .ok_or_else(|| self.at_el(section, piece, "no Extent (and no WholeExtent)"))?,
        };
        let mut dims = [0usize; 3];
        for a in 0..3 {
            let (lo, hi) = (ext[2 * a], ext[2 * a + 1]);
            if lo.abs() > i32::MAX as i64 || hi.abs() > i32::MAX as i64 {
                return Err(self.at_el(section, piece, "Extent is out of range"));
            }
            dims[a] = if hi >= lo { (hi - lo + 1) as usize } else { 0 };
        }
        let implicit = kind != DataSetKind::StructuredGrid;
        let n = dims[0]
            .checked_mul(dims[1])
            .and_then(|n| n.checked_mul(dims[2]))
            .filter(|&n| !implicit || n <= self.points_budget.get());
        let Some(n) = n else {
            return Err(self.at_el(
                section,
                piece,
                format!(
                    "Extent {:?} means {} x {} x {} points, more than a file of {} bytes can \
                     describe (2^24 plus 1032 per byte, in all pieces)",
                    ext,
                    dims[0],
                    dims[1],
                    dims[2],
                    self.bytes.len()
                ),
            ));
        };
        if implicit {
            self.points_budget.set(self.points_budget.get() - n);
        }
        let mut points: Vec<[f64; 3]> = Vec::new();
        let mut read_points = None;
        let alloc = |v: &mut Vec<[f64; 3]>| {
            v.try_reserve_exact(n)
                .map_err(|_| self.at_el(section, piece, format!("cannot allocate {n} points")))
        };
        match kind {
            DataSetKind::ImageData => {
                let sec = &main.name;
                let origin = self
                    .attr_numbers::<f64>(main, "Origin", 3, sec)?
                    .unwrap_or(vec![0.0; 3]);
                let spacing = self
                    .attr_numbers::<f64>(main, "Spacing", 3, sec)?
                    .unwrap_or(vec![1.0; 3]);
                let dir = self
                    .attr_numbers::<f64>(main, "Direction", 9, sec)?
                    .unwrap_or(vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
                alloc(&mut points)?;
                let identity = dir == [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
                // VTK 9.7's arithmetic (see the module docs).
                let mut m = [[0.0f64; 3]; 3];
                for (r, row) in m.iter_mut().enumerate() {
                    for (c, v) in row.iter_mut().enumerate() {
                        *v = dir[3 * r + c] * ((origin[c] + spacing[c]) - origin[c]);
                    }
                }
                for k in ext[4]..=ext[5] {
                    for j in ext[2]..=ext[3] {
                        for i in ext[0]..=ext[1] {
                            let (fi, fj, fk) = (i as f64, j as f64, k as f64);
                            points.push(if identity {
                                [
                                    origin[0] + fi * spacing[0],
                                    origin[1] + fj * spacing[1],
                                    origin[2] + fk * spacing[2],
                                ]
                            } else {
                                let row = |r: usize| {
                                    m[r][0] * fi + m[r][1] * fj + m[r][2] * fk + origin[r]
                                };
                                [row(0), row(1), row(2)]
                            });
                        }
                    }
                }
            }
            DataSetKind::RectilinearGrid => {
                let sec = format!("{section} / Coordinates");
                let Some(co) = self.child(piece, "Coordinates") else {
                    return Err(self.at_el(&sec, piece, "no <Coordinates>"));
                };
                let arrays: Vec<&Element> = self.children(co, "DataArray").collect();
                if arrays.len() < 3 {
                    return Err(self.at_el(
                        &sec,
                        co,
                        format!("{} coordinate arrays, not 3", arrays.len()),
                    ));
                }
                let mut axes: Vec<Vec<f64>> = Vec::new();
                for (a, arr) in arrays.iter().take(3).enumerate() {
                    let head = self.head(arr, &sec)?;
                    let asec = format!("{sec} / DataArray \"{}\"", head.name);
                    let Some(ty) = head.ty else {
                        return Err(self.at_el(
                            &asec,
                            arr,
                            format!("coordinates of type {} cannot be read", head.type_name),
                        ));
                    };
                    if head.components != 1 {
                        return Err(self.at_el(
                            &asec,
                            arr,
                            format!("{} components, not 1", head.components),
                        ));
                    }
                    axes.push(
                        self.array_values(arr, &asec, ty, Some(dims[a]))?
                            .values
                            .into_f64_vec(),
                    );
                }
                alloc(&mut points)?;
                for &z in &axes[2] {
                    for &y in &axes[1] {
                        for &x in &axes[0] {
                            points.push([x, y, z]);
                        }
                    }
                }
            }
            _ => {
                read_points = Some(self.points(piece, n, section)?);
            }
        }
        Ok(DataSet {
            kind,
            points: read_points.unwrap_or(Coords::F64(points)),
            dims,
            cells: Cells::new(),
            ..DataSet::default()
        })
    }

    // -----------------------------------------------------------------------------------------
    // Arrays

    fn head(&self, el: &Element, section: &str) -> Result<ArrayHead, ReadError> {
        let type_name = el.attr("type").unwrap_or("").to_string();
        let components = match self.attr_usize(el, "NumberOfComponents", section)? {
            None => 1,
            Some(c) if (1..=1 << 20).contains(&c) => c,
            Some(c) => {
                return Err(self.at_el(
                    section,
                    el,
                    format!("NumberOfComponents=\"{c}\" is out of range"),
                ));
            }
        };
        Ok(ArrayHead {
            name: el.attr("Name").unwrap_or("").to_string(),
            ty: decode::scalar_type(&type_name, self.enc.header_u64),
            type_name,
            components,
        })
    }

    /// Point / cell data arrays (`tuples` each), with their active-attribute kinds.
    fn attribute_arrays(
        &self,
        el: &'a Element,
        section: &str,
        tuples: usize,
    ) -> Result<Vec<DataArray>, ReadError> {
        let mut out = Vec::new();
        for arr in self.children(el, "DataArray") {
            let head = self.head(arr, section)?;
            let asec = format!("{section} / DataArray \"{}\"", head.name);
            let Some(ty) = head.ty else {
                continue;
            };
            let active = |attr: &str| el.attr(attr) == Some(head.name.as_str());
            let kind = if active("Scalars") {
                ArrayKind::Scalars
            } else if active("Normals") {
                ArrayKind::Normals
            } else if active("Vectors") {
                ArrayKind::Vectors
            } else if active("Tensors") || active("TCoords") {
                ArrayKind::Other
            } else {
                ArrayKind::Field
            };
            if let Some(nt) = self.attr_usize(arr, "NumberOfTuples", &asec)? {
                if nt != tuples {
                    return Err(self.at_el(
                        &asec,
                        arr,
                        format!("NumberOfTuples=\"{nt}\", but there are {tuples}"),
                    ));
                }
            }
            let count = tuples
                .checked_mul(head.components)
                .ok_or_else(|| self.at_el(&asec, arr, "too many values"))?;
            let values = self.array_values(arr, &asec, ty, Some(count))?.values;
            out.push(DataArray {
                name: head.name,
                kind,
                data_type: ty,
                components: head.components,
                values,
            });
        }
        Ok(out)
    }

    fn field_arrays(&self, el: &'a Element, section: &str) -> Result<Vec<DataArray>, ReadError> {
        let mut out = Vec::new();
        for arr in self.children(el, "DataArray") {
            let head = self.head(arr, section)?;
            let asec = format!("{section} / DataArray \"{}\"", head.name);
            let Some(ty) = head.ty else {
                continue;
            };
            let count = match self.attr_usize(arr, "NumberOfTuples", &asec)? {
                Some(nt) => Some(
                    nt.checked_mul(head.components)
                        .ok_or_else(|| self.at_el(&asec, arr, "too many values"))?,
                ),
                None => None,
            };
            let v = self.array_values(arr, &asec, ty, count)?;
            if v.values.len() % head.components != 0 {
                return Err(self.invalid(
                    &asec,
                    self.loc(v.location),
                    format!(
                        "{} values are not whole tuples of {}",
                        v.values.len(),
                        head.components
                    ),
                ));
            }
            out.push(DataArray {
                name: head.name,
                kind: ArrayKind::Field,
                data_type: ty,
                components: head.components,
                values: v.values,
            });
        }
        Ok(out)
    }

    /// The payload of a binary or appended array, and the file offset of its start.
    fn payload(
        &self,
        el: &Element,
        section: &str,
        format: &str,
    ) -> Result<(Cow<'a, [u8]>, usize), ReadError> {
        let mut src = if format == "binary" {
            Source::Base64(Base64::new(self.bytes, el.text.clone()))
        } else {
            let Some(ap) = self.doc.appended else {
                return Err(self.at_el(
                    section,
                    el,
                    "format=\"appended\" but the file has no <AppendedData>",
                ));
            };
            let Some(offset) = self.attr_usize(el, "offset", section)? else {
                return Err(self.at_el(section, el, "format=\"appended\" without offset="));
            };
            if ap.base64 {
                let ranges: Vec<std::ops::Range<usize>> = self
                    .el(ap.element)
                    .text
                    .iter()
                    .filter(|r| r.end > ap.data_start)
                    .map(|r| r.start.max(ap.data_start)..r.end)
                    .collect();
                // `offset` counts characters from the `_`.
                let start = ap.data_start.checked_add(offset);
                let Some(first) = ranges.first().filter(|r| start.is_some_and(|s| s <= r.end))
                else {
                    return Err(self.at_el(
                        section,
                        el,
                        format!("offset=\"{offset}\" is past the end of the appended data"),
                    ));
                };
                let mut ranges = ranges.clone();
                ranges[0] = start.unwrap_or(first.end)..first.end;
                Source::Base64(Base64::new(self.bytes, ranges))
            } else {
                let start = ap
                    .data_start
                    .checked_add(offset)
                    .filter(|&s| s <= self.bytes.len());
                let Some(pos) = start else {
                    return Err(self.at_el(
                        section,
                        el,
                        format!("offset=\"{offset}\" is past the end of the file"),
                    ));
                };
                Source::Raw {
                    file: self.bytes,
                    pos,
                    end: self.bytes.len(),
                }
            }
        };
        let at = src.offset();
        let data = decode::read_payload(&mut src, &self.enc)
            .map_err(|e| self.invalid(section, Location::Byte(e.offset), e.message))?;
        let left = self.decoded_budget.get();
        if data.len() > left {
            return Err(self.invalid(
                section,
                Location::Byte(at),
                format!(
                    "the file's arrays decode to more than {} bytes in all (1032 per byte of the \
                     file, plus 64 MiB), refused",
                    self.bytes
                        .len()
                        .saturating_mul(1032)
                        .saturating_add(1 << 26)
                ),
            ));
        }
        self.decoded_budget.set(left - data.len());
        Ok((data, at))
    }

    fn format_of<'e>(&self, el: &'e Element, section: &str) -> Result<&'e str, ReadError> {
        match el.attr("format") {
            Some(f @ ("ascii" | "binary" | "appended")) => Ok(f),
            Some(f) => Err(self.at_el(
                section,
                el,
                format!("format=\"{f}\" is not ascii, binary or appended"),
            )),
            None => Err(self.at_el(section, el, "no format=")),
        }
    }

    /// The values of an array (`Float32` as `f32`, others as `f64`): exactly `count` when
    /// given, else all.
    fn array_values(
        &self,
        el: &Element,
        section: &str,
        ty: ScalarType,
        count: Option<usize>,
    ) -> Result<Stored, ReadError> {
        let format = self.format_of(el, section)?;
        if format == "ascii" {
            let location = Where::Text(el.start);
            let mut tokens = decode::Tokens::new(self.bytes, &el.text);
            let values = decode::ascii_values(&mut tokens, ty, count).map_err(|e| {
                self.invalid(
                    section,
                    Location::Line(xml::line_of(self.bytes, e.offset)),
                    e.message,
                )
            })?;
            return Ok(Stored { values, location });
        }
        let (data, at) = self.payload(el, section, format)?;
        let size = ty.size();
        let location = Location::Byte(at);
        if data.len() % size != 0 {
            return Err(self.invalid(
                section,
                location,
                format!(
                    "{} bytes are not whole {} values",
                    data.len(),
                    ty.xml_name()
                ),
            ));
        }
        let n = data.len() / size;
        if let Some(c) = count {
            if n != c {
                return Err(self.invalid(section, location, format!("{n} values, {c} expected")));
            }
        }
        let values = decode::to_values(&data, ty, self.enc.big_endian).map_err(|_| {
            self.invalid(
                section,
                location,
                format!("not enough memory for {n} values of {section}"),
            )
        })?;
        Ok(Stored {
            values,
            location: Where::Byte(at),
        })
    }

    /// Point ids (connectivity), checked against `n_points`.
    fn array_ids(
        &self,
        el: &Element,
        section: &str,
        n_points: usize,
    ) -> Result<Values<u32>, ReadError> {
        let head = self.head(el, section)?;
        let format = self.format_of(el, section)?;
        let ty = head.ty.filter(|t| !t.is_float());
        let (Some(ty), false) = (ty, format == "ascii") else {
            let v = self.array_i64(el, section)?;
            let ids = point_ids(&v.values, n_points)
                .map_err(|m| self.invalid(section, self.loc(v.location), m))?;
            return Ok(Values {
                values: ids,
                location: v.location,
            });
        };
        let (data, at) = self.payload(el, section, format)?;
        let location = Location::Byte(at);
        if data.len() % ty.size() != 0 {
            return Err(self.invalid(
                section,
                location,
                format!(
                    "{} bytes are not whole {} values",
                    data.len(),
                    ty.xml_name()
                ),
            ));
        }
        let values = decode::to_ids(&data, ty, self.enc.big_endian, n_points).map_err(|b| {
            self.invalid(
                section,
                location,
                format!(
                    "point id {} (value {}) is out of range: the piece has {n_points} points",
                    b.value, b.index
                ),
            )
        })?;
        Ok(Values {
            values,
            location: Where::Byte(at),
        })
    }

    /// The values of an integer array (connectivity, offsets, types) as `i64`.
    fn array_i64(&self, el: &Element, section: &str) -> Result<Values<i64>, ReadError> {
        let head = self.head(el, section)?;
        let ty = head.ty.filter(|t| !t.is_float()).ok_or_else(|| {
            self.at_el(
                section,
                el,
                format!("type=\"{}\" is not an integer type", head.type_name),
            )
        })?;
        let format = self.format_of(el, section)?;
        if format == "ascii" {
            let location = Where::Text(el.start);
            let mut tokens = decode::Tokens::new(self.bytes, &el.text);
            let values = decode::ascii_i64(&mut tokens, ty).map_err(|e| {
                self.invalid(
                    section,
                    Location::Line(xml::line_of(self.bytes, e.offset)),
                    e.message,
                )
            })?;
            return Ok(Values { values, location });
        }
        let (data, at) = self.payload(el, section, format)?;
        let location = Location::Byte(at);
        if data.len() % ty.size() != 0 {
            return Err(self.invalid(
                section,
                location,
                format!(
                    "{} bytes are not whole {} values",
                    data.len(),
                    ty.xml_name()
                ),
            ));
        }
        let values = decode::to_i64(&data, ty, self.enc.big_endian).map_err(|i| {
            self.invalid(
                section,
                location,
                format!("value {i} is beyond the range of a signed 64-bit id"),
            )
        })?;
        Ok(Values {
            values,
            location: Where::Byte(at),
        })
    }

    // -----------------------------------------------------------------------------------------
    // Files that refer to other files

    fn read_summary(
        &self,
        main: &'a Element,
        chain: &[PathBuf],
        ctx: &Context,
    ) -> Result<Vec<DataSet>, ReadError> {
        let mut out = Vec::new();
        for (i, piece) in self.children(main, "Piece").enumerate() {
            let section = format!("Piece {i}");
            let Some(src) = piece.attr("Source") else {
                return Err(self.at_el(&section, piece, "no Source= attribute"));
            };
            let what = format!("Piece {i} Source=\"{src}\"");
            for mut set in self.read_ref(piece, src, &what, chain, ctx)? {
                if set.block_name.is_empty() {
                    set.block_name = src.to_string();
                }
                out.push(set);
            }
        }
        Ok(out)
    }

    fn read_composite(
        &self,
        main: &'a Element,
        chain: &[PathBuf],
        ctx: &Context,
    ) -> Result<Vec<DataSet>, ReadError> {
        let mut out = Vec::new();
        // Document order, depth first (the stack holds children in reverse).
        let mut stack: Vec<usize> = main.children.iter().rev().copied().collect();
        while let Some(i) = stack.pop() {
            let el = self.el(i);
            stack.extend(el.children.iter().rev().copied());
            if el.name != "DataSet" {
                continue;
            }
            let Some(file) = el.attr("file").filter(|f| !f.is_empty()) else {
                continue; // an empty block
            };
            let name = el.attr("name").unwrap_or("");
            let what = match el.attr("name") {
                Some(n) => format!("DataSet \"{n}\" file=\"{file}\""),
                None => format!(
                    "DataSet index=\"{}\" file=\"{file}\"",
                    el.attr("index").unwrap_or("?")
                ),
            };
            for mut set in self.read_ref(el, file, &what, chain, ctx)? {
                set.block_name = name.to_string();
                out.push(set);
            }
        }
        Ok(out)
    }

    /// Reads the file `rel` (relative to this file's folder) that element `el` refers to.
    fn read_ref(
        &self,
        el: &Element,
        rel: &str,
        what: &str,
        chain: &[PathBuf],
        ctx: &Context,
    ) -> Result<Vec<DataSet>, ReadError> {
        let dir = self.path.parent().unwrap_or(Path::new(""));
        let path = dir.join(rel);
        let canon = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
        if let Some(k) = chain.iter().position(|p| *p == canon) {
            let names: Vec<String> = chain[k..]
                .iter()
                .chain(std::iter::once(&canon))
                .map(|p| {
                    p.file_name().map_or_else(
                        || p.display().to_string(),
                        |n| n.to_string_lossy().into_owned(),
                    )
                })
                .collect();
            return Err(self.at_el(
                what,
                el,
                format!("refers to a file that is already being read ({}): a file cannot include itself", names.join(" -> ")),
            ));
        }
        if chain.len() >= MAX_NESTING {
            return Err(self.at_el(
                what,
                el,
                format!("files refer to one another more than {MAX_NESTING} levels deep"),
            ));
        }
        ctx.files.set(ctx.files.get() + 1);
        if ctx.files.get() > MAX_FILES {
            return Err(self.at_el(
                what,
                el,
                format!("more than {MAX_FILES} files referred to in all"),
            ));
        }
        let wrap = |mut e: ReadError| {
            e.file = format!("{} ({what} of {})", e.file, self.file);
            e
        };
        let bytes = crate::io::read_file_bytes(&path).map_err(wrap)?;
        if !sniff(&bytes[..bytes.len().min(crate::io::SNIFF_LEN)]) {
            return Err(wrap(ReadError {
                file: path.display().to_string(),
                section: "header".into(),
                location: Location::Byte(0),
                kind: ReadErrorKind::Invalid(
                    "not a VTK XML file (no <VTKFile> at its start)".into(),
                ),
            }));
        }
        let mut chain2 = chain.to_vec();
        chain2.push(canon);
        read_nested(&bytes, &path, &chain2, ctx).map_err(wrap)
    }
}

/// The cell type of a PolyData cell from its number of points.
type CellTypeOf = fn(usize) -> CellType;

struct ArrayHead {
    name: String,
    ty: Option<ScalarType>,
    type_name: String,
    components: usize,
}

/// End offsets (VTK XML's layout: one per cell, no leading 0) checked to be non-negative,
/// non-decreasing and within `len`; returned as `usize`.
fn check_offsets(offs: &[i64], len: usize) -> Result<Vec<usize>, String> {
    let mut out = Vec::new();
    out.try_reserve_exact(offs.len())
        .map_err(|e| format!("not enough memory for {} offsets: {e}", offs.len()))?;
    let mut prev = 0i64;
    for (i, &o) in offs.iter().enumerate() {
        if o < prev {
            return Err(format!(
                "offset {i} is {o}, less than the one before ({prev})"
            ));
        }
        if o as u64 > len as u64 {
            return Err(format!(
                "offset {i} is {o}, past the end of the {len} connectivity values"
            ));
        }
        out.push(o as usize);
        prev = o;
    }
    Ok(out)
}

/// Point ids checked against the number of points.
fn point_ids(ids: &[i64], n_points: usize) -> Result<Vec<u32>, String> {
    let limit = n_points.min(u32::MAX as usize + 1) as i64;
    if let Some(k) = ids.iter().position(|&p| p < 0 || p >= limit) {
        return Err(format!(
            "point id {} (value {k}) is out of range: the piece has {n_points} points",
            ids[k]
        ));
    }
    Ok(ids.iter().map(|&p| p as u32).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sniffs_vtk_xml() {
        assert!(sniff(b"<VTKFile type=\"PolyData\">"));
        assert!(sniff(
            b"\xef\xbb\xbf <?xml version=\"1.0\"?>\n<!-- x -->\n<VTKFile>"
        ));
        assert!(!sniff(b"<?xml version=\"1.0\"?><svg>"));
        assert!(!sniff(b"# vtk DataFile Version 3.0"));
    }

    #[test]
    fn offsets_and_ids_are_checked() {
        assert!(check_offsets(&[3, 2], 5).is_err());
        assert!(check_offsets(&[3, 6], 5).is_err());
        assert_eq!(check_offsets(&[3, 5], 5).unwrap(), vec![3, 5]);
        assert!(point_ids(&[0, 8], 8).is_err());
        assert!(point_ids(&[-1], 8).is_err());
    }

    fn read(text: &str) -> Result<Vec<DataSet>, ReadError> {
        read_datasets(text.as_bytes(), Path::new("/nonexistent/t.vtu"))
    }

    #[test]
    fn a_small_ascii_grid_reads() {
        let sets = read(
            r#"<VTKFile type="UnstructuredGrid" version="1.0"><UnstructuredGrid>
            <Piece NumberOfPoints="3" NumberOfCells="1">
            <PointData Scalars="s"><DataArray type="UInt8" Name="s" format="ascii">1 2 3</DataArray></PointData>
            <Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points>
            <Cells><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
            <DataArray type="Int32" Name="offsets" format="ascii">3</DataArray>
            <DataArray type="UInt8" Name="types" format="ascii">5</DataArray></Cells>
            </Piece></UnstructuredGrid></VTKFile>"#,
        )
        .unwrap();
        assert_eq!(sets.len(), 1);
        assert_eq!(sets[0].cells.cell(0), &[0, 1, 2]);
        assert_eq!(
            sets[0].cells.types().collect::<Vec<_>>(),
            [CellType::TRIANGLE]
        );
        assert_eq!(sets[0].point_arrays[0].kind, ArrayKind::Scalars);
        assert_eq!(sets[0].point_arrays[0].values, vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn a_bad_point_id_names_the_array_and_line() {
        let e = read(
            "<VTKFile type=\"PolyData\"><PolyData>\n<Piece NumberOfPoints=\"1\" NumberOfVerts=\"1\">\n\
             <Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray></Points>\n\
             <Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">4</DataArray>\n\
             <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">1</DataArray></Verts>\n\
             </Piece></PolyData></VTKFile>",
        )
        .unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("Piece 0 / Verts / DataArray \"connectivity\" at line 5"),
            "{s}"
        );
        assert!(s.contains("point id 4"), "{s}");
    }

    #[test]
    fn arrays_sharing_one_compressed_block_cannot_multiply_memory() {
        use std::io::Write;
        // 4 MiB of zeros compress to about 4 KiB; 1000 pieces all point at that one block.
        let raw = vec![0u8; 4 << 20];
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
        z.write_all(&raw).unwrap();
        let comp = z.finish().unwrap();
        let mut text = String::from(
            "<VTKFile type=\"PolyData\" version=\"1.0\" compressor=\"vtkZLibDataCompressor\"><PolyData>\n",
        );
        for _ in 0..1000 {
            text.push_str(
                "<Piece NumberOfPoints=\"0\"><FieldData><DataArray type=\"Float64\" Name=\"z\" \
                 format=\"appended\" offset=\"0\"/></FieldData></Piece>\n",
            );
        }
        text.push_str("</PolyData><AppendedData encoding=\"raw\">_");
        let mut bytes = text.into_bytes();
        for w in [1u32, raw.len() as u32, 0, comp.len() as u32] {
            bytes.extend_from_slice(&w.to_le_bytes());
        }
        bytes.extend_from_slice(&comp);
        let e = read_datasets(&bytes, Path::new("shared.vtp")).unwrap_err();
        assert!(e.to_string().contains("in all"), "{e}");
        // One piece reads (a legitimate 1000:1 ratio).
        let cut = bytes.windows(6).position(|w| w == b"<Piece").unwrap();
        let end = cut
            + bytes[cut..]
                .windows(8)
                .position(|w| w == b"</Piece>")
                .unwrap()
            + 8;
        let tail = bytes.windows(11).position(|w| w == b"</PolyData>").unwrap();
        let mut single = bytes[..end].to_vec();
        single.extend_from_slice(&bytes[tail..]);
        let sets = read_datasets(&single, Path::new("one.vtp")).unwrap();
        assert_eq!(sets[0].field_arrays[0].values.len(), raw.len() / 8);
    }

    #[test]
    fn huge_lattices_are_refused() {
        let e = read(
            r#"<VTKFile type="ImageData"><ImageData WholeExtent="0 100000 0 100000 0 100000">
            <Piece Extent="0 100000 0 100000 0 100000"></Piece></ImageData></VTKFile>"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("more than a file"), "{e}");
    }
}
