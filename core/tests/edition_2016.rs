//! The 2016 edition (per-pixel Phong) on world-space meshes we make ourselves (its input file is
//! not available): every pixel of 1E and 1F (each term) equals what the naive renderer of
//! `independent/` (SPEC §5 and §7 written again, with a direct `powf`) gives; the specular
//! highlight sits where the mirror direction says; the component images add up to the full
//! image wherever nothing clamps.

mod independent;

use meshshot_core::camera::{get_camera, to_device};
use meshshot_core::course::{project_1e, project_1f, with_term, Edition};
use meshshot_core::math::{add, normalize, scale};
use meshshot_core::render::{render, render_shade_map, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, SceneOptions};
use meshshot_core::shade::ShadeTerm;

fn sphere() -> meshshot_core::Mesh {
    meshshot_core::generate::sphere(200)
}

/// The pixel (col, row from the bottom) where the specular term is largest.
fn specular_peak(mesh: &meshshot_core::Mesh, opts: &SceneOptions) -> (usize, usize) {
    let scene = build_scene(mesh, &with_term(opts, ShadeTerm::Specular)).unwrap();
    let spec = render_shade_map(&scene, &RenderOptions::default());
    let (idx, _) = spec
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    (idx % scene.width, idx / scene.width)
}

/// The highlight of a unit sphere's normal N is where R = 2(L.N)N - L equals V, i.e.
/// N = ±norm(L + V) (R does not change when N flips sign); the visible one faces the viewer.
fn mirror_normal(l: [f64; 3], v: [f64; 3], towards_viewer: [f64; 3]) -> [f64; 3] {
    let n = normalize(add(l, v));
    if meshshot_core::math::dot(n, towards_viewer) >= 0.0 {
        n
    } else {
        scale(n, -1.0)
    }
}

#[test]
fn edition_2016_1e_highlight_sits_at_the_mirror_direction() {
    let mesh = sphere();
    let opts = project_1e(&mesh, Edition::E2016, 0, 1000);
    // L = (-0.6, 0, -0.8), V = (0, 0, -1); larger z is nearer, so the viewer is at +z.
    let n = mirror_normal([-0.6, 0.0, -0.8], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0]);
    let p = scale(n, meshshot_core::generate::sphere::RADIUS);
    let expected = ((p[0] + 10.0) * 50.0, (p[1] + 10.0) * 50.0);
    // By hand: n = (0.316, 0, 0.949), p = (2.53, 0, 7.59) -> (626.5, 500).
    assert!((expected.0 - 626.49).abs() < 0.1 && (expected.1 - 500.0).abs() < 1e-9);
    let (c, r) = specular_peak(&mesh, &opts);
    assert!(
        (c as f64 - expected.0).abs() <= 3.0 && (r as f64 - expected.1).abs() <= 3.0,
        "peak at ({c}, {r}), mirror direction says {expected:?}"
    );
    let fb = render(
        &build_scene(&mesh, &opts).unwrap(),
        &RenderOptions::default(),
        RenderPath::Fast { threads: 2 },
    );
    assert!(fb.non_black() > 100_000);
}

#[test]
fn edition_2016_1f_highlight_sits_at_the_mirror_direction() {
    let mesh = sphere();
    for frame in [0, 250, 500] {
        let opts = project_1f(&mesh, Edition::E2016, frame, 1000);
        let cam = get_camera(frame, 1000);
        let to_eye = normalize(cam.position);
        let v = scale(to_eye, -1.0);
        let n = mirror_normal([-0.6, 0.0, -0.8], v, to_eye);
        let p = scale(n, meshshot_core::generate::sphere::RADIUS);
        let d = to_device(&cam.total_transform(1000, 1000), p).unwrap();
        let (c, r) = specular_peak(&mesh, &opts);
        assert!(
            (c as f64 - d[0]).abs() <= 4.0 && (r as f64 - d[1]).abs() <= 4.0,
            "frame {frame}: peak at ({c}, {r}), mirror direction says ({:.1}, {:.1})",
            d[0],
            d[1]
        );
    }
}

#[test]
fn components_add_up_to_the_full_image_where_nothing_clamps() {
    let mesh = sphere();
    for opts in [
        project_1e(&mesh, Edition::E2016, 0, 1000),
        project_1f(&mesh, Edition::E2021, 0, 1000),
    ] {
        let shade_of = |term| {
            let scene = build_scene(&mesh, &with_term(&opts, term)).unwrap();
            render_shade_map(&scene, &RenderOptions::default())
        };
        let total = shade_of(ShadeTerm::Total);
        let parts = [ShadeTerm::Ambient, ShadeTerm::Diffuse, ShadeTerm::Specular].map(shade_of);
        let image = |term| {
            let scene = build_scene(&mesh, &with_term(&opts, term)).unwrap();
            render(&scene, &RenderOptions::default(), RenderPath::Plain)
        };
        let full = image(ShadeTerm::Total);
        let comp = [ShadeTerm::Ambient, ShadeTerm::Diffuse, ShadeTerm::Specular].map(image);
        let mut compared = 0;
        for i in 0..total.len() {
            if total[i].is_nan() {
                continue;
            }
            let sum = parts[0][i] as f64 + parts[1][i] as f64 + parts[2][i] as f64;
            assert!(
                (sum - total[i] as f64).abs() < 1e-5,
                "pixel {i}: {sum} vs {}",
                total[i]
            );
            for k in 0..3 {
                let f = full.rgb[3 * i + k] as i32;
                let s: i32 = comp.iter().map(|c| c.rgb[3 * i + k] as i32).sum();
                if f < 255 && comp.iter().all(|c| c.rgb[3 * i + k] < 255) {
                    // Each image rounds up once: the sum of three may exceed by up to 2.
                    assert!(
                        (0..=2).contains(&(s - f)),
                        "pixel {i} channel {k}: full {f}, parts sum {s}"
                    );
                    compared += 1;
                }
            }
        }
        assert!(compared > 100_000, "only {compared} channels compared");
    }
}

/// The sphere as the naive renderer's input.
fn sphere_input(mesh: &meshshot_core::Mesh) -> independent::Input {
    let normals = mesh.point_normals().unwrap();
    independent::Input {
        positions: mesh.positions.to_f64_vec(),
        triangles: mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| i as usize))
            .collect(),
        scalars: Some(mesh.point_array("hardyglobal").unwrap().values.to_vec()),
        normals: Some(
            (0..normals.tuples())
                .map(|i| {
                    [
                        normals.tuple(i).get(0),
                        normals.tuple(i).get(1),
                        normals.tuple(i).get(2),
                    ]
                })
                .collect(),
        ),
        ..independent::Input::default()
    }
}

#[test]
fn edition_2016_sphere_equals_the_naive_renderer_pixel_for_pixel() {
    let mesh = sphere();
    let inp = sphere_input(&mesh);
    let terms = [
        (ShadeTerm::Total, independent::Term::Total),
        (ShadeTerm::Ambient, independent::Term::Ambient),
        (ShadeTerm::Diffuse, independent::Term::Diffuse),
        (ShadeTerm::Specular, independent::Term::Specular),
    ];
    let cases = [
        (
            project_1e(&mesh, Edition::E2016, 0, 1000),
            independent::Rules::project_1e(2016, 0),
        ),
        (
            project_1f(&mesh, Edition::E2016, 0, 1000),
            independent::Rules::project_1f(2016, 0),
        ),
        (
            project_1f(&mesh, Edition::E2016, 250, 1000),
            independent::Rules::project_1f(2016, 250),
        ),
    ];
    for (k, (opts, rules)) in cases.iter().enumerate() {
        for (term, iterm) in terms {
            let want = independent::render(&inp, &rules.with_term(iterm));
            let scene = build_scene(&mesh, &with_term(opts, term)).unwrap();
            for path in [RenderPath::Plain, RenderPath::Fast { threads: 2 }] {
                let fb = render(&scene, &RenderOptions::default(), path);
                let differing = (0..want.width * want.height)
                    .filter(|&i| fb.rgb[3 * i..3 * i + 3] != want.rgb[3 * i..3 * i + 3])
                    .count();
                assert_eq!(differing, 0, "case {k} {term:?} {path:?}: pixels differ");
            }
            if term == ShadeTerm::Specular {
                let lit = want.rgb.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count();
                assert!(
                    lit > 1_000,
                    "case {k}: only {lit} pixels with specular light"
                );
            }
        }
    }
}
