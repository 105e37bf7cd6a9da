//! The pixel shader: a fragment's interpolated attributes in, the pixel's bytes (and its shade)
//! out. The one shading function both raster paths call.

use super::{Attrs, ATTR_NX, ATTR_R, ATTR_SHADE};
use crate::math::{normalize, Vec3};
use crate::shade::{shade_lights, LightingParameters, Lights, ShadeComponents, ShadeTerm};

/// How each pixel's colour is computed from its interpolated attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PixelShader {
    /// `ceil441(255 c)`.
    Unlit,
    /// `ceil441(255 min(1, c * shade))` with the interpolated per-vertex (or per-face) shade.
    Interpolated,
    /// Phong at the pixel from the interpolated normal, then as `Interpolated`.
    Phong {
        /// The material and the light's constants.
        params: LightingParameters,
        /// The lights (their directions `L` and intensities).
        lights: Lights,
        /// The (constant) view direction `V`.
        view: Vec3,
        /// Which term the image shows.
        term: ShadeTerm,
        /// Renormalise the interpolated normal first (not the course's way).
        renormalize: bool,
    },
}

impl PixelShader {
    /// This shader 4 lanes wide ([`crate::shade::PhongLanes`]), when it is Phong.
    pub fn phong_lanes(&self) -> Option<crate::shade::PhongLanes> {
        match *self {
            PixelShader::Phong {
                params,
                lights,
                view,
                term,
                renormalize,
            } => Some(crate::shade::PhongLanes::with_lights(
                params,
                lights,
                view,
                term,
                renormalize,
            )),
            _ => None,
        }
    }

    /// The shade of a fragment (1 when unlit): the value the pixel's colour is multiplied by.
    #[inline(always)]
    pub fn shade_of(&self, attrs: &Attrs) -> f64 {
        match self {
            PixelShader::Unlit => 1.0,
            PixelShader::Interpolated => attrs[ATTR_SHADE],
            PixelShader::Phong { .. } => self.components_of(attrs).map_or(1.0, |(c, t)| c.term(t)),
        }
    }

    /// Phong's components at a fragment (`None` unless per-pixel shading).
    #[inline(always)]
    pub fn components_of(&self, attrs: &Attrs) -> Option<(ShadeComponents, ShadeTerm)> {
        match self {
            PixelShader::Phong {
                params,
                lights,
                view,
                term,
                renormalize,
            } => {
                let n = fragment_normal(attrs, *renormalize);
                Some((shade_lights(params, n, lights, *view), *term))
            }
            _ => None,
        }
    }

    /// The pixel's bytes.
    #[inline(always)]
    pub fn color_of(&self, attrs: &Attrs) -> [u8; 3] {
        use crate::shade::{color_byte, phong_pixel_lights, shaded_byte};
        let c = [attrs[ATTR_R], attrs[ATTR_R + 1], attrs[ATTR_R + 2]];
        match self {
            PixelShader::Unlit => [color_byte(c[0]), color_byte(c[1]), color_byte(c[2])],
            PixelShader::Interpolated => {
                let s = attrs[ATTR_SHADE];
                [
                    shaded_byte(c[0], s),
                    shaded_byte(c[1], s),
                    shaded_byte(c[2], s),
                ]
            }
            PixelShader::Phong {
                params,
                lights,
                view,
                term,
                renormalize,
            } => {
                let n = fragment_normal(attrs, *renormalize);
                // The same bytes as shading with `shade_lights` (see `phong_pixel_lights`),
                // mostly without pow.
                phong_pixel_lights(params, n, lights, *view, *term, c)
            }
        }
    }
}

/// The interpolated normal of a fragment, renormalised when asked (not the course's way).
#[inline(always)]
fn fragment_normal(attrs: &Attrs, renormalize: bool) -> Vec3 {
    let n = [attrs[ATTR_NX], attrs[ATTR_NX + 1], attrs[ATTR_NX + 2]];
    if renormalize {
        normalize(n)
    } else {
        n
    }
}
