//! The cost of opacity: the torus 100k and 1M at 1000x1000 (the 2016 1E setup, per-pixel Phong)
//! in, the median render time of opacity 0.5 (and of half the triangles opaque, half at 0.5)
//! against the opaque render, on the plain path and
//! the fast path at 1 and 2 threads, out (a table on stdout, for BENCHMARKS.md's "Opacity").
//!
//! `cargo run --release -p meshshot-benches --bin blend-cost [-- REPEATS]`

use meshshot_core::bench::{course_1e_options, TORUS_100K, TORUS_1M};
use meshshot_core::render::{render_plain, RenderOptions, Renderer, RendererConfig};
use meshshot_core::scene::build_scene;
use meshshot_core::Framebuffer;
use std::time::{Duration, Instant};

/// The process's CPU time so far (every thread), robust to other work on a shared machine.
fn cpu_now() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `clock_gettime` fills the struct it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// The medians of `repeats` timed runs of `f` (wall-clock, CPU time), after one untimed
/// warm-up.
fn median(repeats: usize, mut f: impl FnMut()) -> (Duration, Duration) {
    f();
    let (mut wall, mut cpu): (Vec<Duration>, Vec<Duration>) = (0..repeats)
        .map(|_| {
            let (t0, c0) = (Instant::now(), cpu_now());
            f();
            (t0.elapsed(), cpu_now() - c0)
        })
        .unzip();
    wall.sort();
    cpu.sort();
    (wall[wall.len() / 2], cpu[cpu.len() / 2])
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let ro = RenderOptions::default();
    println!(
        "| mesh | path | opaque ms (CPU ms) | opacity 0.5 ms (CPU ms) | ratio wall (CPU) | blended fragments | half opaque ms (CPU ms) | ratio wall (CPU) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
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
            // The median times, the last run's blended fragments and its stages.
            let mut time = |scene: &meshshot_core::scene::Scene| {
                let (mut kept, mut stages) = (0, String::new());
                let t = median(repeats, || match &renderer {
                    Some(r) => {
                        let st = r.render(scene, &ro, &mut fb);
                        kept = st.fragments_kept;
                        stages = format!(
                            "setup {:?}, raster {:?}, shade {:?}, bands {:?}",
                            st.setup, st.raster, st.shade, st.bands
                        );
                    }
                    None => fb = render_plain(scene, &ro),
                });
                (t, kept, stages)
            };
            scene.opacity = None;
            let (opaque, _, _) = time(&scene);
            scene.opacity = Some(vec![0.5; n]);
            let (blended, kept_blended, stages) = time(&scene);
            // The first half of the triangles (half the ring) opaque, the rest at 0.5.
            scene.opacity = Some((0..n).map(|i| if i < n / 2 { 1.0 } else { 0.5 }).collect());
            let (mixed, kept_mixed, _) = time(&scene);
            if renderer.is_some() {
                eprintln!("{name} {path} at 0.5, last run: {stages}; half opaque keeps {kept_mixed} fragments");
            }
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            println!(
                "| {name} | {path} | {:.1} ({:.1}) | {:.1} ({:.1}) | {:.2} ({:.2}) | {} | {:.1} ({:.1}) | {:.2} ({:.2}) |",
                ms(opaque.0),
                ms(opaque.1),
                ms(blended.0),
                ms(blended.1),
                blended.0.as_secs_f64() / opaque.0.as_secs_f64(),
                blended.1.as_secs_f64() / opaque.1.as_secs_f64(),
                if renderer.is_some() {
                    kept_blended.to_string()
                } else {
                    "".into()
                },
                ms(mixed.0),
                ms(mixed.1),
                mixed.0.as_secs_f64() / opaque.0.as_secs_f64(),
                mixed.1.as_secs_f64() / opaque.1.as_secs_f64(),
            );
        }
    }
}
