//! Timing of the fast path on the standard workloads: a workload name in, ms per frame out.
//!
//! usage: cargo run --release --example fast_timing -- [torus10k|torus100k|torus1m|torus4m|
//!        torus1m4k|hf1m|all] [threads] [frames] [band_height] [--plain] [--check] [--mallopt] [--into]
//!
//! Prints, per workload, `build_scene`'s median and the fast render's median (`MIN=1`: minimum)
//! with its stages. `--check` also renders on the plain path and compares the bytes;
//! `--mallopt` makes glibc keep freed large blocks (no page faults after the first frame);
//! `--into` renders every frame into one reused framebuffer (otherwise each frame gets a new one);
//! `--portable` runs the portable code instead of the AVX2 copies.

use meshshot_core::course::{project_1e, Edition};
use meshshot_core::render::{
    render_plain, FastStats, RenderOptions, Renderer, RendererConfig, Simd,
};
use meshshot_core::scene::build_scene;
use std::time::Instant;

fn mesh_for(name: &str) -> (meshshot_core::Mesh, usize) {
    match name {
        "torus10k" => (meshshot_core::generate::torus(50), 1000),
        "torus100k" => (meshshot_core::generate::torus(158), 1000),
        "torus1m" => (meshshot_core::generate::torus(500), 1000),
        "torus4m" => (meshshot_core::generate::torus(1000), 1000),
        "torus1m4k" => (meshshot_core::generate::torus(500), 4000),
        "hf1m" => (meshshot_core::generate::height_field(708), 1000),
        other => panic!("unknown workload {other}"),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    if std::env::var_os("MIN").is_some() {
        return v[0];
    }
    v[v.len() / 2]
}

#[cfg(target_os = "linux")]
extern "C" {
    fn mallopt(param: i32, value: i32) -> i32;
}

/// `--mallopt`: glibc keeps freed large blocks for reuse instead of unmapping them (what a
/// binary can choose; a library should not), so frames after the first take no page faults.
#[cfg(target_os = "linux")]
fn keep_freed_memory() {
    const M_TRIM_THRESHOLD: i32 = -1;
    const M_MMAP_THRESHOLD: i32 = -3;
    // SAFETY: plain glibc calls with valid parameters.
    unsafe {
        mallopt(M_MMAP_THRESHOLD, 1 << 30);
        mallopt(M_TRIM_THRESHOLD, i32::MAX);
    }
}

#[cfg(not(target_os = "linux"))]
fn keep_freed_memory() {}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--mallopt") {
        keep_freed_memory();
    }
    let flags: Vec<&String> = args.iter().filter(|a| a.starts_with("--")).collect();
    let pos: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let which = pos.first().map_or("all", |s| s.as_str());
    let threads: usize = pos.get(1).map_or(0, |s| s.parse().unwrap());
    let frames: usize = pos.get(2).map_or(10, |s| s.parse().unwrap());
    let band: usize = pos.get(3).map_or(0, |s| s.parse().unwrap());
    let plain = flags.iter().any(|f| *f == "--plain");
    let check = flags.iter().any(|f| *f == "--check");
    let into = flags.iter().any(|f| *f == "--into");
    let simd = if flags.iter().any(|f| *f == "--portable") {
        Simd::Portable
    } else {
        Simd::Auto
    };
    let names: Vec<&str> = if which == "all" {
        vec![
            "torus10k",
            "torus100k",
            "torus1m",
            "torus4m",
            "torus1m4k",
            "hf1m",
        ]
    } else {
        vec![which]
    };
    let ropts = RenderOptions::default();
    for name in names {
        let (mut mesh, size) = mesh_for(name);
        // As `meshshot bench` does: x' = k x + 10 (k - 1) fills a size x size image.
        let k = size as f64 / 1000.0;
        if size != 1000 {
            for p in mesh.positions.make_f64_mut() {
                p[0] = k * p[0] + 10.0 * (k - 1.0);
                p[1] = k * p[1] + 10.0 * (k - 1.0);
            }
        }
        let mut sopts = project_1e(&mesh, Edition::E2016, 0, 1000);
        sopts.width = size;
        sopts.height = size;
        let mut builds = Vec::new();
        let mut scene = build_scene(&mesh, &sopts).unwrap();
        for _ in 0..frames.clamp(1, 5) {
            drop(scene);
            let t = Instant::now();
            scene = build_scene(&mesh, &sopts).unwrap();
            builds.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let build_ms = median(builds);
        let renderer = Renderer::new(RendererConfig {
            threads,
            band_height: band,
            simd,
        })
        .expect("starting the renderer");
        let mut times = Vec::new();
        let mut last = None;
        let mut reused = meshshot_core::Framebuffer::new(0, 0);
        for _ in 0..frames.max(1) {
            if into {
                times.push(renderer.render(&scene, &ropts, &mut reused));
            } else {
                let mut fb = meshshot_core::Framebuffer::new(0, 0);
                times.push(renderer.render(&scene, &ropts, &mut fb));
                last = Some(fb);
            }
        }
        let last = if into { Some(reused) } else { last };
        let fb = last.unwrap();
        let ms = |f: &dyn Fn(&FastStats) -> std::time::Duration| {
            median(times.iter().map(|s| f(s).as_secs_f64() * 1e3).collect())
        };
        let s = &times[0];
        println!(
            "{name}: tris {} build_scene {build_ms:.2} ms | fast total {:.2} ms (setup {:.2} raster {:.2} shade {:.2}) | minor faults {} | culled {} rasterized {} frags {} kept {} covered {}",
            scene.triangles.len(),
            ms(&|s| s.total),
            ms(&|s| s.setup),
            ms(&|s| s.raster),
            ms(&|s| s.shade),
            times.last().map_or(0, |s| s.minor_faults),
            s.triangles_culled,
            s.triangles_rasterized,
            s.fragments_tested,
            s.fragments_kept,
            fb.non_black(),
        );
        if plain || check {
            let t = Instant::now();
            let p = render_plain(&scene, &ropts);
            let pms = t.elapsed().as_secs_f64() * 1e3;
            let same = p.rgb == fb.rgb
                && p.depth
                    .iter()
                    .zip(&fb.depth)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            println!("{name}: plain {pms:.2} ms, identical: {same}");
        }
    }
}
