//! The camera, 1E and 1F against the course: frame 0's camera frame and matrices to 1e-7, the
//! listed points to device space, and the 2021 edition's images and component images.

mod common;

use common::{assert_within, refdata};
use meshshot_core::camera::{get_camera, to_device};
use meshshot_core::course::{self, Edition};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::build_scene;
use meshshot_core::shade::ShadeTerm;

fn numbers(s: &str) -> Vec<f64> {
    s.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter(|t| !t.is_empty() && t.chars().any(|c| c.is_ascii_digit()))
        .map(|t| t.parse().unwrap())
        .collect()
}

/// The four rows after the line `title`.
fn matrix_after(text: &str, title: &str) -> [[f64; 4]; 4] {
    let mut lines = text.lines().skip_while(|l| l.trim() != title).skip(1);
    let mut m = [[0.0; 4]; 4];
    for row in &mut m {
        let v = numbers(lines.next().unwrap());
        row.copy_from_slice(&v[..4]);
    }
    m
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol,
            "{what}[{i}]: got {g}, course printed {w}"
        );
    }
}

#[test]
fn frame_zero_camera_and_matrices_match_the_course_debug_output() {
    let Some(path) = refdata("2023/1e/1E_debugging_output.txt") else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let cam = get_camera(0, 1000);
    let f = cam.frame();
    for (name, v) in [("U", f.u), ("V", f.v), ("W", f.w), ("O", f.o)] {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("Camera Frame: {name} =")))
            .unwrap();
        assert_close(name, &v, &numbers(line.split('=').nth(1).unwrap()), 1e-6);
    }
    let checks = [
        ("Camera Transform", cam.camera_transform()),
        ("View Transform", cam.view_transform(1.0)),
        ("Total transform", cam.total_transform(1000, 1000)),
    ];
    for (title, m) in checks {
        let want = matrix_after(&text, title);
        for (r, (got, printed)) in m.0.iter().zip(&want).enumerate() {
            // Printed with 7 decimals: within half a unit of the last digit, plus rounding.
            assert_close(&format!("{title} row {r}"), got, printed, 0.5e-7 + 1e-9);
        }
    }
    let total = cam.total_transform(1000, 1000);
    // The centre point: O - 5 W (on the near plane), printed as (0, 36.464466, 36.464466).
    let centre = [
        f.o[0] - 5.0 * f.w[0],
        f.o[1] - 5.0 * f.w[1],
        f.o[2] - 5.0 * f.w[2],
    ];
    assert_close("centre", &centre, &[0.0, 36.464466, 36.464466], 1e-6);
    assert_close(
        "centre device",
        &to_device(&total, centre).unwrap(),
        &[500.0, 500.0, 1.0],
        1e-6,
    );
    // The 2021 triangle 0 (the printed, 6-decimal coordinates) to the printed device points.
    for line in text.lines().filter(|l| l.starts_with("Transformed V")) {
        let v = numbers(line.split_once(" from ").unwrap().1);
        let got = to_device(&total, [v[0], v[1], v[2]]).unwrap();
        assert_close(line, &got, &v[3..6], 0.5e-6 + 1e-9);
    }
}

fn scene_for(
    rel: &str,
    project: char,
    edition: Edition,
    term: ShadeTerm,
) -> Option<meshshot_core::scene::Scene> {
    let input = refdata(rel)?;
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let opts = match project {
        'e' => course::project_1e(&mesh, edition, 0, 1000),
        _ => course::project_1f(&mesh, edition, 0, 1000),
    };
    Some(build_scene(&mesh, &course::with_term(&opts, term)).unwrap())
}

#[test]
fn project_1e_2021_from_the_text_triangles_matches_exactly() {
    let Some(reference) = refdata("2023/1e/proj1E_soln_frame0000.pnm") else {
        return;
    };
    let scene = scene_for("2023/ws_tris.txt", 'e', Edition::E2021, ShadeTerm::Total).unwrap();
    for path in [RenderPath::Plain, RenderPath::Fast { threads: 2 }] {
        let fb = render(&scene, &RenderOptions::default(), path);
        assert_within(&format!("1e-2021-ws-{path:?}"), &fb, &reference, 0);
    }
}

#[test]
fn project_1e_2021_from_the_vtk_file_is_within_the_course_tolerance() {
    let Some(reference) = refdata("2023/1e/proj1E_soln_frame0000.pnm") else {
        return;
    };
    let scene = scene_for(
        "2021/proj1f_geometry.vtk",
        'e',
        Edition::E2021,
        ShadeTerm::Total,
    )
    .unwrap();
    let fb = render(
        &scene,
        &RenderOptions::default(),
        RenderPath::Fast { threads: 2 },
    );
    // SPEC §6: the rules give 12 differing pixels from the full-precision file (the answer was
    // made from the rounded text file); the course allows 200.
    let r = assert_within("1e-2021-vtk", &fb, &reference, 200);
    assert_eq!(r.differing, 12, "SPEC §6 predicts 12 pixels");
    assert!(r.max_channel_diff <= 1);
}

#[test]
fn project_1f_2021_matches_the_answer_and_its_components() {
    for (term, rel) in [
        (ShadeTerm::Total, "2021/1f/proj1F_answer.png"),
        (ShadeTerm::Ambient, "2021/1f/ambient.png"),
        (ShadeTerm::Diffuse, "2021/1f/diffuse.png"),
        (ShadeTerm::Specular, "2021/1f/specular.png"),
    ] {
        let Some(reference) = refdata(rel) else {
            return;
        };
        let scene = scene_for("2021/proj1f_geometry.vtk", 'f', Edition::E2021, term).unwrap();
        for path in [RenderPath::Plain, RenderPath::Fast { threads: 3 }] {
            let fb = render(&scene, &RenderOptions::default(), path);
            // The course allows 200; we measure 0.
            let r = assert_within(&format!("1f-2021-{term:?}-{path:?}"), &fb, &reference, 200);
            assert_eq!(r.differing, 0, "{rel}: {r}");
        }
    }
}

#[test]
fn project_1f_2021_pnm_answer_is_the_png_answer() {
    let Some(pnm) = refdata("2023/1f/proj1F_soln.pnm") else {
        return;
    };
    let scene = scene_for(
        "2021/proj1f_geometry.vtk",
        'f',
        Edition::E2021,
        ShadeTerm::Total,
    )
    .unwrap();
    let fb = render(
        &scene,
        &RenderOptions::default(),
        RenderPath::Fast { threads: 2 },
    );
    assert_within("1f-2021-pnm", &fb, &pnm, 0);
}

#[test]
fn project_1f_2021_from_the_text_triangles_is_within_tolerance() {
    let Some(reference) = refdata("2021/1f/proj1F_answer.png") else {
        return;
    };
    let scene = scene_for("2023/ws_tris.txt", 'f', Edition::E2021, ShadeTerm::Total).unwrap();
    let fb = render(&scene, &RenderOptions::default(), RenderPath::Plain);
    let r = assert_within("1f-2021-ws", &fb, &reference, 200);
    assert_eq!(r.differing, 11, "SPEC §6: the rounded text file gives 11");
}
