//! Scan conversion: device-space triangles ([`DeviceScene`]) and [`RenderOptions`] in, fragments
//! (column, row, interpolated attributes) and finally a [`crate::Framebuffer`] out. [`plain`] is
//! the executable specification; [`fast`] gives the same bytes in parallel.
//!
//! Everything the raster stage reads is defined here or below (`shade`, `math`): the scene stage
//! builds a [`DeviceScene`] and the render stage hands it over, so no arrow points back up.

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
    /// every fragment overwrites, the later triangle wins.
    pub depth_test: bool,
    /// The colour of pixels no fragment covers.
    pub background: [u8; 3],
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            depth_test: true,
            background: [0, 0, 0],
        }
    }
}

/// Device-space triangles ready for either raster path: what the raster stage reads, and all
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
    /// Every triangle takes its first corner's colour.
    pub flat_color: bool,
    /// How a fragment's attributes become the pixel's colour.
    pub shader: PixelShader,
}

impl DeviceScene {
    /// Triangle `i`'s three corners, with the per-triangle rules (flat colour, face shade)
    /// applied. Both raster paths read triangles through this one function.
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
        if let Some(face) = &self.face_shade {
            for v in &mut tri {
                v.attrs[ATTR_SHADE] = face[i];
            }
        }
        tri
    }
}
