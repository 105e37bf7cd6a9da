//! `meshshot movie` with several inputs as a process: two meshes (positional, as `--input`s, with
//! and without per-input `:key=value` options and a finished picture) in; frame k of the movie
//! equal to `meshshot render` of the same inputs with `--camera orbit:k/N`, byte for byte, and
//! clear refusals out.

mod common;
use common::{fails, ok, s, tmp_dir};

use meshshot_core::io::image::{read_image, RgbImage};
use std::path::{Path, PathBuf};

/// Small frames: quick, and still a few thousand pixels of each mesh.
const SMALL: [&str; 2] = ["--size", "64x48"];
const FRAMES: i64 = 6;

fn frame(dir: &Path, i: i64) -> RgbImage {
    read_image(&dir.join(format!("frame{i:04}.png"))).unwrap()
}

/// A sphere and, beside it, a torus (both with the generators' `hardyglobal` point scalars),
/// written as binary legacy VTK.
fn two_meshes(dir: &Path) -> (PathBuf, PathBuf) {
    let a = dir.join("sphere.vtk");
    let b = dir.join("torus.vtk");
    meshshot_core::io::vtk_write::write_vtk(&meshshot_core::generate::sphere(10), &a, true)
        .unwrap();
    let mut torus = meshshot_core::generate::torus(12);
    for p in torus.positions.make_f64_mut() {
        p[0] += 1.75;
        p[1] += 0.5;
    }
    meshshot_core::io::vtk_write::write_vtk(&torus, &b, true).unwrap();
    (a, b)
}

/// Makes the movie of `inputs` (+ `extra`) and checks frames 0, 2 and 5 against `render` of
/// `render_inputs` (+ `extra`) with that frame's orbit camera; returns frames 0 and 2.
fn frames_equal_render(
    dir: &Path,
    name: &str,
    inputs: &[&str],
    render_inputs: &[&str],
    extra: &[&str],
) -> (RgbImage, RgbImage) {
    let out = dir.join(name);
    let n = FRAMES.to_string();
    let mut args = vec!["movie", "-q", "--frames", &n, "-o", s(&out)];
    args.extend(inputs);
    args.extend(SMALL);
    args.extend(extra);
    ok(&args);
    for i in [0, 2, FRAMES - 1] {
        let png = dir.join(format!("{name}-render{i}.png"));
        let camera = format!("orbit:{i}/{FRAMES}");
        let mut args = vec!["render", "-o", s(&png), "--camera", &camera];
        args.extend(render_inputs);
        args.extend(SMALL);
        args.extend(extra);
        ok(&args);
        assert!(
            frame(&out, i) == read_image(&png).unwrap(),
            "{name}: movie frame {i} differs from render --camera {camera}"
        );
    }
    (frame(&out, 0), frame(&out, 2))
}

#[test]
fn two_input_frames_equal_render_with_the_orbit_camera() {
    let dir = tmp_dir("two");
    let (a, b) = two_meshes(&dir);
    let (a, b) = (s(&a), s(&b));
    let red_half = format!("{a}:color=red:opacity=0.5");
    let by_scalar = format!("{b}:color-by=hardyglobal:edges=black");
    let one_styled = format!("{a}:color=#3080ff:edges=white");
    let gouraud = ["--shading", "gouraud", "--background", "10,20,30"];
    let finished = [
        "--ssaa",
        "2",
        "--scalar-bar",
        "--title",
        "two",
        "--edge-width",
        "2",
    ];
    for (name, movie, render, extra) in [
        // Two --inputs without options: each its own scene, framed on the union.
        (
            "flags",
            vec!["--input", a, "--input", b],
            vec!["--input", a, "--input", b],
            &gouraud[..],
        ),
        // A positional input and an --input, as render takes them.
        (
            "mixed",
            vec![a, "--input", b],
            vec![a, "--input", b],
            &gouraud[..],
        ),
        // Per-input options: a translucent solid colour, a scalar with edges; anti-aliased with
        // a scalar bar (from the coloured input) and a title.
        (
            "options",
            vec!["--input", &red_half, "--input", &by_scalar],
            vec!["--input", &red_half, "--input", &by_scalar],
            &finished[..],
        ),
        // Two positional inputs: joined as `render a b` joins them.
        ("positional", vec![a, b], vec![a, b], &gouraud[..]),
        // One --input with options: render's path for inputs with options.
        (
            "one-styled",
            vec!["--input", &one_styled],
            vec!["--input", &one_styled],
            &gouraud[..],
        ),
        // One plain --input (the old movie command line) equals render --input FILE.
        (
            "one-plain",
            vec!["--input", a],
            vec!["--input", a],
            &gouraud[..],
        ),
    ] {
        let (f0, f2) = frames_equal_render(&dir, name, &movie, &render, extra);
        assert!(f0 != f2, "{name}: the camera moves");
    }
}

#[test]
fn the_second_input_is_drawn() {
    // A movie of two inputs is not the movie of the first alone (the torus is in the frame).
    let dir = tmp_dir("drawn");
    let (a, b) = two_meshes(&dir);
    let (a, b) = (s(&a), s(&b));
    let one = dir.join("one");
    let two = dir.join("two");
    for (out, inputs) in [
        (&one, vec!["--input", a]),
        (&two, vec!["--input", a, "--input", b]),
    ] {
        let mut args = vec!["movie", "-q", "--frames", "2", "-o", s(out)];
        args.extend(&inputs);
        args.extend(SMALL);
        ok(&args);
    }
    let (f1, f2) = (frame(&one, 0), frame(&two, 0));
    let differ = f1
        .rgb
        .chunks(3)
        .zip(f2.rgb.chunks(3))
        .filter(|(p, q)| p != q)
        .count();
    assert!(differ > 100, "only {differ} pixels differ");
}

#[test]
fn refusals_name_the_option() {
    let dir = tmp_dir("refusals");
    let (a, b) = two_meshes(&dir);
    let (a, b) = (s(&a), s(&b));
    let o = s(&dir);
    fails(
        &[
            "movie", "-o", o, "--course", "1f", "--input", a, "--input", b,
        ],
        "takes one input",
    );
    fails(
        &["movie", "-o", o, "--course", "1f", a, "--input", b],
        "takes one input",
    );
    let styled = format!("{a}:color=red");
    fails(
        &["movie", "-o", o, "--course", "1f", "--input", &styled],
        "no :key=value options",
    );
    let bad = format!("{a}:colour=red");
    fails(
        &["movie", "-o", o, "--input", a, "--input", &bad],
        "unknown input option \"colour\"",
    );
    let missing = format!("{b}:color-by=nonesuch");
    fails(
        &[
            "movie", "-o", o, "--frames", "2", "--input", a, "--input", &missing,
        ],
        "nonesuch",
    );
    fails(
        &[
            "movie",
            "-o",
            o,
            "--input",
            a,
            "--input",
            "/nonexistent/b.vtk",
        ],
        "/nonexistent/b.vtk",
    );
}
