//! A [`Scene`] reused by `build_scene_into` across frames, meshes and colour options (its colour
//! cache, its buffers) gives, bit for bit, the scene a fresh `build_scene` gives; and
//! `shade_lights_term` is `shade_lights(..).term(..)` to the bit.

mod common;
use common::array;

use meshshot_core::camera::Camera;
use meshshot_core::color_map::ColorMap;
use meshshot_core::mesh::{ArrayKind, Mesh};
use meshshot_core::raster::ATTR_R;
use meshshot_core::scene::{
    build_scene, build_scene_into, Association, ColorSource, Component, LightDirection, Projection,
    Scene, SceneOptions, ShadingMode, ViewDirection,
};
use meshshot_core::shade::{
    shade_lights, shade_lights_term, three_point_lights, LightingParameters, Lights, ShadeTerm,
    Sidedness,
};

/// Every f64 of the two scenes by its bits, every index and count exactly; `Err` names the first
/// difference.
fn compare(got: &Scene, want: &Scene) -> Result<(), String> {
    let bits = |a: &[f64], b: &[f64], what: &str| {
        if a.len() != b.len() {
            return Err(format!("{what}: {} values vs {}", a.len(), b.len()));
        }
        match a
            .iter()
            .zip(b)
            .position(|(x, y)| x.to_bits() != y.to_bits())
        {
            Some(i) => Err(format!("{what}[{i}]: {} vs {}", a[i], b[i])),
            None => Ok(()),
        }
    };
    let flat3 = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
    let (g, w) = (&got.device, &want.device);
    if (g.width, g.height, g.flat_color) != (w.width, w.height, w.flat_color) {
        return Err("size or flat colour".into());
    }
    let pts = |s: &Scene| {
        s.points
            .iter()
            .flat_map(|p| [p.x, p.y].into_iter().chain(p.attrs))
            .collect::<Vec<f64>>()
    };
    bits(&pts(got), &pts(want), "points (x, y, attrs)")?;
    if g.triangles != w.triangles || g.segments != w.segments || g.dots != w.dots {
        return Err("primitives".into());
    }
    match (&g.face_shade, &w.face_shade) {
        (None, None) => {}
        (Some(a), Some(b)) => bits(a, b, "face_shade")?,
        _ => return Err("face_shade presence".into()),
    }
    match (&g.cell_colors, &w.cell_colors) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            bits(&flat3(&a.triangles), &flat3(&b.triangles), "cell triangles")?;
            bits(&flat3(&a.segments), &flat3(&b.segments), "cell segments")?;
            bits(&flat3(&a.dots), &flat3(&b.dots), "cell dots")?;
        }
        _ => return Err("cell_colors presence".into()),
    }
    if format!("{:?}", g.shader) != format!("{:?}", w.shader) || g.opacity != w.opacity {
        return Err("shader or opacity".into());
    }
    if got.source_ids != want.source_ids || got.stats != want.stats {
        return Err(format!("ids or stats: {:?} vs {:?}", got.stats, want.stats));
    }
    if format!("{:?}", got.vertex_shading) != format!("{:?}", want.vertex_shading) {
        return Err("vertex shading".into());
    }
    Ok(())
}

/// A sphere with a scalar `s` in the course map's range [1, 6), a 3-component `vec` and an
/// `rgb` colour array (values in [0, 1]), all from the positions.
fn sphere(stacks: usize) -> Mesh {
    let mut m = meshshot_core::generate::sphere(stacks);
    let p = m.positions.clone();
    let s = p
        .iter()
        .map(|q| 3.5 + 2.4 * q[2].clamp(-1.0, 1.0))
        .collect();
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

fn camera(frame: usize) -> Camera {
    let a = frame as f64 * 0.7;
    Camera {
        near: 1.0,
        far: 100.0,
        angle: std::f64::consts::FRAC_PI_4,
        position: [4.0 * a.cos(), 1.5 * a.sin(), 4.0 * a.sin()],
        focus: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
    }
}

fn course_scalar() -> ColorSource {
    ColorSource::Scalar {
        name: Some("s".into()),
        map: ColorMap::course(),
        course: true,
    }
}

/// The 2021 1F setup (Gouraud, headlight, view toward the eye) at `frame`.
fn movie_opts(frame: usize, colors: ColorSource) -> SceneOptions {
    SceneOptions {
        width: 120,
        height: 90,
        projection: Projection::Camera(camera(frame)),
        colors,
        shading: ShadingMode::Gouraud,
        lighting: LightingParameters {
            ks: 2.8,
            alpha: 50.5,
            diffuse: Sidedness::OneSided,
            normalize_reflection: true,
            ..LightingParameters::default()
        },
        light: LightDirection::FromCamera,
        view: ViewDirection::TowardEye,
        ..SceneOptions::course_1d()
    }
}

/// Builds `opts` into the reused `scene` and checks it against a fresh build.
fn check(scene: &mut Scene, mesh: &Mesh, opts: &SceneOptions, what: &str) {
    let fresh = build_scene(mesh, opts);
    let reused = build_scene_into(scene, mesh, opts);
    match (reused, fresh) {
        (Ok(()), Ok(want)) => {
            if let Err(e) = compare(scene, &want) {
                panic!("{what}: {e}");
            }
        }
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
        (a, b) => panic!("{what}: reused {a:?}, fresh {:?}", b.err()),
    }
}

fn colors_of(s: &Scene) -> Vec<u64> {
    s.points
        .iter()
        .flat_map(|p| p.attrs[ATTR_R..ATTR_R + 3].iter().map(|c| c.to_bits()))
        .collect()
}

#[test]
fn a_scene_reused_over_movie_frames_is_a_fresh_scene() {
    // 20k points: the parallel passes; 700: the sequential ones.
    for stacks in [20, 100] {
        let mesh = sphere(stacks);
        let mut scene = Scene::default();
        for frame in 0..6 {
            let opts = movie_opts(frame, course_scalar());
            check(
                &mut scene,
                &mesh,
                &opts,
                &format!("{stacks} stacks frame {frame}"),
            );
        }
    }
}

#[test]
fn values_changed_in_place_between_frames_are_seen() {
    let mut mesh = sphere(20);
    let mut scene = Scene::default();
    for frame in 0..4 {
        check(
            &mut scene,
            &mesh,
            &movie_opts(frame, course_scalar()),
            "before",
        );
    }
    let before = colors_of(&build_scene(&mesh, &movie_opts(4, course_scalar())).unwrap());
    // The same allocation, one value changed: a cache keyed on where the array is would miss it.
    let s = mesh
        .point_arrays
        .iter_mut()
        .find(|a| a.name == "s")
        .unwrap();
    s.values.make_f64_mut()[7] = 1.25;
    let after = build_scene(&mesh, &movie_opts(4, course_scalar())).unwrap();
    assert_ne!(
        before,
        colors_of(&after),
        "the change must show in the colours"
    );
    check(&mut scene, &mesh, &movie_opts(4, course_scalar()), "after");
    check(
        &mut scene,
        &mesh,
        &movie_opts(5, course_scalar()),
        "after, again",
    );
}

#[test]
fn a_scene_reused_across_meshes_is_a_fresh_scene() {
    // Two meshes of the same size whose scalars differ; and a smaller one.
    let a = sphere(20);
    let mut b = a.clone();
    for v in b
        .point_arrays
        .iter_mut()
        .find(|x| x.name == "s")
        .unwrap()
        .values
        .make_f64_mut()
    {
        *v = 7.0 - *v;
    }
    let c = sphere(9);
    let opts = movie_opts(1, course_scalar());
    assert_ne!(
        colors_of(&build_scene(&a, &opts).unwrap()),
        colors_of(&build_scene(&b, &opts).unwrap())
    );
    let mut scene = Scene::default();
    for (k, m) in [&a, &a, &a, &b, &b, &a, &c, &c, &c, &a, &b, &a]
        .into_iter()
        .enumerate()
    {
        check(
            &mut scene,
            m,
            &movie_opts(k, course_scalar()),
            &format!("step {k}"),
        );
    }
}

#[test]
fn a_scene_reused_across_colour_options_is_a_fresh_scene() {
    let mesh = sphere(20);
    let mut nudged = ColorMap::course();
    nudged.breakpoints[3] = f64::from_bits(nudged.breakpoints[3].to_bits() + 1);
    nudged.colors[3][1] += 1.0;
    let sources = [
        course_scalar(),
        ColorSource::Scalar {
            name: Some("s".into()),
            map: nudged,
            course: true,
        },
        ColorSource::Scalar {
            name: Some("s".into()),
            map: ColorMap::viridis(),
            course: false,
        },
        // Not course mode: most values outside [0, 1], clamped and counted.
        ColorSource::Scalar {
            name: None,
            map: ColorMap::viridis(),
            course: false,
        },
        ColorSource::Field {
            name: "vec".into(),
            association: Association::Point,
            component: Component::Magnitude,
            map: ColorMap::viridis(),
        },
        ColorSource::Field {
            name: "vec".into(),
            association: Association::Point,
            component: Component::Index(1),
            map: ColorMap::viridis(),
        },
        ColorSource::PointColors { name: "rgb".into() },
        ColorSource::Constant([0.2, 0.4, 0.6]),
    ];
    let mut scene = Scene::default();
    // Each source for three frames (the cache is made on the second), then all interleaved.
    for (k, src) in sources.iter().enumerate() {
        for f in 0..3 {
            check(
                &mut scene,
                &mesh,
                &movie_opts(f, src.clone()),
                &format!("source {k} frame {f}"),
            );
        }
    }
    for round in 0..2 {
        for (k, src) in sources.iter().enumerate() {
            check(
                &mut scene,
                &mesh,
                &movie_opts(k, src.clone()),
                &format!("round {round} source {k}"),
            );
        }
    }
    let clamped = build_scene(&mesh, &movie_opts(0, sources[3].clone())).unwrap();
    assert!(
        clamped.stats.clamped_scalars > 0,
        "the clamped case must clamp"
    );
}

#[test]
fn a_scene_reused_across_shading_and_a_failed_build_is_a_fresh_scene() {
    let mut mesh = sphere(100);
    let mut scene = Scene::default();
    let shaded = |f: usize, shading, term| SceneOptions {
        shading,
        term,
        keep_vertex_shading: f % 2 == 1,
        ..movie_opts(f, course_scalar())
    };
    for (f, shading) in [
        ShadingMode::Gouraud,
        ShadingMode::Gouraud,
        ShadingMode::Flat,
        ShadingMode::Phong,
        ShadingMode::None,
        ShadingMode::Gouraud,
    ]
    .into_iter()
    .enumerate()
    {
        for term in [
            ShadeTerm::Total,
            ShadeTerm::Specular,
            ShadeTerm::Ambient,
            ShadeTerm::Diffuse,
        ] {
            check(
                &mut scene,
                &mesh,
                &shaded(f, shading, term),
                &format!("{shading:?} {term:?}"),
            );
        }
    }
    // Course mode with a scalar outside the map: an error, then good frames again.
    let good = mesh
        .point_arrays
        .iter()
        .position(|a| a.name == "s")
        .unwrap();
    let saved = mesh.point_arrays[good].values.get(3);
    mesh.point_arrays[good].values.make_f64_mut()[3] = 9.0;
    check(
        &mut scene,
        &mesh,
        &movie_opts(2, course_scalar()),
        "out of range",
    );
    assert!(build_scene_into(&mut scene, &mesh, &movie_opts(2, course_scalar())).is_err());
    mesh.point_arrays[good].values.make_f64_mut()[3] = saved;
    for f in 0..3 {
        check(
            &mut scene,
            &mesh,
            &movie_opts(f, course_scalar()),
            "after the error",
        );
    }
}

/// xorshift in [-1, 1).
fn rnd(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn shade_lights_term_is_the_term_of_shade_lights() {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let kit = three_point_lights([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let params = [
        LightingParameters::default(),
        LightingParameters {
            ks: 2.8,
            alpha: 50.5,
            diffuse: Sidedness::OneSided,
            normalize_reflection: true,
            ..LightingParameters::default()
        },
        LightingParameters {
            ks: -0.5,
            alpha: 0.0,
            ..LightingParameters::default()
        },
    ];
    let terms = [
        ShadeTerm::Total,
        ShadeTerm::Ambient,
        ShadeTerm::Diffuse,
        ShadeTerm::Specular,
    ];
    let mut positive = 0;
    for i in 0..60_000 {
        let mut v3 = || [rnd(&mut seed), rnd(&mut seed), rnd(&mut seed)];
        let (n, v, l) = (v3(), v3(), v3());
        let lights = if i % 3 == 0 { kit } else { Lights::one(l) };
        let p = &params[i % params.len()];
        let term = terms[(i / 3) % 4];
        let want = shade_lights(p, n, &lights, v);
        positive += usize::from(want.specular > 0.0);
        let got = shade_lights_term(p, n, &lights, v, term);
        assert_eq!(got.to_bits(), want.term(term).to_bits(), "case {i}");
    }
    assert!(positive > 1000, "the specular branch must be exercised");
}
