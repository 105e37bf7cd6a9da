//! Criterion benchmark of opacity: the torus 100k at 1000x1000 (the 2016 1E setup) in, the
//! render time at opacity 0.5 against opaque, plain and fast (1 thread and all), out. For the
//! 1M torus and the table in BENCHMARKS.md see `src/bin/blend_cost.rs`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use meshshot_core::bench::{course_1e_options, TORUS_100K};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::build_scene;
use std::hint::black_box;
use std::time::Duration;

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

fn bench_blend(c: &mut Criterion) {
    let mesh = TORUS_100K.make();
    let mut scene = build_scene(&mesh, &course_1e_options(&mesh, 1000)).unwrap();
    let ro = RenderOptions::default();
    let mut g = c.benchmark_group("blend/torus_100k");
    for opacity in [1.0, 0.5] {
        scene.opacity = (opacity < 1.0).then(|| vec![opacity; scene.primitives()]);
        for (name, path) in [
            ("plain", RenderPath::Plain),
            ("fast_1", RenderPath::Fast { threads: 1 }),
            ("fast_all", RenderPath::Fast { threads: 0 }),
        ] {
            let id = BenchmarkId::new(name, format!("opacity_{opacity}"));
            g.bench_function(id, |b| b.iter(|| render(black_box(&scene), &ro, path)));
        }
    }
    g.finish();
}

criterion_group! {
    name = blend;
    config = config();
    targets = bench_blend
}
criterion_main!(blend);
