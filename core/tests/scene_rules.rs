//! Scene-building rules: triangles at or behind the eye are dropped and counted, non-finite ones
//! skipped and counted, normals computed when the mesh has none, flat shading from the face
//! normal, Gouraud shade interpolated separately from colour.

use meshshot_core::camera::Camera;
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh};
use meshshot_core::raster::{ATTR_NX, ATTR_SHADE};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, ColorSource, Projection, SceneOptions, ShadingMode};

use meshshot_core::shade::{shade, LightingParameters};

fn mesh(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        positions,
        triangles,
        ..Mesh::default()
    }
}

fn camera_opts() -> SceneOptions {
    SceneOptions {
        width: 100,
        height: 100,
        projection: Projection::Camera(Camera {
            near: 1.0,
            far: 100.0,
            angle: std::f64::consts::FRAC_PI_3,
            position: [0.0, 0.0, 10.0],
            focus: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
        }),
        colors: ColorSource::Constant([1.0, 1.0, 1.0]),
        ..SceneOptions::course_1d()
    }
}

#[test]
fn triangles_behind_the_eye_are_dropped_and_counted() {
    let m = mesh(
        vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 20.0], // behind the eye at z = 10 looking down -z
            [0.0, 0.0, 10.0], // at the eye: w = 0
            [f64::NAN, 0.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 1, 3], [0, 1, 4], [0, 1, 5]],
    );
    let scene = build_scene(&m, &camera_opts()).unwrap();
    assert_eq!(scene.triangles.len(), 1);
    assert_eq!(scene.source_ids, vec![0]);
    assert_eq!(scene.stats.behind_eye, 2);
    assert_eq!(scene.stats.nonfinite, 1);
    let fb = render(&scene, &RenderOptions::default(), RenderPath::Plain);
    assert!(fb.non_black() > 0);
}

#[test]
fn huge_coordinates_render_without_overflow() {
    let m = mesh(
        vec![
            [-1e300, -1e300, 0.0],
            [1e300, -1e300, 0.0],
            [0.0, 1e300, 0.0],
            [1e308, 1e308, 0.0],
        ],
        vec![[0, 1, 2], [0, 1, 3]],
    );
    let opts = SceneOptions {
        width: 64,
        height: 64,
        colors: ColorSource::Constant([0.5, 0.5, 0.5]),
        ..SceneOptions::course_1d()
    };
    let scene = build_scene(&m, &opts).unwrap();
    for path in [RenderPath::Plain, RenderPath::Fast { threads: 2 }] {
        let fb = render(&scene, &RenderOptions::default(), path);
        assert!(fb.rgb.iter().all(|&b| b == 0 || b == 128));
    }
}

#[test]
fn normals_are_computed_when_the_mesh_has_none() {
    // A square in the z = 0 plane, wound so that (C-A) x (B-A) = (0, 0, 1).
    let m = mesh(
        vec![
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
        ],
        vec![[0, 1, 2], [2, 1, 3]],
    );
    let opts = SceneOptions {
        shading: ShadingMode::Gouraud,
        ..camera_opts()
    };
    let scene = build_scene(&m, &opts).unwrap();
    assert!(scene.stats.computed_normals);
    for p in &scene.points {
        let n = &p.attrs[ATTR_NX..ATTR_NX + 3];
        assert!((n[2].abs() - 1.0).abs() < 1e-12, "{n:?}");
    }
}

#[test]
fn flat_shading_uses_the_face_normal_and_gouraud_the_vertex_shade() {
    let mut m = mesh(
        vec![[-2.0, -2.0, 0.0], [2.0, -2.0, 0.0], [0.0, 2.0, 0.0]],
        vec![[0, 1, 2]],
    );
    // Vertex normals that disagree with the face: flat must ignore them.
    m.point_arrays.push(DataArray {
        name: "Normals".into(),
        kind: ArrayKind::Normals,
        data_type: meshshot_core::mesh::ScalarType::F32,
        components: 3,
        values: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.6, 0.0, 0.8],
    });
    let lighting = LightingParameters::default();
    let toward_eye = SceneOptions {
        view: meshshot_core::scene::ViewDirection::TowardEye,
        ..camera_opts()
    };
    let flat = build_scene(
        &m,
        &SceneOptions {
            shading: ShadingMode::Flat,
            ..toward_eye.clone()
        },
    )
    .unwrap();
    let tri = flat.triangle(0);
    let face = meshshot_core::normals::face_normal(m.positions[0], m.positions[1], m.positions[2]);
    // (C-A) x (B-A) for this winding points to -z.
    assert_eq!(face, [0.0, 0.0, -1.0]);
    // V toward the eye from the centroid (0, -2/3, 0): hand-built here.
    let centroid = [0.0, -2.0 / 3.0, 0.0];
    let v = meshshot_core::math::normalize(meshshot_core::math::sub([0.0, 0.0, 10.0], centroid));
    let expected = shade(&lighting, face, lighting.light_dir, v).total;
    for corner in &tri {
        assert_eq!(corner.attrs[ATTR_SHADE], expected);
    }
    let gouraud = build_scene(
        &m,
        &SceneOptions {
            shading: ShadingMode::Gouraud,
            ..toward_eye
        },
    )
    .unwrap();
    let shades: Vec<f64> = gouraud
        .triangle(0)
        .iter()
        .map(|c| c.attrs[ATTR_SHADE])
        .collect();
    assert!(
        shades[0] != shades[1] && shades[1] != shades[2],
        "per-vertex shades {shades:?}"
    );
}

#[test]
fn an_index_out_of_range_is_an_error_not_a_panic() {
    let m = mesh(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2], [0, 1, 7]],
    );
    let err = build_scene(&m, &camera_opts()).unwrap_err().to_string();
    assert!(
        err.contains("triangle 1") && err.contains("point 7"),
        "{err}"
    );
}
