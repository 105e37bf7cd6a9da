//! The cost of opacity: the torus 100k and 1M at 1000x1000 (the 2016 1E setup, per-pixel Phong)
//! in, the median render time of opacity 0.5 against the opaque render, on the plain path and
//! the fast path at 1 and 2 threads, out (a table on stdout, for BENCHMARKS.md's "Opacity").
//!
//! `cargo run --release -p meshshot-benches --bin blend-cost [-- REPEATS]`

use meshshot_core::bench::{course_1e_options, TORUS_100K, TORUS_1M};
use meshshot_core::render::{render_plain, RenderOptions, Renderer, RendererConfig};
use meshshot_core::scene::build_scene;
use meshshot_core::Framebuffer;
use std::time::{Duration, Instant};

/// The median of `repeats` timed runs of `f`, after one untimed warm-up.
fn median(repeats: usize, mut f: impl FnMut()) -> Duration {
    f();
    let mut t: Vec<Duration> = (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed()
        })
        .collect();
    t.sort();
    t[t.len() / 2]
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let ro = RenderOptions::default();
    println!("| mesh | path | opaque ms | opacity 0.5 ms | ratio | blended fragments |");
    println!("|---|---|---|---|---|---|");
    for (name, spec) in [("torus 100k", TORUS_100K), ("torus 1M", TORUS_1M)] {
        let mesh = spec.make();
        let mut scene = build_scene(&mesh, &course_1e_options(&mesh, 1000)).unwrap();
        let n = scene.primitives();
        for path in ["plain", "fast 1", "fast 2"] {
            let renderer = match path {
                "fast 1" => Some(Renderer::single_threaded(Default::default())),
                "fast 2" => Some(
                    Renderer::new(RendererConfig {
                        threads: 2,
                        ..RendererConfig::default()
                    })
                    .unwrap(),
                ),
                _ => None,
            };
            let mut fb = Framebuffer::new(0, 0);
            let mut kept = 0;
            let mut stages = String::new();
            let mut time = |scene: &meshshot_core::scene::Scene| {
                median(repeats, || match &renderer {
                    Some(r) => {
                        let st = r.render(scene, &ro, &mut fb);
                        kept = st.fragments_kept;
                        stages = format!(
                            "setup {:?}, raster {:?}, shade {:?}, bands {:?}",
                            st.setup, st.raster, st.shade, st.bands
                        );
                    }
                    None => fb = render_plain(scene, &ro),
                })
            };
            scene.opacity = None;
            let opaque = time(&scene);
            scene.opacity = Some(vec![0.5; n]);
            let blended = time(&scene);
            if renderer.is_some() {
                eprintln!("{name} {path} blended, last run: {stages}");
            }
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            println!(
                "| {name} | {path} | {:.1} | {:.1} | {:.2} | {} |",
                ms(opaque),
                ms(blended),
                blended.as_secs_f64() / opaque.as_secs_f64(),
                if renderer.is_some() {
                    kept.to_string()
                } else {
                    "".into()
                }
            );
        }
    }
}
