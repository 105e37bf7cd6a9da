//! The plain path: one device-space triangle (segment, point) in, its fragments out, exactly as
//! the course scan-converts (SPEC §2) and the module docs of [`crate::raster`] define; and a
//! whole [`DeviceScene`] in, its [`Framebuffer`] out, one primitive at a time in the global
//! order. Clear rather than fast; the fast path must match it bit for bit.

use super::{
    Attrs, DeviceScene, Intercept, PixelShader, RasterVertex, RenderOptions, ATTR_Z, N_ATTRS,
};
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
pub fn lerp_attrs(a: &Attrs, b: &Attrs, t: f64) -> Attrs {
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
    rasterize_triangle_rows(tri, width, height, 0..height, sink);
}

/// [`rasterize_triangle`] restricted to the image rows in `rows`: exactly its fragments on those
/// rows (each row's intercepts depend on that row alone), for the band-parallel blending.
pub fn rasterize_triangle_rows(
    tri: &[RasterVertex; 3],
    width: usize,
    height: usize,
    rows: std::ops::Range<usize>,
    sink: &mut impl FragmentSink,
) {
    if !tri.iter().all(RasterVertex::is_finite) || width == 0 || height == 0 {
        return;
    }
    let sorted = sort_by_y(tri);
    let Some((row_first, row_last)) = clipped_range(sorted[0].y, sorted[2].y, height) else {
        return;
    };
    // `row_last < height`, so `row_last + 1` cannot overflow.
    for row in row_first.max(rows.start)..(row_last + 1).min(rows.end) {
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

/// A segment ready for scan conversion: its ends ordered along its major axis (module docs
/// of [`crate::raster`], steps 2 to 4). Both paths use these functions, so every `t` and every
/// minor centre has the same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSetup {
    /// True when x is the major axis (`|x1 - x0| >= |y1 - y0|`).
    pub x_major: bool,
    /// The end with the smaller major coordinate (`P0` on a tie).
    pub a: RasterVertex,
    /// The other end.
    pub b: RasterVertex,
}

impl SegmentSetup {
    /// The setup of `seg`, or `None` when a value of an end is not finite (skipped).
    #[inline]
    pub fn new(seg: &[RasterVertex; 2]) -> Option<SegmentSetup> {
        let [p0, p1] = *seg;
        if !p0.is_finite() || !p1.is_finite() {
            return None;
        }
        let x_major = (p1.x - p0.x).abs() >= (p1.y - p0.y).abs();
        let swap = if x_major { p1.x < p0.x } else { p1.y < p0.y };
        let (a, b) = if swap { (p1, p0) } else { (p0, p1) };
        Some(SegmentSetup { x_major, a, b })
    }

    #[inline(always)]
    fn major(&self, v: &RasterVertex) -> f64 {
        if self.x_major {
            v.x
        } else {
            v.y
        }
    }

    #[inline(always)]
    fn minor(&self, v: &RasterVertex) -> f64 {
        if self.x_major {
            v.y
        } else {
            v.x
        }
    }

    /// The major steps `ceil441(m_a) ..= floor441(m_b)` inside a `width` x `height` image.
    #[inline]
    pub fn major_range(&self, width: usize, height: usize) -> Option<(usize, usize)> {
        let limit = if self.x_major { width } else { height };
        clipped_range(self.major(&self.a), self.major(&self.b), limit)
    }

    /// `t = (k - m_a) / (m_b - m_a)` at major step `k` (0 when `m_b == m_a`).
    #[inline(always)]
    pub fn t_at(&self, k: usize) -> f64 {
        let (ma, mb) = (self.major(&self.a), self.major(&self.b));
        if mb != ma {
            (k as f64 - ma) / (mb - ma)
        } else {
            0.0
        }
    }

    /// The minor centre `n_a + t (n_b - n_a)`.
    #[inline(always)]
    pub fn minor_at(&self, t: f64) -> f64 {
        let (na, nb) = (self.minor(&self.a), self.minor(&self.b));
        na + t * (nb - na)
    }

    /// The minor range of the `size` pixels around minor centre `n` (see [`square_range`]).
    #[inline(always)]
    pub fn minor_range(
        &self,
        n: f64,
        size: u32,
        width: usize,
        height: usize,
    ) -> Option<(usize, usize)> {
        square_range(n, size, if self.x_major { height } else { width })
    }
}

/// The `max(1, size)` integers from `ceil(center - size / 2)` on, clipped to `0..limit`, in
/// `f64` (a huge or infinite centre never reaches an integer cast). `None` when empty or when
/// `center` is NaN.
#[inline]
pub fn square_range(center: f64, size: u32, limit: usize) -> Option<(usize, usize)> {
    let s = f64::from(size.max(1));
    let first = (center - s / 2.0).ceil();
    let last = first + (s - 1.0);
    let lo = first.max(0.0);
    let hi = last.min(limit as f64 - 1.0);
    // NaN fails both comparisons.
    if lo <= hi && first <= last {
        Some((lo as usize, hi as usize))
    } else {
        None
    }
}

/// Scan-converts one segment of width `line_width` (see the module docs of [`crate::raster`]):
/// for each major step, one line of `max(1, line_width)` fragments across it, all with the
/// step's attributes. Segments with a non-finite value are skipped.
pub fn rasterize_segment(
    seg: &[RasterVertex; 2],
    width: usize,
    height: usize,
    line_width: u32,
    sink: &mut impl FragmentSink,
) {
    let Some(s) = SegmentSetup::new(seg) else {
        return;
    };
    let Some((k0, k1)) = s.major_range(width, height) else {
        return;
    };
    for k in k0..=k1 {
        let t = s.t_at(k);
        let attrs = lerp_attrs(&s.a.attrs, &s.b.attrs, t);
        let Some((n0, n1)) = s.minor_range(s.minor_at(t), line_width, width, height) else {
            continue;
        };
        for n in n0..=n1 {
            let (col, row) = if s.x_major { (k, n) } else { (n, k) };
            sink.fragment(col, row, &attrs);
        }
    }
}

/// Scan-converts one point as a square of side `max(1, point_size)` (see the module docs of
/// [`crate::raster`]); every fragment has the point's attributes. A point with a non-finite
/// value is skipped.
pub fn rasterize_dot(
    p: &RasterVertex,
    width: usize,
    height: usize,
    point_size: u32,
    sink: &mut impl FragmentSink,
) {
    if !p.is_finite() {
        return;
    }
    let (Some((c0, c1)), Some((r0, r1))) = (
        square_range(p.x, point_size, width),
        square_range(p.y, point_size, height),
    ) else {
        return;
    };
    for row in r0..=r1 {
        for col in c0..=c1 {
            sink.fragment(col, row, &p.attrs);
        }
    }
}

/// The depth test and the pixel write, shared by every plain-path render: `write(idx, shader,
/// attrs)` for each fragment that passes, with the shader of the primitive being drawn.
struct DepthTestSink<'a, F: FnMut(usize, &PixelShader, &Attrs)> {
    depth: &'a mut [f64],
    width: usize,
    depth_test: bool,
    shader: PixelShader,
    write: F,
}

impl<F: FnMut(usize, &PixelShader, &Attrs)> FragmentSink for DepthTestSink<'_, F> {
    #[inline]
    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        let idx = row * self.width + col;
        let z = attrs[ATTR_Z];
        // The later primitive wins a tie: `>=`.
        if !self.depth_test || z >= self.depth[idx] {
            self.depth[idx] = z;
            (self.write)(idx, &self.shader, attrs);
        }
    }
}

/// Every primitive in the global order: the triangles with the scene's shader, then the
/// segments and the points unlit.
fn draw_all<F: FnMut(usize, &PixelShader, &Attrs)>(
    scene: &DeviceScene,
    opts: &RenderOptions,
    sink: &mut DepthTestSink<'_, F>,
) {
    let (w, h) = (scene.width, scene.height);
    sink.shader = scene.shader;
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), w, h, sink);
    }
    sink.shader = PixelShader::Unlit;
    for j in 0..scene.segments.len() {
        rasterize_segment(&scene.segment(j), w, h, opts.line_width, sink);
    }
    for k in 0..scene.dots.len() {
        rasterize_dot(&scene.dot(k), w, h, opts.point_size, sink);
    }
}

/// The plain path: every primitive in the global order (triangles, segments, points, each in
/// input order), every fragment depth-tested and, when it passes, shaded and written. The
/// executable specification of every image. A scene with an opacity below 1 is blended by the
/// rule of [`crate::raster::blend`] instead.
pub fn render_plain(scene: &DeviceScene, opts: &RenderOptions) -> Framebuffer {
    if super::blend::is_blended(scene) {
        return super::blend::render_blended(scene, opts);
    }
    let mut fb = Framebuffer::new(scene.width, scene.height);
    fb.clear(opts.background);
    let rgb = &mut fb.rgb;
    let mut sink = DepthTestSink {
        depth: &mut fb.depth,
        width: scene.width,
        depth_test: opts.depth_test,
        shader: scene.shader,
        write: |idx: usize, shader: &PixelShader, attrs: &Attrs| {
            rgb[3 * idx..3 * idx + 3].copy_from_slice(&shader.color_of(attrs));
        },
    };
    draw_all(scene, opts, &mut sink);
    fb
}

/// The total shade of the visible fragment at every pixel (NaN where nothing is drawn), row 0 at
/// the bottom: the lecture's "shading value for each pixel", from the same function as the image.
pub fn render_shade_map(scene: &DeviceScene, opts: &RenderOptions) -> Vec<f32> {
    let mut depth = vec![-1.0; scene.width * scene.height];
    let mut shade = vec![f32::NAN; scene.width * scene.height];
    let mut sink = DepthTestSink {
        depth: &mut depth,
        width: scene.width,
        depth_test: opts.depth_test,
        shader: scene.shader,
        write: |idx: usize, shader: &PixelShader, attrs: &Attrs| {
            shade[idx] = shader.shade_of(attrs) as f32
        },
    };
    draw_all(scene, opts, &mut sink);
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

    fn segment_pixels(a: RasterVertex, b: RasterVertex, lw: u32) -> Vec<(usize, usize)> {
        let mut c = Collect(Vec::new());
        rasterize_segment(&[a, b], 10, 8, lw, &mut c);
        let mut px: Vec<_> = c.0.iter().map(|f| (f.0, f.1)).collect();
        px.sort_unstable();
        px
    }

    #[test]
    fn wide_horizontal_segment_covers_a_hand_counted_block() {
        // x-major, columns 1..=5; minor centre 2, first row ceil(2 - 1.5) = 1: rows 1, 2, 3.
        let px = segment_pixels(v(5.0, 2.0, 0.0), v(1.0, 2.0, 0.0), 3);
        let want: Vec<_> = (1..=5).flat_map(|c| (1..=3).map(move |r| (c, r))).collect();
        assert_eq!(px, want);
    }

    #[test]
    fn thin_diagonal_takes_the_nearest_row_lower_on_a_tie() {
        // (0,0)-(4,2): y = c / 2; rows ceil(y - 0.5) = 0, 0, 1, 1, 2.
        let px = segment_pixels(v(0.0, 0.0, 0.0), v(4.0, 2.0, 0.0), 1);
        assert_eq!(px, vec![(0, 0), (1, 0), (2, 1), (3, 1), (4, 2)]);
    }

    #[test]
    fn y_major_segment_of_width_two() {
        // Rows 0..=3, x = 2.3 + (r / 3) 0.8 = 2.3, 2.567, 2.833, 3.1; first column
        // ceil(x - 1) = 2, 2, 2, 3.
        let px = segment_pixels(v(2.3, 0.0, 0.0), v(3.1, 3.0, 0.0), 2);
        let mut want = vec![
            (2, 0),
            (3, 0),
            (2, 1),
            (3, 1),
            (2, 2),
            (3, 2),
            (3, 3),
            (4, 3),
        ];
        want.sort_unstable();
        assert_eq!(px, want);
    }

    #[test]
    fn zero_length_segments_and_clipping() {
        assert_eq!(
            segment_pixels(v(3.3, 3.3, 0.0), v(3.3, 3.3, 0.0), 1),
            vec![]
        );
        assert_eq!(
            segment_pixels(v(3.0, 3.0, 0.0), v(3.0, 3.0, 0.0), 1),
            vec![(3, 3)]
        );
        // Width 4 at row 0.2: first row ceil(-1.8) = -1, clipped to rows 0..=2.
        assert_eq!(
            segment_pixels(v(8.0, 0.2, 0.0), v(12.0, 0.2, 0.0), 4),
            vec![(8, 0), (8, 1), (8, 2), (9, 0), (9, 1), (9, 2)]
        );
        assert_eq!(
            segment_pixels(v(f64::NAN, 1.0, 0.0), v(3.0, 3.0, 0.0), 1),
            vec![]
        );
        // m_b - m_a overflows to infinity: every t is 0, so the row is the first end's
        // (ceil(1 - 0.5) = 1) across the image. Deterministic, if not geometry.
        assert_eq!(
            segment_pixels(v(-1e308, 1.0, 0.0), v(1e308, 1e308, 0.0), 1),
            (0..10).map(|c| (c, 1)).collect::<Vec<_>>()
        );
        // |dy| overflows to infinity, so y is major and again every t is 0: column
        // ceil(0 - 0.5) = 0 up the image.
        assert_eq!(
            segment_pixels(v(0.0, -1e308, 0.0), v(1e308, 1e308, 0.0), 1),
            (0..8).map(|r| (0, r)).collect::<Vec<_>>()
        );
        // Both differences infinite: x is major, t = 0 and the minor centre is
        // -1e308 + 0 * inf = NaN: nothing is drawn.
        assert_eq!(
            segment_pixels(v(-1e308, -1e308, 0.0), v(1e308, 1e308, 0.0), 1),
            vec![]
        );
    }

    #[test]
    fn segment_depth_and_colour_interpolate_along_the_major_axis() {
        let mut a = v(0.0, 0.0, 0.0);
        let mut b = v(4.0, 1.0, 1.0);
        a.attrs[1] = 1.0;
        b.attrs[1] = 0.0;
        let mut c = Collect(Vec::new());
        rasterize_segment(&[b, a], 10, 8, 1, &mut c);
        let f = c.0.iter().find(|f| f.0 == 1).unwrap();
        assert_eq!((f.2[0], f.2[1]), (0.25, 0.75));
    }

    #[test]
    fn points_are_squares_of_their_size() {
        let dot = |x, y, s| {
            let mut c = Collect(Vec::new());
            rasterize_dot(&v(x, y, 0.0), 10, 8, s, &mut c);
            let mut px: Vec<_> = c.0.iter().map(|f| (f.0, f.1)).collect();
            px.sort_unstable();
            px
        };
        // Size 2 at (3.5, 3.5): ceil(2.5) = 3, so columns and rows 3 and 4.
        assert_eq!(dot(3.5, 3.5, 2), vec![(3, 3), (3, 4), (4, 3), (4, 4)]);
        // Size 3 at the corner: ceil(-1.5) = -1, clipped to 0..=1.
        assert_eq!(dot(0.0, 0.0, 3), vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
        assert_eq!(dot(2.5, 2.0, 1), vec![(2, 2)]);
        assert_eq!(dot(2.0, 2.0, 0), vec![(2, 2)]);
        assert_eq!(dot(f64::INFINITY, 2.0, 1), vec![]);
        assert_eq!(square_range(f64::NAN, 3, 10), None);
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
