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

/// Why [`DeviceScene::concat`] refused its parts.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConcatError {
    /// No part was given.
    #[error("no scenes to join")]
    Empty,
    /// The parts are not all of one image size.
    #[error("scene {part} is {got:?} pixels, the first is {want:?}")]
    Size {
        /// The part that differs.
        part: usize,
        /// Its width and height.
        got: (usize, usize),
        /// The first part's width and height.
        want: (usize, usize),
    },
    /// The parts shade triangles differently (pixel shader, flat colour or face shades).
    #[error("scene {0} shades its triangles differently from the first")]
    Shading(usize),
    /// A part's opacity vector does not have one value per primitive.
    #[error("scene {0} has an opacity vector of the wrong length")]
    Opacity(usize),
    /// The parts together have more points than a `u32` index can address.
    #[error("the scenes together have more points than meshshot indexes (4294967295)")]
    TooManyPoints,
}

impl DeviceScene {
    /// The parts drawn as one scene, in the global id order: every part's triangles (part by
    /// part, each in its own order), then every part's segments, then every part's points. The
    /// points are appended and the indices moved with them; the opacity vectors are joined in
    /// that order (an opaque part's primitives get 1), or `None` when every part is opaque.
    ///
    /// The image of the result is the image of one scene holding the same primitives in that
    /// order: cell colours are joined when every part has them or none does; when only some do,
    /// those parts' primitives get points of their own carrying the colours
    /// [`DeviceScene::triangle`] (and `segment`, `dot`) would give them, so every fragment's
    /// attributes are unchanged. The parts must agree on the size and the triangle shading.
    pub fn concat(parts: &[DeviceScene]) -> Result<DeviceScene, ConcatError> {
        let first = parts.first().ok_or(ConcatError::Empty)?;
        for (i, p) in parts.iter().enumerate() {
            if (p.width, p.height) != (first.width, first.height) {
                return Err(ConcatError::Size {
                    part: i,
                    got: (p.width, p.height),
                    want: (first.width, first.height),
                });
            }
            if p.shader != first.shader
                || p.flat_color != first.flat_color
                || p.face_shade.is_some() != first.face_shade.is_some()
            {
                return Err(ConcatError::Shading(i));
            }
            if p.opacity
                .as_ref()
                .is_some_and(|o| o.len() != p.primitives())
            {
                return Err(ConcatError::Opacity(i));
            }
        }
        let with_cells = parts.iter().filter(|p| p.cell_colors.is_some()).count();
        let bake = with_cells != 0 && with_cells != parts.len();
        let points_of = |p: &DeviceScene| {
            if bake && p.cell_colors.is_some() {
                3 * p.triangles.len() + 2 * p.segments.len() + p.dots.len()
            } else {
                p.points.len()
            }
        };
        let total = parts
            .iter()
            .try_fold(0usize, |acc, p| acc.checked_add(points_of(p)))
            .filter(|&n| n <= u32::MAX as usize)
            .ok_or(ConcatError::TooManyPoints)?;
        let mut out = DeviceScene {
            width: first.width,
            height: first.height,
            points: Vec::with_capacity(total),
            triangles: Vec::new(),
            face_shade: first.face_shade.as_ref().map(|_| Vec::new()),
            segments: Vec::new(),
            dots: Vec::new(),
            flat_color: first.flat_color,
            cell_colors: (with_cells == parts.len()).then(CellColors::default),
            shader: first.shader,
            opacity: parts.iter().any(|p| p.opacity.is_some()).then(Vec::new),
        };
        // Each part's base index (its first point in `out.points`) and its own primitives, as
        // indices into `out.points`.
        let mut bases = Vec::with_capacity(parts.len());
        for p in parts {
            let base = out.points.len() as u32;
            bases.push(base);
            if bake && p.cell_colors.is_some() {
                for i in 0..p.triangles.len() {
                    out.points.extend_from_slice(&p.triangle(i));
                }
                for j in 0..p.segments.len() {
                    out.points.extend_from_slice(&p.segment(j));
                }
                for k in 0..p.dots.len() {
                    out.points.push(p.dot(k));
                }
            } else {
                out.points.extend_from_slice(&p.points);
            }
        }
        let baked = |p: &DeviceScene| bake && p.cell_colors.is_some();
        for (p, &base) in parts.iter().zip(&bases) {
            if baked(p) {
                let n = p.triangles.len() as u32;
                out.triangles
                    .extend((0..n).map(|i| [base + 3 * i, base + 3 * i + 1, base + 3 * i + 2]));
            } else {
                out.triangles
                    .extend(p.triangles.iter().map(|t| t.map(|k| k + base)));
            }
            if let (Some(all), Some(own)) = (&mut out.face_shade, &p.face_shade) {
                all.extend_from_slice(own);
            }
        }
        for (p, &base) in parts.iter().zip(&bases) {
            if baked(p) {
                let start = base + 3 * p.triangles.len() as u32;
                let n = p.segments.len() as u32;
                out.segments
                    .extend((0..n).map(|j| [start + 2 * j, start + 2 * j + 1]));
            } else {
                out.segments
                    .extend(p.segments.iter().map(|s| s.map(|k| k + base)));
            }
        }
        for (p, &base) in parts.iter().zip(&bases) {
            if baked(p) {
                let start = base + 3 * p.triangles.len() as u32 + 2 * p.segments.len() as u32;
                out.dots.extend((0..p.dots.len() as u32).map(|k| start + k));
            } else {
                out.dots.extend(p.dots.iter().map(|k| k + base));
            }
        }
        if let Some(cells) = &mut out.cell_colors {
            for p in parts {
                let own = p.cell_colors.as_ref().expect("every part has cell colours");
                cells.triangles.extend_from_slice(&own.triangles);
            }
            for p in parts {
                let own = p.cell_colors.as_ref().expect("every part has cell colours");
                cells.segments.extend_from_slice(&own.segments);
            }
            for p in parts {
                let own = p.cell_colors.as_ref().expect("every part has cell colours");
                cells.dots.extend_from_slice(&own.dots);
            }
        }
        if let Some(all) = &mut out.opacity {
            // Triangles, then segments, then points, each part's share in part order.
            let ranges = |p: &DeviceScene| {
                let t = p.triangles.len();
                let s = p.segments.len();
                [(0, t), (t, t + s), (t + s, t + s + p.dots.len())]
            };
            for kind in 0..3 {
                for p in parts {
                    let (lo, hi) = ranges(p)[kind];
                    match &p.opacity {
                        Some(o) => all.extend_from_slice(&o[lo..hi]),
                        None => all.extend(std::iter::repeat_n(1.0, hi - lo)),
                    }
                }
            }
        }
        Ok(out)
    }
}
