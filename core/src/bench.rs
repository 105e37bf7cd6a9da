//! Benchmarks: the standard workloads and a thread count in; per-stage median timings, a
//! table or JSON, and ratios against llvmpipe's figures (a `key=value` file) out.
//!
//! Every workload uses the 2016-edition 1E setup (orthographic, per-pixel Phong) on meshes made
//! in memory by [`crate::generate`] (the same meshes gen_mesh.py writes for the peer), except the
//! movie, which renders the course's 2021 1F geometry along the camera path.
//!
//! Timings are wall clock, the median over `repeat` timed runs after one untimed warm-up. A
//! frame is a frame of a sequence: scene setup ([`build_scene_into`]: projection, colour map,
//! normals, into the previous run's scene) plus rasterization (a kept [`Renderer`] into a kept
//! framebuffer); the mesh is already in memory, and after the warm-up no fresh memory is
//! touched. The whole-process workload starts from nothing: it reads a binary VTK file, builds
//! a fresh scene, renders on the fast path into a fresh framebuffer and encodes + writes the
//! PNG. The movie runs [`crate::movie::run_movie_reusing`], the `meshshot movie` path.

use crate::course::{self, Edition};
use crate::io::image::{write_framebuffer, PngCompression};
use crate::movie::{run_movie_reusing, FramePattern, MovieJob, NoProgress, Shard, Sink};
use crate::render::{render, RenderOptions, RenderPath, Renderer, RendererConfig};
use crate::scene::{build_scene, build_scene_into, Scene, SceneOptions};
use crate::Mesh;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A benchmark step that failed: what was being done, and why.
#[derive(Debug, thiserror::Error)]
#[error("{what}")]
pub struct BenchError {
    what: String,
    #[source]
    source: Box<dyn std::error::Error + Send + Sync>,
}

/// The result of a benchmark step.
pub type BenchResultOf<T> = Result<T, BenchError>;

/// Names the step of a fallible call (the library's `anyhow::Context`).
trait StepContext<T> {
    fn ctx(self, what: impl FnOnce() -> String) -> BenchResultOf<T>;
}

impl<T, E: std::error::Error + Send + Sync + 'static> StepContext<T> for Result<T, E> {
    fn ctx(self, what: impl FnOnce() -> String) -> BenchResultOf<T> {
        self.map_err(|e| BenchError {
            what: what(),
            source: Box::new(e),
        })
    }
}

/// A procedural benchmark mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshSpec {
    /// gen_mesh.py's tilted torus with tube resolution `nv` (`4 nv²` triangles).
    Torus(usize),
    /// gen_mesh.py's height field on an `n` x `n` grid (`2 (n-1)²` triangles).
    HeightField(usize),
}

impl MeshSpec {
    /// Makes the mesh (the same points and triangles as gen_mesh.py's).
    pub fn make(self) -> Mesh {
        match self {
            MeshSpec::Torus(nv) => crate::generate::torus(nv),
            MeshSpec::HeightField(n) => crate::generate::height_field(n),
        }
    }
}

/// The torus with 1M triangles (gen_mesh.py's "1m").
pub const TORUS_1M: MeshSpec = MeshSpec::Torus(500);
/// The torus with 100k triangles (99,856; gen_mesh.py's "100k").
pub const TORUS_100K: MeshSpec = MeshSpec::Torus(158);

/// What a workload does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WorkloadKind {
    /// Scene setup + render of one frame, the mesh in memory.
    Frame {
        /// The mesh, made (and scaled with [`scale_for_size`]) before timing.
        mesh: MeshSpec,
        /// Image width and height in pixels (square).
        size: usize,
    },
    /// Read a binary VTK file (written to a temporary folder first, untimed), build the scene,
    /// render, encode and write the PNG: each stage timed.
    WholeProcess {
        /// The mesh written to the VTK file (scaled with [`scale_for_size`] first).
        mesh: MeshSpec,
        /// Image width and height in pixels (square).
        size: usize,
    },
    /// `frames` frames of 1F (2021 edition) of the mesh at `path`, frame `i` at camera step
    /// `i * 1000 / frames` of 1000, rendered in parallel, one frame per worker; with `encode`,
    /// each frame is also encoded (fast PNG) and written to a temporary folder.
    Movie {
        /// The mesh file (the course's `proj1f_geometry.vtk`), read before timing.
        path: PathBuf,
        /// Frames per run, spread evenly over the 1000-step camera path.
        frames: usize,
        /// Also encode each frame as PNG and write it (timed).
        encode: bool,
    },
}

/// A named benchmark.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Workload {
    /// The row's label (`torus 1M`), matched by [`matches_filter`].
    pub name: String,
    /// Its key in scripts/bench_peer.sh's figures file (`<key>.frame_s`, `<key>.process_s`).
    pub peer_key: Option<&'static str>,
    /// What it runs.
    pub kind: WorkloadKind,
}

/// The standard workloads, in table order; the movies only when `refdata` (the folder that
/// `MESHSHOT_REFDATA` names) is given.
pub fn standard_workloads(refdata: Option<&Path>) -> Vec<Workload> {
    let frame = |name: &str, key, mesh, size| Workload {
        name: name.into(),
        peer_key: Some(key),
        kind: WorkloadKind::Frame { mesh, size },
    };
    let mut w = vec![
        frame("torus 10k", "torus_10k", MeshSpec::Torus(50), 1000),
        frame("torus 100k", "torus_100k", TORUS_100K, 1000),
        frame("torus 1M", "torus_1m", TORUS_1M, 1000),
        frame("torus 4M", "torus_4m", MeshSpec::Torus(1000), 1000),
        frame("torus 1M 4000x4000", "torus_1m_4000", TORUS_1M, 4000),
        frame(
            "heightfield 1M",
            "heightfield_1m",
            MeshSpec::HeightField(708),
            1000,
        ),
        Workload {
            name: "whole process torus 1M".into(),
            peer_key: Some("torus_1m"),
            kind: WorkloadKind::WholeProcess {
                mesh: TORUS_1M,
                size: 1000,
            },
        },
    ];
    if let Some(dir) = refdata {
        let path = dir.join("2021").join("proj1f_geometry.vtk");
        for encode in [false, true] {
            w.push(Workload {
                name: format!("movie 1F 100 frames{}", if encode { " +png" } else { "" }),
                peer_key: None,
                kind: WorkloadKind::Movie {
                    path: path.clone(),
                    frames: 100,
                    encode,
                },
            });
        }
    }
    w
}

/// Whether `name` passes the `--only` filters: none given, or any filter is a case-insensitive
/// substring of it (a filter starting with `=` must match the whole name).
pub fn matches_filter(name: &str, filters: &[String]) -> bool {
    let name = name.to_lowercase();
    filters.is_empty()
        || filters.iter().any(|f| {
            let f = f.to_lowercase();
            match f.strip_prefix('=') {
                Some(exact) => name == exact,
                None => name.contains(&f),
            }
        })
}

/// The 2016-edition 1E options (orthographic, per-pixel Phong) at `size` x `size`.
///
/// The course's mapping is fixed at 50 pixels per unit (`[-10, 10]` onto 1000 pixels). For other
/// sizes use [`scale_for_size`] on the mesh first, so that the same mapping spans the image, as
/// the peer maps `[-10, 10]` onto any size.
pub fn course_1e_options(mesh: &Mesh, size: usize) -> SceneOptions {
    let mut opts = course::project_1e(mesh, Edition::E2016, 0, 1000);
    opts.width = size;
    opts.height = size;
    opts
}

/// Rescales x and y so that the course's 1E mapping `X = (x + 10) * 50` sends `[-10, 10]` onto
/// `[0, size]`: `x' = k x + 10 (k - 1)` with `k = size / 1000`. A no-op at 1000.
pub fn scale_for_size(mesh: &mut Mesh, size: usize) {
    if size == 1000 {
        return;
    }
    let k = size as f64 / 1000.0;
    for p in mesh.positions.make_f64_mut() {
        p[0] = k * p[0] + 10.0 * (k - 1.0);
        p[1] = k * p[1] + 10.0 * (k - 1.0);
    }
}

/// How the benchmarks run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BenchOptions {
    /// Worker threads (0 = all cores): the fast renderer's count and the size of the pool that
    /// everything runs in.
    pub threads: usize,
    /// Timed runs per workload (at least 1), after one untimed warm-up.
    pub repeat: usize,
}

/// One workload's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchResult {
    /// The workload's name.
    pub name: String,
    /// The workload's key in the peer's figures file, if it has one.
    pub peer_key: Option<&'static str>,
    /// Triangles in the mesh (per frame).
    pub triangles: usize,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels (every workload is square: equal to `width`).
    pub height: usize,
    /// Frames per run (1, or the movie's frame count).
    pub frames: usize,
    /// Worker threads actually used.
    pub threads: usize,
    /// Timed runs.
    pub runs: usize,
    /// Median wall time of a run.
    pub total: Duration,
    /// Fastest run's wall time (a noise-robust figure on a shared machine).
    pub fastest: Duration,
    /// The 1-minute load average when the workload started (`/proc/loadavg`; `None` elsewhere).
    pub load_before: Option<f64>,
    /// Median of each stage, in order (for a movie: the mean per frame on its worker).
    pub stages: Vec<(&'static str, Duration)>,
    /// Pixels that are not background in the warm-up's image (the last frame for a movie).
    pub covered_px: usize,
    /// Untimed preparation (making the mesh, writing the VTK file, reading the movie's mesh).
    pub setup: Duration,
}

impl BenchResult {
    /// Wall time per frame.
    pub fn frame_time(&self) -> Duration {
        self.total / self.frames.max(1) as u32
    }

    /// The fastest run's wall time per frame.
    pub fn fastest_frame_time(&self) -> Duration {
        self.fastest / self.frames.max(1) as u32
    }

    /// The median of a stage, zero if the workload has no such stage.
    pub fn stage(&self, name: &str) -> Duration {
        self.stages
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(Duration::ZERO, |s| s.1)
    }

    /// Triangles per second of wall time.
    pub fn triangles_per_s(&self) -> f64 {
        (self.triangles * self.frames) as f64 / self.total.as_secs_f64()
    }

    /// Image pixels per second of wall time.
    pub fn pixels_per_s(&self) -> f64 {
        (self.width * self.height * self.frames) as f64 / self.total.as_secs_f64()
    }
}

/// The median of some durations (the mean of the middle two for an even count).
pub fn median(mut v: Vec<Duration>) -> Duration {
    assert!(!v.is_empty(), "median of nothing");
    v.sort_unstable();
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2
    }
}

/// One timed run: each stage's time, the run's wall time and the covered pixels.
struct Sample {
    stages: Vec<(&'static str, Duration)>,
    total: Duration,
    covered_px: Option<usize>,
}

/// One run of a prepared workload (`true`: also count the covered pixels, untimed).
type RunFn = Box<dyn FnMut(bool) -> BenchResultOf<Sample>>;

/// Times `f` once, returning its value and the elapsed time.
fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let t = Instant::now();
    let v = f();
    (v, t.elapsed())
}

/// A folder for temporary files, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> BenchResultOf<TempDir> {
        let p = std::env::temp_dir().join(format!("meshshot-bench-{}-{tag}", std::process::id()));
        std::fs::create_dir_all(&p).ctx(|| format!("creating {}", p.display()))?;
        Ok(TempDir(p))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs one workload: a warm-up, then `repeat` timed runs, inside a pool of `threads` workers.
pub fn run_workload(w: &Workload, opts: &BenchOptions) -> BenchResultOf<BenchResult> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if opts.threads > 0 {
        pool = pool.num_threads(opts.threads);
    }
    let pool = pool
        .build()
        .ctx(|| "building the thread pool".to_string())?;
    pool.install(|| run_in_pool(w, opts))
}

fn run_in_pool(w: &Workload, opts: &BenchOptions) -> BenchResultOf<BenchResult> {
    let threads = rayon::current_num_threads();
    let load_before = load_average();
    let path = RenderPath::Fast {
        threads: opts.threads,
    };
    let repeat = opts.repeat.max(1);
    let setup_start = Instant::now();
    // Prepare, then a closure doing one run.
    let (triangles, width, frames, mut run): (usize, usize, usize, RunFn);
    let _tmp: Option<TempDir>;
    match &w.kind {
        WorkloadKind::Frame { mesh, size } => {
            let mut m = mesh.make();
            scale_for_size(&mut m, *size);
            let so = course_1e_options(&m, *size);
            (triangles, width, frames) = (m.triangles.len(), *size, 1);
            _tmp = None;
            // What a frame sequence keeps: the scene, the renderer (its pools) and the
            // framebuffer. The renderer works in this pool (`threads: 0`).
            let renderer = Renderer::new(RendererConfig::default())
                .ctx(|| "starting the renderer".to_string())?;
            let mut scene = Scene::default();
            let mut fb = crate::Framebuffer::new(0, 0);
            run = Box::new(move |count: bool| -> BenchResultOf<Sample> {
                let t0 = Instant::now();
                let (built, t_scene) = timed(|| build_scene_into(&mut scene, &m, &so));
                built.ctx(|| "building the scene".to_string())?;
                let ((), t_render) = timed(|| {
                    renderer.render(&scene, &RenderOptions::default(), &mut fb);
                });
                let total = t0.elapsed();
                Ok(Sample {
                    stages: vec![("scene", t_scene), ("render", t_render)],
                    total,
                    covered_px: count.then(|| fb.non_black()),
                })
            });
        }
        WorkloadKind::WholeProcess { mesh, size } => {
            let mut m = mesh.make();
            scale_for_size(&mut m, *size);
            (triangles, width, frames) = (m.triangles.len(), *size, 1);
            let tmp = TempDir::new("whole")?;
            let vtk = tmp.0.join("mesh_binary.vtk");
            crate::io::vtk_write::write_vtk(&m, &vtk, true)
                .ctx(|| format!("writing {}", vtk.display()))?;
            drop(m);
            let png = tmp.0.join("out.png");
            let size = *size;
            _tmp = Some(tmp);
            run = Box::new(move |count: bool| -> BenchResultOf<Sample> {
                let t0 = Instant::now();
                let (mesh, t_read) = timed(|| crate::io::read_mesh(&vtk));
                let mesh = mesh.ctx(|| format!("reading {}", vtk.display()))?;
                let (scene, t_scene) =
                    timed(|| build_scene(&mesh, &course_1e_options(&mesh, size)));
                let scene = scene.ctx(|| "building the scene".to_string())?;
                let (fb, t_render) = timed(|| render(&scene, &RenderOptions::default(), path));
                let (res, t_png) = timed(|| write_framebuffer(&fb, &png, PngCompression::Fast));
                res.ctx(|| format!("writing {}", png.display()))?;
                let total = t0.elapsed();
                Ok(Sample {
                    stages: vec![
                        ("read", t_read),
                        ("scene", t_scene),
                        ("render", t_render),
                        ("png", t_png),
                    ],
                    total,
                    covered_px: count.then(|| fb.non_black()),
                })
            });
        }
        WorkloadKind::Movie {
            path: mesh_path,
            frames: n,
            encode,
        } => {
            let mesh = crate::io::read_mesh(mesh_path)
                .ctx(|| format!("reading {}", mesh_path.display()))?;
            let so0 = course::project_1f(&mesh, Edition::E2021, 0, 1000);
            (triangles, width, frames) = (mesh.triangles.len(), so0.width, *n);
            let tmp = TempDir::new("movie")?;
            let dir = tmp.0.clone();
            _tmp = Some(tmp);
            let (n, encode) = (*n, *encode);
            run = Box::new(move |count: bool| -> BenchResultOf<Sample> {
                movie_run(&mesh, n, encode.then_some(dir.as_path()), count)
            });
        }
    }
    let setup = setup_start.elapsed();

    let warm = run(true)?;
    let mut samples = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        samples.push(run(false)?);
    }
    let stage_names: Vec<&'static str> = warm.stages.iter().map(|s| s.0).collect();
    let stages = stage_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            (
                *name,
                median(samples.iter().map(|s| s.stages[i].1).collect()),
            )
        })
        .collect();
    Ok(BenchResult {
        name: w.name.clone(),
        peer_key: w.peer_key,
        triangles,
        width,
        height: width,
        frames,
        threads,
        runs: repeat,
        total: median(samples.iter().map(|s| s.total).collect()),
        fastest: samples.iter().map(|s| s.total).min().unwrap_or_default(),
        load_before,
        stages,
        covered_px: warm.covered_px.unwrap_or(0),
        setup,
    })
}

/// The 1-minute load average, where the system reports one.
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// One run of the movie through [`run_movie_reusing`] (what `meshshot movie` runs): frames
/// `k * step` of the 1000-frame camera path for `k` in `0..frames` (`step = 1000 / frames`; the
/// job's shard 0 of `step`), one frame per worker of the current pool, each rendered with one
/// thread; PNG frame files into `png_dir` when given, else discarded. Stages are means per
/// frame on its worker.
fn movie_run(
    mesh: &Mesh,
    frames: usize,
    png_dir: Option<&Path>,
    count: bool,
) -> BenchResultOf<Sample> {
    let frames = frames.clamp(1, 1000);
    let step = 1000 / frames;
    let sink = match png_dir {
        Some(dir) => Sink::Sequence {
            dir: dir.to_path_buf(),
            pattern: FramePattern::parse("frame%04d.png").ctx(|| "the pattern".to_string())?,
        },
        None => Sink::Discard,
    };
    let mut job = MovieJob::new(1000, sink);
    job.last = (step * frames - 1) as i64;
    job.shard = Some(Shard {
        index: 0,
        count: step as i64,
    });
    job.threads = rayon::current_num_threads();
    let report = run_movie_reusing(
        &job,
        |i, scene| {
            let so = course::project_1f(mesh, Edition::E2021, i, 1000);
            build_scene_into(scene, mesh, &so).map(|()| RenderOptions::default())
        },
        &NoProgress,
    )
    .ctx(|| "making the movie".to_string())?;
    let total = report.wall;
    let n = report.rendered.max(1) as u32;
    let mut stages = vec![("scene", report.scene / n), ("render", report.render / n)];
    if png_dir.is_some() {
        stages.push(("png", report.encode / n));
    }
    let covered_px = if count {
        let so = course::project_1f(mesh, Edition::E2021, 0, 1000);
        let scene = build_scene(mesh, &so).ctx(|| "building the scene".to_string())?;
        Some(
            render(
                &scene,
                &RenderOptions::default(),
                RenderPath::Fast { threads: 1 },
            )
            .non_black(),
        )
    } else {
        None
    };
    Ok(Sample {
        stages,
        total,
        covered_px,
    })
}

/// llvmpipe's figures: scripts/bench_peer.sh's `key=value` lines (`#` starts a comment).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PeerFigures {
    /// Each `key=value` line, both sides trimmed, the value not yet parsed (a repeated key keeps
    /// its last value).
    pub values: BTreeMap<String, String>,
}

impl PeerFigures {
    /// Parses the file's text; lines without `=` are ignored.
    pub fn parse(text: &str) -> PeerFigures {
        let values = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.starts_with('#'))
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
            .collect();
        PeerFigures { values }
    }

    /// A numeric figure.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.values.get(key)?.parse().ok()
    }

    /// llvmpipe's seconds for a result: `process_s` for the whole process, else `frame_s`; at
    /// one thread, the single-core figures (`<key>_1core.*`), else the 2-thread ones.
    pub fn seconds_for(&self, r: &BenchResult) -> Option<f64> {
        self.figure_for(r, "process_s", "frame_s")
    }

    /// llvmpipe's fastest run for a result (`process_min_s` / `frame_min_s`).
    pub fn fastest_for(&self, r: &BenchResult) -> Option<f64> {
        self.figure_for(r, "process_min_s", "frame_min_s")
    }

    fn figure_for(&self, r: &BenchResult, process: &str, frame: &str) -> Option<f64> {
        let key = r.peer_key?;
        let figure = if r.stages.iter().any(|s| s.0 == "read") {
            process
        } else {
            frame
        };
        if r.threads == 1 {
            self.get(&format!("{key}_1core.{figure}"))
        } else {
            self.get(&format!("{key}.{figure}"))
        }
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The results as a text table, with llvmpipe's time and the ratio llvmpipe / meshshot when
/// `peer` is given, and a line per multi-stage workload.
pub fn format_table(results: &[BenchResult], peer: Option<&PeerFigures>) -> String {
    let mut s = String::new();
    if let Some(r) = results.first() {
        let _ = writeln!(
            s,
            "meshshot bench: {} thread{}, median of {} run{} after 1 warm-up, fast path{}",
            r.threads,
            if r.threads == 1 { "" } else { "s" },
            r.runs,
            if r.runs == 1 { "" } else { "s" },
            r.load_before
                .map(|l| format!("; load average {l:.2} at the start (other work slows runs)"))
                .unwrap_or_default()
        );
    }
    let _ = write!(
        s,
        "{:<26} {:>9} {:>10} {:>9} {:>9} {:>9} {:>8} {:>8}",
        "workload", "tris", "size", "frame ms", "scene ms", "render ms", "Mtri/s", "Mpx/s"
    );
    if peer.is_some() {
        let _ = write!(s, " {:>11} {:>7}", "llvmpipe ms", "ratio");
    }
    s.push('\n');
    for r in results {
        let _ = write!(
            s,
            "{:<26} {:>9} {:>10} {:>9.2} {:>9.2} {:>9.2} {:>8.1} {:>8.1}",
            r.name,
            r.triangles,
            format!("{}x{}", r.width, r.height),
            ms(r.frame_time()),
            ms(r.stage("scene")),
            ms(r.stage("render")),
            r.triangles_per_s() / 1e6,
            r.pixels_per_s() / 1e6,
        );
        if let Some(p) = peer {
            match p.seconds_for(r) {
                Some(t) => {
                    let ratio = t / r.frame_time().as_secs_f64();
                    let _ = write!(s, " {:>11.2} {:>6.2}x", t * 1e3, ratio);
                }
                None => {
                    let _ = write!(s, " {:>11} {:>7}", "-", "-");
                }
            }
        }
        s.push('\n');
    }
    for r in results
        .iter()
        .filter(|r| r.stages.len() > 2 || r.frames > 1)
    {
        let parts: Vec<String> = r
            .stages
            .iter()
            .map(|(n, d)| format!("{n} {:.2}", ms(*d)))
            .collect();
        let _ = writeln!(
            s,
            "  {}: {} ms{}",
            r.name,
            parts.join(" + "),
            if r.frames > 1 {
                format!(
                    " per frame on its worker; {:.1} frames/s",
                    r.frames as f64 / r.total.as_secs_f64()
                )
            } else {
                format!(" = {:.2} ms", ms(r.total))
            }
        );
    }
    s.push_str(
        "frame = scene (projection, colours, normals) + render (raster + Phong), mesh in memory; \
         Mpx/s counts image pixels; a movie's frame ms is its wall time / frames, its scene and \
         render the mean per frame on its worker.\n",
    );
    if peer.is_some() {
        s.push_str(
            "llvmpipe: frame_s (clear + draw + readback; LP_NUM_THREADS=2, or one pinned core at \
             --threads 1); whole process: the peer's whole python process with PNG. \
             ratio = llvmpipe / meshshot (> 1: meshshot is faster).\n",
        );
    }
    s
}

/// The results as a Markdown table for BENCHMARKS.md: meshshot's median frame and its stages,
/// llvmpipe's median, the ratio llvmpipe / meshshot of the medians and of the fastest runs.
pub fn format_markdown(results: &[BenchResult], peer: Option<&PeerFigures>) -> String {
    let mut s = String::from(
        "| workload | triangles | size | threads | meshshot ms | stages ms | llvmpipe ms | \
         ratio | ratio, fastest runs |\n|---|---:|---|---:|---:|---|---:|---:|---:|\n",
    );
    for r in results {
        let stages: Vec<String> = r
            .stages
            .iter()
            .map(|(n, d)| format!("{n} {:.1}", ms(*d)))
            .collect();
        let median = peer.and_then(|p| p.seconds_for(r));
        let fastest = peer.and_then(|p| p.fastest_for(r));
        let _ = writeln!(
            s,
            "| {} | {} | {}x{} | {} | {:.1} | {} | {} | {} | {} |",
            r.name,
            r.triangles,
            r.width,
            r.height,
            r.threads,
            ms(r.frame_time()),
            stages.join(" + "),
            median.map_or("-".into(), |t| format!("{:.1}", t * 1e3)),
            median.map_or("-".into(), |t| format!(
                "{:.2}x",
                t / r.frame_time().as_secs_f64()
            )),
            fastest.map_or("-".into(), |t| format!(
                "{:.2}x",
                t / r.fastest_frame_time().as_secs_f64()
            )),
        );
    }
    s
}

fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// The results as a JSON array (times in seconds).
pub fn format_json(results: &[BenchResult], peer: Option<&PeerFigures>) -> String {
    let mut s = String::from("[\n");
    for (i, r) in results.iter().enumerate() {
        let stages: Vec<String> = r
            .stages
            .iter()
            .map(|(n, d)| format!("{}: {:.6}", json_str(n), d.as_secs_f64()))
            .collect();
        let _ = write!(
            s,
            "  {{\"workload\": {}, \"triangles\": {}, \"width\": {}, \"height\": {}, \
             \"frames\": {}, \"threads\": {}, \"runs\": {}, \"total_s\": {:.6}, \
             \"frame_s\": {:.6}, \"fastest_frame_s\": {:.6}, \"stages_s\": {{{}}}, \
             \"triangles_per_s\": {:.0}, \"pixels_per_s\": {:.0}, \"covered_px\": {}, \
             \"setup_s\": {:.6}, \"load_before\": {}",
            json_str(&r.name),
            r.triangles,
            r.width,
            r.height,
            r.frames,
            r.threads,
            r.runs,
            r.total.as_secs_f64(),
            r.frame_time().as_secs_f64(),
            r.fastest_frame_time().as_secs_f64(),
            stages.join(", "),
            r.triangles_per_s(),
            r.pixels_per_s(),
            r.covered_px,
            r.setup.as_secs_f64(),
            r.load_before
                .map_or_else(|| "null".to_string(), |l| format!("{l:.2}")),
        );
        if let Some(t) = peer.and_then(|p| p.seconds_for(r)) {
            let _ = write!(
                s,
                ", \"llvmpipe_s\": {t:.6}, \"ratio\": {:.4}",
                t / r.frame_time().as_secs_f64()
            );
        }
        if let Some(t) = peer.and_then(|p| p.fastest_for(r)) {
            let _ = write!(
                s,
                ", \"llvmpipe_fastest_s\": {t:.6}, \"ratio_fastest\": {:.4}",
                t / r.fastest_frame_time().as_secs_f64()
            );
        }
        s.push('}');
        if i + 1 < results.len() {
            s.push(',');
        }
        s.push('\n');
    }
    s.push_str("]\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(name: &str, key: Option<&'static str>, threads: usize, read: bool) -> BenchResult {
        let mut stages = vec![
            ("scene", Duration::from_millis(2)),
            ("render", Duration::from_millis(8)),
        ];
        if read {
            stages.insert(0, ("read", Duration::from_millis(5)));
        }
        BenchResult {
            name: name.into(),
            peer_key: key,
            triangles: 1000,
            width: 100,
            height: 100,
            frames: 1,
            threads,
            runs: 3,
            total: Duration::from_millis(10),
            fastest: Duration::from_millis(9),
            load_before: Some(1.5),
            stages,
            covered_px: 10,
            setup: Duration::ZERO,
        }
    }

    #[test]
    fn median_odd_and_even() {
        let d = Duration::from_millis;
        assert_eq!(median(vec![d(3), d(1), d(2)]), d(2));
        assert_eq!(
            median(vec![d(4), d(1), d(2), d(3)]),
            Duration::from_micros(2500)
        );
    }

    #[test]
    fn filters() {
        let f = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert!(matches_filter("torus 10k", &[]));
        assert!(matches_filter("torus 10k", &f(&["TORUS 10K"])));
        assert!(!matches_filter("torus 100k", &f(&["torus 10k"])));
        assert!(matches_filter("torus 1M 4000x4000", &f(&["torus 1m"])));
        assert!(!matches_filter("torus 1M 4000x4000", &f(&["=torus 1m"])));
        assert!(matches_filter("torus 1M", &f(&["x", "=torus 1m"])));
    }

    #[test]
    fn workloads_and_keys() {
        let w = standard_workloads(None);
        assert_eq!(w.len(), 7);
        assert!(standard_workloads(Some(Path::new("/r"))).len() == 9);
        let names: Vec<&str> = w.iter().map(|w| w.name.as_str()).collect();
        assert!(names.contains(&"torus 10k") && names.contains(&"heightfield 1M"));
    }

    #[test]
    fn scaling_maps_the_square_onto_the_image() {
        let mut m = crate::generate::torus(3);
        m.positions.make_f64_mut()[0] = [-10.0, 10.0, 1.0];
        scale_for_size(&mut m, 4000);
        let p = m.positions.get(0);
        assert_eq!([(p[0] + 10.0) * 50.0, (p[1] + 10.0) * 50.0], [0.0, 4000.0]);
        assert_eq!(p[2], 1.0);
    }

    #[test]
    fn peer_figures_and_ratio() {
        let p = PeerFigures::parse(
            "# comment\ndate=x\ntorus_1m.frame_s=0.020\ntorus_1m.process_s=0.5\n\
             torus_1m_1core.frame_s=0.040\ntorus_1m.process_min_s=0.45\nrenderer=llvmpipe (LLVM, 256 bits)\n",
        );
        assert_eq!(p.get("torus_1m.frame_s"), Some(0.02));
        assert_eq!(p.values["renderer"], "llvmpipe (LLVM, 256 bits)");
        assert_eq!(
            p.seconds_for(&result("torus 1M", Some("torus_1m"), 2, false)),
            Some(0.02)
        );
        assert_eq!(
            p.seconds_for(&result("torus 1M", Some("torus_1m"), 1, false)),
            Some(0.04)
        );
        assert_eq!(
            p.seconds_for(&result("whole", Some("torus_1m"), 2, true)),
            Some(0.5)
        );
        assert_eq!(p.seconds_for(&result("movie", None, 2, false)), None);
        let t = format_table(&[result("torus 1M", Some("torus_1m"), 2, false)], Some(&p));
        assert!(t.contains("torus 1M"), "{t}");
        assert!(t.contains("2.00x"), "{t}");
        let m = format_markdown(&[result("torus 1M", Some("torus_1m"), 2, false)], Some(&p));
        assert!(m.contains("| torus 1M | 1000 | 100x100 | 2 | 10.0 | scene 2.0 + render 8.0 | 20.0 | 2.00x | - |"), "{m}");
        let j = format_json(&[result("a\"b", Some("torus_1m"), 2, true)], Some(&p));
        assert!(j.contains("\"a\\\"b\""), "{j}");
        assert!(j.contains("\"read\": 0.005000"), "{j}");
        assert!(j.contains("\"fastest_frame_s\": 0.009000"), "{j}");
        assert!(j.contains("\"load_before\": 1.50"), "{j}");
        assert!(j.contains("\"ratio_fastest\": 50.0000"), "{j}");
    }
}
