//! The fast path: a [`Scene`] and [`RenderOptions`] in, the plain path's [`Framebuffer`] (the
//! same colour bytes and depth bits) out, from bands of rows rendered in parallel, visibility
//! first and one shade per covered pixel.
//!
//! # How it stays identical to the plain path
//! - **Front end** (parallel over chunks of triangles, in input order): each triangle is read
//!   like [`Scene::triangle`] reads it, skipped when the plain path skips it (a non-finite
//!   value), sorted by y with [`sort_by_y`]'s swaps, and its rows and columns are computed with
//!   the plain path's formulas (`clipped_range`, the same `t`s, the same edge choice). Small
//!   triangles are scan-converted right there into span and fragment records (x and z only);
//!   taller ones become one record per band they touch. Records go to the band of their row.
//! - **Pass 1** (parallel over bands): every record's fragments get the plain path's z and are
//!   depth-tested into the band's depth buffer, keeping the id of the winning triangle.
//! - **Pass 2** (same band, right after): every covered pixel re-derives its winning fragment's
//!   attributes exactly as the plain path does ([`row_intercepts`], then `a + t (b - a)` with
//!   the same `t`) and calls the scene's one shading function, [`PixelShader::color_of`].
//!
//! # Why the order of fragments does not matter
//! With the depth test, the plain path keeps a fragment when `z >= zbuf`, so the depth buffer is
//! the running maximum and the final pixel is the *last* fragment whose z equals the maximum
//! (fragments with NaN z or z below -1 never pass). That is the largest `(z, triangle index)`
//! in lexicographic order, an order-free reduction: a fragment wins over the stored one when
//! `z > zbuf || (z == zbuf && id > idbuf)`. Without the depth test the largest index wins. So
//! records can be applied per band in any order; the front end still emits them in input order.

use std::cell::RefCell;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::plain::{clipped_range, row_intercepts, sort_by_y};
use super::{Attrs, N_ATTRS};
use crate::render::RenderOptions;
use crate::scene::Scene;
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
    pub total: Duration,
    pub threads: usize,
    pub band_height: usize,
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
    let t0 = Instant::now();
    let (w, h) = (scene.width, scene.height);
    // Zeroed allocations are lazily mapped; every band touches (and fills) its own rows, so
    // the first touch is parallel too.
    let mut fb = Framebuffer {
        width: w,
        height: h,
        rgb: vec![0; 3 * w * h],
        depth: vec![0.0; w * h],
    };
    let bg = opts.background;
    let shader = scene.shader;
    let dt = opts.depth_test;
    let stats = run(scene, cfg, t0, |exec, geo, bins, st| {
        let out = band_outputs_rgb(&mut fb.rgb, geo);
        band_phase(
            exec,
            scene,
            geo,
            bins,
            dt,
            &mut fb.depth,
            out,
            st,
            |o, i, a| match a {
                Some(a) => o[3 * i..3 * i + 3].copy_from_slice(&shader.color_of(a)),
                None => o[3 * i..3 * i + 3].copy_from_slice(&bg),
            },
        )
    });
    (fb, stats)
}

/// The fast path's [`crate::render::render_shade_map`]: the total shade of the visible fragment
/// at every pixel (NaN where nothing is drawn), identical to the plain path's.
pub fn render_shade_map_fast(scene: &Scene, opts: &RenderOptions, threads: usize) -> Vec<f32> {
    let (w, h) = (scene.width, scene.height);
    let mut depth = vec![0.0; w * h];
    let mut shade = vec![0.0f32; w * h];
    let shader = scene.shader;
    let cfg = FastConfig {
        threads,
        band_height: 0,
    };
    let dt = opts.depth_test;
    run(scene, cfg, Instant::now(), |exec, geo, bins, st| {
        let out: Vec<&mut [f32]> = shade.chunks_mut(geo.band_px().max(1)).collect();
        band_phase(
            exec,
            scene,
            geo,
            bins,
            dt,
            &mut depth,
            out,
            st,
            |o, i, a| {
                o[i] = a.map_or(f32::NAN, |a| shader.shade_of(a) as f32);
            },
        )
    });
    shade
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

/// `sort_by_y`'s swaps (stable: ties keep input order) on x, y, z only.
#[inline(always)]
fn sort3(mut a: Pt, mut b: Pt, mut c: Pt) -> [Pt; 3] {
    if b.y < a.y {
        std::mem::swap(&mut a, &mut b);
    }
    if c.y < b.y {
        std::mem::swap(&mut b, &mut c);
        if b.y < a.y {
            std::mem::swap(&mut a, &mut b);
        }
    }
    [a, b, c]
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

/// Triangles with at most this many rows are scan-converted in the front end.
const SMALL_ROWS: usize = 4;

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
    /// First and last row with a non-empty span.
    r0: u32,
    r1: u32,
    s: [Pt; 3],
}

/// What one chunk of triangles sends to each band.
struct Bins {
    frags: Vec<Vec<Frag>>,
    spans: Vec<Vec<Span>>,
    /// Per band, indices into `big`.
    bigs: Vec<Vec<u32>>,
    big: Vec<BigTri>,
    nonfinite: usize,
    rasterized: usize,
    /// Fragments of the small triangles (the bands count the big ones').
    fragments: u64,
}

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

/// Band height when not given: about 16 rows (measured best on 1000x1000 with 2 threads),
/// more bands than workers so that uneven bands balance.
fn auto_band_height(height: usize, _threads: usize) -> usize {
    16.min(height.max(1))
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
        auto_band_height(scene.height, threads)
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
    });
    st.total = t0.elapsed();
    st
}

fn front_end(exec: &Exec, scene: &Scene, geo: Geometry) -> Vec<Bins> {
    let n = scene.triangles.len();
    if geo.width == 0 || geo.height == 0 {
        return Vec::new();
    }
    // Enough chunks to balance the workers, few enough that per-band lists stay long.
    let chunk = if exec.is_seq() {
        n.max(1)
    } else {
        n.div_ceil(8 * exec.threads()).max(4096)
    };
    let nchunks = n.div_ceil(chunk);
    let one = |k: usize| front_end_chunk(scene, geo, k * chunk..((k + 1) * chunk).min(n));
    if exec.is_seq() {
        (0..nchunks).map(one).collect()
    } else {
        (0..nchunks).into_par_iter().map(one).collect()
    }
}

fn front_end_chunk(scene: &Scene, geo: Geometry, range: std::ops::Range<usize>) -> Bins {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { front_end_chunk_avx2(scene, geo, range) };
        }
    }
    front_end_chunk_impl(scene, geo, range)
}

/// The same code compiled with AVX2 (and so SSE4.1's `roundsd` for `ceil`/`floor` instead of a
/// libm call). IEEE results are the same; no contraction into FMA happens without `mul_add`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn front_end_chunk_avx2(
    scene: &Scene,
    geo: Geometry,
    range: std::ops::Range<usize>,
) -> Bins {
    front_end_chunk_impl(scene, geo, range)
}

#[inline(always)]
fn front_end_chunk_impl(scene: &Scene, geo: Geometry, range: std::ops::Range<usize>) -> Bins {
    let nb = geo.bands;
    let mut bins = Bins {
        frags: (0..nb).map(|_| Vec::new()).collect(),
        spans: (0..nb).map(|_| Vec::new()).collect(),
        bigs: (0..nb).map(|_| Vec::new()).collect(),
        big: Vec::new(),
        nonfinite: 0,
        rasterized: 0,
        fragments: 0,
    };
    let (w, h, bh) = (geo.width, geo.height, geo.band_height);
    let points = &scene.points;
    let flat = scene.flat_color;
    let face = scene.face_shade.as_deref();
    for i in range {
        let [ia, ib, ic] = scene.triangles[i];
        let (pa, pb, pc) = (
            &points[ia as usize],
            &points[ib as usize],
            &points[ic as usize],
        );
        // `Scene::triangle` + `RasterVertex::is_finite`, without the copies: with flat colour
        // every corner carries corner 0's colour, with face shading the triangle's shade.
        let geo_ok = |p: &super::RasterVertex| {
            let a = &p.attrs;
            p.x.is_finite()
                & p.y.is_finite()
                & a[super::ATTR_Z].is_finite()
                & a[super::ATTR_NX].is_finite()
                & a[super::ATTR_NX + 1].is_finite()
                & a[super::ATTR_NX + 2].is_finite()
                & (face.is_some() | a[super::ATTR_SHADE].is_finite())
        };
        let col_ok = |p: &super::RasterVertex| {
            let a = &p.attrs;
            a[super::ATTR_R].is_finite()
                & a[super::ATTR_R + 1].is_finite()
                & a[super::ATTR_R + 2].is_finite()
        };
        let ok = geo_ok(pa)
            & geo_ok(pb)
            & geo_ok(pc)
            & col_ok(pa)
            & (flat | (col_ok(pb) & col_ok(pc)))
            & face.is_none_or(|f| f[i].is_finite());
        if !ok {
            bins.nonfinite += 1;
            continue;
        }
        let pt = |p: &super::RasterVertex| Pt {
            x: p.x,
            y: p.y,
            z: p.attrs[super::ATTR_Z],
        };
        let s = sort3(pt(pa), pt(pb), pt(pc));
        let [lo, mid, hi] = s;
        let Some((r0, r1)) = clipped_range(lo.y, hi.y, h) else {
            continue;
        };
        if hi.y == lo.y {
            // No height: the plain path draws nothing (`row_intercepts` gives `None`).
            continue;
        }
        // A cheap exact cull: when every row lies within [lo.y, hi.y], every `t` is in [0, 1]
        // and every intercept within the corners' x range up to a few ulps (4u max|x|), so a
        // widened x range that holds no column centre means no row does.
        let (xmin, xmax) = (lo.x.min(mid.x).min(hi.x), lo.x.max(mid.x).max(hi.x));
        let m = (-xmin).max(xmax);
        if r0 as f64 >= lo.y && r1 as f64 <= hi.y && m < 1e290 && lo.y > -1e290 && hi.y < 1e290 {
            let d = m * 1e-15 + 1e-300;
            if clipped_range(xmin - d, xmax + d, w).is_none() {
                continue;
            }
        }
        let id = i as u32 + 1;
        if r1 - r0 < SMALL_ROWS {
            let mut any = false;
            for r in r0..=r1 {
                let Some(g) = row_span(&s, r as f64, w) else {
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
            // Trim rows without a span at both ends; a triangle with none is culled.
            let Some(first) = (r0..=r1).find(|&r| row_span(&s, r as f64, w).is_some()) else {
                continue;
            };
            let last = (first..=r1)
                .rev()
                .find(|&r| row_span(&s, r as f64, w).is_some())
                .unwrap_or(first);
            bins.rasterized += 1;
            let k = bins.big.len() as u32;
            bins.big.push(BigTri {
                id,
                r0: first as u32,
                r1: last as u32,
                s,
            });
            for band in first / bh..=last / bh {
                bins.bigs[band].push(k);
            }
        }
    }
    bins
}

// ---------------------------------------------------------------------------------------------
// The bands: pass 1 (depth test, winner ids) and pass 2 (shade once per covered pixel).

/// Per band, its slice of the colour buffer.
fn band_outputs_rgb(rgb: &mut [u8], geo: Geometry) -> Vec<&mut [u8]> {
    rgb.chunks_mut(3 * geo.band_px().max(1)).collect()
}

thread_local! {
    /// Winner ids of the band being rendered, reused from band to band.
    static IDS: RefCell<Vec<u32>> = const { RefCell::new(Vec::new()) };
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
    depth: &mut [f64],
    outs: Vec<O>,
    st: &mut FastStats,
    write: impl Fn(&mut O, usize, Option<&Attrs>) + Sync,
) {
    if geo.width == 0 || geo.height == 0 {
        return;
    }
    let band_px = geo.band_px();
    let one = |(b, (d, mut o)): (usize, (&mut [f64], O))| -> BandStats {
        IDS.with(|ids| {
            let mut ids = ids.borrow_mut();
            render_band(scene, geo, bins, b, depth_test, d, &mut ids, &mut o, &write)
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
    depth: &mut [f64],
    ids: &mut Vec<u32>,
    out: &mut O,
    write: &impl Fn(&mut O, usize, Option<&Attrs>),
) -> BandStats {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe {
                render_band_avx2(scene, geo, bins, band, depth_test, depth, ids, out, write)
            };
        }
    }
    render_band_impl(scene, geo, bins, band, depth_test, depth, ids, out, write)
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
    depth: &mut [f64],
    ids: &mut Vec<u32>,
    out: &mut O,
    write: &impl Fn(&mut O, usize, Option<&Attrs>),
) -> BandStats {
    render_band_impl(scene, geo, bins, band, depth_test, depth, ids, out, write)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn render_band_impl<O>(
    scene: &Scene,
    geo: Geometry,
    bins: &[Bins],
    band: usize,
    depth_test: bool,
    depth: &mut [f64],
    ids: &mut Vec<u32>,
    out: &mut O,
    write: &impl Fn(&mut O, usize, Option<&Attrs>),
) -> BandStats {
    let t0 = Instant::now();
    let n = depth.len();
    depth.fill(-1.0);
    ids.clear();
    ids.resize(n, 0);
    let ids = &mut ids[..n];
    let row0 = band * geo.band_height;
    let rows = n / geo.width;
    let fragments = if depth_test {
        pass1::<true>(geo, bins, band, row0, rows, depth, ids)
    } else {
        pass1::<false>(geo, bins, band, row0, rows, depth, ids)
    };
    let t1 = Instant::now();
    let kept = pass2(scene, geo, row0, rows, ids, out, write);
    BandStats {
        raster: t1 - t0,
        shade: t1.elapsed(),
        fragments,
        kept,
    }
}

/// Keeps fragment `(z, id)` at pixel `i` when it beats the stored one (see the module docs).
#[inline(always)]
fn depth_test_set<const DT: bool>(depth: &mut [f64], ids: &mut [u32], i: usize, z: f64, id: u32) {
    let (zb, ib) = (depth[i], ids[i]);
    let wins = if DT {
        z > zb || (z == zb && id > ib)
    } else {
        id > ib
    };
    if wins {
        depth[i] = z;
        ids[i] = id;
    }
}

/// Pass 1 of one band: every record's fragments depth-tested. Returns the number of fragments
/// of the big triangles (the front end counted the others).
#[inline(always)]
fn pass1<const DT: bool>(
    geo: Geometry,
    bins: &[Bins],
    band: usize,
    row0: usize,
    rows: usize,
    depth: &mut [f64],
    ids: &mut [u32],
) -> u64 {
    let w = geo.width;
    let mut fragments = 0u64;
    for bin in bins {
        for f in &bin.frags[band] {
            depth_test_set::<DT>(depth, ids, f.idx as usize, f.z, f.id);
        }
        for s in &bin.spans[band] {
            let base = s.row as usize * w;
            for c in s.g.c0..=s.g.c1 {
                depth_test_set::<DT>(depth, ids, base + c as usize, s.g.z_at(c), s.id);
            }
        }
        for &k in &bin.bigs[band] {
            let t = &bin.big[k as usize];
            let first = (t.r0 as usize).max(row0);
            let last = (t.r1 as usize).min(row0 + rows - 1);
            for r in first..=last {
                let Some(g) = row_span(&t.s, r as f64, w) else {
                    continue;
                };
                fragments += u64::from(g.c1 - g.c0 + 1);
                let base = (r - row0) * w;
                for c in g.c0..=g.c1 {
                    depth_test_set::<DT>(depth, ids, base + c as usize, g.z_at(c), t.id);
                }
            }
        }
    }
    fragments
}

/// The winning triangle's two row ends with every attribute, as the plain path computes them.
struct RowEnds {
    id: u32,
    left: super::Intercept,
    right: super::Intercept,
    dx: f64,
}

impl RowEnds {
    fn new(scene: &Scene, id: u32, y: f64) -> RowEnds {
        let sorted = sort_by_y(&scene.triangle(id as usize - 1));
        let [long, short] =
            row_intercepts(&sorted, y).expect("a triangle with a fragment has height");
        let (left, right) = if short.x < long.x {
            (short, long)
        } else {
            (long, short)
        };
        RowEnds {
            id,
            dx: right.x - left.x,
            left,
            right,
        }
    }

    /// The fragment's attributes at column `c`: `a + t (b - a)` with the plain path's `t`.
    #[inline(always)]
    fn at(&self, c: usize) -> Attrs {
        let t = if self.dx != 0.0 {
            (c as f64 - self.left.x) / self.dx
        } else {
            0.0
        };
        let (a, b) = (&self.left.attrs, &self.right.attrs);
        let mut out = [0.0; N_ATTRS];
        for k in 0..N_ATTRS {
            out[k] = a[k] + t * (b[k] - a[k]);
        }
        out
    }
}

/// Pass 2 of one band: every pixel written once, shaded from its winner. Returns the number of
/// covered pixels.
#[inline(always)]
fn pass2<O>(
    scene: &Scene,
    geo: Geometry,
    row0: usize,
    rows: usize,
    ids: &[u32],
    out: &mut O,
    write: &impl Fn(&mut O, usize, Option<&Attrs>),
) -> u64 {
    let w = geo.width;
    let mut kept = 0u64;
    for r in 0..rows {
        let y = (row0 + r) as f64;
        let mut ends: Option<RowEnds> = None;
        for c in 0..w {
            let i = r * w + c;
            let id = ids[i];
            if id == 0 {
                write(out, i, None);
                continue;
            }
            kept += 1;
            if ends.as_ref().is_none_or(|e| e.id != id) {
                ends = Some(RowEnds::new(scene, id, y));
            }
            let attrs = ends.as_ref().map(|e| e.at(c)).unwrap_or_default();
            write(out, i, Some(&attrs));
        }
    }
    kept
}
