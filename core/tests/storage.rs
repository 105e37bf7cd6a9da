//! f32 storage: a file's `float` points and arrays are kept as `f32` and read back as the very
//! `f32`s the file holds, widened; `double` data stays `f64`; a scene (and its pixels) built from
//! `f32` storage is bit for bit the scene built from the same values widened into `f64` storage;
//! an array too large for the memory left is a reader error, not an abort.
//!
//! The files are written here byte by byte from known bit patterns, so the expected values do not
//! come from the readers.

use meshshot_core::camera::Camera;
use meshshot_core::color_map::ColorMap;
use meshshot_core::course::{project_1e, Edition};
use meshshot_core::dataset::DataSet;
use meshshot_core::io::{ply, stl, vtk, vtk_xml};
use meshshot_core::mesh::{ArrayKind, Coords, DataArray, Mesh, ScalarType, Values};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{
    build_scene, build_scene_into, Association, ColorSource, Component, LightDirection, Projection,
    Scene, SceneOptions, ShadingMode, ViewDirection,
};
use std::path::Path;

/// Nine `f32` bit patterns: 0.1, 1, -2.5, 2^-23, the largest finite, the smallest subnormal,
/// -0, π and 16777218 (an even integer above 2^24).
const BITS: [u32; 9] = [
    0x3dcc_cccd,
    0x3f80_0000,
    0xc020_0000,
    0x3400_0000,
    0x7f7f_ffff,
    0x0000_0001,
    0x8000_0000,
    0x4049_0fdb,
    0x4b80_0001,
];

/// The same nine values as `f64`, worked out by hand from the bit patterns (sign, exponent,
/// significand): what every reader must give back.
fn widened() -> [f64; 9] {
    [
        13421773.0 / 134217728.0, // 0x3dcccccd: 13421773 * 2^-27 = 0.100000001490116119384765625
        1.0,
        -2.5,
        1.1920928955078125e-7,                     // 2^-23
        340282346638528859811704183484516925440.0, // (2^24 - 1) * 2^104
        2f64.powi(-149),
        -0.0,
        13176795.0 / 4194304.0, // 0x40490fdb: 13176795 * 2^-22 = 3.1415927410125732421875
        16777218.0,
    ]
}

fn be_u32(bits: &[u32]) -> Vec<u8> {
    bits.iter().flat_map(|b| b.to_be_bytes()).collect()
}

fn le_u32(bits: &[u32]) -> Vec<u8> {
    bits.iter().flat_map(|b| b.to_le_bytes()).collect()
}

/// Every coordinate, by its `f64` bits.
fn coord_bits(c: &Coords) -> Vec<u64> {
    c.iter().flatten().map(f64::to_bits).collect()
}

fn value_bits(v: &Values) -> Vec<u64> {
    v.iter().map(f64::to_bits).collect()
}

fn want_bits(idx: &[usize]) -> Vec<u64> {
    let w = widened();
    idx.iter().map(|&i| w[i].to_bits()).collect()
}

/// A legacy BINARY POLYDATA of three `float` points (`BITS`), one triangle, a `float` scalar, a
/// `float` normal array and a `double` scalar.
fn legacy_binary() -> Vec<u8> {
    let mut f =
        b"# vtk DataFile Version 3.0\nf32 storage\nBINARY\nDATASET POLYDATA\nPOINTS 3 float\n"
            .to_vec();
    f.extend(be_u32(&BITS));
    f.extend(b"\nPOLYGONS 1 4\n");
    for v in [3i32, 0, 1, 2] {
        f.extend(v.to_be_bytes());
    }
    f.extend(b"\nPOINT_DATA 3\nSCALARS s float 1\nLOOKUP_TABLE default\n");
    f.extend(be_u32(&[BITS[1], BITS[0], BITS[2]]));
    f.extend(b"\nNORMALS n float\n");
    let rev: Vec<u32> = BITS.iter().rev().copied().collect();
    f.extend(be_u32(&rev));
    f.extend(b"\nSCALARS d double 1\nLOOKUP_TABLE default\n");
    for v in [0.1f64, 1e300, -0.0] {
        f.extend(v.to_be_bytes());
    }
    f.push(b'\n');
    f
}

#[test]
fn legacy_binary_float_is_kept_as_the_files_f32s() {
    let set = vtk::parse_dataset(&legacy_binary(), "f32.vtk").unwrap();
    let pts = set.points.as_f32().expect("float points are stored as f32");
    let stored: Vec<u32> = pts.iter().flatten().map(|v| v.to_bits()).collect();
    assert_eq!(stored, BITS);
    assert_eq!(
        coord_bits(&set.points),
        want_bits(&[0, 1, 2, 3, 4, 5, 6, 7, 8])
    );

    let mesh = vtk::parse_vtk(&legacy_binary(), "f32.vtk").unwrap();
    assert!(mesh.positions.is_f32());
    assert_eq!(
        mesh.positions.get(2),
        [widened()[6], widened()[7], widened()[8]]
    );
    let s = mesh.point_array("s").unwrap();
    assert!(s.values.is_f32());
    assert_eq!(value_bits(&s.values), want_bits(&[1, 0, 2]));
    let n = mesh.point_array("n").unwrap();
    assert!(n.values.is_f32());
    assert_eq!(
        value_bits(&n.values),
        want_bits(&[8, 7, 6, 5, 4, 3, 2, 1, 0])
    );
    assert_eq!(n.tuple(1).xyz(), [widened()[5], widened()[4], widened()[3]]);
    let d = mesh.point_array("d").unwrap();
    assert_eq!((d.data_type, d.values.is_f32()), (ScalarType::F64, false));
    assert_eq!(
        value_bits(&d.values),
        [0.1f64, 1e300, -0.0].map(f64::to_bits).to_vec()
    );
}

#[test]
fn legacy_double_and_ascii_files() {
    // `double` points stay f64, bit for bit.
    let mut f =
        b"# vtk DataFile Version 3.0\nf64\nBINARY\nDATASET POLYDATA\nPOINTS 1 double\n".to_vec();
    for v in [0.1f64, -1e-300, 2.0f64.powi(60) + 1.0] {
        f.extend(v.to_be_bytes());
    }
    f.extend(b"\nVERTICES 1 2\n");
    for v in [1i32, 0] {
        f.extend(v.to_be_bytes());
    }
    f.push(b'\n');
    let set = vtk::parse_dataset(&f, "f64.vtk").unwrap();
    assert!(set.points.as_f64().is_some());
    assert_eq!(
        coord_bits(&set.points),
        [0.1f64, -1e-300, 2.0f64.powi(60) + 1.0]
            .map(f64::to_bits)
            .to_vec()
    );

    // ASCII: a `float` token is an f32 (kept as one), a `double` token an f64.
    let text = b"# vtk DataFile Version 3.0\nascii\nASCII\nDATASET POLYDATA\nPOINTS 1 float\n\
                 0.1 -2.5 3.4028234663852886e38\nVERTICES 1 2\n1 0\nPOINT_DATA 1\n\
                 SCALARS d double 1\nLOOKUP_TABLE default\n0.1\nSCALARS i int 1\n\
                 LOOKUP_TABLE default\n-7\n";
    let set = vtk::parse_dataset(text, "ascii.vtk").unwrap();
    assert!(set.points.is_f32());
    assert_eq!(coord_bits(&set.points), want_bits(&[0, 2, 4]));
    let d = &set.point_arrays[0];
    assert_eq!(
        (d.values.is_f32(), d.values.get(0).to_bits()),
        (false, 0.1f64.to_bits())
    );
    let i = &set.point_arrays[1];
    assert_eq!((i.values.is_f32(), i.values.get(0)), (false, -7.0));
}

#[test]
fn xml_float32_is_kept_as_f32_in_ascii_and_appended_data() {
    // Points appended raw (UInt32 byte count, then little-endian values); arrays in ASCII.
    let mut f = br#"<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">
  <PolyData>
    <Piece NumberOfPoints="3" NumberOfPolys="1">
      <PointData>
        <DataArray type="Float32" Name="s" format="ascii">0.1 -2.5 1</DataArray>
        <DataArray type="Float64" Name="d" format="ascii">0.1 2 3</DataArray>
      </PointData>
      <Points>
        <DataArray type="Float32" NumberOfComponents="3" format="appended" offset="0"/>
      </Points>
      <Polys>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">3</DataArray>
      </Polys>
    </Piece>
  </PolyData>
  <AppendedData encoding="raw">
   _"#
    .to_vec();
    f.extend(36u32.to_le_bytes());
    f.extend(le_u32(&BITS));
    f.extend(b"\n  </AppendedData>\n</VTKFile>\n");
    let sets = vtk_xml::read_datasets(&f, Path::new("f32.vtp")).unwrap();
    let set: &DataSet = &sets[0];
    assert!(set.points.is_f32());
    assert_eq!(
        coord_bits(&set.points),
        want_bits(&[0, 1, 2, 3, 4, 5, 6, 7, 8])
    );
    let s = &set.point_arrays[0];
    assert!(s.values.is_f32());
    assert_eq!(value_bits(&s.values), want_bits(&[0, 2, 1]));
    let d = &set.point_arrays[1];
    assert!(!d.values.is_f32());
    assert_eq!(d.values.get(0).to_bits(), 0.1f64.to_bits());
}

#[test]
fn ply_and_stl_floats_are_kept_as_f32() {
    let mut f = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
                  property float y\nproperty float z\nproperty float q\nproperty double w\n\
                  element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        .to_vec();
    for p in 0..3 {
        f.extend(le_u32(&BITS[3 * p..3 * p + 3]));
        f.extend(le_u32(&[BITS[8 - p]]));
        f.extend((p as f64 + 0.1).to_le_bytes());
    }
    f.push(3);
    for v in [0i32, 1, 2] {
        f.extend(v.to_le_bytes());
    }
    let set = ply::parse_ply(&f, "f32.ply").unwrap();
    assert!(set.points.is_f32());
    assert_eq!(
        coord_bits(&set.points),
        want_bits(&[0, 1, 2, 3, 4, 5, 6, 7, 8])
    );
    let q = set.point_arrays.iter().find(|a| a.name == "q").unwrap();
    assert!(q.values.is_f32());
    assert_eq!(value_bits(&q.values), want_bits(&[8, 7, 6]));
    let w = set.point_arrays.iter().find(|a| a.name == "w").unwrap();
    assert!(!w.values.is_f32());
    assert_eq!(w.values.get(2).to_bits(), 2.1f64.to_bits());

    // A PLY of double coordinates keeps them as f64.
    let mut g = b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n\
                  property double y\nproperty double z\nend_header\n"
        .to_vec();
    for v in [0.1f64, 0.2, 0.3] {
        g.extend(v.to_le_bytes());
    }
    let set = ply::parse_ply(&g, "f64.ply").unwrap();
    assert!(!set.points.is_f32());
    assert_eq!(
        coord_bits(&set.points),
        [0.1f64, 0.2, 0.3].map(f64::to_bits).to_vec()
    );

    // Binary STL: one facet whose corners are the nine values.
    let mut s = vec![b' '; 80];
    s.extend(1u32.to_le_bytes());
    s.extend(le_u32(&[0, 0, 0x3f80_0000])); // the facet normal (ignored)
    s.extend(le_u32(&BITS));
    s.extend([0, 0]);
    let set = stl::parse_stl(&s, "f32.stl").unwrap();
    assert!(set.points.is_f32());
    assert_eq!(
        coord_bits(&set.points),
        want_bits(&[0, 1, 2, 3, 4, 5, 6, 7, 8])
    );
}

/// `m` with every position and array widened into `f64` storage (the same values).
fn widen(m: &Mesh) -> Mesh {
    let wide = |arrays: &[DataArray]| -> Vec<DataArray> {
        arrays
            .iter()
            .map(|a| DataArray {
                values: Values::F64(a.values.to_vec()),
                ..a.clone()
            })
            .collect()
    };
    Mesh {
        positions: Coords::F64(m.positions.to_f64_vec()),
        point_arrays: wide(&m.point_arrays),
        cell_arrays: wide(&m.cell_arrays),
        field_arrays: wide(&m.field_arrays),
        ..m.clone()
    }
}

/// A torus as a file stores it (`float` points and normals), with `f32` vector, colour and
/// cell-colour arrays, one cell per triangle.
fn f32_torus(nv: usize) -> Mesh {
    let mut m = meshshot_core::generate::torus(nv);
    meshshot_core::generate::round_to_file_types(&mut m);
    let f32s = |v: Vec<f32>| Values::F32(v);
    let p = m.positions.to_f64_vec();
    let vec: Vec<f32> = p
        .iter()
        .flat_map(|q| [q[0] as f32, -q[1] as f32, (q[2] * 3.0) as f32])
        .collect();
    let rgb: Vec<f32> = p
        .iter()
        .flat_map(|q| q.map(|x| ((x / 8.5).clamp(-1.0, 1.0) as f32 + 1.0) / 2.0))
        .collect();
    let nt = m.triangles.len();
    let cells: Vec<f32> = (0..nt)
        .flat_map(|t| {
            let k = (t % 97) as f32 / 96.0;
            [k, 1.0 - k, 0.5]
        })
        .collect();
    let array = |name: &str, kind, values| DataArray {
        name: name.into(),
        kind,
        data_type: ScalarType::F32,
        components: 3,
        values,
    };
    m.point_arrays
        .push(array("vec", ArrayKind::Vectors, f32s(vec)));
    m.point_arrays
        .push(array("rgb", ArrayKind::ColorScalars, f32s(rgb)));
    m.cell_arrays
        .push(array("cells", ArrayKind::ColorScalars, f32s(cells)));
    m.triangle_cells = (0..nt as u32).collect();
    m
}

fn camera() -> Camera {
    Camera {
        near: 1.0,
        far: 100.0,
        angle: std::f64::consts::FRAC_PI_4,
        position: [20.0, 14.0, 25.0],
        focus: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
    }
}

/// The setups the comparison runs: the course's 1E, and camera views over every colour source
/// and shading mode (Gouraud seen toward the eye reads the positions per point again).
fn setups(mesh: &Mesh) -> Vec<(&'static str, SceneOptions)> {
    let cam = |colors: ColorSource, shading: ShadingMode| SceneOptions {
        width: 160,
        height: 120,
        projection: Projection::Camera(camera()),
        colors,
        shading,
        light: LightDirection::FromCamera,
        view: ViewDirection::TowardEye,
        keep_vertex_shading: true,
        ..SceneOptions::course_1d()
    };
    let field = |component| ColorSource::Field {
        name: "vec".into(),
        association: Association::Point,
        component,
        map: ColorMap::course(),
    };
    vec![
        ("1E", project_1e(mesh, Edition::E2016, 0, 1)),
        (
            "course scalar, Gouraud",
            cam(
                ColorSource::Scalar {
                    name: None,
                    map: ColorMap::course(),
                    course: true,
                },
                ShadingMode::Gouraud,
            ),
        ),
        (
            "magnitude, Phong",
            cam(field(Component::Magnitude), ShadingMode::Phong),
        ),
        (
            "component 1, flat",
            cam(field(Component::Index(1)), ShadingMode::Flat),
        ),
        (
            "point colours, Gouraud",
            cam(
                ColorSource::PointColors { name: "rgb".into() },
                ShadingMode::Gouraud,
            ),
        ),
        (
            "cell colours, Phong",
            cam(
                ColorSource::CellColors {
                    name: "cells".into(),
                },
                ShadingMode::Phong,
            ),
        ),
    ]
}

/// Every number of the two scenes by its bits; `Err` names the first difference.
fn same_scene(a: &Scene, b: &Scene) -> Result<(), String> {
    let vertex = |s: &Scene| -> Vec<u64> {
        s.points
            .iter()
            .flat_map(|p| [p.x, p.y].into_iter().chain(p.attrs))
            .map(f64::to_bits)
            .collect()
    };
    if vertex(a) != vertex(b) {
        return Err("points (x, y, attrs)".into());
    }
    let (da, db) = (&a.device, &b.device);
    if da.triangles != db.triangles || da.segments != db.segments || da.dots != db.dots {
        return Err("primitives".into());
    }
    let bits = |v: &Option<Vec<f64>>| {
        v.as_ref()
            .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
    };
    if bits(&da.face_shade) != bits(&db.face_shade) {
        return Err("face shades".into());
    }
    if format!("{:?}", da.cell_colors) != format!("{:?}", db.cell_colors) {
        return Err("cell colours".into());
    }
    if format!("{:?}", a.vertex_shading) != format!("{:?}", b.vertex_shading) {
        return Err("vertex shading".into());
    }
    if a.source_ids != b.source_ids || a.stats != b.stats {
        return Err("source ids or stats".into());
    }
    Ok(())
}

#[test]
fn a_scene_of_f32_storage_is_the_scene_of_the_same_values_in_f64() {
    // 288 points (the sequential passes) and 20000 (the parallel ones).
    for nv in [12, 100] {
        let m32 = f32_torus(nv);
        let m64 = widen(&m32);
        assert!(m32.positions.is_f32() && m32.point_normals().unwrap().values.is_f32());
        assert!(!m64.positions.is_f32() && !m64.point_normals().unwrap().values.is_f32());
        assert_eq!(m32, m64, "the same values");
        let mut reused32 = Scene::default();
        let mut reused64 = Scene::default();
        for (what, opts) in setups(&m32) {
            let what = format!("nv {nv}, {what}");
            let s32 = build_scene(&m32, &opts).unwrap();
            let s64 = build_scene(&m64, &opts).unwrap();
            same_scene(&s32, &s64).unwrap_or_else(|e| panic!("{what}: {e}"));
            // Two frames into a reused scene: the second colours from the scene's cache.
            for frame in 0..2 {
                build_scene_into(&mut reused32, &m32, &opts).unwrap();
                build_scene_into(&mut reused64, &m64, &opts).unwrap();
                same_scene(&reused32, &s64).unwrap_or_else(|e| panic!("{what} f32 {frame}: {e}"));
                same_scene(&reused64, &s64).unwrap_or_else(|e| panic!("{what} f64 {frame}: {e}"));
            }
            let ro = RenderOptions::default();
            let (f32_fb, f64_fb) = (
                render(&s32, &ro, RenderPath::Plain),
                render(&s64, &ro, RenderPath::Plain),
            );
            assert!(f32_fb.non_black() > 0, "{what}: something is drawn");
            assert!(f32_fb.rgb == f64_fb.rgb, "{what}: pixels");
            let depth = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert!(
                depth(&f32_fb.depth) == depth(&f64_fb.depth),
                "{what}: depth"
            );
        }
        // The bounds and the computed normals read the same values too.
        assert_eq!(m32.bounds(), m64.bounds());
        assert_eq!(
            meshshot_core::normals::vertex_normals(&m32.positions, &m32.triangles),
            meshshot_core::normals::vertex_normals(&m64.positions, &m64.triangles)
        );
    }
}

/// The child of [`an_array_too_large_for_memory_is_an_error`]: with the address space limited
/// to what the process has now plus the file's map plus 32 MiB, the reader must refuse the
/// array's 2 x file-size output with an error.
fn child_reads_under_a_limit(path: &Path) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let vm_kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmSize:"))
        .and_then(|l| l.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmSize");
    let file = std::fs::metadata(path).unwrap().len();
    let limit = vm_kb * 1024 + file + (32 << 20);
    let pid = std::process::id().to_string();
    // util-linux's prlimit lowers this process's own limit (no extra dependency for setrlimit).
    let ok = std::process::Command::new("prlimit")
        .args(["--pid", &pid, &format!("--as={limit}")])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "prlimit could not set the limit");
    match vtk::read_vtk_file(path) {
        Ok(_) => panic!("the read succeeded under the limit"),
        Err(e) => println!("ERROR: {e}"),
    }
}

#[test]
fn an_array_too_large_for_memory_is_an_error() {
    // 2^24 `int` values: a 64 MiB file whose array takes 128 MiB as f64.
    const N: usize = 1 << 24;
    let dir = std::env::temp_dir().join(format!("meshshot-storage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("big.vtk");
    if std::env::var_os("MESHSHOT_STORAGE_CHILD").is_some() {
        child_reads_under_a_limit(Path::new(&std::env::var("MESHSHOT_STORAGE_FILE").unwrap()));
        return;
    }
    let mut f =
        b"# vtk DataFile Version 3.0\nbig\nBINARY\nDATASET POLYDATA\nPOINTS 1 float\n".to_vec();
    f.extend([0u8; 12]);
    f.extend(b"\nVERTICES 1 2\n");
    for v in [1i32, 0] {
        f.extend(v.to_be_bytes());
    }
    f.extend(b"\nFIELD FieldData 1\nbig 1 16777216 int\n");
    let at = f.len();
    f.resize(at + 4 * N, 0);
    f.push(b'\n');
    std::fs::write(&path, &f).unwrap();
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "an_array_too_large_for_memory_is_an_error",
            "--nocapture",
        ])
        .args(["--test-threads", "1"])
        .env("MESHSHOT_STORAGE_CHILD", "1")
        .env("MESHSHOT_STORAGE_FILE", &path)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the child failed (an abort?): {:?}\n{stdout}\n{stderr}",
        out.status
    );
    let want = format!(
        "big.vtk: FIELD array big at byte {at}: not enough memory for {N} values of FIELD array big"
    );
    assert!(stdout.contains(&want), "expected {want:?} in:\n{stdout}");
}
