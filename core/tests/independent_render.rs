//! The library against a second, naive renderer written from SPEC.md (`independent/`): random
//! scenes in, built through the library's public input API (`Mesh`, the `course` presets,
//! `build_scene`, `render` on the plain and the fast path), and every pixel's bytes and depth
//! required equal to what the naive renderer's own rules give. One test per edition and project;
//! together they decide every rule that decides a pixel: the row and column rules with their
//! 1e-5, the -1 z-buffer and its tie rule, the colour map with its f32 cast, the 1E fixed
//! mapping, the camera's matrices, and each edition's lighting constants, light and view.

mod independent;

use independent::camera::Camera;
use independent::scenes::{pixel_scene, world_scene};
use independent::{unit, Input, Rules, Term, LIGHT_2016, V3};
use meshshot_core::course::{self, Edition};
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, SceneOptions};
use meshshot_core::shade::ShadeTerm;

const PATHS: [RenderPath; 2] = [RenderPath::Plain, RenderPath::Fast { threads: 2 }];

/// The naive renderer's input as a library [`Mesh`] (the input API only).
fn to_mesh(inp: &Input, with_scalars: bool) -> Mesh {
    let array = |name: &str, kind, components, values: Vec<f64>| DataArray {
        name: name.into(),
        kind,
        data_type: ScalarType::F64,
        components,
        values: values.into(),
    };
    let mut point_arrays = Vec::new();
    if let (true, Some(s)) = (with_scalars, &inp.scalars) {
        point_arrays.push(array("hardyglobal", ArrayKind::Scalars, 1, s.clone()));
    }
    if let Some(c) = &inp.colors {
        let v = c.iter().flatten().copied().collect();
        point_arrays.push(array("color", ArrayKind::ColorScalars, 3, v));
    }
    if let Some(n) = &inp.normals {
        let v = n.iter().flatten().copied().collect();
        point_arrays.push(array("Normals", ArrayKind::Normals, 3, v));
    }
    Mesh {
        format: "independent test scene".into(),
        positions: inp.positions.clone().into(),
        triangles: inp.triangles.iter().map(|t| t.map(|i| i as u32)).collect(),
        point_arrays,
        ..Mesh::default()
    }
}

fn library_term(t: Term) -> ShadeTerm {
    match t {
        Term::Total => ShadeTerm::Total,
        Term::Ambient => ShadeTerm::Ambient,
        Term::Diffuse => ShadeTerm::Diffuse,
        Term::Specular => ShadeTerm::Specular,
    }
}

/// Renders `mesh` with the library on both paths and requires every pixel's bytes and depth to
/// equal the naive renderer's; returns the number of covered pixels.
fn assert_same(
    what: &str,
    mesh: &Mesh,
    inp: &Input,
    opts: &SceneOptions,
    render_opts: &RenderOptions,
    rules: &Rules,
) -> usize {
    let want = independent::render(inp, rules);
    let scene = build_scene(mesh, opts).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!((scene.width, scene.height), (want.width, want.height));
    for path in PATHS {
        let fb = render(&scene, render_opts, path);
        let mut bad = Vec::new();
        let mut count = 0;
        for i in 0..want.width * want.height {
            let (got, exp) = (&fb.rgb[3 * i..3 * i + 3], &want.rgb[3 * i..3 * i + 3]);
            if got != exp || fb.depth[i].to_bits() != want.depth[i].to_bits() {
                count += 1;
                if bad.len() < 8 {
                    bad.push(format!(
                        "(col {}, row {}): library {got:?} z {:e}, expected {exp:?} z {:e} (triangle {})",
                        i % want.width,
                        i / want.width,
                        fb.depth[i],
                        want.depth[i],
                        want.owner[i] as isize
                    ));
                }
            }
        }
        assert!(
            count == 0,
            "{what} on {path:?}: {count} pixels differ from SPEC's rules, e.g.\n  {}",
            bad.join("\n  ")
        );
    }
    want.owner.iter().filter(|&&o| o != usize::MAX).count()
}

#[test]
fn project_1d_on_random_pixel_scenes() {
    for seed in 1..=4 {
        let inp = pixel_scene(seed, 300);
        let mesh = to_mesh(&inp, true);
        let (opts, ro) = course::project_1d(3);
        let covered = assert_same(
            &format!("1D seed {seed}"),
            &mesh,
            &inp,
            &opts,
            &ro,
            &Rules::project_1d(),
        );
        assert!(covered > 100_000, "seed {seed}: only {covered} pixels");
    }
}

#[test]
fn project_1d_phases_on_random_pixel_scenes() {
    for seed in 5..=7 {
        let inp = pixel_scene(seed, 300);
        let mesh = to_mesh(&inp, true);
        for phase in [1, 2] {
            let (opts, ro) = course::project_1d(phase);
            assert_same(
                &format!("1D phase {phase} seed {seed}"),
                &mesh,
                &inp,
                &opts,
                &ro,
                &Rules::project_1d_phase(phase),
            );
        }
    }
}

#[test]
fn project_1b_on_random_pixel_scenes() {
    for seed in 8..=10 {
        let mut inp = pixel_scene(seed, 300);
        inp.scalars = None;
        let mesh = to_mesh(&inp, false);
        assert_same(
            &format!("1B seed {seed}"),
            &mesh,
            &inp,
            &course::project_1b_options(),
            &course::no_depth_test(),
            &Rules::project_1b(),
        );
    }
}

const TERMS: [Term; 4] = [Term::Total, Term::Ambient, Term::Diffuse, Term::Specular];

/// `norm(L + V)`: the normal that reflects `L` into `V` (SPEC's `R = 2(L.N)N - L`).
fn mirror(l: V3, v: V3) -> V3 {
    unit([l[0] + v[0], l[1] + v[1], l[2] + v[2]])
}

#[test]
fn edition_2016_1e_on_random_world_scenes() {
    for seed in 11..=13 {
        let m = mirror(LIGHT_2016, [0.0, 0.0, -1.0]);
        let inp = world_scene(seed, 300, true, |_| m);
        let mesh = to_mesh(&inp, true);
        let opts = course::project_1e(&mesh, Edition::E2016, 0, 1000);
        for term in TERMS {
            assert_same(
                &format!("1E 2016 {term:?} seed {seed}"),
                &mesh,
                &inp,
                &course::with_term(&opts, library_term(term)),
                &RenderOptions::default(),
                &Rules::project_1e(2016, 0).with_term(term),
            );
        }
    }
}

/// Frames on each branch of SineParameterize (ramp up, middle, ramp down) and the course's four.
const FRAMES: [i64; 8] = [0, 37, 99, 250, 500, 750, 903, 999];

#[test]
fn camera_only_1e_of_2019_and_2021_on_random_world_scenes() {
    for (k, frame) in FRAMES.into_iter().enumerate() {
        let inp = world_scene(20 + k as u64, 250, false, |_| [0.0, 0.0, 1.0]);
        let mesh = to_mesh(&inp, true);
        for edition in [Edition::E2019, Edition::E2021] {
            let opts = course::project_1e(&mesh, edition, frame, 1000);
            let covered = assert_same(
                &format!("1E {edition:?} frame {frame}"),
                &mesh,
                &inp,
                &opts,
                &RenderOptions::default(),
                &Rules::project_1e(2021, frame),
            );
            assert!(covered > 10_000, "frame {frame}: only {covered} pixels");
        }
    }
}

/// 1F of `edition` at a few frames, each term, normals near the mirror direction of that
/// edition's light and view.
fn check_1f(edition: Edition, year: u32, seed: u64) {
    for (k, frame) in [0, 250, 903].into_iter().enumerate() {
        let cam = Camera::at(frame, 1000);
        let toward_eye = |p: V3| unit([cam.o[0] - p[0], cam.o[1] - p[1], cam.o[2] - p[2]]);
        let inp = world_scene(seed + k as u64, 250, false, |p| match year {
            2016 => mirror(LIGHT_2016, [-cam.w[0], -cam.w[1], -cam.w[2]]),
            2019 => mirror(LIGHT_2016, toward_eye(p)),
            _ => mirror(cam.w, toward_eye(p)),
        });
        let mesh = to_mesh(&inp, true);
        let opts = course::project_1f(&mesh, edition, frame, 1000);
        for term in TERMS {
            assert_same(
                &format!("1F {year} {term:?} frame {frame}"),
                &mesh,
                &inp,
                &course::with_term(&opts, library_term(term)),
                &RenderOptions::default(),
                &Rules::project_1f(year, frame).with_term(term),
            );
        }
    }
}

#[test]
fn edition_2016_1f_on_random_world_scenes() {
    check_1f(Edition::E2016, 2016, 40);
}

#[test]
fn edition_2019_1f_on_random_world_scenes() {
    check_1f(Edition::E2019, 2019, 50);
}

#[test]
fn edition_2021_1f_on_random_world_scenes() {
    check_1f(Edition::E2021, 2021, 60);
}

#[test]
fn camera_of_every_frame_equals_the_naive_one_bit_for_bit() {
    // SPEC §6 written again (`independent/camera.rs`): GetCamera's position and the Total matrix
    // for each of the 1001 frames of the path, compared bit for bit.
    use meshshot_core::camera::get_camera;
    for frame in 0..=1000 {
        let want = Camera::at(frame, 1000);
        let cam = get_camera(frame, 1000);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&cam.position),
            bits(&want.o),
            "frame {frame}: position"
        );
        let total = cam.total_transform(1000, 1000).0;
        for (r, (got, exp)) in total.iter().zip(&want.total).enumerate() {
            assert_eq!(
                bits(got),
                bits(exp),
                "frame {frame}: Total row {r}: {got:?} vs {exp:?}"
            );
        }
    }
}
