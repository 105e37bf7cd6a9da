//! Scene-building rules: triangles at or behind the eye are dropped and counted, non-finite ones
//! skipped and counted, normals computed when the mesh has none, flat shading from the face
//! normal, Gouraud shade interpolated separately from colour.

use meshshot_core::camera::Camera;
use meshshot_core::color_map::ColorMap;
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh};
use meshshot_core::raster::{ATTR_NX, ATTR_SHADE};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{
    build_scene, ArraySelector, Association, ColorSource, Component, Projection, SceneOptions,
    ShadingMode,
};

use meshshot_core::shade::{shade, LightingParameters};

fn mesh(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        positions: positions.into(),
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
        values: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.6, 0.0, 0.8].into(),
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
    let face = meshshot_core::normals::face_normal(
        m.positions.get(0),
        m.positions.get(1),
        m.positions.get(2),
    );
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

/// A pixel-space scene (the 1D mapping) of `w` x `h` with these colours.
fn pixel_opts(w: usize, h: usize, colors: ColorSource) -> SceneOptions {
    SceneOptions {
        width: w,
        height: h,
        projection: Projection::Identity,
        colors,
        ..SceneOptions::course_1d()
    }
}

fn f64_array(name: &str, kind: ArrayKind, components: usize, values: Vec<f64>) -> DataArray {
    DataArray {
        name: name.into(),
        kind,
        data_type: meshshot_core::mesh::ScalarType::F64,
        components,
        values: values.into(),
    }
}

/// Both paths, the same bytes; returns the plain image.
fn render_both(
    scene: &meshshot_core::scene::Scene,
    opts: &RenderOptions,
) -> meshshot_core::Framebuffer {
    let plain = render(scene, opts, RenderPath::Plain);
    for threads in [1, 2] {
        assert_eq!(plain, render(scene, opts, RenderPath::Fast { threads }));
    }
    plain
}

#[test]
fn cell_data_colours_each_cell_flat() {
    // Two cells: a square of two triangles (cell 0) and a triangle (cell 1), scalars on the
    // course map's breakpoints 1 and 3, whose colours are (71, 71, 219) and (0, 128, 0).
    let mut m = mesh(
        vec![
            [0.0, 0.0, 0.0],
            [9.0, 0.0, 0.0],
            [9.0, 9.0, 0.0],
            [0.0, 9.0, 0.0],
            [12.0, 0.0, 0.0],
            [19.0, 0.0, 0.0],
            [12.0, 9.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]],
    );
    m.triangle_cells = vec![0, 0, 1];
    m.cell_arrays
        .push(f64_array("pressure", ArrayKind::Scalars, 1, vec![1.0, 3.0]));
    // A point scalar that would colour otherwise.
    m.point_arrays
        .push(f64_array("s", ArrayKind::Scalars, 1, vec![5.0; 7]));
    let colors = ColorSource::Field {
        name: "pressure".into(),
        association: Association::Cell,
        component: Component::Magnitude,
        map: ColorMap::course(),
    };
    let scene = build_scene(&m, &pixel_opts(20, 10, colors)).unwrap();
    let fb = render_both(&scene, &RenderOptions::default());
    assert_eq!(fb.get(2, 5), [71, 71, 219]);
    assert_eq!(fb.get(7, 2), [71, 71, 219]);
    assert_eq!(fb.get(13, 1), [0, 128, 0]);
    assert_eq!(fb.get(11, 1), [0, 0, 0]);
    // No cell for a triangle: an error naming it.
    m.triangle_cells.truncate(2);
    let err = build_scene(
        &m,
        &pixel_opts(
            20,
            10,
            ColorSource::CellColors {
                name: "pressure".into(),
            },
        ),
    );
    assert!(err.is_err());
    m.cell_arrays.push(f64_array(
        "rgb",
        ArrayKind::ColorScalars,
        3,
        vec![1.0, 0.5, 0.0, 0.0, 0.0, 1.0],
    ));
    let err = build_scene(
        &m,
        &pixel_opts(20, 10, ColorSource::CellColors { name: "rgb".into() }),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("triangle 2") && err.contains("rgb"), "{err}");
}

#[test]
fn vectors_colour_by_magnitude_or_a_component() {
    // Every point's vector is (3, 4, 0): magnitude 5 -> (107, 0, 0); y = 4 -> (255, 96, 0);
    // x = 3 -> (0, 128, 0) on the course map.
    let mut m = mesh(
        vec![[0.0, 0.0, 0.0], [9.0, 0.0, 0.0], [0.0, 9.0, 0.0]],
        vec![[0, 1, 2]],
    );
    m.point_arrays.push(f64_array(
        "velocity",
        ArrayKind::Vectors,
        3,
        [3.0, 4.0, 0.0].repeat(3),
    ));
    for (text, want) in [
        ("velocity", [107, 0, 0]),
        ("velocity:magnitude", [107, 0, 0]),
        ("velocity:y", [255, 96, 0]),
        ("velocity:0", [0, 128, 0]),
    ] {
        let sel: ArraySelector = text.parse().unwrap();
        let colors = ColorSource::Field {
            name: sel.name,
            association: Association::Point,
            component: sel.component,
            map: ColorMap::course(),
        };
        let scene = build_scene(&m, &pixel_opts(10, 10, colors)).unwrap();
        assert_eq!(
            render_both(&scene, &RenderOptions::default()).get(2, 2),
            want,
            "{text}"
        );
    }
    let colors = ColorSource::Field {
        name: "velocity".into(),
        association: Association::Point,
        component: Component::Index(3),
        map: ColorMap::course(),
    };
    let err = build_scene(&m, &pixel_opts(10, 10, colors))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("3 components") && err.contains("component 3"),
        "{err}"
    );
}

#[test]
fn array_selectors_parse_names_and_components() {
    let sel = |s: &str| s.parse::<ArraySelector>().map(|a| (a.name, a.component));
    assert_eq!(sel("v"), Ok(("v".into(), Component::Magnitude)));
    assert_eq!(sel("v:X"), Ok(("v".into(), Component::Index(0))));
    assert_eq!(sel("v:z"), Ok(("v".into(), Component::Index(2))));
    assert_eq!(sel("v:12"), Ok(("v".into(), Component::Index(12))));
    assert_eq!(sel("v:mag"), Ok(("v".into(), Component::Magnitude)));
    // The text after the last ':' is a component only when it is one.
    assert_eq!(sel("a:b:1"), Ok(("a:b".into(), Component::Index(1))));
    assert_eq!(
        sel("time:step"),
        Ok(("time:step".into(), Component::Magnitude))
    );
    assert_eq!(sel(":x"), Ok((":x".into(), Component::Magnitude)));
    assert!(sel("").is_err());
    assert!("w".parse::<Component>().is_err());
    assert_eq!(Component::Magnitude.value_of(&[-2.0]), -2.0);
    assert_eq!(Component::Magnitude.value_of(&[3.0, 4.0]), 5.0);
}

#[test]
fn byte_colours_are_divided_by_255_unless_colour_scalars() {
    let mut m = mesh(
        vec![[0.0, 0.0, 0.0], [9.0, 0.0, 0.0], [0.0, 9.0, 0.0]],
        vec![[0, 1, 2]],
    );
    let bytes = |name: &str, kind, values: Vec<f64>| DataArray {
        name: name.into(),
        kind,
        data_type: meshshot_core::mesh::ScalarType::U8,
        components: 3,
        values: values.into(),
    };
    // Raw bytes (a scalar array of unsigned_char) and colour scalars stored in [0, 1].
    m.point_arrays.push(bytes(
        "raw",
        ArrayKind::Scalars,
        [255.0, 128.0, 0.0].repeat(3),
    ));
    m.point_arrays.push(bytes(
        "rgb",
        ArrayKind::ColorScalars,
        [1.0, 128.0 / 255.0, 0.0].repeat(3),
    ));
    for name in ["raw", "rgb"] {
        let colors = ColorSource::PointColors { name: name.into() };
        let scene = build_scene(&m, &pixel_opts(10, 10, colors)).unwrap();
        assert_eq!(
            render_both(&scene, &RenderOptions::default()).get(2, 2),
            [255, 128, 0]
        );
    }
}

#[test]
fn segments_and_points_draw_over_triangles_at_equal_depth_unlit() {
    // A triangle, a segment across it and a point on the segment, all at depth 0.5: the
    // global order (triangles, segments, points) decides the ties. Phong shading does not
    // touch segments and points.
    let mut m = mesh(
        vec![
            [0.0, 0.0, 0.5],
            [19.0, 0.0, 0.5],
            [0.0, 19.0, 0.5],
            [1.0, 4.0, 0.5],
            [15.0, 4.0, 0.5],
            [6.0, 4.0, 0.5],
        ],
        vec![[0, 1, 2]],
    );
    m.lines = vec![[3, 4]];
    m.vertices = vec![5];
    m.line_cells = vec![1];
    m.vertex_cells = vec![2];
    m.triangle_cells = vec![0];
    m.cell_arrays.push(f64_array(
        "rgb",
        ArrayKind::ColorScalars,
        3,
        vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    ));
    let opts = SceneOptions {
        shading: ShadingMode::Phong,
        ..pixel_opts(20, 20, ColorSource::CellColors { name: "rgb".into() })
    };
    let scene = build_scene(&m, &opts).unwrap();
    assert_eq!((scene.segments.len(), scene.dots.len()), (1, 1));
    let ro = RenderOptions {
        line_width: 3,
        point_size: 2,
        ..RenderOptions::default()
    };
    let fb = render_both(&scene, &ro);
    // Rows 3..=5 along the segment (ceil(4 - 1.5) = 3); the point's square at columns
    // ceil(6 - 1) = 5, 6 and rows ceil(4 - 1) = 3, 4.
    assert_eq!(fb.get(2, 3), [0, 255, 0]);
    assert_eq!(fb.get(2, 5), [0, 255, 0]);
    assert_eq!(fb.get(7, 5), [0, 255, 0]);
    assert_eq!(fb.get(5, 3), [0, 0, 255]);
    assert_eq!(fb.get(6, 4), [0, 0, 255]);
    assert_eq!(fb.get(6, 5), [0, 255, 0]);
    assert_ne!(fb.get(2, 6), [0, 255, 0]);
    assert_eq!(fb.get(2, 6)[1], 0, "the triangle is red, shaded");
    // Behind the triangle, the segment is hidden; without the depth test it shows.
    let mut behind = m.clone();
    behind.positions.make_f64_mut()[3][2] = 0.0;
    behind.positions.make_f64_mut()[4][2] = 0.0;
    let scene = build_scene(&behind, &opts).unwrap();
    assert_ne!(render_both(&scene, &ro).get(2, 4), [0, 255, 0]);
    let no_depth = RenderOptions {
        depth_test: false,
        ..ro
    };
    assert_eq!(render_both(&scene, &no_depth).get(2, 4), [0, 255, 0]);
}

#[test]
fn framing_colours_by_point_or_cell_arrays_and_components() {
    use meshshot_core::framing::{general_options, ViewSpec};
    let mut m = mesh(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    );
    m.triangle_cells = vec![0];
    m.point_arrays.push(f64_array(
        "velocity",
        ArrayKind::Vectors,
        3,
        [3.0, 4.0, 0.0].repeat(3),
    ));
    m.cell_arrays
        .push(f64_array("id", ArrayKind::Scalars, 1, vec![7.0]));
    let source = |color_by: &str| {
        let spec = ViewSpec {
            color_by: Some(color_by.into()),
            line_width: 4,
            ..ViewSpec::default()
        };
        let (so, ro) = general_options(&m, &spec).unwrap();
        assert_eq!(ro.line_width, 4);
        match so.colors {
            ColorSource::Field {
                name,
                association,
                component,
                ..
            } => (name, association, component),
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(
        source("velocity"),
        ("velocity".into(), Association::Point, Component::Magnitude)
    );
    assert_eq!(
        source("velocity:y"),
        ("velocity".into(), Association::Point, Component::Index(1))
    );
    assert_eq!(
        source("id"),
        ("id".into(), Association::Cell, Component::Magnitude)
    );
    let spec = ViewSpec {
        color_by: Some("nothing:x".into()),
        ..ViewSpec::default()
    };
    assert!(general_options(&m, &spec).is_err());
}
