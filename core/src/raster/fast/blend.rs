//! The fast path of the blending rule: a [`DeviceScene`] with opacities and [`RenderOptions`]
//! in, [`crate::raster::blend::render_blended`]'s [`Framebuffer`] (the same colour bytes and
//! depth bits) out, from bands of rows blended in parallel.
//!
//! # How
//! 1. **Binning** (in parallel over a few chunks of ids): each primitive's rows, the exact `clipped_range` of its
//!    corners' y for a triangle, a conservative bound for a segment (its ends' y widened by
//!    half its width plus one) and a point (likewise); its id goes to the list of every band
//!    those rows cross, or, when it crosses more than [`TALL_BANDS`] bands, to one shared list
//!    of tall primitives that every band filters (so the lists stay within `TALL_BANDS` ids per
//!    primitive).
//! 2. **Bands** (in parallel, dynamically scheduled; each band writes only its own pixels): the
//!    band's primitives are scan-converted on its rows by the plain path's functions
//!    (`rasterize_triangle_rows`, and segments and points filtered to the rows), so every
//!    fragment, its z and its colour bytes ([`crate::raster::PixelShader::color_of`]; with
//!    AVX2 and Phong, [`crate::shade::PhongLanes`] 4 fragments at a time, the same bytes) are
//!    the plain path's. When the scene has opaque primitives, a first pass over them finds each
//!    pixel's last opaque fragment in the blending order; the fragments before it are hidden
//!    (exactly, see the rule) and are neither shaded nor kept. The counted fragments (32 bytes each: z, opacity, id, pixel, colour) are grouped by pixel with a counting
//!    sort, each pixel's few sorted into the blending order, and blended from the pixel's last
//!    opaque fragment on (exact: `1 * s + 0 * c = s`, see the rule).
//!
//! Nothing depends on the order fragments arrive in (a pixel's fragments have distinct keys and
//! are sorted by them), so neither the thread count nor the band height can change a byte.
//!
//! # Memory
//! One band's fragments at a time per worker, grown with `try_reserve`, at most
//! [`BAND_FRAGMENT_LIMIT`] (128 MiB of fragments and 16 MiB of indices). A band over the
//! limit, or whose memory cannot be reserved, is split into halves of rows, and a single row
//! still over it is peeled ([`crate::raster::blend`], "Memory"): the same bytes in more time,
//! never an abort. The scratch is not kept between frames.
//!
//! # Statistics
//! Of [`FastStats`], a blended render fills the times (`setup` is the binning, `raster` the
//! band's scan conversion and shading, `shade` its sorting and blending), `threads`,
//! `band_height`, `triangles_input`, `fragments_tested` (fragments generated) and
//! `fragments_kept` (fragments that count and are blended, the hidden ones excluded); rows
//! that fell back to splitting count once they are collected, peeled rows not at all (and the
//! opaque pass's fragments are not counted). The per-primitive
//! counts (`triangles_rasterized`, `triangles_culled`, ...) and `minor_faults` are not computed
//! and stay 0.

use std::cmp::Ordering;
use std::ops::Range;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::{auto_band_height, FastStats, Isa, Renderer};
use crate::raster::blend::{
    alpha_of, blend_order, blend_rgb, counts, final_bytes, for_each_fragment, peel_rows,
    render_blended as plain_blended, start_rgb,
};
use crate::raster::plain::clipped_range;
use crate::raster::{Attrs, DeviceScene, RenderOptions, ATTR_NX, ATTR_R, ATTR_Z};
use crate::shade::PhongLanes;
use crate::Framebuffer;

/// At most this many fragments are collected for one band at once, per worker (32 bytes each
/// and a 4-byte index: 144 MiB); see the module docs.
pub(super) const BAND_FRAGMENT_LIMIT: usize = 1 << 22;

/// A primitive crossing more bands than this goes to the shared list of tall primitives.
const TALL_BANDS: usize = 4;

/// One counted fragment of a band.
#[derive(Debug, Clone, Copy)]
struct Frag {
    z: f64,
    /// The primitive's opacity (read once here: the opacity vector is the scene's size, and
    /// looking it up per fragment while blending would miss the cache).
    a: f64,
    id: u32,
    /// Pixel index within the band's rows.
    pixel: u32,
    rgb: [u8; 3],
}

/// Which primitives each band draws.
struct Bins {
    /// Per band, the ids of the primitives crossing at most `TALL_BANDS` bands.
    per_band: Vec<Vec<u32>>,
    /// `(id, first band, last band)` of the others.
    tall: Vec<(u32, u32, u32)>,
}

/// A worker's band memory.
#[derive(Default)]
struct Scratch {
    frags: Vec<Frag>,
    /// Per pixel, where its fragments end in `order` (after the counting sort).
    ends: Vec<u32>,
    /// Fragment indices grouped by pixel.
    order: Vec<u32>,
    /// Per pixel, the key of its last opaque fragment in the blending order (what hides every
    /// fragment before it).
    front: Vec<Option<(f64, u64)>>,
}

/// What a band did.
#[derive(Default, Clone, Copy)]
struct BandOut {
    tested: u64,
    kept: u64,
    raster: Duration,
    shade: Duration,
}

impl BandOut {
    fn add(self, o: BandOut) -> BandOut {
        BandOut {
            tested: self.tested + o.tested,
            kept: self.kept + o.kept,
            raster: self.raster + o.raster,
            shade: self.shade + o.shade,
        }
    }
}

/// The rows `floor(lo) ..= ceil(hi)` clipped to `0..height`, `None` when empty or NaN: a
/// conservative bound for segments and points.
fn bound_rows(lo: f64, hi: f64, height: usize) -> Option<(usize, usize)> {
    if lo.is_nan() || hi.is_nan() {
        return None;
    }
    let first = lo.floor().max(0.0);
    let last = hi.ceil().min(height as f64 - 1.0);
    (first <= last).then_some((first as usize, last as usize))
}

/// The rows primitive `id` can have fragments on (a superset; exact for triangles).
fn primitive_rows(scene: &DeviceScene, opts: &RenderOptions, id: usize) -> Option<(usize, usize)> {
    let (nt, ns) = (scene.triangles.len(), scene.segments.len());
    let y = |p: u32| scene.points[p as usize].y;
    let h = scene.height;
    if id < nt {
        let [a, b, c] = scene.triangles[id];
        let (ya, yb, yc) = (y(a), y(b), y(c));
        // `min`/`max` skip a NaN corner, which can only widen the bound (the rasterizer skips
        // such a triangle).
        clipped_range(ya.min(yb).min(yc), ya.max(yb).max(yc), h)
    } else if id < nt + ns {
        let [a, b] = scene.segments[id - nt];
        let half = f64::from(opts.line_width.max(1)) / 2.0 + 1.0;
        let (ya, yb) = (y(a), y(b));
        bound_rows(ya.min(yb) - half, ya.max(yb) + half, h)
    } else {
        let half = f64::from(opts.point_size.max(1)) / 2.0 + 1.0;
        let yp = y(scene.dots[id - nt - ns]);
        bound_rows(yp - half, yp + half, h)
    }
}

/// The bins of primitives `ids`.
fn bin(
    scene: &DeviceScene,
    opts: &RenderOptions,
    band_height: usize,
    bands: usize,
    ids: Range<usize>,
) -> Bins {
    let mut bins = Bins {
        per_band: vec![Vec::new(); bands],
        tall: Vec::new(),
    };
    for id in ids {
        let Some((r0, r1)) = primitive_rows(scene, opts, id) else {
            continue;
        };
        let (b0, b1) = (r0 / band_height, r1 / band_height);
        if b1 - b0 >= TALL_BANDS {
            bins.tall.push((id as u32, b0 as u32, b1 as u32));
        } else {
            for list in &mut bins.per_band[b0..=b1] {
                list.push(id as u32);
            }
        }
    }
    bins
}

/// The bins of every primitive, in a few chunks of consecutive ids binned in parallel (4 per
/// worker, so that the lists' headers stay few however many bands there are).
fn bin_all(
    exec: &super::Exec,
    scene: &DeviceScene,
    opts: &RenderOptions,
    band_height: usize,
    bands: usize,
) -> Vec<Bins> {
    let n = scene.primitives();
    let chunks = if exec.is_seq() || n < 1 << 16 {
        1
    } else {
        4 * exec.threads()
    };
    let size = n.div_ceil(chunks).max(1);
    let range = |c: usize| c * size..((c + 1) * size).min(n);
    if chunks == 1 {
        return vec![bin(scene, opts, band_height, bands, 0..n)];
    }
    (0..chunks)
        .into_par_iter()
        .map(|c| bin(scene, opts, band_height, bands, range(c)))
        .collect()
}

/// The fast blended render (see the module docs), with a band fragment limit.
pub(super) fn render_blended(
    renderer: &Renderer,
    scene: &DeviceScene,
    opts: &RenderOptions,
    fb: &mut Framebuffer,
    limit: usize,
) -> FastStats {
    let t0 = Instant::now();
    if scene.primitives() >= u32::MAX as usize {
        // Ids are `u32`: such a scene is blended on the plain path.
        *fb = plain_blended(scene, opts);
        return FastStats {
            total: t0.elapsed(),
            ..FastStats::default()
        };
    }
    let (w, h) = (scene.width, scene.height);
    let band_height = match renderer.config.band_height {
        0 => auto_band_height(h),
        b => b.min(h.max(1)),
    };
    let bands = h.div_ceil(band_height);
    fb.width = w;
    fb.height = h;
    fb.rgb.clear();
    fb.rgb.resize(3 * w * h, 0);
    fb.depth.clear();
    fb.depth.resize(w * h, -1.0);
    let exec = &renderer.exec;
    let mut st = FastStats {
        threads: exec.threads(),
        band_height,
        triangles_input: scene.triangles.len(),
        ..FastStats::default()
    };
    if w == 0 || h == 0 {
        st.total = t0.elapsed();
        return st;
    }
    let (rgb, depth) = (&mut fb.rgb, &mut fb.depth);
    let (setup, bands_time, out) = exec.install(|| {
        let bins = bin_all(exec, scene, opts, band_height, bands);
        // With opaque primitives, each band first finds what they hide.
        let opacity = scene.opacity.as_deref().unwrap_or(&[]);
        let hide = opacity.len() < scene.primitives()
            || (0..opacity.len()).any(|id| alpha_of(opacity, id) == 1.0);
        // With AVX2, Phong-shaded triangle fragments are shaded 4 at a time.
        let lanes = match renderer.isa {
            Isa::Avx2 => scene.shader.phong_lanes(),
            _ => None,
        };
        let setup = t0.elapsed();
        let tb = Instant::now();
        let band = |scratch: &mut Scratch, (b, (rgb, depth)): (usize, (&mut [u8], &mut [f64]))| {
            let rows = b * band_height..((b + 1) * band_height).min(h);
            let ids = bins
                .iter()
                .flat_map(move |c| c.per_band[b].iter().map(|&id| id as usize))
                .chain(bins.iter().flat_map(move |c| {
                    c.tall
                        .iter()
                        .filter(move |t| t.1 as usize <= b && b <= t.2 as usize)
                        .map(|t| t.0 as usize)
                }));
            band_rows(
                scene,
                opts,
                rows,
                ids,
                rgb,
                depth,
                scratch,
                limit,
                hide,
                lanes.as_ref(),
            )
        };
        let out = if exec.is_seq() {
            let mut scratch = Scratch::default();
            rgb.chunks_mut(3 * band_height * w)
                .zip(depth.chunks_mut(band_height * w))
                .enumerate()
                .fold(BandOut::default(), |acc, item| {
                    acc.add(band(&mut scratch, item))
                })
        } else {
            rgb.par_chunks_mut(3 * band_height * w)
                .zip(depth.par_chunks_mut(band_height * w))
                .enumerate()
                .with_max_len(1)
                .map_init(Scratch::default, band)
                .reduce(BandOut::default, BandOut::add)
        };
        (setup, tb.elapsed(), out)
    });
    st.setup = setup;
    st.bands = bands_time;
    st.raster = out.raster;
    st.shade = out.shade;
    st.fragments_tested = out.tested;
    st.fragments_kept = out.kept;
    st.total = t0.elapsed();
    st
}

/// Blends rows `rows` (a band, or part of one) into their pixels' `rgb` and `depth`, from the
/// primitives `ids`; splits or peels when the fragments exceed `limit`.
#[allow(clippy::too_many_arguments)]
fn band_rows(
    scene: &DeviceScene,
    opts: &RenderOptions,
    rows: Range<usize>,
    ids: impl Iterator<Item = usize> + Clone,
    rgb: &mut [u8],
    depth: &mut [f64],
    scratch: &mut Scratch,
    limit: usize,
    hide: bool,
    lanes: Option<&PhongLanes>,
) -> BandOut {
    let t0 = Instant::now();
    let w = scene.width;
    let dt = opts.depth_test;
    let opacity = scene.opacity.as_deref().unwrap_or(&[]);
    // Pass 0 (when some primitive is opaque): each pixel's last opaque fragment in the order.
    // The fragments before it are hidden exactly (`1 * s + 0 * c = s`), so they are neither
    // shaded nor kept.
    let front = &mut scratch.front;
    front.clear();
    if hide {
        front.resize(rows.len() * w, None);
        let opaque = ids.clone().filter(|&id| alpha_of(opacity, id) == 1.0);
        for_each_fragment(
            scene,
            opts,
            rows.clone(),
            opaque,
            &mut |col, row, id, _, attrs| {
                let z = attrs[ATTR_Z];
                let slot = &mut front[(row - rows.start) * w + col];
                let key = (z, id as u64);
                if counts(dt, z) && slot.is_none_or(|k| blend_order(dt, key, k).is_gt()) {
                    *slot = Some(key);
                }
            },
        );
    }
    let front = &scratch.front;
    let frags = &mut scratch.frags;
    frags.clear();
    let mut overflow = false;
    let mut tested = 0u64;
    let nt = scene.triangles.len();
    let mut batch = PhongBatch::default();
    for_each_fragment(
        scene,
        opts,
        rows.clone(),
        ids.clone(),
        &mut |col, row, id, shader, attrs| {
            tested += 1;
            let z = attrs[ATTR_Z];
            if overflow || !counts(dt, z) {
                return;
            }
            let pixel = (row - rows.start) * w + col;
            if front
                .get(pixel)
                .copied()
                .flatten()
                .is_some_and(|k| blend_order(dt, (z, id as u64), k).is_lt())
            {
                return;
            }
            if frags.len() >= limit
                || (frags.len() == frags.capacity()
                    && frags
                        .try_reserve(frags.len().max(1024).min(limit - frags.len()))
                        .is_err())
            {
                overflow = true;
                return;
            }
            let phong4 = lanes.filter(|_| id < nt);
            frags.push(Frag {
                z,
                a: alpha_of(opacity, id),
                id: id as u32,
                pixel: pixel as u32,
                rgb: match phong4 {
                    Some(_) => [0; 3],
                    None => shader.color_of(attrs),
                },
            });
            if let Some(l) = phong4 {
                let at = frags.len() - 1;
                batch.push(l, frags, at, attrs);
            }
        },
    );
    if let (Some(l), false) = (lanes, overflow) {
        batch.flush(l, frags);
    }
    if overflow {
        frags.clear();
        if rows.len() > 1 {
            let mid = rows.start + rows.len() / 2;
            let split = (mid - rows.start) * w;
            let (rgb_lo, rgb_hi) = rgb.split_at_mut(3 * split);
            let (depth_lo, depth_hi) = depth.split_at_mut(split);
            let lo = band_rows(
                scene,
                opts,
                rows.start..mid,
                ids.clone(),
                rgb_lo,
                depth_lo,
                scratch,
                limit,
                hide,
                lanes,
            );
            let hi = band_rows(
                scene,
                opts,
                mid..rows.end,
                ids,
                rgb_hi,
                depth_hi,
                scratch,
                limit,
                hide,
                lanes,
            );
            return lo.add(hi);
        }
        peel_rows(scene, opts, rows, ids, rgb, depth);
        return BandOut::default();
    }
    let t1 = Instant::now();
    let n = rows.len() * w;
    let frags = &scratch.frags;
    // Counting sort by pixel: `ends[p]` first counts, then (as a cursor) ends where pixel `p`'s
    // indices end; pixel `p`'s run is `ends[p - 1] .. ends[p]`. (`n` and the fragment count
    // fit `u32`: a band is at most 32768 x 32768 pixels... and `limit` bounds the fragments.)
    let ends = &mut scratch.ends;
    ends.clear();
    ends.resize(n + 1, 0);
    for f in frags {
        ends[f.pixel as usize + 1] += 1;
    }
    for p in 1..=n {
        ends[p] += ends[p - 1];
    }
    let order = &mut scratch.order;
    order.clear();
    order.resize(frags.len(), 0);
    for (i, f) in frags.iter().enumerate() {
        let slot = &mut ends[f.pixel as usize];
        order[*slot as usize] = i as u32;
        *slot += 1;
    }
    let bg = opts.background;
    let c0 = start_rgb(bg);
    let key = |i: u32| {
        let f = &frags[i as usize];
        (f.z, u64::from(f.id))
    };
    let mut begin = 0usize;
    for p in 0..n {
        let end = ends[p] as usize;
        let run = &mut order[begin..end];
        begin = end;
        if run.is_empty() {
            rgb[3 * p..3 * p + 3].copy_from_slice(&bg);
            depth[p] = -1.0;
            continue;
        }
        sort_run(run, |a, b| blend_order(dt, key(a), key(b)));
        // Everything before the last opaque fragment is hidden by it (the rule, exactly).
        let from = run
            .iter()
            .rposition(|&i| frags[i as usize].a == 1.0)
            .unwrap_or(0);
        let mut c = c0;
        for &i in &run[from..] {
            let f = &frags[i as usize];
            c = blend_rgb(c, f.rgb, f.a);
        }
        rgb[3 * p..3 * p + 3].copy_from_slice(&final_bytes(c));
        depth[p] = frags[run[run.len() - 1] as usize].z;
    }
    BandOut {
        tested,
        kept: frags.len() as u64,
        raster: t1 - t0,
        shade: t1.elapsed(),
    }
}

/// Up to 4 Phong-shaded fragments waiting for their colour bytes: where they are in the band's
/// fragments and, per lane, their colour and normal.
#[derive(Default)]
struct PhongBatch {
    len: usize,
    at: [usize; 4],
    v: [[f64; 4]; 6],
}

impl PhongBatch {
    /// Adds fragment `at` (attributes `attrs`); shades the batch when it is full.
    #[inline]
    fn push(&mut self, lanes: &PhongLanes, frags: &mut [Frag], at: usize, attrs: &Attrs) {
        let k = self.len;
        self.at[k] = at;
        for c in 0..3 {
            self.v[c][k] = attrs[ATTR_R + c];
            self.v[3 + c][k] = attrs[ATTR_NX + c];
        }
        self.len += 1;
        if self.len == 4 {
            self.flush(lanes, frags);
        }
    }

    /// Shades the waiting fragments (free lanes repeat lane 0, their bytes unused).
    fn flush(&mut self, lanes: &PhongLanes, frags: &mut [Frag]) {
        if self.len == 0 {
            return;
        }
        for k in self.len..4 {
            for slot in &mut self.v {
                slot[k] = slot[0];
            }
        }
        let out = shade4(lanes, &self.v);
        for k in 0..self.len {
            frags[self.at[k]].rgb = out[k];
        }
        self.len = 0;
    }
}

/// Four Phong pixels: [`PhongLanes::pixels_avx2`] (a batch only exists with `Isa::Avx2`).
#[inline]
fn shade4(lanes: &PhongLanes, v: &[[f64; 4]; 6]) -> [[u8; 3]; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: lanes are only made when the renderer resolved `Isa::Avx2`, which
        // `Isa::resolve` chooses only when the CPU has AVX2.
        unsafe { lanes.pixels_avx2(v) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::array::from_fn(|k| {
            lanes.pixel([v[3][k], v[4][k], v[5][k]], [v[0][k], v[1][k], v[2][k]])
        })
    }
}

/// Sorts one pixel's fragment indices (usually a handful: insertion sort; keys are distinct).
#[inline]
fn sort_run(run: &mut [u32], cmp: impl Fn(u32, u32) -> Ordering) {
    if run.len() > 24 {
        run.sort_unstable_by(|&a, &b| cmp(a, b));
        return;
    }
    for i in 1..run.len() {
        let x = run[i];
        let mut j = i;
        while j > 0 && cmp(run[j - 1], x) == Ordering::Greater {
            run[j] = run[j - 1];
            j -= 1;
        }
        run[j] = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::blend::render_blended as plain;
    use crate::raster::fast::{RendererConfig, Simd};
    use crate::raster::{PixelShader, RasterVertex, N_ATTRS};

    /// Triangles, some tall (crossing every band), segments and points, stacked at random
    /// depths, with opacities 1, 0.5, 0 and others.
    fn scene(seed: u64, w: usize, h: usize) -> DeviceScene {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (fw, fh) = (w as f64, h as f64);
        let v = |x: f64, y: f64, z: f64, rgb: [f64; 3]| {
            let mut attrs = [0.0; N_ATTRS];
            attrs[0] = z;
            attrs[1..4].copy_from_slice(&rgb);
            RasterVertex { x, y, attrs }
        };
        let mut points = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..60u32 {
            let rgb = [next(), next(), next()];
            let size = if i % 7 == 0 { 1.4 } else { 0.3 };
            let (cx, cy) = (fw * next(), fh * next());
            for _ in 0..3 {
                let z = if i % 6 == 0 {
                    -0.25
                } else {
                    2.4 * next() - 1.2
                };
                points.push(v(
                    cx + size * fw * (next() - 0.5),
                    cy + size * fh * (next() - 0.5),
                    z,
                    rgb,
                ));
            }
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let base = points.len() as u32;
        let (mut segments, mut dots) = (Vec::new(), Vec::new());
        for j in 0..8u32 {
            points.push(v(fw * next(), fh * next(), next(), [1.0, 0.5, 0.0]));
            points.push(v(fw * next(), fh * next(), next(), [0.0, 0.5, 1.0]));
            segments.push([base + 2 * j, base + 2 * j + 1]);
            dots.push(base + 2 * j + 1);
        }
        let prims = triangles.len() + segments.len() + dots.len();
        let opacity = (0..prims).map(|k| [1.0, 0.5, 0.0, next()][k % 4]).collect();
        DeviceScene {
            width: w,
            height: h,
            points,
            triangles,
            face_shade: None,
            segments,
            dots,
            flat_color: false,
            cell_colors: None,
            shader: PixelShader::Unlit,
            opacity: Some(opacity),
        }
    }

    #[test]
    fn splitting_peeling_and_tall_primitives_match_the_plain_path() {
        for seed in 0..4 {
            let sc = scene(seed, 31, 45);
            for depth_test in [true, false] {
                let opts = RenderOptions {
                    depth_test,
                    background: [200, 10, 99],
                    line_width: 3,
                    point_size: 2,
                };
                let want = plain(&sc, &opts);
                for (threads, band_height) in [(1, 0), (2, 1), (3, 4), (1, 7)] {
                    let r = Renderer::new(RendererConfig {
                        threads,
                        band_height,
                        simd: Simd::Auto,
                    })
                    .unwrap();
                    for limit in [BAND_FRAGMENT_LIMIT, 50, 1, 0] {
                        let mut fb = Framebuffer::new(0, 0);
                        render_blended(&r, &sc, &opts, &mut fb, limit);
                        assert_eq!(
                            fb.rgb, want.rgb,
                            "seed {seed} {threads}/{band_height}/{limit}"
                        );
                        let bits = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&fb.depth), bits(&want.depth));
                    }
                }
            }
        }
    }

    #[test]
    fn conservative_row_bounds() {
        assert_eq!(bound_rows(f64::NAN, 3.0, 10), None);
        assert_eq!(bound_rows(-1e300, 1e300, 10), Some((0, 9)));
        assert_eq!(bound_rows(2.5, 3.5, 10), Some((2, 4)));
        assert_eq!(bound_rows(10.5, 12.0, 10), None);
    }
}
