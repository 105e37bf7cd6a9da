//! Chunked rendering ([`meshshot_core::chunked`]) gives, byte for byte and depth bit for depth
//! bit, the picture of one scene of the whole mesh drawn on the plain path (the definition),
//! with the same scene counts and errors; and `plan` cuts a mesh into parts that tile its
//! triangles and points within the limits, or declines.

mod common;
use common::array;

use meshshot_core::camera::Camera;
use meshshot_core::chunked::{plan, render_parts, ChunkLimits, Part};
use meshshot_core::color_map::ColorMap;
use meshshot_core::mesh::{ArrayKind, Mesh};
use meshshot_core::raster::RenderOptions;
use meshshot_core::render::{render_plain, Simd};
use meshshot_core::scene::{
    build_scene, Association, ColorSource, Component, LightDirection, Projection, SceneOptions,
    ShadingMode, ViewDirection,
};
use meshshot_core::shade::{LightingParameters, Sidedness};

/// A sphere with a scalar `s` partly outside [1, 6) (so a general map clamps some), a
/// 3-component `vec` and an `rgb` colour array.
fn sphere(stacks: usize) -> Mesh {
    let mut m = meshshot_core::generate::sphere(stacks);
    let p = m.positions.clone();
    let s = p.iter().map(|q| 3.5 + 3.0 * q[2]).collect();
    let v = p.iter().flat_map(|q| [q[0], -q[1], q[2] * 3.0]).collect();
    let c = p
        .iter()
        .flat_map(|q| q.map(|x| (x.clamp(-1.0, 1.0) + 1.0) / 2.0))
        .collect();
    m.point_arrays.retain(|a| a.kind != ArrayKind::Scalars);
    m.point_arrays.push(array("s", ArrayKind::Scalars, 1, s));
    m.point_arrays.push(array("vec", ArrayKind::Vectors, 3, v));
    m.point_arrays
        .push(array("rgb", ArrayKind::ColorScalars, 3, c));
    m
}

/// A camera orbiting at `r`: inside the unit sphere (r < 1) some triangles are behind the eye.
fn camera(frame: usize, r: f64) -> Camera {
    let a = frame as f64 * 0.9;
    Camera {
        near: 0.05,
        far: 100.0,
        angle: std::f64::consts::FRAC_PI_3,
        position: [r * a.cos(), 0.4 * a.sin(), r * a.sin()],
        focus: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
    }
}

fn opts(projection: Projection, colors: ColorSource, shading: ShadingMode) -> SceneOptions {
    SceneOptions {
        width: 97,
        height: 61,
        projection,
        colors,
        shading,
        lighting: LightingParameters {
            ks: 2.8,
            alpha: 50.5,
            diffuse: Sidedness::TwoSided,
            ..LightingParameters::default()
        },
        light: LightDirection::FromCamera,
        view: ViewDirection::TowardEye,
        ..SceneOptions::course_1d()
    }
}

fn scalar(course: bool) -> ColorSource {
    ColorSource::Scalar {
        name: Some("s".into()),
        map: ColorMap::course(),
        course,
    }
}

/// Chunked (with `limits`) against one scene on the plain path: the same bytes, depths and
/// counts. Returns the number of parts used.
fn check(
    mesh: &Mesh,
    o: &SceneOptions,
    render: &RenderOptions,
    limits: ChunkLimits,
    what: &str,
) -> usize {
    let whole = build_scene(mesh, o);
    let Some(parts) = plan(mesh, o, limits) else {
        panic!("{what}: plan declined");
    };
    check_parts(mesh, &parts, limits);
    for threads in [1, 2] {
        let r = common::renderer(threads, 8, Simd::Auto);
        let got = render_parts(mesh, o, render, &r, &parts, None);
        match (&whole, got) {
            (Ok(scene), Ok(got)) => {
                let want = render_plain(scene, render);
                if let Some(d) = common::first_difference(&got.framebuffer, &want) {
                    panic!("{what} ({threads} threads, {} parts): {d}", parts.len());
                }
                assert_eq!(got.scene_stats, scene.stats, "{what}: scene counts");
                assert_eq!(got.parts, parts.len());
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}: error"),
            (a, b) => panic!(
                "{what}: whole {:?}, chunked {:?}",
                a.as_ref().err(),
                b.err()
            ),
        }
    }
    parts.len()
}

/// The parts tile the triangles in order, each within the limits, and count their distinct
/// corners.
fn check_parts(mesh: &Mesh, parts: &[Part], limits: ChunkLimits) {
    assert!(parts.len() >= 2);
    assert_eq!(parts[0].triangles.start, 0);
    assert_eq!(parts.last().unwrap().triangles.end, mesh.triangles.len());
    for w in parts.windows(2) {
        assert_eq!(w[0].triangles.end, w[1].triangles.start, "triangles tiled");
    }
    for p in parts {
        assert!(!p.triangles.is_empty());
        assert!(p.triangles.len() <= limits.triangles);
        let mut corners: Vec<u32> = mesh.triangles[p.triangles.clone()]
            .iter()
            .flatten()
            .copied()
            .collect();
        corners.sort_unstable();
        corners.dedup();
        assert_eq!(p.points, corners.len(), "{p:?}");
        assert!(p.points <= limits.points);
    }
}

fn small() -> ChunkLimits {
    ChunkLimits {
        above: 0,
        triangles: 150,
        points: 200,
    }
}

#[test]
fn chunks_of_a_sphere_are_its_one_scene_in_every_mode() {
    let mesh = sphere(24);
    let render = RenderOptions::default();
    let field = ColorSource::Field {
        name: "vec".into(),
        association: Association::Point,
        component: Component::Magnitude,
        map: ColorMap::course(),
    };
    let sources = [
        scalar(false),
        field,
        ColorSource::PointColors { name: "rgb".into() },
        ColorSource::Constant([0.2, 0.6, 0.9]),
    ];
    let mut cases = 0;
    for (f, r) in [(0, 3.0), (1, 2.2), (2, 0.5), (3, 0.3)] {
        for (k, colors) in sources.iter().enumerate() {
            for shading in [
                ShadingMode::Phong,
                ShadingMode::Gouraud,
                ShadingMode::Flat,
                ShadingMode::None,
            ] {
                let mut o = opts(Projection::Camera(camera(f, r)), colors.clone(), shading);
                o.flat_color = k == 1 && f == 1;
                let parts = check(
                    &mesh,
                    &o,
                    &render,
                    small(),
                    &format!("frame {f} r {r} source {k} {shading:?}"),
                );
                assert!(parts > 10, "{parts} parts");
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 64);
}

#[test]
fn ties_and_fragments_at_the_far_value_merge_as_one_scene_orders_them() {
    // Pixel-space triangles, each on its own three points: every one drawn twice (a later
    // copy wins the tie), many at z = -1 exactly (the cleared depth; a fragment there still
    // wins over the background), some with a NaN corner (dropped), in chunks of 5.
    let mut m = Mesh::default();
    let mut s = Vec::new();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for copy in 0..2 {
        for t in 0..60 {
            let z = if t % 3 == 0 {
                -1.0
            } else {
                (t % 5) as f64 * 0.25 - 1.0
            };
            let (cx, cy) = (5.0 + rnd() * 50.0, 5.0 + rnd() * 30.0);
            let _ = copy;
            for c in 0..3 {
                let a = c as f64 * 2.1 + t as f64;
                let mut p = [cx + 9.0 * a.cos(), cy + 9.0 * a.sin(), z];
                if t == 17 && c == 1 {
                    p[0] = f64::NAN;
                }
                m.positions.push(p);
                s.push(1.0 + 4.9 * rnd());
            }
            let b = m.positions.len() as u32 - 3;
            m.triangles.push([b, b + 1, b + 2]);
        }
    }
    m.point_arrays.push(array("s", ArrayKind::Scalars, 1, s));
    let limits = ChunkLimits {
        above: 0,
        triangles: 5,
        points: 1000,
    };
    for depth_test in [true, false] {
        let render = RenderOptions {
            depth_test,
            background: [10, 20, 30],
            ..RenderOptions::default()
        };
        let mut o = opts(Projection::Identity, scalar(true), ShadingMode::None);
        o.width = 64;
        o.height = 44;
        let parts = check(&m, &o, &render, limits, &format!("depth test {depth_test}"));
        assert_eq!(parts, 24);
    }
}

#[test]
fn normals_computed_for_the_whole_mesh_and_counts_over_it() {
    // No normals in the file: the chunks get the whole mesh's vertex normals (normals computed
    // per chunk would differ at the chunks' borders). The general map clamps the scalars above
    // 6 and below 1, counted once per point although chunks share their border points.
    let mut mesh = sphere(20);
    mesh.point_arrays.retain(|a| a.kind != ArrayKind::Normals);
    let o = opts(
        Projection::Camera(camera(1, 2.5)),
        scalar(false),
        ShadingMode::Phong,
    );
    let whole = build_scene(&mesh, &o).unwrap();
    assert!(whole.stats.computed_normals);
    assert!(whole.stats.clamped_scalars > 0);
    check(
        &mesh,
        &o,
        &RenderOptions::default(),
        small(),
        "computed normals",
    );
}

/// The scalar `s` moved into the course map's range [1, 6), for a test to put one outside.
fn course_scalars(mesh: &mut Mesh) -> &mut Vec<f64> {
    let s = mesh
        .point_arrays
        .iter_mut()
        .find(|a| a.name == "s")
        .unwrap();
    let values = s.values.make_f64_mut();
    for v in values.iter_mut() {
        *v = v.clamp(1.0, 5.9);
    }
    values
}

#[test]
fn a_course_scalar_out_of_range_names_its_point_in_the_mesh() {
    let mut mesh = sphere(20);
    let n = mesh.positions.len();
    // Course mode: every scalar in [1, 6) except one in a late chunk.
    course_scalars(&mut mesh)[n - 30] = 7.5;
    let o = opts(
        Projection::Camera(camera(0, 3.0)),
        scalar(true),
        ShadingMode::Gouraud,
    );
    let err = build_scene(&mesh, &o).unwrap_err().to_string();
    assert!(err.contains(&format!("point {}", n - 30)), "{err}");
    check(
        &mesh,
        &o,
        &RenderOptions::default(),
        small(),
        "course error",
    );
}

#[test]
fn plan_declines_what_chunks_cannot_draw() {
    let mesh = sphere(20);
    let o = opts(
        Projection::Camera(camera(0, 3.0)),
        scalar(false),
        ShadingMode::Phong,
    );
    assert!(plan(&mesh, &o, small()).is_some());
    // One scene fits: the mesh is not over the limit, or one chunk holds it.
    assert!(plan(&mesh, &o, ChunkLimits::default()).is_none());
    let n = mesh.triangles.len();
    assert!(plan(&mesh, &o, ChunkLimits::of(n)).is_none());
    assert!(plan(&mesh, &o, ChunkLimits::of(n - 1)).is_some());
    let one = ChunkLimits {
        above: 0,
        triangles: n,
        points: mesh.positions.len(),
    };
    assert!(plan(&mesh, &o, one).is_none());
    // Segments or drawn points.
    let mut lines = mesh.clone();
    lines.lines.push([0, 1]);
    lines.line_cells.push(0);
    assert!(plan(&lines, &o, small()).is_none());
    let mut dots = mesh.clone();
    dots.vertices.push(3);
    dots.vertex_cells.push(0);
    assert!(plan(&dots, &o, small()).is_none());
    // Colours from cell data.
    let cells = ColorSource::CellColors { name: "c".into() };
    assert!(plan(
        &mesh,
        &SceneOptions {
            colors: cells,
            ..o.clone()
        },
        small()
    )
    .is_none());
    // Traces.
    let traced = SceneOptions {
        keep_vertex_shading: true,
        ..o.clone()
    };
    assert!(plan(&mesh, &traced, small()).is_none());
    // A point array shorter than the points.
    let mut short = mesh.clone();
    let len = short.point_arrays[0].values.len();
    short.point_arrays[0].values.truncate(len - 3);
    assert!(plan(&short, &o, small()).is_none());
    // An index out of range: one scene reports it.
    let mut bad = mesh.clone();
    bad.triangles[5][1] = mesh.positions.len() as u32;
    assert!(plan(&bad, &o, small()).is_none());
}

#[test]
fn scattered_indices_and_unused_points_chunk_the_same() {
    // Triangles whose corners lie far apart in the point list, and points no triangle uses
    // (their scalars are checked all the same: one out of the course map's range is an error).
    let mut mesh = sphere(24);
    let n = mesh.positions.len() as u32;
    for (i, t) in mesh.triangles.iter_mut().enumerate() {
        if i % 2 == 0 {
            t.reverse();
            t[0] = (t[0] * 7 + 11) % n;
        }
    }
    mesh.positions.push([0.1, 0.2, 0.3]);
    for a in &mut mesh.point_arrays {
        let v = a.values.make_f64_mut();
        let last = v[v.len() - a.components..].to_vec();
        v.extend(last);
    }
    let o = opts(
        Projection::Camera(camera(2, 2.5)),
        scalar(false),
        ShadingMode::Phong,
    );
    check(&mesh, &o, &RenderOptions::default(), small(), "scattered");
    *course_scalars(&mut mesh).last_mut().unwrap() = 0.5;
    let o = SceneOptions {
        colors: scalar(true),
        ..o
    };
    let err = build_scene(&mesh, &o).unwrap_err().to_string();
    assert!(err.contains(&format!("point {n}:")), "{err}");
    check(
        &mesh,
        &o,
        &RenderOptions::default(),
        small(),
        "unused point out of range",
    );
}
