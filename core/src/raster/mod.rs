//! Scan conversion: device-space primitives ([`DeviceScene`]: triangles, segments, points) and
//! [`RenderOptions`] in, fragments (column, row, interpolated attributes) and finally a
//! [`crate::Framebuffer`] out. [`plain`] is the executable specification; [`fast`] gives the
//! same bytes in parallel.
//!
//! Everything the raster stage reads is defined here or below (`shade`, `math`): the scene stage
//! builds a [`DeviceScene`] and the render stage hands it over, so no arrow points back up.
//!
//! # Primitives and their order
//! A scene draws triangles, segments and points in one global order: every triangle (in input
//! order), then every segment, then every point. With the depth test a fragment is kept when
//! `z >= zbuf` (depth cleared to -1), so at equal depth the later primitive wins: a point over a
//! segment over a triangle, and a wireframe drawn at its own surface's depth shows. Without the
//! depth test the later primitive always wins. The fast path's visibility key `(z, id)` numbers
//! the primitives in this order: triangle `i` is `i + 1`, segment `j` is `T + j + 1`, point `k`
//! is `T + S + k + 1` (`T` triangles, `S` segments).
//!
//! # Triangles (SPEC §2)
//! See [`plain::rasterize_triangle`]: rows `ceil441(y_lo) ..= floor441(y_hi)`, the long edge
//! and the active short edge, columns `ceil441(x_left) ..= floor441(x_right)`, every attribute
//! `a + t (b - a)`.
//!
//! # Segments
//! A segment from `P0` to `P1` (device x, y and attributes, after [`DeviceScene::segment`]'s
//! cell colour) of width `w = max(1, line_width)` pixels:
//! 1. It is skipped when any coordinate or attribute of an end is not finite.
//! 2. The major axis is x when `|x1 - x0| >= |y1 - y0|`, else y; `m` is the major coordinate
//!    and `n` the minor one. The ends are ordered so that `m_a <= m_b` (on a tie `P0` stays
//!    first).
//! 3. Major range: every integer `k` in `ceil441(m_a) ..= floor441(m_b)` (the triangles'
//!    rounding: both ends included, so the segments of a polyline leave no gap), clipped to the
//!    image.
//! 4. At each `k`: `t = (k - m_a) / (m_b - m_a)` (`t = 0` when `m_b == m_a`), every attribute
//!    `a + t (b - a)` slot by slot (z included), and the minor centre `n = n_a + t (n_b - n_a)`,
//!    all in `f64` in that order.
//! 5. Minor range: the `w` integers from `first = ceil(n - w / 2)` (plain `ceil`) to
//!    `first + w - 1`, clipped to the image; none when `n` is NaN. So a width-1 segment covers
//!    exactly one pixel per major step, the one whose centre is nearest (`n` exactly between
//!    two centres goes to the lower one). Each of these `w` fragments has step 4's attributes.
//!
//! The ends are cut square at `m_a` and `m_b` (no caps, no joins); a segment of zero length
//! covers at most one line of `w` pixels (when its end lies within 1e-5 of a pixel centre).
//!
//! # Points
//! A point `P` of size `s = max(1, point_size)` covers the columns `ceil(x - s / 2) ..` (`s` of
//! them) and the rows `ceil(y - s / 2) ..` (`s` of them), clipped to the image; every fragment
//! has `P`'s attributes (after [`DeviceScene::dot`]'s cell colour). It is skipped when a value
//! is not finite.
//!
//! # Lighting of segments and points
//! Segments and points are drawn unlit: each channel is `ceil441(255 c)` of their colour
//! ([`PixelShader::Unlit`]), whatever the scene's shading, as VTK and ParaView draw lines and
//! vertices that have no normals (the usual case; point normals, when a mesh has them, are not
//! used for them). In the shade map their shade is 1.
//!
//! # Opacity
//! When [`DeviceScene::opacity`] gives some primitive an opacity below 1, both paths blend
//! every fragment of a pixel far to near by the exact, order-independent rule of [`blend`].

pub mod blend;
pub mod fast;
pub mod plain;
pub mod shader;

pub use shader::PixelShader;

/// Slot of the depth in [`Attrs`].
pub const ATTR_Z: usize = 0;
/// First of the three colour slots (r, g, b) in [`Attrs`].
pub const ATTR_R: usize = 1;
/// First of the three normal slots (nx, ny, nz) in [`Attrs`].
pub const ATTR_NX: usize = 4;
/// Slot of the per-vertex (Gouraud) or per-face (flat) shade in [`Attrs`].
pub const ATTR_SHADE: usize = 7;
/// Number of attribute slots.
pub const N_ATTRS: usize = 8;

/// Interpolated values: `[z, r, g, b, nx, ny, nz, shade]`, each slot interpolated along edges and
/// across rows independently.
pub type Attrs = [f64; N_ATTRS];

/// One corner of a device-space triangle: pixel coordinates and its attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterVertex {
    /// Device x (column units; pixel centres at integers).
    pub x: f64,
    /// Device y (row units, row 0 at the bottom).
    pub y: f64,
    /// Depth, colour, normal and shade.
    pub attrs: Attrs,
}

impl RasterVertex {
    /// True when x, y and every attribute are finite (others are skipped, never rasterized).
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.attrs.iter().all(|a| a.is_finite())
    }
}

/// Where a row meets one edge of the triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intercept {
    /// The intercept's x.
    pub x: f64,
    /// The attributes interpolated along the edge to that row.
    pub attrs: Attrs,
}

/// What a render does besides rasterizing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Keep the nearest fragment (`z >= zbuf`, depth cleared to -1). Off for 1B and 1D phase 1:
    /// every fragment overwrites, the later primitive wins.
    pub depth_test: bool,
    /// The colour of pixels no fragment covers.
    pub background: [u8; 3],
    /// Width of segments in pixels (0 counts as 1); see the module docs.
    pub line_width: u32,
    /// Side of the square a point covers, in pixels (0 counts as 1).
    pub point_size: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            depth_test: true,
            background: [0, 0, 0],
            line_width: 1,
            point_size: 1,
        }
    }
}

/// One colour per primitive, for colouring by cell data (flat, as VTK does): it replaces the
/// points' colours on every corner or end of the primitive.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CellColors {
    /// Per triangle of [`DeviceScene::triangles`].
    pub triangles: Vec<[f64; 3]>,
    /// Per segment of [`DeviceScene::segments`].
    pub segments: Vec<[f64; 3]>,
    /// Per point of [`DeviceScene::dots`].
    pub dots: Vec<[f64; 3]>,
}

/// Device-space primitives ready for either raster path: what the raster stage reads, and all
/// of it (the scene stage builds it; [`crate::scene::Scene`] wraps it with its bookkeeping).
#[derive(Debug, Clone)]
pub struct DeviceScene {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// Per point: device x, y and attributes (z, colour, normal, shade).
    pub points: Vec<RasterVertex>,
    /// Triangles to draw (indices into `points`), in drawing order (a later one wins a tie).
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle, its face shade (flat shading only).
    pub face_shade: Option<Vec<f64>>,
    /// Segments to draw (indices into `points`), in drawing order, after every triangle.
    pub segments: Vec<[u32; 2]>,
    /// Points to draw as squares (indices into `points`), in drawing order, after every
    /// segment.
    pub dots: Vec<u32>,
    /// Every triangle takes its first corner's colour.
    pub flat_color: bool,
    /// One colour per primitive (cell data), instead of the points' colours.
    pub cell_colors: Option<CellColors>,
    /// How a triangle fragment's attributes become the pixel's colour (segments and points are
    /// unlit).
    pub shader: PixelShader,
    /// Per primitive, in id order (every triangle, then every segment, then every point; length
    /// [`DeviceScene::primitives`]), its opacity in `[0, 1]`. `None`: every primitive opaque,
    /// the z-buffer rule. (The blending rule for `Some` is defined by the raster stage.)
    pub opacity: Option<Vec<f64>>,
}

impl DeviceScene {
    /// Triangle `i`'s three corners, with the per-triangle rules (flat colour, cell colour,
    /// face shade) applied. Both raster paths read triangles through this one function.
    #[inline]
    pub fn triangle(&self, i: usize) -> [RasterVertex; 3] {
        let [a, b, c] = self.triangles[i];
        let mut tri = [
            self.points[a as usize],
            self.points[b as usize],
            self.points[c as usize],
        ];
        if self.flat_color {
            let c0 = [
                tri[0].attrs[ATTR_R],
                tri[0].attrs[ATTR_R + 1],
                tri[0].attrs[ATTR_R + 2],
            ];
            for v in &mut tri[1..] {
                v.attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&c0);
            }
        }
        if let Some(cells) = &self.cell_colors {
            for v in &mut tri {
                v.attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&cells.triangles[i]);
            }
        }
        if let Some(face) = &self.face_shade {
            for v in &mut tri {
                v.attrs[ATTR_SHADE] = face[i];
            }
        }
        tri
    }

    /// Segment `j`'s two ends, with its cell colour applied. Both raster paths read segments
    /// through this one function.
    #[inline]
    pub fn segment(&self, j: usize) -> [RasterVertex; 2] {
        let [a, b] = self.segments[j];
        let mut seg = [self.points[a as usize], self.points[b as usize]];
        if let Some(cells) = &self.cell_colors {
            for v in &mut seg {
                v.attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&cells.segments[j]);
            }
        }
        seg
    }

    /// Point `k` of [`DeviceScene::dots`], with its cell colour applied.
    #[inline]
    pub fn dot(&self, k: usize) -> RasterVertex {
        let mut p = self.points[self.dots[k] as usize];
        if let Some(cells) = &self.cell_colors {
            p.attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&cells.dots[k]);
        }
        p
    }

    /// Triangles, segments and points in all: the number of ids the fast path hands out.
    pub fn primitives(&self) -> usize {
        self.triangles.len() + self.segments.len() + self.dots.len()
    }
}
