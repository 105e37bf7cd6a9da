//! The STL, PLY and OBJ readers and writers against references nobody here wrote: files
//! written by trimesh, meshio, numpy (numpy-stl's layout), VTK's writers and by hand (through
//! `MESHSHOT_PYTHON`, tests/python/make_stl_ply_obj.py) in; the points and cells VTK's own
//! readers make of them, and images rendered from VTK's output (legacy `.vtk`), to compare with.
//! Also: write-then-read round trips, and corrupted files (truncated, bytes flipped).

use meshshot_core::dataset::{CellType, DataSet};
use meshshot_core::framing::{general_options, ViewSpec};
use meshshot_core::io::{self, obj, ply, stl};
use meshshot_core::mesh::{ArrayKind, ScalarType};
use meshshot_core::render::{render, RenderPath};
use meshshot_core::scene::build_scene;
use meshshot_core::{Framebuffer, Mesh};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The generated files' folder, made once per test run; `None` (with a note) without Python.
fn generated() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        let Some(py) = std::env::var_os("MESHSHOT_PYTHON") else {
            println!("skipped: MESHSHOT_PYTHON not set (needed to write the STL/PLY/OBJ files)");
            return None;
        };
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("stl_ply_obj");
        let script =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/make_stl_ply_obj.py");
        let out = std::process::Command::new(py)
            .arg(&script)
            .arg(&dir)
            .output()
            .expect("MESHSHOT_PYTHON is set but cannot be run");
        assert!(
            out.status.success(),
            "{} failed ({}):\n{}",
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        Some(dir)
    })
    .as_deref()
}

struct Case {
    name: String,
    ext: String,
    exact_image: bool,
}

fn cases(dir: &Path) -> Vec<Case> {
    let text = std::fs::read_to_string(dir.join("cases.txt")).unwrap();
    let v: Vec<Case> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            Case {
                name: w[0].into(),
                ext: w[1].into(),
                exact_image: w[2] == "exact",
            }
        })
        .collect();
    assert!(v.len() >= 15, "{} cases", v.len());
    v
}

/// What VTK's reader made of a file (see the script's `dump`).
#[derive(Default)]
struct Dump {
    points: Vec<[f64; 3]>,
    verts: Vec<Vec<u32>>,
    lines: Vec<Vec<u32>>,
    polys: Vec<Vec<u32>>,
    /// (name, VTK type, components, values)
    arrays: Vec<(String, String, usize, Vec<f64>)>,
    expect_edges: Option<Vec<u32>>,
    /// (point or cell, name, values) of what VTK's reader does not read.
    expect_arrays: Vec<(bool, String, Vec<f64>)>,
}

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|t| t.parse().unwrap()).collect()
}

fn read_dump(p: &Path) -> Dump {
    let text = std::fs::read_to_string(p).unwrap();
    let mut it = text.lines();
    let mut d = Dump::default();
    while let Some(line) = it.next() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w[0] {
            "points" => {
                for _ in 0..w[1].parse::<usize>().unwrap() {
                    let v = nums(it.next().unwrap());
                    d.points.push([v[0], v[1], v[2]]);
                }
            }
            "verts" | "lines" | "polys" => {
                let cells: Vec<Vec<u32>> = (0..w[1].parse::<usize>().unwrap())
                    .map(|_| {
                        nums(it.next().unwrap())[1..]
                            .iter()
                            .map(|&v| v as u32)
                            .collect()
                    })
                    .collect();
                match w[0] {
                    "verts" => d.verts = cells,
                    "lines" => d.lines = cells,
                    _ => d.polys = cells,
                }
            }
            "parray" => {
                let (nc, nt): (usize, usize) = (w[3].parse().unwrap(), w[4].parse().unwrap());
                let mut vals = Vec::new();
                for _ in 0..nt {
                    vals.extend(nums(it.next().unwrap()));
                }
                assert_eq!(vals.len(), nc * nt);
                d.arrays.push((w[1].into(), w[2].into(), nc, vals));
            }
            "expect" => match w[1] {
                "edges" => {
                    d.expect_edges =
                        Some(nums(&w[2..].join(" ")).iter().map(|&v| v as u32).collect())
                }
                "parray" | "carray" => {
                    d.expect_arrays
                        .push((w[1] == "parray", w[2].into(), nums(&w[4..].join(" "))))
                }
                other => panic!("unknown expect {other}"),
            },
            other => panic!("unknown dump line {other}"),
        }
    }
    d
}

/// Equal point lists, reported by count and first difference (not two long dumps).
fn assert_points_eq(what: &str, ours: &[[f64; 3]], theirs: &[[f64; 3]]) {
    assert_eq!(ours.len(), theirs.len(), "{what}: point count");
    if let Some(i) = (0..ours.len()).find(|&i| ours[i] != theirs[i]) {
        panic!(
            "{what}: point {i} is {:?}, VTK's is {:?}",
            ours[i], theirs[i]
        );
    }
}

fn read_one(p: &Path) -> DataSet {
    let mut sets = io::read_datasets(p).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sets.len(), 1, "{}", p.display());
    sets.pop().unwrap()
}

/// Our cells of the given types, as point lists.
fn cells_of(set: &DataSet, types: &[CellType]) -> Vec<Vec<u32>> {
    (0..set.cells.len())
        .filter(|&c| types.contains(&set.cells.cell_type(c)))
        .map(|c| set.cells.cell(c).to_vec())
        .collect()
}

fn coords(points: &[[f64; 3]], cells: &[Vec<u32>]) -> Vec<Vec<[f64; 3]>> {
    cells
        .iter()
        .map(|c| c.iter().map(|&i| points[i as usize]).collect())
        .collect()
}

#[test]
fn readers_give_what_vtk_readers_give() {
    let Some(dir) = generated() else { return };
    for case in cases(dir) {
        let file = dir.join(format!("{}.{}", case.name, case.ext));
        let set = read_one(&file);
        let vtk = read_dump(&dir.join(format!("{}.dump", case.name)));
        let n = &case.name;
        let polys = cells_of(&set, &[CellType::TRIANGLE, CellType::POLYGON]);
        let lines = cells_of(&set, &[CellType::LINE, CellType::POLY_LINE]);
        let verts = cells_of(&set, &[CellType::VERTEX, CellType::POLY_VERTEX]);
        assert_eq!(
            polys.len() + lines.len() + verts.len(),
            set.cells.len(),
            "{n}: unexpected cell types {:?}",
            set.cells.count_by_type()
        );
        // Cell types follow the corner counts.
        for (c, t) in set.cells.types().enumerate() {
            let k = set.cells.cell(c).len();
            let want = match t {
                CellType::TRIANGLE | CellType::POLYGON => {
                    if k == 3 {
                        CellType::TRIANGLE
                    } else {
                        CellType::POLYGON
                    }
                }
                CellType::LINE | CellType::POLY_LINE => {
                    if k == 2 {
                        CellType::LINE
                    } else {
                        CellType::POLY_LINE
                    }
                }
                _ => {
                    if k == 1 {
                        CellType::VERTEX
                    } else {
                        CellType::POLY_VERTEX
                    }
                }
            };
            assert_eq!(t, want, "{n}: cell {c} with {k} points");
        }
        let shares_points = set.points.len() == vtk.points.len();
        if case.ext != "obj" || shares_points {
            assert_points_eq(n, &set.points.to_f64_vec(), &vtk.points);
            assert_eq!(polys, vtk.polys, "{n}: polygons");
            assert_eq!(verts, vtk.verts, "{n}: vertices");
        } else {
            // vtkOBJReader gives every corner its own point once normals or texture
            // coordinates appear: compare corner coordinates.
            assert_eq!(
                coords(&set.points.to_f64_vec(), &polys),
                coords(&vtk.points, &vtk.polys),
                "{n}: polygons"
            );
            assert!(
                vtk.verts.is_empty()
                    && vtk.lines.is_empty()
                    && verts.is_empty()
                    && lines.is_empty()
            );
        }
        match (&vtk.expect_edges, case.ext.as_str()) {
            (Some(e), _) => {
                // VTK's PLY reader ignores edges: the script's own data is the reference.
                let want: Vec<Vec<u32>> = e.chunks(2).map(|c| c.to_vec()).collect();
                assert_eq!(lines, want, "{n}: edges");
            }
            (None, _) if shares_points => assert_eq!(lines, vtk.lines, "{n}: lines"),
            _ => {}
        }
        if case.ext == "stl" {
            assert!(
                set.point_arrays.is_empty() && set.cell_arrays.is_empty(),
                "{n}"
            );
        }

        // Arrays VTK's reader makes, by name.
        for (name, ty, nc, vals) in &vtk.arrays {
            match name.as_str() {
                "Normals" if case.exact_image => {
                    let ours = set
                        .point_arrays
                        .iter()
                        .find(|a| a.kind == ArrayKind::Normals)
                        .unwrap_or_else(|| panic!("{n}: no Normals"));
                    assert_eq!((ours.name.as_str(), ours.components), ("Normals", 3));
                    if shares_points {
                        assert_eq!(&ours.values, vals, "{n}: Normals");
                    } else {
                        for (oc, vc) in polys.iter().zip(&vtk.polys) {
                            for (&o, &v) in oc.iter().zip(vc) {
                                assert_eq!(
                                    ours.tuple(o as usize),
                                    &vals[3 * v as usize..3 * v as usize + 3],
                                    "{n}"
                                );
                            }
                        }
                    }
                }
                "Normals" => assert!(
                    !set.point_arrays
                        .iter()
                        .any(|a| a.kind == ArrayKind::Normals),
                    "{n}: normals that differ per corner must be ignored"
                ),
                "RGB" | "RGBA" => {
                    assert_eq!(ty, "unsigned_char");
                    let ours = set
                        .point_arrays
                        .iter()
                        .find(|a| a.name == *name)
                        .unwrap_or_else(|| panic!("{n}: no {name}"));
                    assert_eq!((ours.kind, ours.components), (ArrayKind::ColorScalars, *nc));
                    let want: Vec<f64> = vals.iter().map(|v| v / 255.0).collect();
                    assert_eq!(ours.values, want, "{n}: {name}");
                    let dt = if case.ext == "ply" {
                        ScalarType::U8
                    } else {
                        ScalarType::F64
                    };
                    assert_eq!(ours.data_type, dt, "{n}: {name}");
                }
                _ => {} // texture coordinates, VTK's material placeholders: not read
            }
        }
        for (point, name, want) in &vtk.expect_arrays {
            let arrays = if *point {
                &set.point_arrays
            } else {
                &set.cell_arrays
            };
            let ours = arrays
                .iter()
                .find(|a| a.name == *name)
                .unwrap_or_else(|| panic!("{n}: no array {name}"));
            assert_eq!(
                (ours.kind, ours.components),
                (ArrayKind::Field, 1),
                "{n}: {name}"
            );
            assert_eq!(&ours.values.slice(..want.len()), &want[..], "{n}: {name}");
            // Edge cells after the faces hold NaN in face arrays.
            assert!(
                ours.values.slice(want.len()..).iter().all(|v| v.is_nan()),
                "{n}: {name}"
            );
        }
    }
}

fn render_mesh(mesh: &Mesh) -> Framebuffer {
    let spec = ViewSpec {
        width: 240,
        height: 240,
        ..ViewSpec::default()
    };
    let (opts, ropts) = general_options(mesh, &spec).unwrap();
    let scene = build_scene(mesh, &opts).unwrap();
    render(&scene, &ropts, RenderPath::Plain)
}

#[test]
fn images_equal_images_of_vtk_readers_output() {
    let Some(dir) = generated() else { return };
    for case in cases(dir) {
        let mut ours = io::read_mesh(&dir.join(format!("{}.{}", case.name, case.ext))).unwrap();
        let theirs = io::read_mesh(&dir.join(format!("{}.vtk", case.name))).unwrap();
        if case.ext == "ply" {
            // meshshot draws a PLY file's `edge` elements as lines; vtkPLYReader ignores them,
            // so VTK's file has none: compare the surfaces.
            ours.lines.clear();
            ours.line_cells.clear();
        }
        let (a, b) = (render_mesh(&ours), render_mesh(&theirs));
        let covered =
            |fb: &Framebuffer| -> Vec<bool> { fb.rgb.chunks(3).map(|p| p != [0, 0, 0]).collect() };
        let (ca, cb) = (covered(&a), covered(&b));
        let drawn = ca.iter().filter(|&&c| c).count();
        assert!(drawn > 500, "{}: only {drawn} pixels drawn", case.name);
        let coverage_diff = ca.iter().zip(&cb).filter(|(x, y)| x != y).count();
        let pixel_diff = a
            .rgb
            .chunks(3)
            .zip(b.rgb.chunks(3))
            .filter(|(x, y)| x != y)
            .count();
        println!(
            "{}: {drawn} pixels drawn, {pixel_diff} differ, {coverage_diff} in coverage",
            case.name
        );
        assert_eq!(coverage_diff, 0, "{}: coverage", case.name);
        if case.exact_image {
            assert_eq!(pixel_diff, 0, "{}: pixels", case.name);
        }
    }
}

/// Same positions, triangles, lines and the named point arrays (values and types).
fn assert_same(what: &str, a: &Mesh, b: &Mesh, arrays: &[&str]) {
    assert_eq!(a.positions, b.positions, "{what}: positions");
    assert_eq!(a.triangles, b.triangles, "{what}: triangles");
    for name in arrays {
        let (x, y) = (a.point_array(name), b.point_array(name));
        let (x, y) = (
            x.unwrap_or_else(|| panic!("{what}: {name} missing before")),
            y.unwrap_or_else(|| panic!("{what}: {name} missing after")),
        );
        assert_eq!(
            (x.kind, x.components, x.data_type),
            (y.kind, y.components, y.data_type),
            "{what}: {name}"
        );
        assert_eq!(x.values, y.values, "{what}: {name}");
    }
}

#[test]
fn writers_round_trip() {
    let Some(dir) = generated() else { return };
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("stl_ply_obj_out");
    std::fs::create_dir_all(&out).unwrap();
    for case in cases(dir) {
        let n = &case.name;
        let m = io::read_mesh(&dir.join(format!("{n}.{}", case.ext))).unwrap();
        let names: Vec<&str> = m.point_arrays.iter().map(|a| a.name.as_str()).collect();
        if case.ext == "stl" {
            let p = out.join(format!("{n}.stl"));
            stl::write_stl(&m, &p).unwrap();
            assert_same(&format!("{n} -> STL"), &m, &io::read_mesh(&p).unwrap(), &[]);
        }
        for binary in [false, true] {
            let p = out.join(format!("{n}.{binary}.ply"));
            ply::write_ply(&m, &p, binary).unwrap();
            let back = io::read_mesh(&p).unwrap();
            assert_same(&format!("{n} -> PLY {binary}"), &m, &back, &names);
            assert_eq!(m.lines, back.lines, "{n}: edges");
        }
        let p = out.join(format!("{n}.obj"));
        obj::write_obj(&m, &p).unwrap();
        let back = io::read_mesh(&p).unwrap();
        let keep: Vec<&str> = names
            .iter()
            .copied()
            .filter(|&a| a == "Normals" || a == "RGB")
            .collect();
        assert_eq!(m.positions, back.positions, "{n} -> OBJ");
        assert_eq!(
            (&m.triangles, &m.lines, &m.vertices),
            (&back.triangles, &back.lines, &back.vertices),
            "{n} -> OBJ"
        );
        for name in keep {
            let (x, y) = (
                m.point_array(name).unwrap(),
                back.point_array(name).unwrap(),
            );
            assert_eq!(
                (x.kind, x.components),
                (y.kind, y.components),
                "{n} -> OBJ: {name}"
            );
            assert_eq!(x.values, y.values, "{n} -> OBJ: {name}");
        }
    }
}

/// A deterministic byte stream (an LCG), for the corruption offsets.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
}

#[test]
fn corrupted_files_give_errors_not_panics() {
    let Some(dir) = generated() else { return };
    let (mut ok, mut errors, mut slowest) = (0usize, 0usize, Duration::ZERO);
    let mut rng = Lcg(441);
    for case in cases(dir) {
        let path = dir.join(format!("{}.{}", case.name, case.ext));
        let bytes = std::fs::read(&path).unwrap();
        let len = bytes.len();
        let mut variants: Vec<Vec<u8>> = Vec::new();
        for k in 0..=40 {
            variants.push(bytes[..len * k / 40].to_vec());
        }
        for _ in 0..150 {
            let mut b = bytes.clone();
            // Mostly in the first kilobyte (headers, counts), some anywhere.
            let at = if rng.next().is_multiple_of(2) {
                rng.next() as usize % len.min(1024)
            } else {
                rng.next() as usize % len
            };
            b[at] ^= (1 + rng.next() % 255) as u8;
            if rng.next().is_multiple_of(3) {
                let at2 = rng.next() as usize % len;
                b[at2] = [b'0', b'-', b'\n', b' ', b'/', 0xff, 0][rng.next() as usize % 7];
            }
            variants.push(b);
        }
        for b in variants {
            let t = Instant::now();
            let result = std::panic::catch_unwind(|| {
                let head = &b[..b.len().min(io::SNIFF_LEN)];
                let Some(format) = io::detect(head, &path) else {
                    return false;
                };
                match (format.read)(&b, &path) {
                    Ok(sets) => meshshot_core::geometry::mesh_from_datasets(sets, "x").is_ok(),
                    Err(e) => {
                        assert!(e.to_string().contains(&path.display().to_string()), "{e}");
                        false
                    }
                }
            });
            slowest = slowest.max(t.elapsed());
            match result {
                Ok(true) => ok += 1,
                Ok(false) => errors += 1,
                Err(_) => panic!("{}: a corrupted copy panicked", case.name),
            }
        }
    }
    println!("corrupted files: {ok} read, {errors} refused, slowest {slowest:?}");
    assert!(ok > 0 && errors > 0, "{ok} read, {errors} refused");
    assert!(slowest < Duration::from_secs(2), "slowest case {slowest:?}");
}

// --- without Python -----------------------------------------------------------------------

#[test]
fn formats_are_detected_by_content_then_extension() {
    let find = |head: &[u8], name: &str| io::detect(head, Path::new(name)).map(|f| f.name);
    assert_eq!(find(b"solid x\nfacet normal", "a.dat"), Some("STL"));
    assert_eq!(find(&[0u8; 84], "a.stl"), Some("STL"));
    assert_eq!(find(&[0u8; 84], "a.bin"), None);
    assert_eq!(find(b"ply\nformat ascii 1.0\n", "a"), Some("PLY"));
    assert_eq!(find(b"# comment\n\nv 0 0 0\n", "a"), Some("Wavefront OBJ"));
    assert_eq!(find(b"mtllib a.mtl\n", "a"), Some("Wavefront OBJ"));
    assert_eq!(
        find(b"# vtk DataFile Version 3.0\n", "a.obj"),
        Some("legacy VTK")
    );
    assert_eq!(find(b"hello\n", "a.obj"), Some("Wavefront OBJ"));
}

#[test]
fn errors_name_file_place_and_cause() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("stl_ply_obj_errors");
    std::fs::create_dir_all(&dir).unwrap();
    let check = |name: &str, bytes: &[u8], want: &str| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let e = io::read_datasets(&p).unwrap_err().to_string();
        assert!(
            e.starts_with(&p.display().to_string()) && e.contains(want),
            "{e}"
        );
    };
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&5u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 120]);
    check(
        "count.stl",
        &b,
        "header at byte 80: binary STL: the header says 5 triangles",
    );
    check("t.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 x\n", "vertex 0 at line 8: property z: `x` is not a float");
    // Binary offsets are the file's: a bad index, a non-finite corner.
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n\
end_header\n"
        .to_vec();
    b.extend_from_slice(&[0u8; 36]);
    b.push(3);
    for i in [0i32, 1, 7] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    let at = b.len() - 4;
    check(
        "idx.ply",
        &b,
        &format!("face 0 at byte {at}: property vertex_indices: corner 2 is vertex 7"),
    );
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&2u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 100]);
    b[84 + 50 + 12 + 24 + 4..84 + 50 + 12 + 24 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    check(
        "nan.stl",
        &b,
        "facet 1 at byte 174: vertex 2 has a non-finite coordinate",
    );
    check(
        "t.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
        "at line 4",
    );
    check(
        "a.stl",
        b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\n",
        "facet 0 at line 5",
    );
}
