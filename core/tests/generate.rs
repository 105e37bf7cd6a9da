//! Procedural meshes: each generator's output in, checks of counts, ranges, winding, watertightness and gen_mesh.py equality out.

use meshshot_core::generate::{self, GenerateError, Kind};
use meshshot_core::math::{cross, dot, length, sub};
use meshshot_core::mesh::ArrayKind;
use meshshot_core::normals::{face_normal, vertex_normals};
use meshshot_core::Mesh;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::io::Write;

fn normals(m: &Mesh) -> Vec<[f64; 3]> {
    let a = m.point_normals().expect("Normals array");
    (0..a.tuples())
        .map(|i| [a.tuple(i).get(0), a.tuple(i).get(1), a.tuple(i).get(2)])
        .collect()
}

fn scalars(m: &Mesh) -> Vec<f64> {
    m.point_array("hardyglobal")
        .expect("hardyglobal")
        .values
        .to_vec()
}

/// What every generated mesh must satisfy.
fn check_common(m: &Mesh) {
    let np = m.positions.len();
    assert!(np > 0 && !m.triangles.is_empty());
    assert!(m.format.starts_with("meshshot generate "), "{}", m.format);
    for t in &m.triangles {
        for &i in t {
            assert!((i as usize) < np, "index {i} out of range ({np} points)");
        }
    }
    for p in &m.positions {
        assert!(p.iter().all(|c| c.is_finite() && c.abs() <= 10.0), "{p:?}");
    }
    // hardyglobal first, then Normals, with the declared types.
    assert_eq!(m.point_arrays.len(), 2);
    let s = &m.point_arrays[0];
    assert_eq!(
        (
            s.name.as_str(),
            s.kind,
            s.data_type.legacy_name(),
            s.components
        ),
        ("hardyglobal", ArrayKind::Scalars, "double", 1)
    );
    assert_eq!(s.tuples(), np);
    assert!(scalars(m).iter().all(|&v| (1.0..6.0).contains(&v)));
    let n = &m.point_arrays[1];
    assert_eq!(
        (
            n.name.as_str(),
            n.kind,
            n.data_type.legacy_name(),
            n.components
        ),
        ("Normals", ArrayKind::Normals, "float", 3)
    );
    assert_eq!(n.tuples(), np);
    for v in normals(m) {
        assert!((length(v) - 1.0).abs() < 1e-9, "normal {v:?} not unit");
    }
    assert!(std::ptr::eq(
        m.default_scalar().unwrap(),
        m.point_array("hardyglobal").unwrap()
    ));
}

/// Fraction of triangles whose stored corner normals all agree with `(B - A) x (C - A)`
/// (counter-clockwise seen from outside), and the fraction for which the lecture's
/// `face_normal` (= `(C - A) x (B - A)`) points the other way.
fn winding_agreement(m: &Mesh) -> (f64, f64) {
    let nrm = normals(m);
    let (mut ccw, mut lecture) = (0usize, 0usize);
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions.get(i as usize));
        let g = cross(sub(b, a), sub(c, a));
        let f = face_normal(a, b, c);
        if t.iter().all(|&i| dot(nrm[i as usize], g) > 0.0) {
            ccw += 1;
        }
        if t.iter().all(|&i| dot(nrm[i as usize], f) < 0.0) {
            lecture += 1;
        }
    }
    let n = m.triangles.len() as f64;
    (ccw as f64 / n, lecture as f64 / n)
}

/// Every undirected edge in exactly two triangles, every directed edge in exactly one.
fn assert_watertight(m: &Mesh) {
    let mut undirected: HashMap<(u32, u32), u32> = HashMap::new();
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            assert_ne!(a, b, "degenerate triangle {t:?}");
            *undirected.entry((a.min(b), a.max(b))).or_default() += 1;
            *directed.entry((a, b)).or_default() += 1;
        }
    }
    for (e, &c) in &undirected {
        assert_eq!(c, 2, "edge {e:?} is in {c} triangles");
    }
    assert!(
        directed.values().all(|&c| c == 1),
        "inconsistent orientation"
    );
}

#[test]
fn torus_counts_and_common_properties() {
    let m = generate::torus(50);
    assert_eq!(m.triangles.len(), 10_000);
    assert_eq!(m.positions.len(), 2 * 50 * 50);
    check_common(&m);
    assert_eq!(generate::torus_with_triangles(10_000), m);
    assert_eq!(generate::torus(7).triangles.len(), 4 * 49);
    let (ccw, lecture) = winding_agreement(&m);
    assert_eq!((ccw, lecture), (1.0, 1.0));
}

#[test]
fn torus_points_follow_gen_mesh_formulas() {
    let nv = 50usize;
    let nu = 2 * nv;
    let m = generate::torus(nv);
    let (big_r, r) = (6.0f64, 2.5f64);
    let a = 35.0f64.to_radians();
    let expect = |i: usize, j: usize| {
        let u = i as f64 * (2.0 * PI / nu as f64);
        let v = j as f64 * (2.0 * PI / nv as f64);
        let (x, y, z) = (
            (big_r + r * v.cos()) * u.cos(),
            (big_r + r * v.cos()) * u.sin(),
            r * v.sin(),
        );
        let p = [x, a.cos() * y - a.sin() * z, a.sin() * y + a.cos() * z];
        let (nx, ny, nz) = (v.cos() * u.cos(), v.cos() * u.sin(), v.sin());
        let n = [nx, a.cos() * ny - a.sin() * nz, a.sin() * ny + a.cos() * nz];
        let s = 1.0 + 4.999 * (0.5 + 0.5 * (3.0 * u).sin() * (2.0 * v + u).cos());
        (p, n, s)
    };
    let nrm = normals(&m);
    let sc = scalars(&m);
    // Point 0 is (R + r, 0, 0), normal +x, scalar 1 + 4.999 / 2.
    assert_eq!(m.positions.get(0), [8.5, 0.0, 0.0]);
    assert_eq!(nrm[0], [1.0, 0.0, 0.0]);
    assert_eq!(sc[0], 3.4995);
    for (i, j) in [(0, 1), (0, 7), (1, 0), (3, 4), (57, 13), (nu - 1, nv - 1)] {
        let k = i * nv + j;
        let (p, n, s) = expect(i, j);
        for d in 0..3 {
            assert!((m.positions.get(k)[d] - p[d]).abs() < 1e-12, "point {k}");
            assert!((nrm[k][d] - n[d]).abs() < 1e-12, "normal {k}");
        }
        assert!((sc[k] - s).abs() < 1e-12, "scalar {k}");
    }
    // Triangle order: per grid square (p00, p10, p11), (p00, p11, p01), periodic.
    let nv32 = nv as u32;
    assert_eq!(m.triangles[0], [0, nv32, nv32 + 1]);
    assert_eq!(m.triangles[1], [0, nv32 + 1, 1]);
    let last = (nu * nv - 1) as u32;
    assert_eq!(m.triangles[m.triangles.len() - 2], [last, nv32 - 1, 0]);
    assert_eq!(
        m.triangles[m.triangles.len() - 1],
        [last, 0, last + 1 - nv32]
    );
}

#[test]
fn height_field_counts_and_formulas() {
    let m = generate::height_field(72);
    assert_eq!(m.triangles.len(), 10_082);
    assert_eq!(m.positions.len(), 72 * 72);
    check_common(&m);
    assert_eq!(generate::height_field_with_triangles(10_000), m);
    let z = |x: f64, y: f64| 3.0 * (0.5 * x).sin() * (0.4 * y).cos() + 1.5 * (0.1 * x * y).sin();
    let first = m.positions.get(0);
    assert_eq!((first[0], first[1]), (-10.0, -10.0));
    assert!((first[2] - z(-10.0, -10.0)).abs() < 1e-12);
    let last = m.positions.get(72 * 72 - 1);
    assert_eq!((last[0], last[1]), (10.0, 10.0));
    let p = m.positions.get(5 * 72 + 9);
    let step = 20.0 / 71.0;
    assert!((p[0] - (-10.0 + 5.0 * step)).abs() < 1e-12);
    assert!((p[1] - (-10.0 + 9.0 * step)).abs() < 1e-12);
    assert!((p[2] - z(p[0], p[1])).abs() < 1e-12);
    // The scalar spans [1, 1 + 4.999) exactly: 1 at the lowest point.
    let sc = scalars(&m);
    assert_eq!(sc.iter().cloned().fold(f64::INFINITY, f64::min), 1.0);
    assert_eq!(m.triangles[0], [0, 72, 73]);
    assert_eq!(m.triangles[1], [0, 73, 1]);
    let (ccw, lecture) = winding_agreement(&m);
    assert_eq!((ccw, lecture), (1.0, 1.0));
}

#[test]
fn sphere_counts_and_shape() {
    for s in [2usize, 3, 10, 50] {
        let m = generate::sphere(s);
        assert_eq!(m.triangles.len(), 4 * s * (s - 1));
        check_common(&m);
        assert_watertight(&m);
        for (p, n) in m.positions.iter().zip(normals(&m)) {
            assert!((length(p) - 8.0).abs() < 1e-12);
            assert!(dot(p, n) > 7.99);
        }
        let (ccw, lecture) = winding_agreement(&m);
        assert_eq!((ccw, lecture), (1.0, 1.0));
    }
    assert_eq!(
        generate::sphere_with_triangles(10_000).triangles.len(),
        9_800
    );
    assert_eq!(generate::sphere_with_triangles(8).triangles.len(), 8);
}

#[test]
fn isosurface_is_watertight_with_outward_normals() {
    let r = generate::isosurface::DEFAULT_RESOLUTION;
    let m = generate::isosurface(r);
    check_common(&m);
    assert_watertight(&m);
    // The count is what the documented estimate says, within 5%.
    let estimate = Kind::Isosurface.triangles_for_resolution(r) as f64;
    let n = m.triangles.len() as f64;
    assert!((n / estimate - 1.0).abs() < 0.05, "{n} vs {estimate}");
    // Gradient normals agree with the counter-clockwise winding, and so are opposite the
    // lecture's face normal, for (nearly) every triangle.
    let (ccw, lecture) = winding_agreement(&m);
    assert!(ccw > 0.99 && lecture > 0.99, "{ccw} {lecture}");
    // The lecture's averaged vertex normals point the other way from the gradient ones.
    let lec = vertex_normals(&m.positions, &m.triangles);
    let agree = lec
        .iter()
        .zip(normals(&m))
        .filter(|(a, b)| dot(**a, *b) < 0.0)
        .count();
    assert!(agree as f64 > 0.99 * lec.len() as f64);
    // Inside radius 9 (the field decays well before the grid's boundary).
    assert!(m.positions.iter().all(|p| length(p) < 9.0));
    // Deterministic.
    assert_eq!(generate::isosurface(r), m);
}

#[test]
fn isosurface_counts_follow_the_estimate() {
    for r in [16usize, 32, 100] {
        let m = generate::isosurface(r);
        assert_watertight(&m);
        let estimate = Kind::Isosurface.triangles_for_resolution(r) as f64;
        let n = m.triangles.len() as f64;
        assert!((n / estimate - 1.0).abs() < 0.1, "r={r}: {n} vs {estimate}");
    }
}

#[test]
fn by_name_picks_resolutions() {
    let t = generate::by_name("torus", 100_000).unwrap();
    assert_eq!(t.triangles.len(), 99_856);
    let h = generate::by_name("heightfield", 100_000).unwrap();
    assert_eq!(h.triangles.len(), 100_352);
    assert_eq!(generate::by_name("height-field", 100_000).unwrap(), h);
    let s = generate::by_name("sphere", 20_000).unwrap();
    assert!((s.triangles.len() as f64 / 20_000.0 - 1.0).abs() < 0.02);
    let i = generate::by_name("isosurface", 50_000).unwrap();
    assert!(
        (i.triangles.len() as f64 / 50_000.0 - 1.0).abs() < 0.1,
        "{}",
        i.triangles.len()
    );
    assert_eq!(
        generate::by_name("cube", 10),
        Err(GenerateError::UnknownKind("cube".into()))
    );
    assert_eq!(
        generate::by_name("torus", 0),
        Err(GenerateError::ZeroTriangles)
    );
}

/// gen_mesh.py's arrays for these shapes and sizes are dumped by Python and compared bit for
/// bit (float64 positions, normals and scalars, int64 triangles): the torus at nv = 3, 50 and 158
/// (the 10k and 100k meshes), the height field at n = 2, 72 and 225.
const GEN_MESH_CASES: [(&str, usize); 6] = [
    ("torus", 3),
    ("torus", 50),
    ("torus", 158),
    ("heightfield", 2),
    ("heightfield", 72),
    ("heightfield", 225),
];

/// Where gen_mesh.py is: `$MESHSHOT_PEERS`, else `../shared/peers` beside the workspace (as
/// `scripts/bench_peer.sh` finds it).
fn peers_dir() -> std::path::PathBuf {
    std::env::var_os("MESHSHOT_PEERS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/peers")
        })
}

/// Bit-for-bit equality with gen_mesh.py's `torus(nv)` and `heightfield(n)`, run by the Python
/// in `$MESHSHOT_PYTHON` (numpy needed) from `$MESHSHOT_PEERS` / `../shared/peers`.
#[test]
fn equal_to_gen_mesh_py() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        // Straight to stderr (past the harness's capture): a skip must be visible.
        let _ = writeln!(
            std::io::stderr(),
            "skipped: MESHSHOT_PYTHON not set (needed to run gen_mesh.py for equal_to_gen_mesh_py)"
        );
        return;
    };
    let peers = peers_dir();
    assert!(
        peers.join("gen_mesh.py").is_file(),
        "MESHSHOT_PYTHON is set but {} has no gen_mesh.py (set MESHSHOT_PEERS)",
        peers.display()
    );
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gen_mesh_dumps");
    std::fs::create_dir_all(&dir).unwrap();
    let cases: Vec<String> = GEN_MESH_CASES
        .iter()
        .map(|(s, n)| format!("('{s}', {n})"))
        .collect();
    let script = format!(
        "import sys, numpy as np\n\
         sys.path.insert(0, sys.argv[1])\n\
         import gen_mesh\n\
         for shape, n in [{}]:\n\
         \x20   pts, nrm, scal, tris = getattr(gen_mesh, shape)(n)\n\
         \x20   for name, a, t in (('pts', pts, '<f8'), ('nrm', nrm, '<f8'), ('scal', scal, '<f8'), ('tris', tris, '<i8')):\n\
         \x20       np.ascontiguousarray(a, dtype=t).tofile(f'{{sys.argv[2]}}/{{shape}}_{{n}}_{{name}}.bin')\n\
         print(np.__version__)\n",
        cases.join(", ")
    );
    let out = std::process::Command::new(&python)
        .arg("-c")
        .arg(&script)
        .arg(&peers)
        .arg(&dir)
        .output()
        .unwrap_or_else(|e| panic!("running {}: {e}", python.to_string_lossy()));
    assert!(
        out.status.success(),
        "gen_mesh.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |name: String| -> Vec<u8> {
        std::fs::read(dir.join(&name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let f64s = |name: String| -> Vec<f64> {
        read(name)
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    for (shape, n) in GEN_MESH_CASES {
        let m = match shape {
            "torus" => generate::torus(n),
            _ => generate::height_field(n),
        };
        let stem = format!("{shape}_{n}");
        let pts: Vec<f64> = m.positions.iter().flatten().collect();
        assert_eq!(
            bits(&pts),
            bits(&f64s(format!("{stem}_pts.bin"))),
            "{stem}: positions"
        );
        assert_eq!(
            bits(&m.point_normals().unwrap().values.to_vec()),
            bits(&f64s(format!("{stem}_nrm.bin"))),
            "{stem}: normals"
        );
        assert_eq!(
            bits(&scalars(&m)),
            bits(&f64s(format!("{stem}_scal.bin"))),
            "{stem}: scalars"
        );
        let want: Vec<i64> = read(format!("{stem}_tris.bin"))
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let tris: Vec<i64> = m.triangles.iter().flatten().map(|&i| i as i64).collect();
        assert_eq!(tris, want, "{stem}: triangles");
    }
    println!(
        "{} meshes bit-identical to gen_mesh.py (numpy {})",
        GEN_MESH_CASES.len(),
        String::from_utf8_lossy(&out.stdout).trim()
    );
}
