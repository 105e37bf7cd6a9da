//! The legacy VTK reader and writer: the course's two files (through `MESHSHOT_REFDATA`) and
//! hand-made ASCII, BINARY and 5.x files in, checked meshes (and round trips) out.

mod common;
use common::refdata;

use meshshot_core::io::vtk::parse_vtk;
use meshshot_core::io::vtk_write::vtk_bytes;
use meshshot_core::mesh::{ArrayKind, DataArray};
use meshshot_core::Mesh;

fn close6(a: [f64; 3], b: [f64; 3]) {
    for k in 0..3 {
        assert!(
            (a[k] - b[k]).abs() <= 5e-7 * b[k].abs().max(1.0),
            "{a:?} != {b:?} to 6 decimals"
        );
    }
}

/// Every triangle index is in range and every array has a consistent length.
fn assert_consistent(m: &Mesh) {
    let n = m.positions.len();
    for t in &m.triangles {
        assert!(t.iter().all(|&i| (i as usize) < n), "{t:?} with {n} points");
    }
    for a in &m.point_arrays {
        assert_eq!(a.values.len(), n * a.components, "point array {}", a.name);
    }
    for a in m.cell_arrays.iter().chain(&m.field_arrays) {
        assert!(a.components == 0 || a.values.len() % a.components == 0);
    }
}

/// Same positions, triangles and arrays (names, kinds, components, values; the data type too,
/// except for colour scalars, which are bytes in BINARY files and floats in ASCII ones).
fn assert_same(m: &Mesh, back: &Mesh) {
    assert_eq!(back.positions, m.positions);
    assert_eq!(back.triangles, m.triangles);
    assert_eq!(back.field_arrays, m.field_arrays);
    assert_eq!(back.point_arrays.len(), m.point_arrays.len());
    for (a, b) in m.point_arrays.iter().zip(&back.point_arrays) {
        assert_eq!(
            (&b.name, b.kind, b.components),
            (&a.name, a.kind, a.components)
        );
        assert_eq!(b.values, a.values, "{}", a.name);
        if a.kind != ArrayKind::ColorScalars {
            assert_eq!(b.data_type, a.data_type, "{}", a.name);
        }
    }
}

fn arr<'a>(arrays: &'a [DataArray], name: &str) -> &'a DataArray {
    arrays
        .iter()
        .find(|a| a.name == name)
        .unwrap_or_else(|| panic!("no array {name}"))
}

fn parse(text: &[u8]) -> Mesh {
    match parse_vtk(text, "test.vtk") {
        Ok(m) => {
            assert_consistent(&m);
            m
        }
        Err(e) => panic!("{e}"),
    }
}

// --- the course's files ----------------------------------------------------------------------

#[test]
fn course_1d_binary_file() {
    let Some(path) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let m = meshshot_core::io::vtk::read_vtk_file(&path).unwrap();
    assert_consistent(&m);
    assert_eq!(m.format, "legacy VTK 3.0, BINARY, POLYDATA");
    assert_eq!(m.positions.len(), 24538);
    assert_eq!(m.triangles.len(), 42281);
    assert_eq!(m.stats, Default::default());
    let t = m.triangles[0];
    close6(
        m.positions.get(t[0] as usize),
        [551.020447, 877.551086, -0.953298],
    );
    close6(
        m.positions.get(t[1] as usize),
        [539.305847, 877.551086, -0.938775],
    );
    close6(
        m.positions.get(t[2] as usize),
        [551.020447, 864.702820, -0.938775],
    );

    let base = arr(&m.field_arrays, "base_index");
    assert_eq!(
        (base.kind, base.data_type.legacy_name()),
        (ArrayKind::Field, "int")
    );
    assert_eq!(
        (base.components, base.tuples(), base.values.to_vec()),
        (1, 3, vec![0.0; 3])
    );
    let bounds = arr(&m.field_arrays, "avtOriginalBounds");
    assert_eq!(bounds.data_type.legacy_name(), "double");
    assert_eq!(bounds.values, vec![-10.0, 10.0, -10.0, 10.0, -10.0, 10.0]);

    let s = m.default_scalar().unwrap();
    assert_eq!(
        (s.name.as_str(), s.data_type.legacy_name()),
        ("hardyglobal", "float")
    );
    assert_eq!(s.tuples(), 24538);
    let (lo, hi) = s.range(0).unwrap();
    assert!(
        (1.0..6.0).contains(&lo) && (1.0..6.0).contains(&hi),
        "{lo} {hi}"
    );
    let nrm = m.point_normals().unwrap();
    assert_eq!(
        (nrm.name.as_str(), nrm.data_type.legacy_name()),
        ("Normals", "float")
    );
    let (x, y) = (m.bounds().unwrap().0, m.bounds().unwrap().1);
    assert!(x[0] >= 0.0 && y[0] <= 1000.0 && x[2] >= -1.0 && y[2] <= 0.0);
}

#[test]
fn course_2021_ascii_file() {
    let Some(path) = refdata("2021/proj1f_geometry.vtk") else {
        return;
    };
    let m = meshshot_core::io::vtk::read_vtk_file(&path).unwrap();
    assert_consistent(&m);
    assert_eq!(m.format, "legacy VTK 4.2, ASCII, POLYDATA");
    assert_eq!(m.positions.len(), 25845);
    assert_eq!(m.triangles.len(), 14702);
    assert_eq!(m.stats, Default::default());
    let t = m.triangles[0];
    assert_eq!(t, [7314, 0, 28]);
    close6(m.positions.get(t[0] as usize), [-4.50408, -9.3236, 6.75384]);
    close6(
        m.positions.get(t[1] as usize),
        [-4.50872, -9.27984, 7.13056],
    );
    close6(m.positions.get(t[2] as usize), [-4.81912, -9.29824, 6.9384]);
    // Double points keep their decimal value exactly.
    assert_eq!(m.positions.get(0), [-4.50872, -9.27984, 7.13056]);

    let b = arr(&m.field_arrays, "avtOriginalBounds");
    assert_eq!(b.values.get(0), 3.0344);
    let vd = arr(&m.field_arrays, "VolumeDependent");
    assert_eq!(
        (vd.data_type.legacy_name(), vd.values.to_vec()),
        ("bit", vec![0.0])
    );
    let s = m.default_scalar().unwrap();
    assert_eq!(
        (s.name.as_str(), s.data_type.legacy_name()),
        ("hardyglobal", "double")
    );
    assert_eq!(s.values.get(0), 4.3526517661);
    let n = m.point_normals().unwrap();
    assert_eq!(n.data_type.legacy_name(), "float");
    // `float` tokens are read as f32, as VTK does.
    assert_eq!(n.values.get(0), f64::from(-0.012572f32));
}

#[test]
fn course_files_round_trip_through_the_writer() {
    for rel in ["2016/1d/proj1d_geometry.vtk", "2021/proj1f_geometry.vtk"] {
        let Some(path) = refdata(rel) else {
            return;
        };
        let m = meshshot_core::io::vtk::read_vtk_file(&path).unwrap();
        for binary in [false, true] {
            let back = parse(&vtk_bytes(&m, binary));
            assert_same(&m, &back);
        }
    }
}

// --- hand-made files -------------------------------------------------------------------------

const ASCII: &str = "# vtk DataFile Version 2.0
a hand-made file
ASCII
dataset polydata
FIELD FieldData 1
when%20made 1 2 int
7 -8
points 7 float
0 0 0  1 0 0  1 1 0  0 1 0
2 0 0  2 1 0  3 1 0
METADATA
INFORMATION 0

VERTICES 1 2
1 0
LINES 1 3
2 0 1
POLYGONS 4 14
3 0 1 2
4 0 1 2 3
2 4 5
1 6
TRIANGLE_STRIPS 1 6
5 1 4 2 5 6
CELL_DATA 7
SCALARS cellid int
LOOKUP_TABLE default
0 1 2 3 4 5 6
POINT_DATA 7
SCALARS temp double 2
LOOKUP_TABLE my_table
1.5 2.5 3.5 4.5 5.5 6.5 7.5 8.5 9.5 10.5 11.5 12.5 13.5 14.5
LOOKUP_TABLE my_table 2
0 0 0 1  1 1 1 1
color_scalars rgb 3
0.1 0.2 0.3 0 0 0 1 1 1 0.5 0.5 0.5 0 0 0 0 0 0 0 0 0
NORMALS n float
0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1
VECTORS v short
1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 -21
TEXTURE_COORDINATES uv 2 float
0 0 1 0 1 1 0 1 0 0 0 0 0 0
TENSORS t6 float
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
FIELD attrs 2
flags 1 7 unsigned_char
1 2 3 4 5 6 255
big 1 7 vtkIdType
10 20 30 40 50 60 70
METADATA
COMPONENT_NAMES
x

";

#[test]
fn hand_made_ascii() {
    let m = parse(ASCII.as_bytes());
    assert_eq!(m.format, "legacy VTK 2.0, ASCII, POLYDATA");
    assert_eq!(m.positions.len(), 7);
    assert_eq!(
        m.triangles,
        vec![
            [0, 1, 2],
            [0, 1, 2],
            [0, 2, 3],
            // strip 1 4 2 5 6: (1,4,2), (2,4,5) flipped, (2,5,6)
            [1, 4, 2],
            [2, 4, 5],
            [2, 5, 6],
        ]
    );
    let s = &m.stats;
    assert_eq!(s.polygons_split, 1);
    assert_eq!(s.triangles_from_splits, 1 + 2);
    assert_eq!(s.strips, 1);
    assert_eq!(s.degenerate_cells, 2);
    // The vertex and the line are drawn (they were ignored before lines and points were drawn).
    assert_eq!(s.ignored_cells, 0);
    assert_eq!(m.vertices, vec![0]);
    assert_eq!(m.lines, vec![[0, 1]]);
    assert_eq!(s.nonfinite_triangles, 0);

    let f = arr(&m.field_arrays, "when made");
    assert_eq!((f.components, f.values.to_vec()), (1, vec![7.0, -8.0]));
    let c = arr(&m.cell_arrays, "cellid");
    assert_eq!(c.values.len(), 7);

    let t = arr(&m.point_arrays, "temp");
    assert_eq!(
        (t.kind, t.components, t.values.get(13)),
        (ArrayKind::Scalars, 2, 14.5)
    );
    let rgb = arr(&m.point_arrays, "rgb");
    assert_eq!(
        (rgb.kind, rgb.data_type.legacy_name()),
        (ArrayKind::ColorScalars, "float")
    );
    assert_eq!(rgb.values.slice(0..3), [0.1, 0.2, 0.3]);
    assert_eq!(arr(&m.point_arrays, "n").kind, ArrayKind::Normals);
    let v = arr(&m.point_arrays, "v");
    assert_eq!(
        (v.kind, v.data_type.legacy_name(), v.values.get(20)),
        (ArrayKind::Vectors, "short", -21.0)
    );
    let uv = arr(&m.point_arrays, "uv");
    assert_eq!((uv.kind, uv.components), (ArrayKind::Other, 2));
    assert_eq!(arr(&m.point_arrays, "t6").components, 9);
    let flags = arr(&m.point_arrays, "flags");
    assert_eq!((flags.kind, flags.values.get(6)), (ArrayKind::Field, 255.0));
    assert_eq!(arr(&m.point_arrays, "big").values.get(6), 70.0);
    assert_eq!(m.point_arrays.len(), 8);

    // The same file with CRLF line ends and upper-case keywords reads the same.
    let crlf = ASCII
        .replace('\n', "\r\n")
        .replace("dataset polydata", "DATASET POLYDATA");
    let m2 = parse(crlf.as_bytes());
    assert_eq!(m2.triangles, m.triangles);
    assert_eq!(m2.point_arrays, m.point_arrays);

    // Round trips.
    for binary in [false, true] {
        let back = parse(&vtk_bytes(&m, binary));
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.field_arrays, m.field_arrays);
        assert_eq!((&back.vertices, &back.lines), (&m.vertices, &m.lines));
        // Cell arrays are written with one tuple per drawn primitive (vertex, line, triangles),
        // each its input cell's: cells 0 (vertex), 1 (line), 2 (triangle), 3 (a quad: two
        // triangles) and 6 (the strip: three); the degenerate cells 4 and 5 draw nothing.
        let c = arr(&back.cell_arrays, "cellid");
        assert_eq!(c.values, vec![0.0, 1.0, 2.0, 3.0, 3.0, 6.0, 6.0, 6.0]);
        for a in &m.point_arrays {
            let b = arr(&back.point_arrays, &a.name);
            assert_eq!(b.kind, a.kind, "{}", a.name);
            assert_eq!(b.components, a.components, "{}", a.name);
            if a.kind == ArrayKind::ColorScalars && binary {
                for (x, y) in a.values.iter().zip(&b.values) {
                    assert!((x - y).abs() <= 0.51 / 255.0);
                }
            } else {
                assert_eq!(b.values, a.values, "{} binary={binary}", a.name);
            }
        }
    }
}

#[test]
fn nonfinite_corners_drop_their_triangles() {
    let text = "# vtk DataFile Version 3.0\nnan\nASCII\nDATASET POLYDATA\n\
        POINTS 5 double\n0 0 0 1 0 0 0 1 0 nan 0 0 0 inf 0\n\
        POLYGONS 3 12\n3 0 1 2\n3 0 1 3\n3 4 1 2\n";
    let m = parse(text.as_bytes());
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.stats.nonfinite_triangles, 2);
}

/// A BINARY file built byte by byte.
struct Bin(Vec<u8>);

impl Bin {
    fn new(version: &str) -> Bin {
        Bin(
            format!("# vtk DataFile Version {version}\nbinary test\nBINARY\nDATASET POLYDATA\n")
                .into_bytes(),
        )
    }
    fn text(mut self, s: &str) -> Bin {
        self.0.extend_from_slice(s.as_bytes());
        self
    }
    fn f32s(mut self, v: &[f32]) -> Bin {
        v.iter()
            .for_each(|x| self.0.extend_from_slice(&x.to_be_bytes()));
        self.0.push(b'\n');
        self
    }
    fn f64s(mut self, v: &[f64]) -> Bin {
        v.iter()
            .for_each(|x| self.0.extend_from_slice(&x.to_be_bytes()));
        self.0.push(b'\n');
        self
    }
    fn i32s(mut self, v: &[i32]) -> Bin {
        v.iter()
            .for_each(|x| self.0.extend_from_slice(&x.to_be_bytes()));
        self.0.push(b'\n');
        self
    }
    fn i64s(mut self, v: &[i64]) -> Bin {
        v.iter()
            .for_each(|x| self.0.extend_from_slice(&x.to_be_bytes()));
        self.0.push(b'\n');
        self
    }
    fn bytes(mut self, v: &[u8]) -> Bin {
        self.0.extend_from_slice(v);
        self.0.push(b'\n');
        self
    }
}

fn binary_file() -> Vec<u8> {
    Bin::new("3.0")
        .text("FIELD FieldData 2\nflags 1 10 bit\n")
        .bytes(&[0b1000_0001, 0b0100_0000])
        .text("bounds 2 1 double\n")
        .f64s(&[-1.5, 2.25])
        .text("POINTS 5 float\n")
        .f32s(&[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0., 2., 2., 0.5])
        .text("POLYGONS 2 9\n")
        .i32s(&[4, 0, 1, 2, 3, 3, 1, 4, 2])
        .text("TRIANGLE_STRIPS 1 5\n")
        .i32s(&[4, 0, 1, 3, 2])
        .text("POINT_DATA 5\nSCALARS s float\nLOOKUP_TABLE default\n")
        .f32s(&[1., 2., 3., 4., 5.])
        .text("COLOR_SCALARS c 4\n")
        .bytes(&[
            0, 51, 255, 255, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
        ])
        .text("LOOKUP_TABLE lut 1\n")
        .bytes(&[1, 2, 3, 4])
        .text("NORMALS Normals double\n")
        .f64s(&[0., 0., 1., 0., 0., 1., 0., 0., 1., 0., 0., 1., 0., 0., -1.])
        .text("FIELD f 1\nids 1 5 vtkIdType\n")
        .i32s(&[10, 11, 12, 13, -14])
        .text("CELL_DATA 3\nSCALARS ci long\nLOOKUP_TABLE default\n")
        .i64s(&[1, -2, 3])
        .0
}

#[test]
fn hand_made_binary() {
    let m = parse(&binary_file());
    assert_eq!(m.format, "legacy VTK 3.0, BINARY, POLYDATA");
    assert_eq!(
        m.triangles,
        vec![[0, 1, 2], [0, 2, 3], [1, 4, 2], [0, 1, 3], [3, 1, 2]]
    );
    assert_eq!(m.stats.polygons_split, 1);
    assert_eq!(m.stats.strips, 1);
    assert_eq!(m.stats.triangles_from_splits, 2);
    let flags = arr(&m.field_arrays, "flags");
    assert_eq!(flags.values, vec![1., 0., 0., 0., 0., 0., 0., 1., 0., 1.]);
    assert_eq!(arr(&m.field_arrays, "bounds").values, vec![-1.5, 2.25]);
    assert_eq!(m.positions.get(4), [2.0, 2.0, 0.5]);
    assert_eq!(m.default_scalar().unwrap().values, vec![1., 2., 3., 4., 5.]);
    let c = arr(&m.point_arrays, "c");
    assert_eq!(
        (c.kind, c.components, c.data_type.legacy_name()),
        (ArrayKind::ColorScalars, 4, "unsigned_char")
    );
    assert_eq!(c.values.slice(..4), [0.0, 0.2, 1.0, 1.0]);
    assert_eq!(m.point_normals().unwrap().values.get(14), -1.0);
    let ids = arr(&m.point_arrays, "ids");
    assert_eq!((ids.kind, ids.values.get(4)), (ArrayKind::Field, -14.0));
    assert_eq!(arr(&m.cell_arrays, "ci").values, vec![1.0, -2.0, 3.0]);

    // No newline after a block, or blank lines before the next keyword: read the same.
    let mut tight = Vec::new();
    tight.extend_from_slice(
        b"# vtk DataFile Version 3.0\nx\nBINARY\nDATASET POLYDATA\nPOINTS 3 float\n",
    );
    for v in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        tight.extend_from_slice(&v.to_be_bytes());
    }
    tight.extend_from_slice(b"\n\n  \nPOLYGONS 1 4\n");
    for v in [3i32, 0, 1, 2] {
        tight.extend_from_slice(&v.to_be_bytes());
    }
    let m2 = parse(&tight);
    assert_eq!(m2.triangles, vec![[0, 1, 2]]);

    for binary in [false, true] {
        let back = parse(&vtk_bytes(&m, binary));
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.triangles, m.triangles);
        assert_same(&m, &back);
    }
}

#[test]
fn version_5_layouts() {
    let ascii = "# vtk DataFile Version 5.1\nv5\nASCII\nDATASET POLYDATA\n\
        POINTS 4 float\n0 0 0 1 0 0 1 1 0 0 1 0\n\
        POLYGONS 3 7\nOFFSETS vtktypeint64\n0 4 7\nCONNECTIVITY vtktypeint64\n0 1 2 3 0 2 3\n\
        TRIANGLE_STRIPS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 3 2\n\
        CELL_DATA 3\nSCALARS k int 1\nLOOKUP_TABLE default\n5 6 7\n";
    let m = parse(ascii.as_bytes());
    assert_eq!(m.format, "legacy VTK 5.1, ASCII, POLYDATA");
    assert_eq!(
        m.triangles,
        vec![[0, 1, 2], [0, 2, 3], [0, 2, 3], [0, 1, 3], [3, 1, 2]]
    );
    assert_eq!(arr(&m.cell_arrays, "k").values, vec![5., 6., 7.]);

    let bin = Bin::new("5.1")
        .text("POINTS 4 double\n")
        .f64s(&[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.])
        .text("POLYGONS 3 7\nOFFSETS vtktypeint64\n")
        .i64s(&[0, 4, 7])
        .text("CONNECTIVITY vtktypeint64\n")
        .i64s(&[0, 1, 2, 3, 0, 2, 3])
        .text("POINT_DATA 4\nFIELD FieldData 1\nw 1 4 int\n")
        .i32s(&[1, 2, 3, 4])
        .text("METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n");
    let m = parse(&bin.0);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
    assert_eq!(arr(&m.point_arrays, "w").values, vec![1., 2., 3., 4.]);
}

#[test]
fn unstructured_grid() {
    let text = "# vtk DataFile Version 3.0\nug\nASCII\nDATASET UNSTRUCTURED_GRID\n\
        POINTS 5 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1\n\
        CELLS 4 19\n3 0 1 2\n4 0 1 2 3\n4 0 1 2 4\n4 0 1 3 2\n\
        CELL_TYPES 4\n5\n9\n10\n8\n\
        CELL_DATA 4\nSCALARS c float\nLOOKUP_TABLE default\n1 2 3 4\n";
    let m = parse(text.as_bytes());
    assert_eq!(m.format, "legacy VTK 3.0, ASCII, UNSTRUCTURED_GRID");
    // The triangle, the quad's fan, the tetra's four faces (it is the only volume cell, so all
    // are exterior; vtkTetra's faces are (0,1,3) (1,2,3) (2,0,3) (0,2,1) of its corners
    // 0 1 2 4), then the pixel 0 1 3 2 as the quad 0 1 2 3.
    let sorted = |t: [u32; 3]| {
        let mut t = t;
        t.sort();
        t
    };
    assert_eq!(m.triangles.len(), 1 + 2 + 4 + 2);
    assert_eq!(m.triangles[..3], [[0, 1, 2], [0, 1, 2], [0, 2, 3]]);
    let tetra: Vec<[u32; 3]> = m.triangles[3..7].iter().map(|&t| sorted(t)).collect();
    assert_eq!(tetra, vec![[0, 1, 4], [1, 2, 4], [0, 2, 4], [0, 1, 2]]);
    assert_eq!(m.triangles[7..], [[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.stats.ignored_cells, 0);
    assert_eq!(m.stats.polygons_split, 2);
    assert_eq!(arr(&m.cell_arrays, "c").values.len(), 4);
}

#[test]
fn writer_picks_double_when_needed_and_writes_atomically() {
    let m = Mesh {
        format: "test".into(),
        positions: vec![[0.1, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1e300]].into(),
        triangles: vec![[0, 1, 2]],
        point_arrays: vec![DataArray {
            name: "odd name".into(),
            kind: ArrayKind::Scalars,
            data_type: meshshot_core::mesh::ScalarType::I32,
            components: 1,
            values: vec![1.0, 2.5, -3.0].into(),
        }],
        cell_arrays: vec![DataArray {
            name: "per_tri".into(),
            kind: ArrayKind::Vectors,
            data_type: meshshot_core::mesh::ScalarType::F32,
            components: 3,
            values: vec![0.5, 0.25, -1.0].into(),
        }],
        ..Mesh::default()
    };
    for binary in [false, true] {
        let bytes = vtk_bytes(&m, binary);
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("POINTS 3 double"), "{text}");
        assert!(text.contains("SCALARS odd%20name double 1"), "{text}");
        let back = parse(&bytes);
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.point_arrays[0].values, m.point_arrays[0].values);
        assert_eq!(back.point_arrays[0].name, "odd name");
        assert_eq!(back.cell_arrays, m.cell_arrays);
    }
    let dir = std::env::temp_dir().join(format!("meshshot-vtkw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("out.vtk");
    meshshot_core::io::vtk_write::write_vtk(&m, &path, true).unwrap();
    let back = meshshot_core::io::vtk::read_vtk_file(&path).unwrap();
    assert_eq!(back.positions, m.positions);
    std::fs::remove_dir_all(&dir).unwrap();
}
