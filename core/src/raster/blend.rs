//! Opacity: a [`DeviceScene`] whose primitives carry opacities ([`DeviceScene::opacity`]) and
//! [`RenderOptions`] in, the blended [`Framebuffer`] out, by an exact rule in which the order
//! primitives are drawn in, the threads and the bands cannot change a byte. This module states
//! the rule and is its plain (specification) path; `fast/blend.rs` gives the same bytes in
//! parallel bands.
//!
//! # The rule
//! 1. **Opacity.** Primitive `id` (the global order of [`crate::raster`]: every triangle, then
//!    every segment, then every point) has opacity `a = opacity[id]` clamped to `[0, 1]`; NaN,
//!    and an id past the vector's end, count as 1 (opaque, the contract's default). A scene
//!    whose every `a` is 1 (or `None`) is rendered by the opaque z-buffer rule, which the rule
//!    below reproduces byte for byte (`tests/blend.rs` checks it through [`render_blended`]).
//! 2. **Which fragments count.** The fragments are exactly the opaque path's: the same scan
//!    rules for triangles, segments and points, the same skipped primitives. With the depth test
//!    a fragment counts when `z >= -1` (so never when z is NaN or below -1: those never pass the
//!    opaque test against the cleared depth either). Without the depth test (the course's 1B and
//!    1D phase 1) every fragment counts. A primitive gives at most one fragment per pixel (rows,
//!    columns and major steps are distinct), so `(pixel, id)` names a fragment.
//! 3. **Each fragment's colour** is the bytes `s` the opaque path would write for it: the
//!    scene's one shading function [`PixelShader::color_of`] for a triangle, unlit for segments
//!    and points. Bytes rather than the f64 colour because only then does `a = 1` give the
//!    opaque image exactly, whatever the shader (Phong's byte rule is not a function of one f64
//!    colour), and because a fragment is then 3 bytes, not 24. The cost is at most half a byte's
//!    rounding per layer.
//! 4. **The order.** A pixel's counted fragments are blended far to near: with the depth test
//!    in ascending `(z, id)` (z compared as IEEE numbers, so `-0 == 0`; a tie goes to the
//!    smaller id first, so the later primitive lies on top, as it wins the opaque tie); without
//!    the depth test in ascending id (submission order, the later on top, as it overwrites).
//! 5. **The blend**, per channel, in f64, in exactly this operation order (no fused
//!    multiply-add): `c = bg` (the background byte), then for each fragment in order
//!    `c = a * s + (1 - a) * c`, i.e. `t = a * s; u = 1 - a; c = t + u * c`.
//! 6. **The byte** is `min(255, floor(c + 0.5))` (round half up; `c` is a convex combination of
//!    bytes, so it lies in `[0, 255]` up to rounding). A pixel no fragment counts at keeps the
//!    background.
//! 7. **The depth** written is the z of the last fragment in the order: with the depth test the
//!    largest z, as the opaque path writes; without it the last primitive's z. Uncovered pixels
//!    keep -1.
//!
//! A fully opaque fragment (`a = 1`) hides everything behind it: the formula gives
//! `1 * s + 0 * c = s` exactly (c is finite), so the pixel is as if the blend started there.
//! With every `a = 1` the last fragment in the order is the opaque winner (the largest
//! `(z, id)`, or the largest id without the depth test): the opaque image, colour and depth.
//! The fast path uses this to start each pixel at its last opaque fragment.
//!
//! # Seams
//! The course's scan rule includes both ends of every span and row (`ceil441 ..= floor441`), so
//! a pixel centre lying exactly on an edge two triangles share gets a fragment from each. The
//! opaque path hides this (one of the two wins); the rule blends both, so such pixels show one
//! layer more: a faint line where a mesh's edges fall on pixel centres (the torus's axes at
//! 320x320 in `tests/blend.rs`'s golden image). Counting such a pixel once would need a fill
//! rule the opaque path does not have, so the rule keeps the opaque path's fragments.
//!
//! # What opacity does not change
//! - The shade map ([`crate::raster::plain::render_shade_map`]) stays the shade of the
//!   nearest fragment, the lecture's per-pixel shading value of the visible surface, whatever
//!   the opacity.
//! - Coverage for `--background transparent` ([`crate::postprocess`]: depth != -1) stays "some
//!   fragment counts here", so alpha is 255 wherever anything is drawn. Alpha as the accumulated
//!   opacity `1 - prod(1 - a_i)` would be the natural next step, but it needs an alpha plane in
//!   the framebuffer and un-premultiplied colour (the colour above is blended over the
//!   background colour), so it is left out here.
//!
//! # Memory
//! The plain path collects every counted fragment of the image (32 bytes each) and sorts them.
//! When a batch of rows would hold more than [`PLAIN_FRAGMENT_LIMIT`] fragments, or memory for
//! them cannot be reserved, it renders the two halves of the rows separately; a single row that
//! is still too much is *peeled*: pass after pass over the row's primitives, each pixel takes
//! its next fragment in the order (the smallest key above the last one blended), with memory
//! for one row's pixels only. Same bytes, more time; never an abort.

use std::cmp::Ordering;
use std::ops::Range;

use super::plain::{rasterize_dot, rasterize_segment, rasterize_triangle_rows, FragmentSink};
use super::{Attrs, DeviceScene, PixelShader, RenderOptions, ATTR_Z};
use crate::Framebuffer;

/// At most this many fragments are collected by the plain path at once (32 bytes each, so
/// 1 GiB); beyond it the rows are split (see the module docs).
pub const PLAIN_FRAGMENT_LIMIT: usize = 1 << 25;

/// Opacity `a` of a primitive as the rule reads it: clamped to `[0, 1]`, NaN and missing
/// entries opaque.
#[inline(always)]
pub fn alpha_of(opacity: &[f64], id: usize) -> f64 {
    match opacity.get(id) {
        Some(&a) if !a.is_nan() => a.clamp(0.0, 1.0),
        _ => 1.0,
    }
}

/// True when the scene needs the blending rule: it has opacities and one of them is below 1.
/// (Otherwise the opaque path renders it, with the same bytes as the rule would.)
pub fn is_blended(scene: &DeviceScene) -> bool {
    scene
        .opacity
        .as_ref()
        .is_some_and(|op| (0..op.len()).any(|id| alpha_of(op, id) < 1.0))
}

/// Whether a fragment of depth `z` counts (rule 2).
#[inline(always)]
pub fn counts(depth_test: bool, z: f64) -> bool {
    !depth_test || z >= -1.0
}

/// The blending order of two fragments of one pixel, `(z, id)` each (rule 4): `Less` when the
/// first is blended before (lies behind) the second.
#[inline(always)]
pub fn blend_order(depth_test: bool, a: (f64, u64), b: (f64, u64)) -> Ordering {
    if depth_test {
        // Counted fragments have no NaN z, so `partial_cmp` always answers.
        match a.0.partial_cmp(&b.0) {
            Some(Ordering::Equal) | None => a.1.cmp(&b.1),
            Some(o) => o,
        }
    } else {
        a.1.cmp(&b.1)
    }
}

/// One step of the blend (rule 5) on one channel: `a * s + (1 - a) * c`, in that order.
#[inline(always)]
pub fn blend_step(c: f64, s: u8, a: f64) -> f64 {
    let t = a * f64::from(s);
    let u = 1.0 - a;
    t + u * c
}

/// One step of the blend on the three channels.
#[inline(always)]
pub fn blend_rgb(c: [f64; 3], s: [u8; 3], a: f64) -> [f64; 3] {
    [
        blend_step(c[0], s[0], a),
        blend_step(c[1], s[1], a),
        blend_step(c[2], s[2], a),
    ]
}

/// The background bytes as the blend's starting value.
#[inline(always)]
pub fn start_rgb(bg: [u8; 3]) -> [f64; 3] {
    [f64::from(bg[0]), f64::from(bg[1]), f64::from(bg[2])]
}

/// The final bytes (rule 6): `min(255, floor(c + 0.5))` per channel.
#[inline(always)]
pub fn final_bytes(c: [f64; 3]) -> [u8; 3] {
    let byte = |v: f64| (v + 0.5).floor().clamp(0.0, 255.0) as u8;
    [byte(c[0]), byte(c[1]), byte(c[2])]
}

/// Hands each fragment on the given rows, of the given primitives, to `f(col, row, id, shader,
/// attrs)`, where `shader` is the primitive's ([`DeviceScene::shader`] for triangles, unlit for
/// segments and points). The fragments are exactly the plain path's on those rows.
pub(crate) fn for_each_fragment<F>(
    scene: &DeviceScene,
    opts: &RenderOptions,
    rows: Range<usize>,
    ids: impl Iterator<Item = usize>,
    f: &mut F,
) where
    F: FnMut(usize, usize, usize, &PixelShader, &Attrs),
{
    let (w, h) = (scene.width, scene.height);
    let (nt, ns) = (scene.triangles.len(), scene.segments.len());
    let mut sink = RowSink {
        rows: rows.clone(),
        id: 0,
        shader: scene.shader,
        f,
    };
    for id in ids {
        sink.id = id;
        if id < nt {
            sink.shader = scene.shader;
            rasterize_triangle_rows(&scene.triangle(id), w, h, rows.clone(), &mut sink);
        } else if id < nt + ns {
            sink.shader = PixelShader::Unlit;
            rasterize_segment(&scene.segment(id - nt), w, h, opts.line_width, &mut sink);
        } else {
            sink.shader = PixelShader::Unlit;
            rasterize_dot(&scene.dot(id - nt - ns), w, h, opts.point_size, &mut sink);
        }
    }
}

/// Passes on the fragments on its rows (triangles are already restricted to them; segments and
/// points are filtered here).
struct RowSink<'a, F> {
    rows: Range<usize>,
    id: usize,
    shader: PixelShader,
    f: &'a mut F,
}

impl<F: FnMut(usize, usize, usize, &PixelShader, &Attrs)> FragmentSink for RowSink<'_, F> {
    #[inline]
    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        if self.rows.contains(&row) {
            (self.f)(col, row, self.id, &self.shader, attrs);
        }
    }
}

/// One counted fragment on the plain path.
#[derive(Debug, Clone, Copy)]
struct PlainFragment {
    /// Pixel index within the batch of rows.
    pixel: usize,
    z: f64,
    id: u64,
    rgb: [u8; 3],
}

/// The plain path of the blending rule: every counted fragment collected, sorted per pixel into
/// the blending order and blended (see the module docs). Opaque primitives (`a = 1`, or
/// `opacity` `None`) go through the same rule; for an all-opaque scene the bytes equal
/// [`crate::raster::plain::render_plain`]'s.
pub fn render_blended(scene: &DeviceScene, opts: &RenderOptions) -> Framebuffer {
    render_blended_with_limit(scene, opts, PLAIN_FRAGMENT_LIMIT)
}

/// [`render_blended`] with a given fragment limit (tests use tiny ones to reach the fallbacks).
#[doc(hidden)]
pub fn render_blended_with_limit(
    scene: &DeviceScene,
    opts: &RenderOptions,
    limit: usize,
) -> Framebuffer {
    let mut fb = Framebuffer::new(scene.width, scene.height);
    fb.clear(opts.background);
    if scene.width > 0 && scene.height > 0 {
        let w = scene.width;
        let (rgb, depth) = (&mut fb.rgb[..], &mut fb.depth[..]);
        plain_rows(scene, opts, 0..scene.height, limit, rgb, depth);
        debug_assert_eq!(rgb.len(), 3 * w * scene.height);
    }
    fb
}

/// Blends rows `rows` into their pixels' `rgb` and `depth` (both cleared), splitting the rows
/// when their fragments exceed `limit`.
fn plain_rows(
    scene: &DeviceScene,
    opts: &RenderOptions,
    rows: Range<usize>,
    limit: usize,
    rgb: &mut [u8],
    depth: &mut [f64],
) {
    let w = scene.width;
    let dt = opts.depth_test;
    let opacity = scene.opacity.as_deref().unwrap_or(&[]);
    let mut frags: Vec<PlainFragment> = Vec::new();
    let mut overflow = false;
    for_each_fragment(
        scene,
        opts,
        rows.clone(),
        0..scene.primitives(),
        &mut |col, row, id, shader, attrs| {
            let z = attrs[ATTR_Z];
            if overflow || !counts(dt, z) {
                return;
            }
            if frags.len() >= limit
                || (frags.len() == frags.capacity()
                    && frags
                        .try_reserve(frags.len().max(1024).min(limit - frags.len()))
                        .is_err())
            {
                overflow = true;
                frags = Vec::new();
                return;
            }
            frags.push(PlainFragment {
                pixel: (row - rows.start) * w + col,
                z,
                id: id as u64,
                rgb: shader.color_of(attrs),
            });
        },
    );
    if overflow {
        if rows.len() > 1 {
            let mid = rows.start + rows.len() / 2;
            let split = (mid - rows.start) * w;
            let (rgb_lo, rgb_hi) = rgb.split_at_mut(3 * split);
            let (depth_lo, depth_hi) = depth.split_at_mut(split);
            plain_rows(scene, opts, rows.start..mid, limit, rgb_lo, depth_lo);
            plain_rows(scene, opts, mid..rows.end, limit, rgb_hi, depth_hi);
        } else {
            peel_rows(scene, opts, rows, 0..scene.primitives(), rgb, depth);
        }
        return;
    }
    frags.sort_by(|a, b| {
        a.pixel
            .cmp(&b.pixel)
            .then_with(|| blend_order(dt, (a.z, a.id), (b.z, b.id)))
    });
    let bg = start_rgb(opts.background);
    for run in frags.chunk_by(|a, b| a.pixel == b.pixel) {
        let mut c = bg;
        for f in run {
            c = blend_rgb(c, f.rgb, alpha_of(opacity, f.id as usize));
        }
        let last = run[run.len() - 1];
        rgb[3 * last.pixel..3 * last.pixel + 3].copy_from_slice(&final_bytes(c));
        depth[last.pixel] = last.z;
    }
}

/// The bounded-memory fallback (module docs, "Memory"): the rows' pixels blended by peeling, one
/// fragment per pixel per pass over the primitives `ids` (those that can reach these rows), in
/// the blending order. `rgb` and `depth` are the rows' pixels and are overwritten.
pub(crate) fn peel_rows(
    scene: &DeviceScene,
    opts: &RenderOptions,
    rows: Range<usize>,
    ids: impl Iterator<Item = usize> + Clone,
    rgb: &mut [u8],
    depth: &mut [f64],
) {
    let w = scene.width;
    let n = rows.len() * w;
    let dt = opts.depth_test;
    let opacity = scene.opacity.as_deref().unwrap_or(&[]);
    let bg = start_rgb(opts.background);
    let mut color = vec![bg; n];
    // The key of the last fragment blended at each pixel, and this pass's candidate.
    let mut last: Vec<Option<(f64, u64)>> = vec![None; n];
    let mut next: Vec<Option<(f64, u64, [u8; 3])>> = vec![None; n];
    depth[..n].fill(-1.0);
    loop {
        for_each_fragment(
            scene,
            opts,
            rows.clone(),
            ids.clone(),
            &mut |col, row, id, shader, attrs| {
                let z = attrs[ATTR_Z];
                if !counts(dt, z) {
                    return;
                }
                let p = (row - rows.start) * w + col;
                let key = (z, id as u64);
                if last[p].is_some_and(|l| blend_order(dt, key, l) != Ordering::Greater) {
                    return;
                }
                if next[p].is_some_and(|(nz, nid, _)| blend_order(dt, key, (nz, nid)).is_gt()) {
                    return;
                }
                next[p] = Some((z, id as u64, shader.color_of(attrs)));
            },
        );
        let mut advanced = false;
        for p in 0..n {
            if let Some((z, id, s)) = next[p].take() {
                color[p] = blend_rgb(color[p], s, alpha_of(opacity, id as usize));
                depth[p] = z;
                last[p] = Some((z, id));
                advanced = true;
            }
        }
        if !advanced {
            break;
        }
    }
    for p in 0..n {
        rgb[3 * p..3 * p + 3].copy_from_slice(&final_bytes(color[p]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::{RasterVertex, N_ATTRS};

    fn vertex(x: f64, y: f64, z: f64, rgb: [f64; 3]) -> RasterVertex {
        let mut attrs = [0.0; N_ATTRS];
        attrs[0] = z;
        attrs[1..4].copy_from_slice(&rgb);
        RasterVertex { x, y, attrs }
    }

    /// Overlapping triangles, a few segments and points at random depths and opacities.
    fn layered_scene(seed: u64, w: usize, h: usize) -> DeviceScene {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (fw, fh) = (w as f64, h as f64);
        let mut points = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..40u32 {
            let rgb = [next(), next(), next()];
            for _ in 0..3 {
                let z = if i % 5 == 0 { 0.25 } else { 2.4 * next() - 1.2 };
                points.push(vertex(
                    1.4 * fw * next() - 0.2 * fw,
                    1.4 * fh * next() - 0.2 * fh,
                    z,
                    rgb,
                ));
            }
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let base = points.len() as u32;
        let mut segments = Vec::new();
        let mut dots = Vec::new();
        for j in 0..6u32 {
            points.push(vertex(fw * next(), fh * next(), next(), [1.0, 0.5, 0.0]));
            points.push(vertex(fw * next(), fh * next(), next(), [0.0, 0.5, 1.0]));
            segments.push([base + 2 * j, base + 2 * j + 1]);
            dots.push(base + 2 * j);
        }
        let prims = triangles.len() + segments.len() + dots.len();
        let opacity = (0..prims)
            .map(|k| match k % 4 {
                0 => 1.0,
                1 => 0.5,
                2 => 0.0,
                _ => next(),
            })
            .collect();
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

    fn same(a: &Framebuffer, b: &Framebuffer) -> bool {
        a.rgb == b.rgb
            && a.depth.len() == b.depth.len()
            && a.depth
                .iter()
                .zip(&b.depth)
                .all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn splitting_and_peeling_give_the_same_bytes() {
        for seed in 0..6 {
            let scene = layered_scene(seed, 23, 17);
            for depth_test in [true, false] {
                let opts = RenderOptions {
                    depth_test,
                    background: [9, 200, 40],
                    line_width: 2,
                    point_size: 3,
                };
                let whole = render_blended(&scene, &opts);
                // 60 fragments: a few rows at a time; 1: every row peeled.
                for limit in [60, 1, 0] {
                    let part = render_blended_with_limit(&scene, &opts, limit);
                    assert!(same(&whole, &part), "seed {seed}, limit {limit}");
                }
                assert!(whole.rgb.chunks(3).any(|p| p != [9, 200, 40]));
            }
        }
    }

    #[test]
    fn opacity_is_read_defensively() {
        let op = [0.5, -1.0, 2.0, f64::NAN];
        assert_eq!(alpha_of(&op, 0), 0.5);
        assert_eq!(alpha_of(&op, 1), 0.0);
        assert_eq!(alpha_of(&op, 2), 1.0);
        assert_eq!(alpha_of(&op, 3), 1.0);
        assert_eq!(alpha_of(&op, 4), 1.0);
    }

    #[test]
    fn order_ties_and_signed_zero() {
        use Ordering::*;
        assert_eq!(blend_order(true, (0.0, 2), (-0.0, 1)), Greater);
        assert_eq!(blend_order(true, (0.5, 1), (0.25, 9)), Greater);
        assert_eq!(blend_order(false, (0.5, 1), (0.25, 9)), Less);
        assert_eq!(blend_order(false, (f64::NAN, 3), (0.0, 3)), Equal);
    }

    #[test]
    fn bytes_round_half_up_and_opaque_replaces() {
        assert_eq!(
            final_bytes([127.5, 127.49999999999999, 255.00000000000003]),
            [128, 127, 255]
        );
        let c = blend_rgb([12.0, 200.0, 0.0], [7, 8, 9], 1.0);
        assert_eq!(c, [7.0, 8.0, 9.0]);
        assert_eq!(blend_rgb(c, [255, 255, 255], 0.0), c);
    }
}
