//! VTK XML PolyData writer: a [`Mesh`] in, a `.vtp` file out (what is drawn: points, triangles as
//! `Polys`, line segments as `Lines`, points as `Verts`, with point, cell and field arrays).
//!
//! Layout: `<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian"
//! header_type="UInt64">`, one `<Piece>`; binary files put every array in one raw
//! `<AppendedData>` section (uncompressed, each array after its 8-byte byte count), ASCII files
//! write the values inline. Choices:
//! - Points are `Float32` when every coordinate is exactly an `f32`, else `Float64`; other
//!   arrays keep their `data_type` when every value is exactly representable in it, else
//!   `Float64` (so the values read back unchanged). Connectivity and offsets are `Int64`.
//! - Cells are written in vtkPolyData's order — verts, lines, polys — one cell per drawn
//!   primitive, so cell arrays are expanded: each written cell gets the tuple of the input cell it
//!   came from (`vertex_cells`, `line_cells`, `triangle_cells`). A mesh without source cells
//!   keeps a cell array only when it has one tuple per triangle and nothing else is drawn; cell
//!   arrays that cannot be expanded are left out.
//! - The first `Scalars` / `ColorScalars` point array becomes the active scalars, the first
//!   three-component `Normals` and `Vectors` arrays the active normals and vectors (the same for
//!   cell arrays).
//! - ASCII numbers are the shortest decimals that read back to the same value (`f32` for
//!   `Float32` arrays); NaN and infinities are written as `nan`, `inf`, `-inf`.

use crate::mesh::{ArrayKind, DataArray, ScalarType, Slice, Values};
use crate::Mesh;
use std::io::Write;
use std::path::Path;

/// Writes `mesh` as a `.vtp` file at `path` (atomically: temporary file, then rename); `binary`
/// selects raw appended data, else ASCII.
pub fn write_vtp(mesh: &Mesh, path: &Path, binary: bool) -> std::io::Result<()> {
    let bytes = vtp_bytes(mesh, binary);
    crate::io::atomic::write_atomic(path, |w: &mut dyn Write| w.write_all(&bytes))
}

/// One array to write: name, type on disk, components, values, and its role.
struct Out<'a> {
    name: &'a str,
    ty: ScalarType,
    components: usize,
    values: Vals<'a>,
}

/// An array's values to write: borrowed from the mesh, or made for the file (ids, expanded
/// cell arrays), in their storage width.
enum Vals<'a> {
    Borrowed(Slice<'a>),
    Owned(Values),
}

impl Vals<'_> {
    fn slice(&self) -> Slice<'_> {
        match self {
            Vals::Borrowed(s) => *s,
            Vals::Owned(v) => v.as_slice(),
        }
    }
}

/// The bytes of `mesh` as a `.vtp` file.
pub fn vtp_bytes(mesh: &Mesh, binary: bool) -> Vec<u8> {
    let n_points = mesh.positions.len();
    let flat = mesh.positions.flat();
    let points = Out {
        name: "Points",
        ty: if mesh.positions.is_f32() || flat.iter().all(|v| fits(ScalarType::F32, v)) {
            ScalarType::F32
        } else {
            ScalarType::F64
        },
        components: 3,
        values: Vals::Borrowed(flat),
    };
    let nv = mesh.vertices.len();
    let nl = mesh.lines.len();
    let nt = mesh.triangles.len();
    let ids = |v: Vec<f64>| Out {
        name: "",
        ty: ScalarType::I64,
        components: 1,
        values: Vals::Owned(v.into()),
    };
    let verts = (
        ids(mesh.vertices.iter().map(|&i| i as f64).collect()),
        ids((1..=nv).map(|i| i as f64).collect()),
    );
    let lines = (
        ids(mesh.lines.iter().flatten().map(|&i| i as f64).collect()),
        ids((1..=nl).map(|i| (2 * i) as f64).collect()),
    );
    let polys = (
        ids(mesh.triangles.iter().flatten().map(|&i| i as f64).collect()),
        ids((1..=nt).map(|i| (3 * i) as f64).collect()),
    );

    let point_arrays: Vec<(&DataArray, Out)> = mesh
        .point_arrays
        .iter()
        .filter(|a| a.components > 0 && a.values.len() == n_points * a.components)
        .map(|a| (a, out_of(a, Vals::Borrowed(a.values.as_slice()))))
        .collect();
    let sources: Option<Vec<u32>> = cell_sources(mesh);
    let cell_arrays: Vec<(&DataArray, Out)> = match &sources {
        None => Vec::new(),
        Some(src) => mesh
            .cell_arrays
            .iter()
            .filter(|a| a.components > 0 && src.iter().all(|&c| (c as usize) < a.tuples()))
            .map(|a| {
                let mut v = a.values.empty_like();
                for &c in src {
                    v.extend_from(a.tuple(c as usize));
                }
                (a, out_of(a, Vals::Owned(v)))
            })
            .collect(),
    };
    let field_arrays: Vec<Out> = mesh
        .field_arrays
        .iter()
        .filter(|a| a.components > 0 && a.values.len() % a.components == 0)
        .map(|a| out_of(a, Vals::Borrowed(a.values.as_slice())))
        .collect();

    let mut w = Writer {
        text: Vec::new(),
        appended: Vec::new(),
        binary,
    };
    w.text.extend_from_slice(
        b"<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" \
          byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n",
    );
    if !field_arrays.is_empty() {
        w.line("    <FieldData>");
        for a in &field_arrays {
            let tuples = a.values.slice().len() / a.components;
            w.array(a, &format!(" NumberOfTuples=\"{tuples}\""));
        }
        w.line("    </FieldData>");
    }
    w.line(&format!(
        "    <Piece NumberOfPoints=\"{n_points}\" NumberOfVerts=\"{nv}\" NumberOfLines=\"{nl}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"{nt}\">"
    ));
    for (tag, arrays) in [("PointData", &point_arrays), ("CellData", &cell_arrays)] {
        if arrays.is_empty() {
            continue;
        }
        w.line(&format!("      <{tag}{}>", active_attributes(arrays)));
        for (_, a) in arrays.iter() {
            w.array(a, "");
        }
        w.line(&format!("      </{tag}>"));
    }
    w.line("      <Points>");
    w.array(&points, "");
    w.line("      </Points>");
    for (tag, (conn, offs)) in [("Verts", verts), ("Lines", lines), ("Polys", polys)] {
        w.line(&format!("      <{tag}>"));
        w.array(
            &Out {
                name: "connectivity",
                ..conn
            },
            "",
        );
        w.array(
            &Out {
                name: "offsets",
                ..offs
            },
            "",
        );
        w.line(&format!("      </{tag}>"));
    }
    w.line("    </Piece>\n  </PolyData>");
    if binary {
        w.text
            .extend_from_slice(b"  <AppendedData encoding=\"raw\">\n   _");
        let appended = std::mem::take(&mut w.appended);
        w.text.extend_from_slice(&appended);
        w.text.extend_from_slice(b"\n  </AppendedData>\n");
    }
    w.text.extend_from_slice(b"</VTKFile>\n");
    w.text
}

/// The input cell of each written cell (verts, then lines, then triangles), or `None` when the
/// mesh's cell arrays cannot be expanded.
fn cell_sources(mesh: &Mesh) -> Option<Vec<u32>> {
    let complete = mesh.vertex_cells.len() == mesh.vertices.len()
        && mesh.line_cells.len() == mesh.lines.len()
        && mesh.triangle_cells.len() == mesh.triangles.len();
    if complete {
        let mut v =
            Vec::with_capacity(mesh.vertices.len() + mesh.lines.len() + mesh.triangles.len());
        v.extend_from_slice(&mesh.vertex_cells);
        v.extend_from_slice(&mesh.line_cells);
        v.extend_from_slice(&mesh.triangle_cells);
        return Some(v);
    }
    let only_triangles = mesh.vertices.is_empty() && mesh.lines.is_empty();
    (only_triangles && mesh.triangle_cells.is_empty())
        .then(|| (0..mesh.triangles.len() as u32).collect())
}

/// `Scalars="a" Normals="n" Vectors="v"` for the first arrays of those kinds.
fn active_attributes(arrays: &[(&DataArray, Out)]) -> String {
    let mut s = String::new();
    let first = |pred: &dyn Fn(&DataArray) -> bool| {
        arrays
            .iter()
            .find(|(a, _)| pred(a))
            .map(|(a, _)| a.name.as_str())
    };
    if let Some(n) = first(&|a| matches!(a.kind, ArrayKind::Scalars | ArrayKind::ColorScalars)) {
        s.push_str(&format!(" Scalars=\"{}\"", escape(n)));
    }
    if let Some(n) = first(&|a| a.kind == ArrayKind::Normals && a.components == 3) {
        s.push_str(&format!(" Normals=\"{}\"", escape(n)));
    }
    if let Some(n) = first(&|a| a.kind == ArrayKind::Vectors && a.components == 3) {
        s.push_str(&format!(" Vectors=\"{}\"", escape(n)));
    }
    s
}

fn out_of<'a>(a: &'a DataArray, values: Vals<'a>) -> Out<'a> {
    let fit = |v: f64| fits(a.data_type, v);
    let ty = if a.data_type != ScalarType::Bit && values.slice().iter().all(fit) {
        a.data_type
    } else {
        ScalarType::F64
    };
    Out {
        name: &a.name,
        ty,
        components: a.components,
        values,
    }
}

/// True when `v` is exactly representable in `ty`.
fn fits(ty: ScalarType, v: f64) -> bool {
    let int = |lo: f64, hi: f64| v.fract() == 0.0 && v >= lo && v <= hi;
    match ty {
        ScalarType::F64 => true,
        ScalarType::F32 => v.is_nan() || (v as f32) as f64 == v,
        ScalarType::Bit => int(0.0, 1.0),
        ScalarType::I8 => int(-128.0, 127.0),
        ScalarType::U8 => int(0.0, 255.0),
        ScalarType::I16 => int(-32768.0, 32767.0),
        ScalarType::U16 => int(0.0, 65535.0),
        ScalarType::I32 => int(-2147483648.0, 2147483647.0),
        ScalarType::U32 => int(0.0, 4294967295.0),
        // The largest f64 below 2^63 / 2^64 (2^63 and 2^64 themselves do not fit).
        ScalarType::I64 => {
            v.fract() == 0.0 && (-9223372036854775808.0..9223372036854775808.0).contains(&v)
        }
        ScalarType::U64 => v.fract() == 0.0 && (0.0..18446744073709551616.0).contains(&v),
    }
}

/// An XML attribute value with `& < > "` and control characters escaped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c if (c as u32) < 0x20 => out.push_str(&format!("&#{};", c as u32)),
            c => out.push(c),
        }
    }
    out
}

struct Writer {
    text: Vec<u8>,
    appended: Vec<u8>,
    binary: bool,
}

impl Writer {
    fn line(&mut self, s: &str) {
        self.text.extend_from_slice(s.as_bytes());
        self.text.push(b'\n');
    }

    fn array(&mut self, a: &Out, extra: &str) {
        let head = format!(
            "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"{extra}",
            a.ty.xml_name(),
            escape(a.name),
            a.components
        );
        if self.binary {
            let offset = self.appended.len();
            self.line(&format!("{head} format=\"appended\" offset=\"{offset}\"/>"));
            let bytes = (a.values.slice().len() * a.ty.size()) as u64;
            self.appended.extend_from_slice(&bytes.to_le_bytes());
            encode_le(a.ty, a.values.slice(), &mut self.appended);
            return;
        }
        self.line(&format!("{head} format=\"ascii\">"));
        let values = a.values.slice();
        for start in (0..values.len()).step_by(9) {
            self.text.extend_from_slice(b"         ");
            for v in values.slice(start..values.len().min(start + 9)) {
                self.text.push(b' ');
                self.text.extend_from_slice(ascii(a.ty, v).as_bytes());
            }
            self.text.push(b'\n');
        }
        self.line("        </DataArray>");
    }
}

/// The shortest decimal that reads back to `v` in type `ty`.
fn ascii(ty: ScalarType, v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    match ty {
        ScalarType::F32 => format!("{:?}", v as f32),
        ScalarType::F64 => format!("{v:?}"),
        ScalarType::U64 => format!("{}", v as u64),
        _ => format!("{}", v as i64),
    }
}

fn encode_le(ty: ScalarType, values: Slice<'_>, out: &mut Vec<u8>) {
    out.reserve(values.len() * ty.size());
    for v in values {
        match ty {
            ScalarType::Bit | ScalarType::U8 => out.push(v as u8),
            ScalarType::I8 => out.push(v as i8 as u8),
            ScalarType::I16 => out.extend_from_slice(&(v as i16).to_le_bytes()),
            ScalarType::U16 => out.extend_from_slice(&(v as u16).to_le_bytes()),
            ScalarType::I32 => out.extend_from_slice(&(v as i32).to_le_bytes()),
            ScalarType::U32 => out.extend_from_slice(&(v as u32).to_le_bytes()),
            ScalarType::I64 => out.extend_from_slice(&(v as i64).to_le_bytes()),
            ScalarType::U64 => out.extend_from_slice(&(v as u64).to_le_bytes()),
            ScalarType::F32 => out.extend_from_slice(&(v as f32).to_le_bytes()),
            ScalarType::F64 => out.extend_from_slice(&v.to_le_bytes()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_vtp_reads_back() {
        let mesh = Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.1], [0.0, 1.0, 1e-300]].into(),
            triangles: vec![[0, 1, 2]],
            triangle_cells: vec![1],
            lines: vec![[0, 1]],
            line_cells: vec![0],
            point_arrays: vec![DataArray {
                name: "a<b".into(),
                kind: ArrayKind::Scalars,
                data_type: ScalarType::U8,
                components: 1,
                values: vec![1.0, 2.0, 300.0].into(),
            }],
            cell_arrays: vec![DataArray {
                name: "c".into(),
                kind: ArrayKind::Field,
                data_type: ScalarType::I32,
                components: 1,
                values: vec![7.0, 9.0].into(),
            }],
            ..Mesh::default()
        };
        for binary in [false, true] {
            let bytes = vtp_bytes(&mesh, binary);
            let sets = crate::io::vtk_xml::read_datasets(&bytes, Path::new("x.vtp")).unwrap();
            let s = &sets[0];
            assert_eq!(s.points, mesh.positions);
            assert_eq!(s.cells.connectivity(), [0, 1, 0, 1, 2]);
            assert_eq!(s.point_arrays[0].name, "a<b");
            assert_eq!(s.point_arrays[0].data_type, ScalarType::F64); // 300 is not a u8
            assert_eq!(s.point_arrays[0].values, vec![1.0, 2.0, 300.0]);
            assert_eq!(s.cell_arrays[0].values, vec![7.0, 9.0]);
        }
    }
}
