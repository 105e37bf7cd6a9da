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
    /// Ambient weight `Ka`.
    pub ka: f64,
    /// Diffuse weight `Kd`.
    pub kd: f64,
    /// Specular weight `Ks`.
    pub ks: f64,
    /// Specular exponent.
    pub alpha: f64,
    /// How light from behind the surface counts.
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
    /// `Ka + Kd * diffuse + specular`.
    #[default]
    Total,
    /// `Ka` alone.
    Ambient,
    /// `Kd * diffuse` alone.
    Diffuse,
    /// The specular term alone.
    Specular,
}

impl ShadeComponents {
    /// The value of one term.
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
    let p = phong_parts(params, n, l, v);
    let specular = if p.r_dot_v > 0.0 {
        params.ks * p.r_dot_v.powf(params.alpha)
    } else {
        0.0
    };
    ShadeComponents {
        ambient: p.ambient,
        diffuse: p.diffuse,
        specular,
        total: p.ambient + p.diffuse + specular,
        l_dot_n: p.l_dot_n,
        reflection: p.reflection,
        r_dot_v: p.r_dot_v,
    }
}

/// Everything [`shade`] computes before the power: the one place these formulas are written.
struct PhongParts {
    ambient: f64,
    diffuse: f64,
    l_dot_n: f64,
    reflection: Vec3,
    r_dot_v: f64,
}

#[inline(always)]
fn phong_parts(params: &LightingParameters, n: Vec3, l: Vec3, v: Vec3) -> PhongParts {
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
    PhongParts {
        ambient: params.ka,
        diffuse: params.kd * diffuse,
        l_dot_n,
        reflection: r,
        r_dot_v: dot(r, v),
    }
}

/// The bytes of a Phong-shaded pixel of colour `c` showing `term`: exactly
/// `shaded_byte(c_k, shade(..).term(term))` per channel, but usually without calling `pow`.
///
/// Why it is exact: the byte is a monotone function of the specular value `s` (`(a + d) + s`,
/// `c * total`, `min(1, .)`, `255 * .`, `ceil(. - 1e-5)` never decrease when `s` grows, for
/// `c >= 0`). So when `s` is known to lie in `[s_lo, s_hi]` and both ends give the same bytes,
/// so does `s`. The bounds come from [`pow_bounds`], which brackets libm's `pow` with a margin
/// of 1e-12 relative (libm is within 1 ULP, the bracket's own arithmetic within a few); only
/// when a byte boundary falls inside the bracket (about one pixel in 10^9) is `pow` called.
#[inline(always)]
pub fn phong_pixel(
    params: &LightingParameters,
    n: Vec3,
    l: Vec3,
    v: Vec3,
    term: ShadeTerm,
    c: [f64; 3],
) -> [u8; 3] {
    let p = phong_parts(params, n, l, v);
    let bytes = |shade: f64| {
        [
            shaded_byte(c[0], shade),
            shaded_byte(c[1], shade),
            shaded_byte(c[2], shade),
        ]
    };
    let base = p.ambient + p.diffuse;
    let with_specular = |s: f64| match term {
        ShadeTerm::Total => bytes(base + s),
        ShadeTerm::Specular => bytes(s),
        ShadeTerm::Ambient => bytes(p.ambient),
        ShadeTerm::Diffuse => bytes(p.diffuse),
    };
    if p.r_dot_v <= 0.0
        || matches!(term, ShadeTerm::Ambient | ShadeTerm::Diffuse)
        || c.iter().any(|&k| k.is_nan() || k < 0.0)
    {
        // No power needed (or a negative/NaN colour, where monotonicity does not hold).
        let s = if p.r_dot_v > 0.0 && matches!(term, ShadeTerm::Total | ShadeTerm::Specular) {
            params.ks * p.r_dot_v.powf(params.alpha)
        } else {
            0.0
        };
        return with_specular(s);
    }
    if let Some((lo, hi)) = pow_bounds(p.r_dot_v, params.alpha) {
        let at_lo = with_specular(params.ks * lo);
        if params.ks >= 0.0 && at_lo == with_specular(params.ks * hi) {
            return at_lo;
        }
    }
    with_specular(params.ks * p.r_dot_v.powf(params.alpha))
}

/// `(lo, hi)` with `lo <= x.powf(alpha) <= hi` for `x > 0` and a half-integer `alpha` in
/// [1.5, 400] (the course's 2.5, 7.5 and 50.5 are), computed without `pow`: `x^k` by squaring
/// and, for a half, one `sqrt`. `None` when out of that domain or when the result could leave
/// the normal range (where relative error bounds stop holding).
#[inline(always)]
pub fn pow_bounds(x: f64, alpha: f64) -> Option<(f64, f64)> {
    let twice = alpha * 2.0;
    if !(1.5..=400.0).contains(&alpha)
        || twice != twice.trunc()
        || x.is_nan()
        || x <= 0.0
        || x.is_infinite()
    {
        return None;
    }
    let k = alpha as u32; // floor: alpha >= 1.5
    let half = (twice as u32) & 1 == 1;
    // The binary exponent of x bounds every intermediate: x^j for j <= k + 1.
    let e = ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let worst = (e.abs() + 1) * (k as i32 + 1);
    if worst > 900 {
        // Could under- or overflow. For x < 1 the power is below x itself (alpha >= 1.5).
        return (x < 1.0).then_some((0.0, x));
    }
    let mut result = 1.0;
    let mut base = x;
    let mut j = k;
    while j > 0 {
        if j & 1 == 1 {
            result *= base;
        }
        base *= base;
        j >>= 1;
    }
    if half {
        result *= x.sqrt();
    }
    // At most ~2 log2(k) + 2 roundings of 2^-53 each, plus libm's 1 ULP: far inside 1e-12.
    Some((result * (1.0 - 1e-12), result * (1.0 + 1e-12)))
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
    fn pow_bounds_bracket_libm() {
        let mut x = 1e-300f64;
        let mut seed = 0x9e3779b97f4a7c15u64;
        for _ in 0..200_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            x = match seed % 3 {
                0 => (seed >> 11) as f64 / (1u64 << 53) as f64,
                1 => x * 1.37 % 3.0 + 1e-300,
                _ => f64::from_bits(seed >> 2),
            };
            for alpha in [1.5, 2.5, 7.5, 50.5, 2.0, 3.0, 399.5] {
                if let Some((lo, hi)) = pow_bounds(x, alpha) {
                    let p = x.powf(alpha);
                    assert!(
                        lo <= p && p <= hi,
                        "pow({x:e}, {alpha}) = {p:e} not in [{lo:e}, {hi:e}]"
                    );
                }
            }
        }
        assert_eq!(pow_bounds(0.5, 7.3), None);
        assert_eq!(pow_bounds(-0.5, 7.5), None);
    }

    #[test]
    fn phong_pixel_equals_the_plain_rule() {
        // Random normals, colours and parameters, biased towards byte boundaries: phong_pixel
        // must equal the bytes of `shade` exactly.
        let mut seed = 0x2545f4914f6cdd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let terms = [
            ShadeTerm::Total,
            ShadeTerm::Ambient,
            ShadeTerm::Diffuse,
            ShadeTerm::Specular,
        ];
        for i in 0..400_000 {
            let p = LightingParameters {
                alpha: [7.5, 2.5, 50.5, 7.3][i % 4],
                ks: [5.3, 2.3, 2.8, 0.5][(i / 4) % 4],
                normalize_reflection: i % 3 == 0,
                diffuse: if i % 2 == 0 {
                    Sidedness::TwoSided
                } else {
                    Sidedness::OneSided
                },
                ..LightingParameters::default()
            };
            let n = normalize([rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]);
            let n = scale_vec(n, 0.9 + 0.1 * rnd());
            let v = normalize([rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]);
            // Colours on k/255 grids hit boundaries of the ceil more often.
            let c = [
                (rnd() * 255.0).floor() / 255.0,
                rnd(),
                (rnd() * 64.0).floor() / 64.0,
            ];
            let term = terms[i % 4];
            let s = shade(&p, n, p.light_dir, v).term(term);
            let want = [
                shaded_byte(c[0], s),
                shaded_byte(c[1], s),
                shaded_byte(c[2], s),
            ];
            assert_eq!(
                phong_pixel(&p, n, p.light_dir, v, term, c),
                want,
                "case {i}"
            );
        }
    }

    fn scale_vec(a: Vec3, s: f64) -> Vec3 {
        [a[0] * s, a[1] * s, a[2] * s]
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
