//! Golden tests: 1A, 1B, 1D (and its phase 1) against the course's reference images, 0 differing
//! pixels, on the plain path and on the fast path at several thread counts; the naive renderer
//! of `independent/` against the same images; phase 2 (no reference exists) pixel by pixel
//! against what the depth test must decide.

mod common;
mod independent;

use common::{assert_within, refdata};
use meshshot_core::course;
use meshshot_core::io::image::read_image;
use meshshot_core::render::{render, RenderPath};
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

/// The 1D mesh as the naive renderer's input (positions, triangles, `hardyglobal`).
fn independent_input(mesh: &meshshot_core::Mesh) -> independent::Input {
    independent::Input {
        positions: mesh.positions.to_f64_vec(),
        triangles: mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| i as usize))
            .collect(),
        scalars: Some(mesh.point_array("hardyglobal").unwrap().values.to_vec()),
        ..independent::Input::default()
    }
}

/// The naive renderer's image as the picture files hold it (top row first).
fn top_down(img: &independent::Image) -> Vec<u8> {
    let row = 3 * img.width;
    img.rgb.chunks_exact(row).rev().flatten().copied().collect()
}

#[test]
fn independent_renderer_reproduces_the_course_1d_answers() {
    // The naive renderer of `independent/` (SPEC alone, no library code) against the course's
    // own images: this is what makes it a trustworthy second opinion for the random scenes.
    let Some(input) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let Some(answer) = refdata("2016/1d/allTriangles.png") else {
        return;
    };
    let Some(phase1) = refdata("2023/1d/proj1D_phase1.pnm") else {
        return;
    };
    let inp = independent_input(&meshshot_core::io::read_mesh(&input).unwrap());
    for (rules, reference) in [
        (independent::Rules::project_1d(), answer),
        (independent::Rules::project_1d_phase(1), phase1),
    ] {
        let img = independent::render(&inp, &rules);
        let want = read_image(&reference).unwrap();
        let differing = top_down(&img)
            .chunks_exact(3)
            .zip(want.rgb.chunks_exact(3))
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing,
            0,
            "{}: {differing} pixels differ",
            reference.display()
        );
    }
}

#[test]
fn project_1d_phase_2_differs_from_phase_1_only_where_depth_decides() {
    // Phase 1 draws every triangle in its vertex-0 colour with no depth test (the last one drawn
    // wins a pixel), phase 2 the same with the z-buffer (the nearest wins, the later on a tie).
    // The claim, pixel by pixel: both cover the same pixels; where the last triangle drawn is
    // also the nearest they agree; elsewhere phase 2 shows the nearest triangle's vertex-0
    // colour. Which triangle is last and which is nearest comes from the naive renderer, which
    // reproduces the course's phase-1 answer exactly (test above).
    let Some(input) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let inp = independent_input(&mesh);
    let last = independent::render(&inp, &independent::Rules::project_1d_phase(1));
    let nearest = independent::render(&inp, &independent::Rules::project_1d_phase(2));
    let vertex0_bytes = |tri: usize| {
        let c = independent::course_color(inp.scalars.as_ref().unwrap()[inp.triangles[tri][0]])
            .unwrap();
        c.map(independent::byte_of)
    };
    for path in PATHS {
        let p1 = render_1d(1, path).unwrap();
        let p2 = render_1d(2, path).unwrap();
        let (mut same_triangle, mut depth_decides, mut differ) = (0, 0, 0);
        for i in 0..p1.width * p1.height {
            let (a, b) = (&p1.rgb[3 * i..3 * i + 3], &p2.rgb[3 * i..3 * i + 3]);
            let (l, n) = (last.owner[i], nearest.owner[i]);
            let at = format!(
                "{path:?} pixel (col {}, row {})",
                i % p1.width,
                i / p1.width
            );
            assert_eq!(l == usize::MAX, n == usize::MAX, "{at}: coverage");
            if l == usize::MAX {
                assert_eq!((a, b), (&[0u8; 3][..], &[0u8; 3][..]), "{at}: background");
                continue;
            }
            assert_eq!(
                a,
                vertex0_bytes(l),
                "{at}: phase 1 shows the last triangle {l}"
            );
            assert_eq!(
                b,
                vertex0_bytes(n),
                "{at}: phase 2 shows the nearest triangle {n}"
            );
            if l == n {
                same_triangle += 1;
                assert_eq!(a, b, "{at}: the same triangle wins both");
            } else {
                depth_decides += 1;
                differ += usize::from(a != b);
            }
        }
        println!(
            "{path:?}: {same_triangle} pixels won by the same triangle, {depth_decides} decided by \
             depth ({differ} of them in a different colour)"
        );
        assert!(same_triangle > 500_000 && depth_decides > 1_000 && differ > 1_000);
    }
}
