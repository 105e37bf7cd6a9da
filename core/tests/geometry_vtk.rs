//! The geometry stage against VTK itself: `core/tests/python/geometry_cases.py` builds volume,
//! higher-order, mixed, structured, polygon and contour cases with Python VTK and runs VTK's
//! vtkGeometryFilter, vtkDataSetSurfaceFilter, vtkTriangleFilter and vtkContourFilter on them.
//! Each case's input (as a plain text dump, exact) goes through `meshshot_core::geometry`; VTK's
//! surface (legacy POLYDATA) through `meshshot_core::io::read_mesh`; both are rendered with the
//! same cameras and must cover the same pixels. Where VTK's output carries the original point
//! and cell ids, the faces (and for structured data their order too) must match exactly.

use meshshot_core::camera::Camera;
use meshshot_core::dataset::{CellType, Cells, DataSet, DataSetKind};
use meshshot_core::framing::{general_options, CameraSpec, ViewSpec};
use meshshot_core::geometry::{contour::contour, mesh_of, volume};
use meshshot_core::io::read_mesh;
use meshshot_core::math::{add, length, normalize, scale, sub, Vec3};
use meshshot_core::mesh::{ArrayKind, DataArray, ScalarType};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, Projection, ShadingMode};
use meshshot_core::Mesh;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The generated cases' folder, made once per test process; `None` (with a note) when
/// `MESHSHOT_PYTHON` is unset. Python failing fails the test.
fn cases_dir() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let python = std::env::var_os("MESHSHOT_PYTHON")?;
        let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("geometry_cases");
        let script =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/geometry_cases.py");
        let run = std::process::Command::new(&python)
            .arg(&script)
            .arg(&out)
            .output()
            .expect("MESHSHOT_PYTHON could not be started");
        assert!(
            run.status.success(),
            "{} failed:\n{}",
            script.display(),
            String::from_utf8_lossy(&run.stderr)
        );
        Some(out)
    });
    if dir.is_none() {
        println!("skipped: MESHSHOT_PYTHON not set (needed for the VTK reference cases)");
    }
    dir.as_deref()
}

/// One line of the manifest.
struct Case {
    name: String,
    kind: String,
    flags: Vec<String>,
}

impl Case {
    fn has(&self, flag: &str) -> bool {
        self.flags.iter().any(|f| f == flag)
    }
    fn file(&self, dir: &Path, ext: &str) -> PathBuf {
        dir.join(format!("{}.{ext}", self.name))
    }
}

fn manifest(dir: &Path) -> Vec<Case> {
    std::fs::read_to_string(dir.join("cases.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut w = l.split_whitespace().map(String::from);
            Case {
                name: w.next().unwrap(),
                kind: w.next().unwrap(),
                flags: w.collect(),
            }
        })
        .collect()
}

/// Parses the Python side's plain dump of a data set.
fn read_dump(path: &Path) -> DataSet {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut set = DataSet {
        format: format!("dump {}", path.display()),
        cells: Cells::new(),
        ..DataSet::default()
    };
    let nums = |l: &str| -> Vec<String> { l.split_whitespace().map(String::from).collect() };
    while let Some(line) = lines.next() {
        let w = nums(line);
        match w[0].as_str() {
            "kind" => {
                set.kind = match w[1].as_str() {
                    "UnstructuredGrid" => DataSetKind::UnstructuredGrid,
                    "PolyData" => DataSetKind::PolyData,
                    "ImageData" => DataSetKind::ImageData,
                    "RectilinearGrid" => DataSetKind::RectilinearGrid,
                    "StructuredGrid" => DataSetKind::StructuredGrid,
                    k => panic!("kind {k}"),
                }
            }
            "dims" => set.dims = [0, 1, 2].map(|k| w[k + 1].parse().unwrap()),
            "points" => {
                let n: usize = w[1].parse().unwrap();
                for _ in 0..n {
                    let p = nums(lines.next().unwrap());
                    set.points.push([0, 1, 2].map(|k| p[k].parse().unwrap()));
                }
            }
            "cells" => {
                let n: usize = w[1].parse().unwrap();
                for _ in 0..n {
                    let c = nums(lines.next().unwrap());
                    let ty: u8 = c[0].parse().unwrap();
                    let ids: Vec<u32> = c[2..].iter().map(|s| s.parse().unwrap()).collect();
                    set.cells.push(CellType(ty), &ids);
                }
            }
            "polyfaces" => {
                let (c, n): (usize, usize) = (w[1].parse().unwrap(), w[2].parse().unwrap());
                let faces = (0..n)
                    .map(|_| {
                        nums(lines.next().unwrap())[1..]
                            .iter()
                            .map(|s| s.parse().unwrap())
                            .collect()
                    })
                    .collect();
                set.cells.polyhedron_faces.insert(c, faces);
            }
            "scalar" => {
                let values: Vec<f64> = nums(lines.next().unwrap())
                    .iter()
                    .map(|s| s.parse().unwrap())
                    .collect();
                set.point_arrays.push(DataArray {
                    name: w[1].clone(),
                    kind: ArrayKind::Scalars,
                    data_type: ScalarType::F64,
                    components: 1,
                    values: values.into(),
                });
            }
            k => panic!("{}: unknown record {k}", path.display()),
        }
    }
    set
}

/// Three cameras around the bounds (`lo`, `hi`) that see all of it.
fn cameras(lo: Vec3, hi: Vec3) -> Vec<Camera> {
    let center = scale(add(lo, hi), 0.5);
    let radius = (length(sub(hi, lo)) / 2.0).max(0.5);
    let views: [(Vec3, Vec3); 3] = [
        ([1.0, 0.6, 0.35], [0.0, 0.0, 1.0]),
        ([-0.4, -1.0, 0.7], [0.0, 0.0, 1.0]),
        ([0.3, 0.2, -1.0], [0.0, 1.0, 0.0]),
    ];
    views
        .iter()
        .map(|&(dir, up)| {
            let dist = radius * 4.2;
            Camera {
                near: dist * 0.01,
                far: dist * 10.0,
                angle: 30f64.to_radians(),
                position: add(center, scale(normalize(dir), dist)),
                focus: center,
                up,
            }
        })
        .collect()
}

const SIZE: usize = 240;

/// The pixels a mesh's triangles cover, seen by `camera` (unlit, one colour).
fn coverage(mesh: &Mesh, camera: Camera) -> Vec<bool> {
    let mut m = mesh.clone();
    m.point_arrays.clear();
    let spec = ViewSpec {
        width: SIZE,
        height: SIZE,
        camera: CameraSpec::Explicit {
            eye: camera.position,
            focus: camera.focus,
            up: camera.up,
            angle: 30.0,
        },
        shading: ShadingMode::None,
        ..ViewSpec::default()
    };
    let (mut opts, ropts) = general_options(&m, &spec).unwrap();
    opts.projection = Projection::Camera(camera);
    let scene = build_scene(&m, &opts).unwrap();
    let fb = render(
        &scene,
        &RenderOptions {
            background: [0, 0, 0],
            ..ropts
        },
        RenderPath::Plain,
    );
    fb.rgb.chunks_exact(3).map(|p| p != [0, 0, 0]).collect()
}

/// Coverage differences of two meshes over the three cameras: (differing, covered by either,
/// differing pixels with no pixel covered by both among their 8 neighbours).
fn coverage_diff(ours: &Mesh, theirs: &Mesh) -> (usize, usize, usize) {
    let (lo, hi) = ours.bounds().unwrap();
    let (mut diff, mut covered, mut isolated) = (0, 0, 0);
    for cam in cameras(lo, hi) {
        let (a, b) = (coverage(ours, cam), coverage(theirs, cam));
        for i in 0..a.len() {
            covered += (a[i] || b[i]) as usize;
            if a[i] != b[i] {
                diff += 1;
                let (r, c) = ((i / SIZE) as i64, (i % SIZE) as i64);
                let near_both = (-1..=1).any(|dr| {
                    (-1..=1).any(|dc| {
                        let (rr, cc) = (r + dr, c + dc);
                        (0..SIZE as i64).contains(&rr)
                            && (0..SIZE as i64).contains(&cc)
                            && a[(rr * SIZE as i64 + cc) as usize]
                            && b[(rr * SIZE as i64 + cc) as usize]
                    })
                });
                isolated += (!near_both) as usize;
            }
        }
    }
    (diff, covered, isolated)
}

/// A face or primitive as VTK's geometry filter lists it: tag, cell, point ids.
type Listed = (char, u32, Vec<u32>);

fn read_faces(path: &Path) -> Vec<Listed> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.is_empty())
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (
                w[0].chars().next().unwrap(),
                w[1].parse().unwrap(),
                w[2..].iter().map(|s| s.parse().unwrap()).collect(),
            )
        })
        .collect()
}

/// Our faces of an unstructured set, as VTK lists them: each 3-D cell's exterior faces (rotated
/// to their smallest id), each 2-D cell's corners, each 1-D / 0-D cell's points.
fn our_faces(set: &DataSet) -> Vec<Listed> {
    let classes = volume::classify_faces(set);
    let mut out = Vec::new();
    for c in 0..set.cells.len() {
        let ty = set.cells.cell_type(c);
        let pts = set.cells.cell(c).to_vec();
        match volume::cell_faces(set, c) {
            volume::Volume::Faces(f) => {
                for k in 0..f.len() {
                    if classes.is_exterior(c, k) {
                        let mut face = Vec::new();
                        f.face_into(k, &mut face);
                        volume::rotate_to_min(&mut face);
                        out.push(('P', c as u32, face));
                    }
                }
            }
            _ => {
                let tag = match ty {
                    CellType::VERTEX | CellType::POLY_VERTEX => 'V',
                    CellType::LINE | CellType::POLY_LINE => 'L',
                    _ => 'P',
                };
                out.push((tag, c as u32, pts));
            }
        }
    }
    out
}

/// A face with its points rotated to start at the smallest (direction kept).
fn canonical(mut f: Listed) -> Listed {
    volume::rotate_to_min(&mut f.2);
    f
}

/// Checks a case's coverage against every reference it names; returns the failures.
fn check_coverage(dir: &Path, case: &Case, ours: &Mesh, refs: &[&str]) -> Vec<String> {
    let mut failures = Vec::new();
    for r in refs {
        if !case.has(r) {
            continue;
        }
        let path = case.file(dir, &format!("{r}.vtk"));
        let theirs = read_mesh(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (diff, covered, _) = coverage_diff(ours, &theirs);
        println!(
            "{} vs {r}: {} triangles / {} triangles, {diff} of {covered} covered pixels differ",
            case.name,
            ours.triangles.len(),
            theirs.triangles.len()
        );
        if covered == 0 {
            failures.push(format!("{} vs {r}: nothing covered", case.name));
        }
        if diff != 0 {
            failures.push(format!("{} vs {r}: {diff} pixels differ", case.name));
        }
    }
    failures
}

fn run_cases(select: impl Fn(&Case) -> bool) -> Option<(usize, Vec<String>)> {
    let dir = cases_dir()?;
    let mut failures = Vec::new();
    let mut n = 0;
    for case in manifest(dir).iter().filter(|c| select(c)) {
        n += 1;
        let set = read_dump(&case.file(dir, "cells.txt"));
        assert_eq!(set.kind.name(), case.kind, "{}", case.name);
        let ours = mesh_of(set.clone());
        assert!(
            !(ours.triangles.is_empty() && ours.lines.is_empty() && ours.vertices.is_empty()),
            "{}: nothing drawn",
            case.name
        );
        if !ours.triangles.is_empty() {
            failures.extend(check_coverage(dir, case, &ours, &["gf", "dssf", "tri"]));
        }
        if case.has("faces") {
            let theirs = read_faces(&case.file(dir, "faces.txt"));
            if case.has("sequence") {
                // Structured: VTK's quads fanned, in order, are our triangles; its lines and
                // vertices ours.
                let mut tris = Vec::new();
                let mut tri_cells = Vec::new();
                let mut lines = Vec::new();
                let mut verts = Vec::new();
                for (tag, cell, ids) in &theirs {
                    match tag {
                        'P' => {
                            for w in ids[1..].windows(2) {
                                tris.push([ids[0], w[0], w[1]]);
                                tri_cells.push(*cell);
                            }
                        }
                        'L' => lines.push(([ids[0], ids[1]], *cell)),
                        _ => verts.push((ids[0], *cell)),
                    }
                }
                let our_lines: Vec<([u32; 2], u32)> = ours
                    .lines
                    .iter()
                    .copied()
                    .zip(ours.line_cells.clone())
                    .collect();
                let our_verts: Vec<(u32, u32)> = ours
                    .vertices
                    .iter()
                    .copied()
                    .zip(ours.vertex_cells.clone())
                    .collect();
                if ours.triangles != tris || ours.triangle_cells != tri_cells {
                    failures.push(format!("{}: triangles differ from VTK's quads", case.name));
                }
                if our_lines != lines || our_verts != verts {
                    failures.push(format!("{}: lines or vertices differ", case.name));
                }
                println!(
                    "{}: {} triangles, {} lines, {} vertices in VTK's order",
                    case.name,
                    tris.len(),
                    lines.len(),
                    verts.len()
                );
            } else {
                let mut a: Vec<Listed> = our_faces(&set).into_iter().map(canonical).collect();
                let mut b: Vec<Listed> = theirs.into_iter().map(canonical).collect();
                a.sort();
                b.sort();
                if a != b {
                    let only_ours = a.iter().filter(|f| !b.contains(f)).count();
                    let only_theirs = b.iter().filter(|f| !a.contains(f)).count();
                    failures.push(format!(
                        "{}: faces differ ({only_ours} only ours, {only_theirs} only VTK's, of {} / {})",
                        case.name,
                        a.len(),
                        b.len()
                    ));
                } else {
                    println!("{}: {} faces identical to VTK's", case.name, a.len());
                }
            }
        }
    }
    Some((n, failures))
}

fn report(what: &str, result: Option<(usize, Vec<String>)>, expected_cases: usize) {
    let Some((n, failures)) = result else { return };
    assert_eq!(n, expected_cases, "{what}: number of cases");
    assert!(failures.is_empty(), "{what}:\n{}", failures.join("\n"));
}

#[test]
fn linear_volume_cells_match_vtk() {
    let names = [
        "tetra",
        "voxel",
        "hexahedron",
        "wedge",
        "pyramid",
        "pentagonal_prism",
        "hexagonal_prism",
        "polyhedron",
        "mixed",
    ];
    report(
        "linear volume cells",
        run_cases(|c| names.contains(&c.name.as_str())),
        names.len(),
    );
}

#[test]
fn higher_order_cells_match_vtk_by_corners() {
    let r = run_cases(|c| {
        ["quadratic_", "triquadratic_", "lagrange_", "bezier_"]
            .iter()
            .any(|p| c.name.starts_with(p))
    });
    report("higher-order cells", r, 13);
}

#[test]
fn structured_data_matches_vtk_in_order() {
    let r = run_cases(|c| {
        ["image_", "rectilinear_", "structured_"]
            .iter()
            .any(|p| c.name.starts_with(p))
    });
    report("structured data", r, 18);
}

#[test]
fn concave_polygons_match_vtk_triangle_filter() {
    let Some(dir) = cases_dir() else { return };
    let r = run_cases(|c| c.name == "concave_polygons");
    report("concave polygons", r, 1);
    // The test can fail: the plain fan of the same polygons covers other pixels.
    let set = read_dump(&dir.join("concave_polygons.cells.txt"));
    let ours = mesh_of(set.clone());
    assert_eq!(ours.stats.polygons_ear_clipped, 3, "L, star and comb");
    let mut fanned = ours.clone();
    fanned.triangles.clear();
    for c in 0..set.cells.len() {
        let p = set.cells.cell(c);
        for w in p[1..].windows(2) {
            fanned.triangles.push([p[0], w[0], w[1]]);
        }
    }
    let theirs = read_mesh(&dir.join("concave_polygons.tri.vtk")).unwrap();
    let (diff, _, _) = coverage_diff(&fanned, &theirs);
    assert!(
        diff > 100,
        "the fan should differ from VTK, differs by {diff}"
    );
}

/// Contour points: how many of ours have a VTK point within `tol` and how many of VTK's have one
/// of ours.
fn matched_points(a: &[[f64; 3]], b: &[[f64; 3]], tol: f64) -> (usize, usize) {
    let cell = tol * 4.0;
    let key = |p: &[f64; 3]| p.map(|v| (v / cell).floor() as i64);
    let mut grid: BTreeMap<[i64; 3], Vec<usize>> = BTreeMap::new();
    for (i, p) in b.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let mut used = vec![false; b.len()];
    let mut matched = 0;
    for p in a {
        let k = key(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &i in list {
                            if !used[i] && length(sub(*p, b[i])) <= tol {
                                found = Some(i);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        if let Some(i) = found {
            used[i] = true;
            matched += 1;
        }
    }
    (matched, used.iter().filter(|&&u| u).count())
}

#[test]
fn contours_match_vtk_contour_filter() {
    let Some(dir) = cases_dir() else { return };
    let mut failures = Vec::new();
    let mut n = 0;
    for case in manifest(dir)
        .iter()
        .filter(|c| c.name.starts_with("contour_"))
    {
        n += 1;
        let spec = case
            .flags
            .iter()
            .find_map(|f| f.strip_prefix("contour="))
            .unwrap();
        let (array, values) = spec.split_once(':').unwrap();
        let values: Vec<f64> = values.split(',').map(|v| v.parse().unwrap()).collect();
        let set = read_dump(&case.file(dir, "cells.txt"));
        let ours = contour(&set, array, &values).unwrap();
        let theirs = read_mesh(&case.file(dir, "contour.vtk")).unwrap();
        let (diff, covered, isolated) = coverage_diff(&ours, &theirs);
        let (lo, hi) = ours.bounds().unwrap();
        let tol = length(sub(hi, lo)) * 1e-6;
        let (m_ours, m_theirs) = matched_points(
            &ours.positions.to_f64_vec(),
            &theirs.positions.to_f64_vec(),
            tol,
        );
        println!(
            "{}: {} / {} triangles, {} / {} points ({m_ours} matched); {diff} of {covered} \
             covered pixels differ ({isolated} away from the common area)",
            case.name,
            ours.triangles.len(),
            theirs.triangles.len(),
            ours.positions.len(),
            theirs.positions.len(),
        );
        match case.name.as_str() {
            // Marching tetrahedra is VTK's own rule: the same surface.
            "contour_tetra" => {
                if diff != 0 {
                    failures.push(format!("{}: {diff} pixels differ", case.name));
                }
                if m_ours != ours.positions.len() || m_theirs != theirs.positions.len() {
                    failures.push(format!("{}: contour points differ", case.name));
                }
            }
            // Marching cubes: the same crossing points, triangles of the loops may differ.
            "contour_hexahedron" | "contour_image" => {
                if m_ours != ours.positions.len() || m_theirs != theirs.positions.len() {
                    failures.push(format!("{}: contour points differ", case.name));
                }
                if diff * 200 > covered || isolated != 0 {
                    failures.push(format!("{}: {diff} of {covered} pixels differ", case.name));
                }
            }
            // Wedges: split around centroids, not VTK's table; close, not equal.
            _ => {
                if diff * 50 > covered || isolated != 0 {
                    failures.push(format!("{}: {diff} of {covered} pixels differ", case.name));
                }
            }
        }
    }
    assert_eq!(n, 4);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The inputs as VTK's writers wrote them (legacy 4.2 ASCII and 5.1 BINARY) read into the same
/// data sets as the dumps, and drawn the same through `read_mesh`.
#[test]
fn legacy_files_read_as_given_and_drawn_alike() {
    let Some(dir) = cases_dir() else { return };
    let mut failures = Vec::new();
    let mut files = 0;
    for case in manifest(dir) {
        let dump = read_dump(&case.file(dir, "cells.txt"));
        let drawn = mesh_of(dump.clone());
        for version in ["42", "51"] {
            let path = case.file(dir, &format!("{version}.vtk"));
            files += 1;
            let sets = meshshot_core::io::read_datasets(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(sets.len(), 1);
            let set = &sets[0];
            let what = format!("{} {version}", case.name);
            if set.kind != dump.kind || set.dims != dump.dims {
                failures.push(format!("{what}: kind {:?} dims {:?}", set.kind, set.dims));
                continue;
            }
            // (An empty Cells may or may not hold its leading offset 0.)
            let both_empty = set.cells.is_empty() && dump.cells.is_empty();
            if !both_empty && set.cells != dump.cells {
                failures.push(format!("{what}: cells differ"));
                continue;
            }
            let close = set.points.len() == dump.points.len()
                && set
                    .points
                    .iter()
                    .zip(dump.points.iter())
                    .all(|(a, b)| length(sub(a, b)) <= 1e-6 * (1.0 + length(b)));
            if !close {
                failures.push(format!("{what}: points differ"));
                continue;
            }
            let mesh = read_mesh(&path).unwrap();
            if (
                &mesh.triangles,
                &mesh.triangle_cells,
                &mesh.lines,
                &mesh.vertices,
            ) != (
                &drawn.triangles,
                &drawn.triangle_cells,
                &drawn.lines,
                &drawn.vertices,
            ) {
                failures.push(format!("{what}: drawn differently"));
            }
        }
    }
    println!("{files} legacy files read");
    assert!(files >= 80);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
