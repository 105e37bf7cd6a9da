//! The plain path: one device-space triangle in, its spans and fragments out, exactly as the
//! course scan-converts (SPEC §2); and a whole [`DeviceScene`] in, its [`Framebuffer`] out, one
//! triangle at a time in input order. Clear rather than fast; the fast path must match it bit
//! for bit.

use super::{Attrs, DeviceScene, Intercept, RasterVertex, RenderOptions, ATTR_Z, N_ATTRS};
use crate::{ceil441, floor441, Framebuffer};

/// Receives what the scan conversion of one triangle produces, in order.
pub trait FragmentSink {
    /// One row's two end points (`left.x <= right.x`), before its fragments.
    fn row(&mut self, _row: usize, _left: &Intercept, _right: &Intercept) {}
    /// One fragment: pixel `(col, row)` and its interpolated attributes.
    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs);
}

/// `a + t * (b - a)`, the course's interpolation, for every slot.
#[inline]
fn lerp_attrs(a: &Attrs, b: &Attrs, t: f64) -> Attrs {
    let mut out = [0.0; N_ATTRS];
    for k in 0..N_ATTRS {
        out[k] = a[k] + t * (b[k] - a[k]);
    }
    out
}

/// The point on edge `a`–`b` at height `y`: `t = (y - y_a) / (y_b - y_a)` (the edge must not be
/// horizontal; callers pick another edge when it is).
#[inline]
fn edge_intercept(a: &RasterVertex, b: &RasterVertex, y: f64) -> Intercept {
    let t = (y - a.y) / (b.y - a.y);
    Intercept {
        x: a.x + t * (b.x - a.x),
        attrs: lerp_attrs(&a.attrs, &b.attrs, t),
    }
}

/// Sorts the corners by y (stable: ties keep input order) into `[lo, mid, hi]`.
#[inline]
pub fn sort_by_y(tri: &[RasterVertex; 3]) -> [RasterVertex; 3] {
    sort3_by_y(*tri, |v| v.y)
}

/// The swaps of [`sort_by_y`] on any corner type (the fast path sorts lighter records with the
/// very same comparisons, so ties resolve the same way).
#[inline(always)]
pub fn sort3_by_y<T: Copy>(tri: [T; 3], y: impl Fn(&T) -> f64) -> [T; 3] {
    let [mut a, mut b, mut c] = tri;
    if y(&b) < y(&a) {
        std::mem::swap(&mut a, &mut b);
    }
    if y(&c) < y(&b) {
        std::mem::swap(&mut b, &mut c);
        if y(&b) < y(&a) {
            std::mem::swap(&mut a, &mut b);
        }
    }
    [a, b, c]
}

/// The inclusive range of rows `ceil441(lo) ..= floor441(hi)` clipped to `0..limit`, computed in
/// f64 so that huge coordinates never reach an integer cast. `None` when empty, and when an end
/// is NaN (an intercept of a huge edge can be `0 * inf`): such a row is drawn nowhere.
#[inline]
pub fn clipped_range(lo: f64, hi: f64, limit: usize) -> Option<(usize, usize)> {
    if lo.is_nan() || hi.is_nan() {
        return None;
    }
    let first = ceil441(lo).max(0.0);
    let last = floor441(hi).min(limit as f64 - 1.0);
    if first <= last {
        Some((first as usize, last as usize))
    } else {
        None
    }
}

/// The two intercepts of row `y` (`[long edge, short edge]`), or `None` when the triangle has
/// no height. `sorted` is `[lo, mid, hi]`.
#[inline]
pub fn row_intercepts(sorted: &[RasterVertex; 3], y: f64) -> Option<[Intercept; 2]> {
    let [lo, mid, hi] = sorted;
    if hi.y == lo.y {
        return None;
    }
    let long = edge_intercept(lo, hi, y);
    // Below y_mid the short edge is lo–mid, from y_mid up it is mid–hi; a horizontal short edge
    // is never divided by: the other one covers that row (it meets the same end point).
    let use_lower = if y < mid.y {
        mid.y != lo.y
    } else {
        hi.y == mid.y
    };
    let short = if use_lower {
        edge_intercept(lo, mid, y)
    } else {
        edge_intercept(mid, hi, y)
    };
    Some([long, short])
}

/// Scan-converts one triangle into a `width` x `height` image: for each row from
/// `ceil441(y_lo)` to `floor441(y_hi)` (clipped), the intercepts on the long edge and the active
/// short edge, then columns `ceil441(left) ..= floor441(right)` (clipped) with attributes
/// interpolated by `t = (c - x_left) / (x_right - x_left)`.
///
/// Triangles with a non-finite value are skipped (callers count them).
pub fn rasterize_triangle(
    tri: &[RasterVertex; 3],
    width: usize,
    height: usize,
    sink: &mut impl FragmentSink,
) {
    if !tri.iter().all(RasterVertex::is_finite) || width == 0 || height == 0 {
        return;
    }
    let sorted = sort_by_y(tri);
    let Some((row_first, row_last)) = clipped_range(sorted[0].y, sorted[2].y, height) else {
        return;
    };
    for row in row_first..=row_last {
        let Some([long, short]) = row_intercepts(&sorted, row as f64) else {
            return;
        };
        let (left, right) = if short.x < long.x {
            (short, long)
        } else {
            (long, short)
        };
        sink.row(row, &left, &right);
        let Some((col_first, col_last)) = clipped_range(left.x, right.x, width) else {
            continue;
        };
        let dx = right.x - left.x;
        for col in col_first..=col_last {
            // A zero-width span (one column at most) takes the left end's values.
            let t = if dx != 0.0 {
                (col as f64 - left.x) / dx
            } else {
                0.0
            };
            let attrs = lerp_attrs(&left.attrs, &right.attrs, t);
            sink.fragment(col, row, &attrs);
        }
    }
}

/// The depth test and the pixel write, shared by every plain-path render.
struct DepthTestSink<'a, F: FnMut(usize, &Attrs)> {
    depth: &'a mut [f64],
    width: usize,
    depth_test: bool,
    write: F,
}

impl<F: FnMut(usize, &Attrs)> FragmentSink for DepthTestSink<'_, F> {
    #[inline]
    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        let idx = row * self.width + col;
        let z = attrs[ATTR_Z];
        // The later triangle wins a tie: `>=`.
        if !self.depth_test || z >= self.depth[idx] {
            self.depth[idx] = z;
            (self.write)(idx, attrs);
        }
    }
}

/// The plain path: every triangle in input order, every fragment depth-tested and, when it
/// passes, shaded and written. The executable specification of every image.
pub fn render_plain(scene: &DeviceScene, opts: &RenderOptions) -> Framebuffer {
    let mut fb = Framebuffer::new(scene.width, scene.height);
    fb.clear(opts.background);
    let shader = scene.shader;
    let rgb = &mut fb.rgb;
    let mut sink = DepthTestSink {
        depth: &mut fb.depth,
        width: scene.width,
        depth_test: opts.depth_test,
        write: |idx: usize, attrs: &Attrs| {
            rgb[3 * idx..3 * idx + 3].copy_from_slice(&shader.color_of(attrs));
        },
    };
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), scene.width, scene.height, &mut sink);
    }
    fb
}

/// The total shade of the visible fragment at every pixel (NaN where nothing is drawn), row 0 at
/// the bottom: the lecture's "shading value for each pixel", from the same function as the image.
pub fn render_shade_map(scene: &DeviceScene, opts: &RenderOptions) -> Vec<f32> {
    let mut depth = vec![-1.0; scene.width * scene.height];
    let mut shade = vec![f32::NAN; scene.width * scene.height];
    let shader = scene.shader;
    let mut sink = DepthTestSink {
        depth: &mut depth,
        width: scene.width,
        depth_test: opts.depth_test,
        write: |idx: usize, attrs: &Attrs| shade[idx] = shader.shade_of(attrs) as f32,
    };
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), scene.width, scene.height, &mut sink);
    }
    shade
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Collect(Vec<(usize, usize, Attrs)>);
    impl FragmentSink for Collect {
        fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
            self.0.push((col, row, *attrs));
        }
    }

    fn v(x: f64, y: f64, z: f64) -> RasterVertex {
        let mut attrs = [0.0; N_ATTRS];
        attrs[0] = z;
        RasterVertex { x, y, attrs }
    }

    fn pixels(tri: [RasterVertex; 3], w: usize, h: usize) -> Vec<(usize, usize)> {
        let mut c = Collect(Vec::new());
        rasterize_triangle(&tri, w, h, &mut c);
        c.0.iter().map(|f| (f.0, f.1)).collect()
    }

    #[test]
    fn right_triangle_covers_hand_counted_pixels() {
        // (0,0) (4,0) (0,4): row r covers columns 0..=4-r -> 5+4+3+2+1 = 15 pixels.
        let px = pixels(
            [v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(0.0, 4.0, 0.0)],
            10,
            10,
        );
        assert_eq!(px.len(), 15);
        assert!(px.contains(&(4, 0)) && px.contains(&(0, 4)) && !px.contains(&(1, 4)));
    }

    #[test]
    fn tolerance_of_ceil441_includes_near_integer_edges() {
        // x_right = 2.000001 rounds down to 2 and x_left = 0.999999... rounds up to 1.
        let px = pixels(
            [
                v(0.999999, 0.0, 0.0),
                v(2.000001, 0.0, 0.0),
                v(0.999999, 0.5, 0.0),
            ],
            5,
            5,
        );
        assert_eq!(px, vec![(1, 0), (2, 0)]);
    }

    #[test]
    fn degenerate_and_huge_triangles_make_no_nan_and_no_panic() {
        let mut c = Collect(Vec::new());
        for tri in [
            [v(1.0, 1.0, 0.0), v(5.0, 1.0, 0.0), v(9.0, 1.0, 0.0)], // horizontal line
            [v(2.0, 0.0, 0.0), v(2.0, 3.0, 0.0), v(2.0, 9.0, 0.0)], // vertical line
            [v(3.0, 3.0, 0.0), v(3.0, 3.0, 0.0), v(3.0, 3.0, 0.0)], // a point
            [
                v(-1e300, -1e300, 0.0),
                v(1e300, -1e300, 0.0),
                v(0.0, 1e300, 0.0),
            ],
            [v(f64::NAN, 0.0, 0.0), v(1.0, 1.0, 0.0), v(0.0, 1.0, 0.0)],
            [
                v(f64::INFINITY, 0.0, 0.0),
                v(1.0, 1.0, 0.0),
                v(0.0, 1.0, 0.0),
            ],
        ] {
            rasterize_triangle(&tri, 10, 10, &mut c);
        }
        assert!(c.0.iter().all(|f| f.2.iter().all(|a| a.is_finite())));
        // The huge triangle covers the whole 10x10 image.
        assert!(c.0.len() >= 100);
    }

    #[test]
    fn nan_ends_cover_nothing() {
        assert_eq!(clipped_range(f64::NAN, 5.0, 10), None);
        assert_eq!(clipped_range(0.0, f64::NAN, 10), None);
        assert_eq!(
            clipped_range(-f64::INFINITY, f64::INFINITY, 10),
            Some((0, 9))
        );
    }

    #[test]
    fn clipping_never_wraps() {
        let px = pixels(
            [v(-10.0, -10.0, 0.0), v(20.0, -10.0, 0.0), v(5.0, 30.0, 0.0)],
            8,
            6,
        );
        assert!(px.iter().all(|&(c, r)| c < 8 && r < 6));
    }

    #[test]
    fn attributes_interpolate_linearly() {
        let mut a = v(0.0, 0.0, 0.0);
        let mut b = v(10.0, 0.0, 0.0);
        let c = v(0.0, 10.0, 0.0);
        a.attrs[1] = 0.0;
        b.attrs[1] = 1.0;
        let mut s = Collect(Vec::new());
        rasterize_triangle(&[a, b, c], 20, 20, &mut s);
        let f = s.0.iter().find(|f| f.0 == 5 && f.1 == 0).unwrap();
        assert!((f.2[1] - 0.5).abs() < 1e-15);
    }
}
