//! The fast path: a [`Scene`] and [`RenderOptions`] in, the plain path's [`Framebuffer`] (the
//! same colour bytes and depth bits) out, from bands of rows rendered in parallel, visibility
//! first and one shade per covered pixel.
//!
//! # The stages
//! - **Points** (parallel): every point reduced to x, y, z and the integer bounds of its rows
//!   and columns (`FrontPt`); a point with a non-finite value, a huge coordinate or a y within
//!   1e-5 of an integer is marked so that its triangles take the exact path.
//! - **Front end** (parallel over chunks of triangles): the row range `ceil441(y_lo) ..=
//!   floor441(y_hi)` and a column range that holds every span come from integer min/max of the
//!   corners' bounds, so most empty triangles cost no division. The others are sorted by y with
//!   `sort_by_y`'s swaps and, when at most `SMALL_ROWS` rows tall, scan-converted right there
//!   with the plain path's formulas (the same `t`s, the same edge choice, `clipped_range`) into
//!   records holding x and z only: a `Frag` for a one-column span (its z computed), a `Span`
//!   otherwise. Taller triangles go as a `BigTri` to every band they cross. Triangles with a
//!   marked corner are read through [`Scene::triangle`] and checked like the plain path checks
//!   them.
//! - **Pass 1** (parallel over bands, dynamically scheduled): every record's fragments get the
//!   plain path's z and are depth-tested into the band's depth buffer, keeping the id of the
//!   winning triangle.
//! - **Pass 2** (the same band, right after, while its buffers are in cache): every covered
//!   pixel re-derives its winning fragment's attributes exactly as the plain path does
//!   (`row_intercepts` on the winner, then `a + t (b - a)` with the same `t`), for the slots the
//!   shader reads, and calls the scene's one shading function, [`PixelShader::color_of`].
//!   Neighbouring pixels of a row won by the same triangle share the row's two ends.
//!
//! # Why the order of fragments does not matter
//! With the depth test, the plain path keeps a fragment when `z >= zbuf`, so the depth buffer is
//! the running maximum and the final pixel is the *last* fragment whose z equals the maximum
//! (fragments with NaN z or z below -1 never pass). That is the largest `(z, triangle index)`
//! in lexicographic order, an order-free reduction: a fragment wins over the stored one when
//! `z > zbuf || (z == zbuf && id > idbuf)`. Without the depth test the largest index wins. So
//! a band may apply its records in any order (it applies them chunk by chunk, kind by kind).
//!
//! # Exactness of the shortcuts
//! Every value that decides a pixel is computed by the plain path's expression in `f64`, in its
//! order; vector lanes (AVX2, chosen at run time, or the compiler's) do the same IEEE
//! operations per lane, and `ceil`/`floor` compile to `roundsd`/`roundpd`. The integer column
//! cull is conservative: with every row inside the triangle's y range, each intercept lies within
//! the corners' x range up to a few ulps, covered by `MARGIN`. `tests/fast_path.rs` renders
//! random scenes on both paths, at several thread counts and band heights, with the AVX2 and the
//! portable code.
//!
//! # What is kept between frames
//! The point array and the record lists are pooled (page faults on fresh memory cost about
//! 2 µs per 4 KB page on the machines measured, more than filling the lists), and each worker
//! keeps its band scratch. The framebuffer itself is new for every call.

use std::cell::RefCell;
use std::mem::MaybeUninit;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::plain::{clipped_range, sort3_by_y};
use super::{Attrs, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z, N_ATTRS};
use crate::render::RenderOptions;
use crate::scene::{PixelShader, Scene};
use crate::Framebuffer;

/// How the fast path splits the work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FastConfig {
    /// Worker threads; 0 = the current rayon pool (all cores by default), 1 = the calling
    /// thread only.
    pub threads: usize,
    /// Rows per band; 0 = chosen from the image size.
    pub band_height: usize,
}

/// What one fast render did and where its time went.
///
/// `setup` and `total` are wall-clock; `raster` and `shade` are summed over the workers (busy
/// time), since every band runs pass 1 and pass 2 back to back while its buffers are in cache;
/// `bands` is the wall-clock of that band phase.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FastStats {
    /// Front end: triangle setup, culling, scan conversion of small triangles, binning.
    pub setup: Duration,
    /// Pass 1: fragments' z and the depth test (summed over workers).
    pub raster: Duration,
    /// Pass 2: attributes of the winning fragment and the shading function (summed over workers).
    pub shade: Duration,
    /// Wall-clock of the band phase (pass 1 and pass 2 of every band).
    pub bands: Duration,
    /// The whole call, the framebuffer's allocation included.
    pub total: Duration,
    /// Workers used.
    pub threads: usize,
    /// Rows per band used.
    pub band_height: usize,
    /// `scene.triangles.len()`.
    pub triangles_input: usize,
    /// Triangles that produced no fragment: non-finite, degenerate (no height), off-screen, or
    /// covering no pixel centre.
    pub triangles_culled: usize,
    /// Of the culled, those skipped for a non-finite coordinate or attribute.
    pub triangles_nonfinite: usize,
    /// Triangles that produced at least one fragment.
    pub triangles_rasterized: usize,
    /// Fragments generated and depth-tested (the plain path's number of fragments).
    pub fragments_tested: u64,
    /// Fragments that are visible in the final image (covered pixels). The plain path may write
    /// more than these (a pixel can be overwritten); which of those writes happen depends on the
    /// order, the final winners do not.
    pub fragments_kept: u64,
}

/// Renders `scene` with `threads` workers (0 = all cores); byte-identical to the plain path.
pub fn render_fast(scene: &Scene, opts: &RenderOptions, threads: usize) -> Framebuffer {
    render_fast_with(
        scene,
        opts,
        FastConfig {
            threads,
            band_height: 0,
        },
    )
}

/// [`render_fast`] with an explicit configuration (band height for tests and tuning).
pub fn render_fast_with(scene: &Scene, opts: &RenderOptions, cfg: FastConfig) -> Framebuffer {
    render_fast_with_stats(scene, opts, cfg).0
}

/// [`render_fast_with`], also returning where the time went and what was culled.
pub fn render_fast_with_stats(
    scene: &Scene,
    opts: &RenderOptions,
    cfg: FastConfig,
) -> (Framebuffer, FastStats) {
    let mut fb = Framebuffer {
        width: 0,
        height: 0,
        rgb: Vec::new(),
        depth: Vec::new(),
    };
    let stats = render_fast_into(scene, opts, cfg, &mut fb);
    (fb, stats)
}

/// [`render_fast_with_stats`] into an existing framebuffer, resized to the scene and fully
/// overwritten; its memory is reused. For frame sequences: a fresh 4000x4000 framebuffer costs
/// about 50 ms of page faults on the machines measured, whatever the thread count.
pub fn render_fast_into(
    scene: &Scene,
    opts: &RenderOptions,
    cfg: FastConfig,
    fb: &mut Framebuffer,
) -> FastStats {
    let t0 = Instant::now();
    let (w, h) = (scene.width, scene.height);
    // Uninitialised: every band writes each of its pixels exactly once (no memset, and the
    // first touch of fresh pages happens in parallel).
    let (mut rgb, mut depth) = (std::mem::take(&mut fb.rgb), std::mem::take(&mut fb.depth));
    rgb.clear();
    rgb.reserve(3 * w * h);
    depth.clear();
    depth.reserve(w * h);
    let bg = opts.background;
    let shader = scene.shader;
    let dt = opts.depth_test;
    let stats = run(scene, cfg, t0, |exec, geo, bins, st| {
        let out: Vec<&mut [MaybeUninit<u8>]> = rgb.spare_capacity_mut()[..3 * w * h]
            .chunks_mut(3 * geo.band_px().max(1))
            .collect();
        let depth = &mut depth.spare_capacity_mut()[..w * h];
        band_phase(
            exec,
            scene,
            geo,
            bins,
            dt,
            depth,
            out,
            st,
            RgbWriter { shader, bg },
        )
    });
    // SAFETY: the band phase wrote every pixel's colour and depth (pass 1 fills each band's
    // depth, pass 2 writes each of its pixels); on a panic we never get here.
    unsafe {
        rgb.set_len(3 * w * h);
        depth.set_len(w * h);
    }
    *fb = Framebuffer {
        width: w,
        height: h,
        rgb,
        depth,
    };
    stats
}

/// The fast path's [`crate::render::render_shade_map`]: the total shade of the visible fragment
/// at every pixel (NaN where nothing is drawn), identical to the plain path's.
pub fn render_shade_map_fast(scene: &Scene, opts: &RenderOptions, threads: usize) -> Vec<f32> {
    let n = scene.width * scene.height;
    let mut depth: Vec<f64> = Vec::with_capacity(n);
    let mut shade: Vec<f32> = Vec::with_capacity(n);
    let shader = scene.shader;
    let cfg = FastConfig {
        threads,
        band_height: 0,
    };
    let dt = opts.depth_test;
    run(scene, cfg, Instant::now(), |exec, geo, bins, st| {
        let out: Vec<&mut [MaybeUninit<f32>]> = shade.spare_capacity_mut()[..n]
            .chunks_mut(geo.band_px().max(1))
            .collect();
        let depth = &mut depth.spare_capacity_mut()[..n];
        band_phase(
            exec,
            scene,
            geo,
            bins,
            dt,
            depth,
            out,
            st,
            ShadeWriter { shader },
        )
    });
    // SAFETY: as in `render_fast_with_stats`, every pixel was written.
    unsafe { shade.set_len(n) };
    shade
}

/// Writes pixel `i` of a band's output: `Some(attrs)` for a covered pixel, `None` for the
/// background. Inlined into the bands' code (a closure would not be, and would lose AVX2's
/// `roundsd` for `ceil`).
trait PixelWriter<O>: Sync {
    fn write(&self, out: &mut O, i: usize, attrs: Option<&Attrs>);

    /// Pixels `i..i + n` are background.
    #[inline(always)]
    fn background(&self, out: &mut O, i: usize, n: usize) {
        for k in i..i + n {
            self.write(out, k, None);
        }
    }
}

struct RgbWriter {
    shader: PixelShader,
    bg: [u8; 3],
}

impl PixelWriter<&mut [MaybeUninit<u8>]> for RgbWriter {
    #[inline(always)]
    fn write(&self, out: &mut &mut [MaybeUninit<u8>], i: usize, attrs: Option<&Attrs>) {
        let c = match attrs {
            Some(a) => self.shader.color_of(a),
            None => self.bg,
        };
        out[3 * i].write(c[0]);
        out[3 * i + 1].write(c[1]);
        out[3 * i + 2].write(c[2]);
    }

    #[inline(always)]
    fn background(&self, out: &mut &mut [MaybeUninit<u8>], i: usize, n: usize) {
        let bytes = &mut out[3 * i..3 * (i + n)];
        let [r, g, b] = self.bg;
        if r == g && g == b {
            bytes.fill(MaybeUninit::new(r));
        } else {
            for px in bytes.chunks_exact_mut(3) {
                px[0].write(r);
                px[1].write(g);
                px[2].write(b);
            }
        }
    }
}

struct ShadeWriter {
    shader: PixelShader,
}

impl PixelWriter<&mut [MaybeUninit<f32>]> for ShadeWriter {
    #[inline(always)]
    fn write(&self, out: &mut &mut [MaybeUninit<f32>], i: usize, attrs: Option<&Attrs>) {
        let v = match attrs {
            Some(a) => self.shader.shade_of(a) as f32,
            None => f32::NAN,
        };
        out[i].write(v);
    }

    #[inline(always)]
    fn background(&self, out: &mut &mut [MaybeUninit<f32>], i: usize, n: usize) {
        out[i..i + n].fill(MaybeUninit::new(f32::NAN));
    }
}

/// Set by [`use_portable_code`].
static PORTABLE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Makes the fast path use its portable code instead of its AVX2-compiled copies (for tests: the
/// results must be the same either way).
#[doc(hidden)]
pub fn use_portable_code(on: bool) {
    PORTABLE.store(on, std::sync::atomic::Ordering::Relaxed);
}

/// Whether to call the AVX2-compiled copies of the hot loops.
#[cfg(target_arch = "x86_64")]
#[inline]
fn use_avx2() -> bool {
    !PORTABLE.load(std::sync::atomic::Ordering::Relaxed)
        && std::arch::is_x86_feature_detected!("avx2")
}

// ---------------------------------------------------------------------------------------------
// Execution: the calling thread, the current rayon pool, or a pool of the asked size.

enum Exec {
    /// One thread: the caller's, no rayon at all (also safe inside another pool's worker).
    Seq,
    /// The current rayon pool (the global one unless called inside `install`).
    Current,
    Pool(Arc<rayon::ThreadPool>),
}

impl Exec {
    fn new(threads: usize) -> Exec {
        if threads == 1 {
            Exec::Seq
        } else if threads == 0 || threads == rayon::current_num_threads() {
            Exec::Current
        } else {
            Exec::Pool(cached_pool(threads))
        }
    }

    fn threads(&self) -> usize {
        match self {
            Exec::Seq => 1,
            Exec::Current => rayon::current_num_threads(),
            Exec::Pool(p) => p.current_num_threads(),
        }
    }

    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match self {
            Exec::Pool(p) => p.install(f),
            _ => f(),
        }
    }

    fn is_seq(&self) -> bool {
        matches!(self, Exec::Seq)
    }
}

/// Pools are kept per size: building one costs a thread start per worker, more than a small
/// frame takes.
fn cached_pool(threads: usize) -> Arc<rayon::ThreadPool> {
    type Pools = Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    let mut pools = POOLS.get_or_init(Default::default).lock().unwrap();
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return p.clone();
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("meshshot-fast-{i}"))
            .build()
            .expect("building the fast path's thread pool"),
    );
    pools.push((threads, p.clone()));
    p
}

// ---------------------------------------------------------------------------------------------
// Geometry shared by the front end and the bands: the plain path's formulas on x, y, z only.

/// A corner reduced to what visibility needs.
#[derive(Debug, Clone, Copy)]
struct Pt {
    x: f64,
    y: f64,
    z: f64,
}

/// One row's span: columns `c0..=c1` and what a fragment's z needs.
#[derive(Debug, Clone, Copy)]
struct RowSpan {
    c0: u32,
    c1: u32,
    xl: f64,
    dx: f64,
    zl: f64,
    dz: f64,
}

impl RowSpan {
    /// The plain path's z at column `c`: `t = (c - x_left) / dx` (0 for a zero-width span),
    /// `z_left + t (z_right - z_left)`.
    #[inline(always)]
    fn z_at(&self, c: u32) -> f64 {
        let t = if self.dx != 0.0 {
            (c as f64 - self.xl) / self.dx
        } else {
            0.0
        };
        self.zl + t * self.dz
    }
}

/// The span of row `y` of a triangle sorted by y (`hi.y != lo.y`), as `row_intercepts` and
/// `rasterize_triangle` compute it: the long edge and the active short edge (with the same
/// fallbacks for horizontal ones), `t = (y - y_a) / (y_b - y_a)`, left = the smaller x, columns
/// by `clipped_range`. `None` when the row covers no column.
#[inline(always)]
fn row_span(s: &[Pt; 3], y: f64, width: usize) -> Option<RowSpan> {
    let [lo, mid, hi] = s;
    let tl = (y - lo.y) / (hi.y - lo.y);
    let x_long = lo.x + tl * (hi.x - lo.x);
    let use_lower = if y < mid.y {
        mid.y != lo.y
    } else {
        hi.y == mid.y
    };
    let (a, b) = if use_lower { (lo, mid) } else { (mid, hi) };
    let ts = (y - a.y) / (b.y - a.y);
    let x_short = a.x + ts * (b.x - a.x);
    let short_left = x_short < x_long;
    let (xl, xr) = if short_left {
        (x_short, x_long)
    } else {
        (x_long, x_short)
    };
    let (c0, c1) = clipped_range(xl, xr, width)?;
    let z_long = lo.z + tl * (hi.z - lo.z);
    let z_short = a.z + ts * (b.z - a.z);
    let (zl, zr) = if short_left {
        (z_short, z_long)
    } else {
        (z_long, z_short)
    };
    Some(RowSpan {
        c0: c0 as u32,
        c1: c1 as u32,
        xl,
        dx: xr - xl,
        zl,
        dz: zr - zl,
    })
}

// ---------------------------------------------------------------------------------------------
// The front end: triangles in, per-band records out.

/// Triangles with at most this many rows are scan-converted in the front end; taller ones by
/// the bands. Measured: 8 beats 4 on the 100k torus (18 vs 20 ms at 2 threads) and at
/// 4000x4000 (258 vs 267 ms), the other workloads are unchanged; more rows cost record memory.
const SMALL_ROWS: usize = 8;

/// One fragment of a one-column span, its z already computed.
#[derive(Debug, Clone, Copy)]
struct Frag {
    /// Pixel index inside the band.
    idx: u32,
    /// Triangle index + 1.
    id: u32,
    z: f64,
}

/// A span of two columns or more.
#[derive(Debug, Clone, Copy)]
struct Span {
    id: u32,
    /// Row inside the band.
    row: u32,
    g: RowSpan,
}

/// A triangle taller than [`SMALL_ROWS`]: the bands scan-convert their own rows of it.
#[derive(Debug, Clone, Copy)]
struct BigTri {
    id: u32,
    /// First row with a non-empty span, and the last row.
    r0: u32,
    r1: u32,
    s: [Pt; 3],
}

/// What one chunk of triangles sends to each band.
struct Bins {
    frags: Vec<Vec<Frag>>,
    spans: Vec<Vec<Span>>,
    /// Per band, the tall triangles crossing it (copied: each crosses few bands, and the band
    /// then reads its list in order).
    bigs: Vec<Vec<BigTri>>,
    nonfinite: usize,
    rasterized: usize,
    /// Fragments of the small triangles (the bands count the big ones').
    fragments: u64,
}

impl Bins {
    fn new(bands: usize) -> Bins {
        Bins {
            frags: (0..bands).map(|_| Vec::new()).collect(),
            spans: (0..bands).map(|_| Vec::new()).collect(),
            bigs: (0..bands).map(|_| Vec::new()).collect(),
            nonfinite: 0,
            rasterized: 0,
            fragments: 0,
        }
    }

    /// Empties every list, keeping its memory, for `bands` bands.
    fn reset(&mut self, bands: usize) {
        self.frags.resize_with(bands, Vec::new);
        self.spans.resize_with(bands, Vec::new);
        self.bigs.resize_with(bands, Vec::new);
        self.frags.iter_mut().for_each(Vec::clear);
        self.spans.iter_mut().for_each(Vec::clear);
        self.bigs.iter_mut().for_each(Vec::clear);
        self.nonfinite = 0;
        self.rasterized = 0;
        self.fragments = 0;
    }
}

/// The record lists, kept between frames: growing them afresh every frame costs more in
/// reallocation and page faults (about 2 µs per fresh 4 KB page here) than filling them.
static BINS_POOL: Mutex<Vec<Bins>> = Mutex::new(Vec::new());

/// `n` empty [`Bins`] for `bands` bands, reusing pooled ones.
fn take_bins(n: usize, bands: usize) -> Vec<Bins> {
    let mut pool = BINS_POOL.lock().unwrap();
    let keep = pool.len().saturating_sub(n);
    let mut out: Vec<Bins> = pool.drain(keep..).collect();
    drop(pool);
    out.iter_mut().for_each(|b| b.reset(bands));
    out.resize_with(n, || Bins::new(bands));
    out
}

/// Capacity in bytes of a list of lists.
fn list_bytes<T>(lists: &[Vec<T>]) -> usize {
    lists
        .iter()
        .map(|l| l.capacity() * std::mem::size_of::<T>())
        .sum()
}

/// Returns lists to the pool, up to [`POOL_BYTES`] of capacity in all (the rest is freed).
fn give_back_bins(bins: Vec<Bins>) {
    let bytes = |b: &Bins| list_bytes(&b.frags) + list_bytes(&b.spans) + list_bytes(&b.bigs);
    let mut pool = BINS_POOL.lock().unwrap();
    let mut total: usize = pool.iter().map(bytes).sum();
    for b in bins {
        total += bytes(&b);
        if total <= POOL_BYTES {
            pool.push(b);
        }
    }
}

/// The most record-list memory kept between frames (a 4000x4000 frame of a 1M-triangle mesh
/// uses about 150 MB; beyond the cap, lists are grown afresh each frame).
const POOL_BYTES: usize = 512 << 20;

/// The image split into bands.
#[derive(Debug, Clone, Copy)]
struct Geometry {
    width: usize,
    height: usize,
    band_height: usize,
    bands: usize,
}

impl Geometry {
    fn band_px(&self) -> usize {
        self.band_height * self.width
    }
}

/// Band height when not given: 32 rows. Measured on 1000x1000 and 4000x4000 with 2 threads,
/// 16 to 64 are within noise of each other; 8 costs the front end more lists, and much more
/// than 64 leaves too few bands (31 here) to balance the torus's uneven rows across workers.
/// A band's depth, ids and colour (12 + 3 bytes a pixel) stay in the L2 cache up to ~4000
/// columns.
fn auto_band_height(height: usize) -> usize {
    32.min(height.max(1))
}

/// Runs the front end, then `bands` (which runs the band phase and returns its stats).
fn run(
    scene: &Scene,
    cfg: FastConfig,
    t0: Instant,
    bands: impl FnOnce(&Exec, Geometry, &[Bins], &mut FastStats) + Send,
) -> FastStats {
    let exec = Exec::new(cfg.threads);
    let threads = exec.threads();
    let band_height = if cfg.band_height == 0 {
        auto_band_height(scene.height)
    } else {
        cfg.band_height.min(scene.height.max(1))
    };
    let geo = Geometry {
        width: scene.width,
        height: scene.height,
        band_height,
        bands: scene.height.div_ceil(band_height),
    };
    let mut st = FastStats {
        threads,
        band_height,
        triangles_input: scene.triangles.len(),
        ..FastStats::default()
    };
    exec.install(|| {
        let bins = front_end(&exec, scene, geo);
        st.setup = t0.elapsed();
        for b in &bins {
            st.triangles_nonfinite += b.nonfinite;
            st.triangles_rasterized += b.rasterized;
            st.fragments_tested += b.fragments;
        }
        st.triangles_culled = st.triangles_input - st.triangles_rasterized;
        let tb = Instant::now();
        bands(&exec, geo, &bins, &mut st);
        st.bands = tb.elapsed();
        give_back_bins(bins);
    });
    st.total = t0.elapsed();
    st
}

/// A point reduced to what the front end needs: x, y, z, and its rows' and columns' integer
/// bounds, so that most triangles are culled with integer min/max and no division.
///
/// `cy = ceil441(y)`, `fy = floor441(y)` clamped to `[-1, height]`; `cx = ceil441(x - MARGIN)`,
/// `fx = floor441(x + MARGIN)` clamped to `[-1, width]` (clamping commutes with min and max, and
/// keeps every off-screen case off-screen). `cy == SLOW` marks a point whose triangles take the
/// exact path: a non-finite value, a coordinate beyond [`MODERATE`], or a y within 1e-5 of an
/// integer without being one (its rows can reach past the corner, `t` outside [0, 1]).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
struct FrontPt {
    x: f64,
    y: f64,
    z: f64,
    cy: i16,
    fy: i16,
    cx: i16,
    fx: i16,
}

const SLOW: i16 = i16::MIN;
/// Bound on |x| and |y| for the integer cull.
const MODERATE: f64 = 1_048_576.0;
/// With every row's `t` in [0, 1], an intercept `a + t (b - a)` lies within the corners' x range
/// up to `4u max(|a|, |b|)` (u = 2^-53), below 4.7e-10 for |x| < 2^20: the x range widened by
/// `MARGIN` holds every span.
const MARGIN: f64 = 1e-9;

#[inline(always)]
fn front_pt(p: &super::RasterVertex, width: usize, height: usize) -> FrontPt {
    let (x, y) = (p.x, p.y);
    let cy = crate::ceil441(y);
    let fy = crate::floor441(y);
    let ok = width < i16::MAX as usize
        && height < i16::MAX as usize
        && p.is_finite()
        && x.abs() < MODERATE
        && y.abs() < MODERATE
        && cy >= y
        && fy <= y;
    let (w, h) = (width as f64, height as f64);
    FrontPt {
        x,
        y,
        z: p.attrs[super::ATTR_Z],
        cy: if ok { cy.clamp(-1.0, h) as i16 } else { SLOW },
        fy: if ok { fy.clamp(-1.0, h) as i16 } else { 0 },
        cx: if ok {
            crate::ceil441(x - MARGIN).clamp(-1.0, w) as i16
        } else {
            0
        },
        fx: if ok {
            crate::floor441(x + MARGIN).clamp(-1.0, w) as i16
        } else {
            0
        },
    }
}

fn front_pts(points: &[super::RasterVertex], out: &mut [FrontPt], w: usize, h: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        if use_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { front_pts_avx2(points, out, w, h) };
        }
    }
    front_pts_impl(points, out, w, h)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn front_pts_avx2(points: &[super::RasterVertex], out: &mut [FrontPt], w: usize, h: usize) {
    front_pts_impl(points, out, w, h)
}

#[inline(always)]
fn front_pts_impl(points: &[super::RasterVertex], out: &mut [FrontPt], w: usize, h: usize) {
    for (k, (o, p)) in out.iter_mut().zip(points).enumerate() {
        if let Some(q) = points.get(k + 16) {
            prefetch(q);
            prefetch((q as *const super::RasterVertex).wrapping_byte_add(64));
        }
        *o = front_pt(p, w, h);
    }
}

/// The front-end points, kept between frames: a fresh allocation of this size would be paid
/// in page faults every frame.
static FRONT_PTS: Mutex<Vec<FrontPt>> = Mutex::new(Vec::new());

fn front_end(exec: &Exec, scene: &Scene, geo: Geometry) -> Vec<Bins> {
    let n = scene.triangles.len();
    if geo.width == 0 || geo.height == 0 || n == 0 {
        return Vec::new();
    }
    let mut fp = std::mem::take(&mut *FRONT_PTS.lock().unwrap());
    fp.clear();
    fp.resize(scene.points.len(), FrontPt::default());
    let (w, h) = (geo.width, geo.height);
    const POINT_CHUNK: usize = 16384;
    if exec.is_seq() {
        front_pts(&scene.points, &mut fp, w, h);
    } else {
        fp.par_chunks_mut(POINT_CHUNK)
            .zip(scene.points.par_chunks(POINT_CHUNK))
            .for_each(|(out, pts)| front_pts(pts, out, w, h));
    }
    // Enough chunks to balance the workers, few enough that per-band lists stay long.
    let chunk = if exec.is_seq() {
        n
    } else {
        n.div_ceil(8 * exec.threads()).max(4096)
    };
    let nchunks = n.div_ceil(chunk);
    let pooled = take_bins(nchunks, geo.bands);
    let one = |(k, mut b): (usize, Bins)| {
        front_end_chunk(scene, &fp, geo, k * chunk..((k + 1) * chunk).min(n), &mut b);
        b
    };
    let bins = if exec.is_seq() {
        pooled.into_iter().enumerate().map(one).collect()
    } else {
        pooled.into_par_iter().enumerate().map(one).collect()
    };
    let mut keep = FRONT_PTS.lock().unwrap();
    if keep.capacity() < fp.capacity() {
        *keep = fp;
    }
    bins
}

fn front_end_chunk(
    scene: &Scene,
    fp: &[FrontPt],
    geo: Geometry,
    range: std::ops::Range<usize>,
    bins: &mut Bins,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if use_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { front_end_chunk_avx2(scene, fp, geo, range, bins) };
        }
    }
    front_end_chunk_impl(scene, fp, geo, range, bins)
}

/// The same code compiled with AVX2 (and so SSE4.1's `roundsd` for `ceil`/`floor` instead of a
/// libm call). IEEE results are the same; no contraction into FMA happens without `mul_add`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn front_end_chunk_avx2(
    scene: &Scene,
    fp: &[FrontPt],
    geo: Geometry,
    range: std::ops::Range<usize>,
    bins: &mut Bins,
) {
    front_end_chunk_impl(scene, fp, geo, range, bins)
}

/// How many triangles ahead the front end prefetches corners (measured: 64 and more halve the
/// cost of the gathers on the 4M torus, 16 gains little).
const PREFETCH_FRONT: usize = 128;

#[inline(always)]
fn front_end_chunk_impl(
    scene: &Scene,
    fp: &[FrontPt],
    geo: Geometry,
    range: std::ops::Range<usize>,
    bins: &mut Bins,
) {
    let (w, h) = (geo.width as i16, geo.height as i16);
    let face = scene.face_shade.as_deref();
    let tris = &scene.triangles;
    for i in range {
        if let Some(t) = tris.get(i + PREFETCH_FRONT) {
            for &p in t {
                prefetch(fp.as_ptr().wrapping_add(p as usize));
            }
        }
        let [ia, ib, ic] = tris[i];
        let (a, b, c) = (&fp[ia as usize], &fp[ib as usize], &fp[ic as usize]);
        let cy = a.cy.min(b.cy).min(c.cy);
        if cy == SLOW {
            exact_triangle(scene, geo, i, bins);
            continue;
        }
        if face.is_some_and(|f| !f[i].is_finite()) {
            bins.nonfinite += 1;
            continue;
        }
        // The plain path's row range `ceil441(y_lo) ..= floor441(y_hi)` clipped, and a column
        // range that holds every row's span (see `MARGIN`): empty means no fragment.
        let r0 = cy.max(0);
        let r1 = a.fy.max(b.fy).max(c.fy).min(h - 1);
        let c0 = a.cx.min(b.cx).min(c.cx).max(0);
        let c1 = a.fx.max(b.fx).max(c.fx).min(w - 1);
        if (r0 > r1) | (c0 > c1) {
            continue;
        }
        let pt = |p: &FrontPt| Pt {
            x: p.x,
            y: p.y,
            z: p.z,
        };
        let s = sort3_by_y([pt(a), pt(b), pt(c)], |p| p.y);
        if s[2].y == s[0].y {
            // No height: the plain path draws nothing (`row_intercepts` gives `None`).
            continue;
        }
        emit(bins, geo, &s, r0 as usize, r1 as usize, i as u32 + 1);
    }
}

/// A triangle with a corner marked [`SLOW`]: `Scene::triangle`'s rules and the plain path's
/// checks, without the integer cull.
#[inline(never)]
fn exact_triangle(scene: &Scene, geo: Geometry, i: usize, bins: &mut Bins) {
    let tri = scene.triangle(i);
    if !tri.iter().all(super::RasterVertex::is_finite) {
        bins.nonfinite += 1;
        return;
    }
    let pt = |p: &super::RasterVertex| Pt {
        x: p.x,
        y: p.y,
        z: p.attrs[super::ATTR_Z],
    };
    let s = sort3_by_y([pt(&tri[0]), pt(&tri[1]), pt(&tri[2])], |p| p.y);
    let Some((r0, r1)) = clipped_range(s[0].y, s[2].y, geo.height) else {
        return;
    };
    if s[2].y == s[0].y {
        return;
    }
    emit(bins, geo, &s, r0, r1, i as u32 + 1);
}

/// Sends the rows `r0..=r1` of a triangle (sorted by y, with height) to their bands: the spans
/// themselves for a small triangle, a [`BigTri`] per band for a tall one.
#[inline(always)]
fn emit(bins: &mut Bins, geo: Geometry, s: &[Pt; 3], r0: usize, r1: usize, id: u32) {
    let (w, bh) = (geo.width, geo.band_height);
    if r1 - r0 < SMALL_ROWS {
        let mut any = false;
        for r in r0..=r1 {
            let Some(g) = row_span(s, r as f64, w) else {
                continue;
            };
            any = true;
            let band = r / bh;
            let row = (r - band * bh) as u32;
            bins.fragments += u64::from(g.c1 - g.c0 + 1);
            if g.c0 == g.c1 {
                bins.frags[band].push(Frag {
                    idx: row * w as u32 + g.c0,
                    id,
                    z: g.z_at(g.c0),
                });
            } else {
                bins.spans[band].push(Span { id, row, g });
            }
        }
        bins.rasterized += usize::from(any);
    } else {
        // Skip the leading rows without a span; a triangle with none is culled. (Empty rows
        // further up cost the bands a row each, less than finding them here.)
        let Some(first) = (r0..=r1).find(|&r| row_span(s, r as f64, w).is_some()) else {
            return;
        };
        bins.rasterized += 1;
        let t = BigTri {
            id,
            r0: first as u32,
            r1: r1 as u32,
            s: *s,
        };
        for band in first / bh..=r1 / bh {
            bins.bigs[band].push(t);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The bands: pass 1 (depth test, winner ids) and pass 2 (shade once per covered pixel).

/// Scratch of the band being rendered, reused from band to band on each worker.
#[derive(Default)]
struct Scratch {
    ids: Vec<u32>,
    runs: Vec<Run>,
    /// Spans of the band's tall triangles, computed before they are depth-tested.
    spans: Vec<Span>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

#[derive(Default)]
struct BandStats {
    raster: Duration,
    shade: Duration,
    fragments: u64,
    kept: u64,
}

/// Renders every band: pass 1 then pass 2, writing pixel `i` of a band through
/// `write(out, i, Some(attrs))` (covered) or `write(out, i, None)` (background).
#[allow(clippy::too_many_arguments)]
fn band_phase<O: Send>(
    exec: &Exec,
    scene: &Scene,
    geo: Geometry,
    bins: &[Bins],
    depth_test: bool,
    depth: &mut [MaybeUninit<f64>],
    outs: Vec<O>,
    st: &mut FastStats,
    write: impl PixelWriter<O>,
) {
    if geo.width == 0 || geo.height == 0 {
        return;
    }
    let band_px = geo.band_px();
    let one = |(b, (d, mut o)): (usize, (&mut [MaybeUninit<f64>], O))| -> BandStats {
        SCRATCH.with(|s| {
            let mut s = s.borrow_mut();
            render_band(scene, geo, bins, b, depth_test, d, &mut s, &mut o, &write)
        })
    };
    let per_band: Vec<BandStats> = if exec.is_seq() {
        depth
            .chunks_mut(band_px)
            .zip(outs)
            .enumerate()
            .map(one)
            .collect()
    } else {
        depth
            .par_chunks_mut(band_px)
            .zip(outs.into_par_iter())
            .enumerate()
            .with_max_len(1)
            .map(one)
            .collect()
    };
    for b in per_band {
        st.raster += b.raster;
        st.shade += b.shade;
        st.fragments_tested += b.fragments;
        st.fragments_kept += b.kept;
    }
}

#[allow(clippy::too_many_arguments)]
fn render_band<O>(
    scene: &Scene,
    geo: Geometry,
    bins: &[Bins],
    band: usize,
    depth_test: bool,
    depth: &mut [MaybeUninit<f64>],
    scratch: &mut Scratch,
    out: &mut O,
    write: &impl PixelWriter<O>,
) -> BandStats {
    #[cfg(target_arch = "x86_64")]
    {
        if use_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe {
                render_band_avx2(
                    scene, geo, bins, band, depth_test, depth, scratch, out, write,
                )
            };
        }
    }
    render_band_impl(
        scene, geo, bins, band, depth_test, depth, scratch, out, write,
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn render_band_avx2<O>(
    scene: &Scene,
    geo: Geometry,
    bins: &[Bins],
    band: usize,
    depth_test: bool,
    depth: &mut [MaybeUninit<f64>],
    scratch: &mut Scratch,
    out: &mut O,
    write: &impl PixelWriter<O>,
) -> BandStats {
    render_band_impl(
        scene, geo, bins, band, depth_test, depth, scratch, out, write,
    )
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn render_band_impl<O>(
    scene: &Scene,
    geo: Geometry,
    bins: &[Bins],
    band: usize,
    depth_test: bool,
    depth: &mut [MaybeUninit<f64>],
    scratch: &mut Scratch,
    out: &mut O,
    write: &impl PixelWriter<O>,
) -> BandStats {
    let t0 = Instant::now();
    let n = depth.len();
    let depth = init_fill(depth, -1.0);
    scratch.ids.clear();
    scratch.ids.resize(n, 0);
    let ids = &mut scratch.ids[..n];
    let row0 = band * geo.band_height;
    let rows = n / geo.width;
    let fragments = if depth_test {
        pass1::<true>(geo, bins, band, row0, rows, depth, ids, &mut scratch.spans)
    } else {
        pass1::<false>(geo, bins, band, row0, rows, depth, ids, &mut scratch.spans)
    };
    let t1 = Instant::now();
    let runs = &mut scratch.runs;
    let kept = match scene.shader {
        PixelShader::Unlit => {
            pass2::<_, 3, UnlitSlots>(scene, geo, row0, rows, ids, depth, runs, out, write)
        }
        PixelShader::Interpolated => {
            pass2::<_, 4, InterpolatedSlots>(scene, geo, row0, rows, ids, depth, runs, out, write)
        }
        PixelShader::Phong { .. } => {
            pass2::<_, 6, PhongSlots>(scene, geo, row0, rows, ids, depth, runs, out, write)
        }
    };
    BandStats {
        raster: t1 - t0,
        shade: t1.elapsed(),
        fragments,
        kept,
    }
}

/// Fills `s` with `v` and returns it as initialised.
#[inline(always)]
fn init_fill<T: Copy>(s: &mut [MaybeUninit<T>], v: T) -> &mut [T] {
    for x in s.iter_mut() {
        x.write(v);
    }
    // SAFETY: every element was just written, and `MaybeUninit<T>` has `T`'s layout.
    unsafe { &mut *(s as *mut [MaybeUninit<T>] as *mut [T]) }
}

/// Whether fragment `(z, id)` beats the stored `(zb, ib)` (see the module docs).
#[inline(always)]
fn wins<const DT: bool>(z: f64, id: u32, zb: f64, ib: u32) -> bool {
    if DT {
        (z > zb) | ((z == zb) & (id > ib))
    } else {
        id > ib
    }
}

/// Keeps fragment `(z, id)` at pixel `i` when it wins.
#[inline(always)]
fn depth_test_set<const DT: bool>(depth: &mut [f64], ids: &mut [u32], i: usize, z: f64, id: u32) {
    if wins::<DT>(z, id, depth[i], ids[i]) {
        depth[i] = z;
        ids[i] = id;
    }
}

/// Depth-tests a span's fragments: `depth` and `ids` start at column `g.c0`. Branch-free, so
/// that it vectorizes (the same IEEE operations per lane as [`RowSpan::z_at`]).
#[inline(always)]
fn depth_test_span<const DT: bool>(depth: &mut [f64], ids: &mut [u32], g: &RowSpan, id: u32) {
    let n = (g.c1 - g.c0) as usize + 1;
    let (depth, ids) = (&mut depth[..n], &mut ids[..n]);
    if g.dx != 0.0 {
        let c0 = g.c0 as i32;
        for (k, (zb, ib)) in depth.iter_mut().zip(ids.iter_mut()).enumerate() {
            let t = (f64::from(c0 + k as i32) - g.xl) / g.dx;
            let z = g.zl + t * g.dz;
            let w = wins::<DT>(z, id, *zb, *ib);
            *zb = if w { z } else { *zb };
            *ib = if w { id } else { *ib };
        }
    } else {
        let z = g.z_at(g.c0);
        for (zb, ib) in depth.iter_mut().zip(ids.iter_mut()) {
            let w = wins::<DT>(z, id, *zb, *ib);
            *zb = if w { z } else { *zb };
            *ib = if w { id } else { *ib };
        }
    }
}

/// Pass 1 of one band: every record's fragments depth-tested. Returns the number of fragments
/// of the big triangles (the front end counted the others).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pass1<const DT: bool>(
    geo: Geometry,
    bins: &[Bins],
    band: usize,
    row0: usize,
    rows: usize,
    depth: &mut [f64],
    ids: &mut [u32],
    spans: &mut Vec<Span>,
) -> u64 {
    let w = geo.width;
    let mut fragments = 0u64;
    for bin in bins {
        for f in &bin.frags[band] {
            depth_test_set::<DT>(depth, ids, f.idx as usize, f.z, f.id);
        }
        for s in &bin.spans[band] {
            let i = s.row as usize * w + s.g.c0 as usize;
            depth_test_span::<DT>(&mut depth[i..], &mut ids[i..], &s.g, s.id);
        }
        // The tall triangles' spans first, then their depth tests: two tight loops overlap
        // far better than one that waits on each span's divisions before testing it.
        spans.clear();
        for t in &bin.bigs[band] {
            let first = (t.r0 as usize).max(row0);
            let last = (t.r1 as usize).min(row0 + rows - 1);
            for r in first..=last {
                if let Some(g) = row_span(&t.s, r as f64, w) {
                    spans.push(Span {
                        id: t.id,
                        row: (r - row0) as u32,
                        g,
                    });
                }
            }
        }
        for s in spans.iter() {
            fragments += u64::from(s.g.c1 - s.g.c0 + 1);
            let i = s.row as usize * w + s.g.c0 as usize;
            depth_test_span::<DT>(&mut depth[i..], &mut ids[i..], &s.g, s.id);
        }
    }
    fragments
}

/// A run of pixels of one row won by the same triangle.
#[derive(Debug, Clone, Copy)]
struct Run {
    /// Row inside the band.
    row: u32,
    c0: u32,
    c1: u32,
    id: u32,
}

/// The attribute slots a shader reads, known at compile time so that the per-slot rules (flat
/// colour, face shade) fold away.
trait Slots<const N: usize> {
    const SLOTS: [usize; N];
}

struct UnlitSlots;
impl Slots<3> for UnlitSlots {
    const SLOTS: [usize; 3] = [ATTR_R, ATTR_R + 1, ATTR_R + 2];
}

struct InterpolatedSlots;
impl Slots<4> for InterpolatedSlots {
    const SLOTS: [usize; 4] = [ATTR_R, ATTR_R + 1, ATTR_R + 2, ATTR_SHADE];
}

struct PhongSlots;
impl Slots<6> for PhongSlots {
    const SLOTS: [usize; 6] = [
        ATTR_R,
        ATTR_R + 1,
        ATTR_R + 2,
        ATTR_NX,
        ATTR_NX + 1,
        ATTR_NX + 2,
    ];
}

/// A row's two ends for the winning triangle: x and the `N` attribute slots the shader reads,
/// computed as `row_intercepts` computes them.
struct RowEnds<const N: usize> {
    xl: f64,
    dx: f64,
    l: [f64; N],
    r: [f64; N],
}

impl<const N: usize> RowEnds<N> {
    #[inline(always)]
    fn new<S: Slots<N>>(scene: &Scene, id: u32, y: f64) -> RowEnds<N> {
        let i = id as usize - 1;
        let [ia, ib, ic] = scene.triangles[i];
        let points = &scene.points;
        let p0 = &points[ia as usize];
        let (mut a, mut b, mut c) = (p0, &points[ib as usize], &points[ic as usize]);
        // `sort_by_y`'s swaps, on references.
        if b.y < a.y {
            std::mem::swap(&mut a, &mut b);
        }
        if c.y < b.y {
            std::mem::swap(&mut b, &mut c);
            if b.y < a.y {
                std::mem::swap(&mut a, &mut b);
            }
        }
        let (lo, mid, hi) = (a, b, c);
        let flat = scene.flat_color;
        let face = scene.face_shade.as_deref().map(|f| f[i]);
        // Slot `k` of a corner with `Scene::triangle`'s rules: with flat colour every corner
        // has corner 0's colour, with face shading the triangle's shade.
        let value = |p: &super::RasterVertex, k: usize| -> f64 {
            let slot = S::SLOTS[k];
            if flat && (ATTR_R..ATTR_R + 3).contains(&slot) {
                p0.attrs[slot]
            } else if slot == ATTR_SHADE {
                face.unwrap_or(p.attrs[slot])
            } else {
                p.attrs[slot]
            }
        };
        // `row_intercepts`: the long edge, then the active short edge.
        let edge = |a: &super::RasterVertex, b: &super::RasterVertex| {
            let t = (y - a.y) / (b.y - a.y);
            let mut v = [0.0; N];
            for (k, v) in v.iter_mut().enumerate() {
                let (va, vb) = (value(a, k), value(b, k));
                *v = va + t * (vb - va);
            }
            (a.x + t * (b.x - a.x), v)
        };
        let long = edge(lo, hi);
        let use_lower = if y < mid.y {
            mid.y != lo.y
        } else {
            hi.y == mid.y
        };
        let short = if use_lower {
            edge(lo, mid)
        } else {
            edge(mid, hi)
        };
        let ((xl, l), (xr, r)) = if short.0 < long.0 {
            (short, long)
        } else {
            (long, short)
        };
        RowEnds {
            xl,
            dx: xr - xl,
            l,
            r,
        }
    }
}

/// Hints the cache about `p` (no effect on results).
#[inline(always)]
fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults, whatever the address.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8);
    }
}

/// Prefetch distances (in runs) for the winner's triangle record and for its corners: pass 2
/// visits triangles in screen order, far apart in memory, and the shading between two visits
/// is too long for the out-of-order window to overlap the misses by itself.
const PREFETCH_TRI: usize = 12;
const PREFETCH_POINTS: usize = 6;

/// Pass 2 of one band: every pixel written once, shaded from its winner. Returns the number of
/// covered pixels.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pass2<O, const N: usize, S: Slots<N>>(
    scene: &Scene,
    geo: Geometry,
    row0: usize,
    rows: usize,
    ids: &[u32],
    depth: &[f64],
    runs: &mut Vec<Run>,
    out: &mut O,
    write: &impl PixelWriter<O>,
) -> u64 {
    let w = geo.width;
    runs.clear();
    let mut kept = 0u64;
    for r in 0..rows {
        let row = &ids[r * w..(r + 1) * w];
        let mut c = 0;
        while c < w {
            let id = row[c];
            if id == 0 {
                // Background up to the next covered pixel, skipped eight ids at a time.
                let c0 = c;
                c += 1;
                while c + 8 <= w && row[c..c + 8].iter().fold(0, |a, &x| a | x) == 0 {
                    c += 8;
                }
                while c < w && row[c] == 0 {
                    c += 1;
                }
                write.background(out, r * w + c0, c - c0);
                continue;
            }
            let c0 = c;
            while c < w && row[c] == id {
                c += 1;
            }
            runs.push(Run {
                row: r as u32,
                c0: c0 as u32,
                c1: c as u32 - 1,
                id,
            });
        }
    }
    let tris = &scene.triangles;
    let points = &scene.points;
    for k in 0..runs.len() {
        if let Some(ahead) = runs.get(k + PREFETCH_TRI) {
            prefetch(&tris[ahead.id as usize - 1]);
        }
        if let Some(ahead) = runs.get(k + PREFETCH_POINTS) {
            for &p in &tris[ahead.id as usize - 1] {
                let p = &points[p as usize] as *const super::RasterVertex;
                prefetch(p);
                prefetch(p.wrapping_byte_add(std::mem::size_of::<super::RasterVertex>() - 8));
            }
        }
        let run = runs[k];
        let e = RowEnds::<N>::new::<S>(scene, run.id, (row0 + run.row as usize) as f64);
        let base = run.row as usize * w;
        for c in run.c0..=run.c1 {
            let i = base + c as usize;
            // The plain path's `t` and `a + t (b - a)` for every slot the shader reads; z is
            // the depth buffer's (the same bits).
            let t = if e.dx != 0.0 {
                (c as f64 - e.xl) / e.dx
            } else {
                0.0
            };
            let mut attrs = [0.0; N_ATTRS];
            attrs[ATTR_Z] = depth[i];
            for k in 0..N {
                attrs[S::SLOTS[k]] = e.l[k] + t * (e.r[k] - e.l[k]);
            }
            write.write(out, i, Some(&attrs));
        }
        kept += u64::from(run.c1 - run.c0 + 1);
    }
    kept
}
