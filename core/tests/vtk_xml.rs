//! The VTK XML reader and the .vtp writer against VTK itself: files written by VTK's own writers
//! in every encoding (core/tests/python/make_xml_meshes.py) must read as VTK's own readers read
//! them, exactly; a .vtp must render the same pixels as the legacy .vtk of the same mesh; the
//! .vtp writer's output must read in VTK as the mesh it came from; and damaged files must give
//! a mesh or an error, never a panic or a hang.

use meshshot_core::dataset::{CellType, DataSet};
use meshshot_core::io::{read_datasets, read_mesh, vtk_xml, vtk_xml_write};
use meshshot_core::mesh::{ArrayKind, DataArray, ScalarType};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::build_scene;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

fn python() -> Option<PathBuf> {
    match std::env::var_os("MESHSHOT_PYTHON") {
        None => {
            println!("skipped: MESHSHOT_PYTHON not set (a Python with vtk and numpy is needed)");
            None
        }
        Some(p) => Some(PathBuf::from(p)),
    }
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/make_xml_meshes.py")
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The folder of VTK-written files (generated once per test run), or `None` without Python.
fn generated() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    if std::env::var_os("MESHSHOT_PYTHON").is_none() {
        python(); // says why the test is skipped
        return None;
    }
    DIR.get_or_init(|| {
        let py = python()?;
        let dir = tmp("vtk_xml_generated");
        let st = Command::new(&py).arg(script()).arg(&dir).status().unwrap();
        assert!(
            st.success(),
            "{} {} failed",
            py.display(),
            script().display()
        );
        Some(dir)
    })
    .as_deref()
}

fn manifest(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("manifest.txt"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

// ---------------------------------------------------------------------------------------------
// What VTK read (the dump format of make_xml_meshes.py)

#[derive(Debug, Default)]
struct Expected {
    kind: String,
    name: String,
    dims: [usize; 3],
    points: Vec<f64>,
    types: Vec<u8>,
    offsets: Vec<usize>,
    conn: Vec<u32>,
    faces: BTreeMap<usize, Vec<Vec<u32>>>,
    arrays: Vec<ExpectedArray>,
}

#[derive(Debug)]
struct ExpectedArray {
    place: String,
    name: String,
    kind: String,
    ty: String,
    components: usize,
    values: Vec<f64>,
}

fn unhex(s: &str) -> String {
    if s == "-" {
        return String::new();
    }
    let bytes: Vec<u8> = (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect();
    String::from_utf8(bytes).unwrap()
}

fn numbers(line: &str) -> Vec<f64> {
    line.split_ascii_whitespace()
        .map(|t| match t.parse::<i128>() {
            Ok(i) => i as f64,
            Err(_) => t.parse::<f64>().unwrap(),
        })
        .collect()
}

fn ints<T: std::str::FromStr>(rest: &str) -> Vec<T>
where
    T::Err: std::fmt::Debug,
{
    rest.split_ascii_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

fn parse_dump(path: &Path) -> Vec<Expected> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut out = Vec::new();
    let mut cur = Expected::default();
    while let Some(line) = lines.next() {
        let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
        match key {
            "set" => cur = Expected::default(),
            "kind" => cur.kind = rest.to_string(),
            "name" => cur.name = unhex(rest),
            "dims" => {
                let d: Vec<usize> = ints(rest);
                cur.dims = [d[0], d[1], d[2]];
            }
            "points" => cur.points = numbers(lines.next().unwrap()),
            "cells" => {}
            "types" => cur.types = ints(rest),
            "offsets" => cur.offsets = ints(rest),
            "conn" => cur.conn = ints(rest),
            "faces" => {
                let v: Vec<i64> = ints(rest);
                let mut faces = Vec::new();
                let mut p = 2;
                for _ in 0..v[1] {
                    let n = v[p] as usize;
                    faces.push(v[p + 1..p + 1 + n].iter().map(|&i| i as u32).collect());
                    p += 1 + n;
                }
                cur.faces.insert(v[0] as usize, faces);
            }
            "array" => {
                let f: Vec<&str> = rest.split(' ').collect();
                cur.arrays.push(ExpectedArray {
                    place: f[0].to_string(),
                    name: unhex(f[1]),
                    kind: f[2].to_string(),
                    ty: f[3].to_string(),
                    components: f[4].parse().unwrap(),
                    values: numbers(lines.next().unwrap()),
                });
            }
            "end" => out.push(std::mem::take(&mut cur)),
            other => panic!("{}: unknown dump line {other}", path.display()),
        }
    }
    out
}

fn same_values(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

fn kind_name(k: ArrayKind) -> &'static str {
    match k {
        ArrayKind::Scalars | ArrayKind::ColorScalars => "Scalars",
        ArrayKind::Normals => "Normals",
        ArrayKind::Vectors => "Vectors",
        ArrayKind::Other => "Other",
        ArrayKind::Field => "Field",
    }
}

/// Every difference between what meshshot read and what VTK read.
fn differences(got: &DataSet, want: &Expected) -> Vec<String> {
    let mut d = Vec::new();
    if got.kind.name() != want.kind {
        d.push(format!("kind {} vs VTK's {}", got.kind.name(), want.kind));
    }
    if got.block_name != want.name {
        d.push(format!(
            "block name {:?} vs VTK's {:?}",
            got.block_name, want.name
        ));
    }
    if got.dims != want.dims {
        d.push(format!("dims {:?} vs VTK's {:?}", got.dims, want.dims));
    }
    let pts: Vec<f64> = got.points.iter().flatten().collect();
    if !same_values(&pts, &want.points) {
        d.push(format!(
            "points differ ({} vs VTK's {} values; first difference at {:?})",
            pts.len(),
            want.points.len(),
            pts.iter()
                .zip(&want.points)
                .position(|(a, b)| a.to_bits() != b.to_bits())
        ));
    }
    if !got.kind.is_structured() {
        // VTK names four-corner polys QUAD; meshshot's PolyData polys are TRIANGLE or POLYGON.
        let want_types: Vec<u8> = want
            .types
            .iter()
            .map(|&t| {
                if want.kind == "PolyData" && t == 9 {
                    7
                } else {
                    t
                }
            })
            .collect();
        let types: Vec<u8> = got.cells.types().map(|t| t.0).collect();
        if types != want_types {
            d.push(format!("cell types {types:?} vs VTK's {want_types:?}"));
        }
        let offsets: Vec<usize> = (0..=got.cells.len()).map(|c| got.cells.offset(c)).collect();
        if offsets != want.offsets {
            d.push("cell offsets differ".into());
        }
        if got.cells.connectivity() != want.conn {
            d.push("connectivity differs".into());
        }
        if got.cells.polyhedron_faces != want.faces {
            d.push(format!(
                "polyhedron faces {:?} vs VTK's {:?}",
                got.cells.polyhedron_faces, want.faces
            ));
        }
    }
    for (place, arrays) in [
        ("point", &got.point_arrays),
        ("cell", &got.cell_arrays),
        ("field", &got.field_arrays),
    ] {
        let want_arrays: Vec<&ExpectedArray> =
            want.arrays.iter().filter(|a| a.place == place).collect();
        let names: Vec<&str> = arrays.iter().map(|a| a.name.as_str()).collect();
        let want_names: Vec<&str> = want_arrays.iter().map(|a| a.name.as_str()).collect();
        if names != want_names {
            d.push(format!("{place} arrays {names:?} vs VTK's {want_names:?}"));
            continue;
        }
        for (a, w) in arrays.iter().zip(want_arrays) {
            if kind_name(a.kind) != w.kind
                || a.data_type.xml_name() != w.ty
                || a.components != w.components
            {
                d.push(format!(
                    "{place} array {:?}: {} {} x{} vs VTK's {} {} x{}",
                    a.name,
                    kind_name(a.kind),
                    a.data_type.xml_name(),
                    a.components,
                    w.kind,
                    w.ty,
                    w.components
                ));
            }
            if !same_values(&a.values.to_vec(), &w.values) {
                d.push(format!("{place} array {:?}: values differ", a.name));
            }
        }
    }
    d
}

fn compare_file(dir: &Path, name: &str) -> Vec<String> {
    let path = dir.join(name);
    let want = parse_dump(&dir.join(format!("{name}.dump")));
    let got = match read_datasets(&path) {
        Ok(g) => g,
        Err(e) => return vec![format!("{name}: {e}")],
    };
    if got.len() != want.len() {
        return vec![format!(
            "{name}: {} data sets vs VTK's {}",
            got.len(),
            want.len()
        )];
    }
    let mut out = Vec::new();
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        for d in differences(g, w) {
            out.push(format!("{name} [set {i}]: {d}"));
        }
    }
    out
}

#[test]
fn every_file_vtk_writes_reads_as_vtk_reads_it() {
    let Some(dir) = generated() else { return };
    let files = manifest(dir);
    assert!(files.len() > 150, "only {} generated files", files.len());
    let mut failures = Vec::new();
    let mut sets = 0;
    for name in &files {
        failures.extend(compare_file(dir, name));
        sets += parse_dump(&dir.join(format!("{name}.dump"))).len();
    }
    println!(
        "{} files, {sets} data sets compared with VTK's reader",
        files.len()
    );
    assert!(
        failures.is_empty(),
        "{} differences:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_encoding_is_covered() {
    let Some(dir) = generated() else { return };
    let files = manifest(dir);
    for needle in [
        "_ascii_",
        "_binary_none_",
        "_binary_zlib_",
        "_binary_lz4_",
        "_binary_lzma_",
        "_appended_raw_none_",
        "_appended_raw_lzma_",
        "_appended_b64_zlib_",
        "_u64_",
        "_u32_",
        "_i32.",
        "_i64.",
        ".vti",
        ".vtr",
        ".vts",
        ".vtp",
        ".vtu",
        ".pvtu",
        ".pvtp",
        ".pvti",
        ".pvts",
        ".pvtr",
        ".vtm",
        "be_appended",
        "be_binary_zlib",
        "old_polyhedra",
    ] {
        assert!(
            files.iter().any(|f| f.contains(needle)),
            "no generated file has {needle}"
        );
    }
    // The formats say what was read (for `meshshot info`).
    let sets = read_datasets(&dir.join("ug_appended_b64_lzma_u64_i64.vtu")).unwrap();
    assert!(
        sets[0].format.contains("appended base64") && sets[0].format.contains("lzma"),
        "{}",
        sets[0].format
    );
    let sets = read_datasets(&dir.join("be_binary_zlib.vtp")).unwrap();
    assert!(sets[0].format.contains("big-endian"), "{}", sets[0].format);
}

#[test]
fn a_vtp_renders_the_same_pixels_as_the_legacy_vtk_of_the_same_mesh() {
    let Some(dir) = generated() else { return };
    let xml = read_mesh(&dir.join("render_sphere.vtp")).unwrap();
    let legacy = read_mesh(&dir.join("render_sphere.vtk")).unwrap();
    assert!(xml.triangles.len() > 1000);
    let frame = |m: &meshshot_core::Mesh| {
        let opts = meshshot_core::bench::course_1e_options(m, 500);
        let scene = build_scene(m, &opts).unwrap();
        render(&scene, &RenderOptions::default(), RenderPath::Plain)
    };
    let (a, b) = (frame(&xml), frame(&legacy));
    assert!(a.non_black() > 10_000, "{} pixels drawn", a.non_black());
    assert!(a == b, "the .vtp and the legacy .vtk render differently");
}

// ---------------------------------------------------------------------------------------------
// The writer, read back by VTK

fn writer_mesh(dir: &Path) -> meshshot_core::Mesh {
    let mut m = read_mesh(&dir.join("render_sphere.vtk")).unwrap();
    let t = m.triangles.len() as u32;
    m.triangle_cells = (0..t).collect();
    m.lines = vec![[0, 1], [1, 2], [5, 9]];
    m.line_cells = vec![t, t, t + 1];
    m.vertices = vec![3, 4];
    m.vertex_cells = vec![t + 2, t + 2];
    let cells = t as usize + 3;
    m.cell_arrays = vec![
        DataArray {
            name: "cell id".into(),
            kind: ArrayKind::Scalars,
            data_type: ScalarType::I32,
            components: 1,
            values: (0..cells).map(|c| c as f64 - 5.0).collect(),
        },
        DataArray {
            name: "w & <v>".into(),
            kind: ArrayKind::Vectors,
            data_type: ScalarType::F64,
            components: 3,
            values: (0..3 * cells).map(|i| (i as f64).sqrt()).collect(),
        },
    ];
    m.field_arrays = vec![DataArray {
        name: "time".into(),
        kind: ArrayKind::Field,
        data_type: ScalarType::F32,
        components: 2,
        values: vec![0.5, 1.5, -2.0, 3.25].into(),
    }];
    m
}

#[test]
fn write_vtp_output_reads_in_vtk_as_the_mesh() {
    let Some(dir) = generated() else { return };
    let py = python().unwrap();
    let m = writer_mesh(dir);
    let out = tmp("vtk_xml_writer");
    for binary in [true, false] {
        let path = out.join(if binary {
            "w_binary.vtp"
        } else {
            "w_ascii.vtp"
        });
        vtk_xml_write::write_vtp(&m, &path, binary).unwrap();
        let dump = path.with_extension("dump");
        let st = Command::new(&py)
            .arg(script())
            .arg("--dump")
            .arg(&path)
            .arg(&dump)
            .status()
            .unwrap();
        assert!(st.success(), "VTK could not read {}", path.display());
        let want = parse_dump(&dump);
        assert_eq!(want.len(), 1);
        let w = &want[0];
        let pts: Vec<f64> = m.positions.iter().flatten().collect();
        assert!(same_values(&pts, &w.points), "points");
        // verts, lines, polys: VTK's order.
        let mut types = vec![1u8; m.vertices.len()];
        types.extend(vec![3u8; m.lines.len()]);
        types.extend(vec![5u8; m.triangles.len()]);
        assert_eq!(w.types, types);
        let mut conn: Vec<u32> = m.vertices.clone();
        conn.extend(m.lines.iter().flatten());
        conn.extend(m.triangles.iter().flatten());
        assert_eq!(w.conn, conn);
        let sources: Vec<usize> = m
            .vertex_cells
            .iter()
            .chain(&m.line_cells)
            .chain(&m.triangle_cells)
            .map(|&c| c as usize)
            .collect();
        for (place, arrays) in [("point", &m.point_arrays), ("cell", &m.cell_arrays)] {
            let got: Vec<&ExpectedArray> = w.arrays.iter().filter(|a| a.place == place).collect();
            assert_eq!(got.len(), arrays.len(), "{place} arrays");
            for (a, g) in arrays.iter().zip(got) {
                assert_eq!(g.name, a.name);
                assert_eq!(g.components, a.components);
                assert_eq!(g.kind, kind_name(a.kind), "{}", a.name);
                assert_eq!(g.ty, a.data_type.xml_name(), "{}", a.name);
                let want_values: Vec<f64> = if place == "point" {
                    a.values.to_vec()
                } else {
                    sources.iter().flat_map(|&c| a.tuple(c).to_vec()).collect()
                };
                assert!(same_values(&g.values, &want_values), "{} values", a.name);
            }
        }
        let f: Vec<&ExpectedArray> = w.arrays.iter().filter(|a| a.place == "field").collect();
        assert_eq!(f.len(), 1);
        assert!(same_values(
            &f[0].values,
            &m.field_arrays[0].values.to_vec()
        ));
        // And meshshot reads it back to the same drawing.
        let back = read_mesh(&path).unwrap();
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.lines, m.lines);
        assert_eq!(back.vertices, m.vertices);
    }
}

// ---------------------------------------------------------------------------------------------
// Damaged files

/// Reads `bytes` as if it were the file `path`, on a thread, with a time limit: Ok(true) for a
/// data set, Ok(false) for an error; Err on a panic or a timeout.
fn read_guarded(bytes: Vec<u8>, path: PathBuf, limit: Duration) -> Result<bool, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(|| vtk_xml::read_datasets(&bytes, &path).is_ok());
        let _ = tx.send(r);
    });
    match rx.recv_timeout(limit) {
        Ok(Ok(ok)) => Ok(ok),
        Ok(Err(_)) => Err("panicked".into()),
        Err(_) => Err(format!("took longer than {limit:?}")),
    }
}

#[test]
fn damaged_files_give_a_data_set_or_an_error_never_a_panic_or_a_hang() {
    let Some(dir) = generated() else { return };
    let mut files = manifest(dir);
    files.push("render_sphere.vtp".into());
    let (mut ok, mut errors, mut cases) = (0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let limit = Duration::from_secs(10);
    for name in &files {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap();
        let n = bytes.len();
        let mut variants: Vec<(String, Vec<u8>)> = Vec::new();
        // Truncations: evenly spread, plus the last bytes.
        for k in 0..24 {
            let at = n * k / 24;
            variants.push((format!("cut at {at}"), bytes[..at].to_vec()));
        }
        for at in [
            n.saturating_sub(1),
            n.saturating_sub(7),
            n.saturating_sub(40),
        ] {
            variants.push((format!("cut at {at}"), bytes[..at].to_vec()));
        }
        // Flipped bytes and overwritten words (counts and sizes become huge).
        for _ in 0..24 {
            let mut v = bytes.clone();
            let p = rand() as usize % n;
            v[p] ^= 1 << (rand() % 8);
            variants.push((format!("bit flip at {p}"), v));
        }
        for _ in 0..8 {
            let mut v = bytes.clone();
            let p = rand() as usize % n.saturating_sub(8).max(1);
            for b in v.iter_mut().skip(p).take(8) {
                *b = 0xff;
            }
            variants.push((format!("0xff x 8 at {p}"), v));
        }
        for (what, v) in variants {
            cases += 1;
            match read_guarded(v, path.clone(), limit) {
                Ok(true) => ok += 1,
                Ok(false) => errors += 1,
                Err(e) => failures.push(format!("{name}, {what}: {e}")),
            }
        }
    }
    println!("{cases} damaged files: {ok} read, {errors} errors");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(
        errors > cases / 3,
        "only {errors} of {cases} damaged files were refused"
    );
}

// ---------------------------------------------------------------------------------------------
// Files that refer to files (no Python needed)

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn vtm(files: &[&str]) -> String {
    let mut s = String::from(
        "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\"><vtkMultiBlockDataSet>\n",
    );
    for (i, f) in files.iter().enumerate() {
        s.push_str(&format!(
            "<DataSet index=\"{i}\" name=\"b{i}\" file=\"{f}\"/>\n"
        ));
    }
    s + "</vtkMultiBlockDataSet></VTKFile>\n"
}

const TRIANGLE_VTP: &str = r#"<VTKFile type="PolyData" version="1.0"><PolyData>
<Piece NumberOfPoints="3" NumberOfPolys="1">
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points>
<Polys><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">3</DataArray></Polys>
</Piece></PolyData></VTKFile>"#;

#[test]
fn a_file_that_includes_itself_is_a_clear_error() {
    let d = tmp("vtk_xml_self");
    let p = write(&d, "self.vtm", &vtm(&["self.vtm"]));
    let e = read_datasets(&p).unwrap_err().to_string();
    assert!(
        e.contains("self.vtm -> self.vtm") && e.contains("cannot include itself"),
        "{e}"
    );
    write(&d, "a.vtm", &vtm(&["tri.vtp", "b.vtm"]));
    write(&d, "b.vtm", &vtm(&["a.vtm"]));
    write(&d, "tri.vtp", TRIANGLE_VTP);
    let e = read_datasets(&d.join("a.vtm")).unwrap_err().to_string();
    assert!(e.contains("a.vtm -> b.vtm -> a.vtm"), "{e}");
}

#[test]
fn nesting_without_end_is_refused() {
    let d = tmp("vtk_xml_deep");
    for i in 0..40 {
        write(
            &d,
            &format!("n{i}.vtm"),
            &vtm(&[&format!("n{}.vtm", i + 1)]),
        );
    }
    write(&d, "n40.vtm", &vtm(&["tri.vtp"]));
    write(&d, "tri.vtp", TRIANGLE_VTP);
    let e = read_datasets(&d.join("n0.vtm")).unwrap_err().to_string();
    assert!(e.contains("levels deep"), "{e}");
    // Within the limit it reads, with the block's name.
    let sets = read_datasets(&d.join("n35.vtm")).unwrap();
    assert_eq!(sets.len(), 1);
    assert_eq!(sets[0].block_name, "b0");
    assert_eq!(
        sets[0].cells.types().collect::<Vec<_>>(),
        [CellType::TRIANGLE]
    );
}

#[test]
fn a_missing_or_bad_piece_names_the_piece_and_the_summary() {
    let d = tmp("vtk_xml_pieces");
    let summary = r#"<VTKFile type="PPolyData" version="1.0"><PPolyData GhostLevel="0">
<Piece Source="tri.vtp"/>
<Piece Source="missing.vtp"/>
</PPolyData></VTKFile>"#;
    write(&d, "tri.vtp", TRIANGLE_VTP);
    let p = write(&d, "s.pvtp", summary);
    let e = read_datasets(&p).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("missing.vtp") && s.contains("Piece 1") && s.contains("s.pvtp"),
        "{s}"
    );
    assert_eq!(e.io_kind(), Some(std::io::ErrorKind::NotFound));
    write(&d, "missing.vtp", &TRIANGLE_VTP.replace("0 1 2", "0 1 7"));
    let s = read_datasets(&p).unwrap_err().to_string();
    assert!(
        s.contains("missing.vtp (Piece 1 Source=\"missing.vtp\" of ")
            && s.contains("Piece 0 / Polys / DataArray \"connectivity\"")
            && s.contains("point id 7"),
        "{s}"
    );
    write(&d, "missing.vtp", TRIANGLE_VTP);
    let sets = read_datasets(&p).unwrap();
    assert_eq!(sets.len(), 2);
    assert_eq!(sets[1].block_name, "missing.vtp");
    let mesh = read_mesh(&p).unwrap();
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5]]);
}
