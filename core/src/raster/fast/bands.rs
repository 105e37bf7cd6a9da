//! The fast path's bands: the front end's records in, every pixel of each band written once
//! out. Pass 1 depth-tests the band's fragments keeping the winning triangle's id; pass 2
//! re-derives each covered pixel's attributes from its winner and shades it.

use std::mem::MaybeUninit;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::front::{Bins, Span};
use super::kernels::{
    depth_test_set, depth_test_span, init_fill, lock, prefetch, row_span, RowSpan,
};
#[cfg(target_arch = "x86_64")]
use super::kernels::{depth_test_span_avx2, row_spans4_avx2};
use super::{Exec, Geometry, Isa};
use crate::raster::plain::{lerp_attrs, SegmentSetup};
use crate::raster::{
    Attrs, DeviceScene, PixelShader, RasterVertex, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z, N_ATTRS,
};
use crate::shade::PhongLanes;

/// How the AVX2 pass 2 may shade a writer's triangle pixels 4 at a time (see
/// [`PixelWriter::lanes`]).
#[derive(Clone, Copy)]
pub(super) enum ColourLanes<'a> {
    /// The Phong colour bytes these lanes compute.
    Phong(&'a PhongLanes),
    /// The unlit or interpolated shader's colour bytes (rules without parameters).
    Plain,
}

/// Writes pixel `i` of a band's output: `Some(attrs)` for a covered pixel, `None` for the
/// background. Inlined into the bands' code (a closure would not be, and would lose AVX2's
/// `roundsd` for `ceil`).
pub(super) trait PixelWriter<O>: Sync {
    /// Pixel `i` is covered by a triangle fragment with these attributes (`None`: background).
    fn write(&self, out: &mut O, i: usize, attrs: Option<&Attrs>);

    /// Pixel `i` is covered by a segment or point fragment (always unlit).
    fn write_unlit(&self, out: &mut O, i: usize, attrs: &Attrs);

    /// Pixels `i..i + n` are background.
    #[inline(always)]
    fn background(&self, out: &mut O, i: usize, n: usize) {
        for k in i..i + n {
            self.write(out, k, None);
        }
    }

    /// `Some` when this writer's triangle pixels are the Phong colour bytes these lanes compute
    /// (then the AVX2 pass 2 shades them 4 at a time and hands them to [`Self::write_rgb`]).
    #[inline(always)]
    fn phong_lanes(&self) -> Option<&PhongLanes> {
        None
    }

    /// Pixel `i`'s colour bytes, computed by [`Self::phong_lanes`] (only called when that is
    /// `Some`).
    #[inline(always)]
    fn write_rgb(&self, out: &mut O, i: usize, c: [u8; 3]) {
        let _ = (out, i, c);
    }

    /// `Some` when this writer's triangle pixels are the colour bytes of the scene's shader
    /// (then the AVX2 pass 2 shades them 4 at a time and hands them to [`Self::write_rgb`] and
    /// [`Self::write_rgb4`]). By default the Phong lanes of [`Self::phong_lanes`].
    #[inline(always)]
    fn lanes(&self) -> Option<ColourLanes<'_>> {
        self.phong_lanes().map(ColourLanes::Phong)
    }

    /// Pixels `i..i + 4`'s colour bytes (as [`Self::write_rgb`] of each).
    #[inline(always)]
    fn write_rgb4(&self, out: &mut O, i: usize, c: &[[u8; 3]; 4]) {
        for (k, c) in c.iter().enumerate() {
            self.write_rgb(out, i + k, *c);
        }
    }

    /// The band's winning ids (0: uncovered), before pass 2 (which clears them); kept only by writers that return
    /// them ([`super::Renderer::render_with_ids`]).
    #[inline(always)]
    fn winners(&self, out: &mut O, ids: &[u32]) {
        let _ = (out, ids);
    }
}

/// Colour bytes: the shader's, or the background.
pub(super) struct RgbWriter {
    shader: PixelShader,
    bg: [u8; 3],
    /// The shader 4 lanes wide, when it is Phong.
    lanes: Option<PhongLanes>,
}

impl RgbWriter {
    pub(super) fn new(shader: PixelShader, bg: [u8; 3]) -> RgbWriter {
        let lanes = shader.phong_lanes();
        RgbWriter { shader, bg, lanes }
    }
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
    fn write_unlit(&self, out: &mut &mut [MaybeUninit<u8>], i: usize, attrs: &Attrs) {
        let c = PixelShader::Unlit.color_of(attrs);
        out[3 * i].write(c[0]);
        out[3 * i + 1].write(c[1]);
        out[3 * i + 2].write(c[2]);
    }

    #[inline(always)]
    fn phong_lanes(&self) -> Option<&PhongLanes> {
        self.lanes.as_ref()
    }

    #[inline(always)]
    fn write_rgb(&self, out: &mut &mut [MaybeUninit<u8>], i: usize, c: [u8; 3]) {
        out[3 * i].write(c[0]);
        out[3 * i + 1].write(c[1]);
        out[3 * i + 2].write(c[2]);
    }

    #[inline(always)]
    fn lanes(&self) -> Option<ColourLanes<'_>> {
        match self.shader {
            PixelShader::Phong { .. } => self.lanes.as_ref().map(ColourLanes::Phong),
            PixelShader::Unlit | PixelShader::Interpolated => Some(ColourLanes::Plain),
        }
    }

    #[inline(always)]
    fn write_rgb4(&self, out: &mut &mut [MaybeUninit<u8>], i: usize, c: &[[u8; 3]; 4]) {
        out[3 * i..3 * i + 12].write_copy_of_slice(c.as_flattened());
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

/// The shade map: the shader's shade, or NaN.
pub(super) struct ShadeWriter {
    pub(super) shader: PixelShader,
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
    fn write_unlit(&self, out: &mut &mut [MaybeUninit<f32>], i: usize, attrs: &Attrs) {
        out[i].write(PixelShader::Unlit.shade_of(attrs) as f32);
    }

    #[inline(always)]
    fn background(&self, out: &mut &mut [MaybeUninit<f32>], i: usize, n: usize) {
        out[i..i + n].fill(MaybeUninit::new(f32::NAN));
    }
}

/// Scratch of the band being rendered, reused from band to band.
#[derive(Default)]
pub(super) struct Scratch {
    /// The band's depth, when the caller keeps no depth buffer (it stays in the cache).
    depth: Vec<f64>,
    /// The band's winning ids; all 0 between bands (pass 2 clears the ids it reads), so that
    /// a band need not clear them first.
    ids: Vec<u32>,
    runs: Vec<Run>,
    /// Spans of the band's tall triangles, computed before they are depth-tested.
    spans: Vec<Span>,
}

/// Band scratch kept by a [`super::Renderer`], one slot per worker (by rayon's thread index),
/// so that a worker finds its own scratch warm in its cache. A slot found empty (two renders
/// on one worker index at once) is filled afresh.
#[derive(Default)]
pub(super) struct ScratchPool(Mutex<Vec<Option<Scratch>>>);

impl ScratchPool {
    fn take(&self) -> (usize, Scratch) {
        let slot = rayon::current_thread_index().unwrap_or(0);
        let s = lock(&self.0).get_mut(slot).and_then(Option::take);
        (slot, s.unwrap_or_default())
    }

    fn give_back(&self, slot: usize, s: Scratch) {
        let mut pool = lock(&self.0);
        if pool.len() <= slot {
            pool.resize_with(slot + 1, || None);
        }
        pool[slot] = Some(s);
    }

    /// Frees everything kept.
    pub(super) fn clear(&self) {
        *lock(&self.0) = Vec::new();
    }
}

/// What one band (or all of them, summed) did.
#[derive(Default)]
pub(super) struct BandStats {
    pub(super) raster: Duration,
    pub(super) shade: Duration,
    pub(super) fragments: u64,
    pub(super) kept: u64,
}

/// What every band of one render reads.
pub(super) struct BandJob<'a, W> {
    pub(super) scene: &'a DeviceScene,
    pub(super) geo: Geometry,
    pub(super) bins: &'a [Bins],
    pub(super) depth_test: bool,
    pub(super) write: W,
}

/// One band's depth: its part of the caller's depth buffer, or `None` for the worker's own
/// (band-sized, reused; the image's depth is then never written to memory).
type BandDepth<'d> = Option<&'d mut [MaybeUninit<f64>]>;

/// Renders every band: pass 1 then pass 2, writing pixel `i` of band `b` into `outs[b]`
/// through `job.write`; `depth`, when given, is every band's depth, one after the other
/// (filled as the plain path's depth buffer), else each band's depth stays in its worker's
/// scratch. Returns the stats summed over the bands.
pub(super) fn band_phase<O: Send, W: PixelWriter<O>>(
    exec: &Exec,
    isa: Isa,
    pool: &ScratchPool,
    job: &BandJob<'_, W>,
    depth: Option<&mut [MaybeUninit<f64>]>,
    outs: Vec<O>,
) -> BandStats {
    let geo = job.geo;
    if geo.width == 0 || geo.height == 0 {
        return BandStats::default();
    }
    let band_px = geo.band_px();
    let depths: Vec<BandDepth> = match depth {
        Some(d) => d.chunks_mut(band_px).map(Some).collect(),
        None => (0..geo.bands).map(|_| None).collect(),
    };
    let one = |(b, (d, mut o)): (usize, (BandDepth, O))| -> BandStats {
        let (slot, mut s) = pool.take();
        let st = render_band(isa, job, b, d, &mut s, &mut o);
        pool.give_back(slot, s);
        st
    };
    let per_band: Vec<BandStats> = if exec.is_seq() {
        depths.into_iter().zip(outs).enumerate().map(one).collect()
    } else {
        depths
            .into_par_iter()
            .zip(outs.into_par_iter())
            .enumerate()
            .with_max_len(1)
            .map(one)
            .collect()
    };
    let mut sum = BandStats::default();
    for b in per_band {
        sum.raster += b.raster;
        sum.shade += b.shade;
        sum.fragments += b.fragments;
        sum.kept += b.kept;
    }
    sum
}

#[inline(always)]
fn render_band_impl<const AVX: bool, O, W: PixelWriter<O>>(
    job: &BandJob<'_, W>,
    band: usize,
    depth: BandDepth,
    scratch: &mut Scratch,
    out: &mut O,
) -> BandStats {
    let t0 = Instant::now();
    let geo = job.geo;
    let row0 = band * geo.band_height;
    let rows = geo.band_height.min(geo.height - row0);
    let n = rows * geo.width;
    let Scratch {
        depth: own_depth,
        ids,
        runs,
        spans,
    } = scratch;
    let depth = match depth {
        Some(d) => init_fill(&mut d[..n], -1.0),
        None => {
            // Not cleared: an uncovered pixel's depth is never read (`wins` takes it as -1,
            // pass 2 reads covered pixels only).
            own_depth.resize(n, -1.0);
            &mut own_depth[..n]
        }
    };
    // Zeros from the last band (see `Scratch::ids`); new elements are zeros too.
    ids.resize(n, 0);
    let ids = &mut ids[..n];
    let band_rows = BandRows { band, row0, rows };
    let fragments = if job.depth_test {
        pass1::<AVX, true>(geo, job.bins, band_rows, depth, ids, spans)
    } else {
        pass1::<AVX, false>(geo, job.bins, band_rows, depth, ids, spans)
    };
    let t1 = Instant::now();
    job.write.winners(out, ids);
    let (scene, write) = (job.scene, &job.write);
    // One instance per shader and per colour rule, so that the per-slot rules fold away.
    macro_rules! pass2_for {
        ($n:literal, $slots:ty) => {
            if scene.cell_colors.is_some() {
                pass2::<AVX, _, $n, $slots, true>(
                    scene, geo, band_rows, ids, depth, runs, out, write,
                )
            } else {
                pass2::<AVX, _, $n, $slots, false>(
                    scene, geo, band_rows, ids, depth, runs, out, write,
                )
            }
        };
    }
    let kept = match scene.shader {
        PixelShader::Unlit => pass2_for!(3, UnlitSlots),
        PixelShader::Interpolated => pass2_for!(4, InterpolatedSlots),
        PixelShader::Phong { .. } => pass2_for!(6, PhongSlots),
    };
    BandStats {
        raster: t1 - t0,
        shade: t1.elapsed(),
        fragments,
        kept,
    }
}

/// Band `band`: pass 1 into `depth` (or the scratch's) and the scratch's ids, then pass 2 into `out`; compiled
/// twice as `avx2_or_portable!` does, the AVX2 copy with pass 2's 4-lane Phong shading.
#[inline]
fn render_band<O, W: PixelWriter<O>>(
    isa: Isa,
    job: &BandJob<'_, W>,
    band: usize,
    depth: BandDepth,
    scratch: &mut Scratch,
    out: &mut O,
) -> BandStats {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<O, W: PixelWriter<O>>(
            job: &BandJob<'_, W>,
            band: usize,
            depth: BandDepth,
            scratch: &mut Scratch,
            out: &mut O,
        ) -> BandStats {
            render_band_impl::<true, O, W>(job, band, depth, scratch, out)
        }
        if isa == Isa::Avx2 {
            // SAFETY: `Isa::Avx2` is only chosen when the CPU has AVX2 (`Isa::resolve`).
            return unsafe { avx2(job, band, depth, scratch, out) };
        }
    }
    let _ = isa;
    render_band_impl::<false, O, W>(job, band, depth, scratch, out)
}

/// Which rows of the image a band holds.
#[derive(Debug, Clone, Copy)]
struct BandRows {
    band: usize,
    /// The band's first row in the image.
    row0: usize,
    /// How many rows it has (the last band may have fewer).
    rows: usize,
}

/// Pass 1 of one band: every record's fragments depth-tested. Returns the number of fragments
/// of the big triangles (the front end counted the others).
#[inline(always)]
fn pass1<const AVX: bool, const DT: bool>(
    geo: Geometry,
    bins: &[Bins],
    b: BandRows,
    depth: &mut [f64],
    ids: &mut [u32],
    spans: &mut Vec<Span>,
) -> u64 {
    let w = geo.width;
    let mut fragments = 0u64;
    for bin in bins {
        for f in &bin.frags[b.band] {
            depth_test_set::<DT>(depth, ids, f.idx as usize, f.z, f.id);
        }
        for s in &bin.spans[b.band] {
            let i = s.row as usize * w + s.g.c0 as usize;
            span_test::<AVX, DT>(&mut depth[i..], &mut ids[i..], &s.g, s.id);
        }
        // The tall triangles' spans first, then their depth tests: two tight loops overlap
        // far better than one that waits on each span's divisions before testing it.
        spans.clear();
        for t in &bin.bigs[b.band] {
            let first = (t.r0 as usize).max(b.row0);
            let last = (t.r1 as usize).min(b.row0 + b.rows - 1);
            let mut r = first;
            #[cfg(target_arch = "x86_64")]
            if AVX {
                while r + 3 <= last {
                    // SAFETY: `AVX` is only true in the AVX2 copy.
                    let four = unsafe { row_spans4_avx2(&t.s, r as f64, w) };
                    for (k, g) in four.into_iter().enumerate() {
                        if let Some(g) = g {
                            spans.push(Span {
                                id: t.id,
                                row: (r + k - b.row0) as u32,
                                g,
                            });
                        }
                    }
                    r += 4;
                }
            }
            while r <= last {
                if let Some(g) = row_span(&t.s, r as f64, w) {
                    spans.push(Span {
                        id: t.id,
                        row: (r - b.row0) as u32,
                        g,
                    });
                }
                r += 1;
            }
        }
        for s in spans.iter() {
            fragments += u64::from(s.g.c1 - s.g.c0 + 1);
            let i = s.row as usize * w + s.g.c0 as usize;
            span_test::<AVX, DT>(&mut depth[i..], &mut ids[i..], &s.g, s.id);
        }
    }
    fragments
}

/// [`depth_test_span`], 4 pixels at a time in the AVX2 copy.
#[inline(always)]
fn span_test<const AVX: bool, const DT: bool>(
    depth: &mut [f64],
    ids: &mut [u32],
    g: &RowSpan,
    id: u32,
) {
    #[cfg(target_arch = "x86_64")]
    if AVX {
        // SAFETY: `AVX` is only true in the AVX2 copy.
        return unsafe { depth_test_span_avx2::<DT>(depth, ids, g, id) };
    }
    depth_test_span::<DT>(depth, ids, g, id)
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

    /// Whether `lanes` shade this shader's pixels.
    fn lanes_fit(lanes: &ColourLanes) -> bool;

    /// Four pixels' colour bytes from their slots `v[slot][lane]` (`lanes` fit).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    unsafe fn pixels_avx2(lanes: &ColourLanes, v: &[[f64; 4]; N]) -> [[u8; 3]; 4];
}

struct UnlitSlots;
impl Slots<3> for UnlitSlots {
    const SLOTS: [usize; 3] = [ATTR_R, ATTR_R + 1, ATTR_R + 2];

    #[inline(always)]
    fn lanes_fit(lanes: &ColourLanes) -> bool {
        matches!(lanes, ColourLanes::Plain)
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn pixels_avx2(_: &ColourLanes, v: &[[f64; 4]; 3]) -> [[u8; 3]; 4] {
        // SAFETY: the caller's AVX2.
        unsafe { crate::shade::color_pixels_avx2(v) }
    }
}

struct InterpolatedSlots;
impl Slots<4> for InterpolatedSlots {
    const SLOTS: [usize; 4] = [ATTR_R, ATTR_R + 1, ATTR_R + 2, ATTR_SHADE];

    #[inline(always)]
    fn lanes_fit(lanes: &ColourLanes) -> bool {
        matches!(lanes, ColourLanes::Plain)
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn pixels_avx2(_: &ColourLanes, v: &[[f64; 4]; 4]) -> [[u8; 3]; 4] {
        // SAFETY: the caller's AVX2.
        unsafe { crate::shade::shaded_pixels_avx2(v) }
    }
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

    #[inline(always)]
    fn lanes_fit(lanes: &ColourLanes) -> bool {
        matches!(lanes, ColourLanes::Phong(_))
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn pixels_avx2(lanes: &ColourLanes, v: &[[f64; 4]; 6]) -> [[u8; 3]; 4] {
        let ColourLanes::Phong(lanes) = lanes else {
            unreachable!("pass 2 takes only lanes that fit (`lanes_fit`)")
        };
        // SAFETY: the caller's AVX2.
        unsafe { lanes.pixels_avx2(v) }
    }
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
    /// `CELL`: the scene has cell colours (`scene.cell_colors.is_some()`).
    #[inline(always)]
    fn new<S: Slots<N>, const CELL: bool>(scene: &DeviceScene, id: u32, y: f64) -> RowEnds<N> {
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
        let cell = match &scene.cell_colors {
            Some(c) if CELL => c.triangles[i],
            _ => [0.0; 3],
        };
        // Slot `k` of a corner with `DeviceScene::triangle`'s rules: a cell colour on every
        // corner, else with flat colour corner 0's colour; with face shading the triangle's
        // shade.
        let value = |p: &RasterVertex, k: usize| -> f64 {
            let slot = S::SLOTS[k];
            let color = (ATTR_R..ATTR_R + 3).contains(&slot);
            if CELL && color {
                cell[slot - ATTR_R]
            } else if flat && color {
                p0.attrs[slot]
            } else if slot == ATTR_SHADE {
                face.unwrap_or(p.attrs[slot])
            } else {
                p.attrs[slot]
            }
        };
        // `row_intercepts`: the long edge, then the active short edge.
        let edge = |a: &RasterVertex, b: &RasterVertex| {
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

#[cfg(target_arch = "x86_64")]
impl<const N: usize> RowEnds<N> {
    /// Lane `j` of a group whose lane 0 is column `first`: its `t` and slots computed 4 lanes
    /// wide with the scalar code's operations.
    ///
    /// # Safety
    /// The CPU must have AVX2; inlined into the AVX2 copy (a closure there would not inherit
    /// its target features, nor inline the intrinsics).
    #[inline(always)]
    unsafe fn slots_avx2(&self, first: f64) -> [std::arch::x86_64::__m256d; N] {
        use std::arch::x86_64::*;
        let lane_ids = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
        let cols = _mm256_add_pd(_mm256_set1_pd(first), lane_ids);
        let t = if self.dx != 0.0 {
            _mm256_div_pd(
                _mm256_sub_pd(cols, _mm256_set1_pd(self.xl)),
                _mm256_set1_pd(self.dx),
            )
        } else {
            _mm256_setzero_pd()
        };
        let mut x = [_mm256_setzero_pd(); N];
        for (k, x) in x.iter_mut().enumerate() {
            let (l, r) = (self.l[k], self.r[k]);
            *x = _mm256_add_pd(_mm256_set1_pd(l), _mm256_mul_pd(t, _mm256_set1_pd(r - l)));
        }
        x
    }
}

/// Prefetch distances (in runs) for the winner's triangle record and for its corners: pass 2
/// visits triangles in screen order, far apart in memory, and the shading between two visits
/// is too long for the out-of-order window to overlap the misses by itself.
const PREFETCH_TRI: usize = 12;
const PREFETCH_POINTS: usize = 6;

/// Pass 2 of one band: every pixel written once, shaded from its winner; `ids` left all 0.
/// Returns the number of covered pixels.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pass2<const AVX: bool, O, const N: usize, S: Slots<N>, const CELL: bool>(
    scene: &DeviceScene,
    geo: Geometry,
    b: BandRows,
    ids: &mut [u32],
    depth: &[f64],
    runs: &mut Vec<Run>,
    out: &mut O,
    write: &impl PixelWriter<O>,
) -> u64 {
    let w = geo.width;
    runs.clear();
    let mut kept = 0u64;
    for r in 0..b.rows {
        let row = &mut ids[r * w..(r + 1) * w];
        let mut c = 0;
        let first_run = runs.len();
        while c < w {
            let id = row[c];
            let c0 = c;
            c = run_end::<AVX>(row, c + 1, id);
            if id == 0 {
                write.background(out, r * w + c0, c - c0);
            } else {
                runs.push(Run {
                    row: r as u32,
                    c0: c0 as u32,
                    c1: c as u32 - 1,
                    id,
                });
            }
        }
        // Read once: cleared for the next band (see `Scratch::ids`), once the whole row is read:
        // 8 ids at a time, spilling past a run's end (a `fill` per run cost a `memset` call per
        // ~4 pixels; the whole row, more).
        for run in &runs[first_run..] {
            let (mut k, end) = (run.c0 as usize, run.c1 as usize + 1);
            while k < end {
                if k + 8 <= w {
                    row[k..k + 8].copy_from_slice(&[0; 8]);
                } else {
                    row[k..end].fill(0);
                }
                k += 8;
            }
        }
    }
    let tris = &scene.triangles;
    let points = &scene.points;
    let nt = tris.len();
    // The AVX2 copy shades triangle pixels 4 at a time when the writer's lanes fit the shader:
    // pixels of short runs wait in `queue` until 4 are there, 4 pixels of one run go straight
    // through.
    #[cfg(target_arch = "x86_64")]
    let lanes = if AVX {
        write.lanes().filter(S::lanes_fit)
    } else {
        None
    };
    #[cfg(target_arch = "x86_64")]
    let mut queue = Queue::<N>::new();
    for k in 0..runs.len() {
        if let Some(ahead) = runs.get(k + PREFETCH_TRI).filter(|r| r.id as usize <= nt) {
            prefetch(&tris[ahead.id as usize - 1]);
        }
        if let Some(ahead) = runs
            .get(k + PREFETCH_POINTS)
            .filter(|r| r.id as usize <= nt)
        {
            for &p in &tris[ahead.id as usize - 1] {
                let p = &points[p as usize] as *const RasterVertex;
                prefetch(p);
                prefetch(p.wrapping_byte_add(std::mem::size_of::<RasterVertex>() - 8));
            }
        }
        let run = runs[k];
        kept += u64::from(run.c1 - run.c0 + 1);
        if run.id as usize > nt {
            line_or_point_run(scene, w, b, run, depth, out, write);
            continue;
        }
        let e = RowEnds::<N>::new::<S, CELL>(scene, run.id, (b.row0 + run.row as usize) as f64);
        let base = run.row as usize * w;
        #[cfg(target_arch = "x86_64")]
        if let Some(lanes) = &lanes {
            // SAFETY: `lanes` is only `Some` in the AVX2 copy (`AVX`).
            unsafe { queue.run_avx2::<S, O>(lanes, &e, base, run.c0, run.c1, out, write) };
            continue;
        }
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
    }
    #[cfg(target_arch = "x86_64")]
    if let Some(lanes) = &lanes {
        // SAFETY: as above.
        unsafe { queue.flush_avx2::<S, O>(lanes, out, write) };
    }
    kept
}

/// `LANE_MASKS[hi][lo]`: all ones in lanes `lo..=hi`, the lanes a top-up of the queue fills.
#[cfg(target_arch = "x86_64")]
const LANE_MASKS: [[[i64; 4]; 4]; 4] = {
    let mut m = [[[0; 4]; 4]; 4];
    let mut hi = 0;
    while hi < 4 {
        let mut lo = 0;
        while lo <= hi {
            let mut j = lo;
            while j <= hi {
                m[hi][lo][j] = -1;
                j += 1;
            }
            lo += 1;
        }
        hi += 1;
    }
    m
};

/// Triangle pixels waiting for a full batch of 4: `v[slot][lane]` and each lane's pixel index.
#[cfg(target_arch = "x86_64")]
struct Queue<const N: usize> {
    len: usize,
    idx: [usize; 4],
    v: [[f64; 4]; N],
}

#[cfg(target_arch = "x86_64")]
impl<const N: usize> Queue<N> {
    fn new() -> Queue<N> {
        Queue {
            len: 0,
            idx: [0; 4],
            v: [[0.0; 4]; N],
        }
    }

    /// Shades the run `c0..=c1` of the row starting at pixel `base`, ends `e`.
    ///
    /// # Safety
    /// The CPU must have AVX2; called only from the AVX2 copy of the bands' code, into which
    /// it is inlined (a call per run costs its register saves: runs average ~4 pixels).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn run_avx2<S: Slots<N>, O>(
        &mut self,
        lanes: &ColourLanes,
        e: &RowEnds<N>,
        base: usize,
        c0: u32,
        c1: u32,
        out: &mut O,
        write: &impl PixelWriter<O>,
    ) {
        use std::arch::x86_64::*;
        let mut c = c0;
        if self.len > 0 {
            // Top up the waiting pixels: the next `take` pixels of the run go to lanes
            // `len..len + take`, lane `j` column `c + j - len` (the other lanes keep theirs).
            let len = self.len;
            let take = ((c1 - c) as usize + 1).min(4 - len);
            // SAFETY: the caller's AVX2.
            let x = unsafe { e.slots_avx2(f64::from(c) - len as f64) };
            // SAFETY: 4 i64 of a [i64; 4].
            let mask = unsafe {
                _mm256_castsi256_pd(_mm256_loadu_si256(
                    LANE_MASKS[len + take - 1][len].as_ptr().cast(),
                ))
            };
            for (q, x) in self.v.iter_mut().zip(x) {
                // SAFETY: 4 f64 from and into a [f64; 4].
                unsafe {
                    let old = _mm256_loadu_pd(q.as_ptr());
                    _mm256_storeu_pd(q.as_mut_ptr(), _mm256_blendv_pd(old, x, mask));
                }
            }
            // Lanes `len..4` get their columns' pixels (those past `len + take` are
            // overwritten before they are read): 4 fixed stores, not a loop of `take`.
            let i = (base + c as usize).wrapping_sub(len);
            for j in 0..4 {
                if j >= len {
                    self.idx[j] = i.wrapping_add(j);
                }
            }
            self.len += take;
            c += take as u32;
            if self.len < 4 {
                return;
            }
            // SAFETY: the caller's AVX2.
            unsafe { self.flush_avx2::<S, O>(lanes, out, write) };
        }
        // Whole groups of 4 pixels straight through, their 12 bytes written at once.
        let mut v = [[0.0; 4]; N];
        while c1 >= c + 3 {
            // SAFETY: the caller's AVX2.
            for (v, x) in v.iter_mut().zip(unsafe { e.slots_avx2(f64::from(c)) }) {
                // SAFETY: 4 f64 into a [f64; 4].
                unsafe { _mm256_storeu_pd(v.as_mut_ptr(), x) };
            }
            // SAFETY: the caller's AVX2.
            let px = unsafe { S::pixels_avx2(lanes, &v) };
            write.write_rgb4(out, base + c as usize, &px);
            c += 4;
        }
        // The last 1 to 3 pixels wait in the (empty) queue, in lanes 0.. (the others are
        // overwritten or padded before they are shaded).
        if c <= c1 {
            // SAFETY: the caller's AVX2.
            for (q, x) in self.v.iter_mut().zip(unsafe { e.slots_avx2(f64::from(c)) }) {
                // SAFETY: 4 f64 into a [f64; 4].
                unsafe { _mm256_storeu_pd(q.as_mut_ptr(), x) };
            }
            let i = base + c as usize;
            self.idx = [i, i + 1, i + 2, i + 3];
            self.len = (c1 - c) as usize + 1;
        }
    }

    /// Shades the waiting pixels (the empty lanes repeat lane 0) and empties the queue.
    ///
    /// # Safety
    /// The CPU must have AVX2; inlined into the AVX2 copy as [`Self::run_avx2`].
    #[inline(always)]
    unsafe fn flush_avx2<S: Slots<N>, O>(
        &mut self,
        lanes: &ColourLanes,
        out: &mut O,
        write: &impl PixelWriter<O>,
    ) {
        if self.len == 0 {
            return;
        }
        for lane in self.len..4 {
            for k in 0..N {
                self.v[k][lane] = self.v[k][0];
            }
        }
        // SAFETY: the caller's AVX2.
        let px = unsafe { S::pixels_avx2(lanes, &self.v) };
        if self.len == 4 && self.idx[3] == self.idx[0] + 3 {
            write.write_rgb4(out, self.idx[0], &px);
        } else {
            for (lane, px) in px.iter().enumerate().take(self.len) {
                write.write_rgb(out, self.idx[lane], *px);
            }
        }
        self.len = 0;
    }
}

/// The first column from `c` on whose id is not `id` (`row.len()` when there is none); the
/// AVX2 copy compares 8 ids at a time.
#[inline(always)]
fn run_end<const AVX: bool>(row: &[u32], c: usize, id: u32) -> usize {
    #[cfg(target_arch = "x86_64")]
    if AVX {
        // SAFETY: `AVX` is only true in the AVX2 copy.
        return unsafe { run_end_avx2(row, c, id) };
    }
    c + row[c.min(row.len())..]
        .iter()
        .position(|&x| x != id)
        .unwrap_or(row.len() - c.min(row.len()))
}

/// [`run_end`], 8 ids at a time.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn run_end_avx2(row: &[u32], mut c: usize, id: u32) -> usize {
    use std::arch::x86_64::*;
    let want = _mm256_set1_epi32(id as i32);
    while c + 8 <= row.len() {
        // SAFETY: `c + 8 <= row.len()`: 8 u32 inside `row`.
        let ids = unsafe { _mm256_loadu_si256(row.as_ptr().add(c).cast()) };
        let same = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(ids, want)));
        let differ = !same & 0xff;
        if differ != 0 {
            return c + differ.trailing_zeros() as usize;
        }
        c += 8;
    }
    while c < row.len() && row[c] == id {
        c += 1;
    }
    c
}

/// A run won by a segment or a point: each pixel's attributes as the plain path computes them
/// (a segment's `t` from the pixel's major coordinate, `a + t (b - a)`; a point's own), z from
/// the depth buffer (the same bits), written unlit.
#[inline(never)]
fn line_or_point_run<O>(
    scene: &DeviceScene,
    w: usize,
    b: BandRows,
    run: Run,
    depth: &[f64],
    out: &mut O,
    write: &impl PixelWriter<O>,
) {
    let (nt, ns) = (scene.triangles.len(), scene.segments.len());
    let p = run.id as usize - 1 - nt;
    let row = b.row0 + run.row as usize;
    let base = run.row as usize * w;
    if p < ns {
        let seg = SegmentSetup::new(&scene.segment(p));
        for c in run.c0..=run.c1 {
            let i = base + c as usize;
            let Some(s) = &seg else {
                // Not reached: a segment with a non-finite value has no fragment. Every pixel
                // must still be written once.
                write.write(out, i, None);
                continue;
            };
            let t = s.t_at(if s.x_major { c as usize } else { row });
            let mut attrs = lerp_attrs(&s.a.attrs, &s.b.attrs, t);
            attrs[ATTR_Z] = depth[i];
            write.write_unlit(out, i, &attrs);
        }
    } else {
        let mut attrs = scene.dot(p - ns).attrs;
        for c in run.c0..=run.c1 {
            let i = base + c as usize;
            attrs[ATTR_Z] = depth[i];
            write.write_unlit(out, i, &attrs);
        }
    }
}

#[cfg(test)]
mod tests {
    /// Each top-up mask selects exactly lanes `lo..=hi` (worked out by hand: lane `j` is
    /// all ones iff `lo <= j <= hi`), so a top-up keeps the waiting lanes and fills the rest.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lane_masks_select_lo_to_hi() {
        assert_eq!(super::LANE_MASKS[3][1], [0, -1, -1, -1]);
        assert_eq!(super::LANE_MASKS[2][2], [0, 0, -1, 0]);
        for hi in 0..4 {
            for lo in 0..=hi {
                for j in 0..4 {
                    let want = if lo <= j && j <= hi { -1 } else { 0 };
                    assert_eq!(
                        super::LANE_MASKS[hi][lo][j],
                        want,
                        "hi {hi} lo {lo} lane {j}"
                    );
                }
            }
        }
    }
}
