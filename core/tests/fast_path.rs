//! The fast path against the plain path: random scenes (triangles, segments of widths 1 to 5 and
//! more, points as squares, point and cell colours) in, identical colour bytes and depth bits
//! required out, at several thread counts and band heights; the colour-only render (band-local
//! depth) and scenes rebuilt into used scenes too.

use meshshot_core::camera::get_camera;
use meshshot_core::color_map::ColorMap;
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh};
use meshshot_core::raster::plain::{rasterize_triangle, FragmentSink};
use meshshot_core::raster::{Attrs, DeviceScene, PixelShader, N_ATTRS};
use meshshot_core::render::{
    render_plain, render_shade_map, RenderOptions, Renderer, RendererConfig, Simd,
};
use meshshot_core::scene::{
    build_scene, build_scene_into, Association, ColorSource, Component, LightDirection, Projection,
    Scene, SceneOptions, ShadingMode, ViewDirection,
};
use meshshot_core::shade::{LightingParameters, ShadeTerm, Sidedness};
use meshshot_core::Framebuffer;
use proptest::prelude::*;
mod common;
use common::{first_difference, renderer};

/// Renders on both paths at each (threads, band height) and requires identical bytes; the
/// colour-only render ([`Renderer::render_rgb`], depth kept band by band) into a used buffer
/// must give the same colour bytes.
fn check_scene(scene: &Scene, opts: &RenderOptions, configs: &[(usize, usize)]) {
    check_scene_with(Simd::Auto, scene, opts, configs)
}

/// [`check_scene`] with the given SIMD choice.
fn check_scene_with(simd: Simd, scene: &Scene, opts: &RenderOptions, configs: &[(usize, usize)]) {
    let plain = render_plain(scene, opts);
    for &(threads, band_height) in configs {
        let fast = renderer(threads, band_height, simd).render_new(scene, opts);
        if let Some(d) = first_difference(&plain, &fast) {
            panic!(
                "fast path differs at threads {threads}, band height {band_height}, {simd:?} code, depth test {}: {d}",
                opts.depth_test
            );
        }
        // A used buffer of another size and content: every byte must be overwritten.
        let mut rgb = vec![0x5a; 3 * scene.width * scene.height / 2 + 7];
        renderer(threads, band_height, simd).render_rgb(scene, opts, &mut rgb);
        if rgb != plain.rgb {
            let first = rgb.iter().zip(&plain.rgb).position(|(a, b)| a != b);
            panic!(
                "colour-only render differs at threads {threads}, band height {band_height}, {simd:?} code: lengths {} and {}, first byte {first:?}",
                rgb.len(),
                plain.rgb.len()
            );
        }
    }
}

/// A coordinate along one axis of an image `size` pixels long: mostly on screen, often exactly
/// on or within a hair of a pixel centre, sometimes far off screen or huge.
fn coord(size: usize) -> impl Strategy<Value = f64> {
    let s = size as f64;
    let k = 0..=(size as i64 + 1);
    prop_oneof![
        4 => -0.3 * s..1.3 * s,
        2 => k.clone().prop_map(|k| k as f64),
        2 => (k.clone(), prop_oneof![Just(1e-6), Just(-1e-6), Just(1e-5), Just(-1e-5),
                Just(9.999e-6), Just(-9.999e-6), Just(1.0001e-5), Just(-1.0001e-5), Just(0.5)])
            .prop_map(|(k, e)| k as f64 + e),
        1 => prop_oneof![Just(-1e6), Just(1e6), Just(-3e7), Just(1e300), Just(-1e300),
                Just(1.5e308), Just(-1.7e308)],
    ]
}

/// A depth: often one of a few equal values (ties), sometimes anything, a few beyond [-1, 1].
fn depth_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop_oneof![Just(-0.5), Just(0.0), Just(-0.0), Just(0.5), Just(-1.0)],
        2 => -1.2..1.0f64,
        1 => prop_oneof![Just(-3.0), Just(2.0), Just(1e300), Just(-1e300)],
    ]
}

/// Triangles as corner indices into a point list built alongside: each new triangle either
/// reuses earlier points (shared edges, repeated corners) or adds its own, some of them tiny
/// (sub-pixel), collinear, or with horizontal or vertical edges. Then (in half the meshes)
/// segments — free, short, horizontal, vertical, zero-length, with a non-finite end, chained
/// into polylines or on the triangles' points — and points to draw, some not finite. Each
/// primitive belongs to one of a few cells.
#[derive(Debug, Clone)]
struct RandomMesh {
    width: usize,
    height: usize,
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    lines: Vec<[u32; 2]>,
    vertices: Vec<u32>,
    normals: Vec<f64>,
    colors: Vec<f64>,
    scalars: Vec<f64>,
    vectors: Vec<f64>,
    /// Cells and their arrays: a scalar, a 3-vector and a colour per cell.
    cells: usize,
    triangle_cells: Vec<u32>,
    line_cells: Vec<u32>,
    vertex_cells: Vec<u32>,
}

fn random_mesh(max_tris: usize) -> impl Strategy<Value = RandomMesh> {
    (1usize..=48, 1usize..=40).prop_flat_map(move |(w, h)| {
        let point = move || (coord(w), coord(h), depth_value());
        let tri_shape = prop_oneof![
            // Three free corners.
            4 => (point(), point(), point())
                .prop_map(|(a, b, c)| vec![a, b, c]),
            // Sub-pixel: a corner and two small offsets.
            3 => (point(), -0.9..0.9f64, -0.9..0.9f64, -0.9..0.9f64, -0.9..0.9f64,
                  depth_value(), depth_value())
                .prop_map(|(a, dx1, dy1, dx2, dy2, z1, z2)| vec![
                    a, (a.0 + dx1, a.1 + dy1, z1), (a.0 + dx2, a.1 + dy2, z2)]),
            // Horizontal or vertical edge, collinear, repeated corner.
            2 => (point(), point(), 0..4usize, -3.0..3.0f64)
                .prop_map(|(a, b, kind, s)| match kind {
                    0 => vec![a, (b.0, a.1, b.2), b],
                    1 => vec![a, (a.0, b.1, b.2), b],
                    2 => vec![a, b, (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1), a.2)],
                    _ => vec![a, a, b],
                }),
        ];
        let reuse = prop::collection::vec((0usize..1000, 0usize..1000, 0usize..1000), 0..4);
        let bad = || prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)];
        let seg_shape = prop_oneof![
            // Two free ends.
            3 => (point(), point()).prop_map(|(a, b)| vec![a, b]),
            // Short: an end and a small offset.
            2 => (point(), -3.0..3.0f64, -3.0..3.0f64, depth_value())
                .prop_map(|(a, dx, dy, z)| vec![a, (a.0 + dx, a.1 + dy, z)]),
            // Horizontal, vertical, zero length, exactly diagonal.
            2 => (point(), point(), 0..4usize).prop_map(|(a, b, kind)| match kind {
                0 => vec![a, (b.0, a.1, b.2)],
                1 => vec![a, (a.0, b.1, b.2)],
                2 => vec![a, a],
                _ => vec![a, (a.0 + (b.1 - a.1), b.1, b.2)],
            }),
            // A non-finite end.
            1 => (point(), bad(), any::<bool>())
                .prop_map(|(a, v, in_x)| vec![a, if in_x { (v, a.1, a.2) } else { (a.0, v, a.2) }]),
        ];
        let dot = prop_oneof![6 => point(), 1 => (bad(), coord(h), depth_value())];
        let lines_and_points = (
            any::<bool>(),
            prop::collection::vec((seg_shape, any::<bool>()), 0..40),
            prop::collection::vec((0usize..1000, 0usize..1000), 0..4),
            prop::collection::vec(dot, 0..30),
            prop::collection::vec(0usize..1000, 0..4),
        );
        (
            Just((w, h)),
            prop::collection::vec((tri_shape, any::<bool>()), 0..max_tris),
            reuse,
            prop::collection::vec(-1.5..1.5f64, 3),
            lines_and_points,
            (1usize..=6, 0u32..1000),
        )
            .prop_map(|((w, h), shapes, reuse, nseed, lp, (cells, cseed))| {
                let mut positions: Vec<[f64; 3]> = Vec::new();
                let mut triangles = Vec::new();
                for (corners, share) in shapes {
                    let base = positions.len() as u32;
                    let mut idx = [base, base + 1, base + 2];
                    for c in &corners {
                        positions.push([c.0, c.1, c.2]);
                    }
                    // Share a corner with the previous triangle (a shared edge).
                    if share && base >= 3 {
                        idx[0] = base - 1;
                    }
                    triangles.push(idx);
                }
                let n = positions.len() as u32;
                if n > 0 {
                    for (a, b, c) in reuse {
                        triangles.push([a as u32 % n, b as u32 % n, c as u32 % n]);
                    }
                }
                let (with_lines, segs, seg_reuse, dots, dot_reuse) = lp;
                let (mut lines, mut vertices) = (Vec::new(), Vec::new());
                if with_lines {
                    for (ends, chain) in segs {
                        let base = positions.len() as u32;
                        for e in &ends {
                            positions.push([e.0, e.1, e.2]);
                        }
                        // Chain onto the previous segment (a polyline).
                        let first = if chain && !lines.is_empty() {
                            base - 1
                        } else {
                            base
                        };
                        lines.push([first, base + 1]);
                    }
                    for d in dots {
                        vertices.push(positions.len() as u32);
                        positions.push([d.0, d.1, d.2]);
                    }
                    // Segments and points on the triangles' points.
                    if n > 0 {
                        for (a, b) in seg_reuse {
                            lines.push([a as u32 % n, b as u32 % n]);
                        }
                        for a in dot_reuse {
                            vertices.push(a as u32 % n);
                        }
                    }
                }
                let cell_of =
                    |i: usize, k: u32| ((i as u32).wrapping_mul(7) + cseed + k) % cells as u32;
                let triangle_cells = (0..triangles.len()).map(|i| cell_of(i, 0)).collect();
                let line_cells = (0..lines.len()).map(|i| cell_of(i, 1)).collect();
                let vertex_cells = (0..vertices.len()).map(|i| cell_of(i, 2)).collect();
                let np = positions.len();
                let mut normals = Vec::with_capacity(3 * np);
                let mut colors = Vec::with_capacity(3 * np);
                let mut scalars = Vec::with_capacity(np);
                for i in 0..np {
                    let f = i as f64;
                    let nrm = [
                        (f * 0.37 + nseed[0]).sin(),
                        (f * 0.11 + nseed[1]).cos(),
                        (f * 0.23 + nseed[2]).sin() - 0.5,
                    ];
                    // Every seventh normal is zero (a degenerate corner).
                    if i % 7 == 3 {
                        normals.extend_from_slice(&[0.0; 3]);
                    } else {
                        normals.extend_from_slice(&nrm);
                    }
                    colors.extend_from_slice(&[
                        (f * 0.31).sin().abs(),
                        (f * 0.17).cos().abs(),
                        ((f * 0.05).sin() * 1.2).abs(),
                    ]);
                    scalars.push(0.5 + 6.0 * ((f * 0.13).sin().abs()));
                }
                // Vectors with magnitudes across the course map's range [1, 6) and beyond.
                let vectors = (0..3 * np)
                    .map(|k| 4.0 * ((k as f64) * 0.29).sin())
                    .collect();
                RandomMesh {
                    width: w,
                    height: h,
                    positions,
                    triangles,
                    lines,
                    vertices,
                    normals,
                    colors,
                    scalars,
                    vectors,
                    cells,
                    triangle_cells,
                    line_cells,
                    vertex_cells,
                }
            })
    })
}

fn array(name: &str, kind: ArrayKind, components: usize, values: Vec<f64>) -> DataArray {
    DataArray {
        name: name.into(),
        kind,
        data_type: meshshot_core::mesh::ScalarType::F64,
        components,
        values: values.into(),
    }
}

fn to_mesh(m: &RandomMesh, with_normals: bool) -> Mesh {
    let mut point_arrays = vec![
        array("rgb", ArrayKind::ColorScalars, 3, m.colors.clone()),
        array("s", ArrayKind::Scalars, 1, m.scalars.clone()),
    ];
    if with_normals {
        point_arrays.push(array("Normals", ArrayKind::Normals, 3, m.normals.clone()));
    }
    point_arrays.push(array("v", ArrayKind::Vectors, 3, m.vectors.clone()));
    let c = m.cells as f64;
    let cell_arrays = vec![
        array(
            "cs",
            ArrayKind::Scalars,
            1,
            (0..m.cells).map(|k| 0.7 + k as f64 * 5.6 / c).collect(),
        ),
        array(
            "cv",
            ArrayKind::Vectors,
            3,
            (0..3 * m.cells)
                .map(|k| (k as f64 * 0.8).cos() * 3.0)
                .collect(),
        ),
        array(
            "crgb",
            ArrayKind::ColorScalars,
            3,
            (0..3 * m.cells)
                .map(|k| (k as f64 * 0.37).sin().abs())
                .collect(),
        ),
    ];
    Mesh {
        positions: m.positions.clone().into(),
        triangles: m.triangles.clone(),
        lines: m.lines.clone(),
        vertices: m.vertices.clone(),
        triangle_cells: m.triangle_cells.clone(),
        line_cells: m.line_cells.clone(),
        vertex_cells: m.vertex_cells.clone(),
        point_arrays,
        cell_arrays,
        ..Mesh::default()
    }
}

/// Everything `build_scene` can be asked, drawn at random.
#[derive(Debug, Clone)]
struct RandomOptions {
    projection: u8,
    frame: i64,
    colors: u8,
    flat_color: bool,
    shading: ShadingMode,
    term: ShadeTerm,
    renormalize: bool,
    one_sided: bool,
    normalize_reflection: bool,
    ks_alpha: (f64, f64),
    /// 0: fixed, 1: from the camera, 2: the three-point kit (several lights, the scalar path).
    light_kind: u8,
    view_toward_eye: bool,
    with_normals: bool,
    depth_test: bool,
    line_width: u32,
    point_size: u32,
}

fn random_options() -> impl Strategy<Value = RandomOptions> {
    (
        (
            prop_oneof![6 => Just(0u8), 1 => Just(1u8), 1 => Just(2u8)],
            0i64..1000,
            0u8..8,
            any::<bool>(),
        ),
        (
            prop_oneof![
                Just(ShadingMode::None),
                Just(ShadingMode::Flat),
                Just(ShadingMode::Gouraud),
                Just(ShadingMode::Phong)
            ],
            prop_oneof![
                4 => Just(ShadeTerm::Total),
                1 => Just(ShadeTerm::Ambient),
                1 => Just(ShadeTerm::Diffuse),
                1 => Just(ShadeTerm::Specular)
            ],
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            prop_oneof![Just((5.3, 7.5)), Just((2.8, 50.5)), Just((2.3, 2.5))],
        ),
        (
            0u8..3,
            any::<bool>(),
            any::<bool>(),
            prop::bool::weighted(0.75),
        ),
        (width_px(), width_px()),
    )
        .prop_map(
            |(
                (projection, frame, colors, flat_color),
                (shading, term, renormalize, one_sided, normalize_reflection, ks_alpha),
                (light_kind, view_toward_eye, with_normals, depth_test),
                (line_width, point_size),
            )| RandomOptions {
                projection,
                frame,
                colors,
                flat_color,
                shading,
                term,
                renormalize,
                one_sided,
                normalize_reflection,
                ks_alpha,
                light_kind,
                view_toward_eye,
                with_normals,
                depth_test,
                line_width,
                point_size,
            },
        )
}

/// A line width or point size: 1 to 5 mostly, sometimes 0 (drawn as 1) or wider than the image.
fn width_px() -> impl Strategy<Value = u32> {
    prop_oneof![8 => 1u32..=5, 1 => Just(0u32), 1 => Just(60u32)]
}

/// The render options of a random case.
fn render_options(o: &RandomOptions, background: [u8; 3]) -> RenderOptions {
    RenderOptions {
        depth_test: o.depth_test,
        background,
        line_width: o.line_width,
        point_size: o.point_size,
    }
}

fn scene_options(m: &RandomMesh, o: &RandomOptions) -> SceneOptions {
    let projection = match o.projection {
        0 => Projection::Identity,
        1 => Projection::Course1E,
        _ => Projection::Camera(get_camera(o.frame, 1000)),
    };
    let field = |name: &str, association, component| ColorSource::Field {
        name: name.into(),
        association,
        component,
        map: ColorMap::course(),
    };
    let colors = match o.colors {
        0 => ColorSource::PointColors { name: "rgb".into() },
        1 => ColorSource::Scalar {
            name: Some("s".into()),
            map: ColorMap::course(),
            course: false,
        },
        2 => ColorSource::Constant([0.8, 0.5, 0.25]),
        3 => field("v", Association::Point, Component::Magnitude),
        4 => field("v", Association::Point, Component::Index(1)),
        5 => field("cs", Association::Cell, Component::Magnitude),
        6 => field("cv", Association::Cell, Component::Index(2)),
        _ => ColorSource::CellColors {
            name: "crgb".into(),
        },
    };
    SceneOptions {
        width: m.width,
        height: m.height,
        projection,
        colors,
        flat_color: o.flat_color,
        shading: o.shading,
        lighting: LightingParameters {
            ks: o.ks_alpha.0,
            alpha: o.ks_alpha.1,
            diffuse: if o.one_sided {
                Sidedness::OneSided
            } else {
                Sidedness::TwoSided
            },
            normalize_reflection: o.normalize_reflection,
            ..LightingParameters::default()
        },
        light: match o.light_kind {
            0 => LightDirection::Fixed,
            1 => LightDirection::FromCamera,
            _ => LightDirection::ThreePoint,
        },
        view: if o.view_toward_eye {
            ViewDirection::TowardEye
        } else {
            ViewDirection::Constant([0.0, 0.0, -1.0])
        },
        term: o.term,
        renormalize: o.renormalize,
        keep_vertex_shading: false,
    }
}

/// Positions for the fixed 1E mapping and the camera: device-like coordinates mapped back to
/// the course's world cube, so that the triangles land on (and around) the small image.
fn to_world(m: &RandomMesh, o: &RandomOptions) -> RandomMesh {
    let mut m = m.clone();
    match o.projection {
        1 => {
            for p in &mut m.positions {
                *p = [p[0] / 50.0 - 10.0, p[1] / 50.0 - 10.0, p[2] / 0.05 + 10.0];
            }
        }
        2 => {
            let (w, h) = (m.width as f64, m.height as f64);
            for p in &mut m.positions {
                *p = [
                    20.0 * p[0] / w - 10.0,
                    20.0 * p[1] / h - 10.0,
                    10.0 * p[2].clamp(-1.0, 1.0),
                ];
            }
        }
        _ => {}
    }
    m
}

const CONFIGS: [(usize, usize); 6] = [(1, 0), (2, 1), (3, 3), (8, 5), (2, 16), (3, 64)];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random meshes through the real front end (`build_scene`) with random options.
    #[test]
    fn fast_matches_plain_on_random_meshes(m in random_mesh(300), o in random_options()) {
        let m = to_world(&m, &o);
        let mesh = to_mesh(&m, o.with_normals);
        let Ok(scene) = build_scene(&mesh, &scene_options(&m, &o)) else {
            return Ok(());
        };
        let opts = render_options(&o, [3, 7, 11]);
        check_scene(&scene, &opts, &CONFIGS);
    }

    /// Scenes `build_scene` never makes: non-finite coordinates and attributes injected after
    /// the fact (the fast path must skip exactly the triangles the plain path skips).
    #[test]
    fn fast_matches_plain_with_non_finite_values(
        m in random_mesh(120),
        o in random_options(),
        poison in prop::collection::vec((0usize..10_000, 0usize..10, 0usize..3), 0..12),
    ) {
        let mut o = o;
        o.projection = 0;
        let mesh = to_mesh(&m, o.with_normals);
        let Ok(mut scene) = build_scene(&mesh, &scene_options(&m, &o)) else {
            return Ok(());
        };
        let n = scene.points.len();
        if n > 0 {
            for (p, slot, kind) in poison {
                let v = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][kind];
                let pt = &mut scene.points[p % n];
                match slot {
                    0 => pt.x = v,
                    1 => pt.y = v,
                    s => pt.attrs[s - 2] = v,
                }
            }
        }
        if let Some(face) = scene.face_shade.as_mut() {
            if let Some(f) = face.first_mut() {
                *f = f64::NAN;
            }
        }
        if let Some(cells) = scene.cell_colors.as_mut() {
            for c in cells.segments.iter_mut().chain(cells.dots.iter_mut()).step_by(3) {
                c[1] = f64::NAN;
            }
        }
        let opts = render_options(&o, [0, 0, 0]);
        check_scene(&scene, &opts, &CONFIGS);
    }

    /// A scene built into a used scene (another mesh's, with other options: its buffers are
    /// reused) is the scene built afresh, field for field (compared as printed, which tells
    /// every bit of a number but a NaN's payload), or the same error and nothing to draw.
    #[test]
    fn scene_built_into_a_used_scene_is_a_fresh_one(
        m1 in random_mesh(200),
        o1 in random_options(),
        m2 in random_mesh(200),
        o2 in random_options(),
    ) {
        let (w1, w2) = (to_world(&m1, &o1), to_world(&m2, &o2));
        let (mesh1, mesh2) = (to_mesh(&w1, o1.with_normals), to_mesh(&w2, o2.with_normals));
        let mut used = Scene::default();
        let _ = build_scene_into(&mut used, &mesh1, &scene_options(&w1, &o1));
        let reused = build_scene_into(&mut used, &mesh2, &scene_options(&w2, &o2));
        let fresh = build_scene(&mesh2, &scene_options(&w2, &o2));
        match (reused, fresh) {
            (Ok(()), Ok(fresh)) => {
                prop_assert_eq!(format!("{used:?}"), format!("{fresh:?}"));
            }
            (Err(a), Err(b)) => {
                prop_assert_eq!(a.to_string(), b.to_string());
                // A failed build draws nothing (no index left past the new points).
                prop_assert_eq!(used.primitives(), 0);
            }
            (a, b) => prop_assert!(false, "into a used scene: {a:?}; fresh: {:?}", b.map(|_| ())),
        }
    }

    /// The shade map (the lecture's per-pixel shading values) on both paths.
    #[test]
    fn shade_map_matches_plain(m in random_mesh(150), o in random_options()) {
        let m = to_world(&m, &o);
        let mesh = to_mesh(&m, o.with_normals);
        let Ok(scene) = build_scene(&mesh, &scene_options(&m, &o)) else {
            return Ok(());
        };
        let opts = render_options(&o, [0, 0, 0]);
        let plain = render_shade_map(&scene, &opts);
        for threads in [1, 2] {
            let fast = renderer(threads, 0, Simd::Auto).render_shade_map(&scene, &opts);
            let same = plain.len() == fast.len()
                && plain.iter().zip(&fast).all(|(a, b)| a.to_bits() == b.to_bits());
            prop_assert!(same, "shade map differs at {threads} threads");
        }
    }
}

/// Counts the plain path's fragments.
struct Count(u64);
impl FragmentSink for Count {
    fn fragment(&mut self, _col: usize, _row: usize, _attrs: &Attrs) {
        self.0 += 1;
    }
}

/// A small deterministic generator (the test must not depend on proptest's seed).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A few thousand random triangles of every size on an odd-sized image, Phong-shaded.
fn odd_size_scene(shading: ShadingMode) -> Scene {
    let (w, h) = (257usize, 131usize);
    let mut rng = Lcg(0x5eed);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in 0..4000u32 {
        let size = match t % 4 {
            0 => 0.8,
            1 => 4.0,
            2 => 30.0,
            _ => 300.0,
        };
        let (cx, cy) = (
            rng.next() * 1.2 * w as f64 - 10.0,
            rng.next() * 1.2 * h as f64 - 10.0,
        );
        for _ in 0..3 {
            let z = if t % 3 == 0 {
                [-0.5, 0.0, 0.5][(rng.next() * 3.0) as usize % 3]
            } else {
                rng.next() * 2.0 - 1.0
            };
            positions.push([
                cx + (rng.next() - 0.5) * size,
                cy + (rng.next() - 0.5) * size,
                z,
            ]);
        }
        triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    let np = positions.len();
    let normals: Vec<f64> = (0..3 * np).map(|_| rng.next() * 2.0 - 1.0).collect();
    let colors: Vec<f64> = (0..3 * np).map(|_| rng.next()).collect();
    let mesh = Mesh {
        positions: positions.into(),
        triangles,
        point_arrays: vec![
            array("rgb", ArrayKind::ColorScalars, 3, colors),
            array("Normals", ArrayKind::Normals, 3, normals),
        ],
        ..Mesh::default()
    };
    let so = SceneOptions {
        width: w,
        height: h,
        projection: Projection::Identity,
        colors: ColorSource::PointColors { name: "rgb".into() },
        shading,
        ..SceneOptions::course_1d()
    };
    build_scene(&mesh, &so).unwrap()
}

#[test]
fn odd_size_image_with_thousands_of_triangles() {
    for shading in [ShadingMode::Phong, ShadingMode::Gouraud] {
        let scene = odd_size_scene(shading);
        for depth_test in [true, false] {
            let opts = RenderOptions {
                depth_test,
                ..RenderOptions::default()
            };
            check_scene(
                &scene,
                &opts,
                &[(1, 0), (2, 0), (3, 7), (8, 1), (2, 32), (2, 200)],
            );
        }
    }
}

/// The portable code (what runs without AVX2) against the plain path.
#[test]
fn portable_code_matches_plain() {
    assert!(!renderer(1, 0, Simd::Portable).uses_avx2());
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 64,
        ..ProptestConfig::default()
    });
    let result = runner.run(&(random_mesh(200), random_options()), |(m, o)| {
        let m = to_world(&m, &o);
        let mesh = to_mesh(&m, o.with_normals);
        if let Ok(scene) = build_scene(&mesh, &scene_options(&m, &o)) {
            let opts = render_options(&o, [1, 2, 3]);
            check_scene_with(Simd::Portable, &scene, &opts, &[(1, 0), (2, 3)]);
        }
        Ok(())
    });
    for shading in [ShadingMode::Phong, ShadingMode::Flat] {
        check_scene_with(
            Simd::Portable,
            &odd_size_scene(shading),
            &RenderOptions::default(),
            &[(1, 0), (3, 5)],
        );
    }
    result.unwrap();
}

/// Rendering into a used framebuffer of another size overwrites all of it.
#[test]
fn render_into_a_used_framebuffer() {
    let scene = odd_size_scene(ShadingMode::Phong);
    let opts = RenderOptions::default();
    let plain = render_plain(&scene, &opts);
    for (w, h) in [(1000, 7), (3, 2), (257, 131)] {
        let mut fb = Framebuffer::new(w, h);
        fb.rgb.fill(200);
        fb.depth.fill(7.0);
        renderer(2, 0, Simd::Auto).render(&scene, &opts, &mut fb);
        assert_eq!(first_difference(&plain, &fb), None);
    }
}

#[test]
fn stats_add_up() {
    // The counts are checked against the naive renderer of `independent/` (SPEC's rules written
    // again, no library code): its fragments, its z-buffer, its per-pixel winners.
    #[path = "independent/mod.rs"]
    #[allow(clippy::duplicate_mod)]
    mod independent;

    let scene = odd_size_scene(ShadingMode::Phong);
    let opts = RenderOptions::default();
    let mut fb = Framebuffer::new(0, 0);
    let st = renderer(2, 8, Simd::Auto).render(&scene, &opts, &mut fb);
    // The scene's corners are the mesh's own pixel coordinates (identity projection).
    let input = independent::Input {
        positions: scene
            .points
            .iter()
            .map(|p| [p.x, p.y, p.attrs[0]])
            .collect(),
        triangles: scene
            .triangles
            .iter()
            .map(|t| t.map(|i| i as usize))
            .collect(),
        colors: Some(vec![[0.5; 3]; scene.points.len()]),
        ..independent::Input::default()
    };
    let finite = |i: usize| {
        input.triangles[i]
            .iter()
            .all(|&k| input.positions[k].iter().all(|v| v.is_finite()))
    };
    let nonfinite = (0..input.triangles.len()).filter(|&i| !finite(i)).count();
    let (mut fragments, mut drawn) = (0u64, 0usize);
    for (i, t) in input.triangles.iter().enumerate() {
        if !finite(i) {
            continue;
        }
        let corner = |k: usize| independent::Corner {
            x: input.positions[k][0],
            y: input.positions[k][1],
            v: [input.positions[k][2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        };
        let before = fragments;
        independent::rasterize(t.map(corner), scene.width, scene.height, |_, _, _| {
            fragments += 1
        });
        drawn += usize::from(fragments > before);
    }
    let rules = independent::Rules {
        width: scene.width,
        height: scene.height,
        ..independent::Rules::project_1d()
    };
    let want = independent::render(&input, &rules);
    let won = want.owner.iter().filter(|&&o| o != usize::MAX).count();
    // Pixels whose winner lies exactly on the far plane keep the cleared depth -1.
    let won_at_far = (0..want.owner.len())
        .filter(|&i| want.owner[i] != usize::MAX && want.depth[i] == -1.0)
        .count();
    let covered = fb.depth.iter().filter(|&&d| d != -1.0).count();

    assert_eq!(st.triangles_input, scene.triangles.len());
    assert_eq!(st.triangles_nonfinite, nonfinite);
    assert_eq!(st.triangles_rasterized, drawn, "triangles with a fragment");
    assert_eq!(st.triangles_culled, st.triangles_input - drawn);
    let mut plain = Count(0);
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), scene.width, scene.height, &mut plain);
    }
    assert_eq!(plain.0, fragments, "the plain path's fragments");
    assert_eq!(
        st.fragments_tested, fragments,
        "fragments generated and tested"
    );
    assert_eq!(
        st.fragments_kept, won as u64,
        "pixels with a winning fragment"
    );
    assert_eq!(covered + won_at_far, won, "covered pixels");
    assert!(
        fragments > won as u64 && won > 10_000,
        "{fragments} fragments, {won} won"
    );
    assert!(st.total >= st.setup && st.total >= st.bands);
}

/// Images at and beyond the sizes the front end's 16-bit bounds cover (wider ones take the exact
/// path), with triangles across the whole image and beyond it.
#[test]
fn very_wide_and_very_tall_images() {
    for (w, h) in [(32766usize, 3usize), (32768, 2), (3, 32768)] {
        let (fw, fh) = (w as f64, h as f64);
        let mesh = Mesh {
            positions: vec![
                [-5.0, -1.0, 0.0],
                [fw + 5.0, 0.5, 0.2],
                [fw * 0.5, fh + 1.0, -0.3],
                [fw - 1.5, fh - 1.0, 0.5],
                [fw - 0.5, fh - 1.0, 0.5],
                [fw - 1.0, fh - 0.2, 0.5],
                [1.0, 1.0, 0.9],
                [fw * 0.25, 2.0, 0.9],
                [1.0, fh * 0.75, 0.9],
            ]
            .into(),
            triangles: vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]],
            ..Mesh::default()
        };
        let so = SceneOptions {
            width: w,
            height: h,
            colors: ColorSource::Constant([0.25, 0.5, 1.0]),
            projection: Projection::Identity,
            ..SceneOptions::course_1d()
        };
        let scene = build_scene(&mesh, &so).unwrap();
        check_scene(&scene, &RenderOptions::default(), &[(1, 0), (2, 7)]);
    }
}

#[test]
fn empty_and_one_pixel_scenes() {
    let mesh = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.0, 0.3, 0.0]].into(),
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    for (w, h, tris) in [(1, 1, 1), (1, 1, 0), (5, 1, 1), (1, 5, 1)] {
        let mut m = mesh.clone();
        m.triangles.truncate(tris);
        let so = SceneOptions {
            width: w,
            height: h,
            colors: ColorSource::Constant([0.5, 0.25, 1.0]),
            projection: Projection::Identity,
            ..SceneOptions::course_1d()
        };
        let scene = build_scene(&m, &so).unwrap();
        let opts = RenderOptions::default();
        let plain = render_plain(&scene, &opts);
        for threads in [0, 1, 2, 3] {
            assert_eq!(
                first_difference(
                    &plain,
                    &renderer(threads, 0, Simd::Auto).render_new(&scene, &opts)
                ),
                None
            );
        }
    }
}

/// One renderer shared by several threads rendering different scenes at once: every image is
/// the plain path's.
#[test]
fn one_renderer_serves_several_threads() {
    let scenes: Vec<Scene> = [ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat]
        .into_iter()
        .map(odd_size_scene)
        .collect();
    let opts = RenderOptions::default();
    let plains: Vec<Framebuffer> = scenes.iter().map(|s| render_plain(s, &opts)).collect();
    for threads in [1, 2] {
        let shared = Renderer::new(RendererConfig {
            threads,
            band_height: 5,
            simd: Simd::Auto,
        })
        .unwrap();
        std::thread::scope(|scope| {
            for (scene, plain) in scenes.iter().zip(&plains) {
                let shared = &shared;
                scope.spawn(move || {
                    for _ in 0..3 {
                        let fb = shared.render_new(scene, &opts);
                        assert_eq!(first_difference(plain, &fb), None);
                    }
                });
            }
        });
        shared.release_memory();
        assert_eq!(
            first_difference(&plains[0], &shared.render_new(&scenes[0], &opts)),
            None
        );
    }
}

/// Thousands of segments (long and short, every direction) and points over thousands of
/// triangles on an odd-sized image, at several widths, with and without the depth test.
#[test]
fn odd_size_image_with_lines_and_points() {
    let mut rng = Lcg(0x11e5);
    let base = odd_size_scene(ShadingMode::Phong);
    let (w, h) = (base.width as f64, base.height as f64);
    let mut scene = base.clone();
    let first_new = scene.points.len() as u32;
    let mut corner = |scene: &mut Scene, x: f64, y: f64| {
        let mut p = scene.points[0];
        p.x = x;
        p.y = y;
        // Depths on a few shared values (ties with each other and with triangles).
        p.attrs[0] = [-0.5, 0.0, 0.5][(rng.next() * 3.0) as usize % 3];
        p.attrs[1] = rng.next();
        p.attrs[2] = rng.next();
        p.attrs[3] = rng.next();
        scene.points.push(p);
        scene.points.len() as u32 - 1
    };
    let mut rng2 = Lcg(0xd07);
    for k in 0..3000u32 {
        let len = [0.0, 0.7, 6.0, 80.0, 400.0][k as usize % 5];
        let (x, y) = (rng2.next() * 1.2 * w - 10.0, rng2.next() * 1.2 * h - 10.0);
        let ang = rng2.next() * std::f64::consts::TAU;
        let a = corner(&mut scene, x, y);
        let b = corner(&mut scene, x + len * ang.cos(), y + len * ang.sin());
        scene.segments.push([a, b]);
    }
    for k in 0..1500u32 {
        scene.dots.push(first_new + (k * 7) % 6000);
    }
    for (line_width, point_size) in [(1, 1), (2, 3), (5, 2), (3, 0)] {
        for depth_test in [true, false] {
            let opts = RenderOptions {
                depth_test,
                line_width,
                point_size,
                ..RenderOptions::default()
            };
            check_scene(&scene, &opts, &[(1, 0), (2, 0), (3, 7), (2, 1), (2, 200)]);
            check_scene_with(Simd::Portable, &scene, &opts, &[(2, 5)]);
        }
    }
}

/// `PhongLanes::pixels_avx2` against the scalar definition (`phong_pixel` through
/// `PhongLanes::pixel`), lane by lane, on inputs built to reach every lane rule: byte boundaries
/// inside the power's bracket (the lane falls back to `pow`), NaN and infinite normals and
/// colours, negative colours, `R.V` at and around 0, huge and tiny `R.V` (outside the bracket's
/// domain), a non-half-integer alpha and a negative `Ks` (no bracket), every term and option.
#[test]
fn phong_lanes_match_the_scalar_rule() {
    use meshshot_core::shade::{pow_bounds, shade, PhongLanes};
    if !std::arch::is_x86_feature_detected!("avx2") {
        println!("skipped: this CPU has no AVX2 (the lanes are not used here)");
        return;
    }
    let mut seed = 0x853c49e6748fea9bu64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let specials = [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        0.0,
        -0.0,
        1e300,
        1e-300,
        -1.0,
        5e-324,
    ];
    let terms = [
        ShadeTerm::Total,
        ShadeTerm::Ambient,
        ShadeTerm::Diffuse,
        ShadeTerm::Specular,
    ];
    let (mut fallbacks_forced, mut checked) = (0u64, 0u64);
    let mut reported = false;
    for case in 0..40_000usize {
        let base_ks = [5.3, 2.3, 2.8, 0.5, -1.0, 0.0][case % 6];
        let alpha = [7.5, 2.5, 50.5, 7.3, 1.5, 399.5, 3.0][(case / 6) % 7];
        let params = LightingParameters {
            alpha,
            ks: base_ks,
            normalize_reflection: case % 3 == 0,
            diffuse: if case % 2 == 0 {
                Sidedness::TwoSided
            } else {
                Sidedness::OneSided
            },
            ..LightingParameters::default()
        };
        let term = terms[(case / 42) % 4];
        let renormalize = (case / 168) % 2 == 1;
        let view = [0.3, -0.2, -0.9];
        let mut v = [[0.0f64; 4]; 6];
        for lane in 0..4 {
            let kind = (rnd() * 10.0) as usize;
            let mut n = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let mut c = [
                (rnd() * 255.0).floor() / 255.0,
                rnd(),
                (rnd() * 64.0).floor() / 64.0,
            ];
            match kind {
                0 => n[lane % 3] = specials[(rnd() * 9.0) as usize],
                1 => c[lane % 3] = specials[(rnd() * 9.0) as usize],
                2 => n = [n[0] * 1e-160, n[1] * 1e-160, n[2] * 1e-160],
                3 => n = [n[0] * 1e3, n[1] * 1e3, n[2] * 1e3],
                _ => {}
            }
            for k in 0..3 {
                v[k][lane] = c[k];
                v[3 + k][lane] = n[k];
            }
        }
        // Half the cases: Ks chosen so that lane 0's specular byte boundary falls inside its
        // bracket (the lane must go to `pow`).
        let mut params = params;
        if case % 2 == 1 && base_ks > 0.0 {
            let n0 = [v[3][0], v[4][0], v[5][0]];
            let n0 = if renormalize {
                meshshot_core::math::normalize(n0)
            } else {
                n0
            };
            let x = shade(&params, n0, params.light_dir, view).r_dot_v;
            let c0 = v[0][0];
            if x > 0.0 && c0 > 0.0 && pow_bounds(x, alpha).is_some() {
                let s = x.powf(alpha);
                let k = (rnd() * 200.0).floor() + 1.0;
                let target = (k + 0.00001) / 255.0 / c0;
                params.ks = match term {
                    ShadeTerm::Total => {
                        let p = shade(&params, n0, params.light_dir, view);
                        (target - (p.ambient + p.diffuse)) / s
                    }
                    _ => target / s,
                };
                if params.ks > 0.0 {
                    fallbacks_forced += 1;
                }
            }
        }
        let lanes = PhongLanes::new(params, params.light_dir, view, term, renormalize);
        // SAFETY: AVX2 checked above.
        let got = unsafe { lanes.pixels_avx2(&v) };
        for lane in 0..4 {
            let n = [v[3][lane], v[4][lane], v[5][lane]];
            let c = [v[0][lane], v[1][lane], v[2][lane]];
            let want = lanes.pixel(n, c);
            assert_eq!(
                got[lane], want,
                "case {case} lane {lane}: n {n:?} c {c:?} {params:?} {term:?} renorm {renormalize}"
            );
            // And the definition itself: `shaded_byte` of `shade`'s term.
            let nn = if renormalize {
                meshshot_core::math::normalize(n)
            } else {
                n
            };
            // (Only for finite inputs: with an infinite or NaN value `phong_pixel` and `shade`
            // may disagree, which the lanes do not change; both raster paths use the former.)
            let s = shade(&params, nn, params.light_dir, view).term(term);
            let def = c.map(|ck| meshshot_core::shade::shaded_byte(ck, s));
            let finite = n.iter().chain(&c).all(|x| x.is_finite());
            if finite {
                assert_eq!(
                    want, def,
                    "case {case} lane {lane}: n {n:?} c {c:?} {params:?}"
                );
            } else if want != def && !reported {
                reported = true;
                println!("note: phong_pixel {want:?} != shade's bytes {def:?} at n {n:?} c {c:?} {params:?} {term:?}");
            }
            checked += 1;
        }
    }
    assert!(
        fallbacks_forced > 1000,
        "only {fallbacks_forced} forced fallbacks"
    );
    assert_eq!(checked, 160_000);
}

/// `PhongLanes::pixels_avx2` with several lights (the three-point kit, random kits) against the
/// scalar rule lane by lane, and against the definition (`shaded_byte` of `shade_lights`) for
/// finite inputs; specials, negative colours, component terms and a non-half-integer alpha
/// reach the lanes' fallbacks.
#[test]
fn phong_lanes_with_several_lights_match_the_scalar_rule() {
    use meshshot_core::shade::{shade_lights, three_point_lights, PhongLanes};
    if !std::arch::is_x86_feature_detected!("avx2") {
        println!("skipped: this CPU has no AVX2 (the lanes are not used here)");
        return;
    }
    let mut seed = 0x2545f4914f6cdd1du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let specials = [f64::NAN, f64::INFINITY, 0.0, -0.0, 1e300, 1e-300, -1.0];
    let terms = [
        ShadeTerm::Total,
        ShadeTerm::Specular,
        ShadeTerm::Ambient,
        ShadeTerm::Diffuse,
    ];
    let mut checked = 0u64;
    for case in 0..30_000usize {
        let params = LightingParameters {
            ka: 0.3,
            kd: 0.7,
            ks: [0.5, 5.3, 2.8, 0.0][case % 4],
            alpha: [20.0, 7.5, 50.5, 7.3][(case / 4) % 4],
            normalize_reflection: case % 3 != 0,
            diffuse: if case % 5 == 0 {
                Sidedness::OneSided
            } else {
                Sidedness::TwoSided
            },
            ..LightingParameters::default()
        };
        let mut frame = || meshshot_core::math::normalize([rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]);
        let (u, v_axis, w) = if case % 2 == 0 {
            ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
        } else {
            (frame(), frame(), frame())
        };
        let lights = three_point_lights(u, v_axis, w);
        let view = if case % 7 == 0 {
            [0.0, 0.0, 1.0]
        } else {
            [0.3, -0.2, 0.9]
        };
        let term = terms[(case / 16) % 4];
        let renormalize = (case / 64) % 2 == 1;
        let mut v = [[0.0f64; 4]; 6];
        for lane in 0..4 {
            let mut n = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let mut c = [(rnd() * 255.0).floor() / 255.0, rnd(), 1.0];
            match (rnd() * 12.0) as usize {
                0 => n[lane % 3] = specials[(rnd() * 7.0) as usize],
                1 => c[lane % 3] = specials[(rnd() * 7.0) as usize],
                2 => n = [n[0] * 1e-160, n[1] * 1e-160, n[2] * 1e-160],
                _ => {}
            }
            for k in 0..3 {
                v[k][lane] = c[k];
                v[3 + k][lane] = n[k];
            }
        }
        let lanes = PhongLanes::with_lights(params, lights, view, term, renormalize);
        // SAFETY: AVX2 checked above.
        let got = unsafe { lanes.pixels_avx2(&v) };
        for lane in 0..4 {
            let n = [v[3][lane], v[4][lane], v[5][lane]];
            let c = [v[0][lane], v[1][lane], v[2][lane]];
            let want = lanes.pixel(n, c);
            assert_eq!(got[lane], want, "case {case} lane {lane}: n {n:?} c {c:?}");
            if n.iter().chain(&c).all(|x| x.is_finite()) {
                let nn = if renormalize {
                    meshshot_core::math::normalize(n)
                } else {
                    n
                };
                let s = shade_lights(&params, nn, &lights, view).term(term);
                let def = c.map(|ck| meshshot_core::shade::shaded_byte(ck, s));
                assert_eq!(want, def, "case {case} lane {lane}: n {n:?} c {c:?}");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 120_000);
}

/// A colour or shade value for [`lanes_scene`]: mostly in [0, 1], often on the k/255 grid,
/// sometimes beyond [0, 1], a signed zero, or huge (interpolating between huge values of
/// opposite signs overflows to infinities and NaN at the pixels).
fn lanes_value(rng: &mut Lcg) -> f64 {
    match (rng.next() * 12.0) as usize {
        0..=4 => rng.next(),
        5 | 6 => (rng.next() * 256.0).floor() / 255.0,
        7 => [1.5, 3.0, 1.0000001, 255.0][(rng.next() * 4.0) as usize % 4],
        8 => [-0.2, -1e-9, -0.0, 0.0][(rng.next() * 4.0) as usize % 4],
        9 => [1e308, -1e308, 1.7e308, -1.7e308][(rng.next() * 4.0) as usize % 4],
        _ => rng.next() * 2.0 - 0.5,
    }
}

/// A shade that puts `c * shade` within about 1e-12 (relative) of a byte boundary of
/// `shaded_byte`, `(k + 0.00001) / 255` for a random `k`.
fn boundary_shade(rng: &mut Lcg, c: f64) -> f64 {
    let k = (rng.next() * 255.0).floor();
    let e = (rng.next() * 2.0 - 1.0) * 1e-12;
    (k + 0.00001) / 255.0 * (1.0 + e) / c
}

/// A random scene for the unlit and interpolated shaders, made directly in device space:
/// small triangles (runs of 1 to 9 pixels), some tall ones (the bands' own rows), some with
/// one colour and shade on every corner (so that the pixels get exactly the value chosen:
/// byte boundaries), colours and shades beyond [0, 1] and huge; flat colour, cell colours and
/// face shades at random.
fn lanes_scene(rng: &mut Lcg, shader: PixelShader) -> Scene {
    use meshshot_core::raster::{CellColors, RasterVertex, ATTR_R, ATTR_SHADE, ATTR_Z};
    let w = 1 + (rng.next() * 40.0) as usize;
    let h = 1 + (rng.next() * 24.0) as usize;
    let n = 1 + (rng.next() * 60.0) as usize;
    let (flat_color, cells, faces) = (rng.next() < 0.25, rng.next() < 0.25, rng.next() < 0.3);
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    let mut cell_tris = Vec::new();
    let mut face = Vec::new();
    for _ in 0..n {
        let tall = rng.next() < 0.15;
        let (sx, sy) = if tall { (30.0, 30.0) } else { (9.0, 4.0) };
        let (cx, cy) = (
            rng.next() * (w as f64 + 4.0) - 2.0,
            rng.next() * (h as f64 + 4.0) - 2.0,
        );
        let constant = rng.next() < 0.4;
        let color = [lanes_value(rng), lanes_value(rng), lanes_value(rng)];
        let shade = if rng.next() < 0.5 && color[0] != 0.0 && color[0].abs() < 1e300 {
            boundary_shade(rng, color[0])
        } else {
            lanes_value(rng)
        };
        let b = points.len() as u32;
        for _ in 0..3 {
            let mut attrs = [0.0; N_ATTRS];
            attrs[ATTR_Z] = [-0.5, 0.0, 0.5][(rng.next() * 3.0) as usize % 3] + rng.next() * 0.1;
            for k in 0..3 {
                attrs[ATTR_R + k] = if constant { color[k] } else { lanes_value(rng) };
            }
            attrs[ATTR_SHADE] = if constant { shade } else { lanes_value(rng) };
            // Corners on pixel centres or a hair off them, or anywhere.
            let jitter = |rng: &mut Lcg, v: f64| {
                if rng.next() < 0.3 {
                    v.round() + [0.0, 1e-6, -1e-6, 1e-5, 0.5][(rng.next() * 5.0) as usize % 5]
                } else {
                    v
                }
            };
            let x = cx + (rng.next() - 0.5) * sx;
            let x = jitter(rng, x);
            let y = cy + (rng.next() - 0.5) * sy;
            let y = jitter(rng, y);
            points.push(RasterVertex { x, y, attrs });
        }
        triangles.push([b, b + 1, b + 2]);
        cell_tris.push(if rng.next() < 0.5 {
            color
        } else {
            [lanes_value(rng), lanes_value(rng), lanes_value(rng)]
        });
        face.push(if rng.next() < 0.5 {
            shade
        } else {
            lanes_value(rng)
        });
    }
    Scene {
        device: DeviceScene {
            width: w,
            height: h,
            points,
            triangles,
            face_shade: faces.then_some(face),
            segments: Vec::new(),
            dots: Vec::new(),
            flat_color,
            cell_colors: cells.then(|| CellColors {
                triangles: cell_tris,
                segments: Vec::new(),
                dots: Vec::new(),
            }),
            shader,
            opacity: None,
        },
        ..Scene::default()
    }
}

/// The unlit and interpolated shaders (4 lanes wide in the AVX2 pass 2) against the plain
/// path on random scenes built for them, AVX2 and portable, at several thread counts and band
/// heights, with and without the depth test.
#[test]
fn unlit_and_interpolated_scenes_match_plain() {
    let mut rng = Lcg(0x1a2b3c4d5e6f);
    let mut covered = 0usize;
    for case in 0..240 {
        let shader = if case % 2 == 0 {
            PixelShader::Interpolated
        } else {
            PixelShader::Unlit
        };
        let scene = lanes_scene(&mut rng, shader);
        let opts = RenderOptions {
            depth_test: case % 5 != 0,
            background: [9, 9, 9],
            ..RenderOptions::default()
        };
        let plain = render_plain(&scene, &opts);
        covered += plain.rgb.chunks(3).filter(|p| p != &[9, 9, 9]).count();
        check_scene(&scene, &opts, &CONFIGS);
        check_scene_with(Simd::Portable, &scene, &opts, &[(1, 0), (2, 3)]);
    }
    // The scenes must actually draw (a few thousand pixels over all cases).
    assert!(covered > 5000, "only {covered} covered pixels");
}

/// `shaded_pixels_avx2` and `color_pixels_avx2` against `shaded_byte` and `color_byte` lane
/// by lane (specials, colours beyond [0, 1], products within 1e-12 of a byte boundary), and a
/// few values worked by hand.
#[test]
// `v[slot][lane]` is filled lane by lane, as the lanes are laid out.
#[allow(clippy::needless_range_loop)]
fn unlit_and_interpolated_lanes_match_the_scalar_rule() {
    use meshshot_core::shade::{color_byte, color_pixels_avx2, shaded_byte, shaded_pixels_avx2};
    if !std::arch::is_x86_feature_detected!("avx2") {
        println!("skipped: this CPU has no AVX2 (the lanes are not used here)");
        return;
    }
    // By hand: 255 * 0.5 = 127.5, ceil(127.49999) = 128; 255 * 1 - 1e-5 rounds up to 255;
    // NaN * 0.5 is NaN, min(NaN, 1) = 1: 255 shaded, 0 unlit; inf * 0 is NaN: 255.
    let v = [
        [1.0, f64::NAN, 2.0, f64::INFINITY],
        [0.5, 0.5, -1.0, 1.0 / 255.0],
        [0.0, -0.0, 1.0, 128.0 / 255.0],
        [0.5, 0.5, 0.25, 0.0],
    ];
    // SAFETY: AVX2 checked above.
    let shaded = unsafe { shaded_pixels_avx2(&v) };
    assert_eq!(
        shaded,
        [[128, 64, 0], [255, 64, 0], [128, 0, 64], [255, 0, 0]]
    );
    let unlit = unsafe { color_pixels_avx2(&[v[0], v[1], v[2]]) };
    assert_eq!(
        unlit,
        [[255, 128, 0], [0, 128, 0], [255, 0, 255], [255, 1, 128]]
    );

    let mut rng = Lcg(0x77aa55);
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        1e300,
        -1e300,
        5e-324,
        1.0,
    ];
    for case in 0..100_000 {
        let mut v = [[0.0f64; 4]; 4];
        for lane in 0..4 {
            for k in 0..3 {
                v[k][lane] = if rng.next() < 0.1 {
                    specials[(rng.next() * 9.0) as usize % 9]
                } else {
                    lanes_value(&mut rng)
                };
            }
            let c0 = v[0][lane];
            v[3][lane] = match (rng.next() * 4.0) as usize {
                0 if c0 != 0.0 && c0.is_finite() => boundary_shade(&mut rng, c0),
                1 => specials[(rng.next() * 9.0) as usize % 9],
                _ => lanes_value(&mut rng),
            };
        }
        // SAFETY: AVX2 checked above.
        let (got_shaded, got_unlit) = unsafe {
            (
                shaded_pixels_avx2(&v),
                color_pixels_avx2(&[v[0], v[1], v[2]]),
            )
        };
        for lane in 0..4 {
            let c = [v[0][lane], v[1][lane], v[2][lane]];
            let s = v[3][lane];
            assert_eq!(
                got_shaded[lane],
                c.map(|ck| shaded_byte(ck, s)),
                "case {case} lane {lane}: c {c:?} shade {s:e}"
            );
            assert_eq!(
                got_unlit[lane],
                c.map(color_byte),
                "case {case} lane {lane}: c {c:?}"
            );
        }
    }
}
