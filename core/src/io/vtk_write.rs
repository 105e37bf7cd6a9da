//! Legacy VTK writer: a [`Mesh`] in, legacy VTK 3.0 POLYDATA bytes (ASCII or BINARY) out.
//!
//! Layout: header, dataset `FIELD FieldData n` (the mesh's field arrays), `POINTS n float` — or
//! `double` when some coordinate is not exactly an `f32` —, `POLYGONS t 4t` (classic `3 a b c`
//! cells, `int`), then `POINT_DATA n` and `CELL_DATA t` with each array as its kind says:
//! `SCALARS name type ncomp` + `LOOKUP_TABLE default` (1 to 4 components), `COLOR_SCALARS`,
//! `NORMALS`, `VECTORS` (3 components), kind `Other` as `TEXTURE_COORDINATES` (1–3
//! components), `TENSORS6` (6) or `TENSORS` (9), and everything else in a `FIELD` block.
//!
//! Each array is written in its `data_type` when every value is exactly representable in it,
//! otherwise as `double`, so [`crate::io::vtk::parse_vtk`] gives the same values back. Choices:
//! - COLOR_SCALARS in BINARY are bytes (`round(255 v)`, clamped): exact only for values `k/255`
//!   (what a BINARY file holds anyway). In ASCII they are written as decimals that read back
//!   exactly.
//! - Cell arrays are written only when they have one tuple per triangle (a mesh read from a
//!   file whose polygons were split has more triangles than cells); others are left out.
//! - Names are written with VTK's `%XX` escapes for blanks, `%` and non-printable bytes (an
//!   empty name is written as `unnamed`).
//! - ASCII numbers are the shortest decimal that reads back to the same `f32` / `f64`.

use crate::mesh::{ArrayKind, DataArray, Real, ScalarType, Slice};
use crate::Mesh;
use std::io::Write;
use std::path::Path;

/// Writes `mesh` to `path` atomically (temporary file, then rename).
pub fn write_vtk(mesh: &Mesh, path: &Path, binary: bool) -> std::io::Result<()> {
    let bytes = vtk_bytes(mesh, binary);
    crate::io::atomic::write_atomic(path, |w: &mut dyn Write| w.write_all(&bytes))
}

/// The bytes of `mesh` as a legacy VTK 3.0 POLYDATA file.
pub fn vtk_bytes(mesh: &Mesh, binary: bool) -> Vec<u8> {
    let mut w = Writer {
        out: Vec::with_capacity(estimate(mesh, binary)),
        binary,
    };
    w.text("# vtk DataFile Version 3.0\nmeshshot output\n");
    w.text(if binary { "BINARY\n" } else { "ASCII\n" });
    w.text("DATASET POLYDATA\n");

    if !mesh.field_arrays.is_empty() {
        w.field_block(&mesh.field_arrays.iter().collect::<Vec<_>>());
    }

    let n = mesh.positions.len();
    let flat = mesh.positions.flat();
    let ty = if mesh.positions.is_f32() || flat.iter().all(|v| fits(Ty::F32, v)) {
        Ty::F32
    } else {
        Ty::F64
    };
    w.text(&format!("POINTS {n} {}\n", type_name(ty)));
    w.values(ty, flat, 3);

    let verts: Vec<Vec<u32>> = mesh.vertices.iter().map(|&v| vec![v]).collect();
    let lines: Vec<Vec<u32>> = mesh.lines.iter().map(|l| l.to_vec()).collect();
    w.cell_section("VERTICES", &verts);
    w.cell_section("LINES", &lines);
    if !mesh.triangles.is_empty() {
        let t = mesh.triangles.len();
        w.text(&format!("POLYGONS {t} {}\n", 4 * t));
        if binary {
            w.out.reserve(16 * t);
            for tri in &mesh.triangles {
                w.out.extend_from_slice(&3i32.to_be_bytes());
                for &i in tri {
                    w.out.extend_from_slice(&(i as i32).to_be_bytes());
                }
            }
            w.out.push(b'\n');
        } else {
            for tri in &mesh.triangles {
                w.text(&format!("3 {} {} {}\n", tri[0], tri[1], tri[2]));
            }
        }
    }

    let points: Vec<&DataArray> = mesh
        .point_arrays
        .iter()
        .filter(|a| a.values.len() == n * a.components)
        .collect();
    if !points.is_empty() {
        w.text(&format!("POINT_DATA {n}\n"));
        w.attributes(&points);
    }
    let t = mesh.vertices.len() + mesh.lines.len() + mesh.triangles.len();
    let drawn = super::drawn_cell_arrays(mesh);
    let cells: Vec<&DataArray> = drawn.iter().collect();
    if !cells.is_empty() {
        w.text(&format!("CELL_DATA {t}\n"));
        w.attributes(&cells);
    }
    w.out
}

fn estimate(mesh: &Mesh, binary: bool) -> usize {
    let per = if binary { 8 } else { 14 };
    let values = mesh.positions.len() * 3
        + mesh.triangles.len() * 4
        + mesh
            .point_arrays
            .iter()
            .chain(&mesh.cell_arrays)
            .chain(&mesh.field_arrays)
            .map(|a| a.values.len())
            .sum::<usize>();
    1024 + values.saturating_mul(per)
}

/// The on-disk types the writer uses: the library's one scalar type enum.
type Ty = ScalarType;

/// The legacy name the writer gives each type (64-bit integers by VTK's fixed-size names, which
/// mean 8 bytes on every platform).
fn type_name(ty: Ty) -> &'static str {
    match ty {
        Ty::I64 => "vtktypeint64",
        Ty::U64 => "vtktypeuint64",
        other => other.legacy_name(),
    }
}

/// 2^63.
const TWO63: f64 = (1u64 << 63) as f64;

/// Whether `v` is exactly a value of type `ty`.
fn fits(ty: Ty, v: f64) -> bool {
    let int_in = |lo: f64, hi: f64| v.fract() == 0.0 && v >= lo && v <= hi;
    match ty {
        Ty::F64 => true,
        Ty::F32 => v.is_nan() || f64::from(v as f32) == v,
        Ty::Bit => v == 0.0 || v == 1.0,
        Ty::I8 => int_in(-128.0, 127.0),
        Ty::U8 => int_in(0.0, 255.0),
        Ty::I16 => int_in(-32768.0, 32767.0),
        Ty::U16 => int_in(0.0, 65535.0),
        Ty::I32 => int_in(-2147483648.0, 2147483647.0),
        Ty::U32 => int_in(0.0, 4294967295.0),
        // Strictly below 2^63 / 2^64 (those are the first values that do not fit).
        Ty::I64 => v.fract() == 0.0 && (-TWO63..TWO63).contains(&v),
        Ty::U64 => v.fract() == 0.0 && (0.0..2.0 * TWO63).contains(&v),
    }
}

/// The type to write an array in, and the name to write: its own when the values fit.
fn choose(a: &DataArray) -> (Ty, String) {
    let ty = a.data_type;
    if a.values.iter().all(|v| fits(ty, v)) {
        (ty, type_name(ty).to_string())
    } else {
        (Ty::F64, "double".into())
    }
}

/// A name with VTK's `%XX` escapes (`unnamed` for an empty one).
fn encode_name(name: &str) -> String {
    if name.is_empty() {
        return "unnamed".into();
    }
    let mut s = String::with_capacity(name.len());
    for &b in name.as_bytes() {
        if b.is_ascii_graphic() && b != b'%' && b != b'"' {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

/// Shortest round-trip decimal of an `f64`, without a 300-digit expansion of large or tiny values.
fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn fmt_f32(v: f32) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

struct Writer {
    out: Vec<u8>,
    binary: bool,
}

impl Writer {
    /// A classic `KEYWORD n size` cell list (nothing when there are no cells).
    fn cell_section(&mut self, keyword: &str, cells: &[Vec<u32>]) {
        if cells.is_empty() {
            return;
        }
        let size: usize = cells.iter().map(|c| c.len() + 1).sum();
        self.text(&format!("{keyword} {} {size}\n", cells.len()));
        for c in cells {
            if self.binary {
                self.out.extend_from_slice(&(c.len() as i32).to_be_bytes());
                for &i in c {
                    self.out.extend_from_slice(&(i as i32).to_be_bytes());
                }
            } else {
                let ids: Vec<String> = c.iter().map(|i| i.to_string()).collect();
                self.text(&format!("{} {}\n", c.len(), ids.join(" ")));
            }
        }
        if self.binary {
            self.out.push(b'\n');
        }
    }

    fn text(&mut self, s: &str) {
        self.out.extend_from_slice(s.as_bytes());
    }

    /// The data of one array (header already written), `per_line` values per ASCII line.
    fn values(&mut self, ty: Ty, vals: Slice<'_>, per_line: usize) {
        crate::with_slice!(vals, |v| self.values_of(ty, v, per_line))
    }

    /// [`Writer::values`] of values in their storage width.
    fn values_of<T: Real>(&mut self, ty: Ty, vals: &[T], per_line: usize) {
        if self.binary {
            self.binary_values(ty, vals);
            return;
        }
        let per_line = per_line.max(1);
        for (i, v) in vals.iter().enumerate() {
            let v = v.wide();
            let s = match ty {
                Ty::F32 => fmt_f32(v as f32),
                Ty::F64 => fmt_f64(v),
                _ => format!("{}", v as i128),
            };
            self.out.extend_from_slice(s.as_bytes());
            self.out
                .push(if (i + 1) % per_line == 0 { b'\n' } else { b' ' });
        }
        if !vals.len().is_multiple_of(per_line) {
            self.out.push(b'\n');
        }
    }

    fn binary_values<T: Real>(&mut self, ty: Ty, vals: &[T]) {
        let o = &mut self.out;
        match ty {
            Ty::Bit => {
                let mut bytes = vec![0u8; vals.len().div_ceil(8)];
                for (i, v) in vals.iter().enumerate() {
                    if v.wide() != 0.0 {
                        bytes[i / 8] |= 0x80 >> (i % 8);
                    }
                }
                o.extend_from_slice(&bytes);
            }
            Ty::I8 => o.extend(vals.iter().map(|v| v.wide() as i8 as u8)),
            Ty::U8 => o.extend(vals.iter().map(|v| v.wide() as u8)),
            Ty::I16 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as i16).to_be_bytes())),
            Ty::U16 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as u16).to_be_bytes())),
            Ty::I32 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as i32).to_be_bytes())),
            Ty::U32 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as u32).to_be_bytes())),
            Ty::I64 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as i64).to_be_bytes())),
            Ty::U64 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as u64).to_be_bytes())),
            Ty::F32 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&(v.wide() as f32).to_be_bytes())),
            Ty::F64 => vals
                .iter()
                .for_each(|v| o.extend_from_slice(&v.wide().to_be_bytes())),
        }
        o.push(b'\n');
    }

    fn field_block(&mut self, arrays: &[&DataArray]) {
        self.text(&format!("FIELD FieldData {}\n", arrays.len()));
        for a in arrays {
            let (ty, tn) = choose(a);
            self.text(&format!(
                "{} {} {} {tn}\n",
                encode_name(&a.name),
                a.components,
                a.tuples()
            ));
            let used = a.tuples() * a.components;
            self.values(ty, a.values.slice(0..used), a.components.clamp(1, 9));
        }
    }

    /// The arrays of a POINT_DATA / CELL_DATA section.
    fn attributes(&mut self, arrays: &[&DataArray]) {
        let mut fields: Vec<&DataArray> = Vec::new();
        for &a in arrays {
            let name = encode_name(&a.name);
            let c = a.components;
            match a.kind {
                ArrayKind::Scalars if (1..=4).contains(&c) => {
                    let (ty, tn) = choose(a);
                    self.text(&format!("SCALARS {name} {tn} {c}\nLOOKUP_TABLE default\n"));
                    self.values(ty, a.values.as_slice(), c);
                }
                ArrayKind::ColorScalars if c >= 1 => {
                    self.text(&format!("COLOR_SCALARS {name} {c}\n"));
                    if self.binary {
                        self.out.extend(
                            a.values
                                .iter()
                                .map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8),
                        );
                        self.out.push(b'\n');
                    } else {
                        self.values(Ty::F64, a.values.as_slice(), c);
                    }
                }
                ArrayKind::Normals | ArrayKind::Vectors if c == 3 => {
                    let kw = if a.kind == ArrayKind::Normals {
                        "NORMALS"
                    } else {
                        "VECTORS"
                    };
                    let (ty, tn) = choose(a);
                    self.text(&format!("{kw} {name} {tn}\n"));
                    self.values(ty, a.values.as_slice(), 3);
                }
                ArrayKind::Other if (1..=3).contains(&c) => {
                    let (ty, tn) = choose(a);
                    self.text(&format!("TEXTURE_COORDINATES {name} {c} {tn}\n"));
                    self.values(ty, a.values.as_slice(), c);
                }
                ArrayKind::Other if c == 6 || c == 9 => {
                    let kw = if c == 6 { "TENSORS6" } else { "TENSORS" };
                    let (ty, tn) = choose(a);
                    self.text(&format!("{kw} {name} {tn}\n"));
                    self.values(ty, a.values.as_slice(), 3);
                }
                _ => fields.push(a),
            }
        }
        if !fields.is_empty() {
            self.field_block(&fields);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_types() {
        assert!(fits(Ty::F32, 0.5));
        assert!(!fits(Ty::F32, 0.1));
        assert!(fits(Ty::F32, f64::NAN));
        assert!(fits(Ty::U8, 255.0));
        assert!(!fits(Ty::U8, 256.0));
        assert!(!fits(Ty::I32, 1.5));
        assert!(!fits(Ty::I64, TWO63));
        assert!(fits(Ty::I64, -TWO63));
    }

    #[test]
    fn names_are_escaped() {
        assert_eq!(encode_name("a b%"), "a%20b%25");
        assert_eq!(encode_name(""), "unnamed");
    }
}
