//! The fast path's shared kernels: a triangle's corners (x, y, z) and a row in, that row's span
//! and its fragments' depths out, as the plain path computes them; the depth test of the
//! `(z, id)` order; and the macro that compiles a hot loop twice (AVX2 and portable).

use std::mem::MaybeUninit;
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::raster::plain::clipped_range;

/// Defines `$name(isa, args..)`, which runs `$imp(args..)` compiled for AVX2 when `isa` is
/// `Isa::Avx2` and as portable code otherwise: one source, two compilations. `$imp` must be
/// `#[inline(always)]` so that its body (and what it inlines) is compiled inside each copy.
///
/// Why AVX2 helps without changing a bit: the copy gets SSE4.1's `roundsd` for `ceil`/`floor`
/// (instead of a libm call) and wider lanes for the compiler's vectorization; both do the same
/// IEEE operations per lane, and nothing contracts into FMA without `mul_add`.
macro_rules! avx2_or_portable {
    (
        $(#[$attr:meta])*
        fn $name:ident $(<$($g:ident $(: $b:path)?),*>)?
            ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? => $imp:path;
    ) => {
        $(#[$attr])*
        #[inline]
        pub(super) fn $name $(<$($g $(: $b)?),*>)? (
            isa: $crate::raster::fast::Isa,
            $($arg: $ty),*
        ) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                $(#[$attr])*
                #[target_feature(enable = "avx2")]
                unsafe fn avx2 $(<$($g $(: $b)?),*>)? ($($arg: $ty),*) $(-> $ret)? {
                    $imp($($arg),*)
                }
                if isa == $crate::raster::fast::Isa::Avx2 {
                    // SAFETY: `Isa::Avx2` is only chosen when the CPU has AVX2 (`Isa::resolve`).
                    return unsafe { avx2($($arg),*) };
                }
            }
            let _ = isa;
            $imp($($arg),*)
        }
    };
}
pub(super) use avx2_or_portable;

/// Locks a pool; a panic elsewhere leaves only reusable memory behind, so poisoning is ignored.
pub(super) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A corner reduced to what visibility needs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pt {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
}

/// One row's span: columns `c0..=c1` and what a fragment's z needs.
#[derive(Debug, Clone, Copy)]
pub(super) struct RowSpan {
    pub(super) c0: u32,
    pub(super) c1: u32,
    pub(super) xl: f64,
    pub(super) dx: f64,
    pub(super) zl: f64,
    pub(super) dz: f64,
}

impl RowSpan {
    /// The plain path's z at column `c`: `t = (c - x_left) / dx` (0 for a zero-width span),
    /// `z_left + t (z_right - z_left)`.
    #[inline(always)]
    pub(super) fn z_at(&self, c: u32) -> f64 {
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
pub(super) fn row_span(s: &[Pt; 3], y: f64, width: usize) -> Option<RowSpan> {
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

/// [`row_span`] of the 4 rows `y0 .. y0 + 3` at once, lane by lane the same IEEE operations
/// (the long edge, the active short edge chosen per row, `clipped_range`'s `ceil441`, `floor441`
/// and clamps).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn row_spans4_avx2(s: &[Pt; 3], y0: f64, width: usize) -> [Option<RowSpan>; 4] {
    use std::arch::x86_64::*;
    let set1 = |x: f64| _mm256_set1_pd(x);
    let [lo, mid, hi] = s;
    let y = _mm256_add_pd(set1(y0), _mm256_setr_pd(0.0, 1.0, 2.0, 3.0));
    // a + t (b - a) with t = (y - a.y) / (b.y - a.y), per lane.
    let tl = _mm256_div_pd(_mm256_sub_pd(y, set1(lo.y)), set1(hi.y - lo.y));
    let x_long = _mm256_add_pd(set1(lo.x), _mm256_mul_pd(tl, set1(hi.x - lo.x)));
    let z_long = _mm256_add_pd(set1(lo.z), _mm256_mul_pd(tl, set1(hi.z - lo.z)));
    // `use_lower`: below mid.y when `mid.y != lo.y`, from mid.y on when `hi.y == mid.y`.
    let all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    let none = _mm256_setzero_pd();
    let below = _mm256_cmp_pd::<_CMP_LT_OQ>(y, set1(mid.y));
    let use_lower = _mm256_blendv_pd(
        if hi.y == mid.y { all } else { none },
        if mid.y != lo.y { all } else { none },
        below,
    );
    // The active short edge `(a, b)`: `(lo, mid)` or `(mid, hi)`, its terms chosen per lane.
    let pick = |lower: f64, upper: f64| _mm256_blendv_pd(set1(upper), set1(lower), use_lower);
    let ay = pick(lo.y, mid.y);
    let ts = _mm256_div_pd(_mm256_sub_pd(y, ay), pick(mid.y - lo.y, hi.y - mid.y));
    let x_short = _mm256_add_pd(
        pick(lo.x, mid.x),
        _mm256_mul_pd(ts, pick(mid.x - lo.x, hi.x - mid.x)),
    );
    let z_short = _mm256_add_pd(
        pick(lo.z, mid.z),
        _mm256_mul_pd(ts, pick(mid.z - lo.z, hi.z - mid.z)),
    );
    let short_left = _mm256_cmp_pd::<_CMP_LT_OQ>(x_short, x_long);
    let xl = _mm256_blendv_pd(x_long, x_short, short_left);
    let xr = _mm256_blendv_pd(x_short, x_long, short_left);
    let zl = _mm256_blendv_pd(z_long, z_short, short_left);
    let zr = _mm256_blendv_pd(z_short, z_long, short_left);
    // `clipped_range(xl, xr, width)`: NaN ends give no columns; `max(0)` and `min(w - 1)` of
    // non-NaN values (`_mm256_max_pd`/`_mm256_min_pd` agree with `f64::max`/`min` there).
    let first = _mm256_max_pd(
        _mm256_round_pd::<{ _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC }>(_mm256_sub_pd(
            xl,
            set1(0.00001),
        )),
        none,
    );
    let last = _mm256_min_pd(
        _mm256_round_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(_mm256_add_pd(
            xr,
            set1(0.00001),
        )),
        set1(width as f64 - 1.0),
    );
    let ordered = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_ORD_Q>(xl, xr),
        _mm256_cmp_pd::<_CMP_LE_OQ>(first, last),
    );
    let ok = _mm256_movemask_pd(ordered);
    let st = |v: __m256d| {
        let mut a = [0.0; 4];
        // SAFETY: 4 f64 into a [f64; 4].
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
        a
    };
    let (first, last) = (st(first), st(last));
    let (xl, dx) = (st(xl), st(_mm256_sub_pd(xr, xl)));
    let (zl, dz) = (st(zl), st(_mm256_sub_pd(zr, zl)));
    let mut out = [None; 4];
    for (k, o) in out.iter_mut().enumerate() {
        if ok & (1 << k) != 0 {
            *o = Some(RowSpan {
                c0: first[k] as u32,
                c1: last[k] as u32,
                xl: xl[k],
                dx: dx[k],
                zl: zl[k],
                dz: dz[k],
            });
        }
    }
    out
}

/// Fills `s` with `v` and returns it as initialised.
#[inline(always)]
pub(super) fn init_fill<T: Copy>(s: &mut [MaybeUninit<T>], v: T) -> &mut [T] {
    for x in s.iter_mut() {
        x.write(v);
    }
    // SAFETY: every element was just written, and `MaybeUninit<T>` has `T`'s layout.
    unsafe { &mut *(s as *mut [MaybeUninit<T>] as *mut [T]) }
}

/// Whether fragment `(z, id)` beats the stored `(zb, ib)` (see the module docs of `fast`). An
/// uncovered pixel (`ib == 0`) has the initial depth -1 whatever `zb` holds, so that a band's
/// own depth need not be cleared.
#[inline(always)]
pub(super) fn wins<const DT: bool>(z: f64, id: u32, zb: f64, ib: u32) -> bool {
    if DT {
        let zb = if ib == 0 { -1.0 } else { zb };
        (z > zb) | ((z == zb) & (id > ib))
    } else {
        id > ib
    }
}

/// Keeps fragment `(z, id)` at pixel `i` when it wins.
#[inline(always)]
pub(super) fn depth_test_set<const DT: bool>(
    depth: &mut [f64],
    ids: &mut [u32],
    i: usize,
    z: f64,
    id: u32,
) {
    if wins::<DT>(z, id, depth[i], ids[i]) {
        depth[i] = z;
        ids[i] = id;
    }
}

/// Depth-tests a span's fragments: `depth` and `ids` start at column `g.c0`. Branch-free, so
/// that it vectorizes (the same IEEE operations per lane as [`RowSpan::z_at`]).
#[inline(always)]
pub(super) fn depth_test_span<const DT: bool>(
    depth: &mut [f64],
    ids: &mut [u32],
    g: &RowSpan,
    id: u32,
) {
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

/// [`depth_test_span`] 4 pixels at a time, the last group masked: per lane the same IEEE
/// operations (`t = (c - x_left) / dx`, `z_left + t dz`, the `(z, id)` order), without the
/// scalar tail that short spans spend most of their time in.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn depth_test_span_avx2<const DT: bool>(
    depth: &mut [f64],
    ids: &mut [u32],
    g: &RowSpan,
    id: u32,
) {
    use std::arch::x86_64::*;
    let n = (g.c1 - g.c0) as usize + 1;
    let (depth, ids) = (&mut depth[..n], &mut ids[..n]);
    let lanes = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
    let lane_ids = _mm256_setr_epi64x(0, 1, 2, 3);
    // The 32-bit halves holding each 64-bit lane's mask, for the 4 ids.
    let low_halves = _mm256_setr_epi32(0, 2, 4, 6, 0, 0, 0, 0);
    let (xl, dx) = (_mm256_set1_pd(g.xl), _mm256_set1_pd(g.dx));
    let (zl, dz) = (_mm256_set1_pd(g.zl), _mm256_set1_pd(g.dz));
    // A zero-width span: every fragment has `z_at(c0)` (t = 0).
    let flat = (g.dx == 0.0).then(|| _mm256_set1_pd(g.z_at(g.c0)));
    let (id64, id32) = (_mm256_set1_epi64x(i64::from(id)), _mm_set1_epi32(id as i32));
    let c0 = g.c0 as i32;
    let mut k = 0;
    while k < n {
        let live = _mm256_cmpgt_epi64(_mm256_set1_epi64x((n - k).min(4) as i64), lane_ids);
        let live32 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(live, low_halves));
        let z = flat.unwrap_or_else(|| {
            let cols = _mm256_add_pd(_mm256_set1_pd(f64::from(c0 + k as i32)), lanes);
            let t = _mm256_div_pd(_mm256_sub_pd(cols, xl), dx);
            _mm256_add_pd(zl, _mm256_mul_pd(t, dz))
        });
        // SAFETY: `k < n`, and only the live lanes (`k + lane < n`) are read and written.
        unsafe {
            let zp = depth.as_mut_ptr().add(k);
            let ip = ids.as_mut_ptr().add(k).cast::<i32>();
            // Zero-extended ids: the signed 64-bit compare is the unsigned one.
            let ib = _mm256_cvtepu32_epi64(_mm_maskload_epi32(ip, live32));
            let id_wins = _mm256_castsi256_pd(_mm256_cmpgt_epi64(id64, ib));
            let w = if DT {
                // `wins`: an uncovered pixel's depth is -1.
                let uncovered = _mm256_cmpeq_epi64(ib, _mm256_setzero_si256());
                let zb = _mm256_blendv_pd(
                    _mm256_maskload_pd(zp, live),
                    _mm256_set1_pd(-1.0),
                    _mm256_castsi256_pd(uncovered),
                );
                _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(z, zb),
                    _mm256_and_pd(_mm256_cmp_pd::<_CMP_EQ_OQ>(z, zb), id_wins),
                )
            } else {
                id_wins
            };
            let w = _mm256_and_si256(_mm256_castpd_si256(w), live);
            _mm256_maskstore_pd(zp, w, z);
            let w32 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(w, low_halves));
            _mm_maskstore_epi32(ip, w32, id32);
        }
        k += 4;
    }
}

/// Hints the cache about `p` (no effect on results).
#[inline(always)]
pub(super) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults, whatever the address.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
