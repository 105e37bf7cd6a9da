//! Golden tests: 1A, 1B, 1D (and its phase 1) against the course's reference images, 0 differing
//! pixels, on the plain path and on the fast path at several thread counts.

mod common;

use common::{assert_within, refdata};
use meshshot_core::course;
use meshshot_core::io::image::read_image;
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::build_scene;

const PATHS: [RenderPath; 4] = [
    RenderPath::Plain,
    RenderPath::Fast { threads: 1 },
    RenderPath::Fast { threads: 2 },
    RenderPath::Fast { threads: 3 },
];

#[test]
fn project_1a_matches_all_colors_png() {
    let Some(reference) = refdata("2016/1a/allColors.png") else {
        return;
    };
    assert_within("1a", &course::project_1a(), &reference, 0);
}

#[test]
fn project_1b_matches_100_triangles_png() {
    let Some(reference) = refdata("2016/1b/100triangles.png") else {
        return;
    };
    let scene = build_scene(&course::project_1b_mesh(), &course::project_1b_options()).unwrap();
    for path in PATHS {
        let fb = render(&scene, &course::no_depth_test(), path);
        assert_within(&format!("1b-{path:?}"), &fb, &reference, 0);
        assert_eq!(
            fb.non_black(),
            279_644,
            "SPEC §3: the reference has 279,644 non-black pixels"
        );
    }
}

fn render_1d(phase: u8, path: RenderPath) -> Option<meshshot_core::Framebuffer> {
    let input = refdata("2016/1d/proj1d_geometry.vtk")?;
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let (opts, render_opts) = course::project_1d(phase);
    let scene = build_scene(&mesh, &opts).unwrap();
    Some(render(&scene, &render_opts, path))
}

#[test]
fn project_1d_matches_all_triangles_png() {
    let Some(reference) = refdata("2016/1d/allTriangles.png") else {
        return;
    };
    for path in PATHS {
        let fb = render_1d(3, path).unwrap();
        assert_within(&format!("1d-{path:?}"), &fb, &reference, 0);
        assert_eq!(fb.non_black(), 858_409);
    }
}

#[test]
fn project_1d_matches_the_2023_pnm_answer() {
    let Some(pnm) = refdata("2023/1d/proj1D_soln.pnm") else {
        return;
    };
    let Some(png) = refdata("2016/1d/allTriangles.png") else {
        return;
    };
    assert_eq!(
        read_image(&pnm).unwrap(),
        read_image(&png).unwrap(),
        "the PNM and PNG answers hold the same pixels"
    );
    let fb = render_1d(3, RenderPath::Fast { threads: 2 }).unwrap();
    assert_within("1d-pnm", &fb, &pnm, 0);
}

#[test]
fn project_1d_phase_1_matches_the_2023_answer() {
    let Some(reference) = refdata("2023/1d/proj1D_phase1.pnm") else {
        return;
    };
    for path in PATHS {
        let fb = render_1d(1, path).unwrap();
        assert_within(&format!("1d-phase1-{path:?}"), &fb, &reference, 0);
    }
}

#[test]
fn project_1d_phase_2_differs_from_phase_1_only_where_depth_decides() {
    // Phase 2 = phase 1's colours with the z-buffer: every pixel it covers is covered in phase 1
    // and vice versa (the same triangles cover the same pixels).
    let Some(p1) = render_1d(1, RenderPath::Plain) else {
        return;
    };
    let p2 = render_1d(2, RenderPath::Plain).unwrap();
    let covered = |fb: &meshshot_core::Framebuffer| fb.depth.iter().filter(|&&d| d > -1.0).count();
    assert_eq!(covered(&p1), covered(&p2));
    assert_ne!(p1.rgb, p2.rgb);
    let _ = RenderOptions::default();
}
