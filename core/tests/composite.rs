//! Sort-last compositing in one process: a scene split over P simulated ranks (threads joined by
//! channels, P = 1..7, binary swap and radix-k schedules), each rank's share rendered on the
//! fast path with its winners' ids, composited and gathered, against the plain path's render of
//! the whole scene (the executable specification): identical colour bytes and depth bits. Also
//! the merge rule, the id map and the schedule by hand.

use meshshot_core::composite::{
    composite, even_range, final_range, gather, radix_factors, share_of_scene, wins, IdMap, IdRun,
    LocalTransport, Partial,
};
use meshshot_core::framing::ViewSpec;
use meshshot_core::raster::{CellColors, DeviceScene, PixelShader, RasterVertex};
use meshshot_core::render::{render_plain, RenderOptions, Renderer, RendererConfig, Simd};
use meshshot_core::Framebuffer;

/// Renders `scene` split over `ranks` simulated ranks, composited with groups of at most
/// `max_k`: rank 0's image.
fn distributed(
    scene: &DeviceScene,
    opts: &RenderOptions,
    ranks: usize,
    max_k: usize,
) -> Framebuffer {
    let factors = radix_factors(ranks, max_k);
    let transports = LocalTransport::job(ranks);
    let results: Vec<Option<Framebuffer>> = std::thread::scope(|s| {
        let handles: Vec<_> = transports
            .into_iter()
            .map(|mut t| {
                let factors = factors.clone();
                s.spawn(move || {
                    let rank = meshshot_core::composite::Transport::rank(&t);
                    let (share, map) = share_of_scene(scene, rank, ranks);
                    let renderer = Renderer::single_threaded(Simd::Auto);
                    let mut fb = Framebuffer::new(0, 0);
                    let mut ids = Vec::new();
                    renderer.render_with_ids(&share, opts, &mut fb, &mut ids);
                    let mut partial = Partial::new(fb, &ids, &map).expect("partial");
                    let owned = composite(&mut partial, &mut t, &factors, opts.depth_test)
                        .expect("composite");
                    gather(partial, owned, &mut t, &factors).expect("gather")
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("rank thread"))
            .collect()
    });
    let mut it = results.into_iter();
    let root = it.next().flatten().expect("rank 0 has the image");
    assert!(it.all(|r| r.is_none()), "only rank 0 gets the image");
    root
}

fn assert_same(name: &str, want: &Framebuffer, got: &Framebuffer) {
    assert_eq!(
        (want.width, want.height),
        (got.width, got.height),
        "{name}: size"
    );
    for i in 0..want.width * want.height {
        let (a, b) = (&want.rgb[3 * i..3 * i + 3], &got.rgb[3 * i..3 * i + 3]);
        assert!(
            a == b && want.depth[i].to_bits() == got.depth[i].to_bits(),
            "{name}: pixel (col {}, row {}): one process rgb {a:?} z {:e}, composited rgb {b:?} z {:e}",
            i % want.width,
            i / want.width,
            want.depth[i],
            got.depth[i]
        );
    }
}

fn view(width: usize, height: usize) -> ViewSpec {
    ViewSpec {
        width,
        height,
        ..ViewSpec::default()
    }
}

/// The generated meshes (as `meshshot generate` writes them), framed as `meshshot render`
/// frames them, at every P from 1 to 7, with binary swap / prime groups and with radix-k groups
/// up to 4 and 8.
#[test]
fn generated_meshes_composite_to_the_one_process_image() {
    for kind in ["torus", "heightfield", "isosurface"] {
        let mesh = meshshot_core::generate::by_name(kind, 6000).expect("generate");
        let (scene, opts) = meshshot_core::api::view_scene(&mesh, &view(160, 120)).expect("scene");
        let want = render_plain(&scene, &opts);
        assert!(want.non_black() > 1000, "{kind}: the view shows the mesh");
        for ranks in 1..=7 {
            for max_k in [2, 4, 8] {
                let got = distributed(&scene, &opts, ranks, max_k);
                assert_same(&format!("{kind}, P = {ranks}, k <= {max_k}"), &want, &got);
            }
        }
    }
}

fn vertex(x: f64, y: f64, z: f64) -> RasterVertex {
    RasterVertex {
        x,
        y,
        attrs: [z, 0.5, 0.5, 0.5, 0.0, 0.0, 1.0, 1.0],
    }
}

/// Many triangles, segments and points covering the same pixels at exactly the same depth, each
/// with its own colour: the later primitive wins every tie, whichever rank holds it; and the
/// same scene without the depth test (the last primitive wins).
#[test]
fn exactly_equal_depths_across_ranks_keep_the_one_process_tie_rule() {
    let (w, h) = (48usize, 40usize);
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    let mut colors = CellColors::default();
    for k in 0..23u32 {
        let off = f64::from(k % 5) * 2.0;
        let base = points.len() as u32;
        points.push(vertex(2.0 + off, 1.5, 0.25));
        points.push(vertex(44.0 - off, 3.5 + off, 0.25));
        points.push(vertex(20.0, 37.5 - off, 0.25));
        triangles.push([base, base + 1, base + 2]);
        colors
            .triangles
            .push([f64::from(k) / 23.0, 1.0 - f64::from(k) / 23.0, 0.3]);
    }
    let mut segments = Vec::new();
    for k in 0..9u32 {
        let base = points.len() as u32;
        points.push(vertex(1.0, 5.0 + f64::from(k), 0.25));
        points.push(vertex(46.0, 30.0 - f64::from(k), 0.25));
        segments.push([base, base + 1]);
        colors.segments.push([0.1, f64::from(k) / 9.0, 0.9]);
    }
    let mut dots = Vec::new();
    for k in 0..5u32 {
        dots.push(points.len() as u32);
        points.push(vertex(20.0 + f64::from(k), 20.0, 0.25));
        colors.dots.push([1.0, 1.0, f64::from(k) / 5.0]);
    }
    let scene = DeviceScene {
        width: w,
        height: h,
        points,
        triangles,
        face_shade: None,
        segments,
        dots,
        flat_color: false,
        cell_colors: Some(colors),
        shader: PixelShader::Unlit,
        opacity: None,
    };
    for depth_test in [true, false] {
        let opts = RenderOptions {
            depth_test,
            line_width: 3,
            point_size: 2,
            ..RenderOptions::default()
        };
        let want = render_plain(&scene, &opts);
        // The last triangle (colour index 22) owns most of the covered pixels: ties matter.
        assert!(want.non_black() > 500);
        for ranks in 1..=7 {
            let got = distributed(&scene, &opts, ranks, 2);
            assert_same(
                &format!("ties, depth test {depth_test}, P = {ranks}"),
                &want,
                &got,
            );
        }
    }
}

/// The renderer's winner ids, checked against the colours: every triangle has its own cell
/// colour (unlit), so each covered pixel's colour names its winner.
#[test]
fn render_with_ids_reports_the_winner_of_every_pixel() {
    let mesh = meshshot_core::generate::by_name("torus", 3000).expect("generate");
    let (mut scene, opts) = meshshot_core::api::view_scene(&mesh, &view(120, 90)).expect("scene");
    let n = scene.triangles.len();
    let color_of = |i: usize| {
        [
            (i % 251) as f64 / 255.0,
            ((i / 251) % 251) as f64 / 255.0,
            0.5,
        ]
    };
    scene.device.cell_colors = Some(CellColors {
        triangles: (0..n).map(color_of).collect(),
        ..CellColors::default()
    });
    scene.device.shader = PixelShader::Unlit;
    let renderer = Renderer::new(RendererConfig {
        threads: 2,
        band_height: 7,
        ..RendererConfig::default()
    })
    .expect("renderer");
    let mut fb = Framebuffer::new(0, 0);
    let mut ids = Vec::new();
    renderer.render_with_ids(&scene, &opts, &mut fb, &mut ids);
    assert_eq!(fb, render_plain(&scene, &opts), "the bytes of render");
    let mut covered = 0;
    for (i, &id) in ids.iter().enumerate() {
        let px = &fb.rgb[3 * i..3 * i + 3];
        if id == 0 {
            assert_eq!(px, [0, 0, 0], "pixel {i}: uncovered but coloured");
            continue;
        }
        covered += 1;
        // Unlit: each channel is ceil441(255 c), which for c = m / 255 is m.
        let c = color_of(id as usize - 1);
        let expect = [
            (c[0] * 255.0).round() as u8,
            (c[1] * 255.0).round() as u8,
            128,
        ];
        assert_eq!(px, expect, "pixel {i}: id {id}");
    }
    assert!(covered > 1000, "covered {covered}");
}

#[test]
fn merge_rule_by_hand() {
    // Larger z wins; at equal z the larger id; id 0 never wins and always loses.
    assert!(wins(true, (0.5, 3), (0.4, 9)));
    assert!(!wins(true, (0.4, 9), (0.5, 3)));
    assert!(wins(true, (0.5, 9), (0.5, 3)));
    assert!(!wins(true, (0.5, 3), (0.5, 9)));
    // A fragment at z = -1 (it passes the test) beats an uncovered pixel, whose z is also -1.
    assert!(wins(true, (-1.0, 1), (-1.0, 0)));
    assert!(!wins(true, (-1.0, 0), (-1.0, 1)));
    assert!(!wins(true, (0.9, 0), (-1.0, 0)));
    // Without the depth test only the id counts.
    assert!(wins(false, (0.1, 9), (0.9, 3)));
    assert!(!wins(false, (0.9, 3), (0.1, 9)));
}

#[test]
fn id_map_and_shares_by_hand() {
    // 10 triangles, 4 segments, 3 points over 3 ranks: rank 1 holds triangles 3..6, segment 1,
    // point 1: local ids 1..=3 -> 4..=6, 4 -> 10 + 1 + 1 = 12, 5 -> 10 + 4 + 1 + 1 = 16.
    assert_eq!(even_range(10, 1, 3), 3..6);
    assert_eq!(even_range(4, 1, 3), 1..2);
    assert_eq!(even_range(3, 1, 3), 1..2);
    let v = vertex(0.0, 0.0, 0.0);
    let scene = DeviceScene {
        width: 4,
        height: 4,
        points: vec![v; 3],
        triangles: vec![[0, 1, 2]; 10],
        face_shade: None,
        segments: vec![[0, 1]; 4],
        dots: vec![0; 3],
        flat_color: false,
        cell_colors: None,
        shader: PixelShader::Unlit,
        opacity: None,
    };
    let (share, map) = share_of_scene(&scene, 1, 3);
    assert_eq!(
        (
            share.triangles.len(),
            share.segments.len(),
            share.dots.len()
        ),
        (3, 1, 1)
    );
    assert_eq!(
        map.runs,
        vec![
            IdRun {
                local_first: 1,
                len: 3,
                global_first: 4
            },
            IdRun {
                local_first: 4,
                len: 1,
                global_first: 12
            },
            IdRun {
                local_first: 5,
                len: 1,
                global_first: 16
            },
        ]
    );
    let globals: Vec<u64> = (0..=6).map(|l| map.global(l)).collect();
    assert_eq!(globals, [0, 4, 5, 6, 12, 16, 0]);
    assert_eq!(IdMap::default().global(3), 0);
}

#[test]
fn schedules_by_hand() {
    assert_eq!(radix_factors(1, 2), Vec::<usize>::new());
    assert_eq!(radix_factors(8, 2), [2, 2, 2]);
    assert_eq!(radix_factors(8, 4), [4, 2]);
    assert_eq!(radix_factors(12, 2), [2, 2, 3]);
    assert_eq!(radix_factors(12, 8), [4, 3]);
    assert_eq!(radix_factors(7, 8), [7]);
    // The final ranges partition the image, whatever the schedule.
    for ranks in 1..=12 {
        for max_k in [2, 3, 8] {
            let f = radix_factors(ranks, max_k);
            let mut ranges: Vec<_> = (0..ranks).map(|r| final_range(101, r, &f)).collect();
            ranges.sort_by_key(|r| r.start);
            let mut at = 0;
            for r in ranges {
                assert_eq!(r.start, at, "P = {ranks}, k <= {max_k}");
                at = r.end;
            }
            assert_eq!(at, 101);
        }
    }
}
