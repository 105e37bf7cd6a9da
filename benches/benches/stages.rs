//! Criterion benchmarks of the pipeline's stages: generated meshes in; timings of scene build
//! (torus 1M), plain vs fast render (torus 100k), PNG encode (1000x1000) and binary VTK parse
//! (1M triangles, in memory) and VTK XML parse (the same mesh as .vtp, appended raw and ASCII)
//! out. Short by design: 10 samples, a few seconds each.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use meshshot_core::bench::{course_1e_options, TORUS_100K, TORUS_1M};
use meshshot_core::io::image::{encode_png, PngCompression, RgbImage};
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

fn bench_build_scene(c: &mut Criterion) {
    let mesh = TORUS_1M.make();
    let opts = course_1e_options(&mesh, 1000);
    c.bench_function("build_scene/torus_1m", |b| {
        b.iter(|| build_scene(black_box(&mesh), &opts).unwrap())
    });
}

fn bench_render(c: &mut Criterion) {
    let mesh = TORUS_100K.make();
    let scene = build_scene(&mesh, &course_1e_options(&mesh, 1000)).unwrap();
    let ro = RenderOptions::default();
    let mut g = c.benchmark_group("render/torus_100k");
    for (name, path) in [
        ("plain", RenderPath::Plain),
        ("fast_1", RenderPath::Fast { threads: 1 }),
        ("fast_all", RenderPath::Fast { threads: 0 }),
    ] {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| render(black_box(&scene), &ro, path))
        });
    }
    g.finish();
}

fn bench_png(c: &mut Criterion) {
    let mesh = TORUS_100K.make();
    let scene = build_scene(&mesh, &course_1e_options(&mesh, 1000)).unwrap();
    let fb = render(
        &scene,
        &RenderOptions::default(),
        RenderPath::Fast { threads: 0 },
    );
    let img = RgbImage::from_framebuffer(&fb);
    let mut g = c.benchmark_group("png_encode/1000x1000");
    for (name, comp) in [
        ("fast", PngCompression::Fast),
        ("default", PngCompression::Default),
    ] {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                let mut out = Vec::with_capacity(1 << 20);
                encode_png(black_box(&img), comp, &mut out).unwrap();
                out
            })
        });
    }
    g.finish();
}

fn bench_vtk_parse(c: &mut Criterion) {
    let bytes = meshshot_core::io::vtk_write::vtk_bytes(&TORUS_1M.make(), true);
    c.bench_function("vtk_parse/torus_1m_binary", |b| {
        b.iter(|| meshshot_core::io::vtk::parse_vtk(black_box(&bytes), "torus_1m").unwrap())
    });
}

fn bench_vtk_xml_parse(c: &mut Criterion) {
    let mesh = TORUS_1M.make();
    let mut g = c.benchmark_group("vtk_xml_parse/torus_1m");
    for (name, binary) in [("appended_raw", true), ("ascii", false)] {
        let bytes = meshshot_core::io::vtk_xml_write::vtp_bytes(&mesh, binary);
        let path = std::path::Path::new("torus_1m.vtp");
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| meshshot_core::io::vtk_xml::read_datasets(black_box(&bytes), path).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = stages;
    config = config();
    targets = bench_build_scene, bench_render, bench_png, bench_vtk_parse, bench_vtk_xml_parse
}
criterion_main!(stages);
