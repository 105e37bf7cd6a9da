//! Scan conversion: device-space triangles in, fragments (column, row, interpolated attributes)
//! out. `plain` is the executable specification; `fast` gives the same bytes in parallel.

pub mod fast;
pub mod plain;

/// Attribute slots interpolated along edges and across rows, each independently:
/// depth, colour, normal and the per-vertex shade (Gouraud / flat).
pub const ATTR_Z: usize = 0;
pub const ATTR_R: usize = 1;
pub const ATTR_NX: usize = 4;
pub const ATTR_SHADE: usize = 7;
pub const N_ATTRS: usize = 8;

/// Interpolated values: `[z, r, g, b, nx, ny, nz, shade]`.
pub type Attrs = [f64; N_ATTRS];

/// One corner of a device-space triangle: pixel coordinates and its attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterVertex {
    pub x: f64,
    pub y: f64,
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
    pub x: f64,
    pub attrs: Attrs,
}
