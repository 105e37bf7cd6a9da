//! Phong lighting: a normal, a light and a view direction in, the ambient, diffuse, specular and
//! total shade out (one pure function, used by every image and every component image).

use crate::math::{dot, normalize, Vec3};

/// How the diffuse term treats light from behind the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sidedness {
    /// `|L.N|`: the course's 2016 and 2019 editions.
    TwoSided,
    /// `max(0, L.N)`: the 2021 edition.
    OneSided,
}

/// The lecture's `LightingParameters` (Lecture 8): light direction and material constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightingParameters {
    /// Direction *towards* which the light shines in the course's formulas (`L`).
    pub light_dir: Vec3,
    pub ka: f64,
    pub kd: f64,
    pub ks: f64,
    pub alpha: f64,
    pub diffuse: Sidedness,
    /// Normalise `R = 2(L.N)N - L` before the dot with `V` (2021 edition).
    pub normalize_reflection: bool,
}

impl Default for LightingParameters {
    /// The lecture's defaults: L = (-0.6, 0, -0.8), Ka 0.3, Kd 0.7, Ks 5.3, alpha 7.5, two-sided.
    fn default() -> Self {
        LightingParameters {
            light_dir: [-0.6, 0.0, -0.8],
            ka: 0.3,
            kd: 0.7,
            ks: 5.3,
            alpha: 7.5,
            diffuse: Sidedness::TwoSided,
            normalize_reflection: false,
        }
    }
}

/// The terms of the Phong model at one point, each already weighted by its constant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShadeComponents {
    /// `Ka`.
    pub ambient: f64,
    /// `Kd * diffuse`.
    pub diffuse: f64,
    /// `Ks * max(0, R.V)^alpha`.
    pub specular: f64,
    /// `Ka + Kd * diffuse + specular`, summed in that order.
    pub total: f64,
    /// `L.N` (signed), for traces.
    pub l_dot_n: f64,
    /// The reflection vector used (normalised when asked), for traces.
    pub reflection: Vec3,
    /// `R.V`, for traces.
    pub r_dot_v: f64,
}

/// Which term an image shows: the full shade or one component alone (the course's
/// `ambient.png`, `diffuse.png`, `specular.png`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShadeTerm {
    #[default]
    Total,
    Ambient,
    Diffuse,
    Specular,
}

impl ShadeComponents {
    pub fn term(&self, term: ShadeTerm) -> f64 {
        match term {
            ShadeTerm::Total => self.total,
            ShadeTerm::Ambient => self.ambient,
            ShadeTerm::Diffuse => self.diffuse,
            ShadeTerm::Specular => self.specular,
        }
    }
}

/// Phong at one point: `n` the (possibly unnormalised) normal, `l` the light direction, `v` the
/// view direction. The operation order is the course's: `L.N = Lx Nx + Ly Ny + Lz Nz`,
/// `R_i = 2 (L.N) N_i - L_i`, `spec = Ks * pow(R.V, alpha)` when `R.V > 0`.
#[inline]
pub fn shade(params: &LightingParameters, n: Vec3, l: Vec3, v: Vec3) -> ShadeComponents {
    let l_dot_n = dot(l, n);
    let diffuse = match params.diffuse {
        Sidedness::TwoSided => l_dot_n.abs(),
        Sidedness::OneSided => l_dot_n.max(0.0),
    };
    let mut r = [
        2.0 * l_dot_n * n[0] - l[0],
        2.0 * l_dot_n * n[1] - l[1],
        2.0 * l_dot_n * n[2] - l[2],
    ];
    if params.normalize_reflection {
        r = normalize(r);
    }
    let r_dot_v = dot(r, v);
    let specular = if r_dot_v > 0.0 {
        params.ks * r_dot_v.powf(params.alpha)
    } else {
        0.0
    };
    let ambient = params.ka;
    let diffuse = params.kd * diffuse;
    ShadeComponents {
        ambient,
        diffuse,
        specular,
        total: ambient + diffuse + specular,
        l_dot_n,
        reflection: r,
        r_dot_v,
    }
}

/// The course's pixel rule for a shaded colour: `ceil441(255 * min(1, c * shade))`, clamped to
/// a byte (interpolation can overshoot [0, 1] by rounding).
#[inline]
pub fn shaded_byte(c: f64, shade: f64) -> u8 {
    color_byte((c * shade).min(1.0))
}

/// The course's pixel rule for an unshaded colour: `ceil441(255 * c)`, clamped to a byte.
#[inline]
pub fn color_byte(c: f64) -> u8 {
    let v = crate::ceil441(255.0 * c);
    // `as` saturates and maps NaN to 0; the explicit clamp documents the intent.
    v.clamp(0.0, 255.0) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perpendicular_light_gives_no_diffuse() {
        let p = LightingParameters::default();
        // N perpendicular to L = (-0.6, 0, -0.8).
        let s = shade(&p, [0.8, 0.0, -0.6], p.light_dir, [0.0, 0.0, -1.0]);
        assert!(s.diffuse.abs() < 1e-15);
        assert_eq!(s.ambient, 0.3);
    }

    #[test]
    fn mirror_direction_gives_full_specular() {
        let p = LightingParameters::default();
        let n = [0.0, 0.0, 1.0];
        // L = (-0.6, 0, -0.8): R = 2(L.N)N - L = (0.6, 0, -0.8).
        let s = shade(&p, n, p.light_dir, [0.6, 0.0, -0.8]);
        assert!((s.r_dot_v - 1.0).abs() < 1e-15);
        assert!((s.specular - 5.3).abs() < 1e-12);
        // Hand arithmetic: 0.3 + 0.7 * 0.8 + 5.3.
        assert!((s.total - (0.3 + 0.56 + 5.3)).abs() < 1e-12);
    }

    #[test]
    fn two_sided_and_one_sided_diffuse() {
        let mut p = LightingParameters::default();
        let n = [0.0, 0.0, 1.0]; // L.N = -0.8
        assert!((shade(&p, n, p.light_dir, [0.0, 0.0, 1.0]).diffuse - 0.56).abs() < 1e-15);
        p.diffuse = Sidedness::OneSided;
        assert_eq!(shade(&p, n, p.light_dir, [0.0, 0.0, 1.0]).diffuse, 0.0);
    }

    #[test]
    fn specular_is_zero_away_from_the_mirror() {
        let p = LightingParameters::default();
        let s = shade(&p, [0.0, 0.0, 1.0], p.light_dir, [-0.6, 0.0, 0.8]);
        assert_eq!(s.specular, 0.0);
    }

    #[test]
    fn byte_rules() {
        assert_eq!(color_byte(1.0), 255);
        assert_eq!(color_byte(128.0 / 255.0), 128);
        assert_eq!(color_byte(1.0000001), 255);
        assert_eq!(color_byte(-0.1), 0);
        assert_eq!(shaded_byte(0.9, 5.0), 255);
    }
}
