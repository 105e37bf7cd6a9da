//! The fast path's front end: a [`DeviceScene`]'s primitives in, per-band records out (a
//! `Frag` per one-column span, a `Span` per wider one, a `BigTri` per band a tall triangle
//! crosses, a `Frag` per pixel of a segment or a point), from chunks of primitives in parallel.

use std::mem::{size_of, MaybeUninit};
use std::ops::Range;
use std::sync::Mutex;

use rayon::prelude::*;

use super::kernels::{avx2_or_portable, lock, prefetch, row_span, Pt, RowSpan};
use super::{Exec, Geometry, Isa};
use crate::raster::plain::{clipped_range, lerp_attrs, sort3_by_y, square_range, SegmentSetup};
use crate::raster::{DeviceScene, RasterVertex, RenderOptions, ATTR_Z};

/// Triangles with at most this many rows are scan-converted in the front end; taller ones by
/// the bands. Measured: 8 beats 4 on the 100k torus (18 vs 20 ms at 2 threads) and at
/// 4000x4000 (258 vs 267 ms), the other workloads are unchanged; more rows cost record memory.
const SMALL_ROWS: usize = 8;

/// One fragment of a one-column span, its z already computed.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frag {
    /// Pixel index inside the band.
    pub(super) idx: u32,
    /// Triangle index + 1.
    pub(super) id: u32,
    pub(super) z: f64,
}

/// A span of two columns or more.
#[derive(Debug, Clone, Copy)]
pub(super) struct Span {
    pub(super) id: u32,
    /// Row inside the band.
    pub(super) row: u32,
    pub(super) g: RowSpan,
}

/// A triangle taller than [`SMALL_ROWS`]: the bands scan-convert their own rows of it.
#[derive(Debug, Clone, Copy)]
pub(super) struct BigTri {
    pub(super) id: u32,
    /// First row with a non-empty span, and the last row.
    pub(super) r0: u32,
    pub(super) r1: u32,
    pub(super) s: [Pt; 3],
}

/// What one chunk of triangles sends to each band.
pub(super) struct Bins {
    pub(super) frags: Vec<Vec<Frag>>,
    pub(super) spans: Vec<Vec<Span>>,
    /// Per band, the tall triangles crossing it (copied: each crosses few bands, and the band
    /// then reads its list in order).
    pub(super) bigs: Vec<Vec<BigTri>>,
    pub(super) nonfinite: usize,
    pub(super) rasterized: usize,
    /// Segments and points that produced a fragment.
    pub(super) segments: usize,
    pub(super) dots: usize,
    /// Fragments of the small triangles, segments and points (the bands count the big
    /// triangles').
    pub(super) fragments: u64,
}

impl Bins {
    fn new(bands: usize) -> Bins {
        Bins {
            frags: (0..bands).map(|_| Vec::new()).collect(),
            spans: (0..bands).map(|_| Vec::new()).collect(),
            bigs: (0..bands).map(|_| Vec::new()).collect(),
            nonfinite: 0,
            rasterized: 0,
            segments: 0,
            dots: 0,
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
        self.segments = 0;
        self.dots = 0;
        self.fragments = 0;
    }

    /// Capacity in bytes of all the lists.
    fn bytes(&self) -> usize {
        list_bytes(&self.frags) + list_bytes(&self.spans) + list_bytes(&self.bigs)
    }
}

/// Capacity in bytes of a list of lists.
fn list_bytes<T>(lists: &[Vec<T>]) -> usize {
    lists.iter().map(|l| l.capacity() * size_of::<T>()).sum()
}

/// The most record-list memory a renderer keeps between frames (a 4000x4000 frame of a
/// 1M-triangle mesh uses about 150 MB; beyond the cap, lists are grown afresh each frame).
const POOL_BYTES: usize = 512 << 20;

/// The front end's memory, kept between frames by a [`super::Renderer`]: growing the record
/// lists and the point array afresh every frame costs more in reallocation and page faults
/// (about 2 µs per fresh 4 KB page on the machines measured) than filling them.
#[derive(Default)]
pub(super) struct FrontPools {
    bins: Mutex<Vec<Bins>>,
    points: Mutex<Vec<FrontPt>>,
}

impl FrontPools {
    /// `n` empty [`Bins`] for `bands` bands, reusing pooled ones.
    fn take_bins(&self, n: usize, bands: usize) -> Vec<Bins> {
        let mut pool = lock(&self.bins);
        let keep = pool.len().saturating_sub(n);
        let mut out: Vec<Bins> = pool.drain(keep..).collect();
        drop(pool);
        out.iter_mut().for_each(|b| b.reset(bands));
        out.resize_with(n, || Bins::new(bands));
        out
    }

    /// Returns lists to the pool, up to [`POOL_BYTES`] of capacity in all (the rest is freed).
    pub(super) fn give_back_bins(&self, bins: Vec<Bins>) {
        let mut pool = lock(&self.bins);
        let mut total: usize = pool.iter().map(Bins::bytes).sum();
        for b in bins {
            total += b.bytes();
            if total <= POOL_BYTES {
                pool.push(b);
            }
        }
    }

    /// Frees everything kept.
    pub(super) fn clear(&self) {
        *lock(&self.bins) = Vec::new();
        *lock(&self.points) = Vec::new();
    }
}

/// A point reduced to what the front end needs: x, y, z, and its rows' and columns' integer
/// bounds, so that most triangles are culled with integer min/max and no division.
///
/// `cy = ceil441(y)`, `fy = floor441(y)` clamped to `[-1, height]`; `cx = ceil441(x - MARGIN)`,
/// `fx = floor441(x + MARGIN)` clamped to `[-1, width]` (clamping commutes with min and max, and
/// keeps every off-screen case off-screen). `cy == SLOW` marks a point whose triangles take the
/// exact path: a non-finite value, a coordinate beyond [`MODERATE`], or a y within 1e-5 of an
/// integer without being one (its rows can reach past the corner, `t` outside [0, 1]).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub(super) struct FrontPt {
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

/// True when every value is finite: `v * 0` is ±0 for a finite `v` and NaN otherwise, so the sum
/// is 0 exactly when all are finite (branch-free, unlike a chain of `is_finite`).
#[inline(always)]
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |sum, &v| sum + v * 0.0) == 0.0
}

#[inline(always)]
fn front_pt(p: &RasterVertex, width: usize, height: usize) -> FrontPt {
    let (x, y) = (p.x, p.y);
    let cy = crate::ceil441(y);
    let fy = crate::floor441(y);
    // `RasterVertex::is_finite` and the bounds without a branch each (measured: 119 -> 96
    // instructions a point on the 1F movie). The bounds are computed for every point; a
    // non-finite value only makes one NaN, which `ok` then discards.
    let ok = (width < i16::MAX as usize)
        & (height < i16::MAX as usize)
        & all_finite(&[x, y])
        & all_finite(&p.attrs)
        & (x.abs() < MODERATE)
        & (y.abs() < MODERATE)
        & (cy >= y)
        & (fy <= y);
    let (w, h) = (width as f64, height as f64);
    let bounds = [
        cy.clamp(-1.0, h) as i16,
        fy.clamp(-1.0, h) as i16,
        crate::ceil441(x - MARGIN).clamp(-1.0, w) as i16,
        crate::floor441(x + MARGIN).clamp(-1.0, w) as i16,
    ];
    let [cy, fy, cx, fx] = if ok { bounds } else { [SLOW, 0, 0, 0] };
    FrontPt {
        x,
        y,
        z: p.attrs[ATTR_Z],
        cy,
        fy,
        cx,
        fx,
    }
}

#[inline(always)]
fn front_pts_impl(points: &[RasterVertex], out: &mut [MaybeUninit<FrontPt>], w: usize, h: usize) {
    for (k, (o, p)) in out.iter_mut().zip(points).enumerate() {
        if let Some(q) = points.get(k + 16) {
            prefetch(q);
            prefetch((q as *const RasterVertex).wrapping_byte_add(64));
        }
        o.write(front_pt(p, w, h));
    }
}

avx2_or_portable! {
    /// Every point's [`FrontPt`] (`out` as long as `points`).
    fn front_pts(points: &[RasterVertex], out: &mut [MaybeUninit<FrontPt>], w: usize, h: usize)
        => front_pts_impl;
}

/// The front end: every primitive culled or turned into records for the bands it covers.
/// Primitive `p` (triangles, then segments, then points) gets the id `p + 1`.
pub(super) fn front_end(
    exec: &Exec,
    isa: Isa,
    pools: &FrontPools,
    scene: &DeviceScene,
    opts: &RenderOptions,
    geo: Geometry,
) -> Vec<Bins> {
    let n = scene.primitives();
    let nt = scene.triangles.len();
    if geo.width == 0 || geo.height == 0 || n == 0 {
        return Vec::new();
    }
    // Written in place, without clearing first (a memset of 32 bytes a point, every frame).
    let mut fp = std::mem::take(&mut *lock(&pools.points));
    let np = if nt > 0 { scene.points.len() } else { 0 };
    fp.clear();
    fp.reserve(np);
    let (w, h) = (geo.width, geo.height);
    const POINT_CHUNK: usize = 16384;
    let spare = &mut fp.spare_capacity_mut()[..np];
    if exec.is_seq() {
        front_pts(isa, &scene.points[..np], spare, w, h);
    } else {
        spare
            .par_chunks_mut(POINT_CHUNK)
            .zip(scene.points[..np].par_chunks(POINT_CHUNK))
            .for_each(|(out, pts)| front_pts(isa, pts, out, w, h));
    }
    // SAFETY: `front_pts` wrote each of the `np` points (the chunks of `spare` and of
    // `scene.points[..np]` pair up one to one).
    unsafe { fp.set_len(np) };
    // Enough chunks to balance the workers, few enough that per-band lists stay long.
    let chunk = if exec.is_seq() {
        n
    } else {
        n.div_ceil(8 * exec.threads()).max(4096)
    };
    let nchunks = n.div_ceil(chunk);
    let pooled = pools.take_bins(nchunks, geo.bands);
    let one = |(k, mut b): (usize, Bins)| {
        let range = k * chunk..((k + 1) * chunk).min(n);
        if range.start < nt {
            let tris = range.start..range.end.min(nt);
            front_end_chunk(isa, scene, &fp, geo, tris, &mut b);
        }
        if range.end > nt {
            lines_and_points(scene, opts, geo, range.start.max(nt)..range.end, &mut b);
        }
        b
    };
    let bins = if exec.is_seq() {
        pooled.into_iter().enumerate().map(one).collect()
    } else {
        pooled.into_par_iter().enumerate().map(one).collect()
    };
    let mut keep = lock(&pools.points);
    if keep.capacity() < fp.capacity() {
        *keep = fp;
    }
    bins
}

/// One fragment of a segment or a point at `(col, row)`, to its band.
#[inline]
fn emit_frag(bins: &mut Bins, geo: Geometry, col: usize, row: usize, id: u32, z: f64) {
    let band = row / geo.band_height;
    let idx = (row - band * geo.band_height) * geo.width + col;
    bins.frags[band].push(Frag {
        idx: idx as u32,
        id,
        z,
    });
    bins.fragments += 1;
}

/// The segments and points among primitives `range` (after the triangles): their fragments
/// by the plain path's functions ([`SegmentSetup`], [`square_range`]), as `Frag`s.
fn lines_and_points(
    scene: &DeviceScene,
    opts: &RenderOptions,
    geo: Geometry,
    range: Range<usize>,
    bins: &mut Bins,
) {
    let (nt, ns) = (scene.triangles.len(), scene.segments.len());
    let (w, h) = (geo.width, geo.height);
    for p in range {
        let id = p as u32 + 1;
        let before = bins.fragments;
        if p < nt + ns {
            let Some(s) = SegmentSetup::new(&scene.segment(p - nt)) else {
                continue;
            };
            let Some((k0, k1)) = s.major_range(w, h) else {
                continue;
            };
            for k in k0..=k1 {
                let t = s.t_at(k);
                let z = lerp_attrs(&s.a.attrs, &s.b.attrs, t)[ATTR_Z];
                let Some((n0, n1)) = s.minor_range(s.minor_at(t), opts.line_width, w, h) else {
                    continue;
                };
                for n in n0..=n1 {
                    let (col, row) = if s.x_major { (k, n) } else { (n, k) };
                    emit_frag(bins, geo, col, row, id, z);
                }
            }
            bins.segments += usize::from(bins.fragments > before);
        } else {
            let d = scene.dot(p - nt - ns);
            if !d.is_finite() {
                continue;
            }
            let (Some((c0, c1)), Some((r0, r1))) = (
                square_range(d.x, opts.point_size, w),
                square_range(d.y, opts.point_size, h),
            ) else {
                continue;
            };
            for row in r0..=r1 {
                for col in c0..=c1 {
                    emit_frag(bins, geo, col, row, id, d.attrs[ATTR_Z]);
                }
            }
            bins.dots += 1;
        }
    }
}

/// How many triangles ahead the front end prefetches corners (measured: 64 and more halve the
/// cost of the gathers on the 4M torus, 16 gains little).
const PREFETCH_FRONT: usize = 128;

#[inline(always)]
fn front_end_chunk_impl(
    scene: &DeviceScene,
    fp: &[FrontPt],
    geo: Geometry,
    range: Range<usize>,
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

avx2_or_portable! {
    /// The triangles `range` culled or binned into `bins`.
    fn front_end_chunk(
        scene: &DeviceScene,
        fp: &[FrontPt],
        geo: Geometry,
        range: Range<usize>,
        bins: &mut Bins,
    ) => front_end_chunk_impl;
}

/// A triangle with a corner marked [`SLOW`]: `DeviceScene::triangle`'s rules and the plain
/// path's checks, without the integer cull.
#[inline(never)]
fn exact_triangle(scene: &DeviceScene, geo: Geometry, i: usize, bins: &mut Bins) {
    let tri = scene.triangle(i);
    if !tri.iter().all(RasterVertex::is_finite) {
        bins.nonfinite += 1;
        return;
    }
    let pt = |p: &RasterVertex| Pt {
        x: p.x,
        y: p.y,
        z: p.attrs[ATTR_Z],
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
