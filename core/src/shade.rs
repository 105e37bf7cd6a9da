//! Phong lighting: a normal, the lights and a view direction in, the ambient, diffuse, specular
//! and total shade out (one pure function, used by every image and every component image).
//!
//! # Several lights
//! The one formula is the course's Phong (ambient + diffuse, two- or one-sided, + one-sided
//! specular), summed over the lights `i = 1..n` in their order (key, fill, back):
//! `Ka + Σ_i I_i (Kd·diffuse_i + Ks·specular_i)`, evaluated in f64 exactly as
//! `((((Ka + I_1·(Kd·diffuse_1)) + I_1·(Ks·specular_1)) + I_2·(Kd·diffuse_2)) + ...)`, where
//! `diffuse_i` and `specular_i = max(0, R_i.V)^alpha` (0 when `R_i.V <= 0`) are the course's
//! terms for light `i` alone. The diffuse component is `I_1·(Kd·diffuse_1) + I_2·(..) + ...`
//! and the specular one `I_1·(Ks·specular_1) + ...`, left to right. One light of intensity 1
//! (the headlight, `--light`, the course) gives exactly the course's `(Ka + Kd·diffuse) +
//! Ks·specular`, since `1·x = x` in IEEE arithmetic.
//!
//! # The three-point light kit
//! [`LightingPreset::ThreePoint`] is VTK's `vtkLightKit` (Rendering/Core/vtkLightKit.cxx, its
//! constructor and `Update`): camera lights placed by `vtkLight::SetDirectionAngle(elevation,
//! azimuth)`, i.e. towards `(cos e sin a, sin e, cos e cos a)` in camera space (x right, y up,
//! z towards the viewer): the key light at (50°, 10°) with intensity 0.75, the fill light at
//! (-75°, -10°) with 0.75 / KeyToFillRatio 3 = 0.25, the back light at (0°, 110°) with
//! 0.75 / KeyToBackRatio 3.5. All lights are white: the kit's warmth (colour temperature) is
//! ignored. VTK's kit also adds a headlight (0.75 / KeyToHeadRatio 3) and a second back light
//! mirrored at azimuth -110°; this kit has the three lights above only.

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

/// One light: the direction `L` towards it (unit length) and its intensity `I` (>= 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Direction towards the light.
    pub direction: Vec3,
    /// Intensity: the light's diffuse and specular terms are multiplied by it.
    pub intensity: f64,
}

/// The most lights a scene has (the three-point kit's three).
pub const MAX_LIGHTS: usize = 3;

/// The lights of a scene, 1 to [`MAX_LIGHTS`], in the order their terms are summed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lights {
    list: [Light; MAX_LIGHTS],
    len: usize,
}

impl Lights {
    /// One light of intensity 1 in direction `l` (the course's single light).
    pub fn one(l: Vec3) -> Lights {
        let light = Light {
            direction: l,
            intensity: 1.0,
        };
        Lights {
            list: [light; MAX_LIGHTS],
            len: 1,
        }
    }

    /// The lights given, in order; `None` for none or more than [`MAX_LIGHTS`].
    pub fn new(lights: &[Light]) -> Option<Lights> {
        let first = *lights.first()?;
        if lights.len() > MAX_LIGHTS {
            return None;
        }
        let mut list = [first; MAX_LIGHTS];
        list[..lights.len()].copy_from_slice(lights);
        Some(Lights {
            list,
            len: lights.len(),
        })
    }

    /// The lights in order.
    pub fn as_slice(&self) -> &[Light] {
        &self.list[..self.len]
    }

    /// The direction of the only light when there is one of intensity 1 (the course's case,
    /// which the 4-lane Phong shades).
    pub fn single(&self) -> Option<Vec3> {
        (self.len == 1 && self.list[0].intensity == 1.0).then_some(self.list[0].direction)
    }
}

/// Lighting presets: which lights a general render has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LightingPreset {
    /// One light of intensity 1 at the camera (or the direction `--light` gives).
    #[default]
    Headlight,
    /// VTK's light kit: key, fill and back light fixed to the camera (see the module docs).
    ThreePoint,
}

crate::named::named_enum!(LightingPreset, "lighting preset", {
    Headlight => "headlight",
    ThreePoint => "three-point",
});

/// The three-point kit's `(elevation, azimuth)` in degrees and intensity, key, fill, back.
pub const THREE_POINT_KIT: [(f64, f64, f64); 3] = [
    (50.0, 10.0, 0.75),
    (-75.0, -10.0, 0.75 / 3.0),
    (0.0, 110.0, 0.75 / 3.5),
];

/// `vtkLight::SetDirectionAngle`'s direction towards the light, in camera space (x right,
/// y up, z towards the viewer): `(cos e sin a, sin e, cos e cos a)`.
pub fn camera_light_direction(elevation_deg: f64, azimuth_deg: f64) -> Vec3 {
    let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
    [e.cos() * a.sin(), e.sin(), e.cos() * a.cos()]
}

/// The three-point kit for a camera whose frame is `u` (right), `v` (up), `w` (towards the
/// viewer): each camera-space direction `(x, y, z)` becomes `normalize(x·u + y·v + z·w)`
/// (summed in that order per component).
pub fn three_point_lights(u: Vec3, v: Vec3, w: Vec3) -> Lights {
    let light = |(elevation, azimuth, intensity): (f64, f64, f64)| {
        let c = camera_light_direction(elevation, azimuth);
        let d = [0, 1, 2].map(|k| c[0] * u[k] + c[1] * v[k] + c[2] * w[k]);
        Light {
            direction: normalize(d),
            intensity,
        }
    };
    Lights::new(&THREE_POINT_KIT.map(light)).expect("three lights")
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

/// Phong at one point for several lights, summed as the module docs say: `n` the normal, `v` the
/// view direction. The reported `l_dot_n`, `reflection` and `r_dot_v` are the first light's.
/// For one light of intensity 1 the same as [`shade`].
pub fn shade_lights(
    params: &LightingParameters,
    n: Vec3,
    lights: &Lights,
    v: Vec3,
) -> ShadeComponents {
    let mut out = ShadeComponents::default();
    for (i, light) in lights.as_slice().iter().enumerate() {
        let p = phong_parts(params, n, light.direction, v);
        let specular = if p.r_dot_v > 0.0 {
            params.ks * p.r_dot_v.powf(params.alpha)
        } else {
            0.0
        };
        let (d, s) = (light.intensity * p.diffuse, light.intensity * specular);
        if i == 0 {
            out = ShadeComponents {
                ambient: p.ambient,
                diffuse: d,
                specular: s,
                total: p.ambient + d + s,
                l_dot_n: p.l_dot_n,
                reflection: p.reflection,
                r_dot_v: p.r_dot_v,
            };
        } else {
            out.diffuse += d;
            out.specular += s;
            out.total = out.total + d + s;
        }
    }
    out
}

/// [`phong_pixel`] for several lights: exactly `shaded_byte(c_k, shade_lights(..).term(term))`
/// per channel, mostly without `pow`.
///
/// Why it is exact: with `Ks >= 0`, every `I_i >= 0` and `c >= 0`, the bytes are a monotone
/// function of each light's power `p_i = (R_i.V)^alpha` (every step of the sum in the module
/// docs, the products and the byte rule never decrease when one `p_i` grows). So when each
/// `p_i` lies in [`pow_bounds`]'s bracket and the bytes at all the lower ends equal those at all
/// the upper ends, they are the bytes. Otherwise (or outside the bracket's domain) the
/// definition is evaluated with `pow`.
#[inline]
pub fn phong_pixel_lights(
    params: &LightingParameters,
    n: Vec3,
    lights: &Lights,
    v: Vec3,
    term: ShadeTerm,
    c: [f64; 3],
) -> [u8; 3] {
    if let Some(l) = lights.single() {
        return phong_pixel(params, n, l, v, term, c);
    }
    let bytes = |shade: f64| {
        [
            shaded_byte(c[0], shade),
            shaded_byte(c[1], shade),
            shaded_byte(c[2], shade),
        ]
    };
    let exact = || bytes(shade_lights(params, n, lights, v).term(term));
    let monotone = params.ks >= 0.0
        && params.ks.is_finite()
        && c.iter().all(|&k| k >= 0.0)
        && lights.as_slice().iter().all(|l| l.intensity >= 0.0);
    if !monotone || matches!(term, ShadeTerm::Ambient | ShadeTerm::Diffuse) {
        return exact();
    }
    // The sums of the module docs at the lower and the upper ends of every bracket.
    let (mut total, mut specular) = ([params.ka; 2], [0.0; 2]);
    for (i, light) in lights.as_slice().iter().enumerate() {
        let p = phong_parts(params, n, light.direction, v);
        let (lo, hi) = if p.r_dot_v > 0.0 {
            match pow_bounds(p.r_dot_v, params.alpha) {
                Some(b) => b,
                None => return exact(),
            }
        } else {
            (0.0, 0.0)
        };
        let d = light.intensity * p.diffuse;
        for (k, pw) in [lo, hi].into_iter().enumerate() {
            let s = light.intensity * (params.ks * pw);
            total[k] = total[k] + d + s;
            specular[k] = if i == 0 { s } else { specular[k] + s };
        }
    }
    let at = |k: usize| match term {
        ShadeTerm::Specular => bytes(specular[k]),
        _ => bytes(total[k]),
    };
    let at_lo = at(0);
    if at_lo == at(1) {
        at_lo
    } else {
        exact()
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

/// [`phong_pixel`] for 4 pixels at once (AVX2 `f64` lanes): the constants of one shader, made
/// once per render, and [`PhongLanes::pixels_avx2`].
///
/// Each lane does the scalar code's IEEE operations in its order (separate multiplies and adds,
/// a true divide, `sqrt`, `roundpd` for `ceil`); `min`/`max` put the constant second, so that a
/// NaN lane gets what Rust's `f64::min`/`max` give (the constant). A lane whose power bracket
/// is not conclusive (or out of the bracket's domain, or with a negative/NaN colour, or a NaN
/// `R.V`) is recomputed by [`phong_pixel`] itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhongLanes {
    params: LightingParameters,
    light: Vec3,
    /// Several lights (`None`: the one light `light`, intensity 1), shaded by
    /// [`PhongLanes::pixels_avx2`] as [`phong_pixel_lights`] does.
    lights: Option<Lights>,
    view: Vec3,
    term: ShadeTerm,
    renormalize: bool,
    /// `Some` when [`pow_bounds`] applies to `alpha` and `Ks >= 0` (else every lane with a
    /// positive `R.V` goes to the scalar code).
    pow: Option<PowPlan>,
}

/// [`pow_bounds`] for one `alpha`: `x^k` by squaring, times `sqrt(x)` when `half`, valid for
/// `x` in `[x_min, x_max)` (the binary exponents `e` with `(|e| + 1)(k + 1) <= 900`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct PowPlan {
    k: u32,
    half: bool,
    x_min: f64,
    x_max: f64,
}

impl PhongLanes {
    /// The lanes' constants for `phong_pixel(params, n', light, view, term, c)`, where `n'` is
    /// the pixel's normal, normalised first when `renormalize` (as [`crate::math::normalize`]).
    pub fn new(
        params: LightingParameters,
        light: Vec3,
        view: Vec3,
        term: ShadeTerm,
        renormalize: bool,
    ) -> PhongLanes {
        let alpha = params.alpha;
        let twice = alpha * 2.0;
        let pow = ((1.5..=400.0).contains(&alpha) && twice == twice.trunc() && params.ks >= 0.0)
            .then(|| {
                let k = alpha as u32;
                // (|e| + 1)(k + 1) <= 900  <=>  |e| <= floor(900 / (k + 1)) - 1 = e_max, and
                // |e| <= e_max  <=>  2^-e_max <= x < 2^(e_max + 1) (subnormals excluded).
                let e_max = (900 / (k + 1)) as i32 - 1;
                PowPlan {
                    k,
                    half: (twice as u32) & 1 == 1,
                    x_min: 2f64.powi(-e_max),
                    x_max: 2f64.powi(e_max + 1),
                }
            });
        PhongLanes {
            params,
            light,
            lights: None,
            view,
            term,
            renormalize,
            pow,
        }
    }

    /// The lanes' constants for `phong_pixel_lights(params, n', lights, view, term, c)` (for
    /// one light of intensity 1 the same as [`PhongLanes::new`]).
    pub fn with_lights(
        params: LightingParameters,
        lights: Lights,
        view: Vec3,
        term: ShadeTerm,
        renormalize: bool,
    ) -> PhongLanes {
        if let Some(light) = lights.single() {
            return PhongLanes::new(params, light, view, term, renormalize);
        }
        let mut lanes = PhongLanes::new(
            params,
            lights.as_slice()[0].direction,
            view,
            term,
            renormalize,
        );
        lanes.lights = Some(lights);
        // The bracket's monotonicity needs finite Ks and intensities >= 0 (else: scalar code).
        let monotone = params.ks.is_finite()
            && lights
                .as_slice()
                .iter()
                .all(|l| l.intensity >= 0.0 && l.intensity.is_finite());
        if !monotone {
            lanes.pow = None;
        }
        lanes
    }

    /// One pixel through the scalar definition.
    #[inline]
    pub fn pixel(&self, n: Vec3, c: [f64; 3]) -> [u8; 3] {
        let n = if self.renormalize { normalize(n) } else { n };
        match &self.lights {
            Some(lights) => phong_pixel_lights(&self.params, n, lights, self.view, self.term, c),
            None => phong_pixel(&self.params, n, self.light, self.view, self.term, c),
        }
    }

    /// [`PhongLanes::pixels_avx2`] for several lights: each lane brackets every light's power
    /// as [`phong_pixel_lights`] does and sums the module docs' order at both ends; a lane
    /// whose ends differ in a byte, or with any power outside the bracket's domain, a
    /// negative or NaN colour, or a component term, goes to [`PhongLanes::pixel`].
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn pixels_avx2_lights(&self, lights: &Lights, v: &[[f64; 4]; 6]) -> [[u8; 3]; 4] {
        use lanes4::{dot3, normalize4, pack4, power, shaded_bytes4};
        use std::arch::x86_64::*;
        let p = &self.params;
        let set1 = |x: f64| _mm256_set1_pd(x);
        // SAFETY (loads and stores below): every pointer is to a 4-element array.
        let ld = |a: &[f64; 4]| unsafe { _mm256_loadu_pd(a.as_ptr()) };
        let zero = _mm256_setzero_pd();
        let mut px = [[0u8; 3]; 4];
        let scalar = |px: &mut [[u8; 3]; 4], done: i32| {
            for (lane, px) in px.iter_mut().enumerate() {
                if done & (1 << lane) == 0 {
                    *px = self.pixel(
                        [v[3][lane], v[4][lane], v[5][lane]],
                        [v[0][lane], v[1][lane], v[2][lane]],
                    );
                }
            }
        };
        let plan = match self.pow {
            Some(plan) if matches!(self.term, ShadeTerm::Total | ShadeTerm::Specular) => plan,
            _ => {
                scalar(&mut px, 0);
                return px;
            }
        };
        let c = [ld(&v[0]), ld(&v[1]), ld(&v[2])];
        let mut n = [ld(&v[3]), ld(&v[4]), ld(&v[5])];
        if self.renormalize {
            n = normalize4(n);
        }
        let view = self.view.map(set1);
        let ks = set1(p.ks);
        // Lanes still exact: colours >= 0 (not NaN), every power inside the bracket's domain.
        let mut ok = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(c[0], zero),
                _mm256_cmp_pd::<_CMP_GE_OQ>(c[1], zero),
            ),
            _mm256_cmp_pd::<_CMP_GE_OQ>(c[2], zero),
        );
        let (mut total, mut specular) = ([set1(p.ka); 2], [zero; 2]);
        for (i, light) in lights.as_slice().iter().enumerate() {
            let l = light.direction.map(set1);
            let l_dot_n = dot3(l, n);
            let diffuse = match p.diffuse {
                Sidedness::TwoSided => _mm256_andnot_pd(set1(-0.0), l_dot_n),
                Sidedness::OneSided => _mm256_max_pd(l_dot_n, zero),
            };
            let two_ldn = _mm256_mul_pd(set1(2.0), l_dot_n);
            let mut r = [0, 1, 2].map(|k| _mm256_sub_pd(_mm256_mul_pd(two_ldn, n[k]), l[k]));
            if p.normalize_reflection {
                r = normalize4(r);
            }
            let x = dot3(r, view);
            let intensity = set1(light.intensity);
            let d = _mm256_mul_pd(intensity, _mm256_mul_pd(set1(p.kd), diffuse));
            // R.V <= 0: s = 0 exactly; R.V > 0: the bracket; NaN: neither, the scalar code.
            let no_power = _mm256_cmp_pd::<_CMP_LE_OQ>(x, zero);
            let x_ok = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(x, set1(plan.x_min)),
                _mm256_cmp_pd::<_CMP_LT_OQ>(x, set1(plan.x_max)),
            );
            ok = _mm256_and_pd(ok, _mm256_or_pd(no_power, x_ok));
            let result = power(x, &plan);
            let ends = [
                _mm256_mul_pd(result, set1(1.0 - 1e-12)),
                _mm256_mul_pd(result, set1(1.0 + 1e-12)),
            ];
            for k in 0..2 {
                let s = _mm256_mul_pd(intensity, _mm256_mul_pd(ks, ends[k]));
                let s = _mm256_blendv_pd(s, zero, no_power);
                total[k] = _mm256_add_pd(_mm256_add_pd(total[k], d), s);
                specular[k] = if i == 0 {
                    s
                } else {
                    _mm256_add_pd(specular[k], s)
                };
            }
        }
        let shown = if self.term == ShadeTerm::Specular {
            specular
        } else {
            total
        };
        let (at_lo, at_hi) = (shaded_bytes4(c, shown[0]), shaded_bytes4(c, shown[1]));
        let same = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(at_lo[0], at_hi[0]),
                _mm256_cmp_pd::<_CMP_EQ_OQ>(at_lo[1], at_hi[1]),
            ),
            _mm256_cmp_pd::<_CMP_EQ_OQ>(at_lo[2], at_hi[2]),
        );
        let done = _mm256_movemask_pd(_mm256_and_pd(same, ok));
        let bytes = pack4(at_lo);
        for (lane, px) in px.iter_mut().enumerate() {
            if done & (1 << lane) != 0 {
                *px = bytes[lane];
            }
        }
        scalar(&mut px, done);
        px
    }

    /// Four pixels: `v[k][lane]` holds, per lane, the colour (`k` = 0, 1, 2) and the normal
    /// (`k` = 3, 4, 5). The same bytes as [`PhongLanes::pixel`] lane by lane.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    pub unsafe fn pixels_avx2(&self, v: &[[f64; 4]; 6]) -> [[u8; 3]; 4] {
        use lanes4::{dot3, normalize4, pack4, power, shaded_bytes4};
        use std::arch::x86_64::*;
        if let Some(lights) = &self.lights {
            // SAFETY: the caller's AVX2.
            return unsafe { self.pixels_avx2_lights(lights, v) };
        }
        let p = &self.params;
        let set1 = |x: f64| _mm256_set1_pd(x);
        // SAFETY (loads and stores below): every pointer is to a 4-element array.
        let ld = |a: &[f64; 4]| unsafe { _mm256_loadu_pd(a.as_ptr()) };
        let zero = _mm256_setzero_pd();
        let c = [ld(&v[0]), ld(&v[1]), ld(&v[2])];
        let mut n = [ld(&v[3]), ld(&v[4]), ld(&v[5])];
        if self.renormalize {
            n = normalize4(n);
        }
        let l = self.light.map(set1);
        // phong_parts.
        let l_dot_n = dot3(l, n);
        let diffuse = match p.diffuse {
            Sidedness::TwoSided => _mm256_andnot_pd(set1(-0.0), l_dot_n),
            // `max(0)`: NaN gives the second operand, 0, as `f64::max` does.
            Sidedness::OneSided => _mm256_max_pd(l_dot_n, zero),
        };
        let two_ldn = _mm256_mul_pd(set1(2.0), l_dot_n);
        let mut r = [0, 1, 2].map(|k| _mm256_sub_pd(_mm256_mul_pd(two_ldn, n[k]), l[k]));
        if p.normalize_reflection {
            r = normalize4(r);
        }
        let r_dot_v = dot3(r, self.view.map(set1));
        let ambient = set1(p.ka);
        let diffuse = _mm256_mul_pd(set1(p.kd), diffuse);
        let base = _mm256_add_pd(ambient, diffuse);
        let with_specular = |s: __m256d| match self.term {
            ShadeTerm::Total => shaded_bytes4(c, _mm256_add_pd(base, s)),
            ShadeTerm::Specular => shaded_bytes4(c, s),
            ShadeTerm::Ambient => shaded_bytes4(c, ambient),
            ShadeTerm::Diffuse => shaded_bytes4(c, diffuse),
        };
        // Lanes done here (all ones) or left to the scalar code.
        let (out, done) = if matches!(self.term, ShadeTerm::Ambient | ShadeTerm::Diffuse) {
            (with_specular(zero), _mm256_cmp_pd::<_CMP_EQ_OQ>(zero, zero))
        } else {
            // R.V <= 0: no power, s = 0. R.V > 0: the bracket [Ks lo, Ks hi].
            let no_power = _mm256_cmp_pd::<_CMP_LE_OQ>(r_dot_v, zero);
            match self.pow {
                None => (with_specular(zero), no_power),
                Some(plan) => {
                    let x = r_dot_v;
                    let result = power(x, &plan);
                    let ks = set1(p.ks);
                    let lo = _mm256_mul_pd(result, set1(1.0 - 1e-12));
                    let hi = _mm256_mul_pd(result, set1(1.0 + 1e-12));
                    let s_lo = _mm256_blendv_pd(_mm256_mul_pd(ks, lo), zero, no_power);
                    let s_hi = _mm256_blendv_pd(_mm256_mul_pd(ks, hi), zero, no_power);
                    let at_lo = with_specular(s_lo);
                    let at_hi = with_specular(s_hi);
                    let same = _mm256_and_pd(
                        _mm256_and_pd(
                            _mm256_cmp_pd::<_CMP_EQ_OQ>(at_lo[0], at_hi[0]),
                            _mm256_cmp_pd::<_CMP_EQ_OQ>(at_lo[1], at_hi[1]),
                        ),
                        _mm256_cmp_pd::<_CMP_EQ_OQ>(at_lo[2], at_hi[2]),
                    );
                    let c_ok = _mm256_and_pd(
                        _mm256_and_pd(
                            _mm256_cmp_pd::<_CMP_GE_OQ>(c[0], zero),
                            _mm256_cmp_pd::<_CMP_GE_OQ>(c[1], zero),
                        ),
                        _mm256_cmp_pd::<_CMP_GE_OQ>(c[2], zero),
                    );
                    let x_ok = _mm256_and_pd(
                        _mm256_cmp_pd::<_CMP_GE_OQ>(x, set1(plan.x_min)),
                        _mm256_cmp_pd::<_CMP_LT_OQ>(x, set1(plan.x_max)),
                    );
                    let bracketed = _mm256_and_pd(same, _mm256_and_pd(c_ok, x_ok));
                    (at_lo, _mm256_or_pd(no_power, bracketed))
                }
            }
        };
        let bytes = pack4(out);
        let done = _mm256_movemask_pd(done);
        let mut px = [[0u8; 3]; 4];
        for (lane, px) in px.iter_mut().enumerate() {
            *px = if done & (1 << lane) != 0 {
                bytes[lane]
            } else {
                self.pixel(
                    [v[3][lane], v[4][lane], v[5][lane]],
                    [v[0][lane], v[1][lane], v[2][lane]],
                )
            };
        }
        px
    }
}

/// The pieces both AVX2 paths of [`PhongLanes`] share: 4 lanes in, 4 lanes out, each lane the
/// scalar code's IEEE operations in its order.
#[cfg(target_arch = "x86_64")]
mod lanes4 {
    use std::arch::x86_64::*;

    /// `math::dot` per lane: `(a0 b0 + a1 b1) + a2 b2`.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn dot3(a: [__m256d; 3], b: [__m256d; 3]) -> __m256d {
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(a[0], b[0]), _mm256_mul_pd(a[1], b[1])),
            _mm256_mul_pd(a[2], b[2]),
        )
    }

    /// `math::normalize` per lane: a / |a|, zero when |a| is 0 or not finite.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn normalize4(a: [__m256d; 3]) -> [__m256d; 3] {
        let len = _mm256_sqrt_pd(dot3(a, a));
        let ok = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_NEQ_OQ>(len, _mm256_setzero_pd()),
            _mm256_cmp_pd::<_CMP_LT_OQ>(len, _mm256_set1_pd(f64::INFINITY)),
        );
        a.map(|x| _mm256_and_pd(ok, _mm256_div_pd(x, len)))
    }

    /// [`super::shaded_byte`] per channel of the colour `c`, as floats (integers in 0..=255):
    /// min(1, c s) (NaN gives 1: `_mm256_min_pd` returns its second operand, as `f64::min`
    /// returns the non-NaN one), then [`color_bytes4`].
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn shaded_bytes4(c: [__m256d; 3], shade: __m256d) -> [__m256d; 3] {
        color_bytes4(c.map(|ck| _mm256_min_pd(_mm256_mul_pd(ck, shade), _mm256_set1_pd(1.0))))
    }

    /// [`super::color_byte`] per channel, as floats (integers in 0..=255): `ceil(255 c -
    /// 0.00001)` (`roundpd` towards +inf: IEEE `ceil`), clamped to [0, 255] with NaN giving 0
    /// (`_mm256_max_pd(x, 0)` returns its second operand for NaN, as `as u8` gives 0).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn color_bytes4(c: [__m256d; 3]) -> [__m256d; 3] {
        let set1 = |x: f64| _mm256_set1_pd(x);
        c.map(|ck| {
            let x = _mm256_sub_pd(_mm256_mul_pd(set1(255.0), ck), set1(0.00001));
            let x = _mm256_round_pd::<{ _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC }>(x);
            _mm256_min_pd(_mm256_max_pd(x, _mm256_setzero_pd()), set1(255.0))
        })
    }

    /// The byte values of [`color_bytes4`] (integers in 0..=255, so each conversion is exact)
    /// as 4 pixels of RGB bytes.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn pack4(c: [__m256d; 3]) -> [[u8; 3]; 4] {
        let [r, g, b] = c.map(|x| _mm256_cvttpd_epi32(x));
        // u16 [r0..r3 g0..g3], [b0..b3 b0..b3], then u8 [r0..r3 g0..g3 b0..b3 b0..b3] (no
        // value saturates: all are in 0..=255), then interleaved r0 g0 b0 r1 ...
        let rg = _mm_packus_epi32(r, g);
        let bb = _mm_packus_epi32(b, b);
        let planar = _mm_packus_epi16(rg, bb);
        let order = _mm_setr_epi8(0, 4, 8, 1, 5, 9, 2, 6, 10, 3, 7, 11, -1, -1, -1, -1);
        let mut bytes = [0u8; 16];
        // SAFETY: 16 bytes into a [u8; 16].
        unsafe { _mm_storeu_si128(bytes.as_mut_ptr().cast(), _mm_shuffle_epi8(planar, order)) };
        let mut px = [[0u8; 3]; 4];
        for (lane, px) in px.iter_mut().enumerate() {
            px.copy_from_slice(&bytes[3 * lane..3 * lane + 3]);
        }
        px
    }

    /// [`super::pow_bounds`]' central value per lane: `x^k` by squaring, times `sqrt(x)`
    /// when `half` (the caller brackets it by `1 ± 1e-12`).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn power(x: __m256d, plan: &super::PowPlan) -> __m256d {
        let mut result = _mm256_set1_pd(1.0);
        let mut b = x;
        let mut j = plan.k;
        while j > 0 {
            if j & 1 == 1 {
                result = _mm256_mul_pd(result, b);
            }
            b = _mm256_mul_pd(b, b);
            j >>= 1;
        }
        if plan.half {
            result = _mm256_mul_pd(result, _mm256_sqrt_pd(x));
        }
        result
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

/// `shade_lights(params, n, lights, v).term(term)`, the same bits, computing only what `term`
/// needs (the Gouraud point pass calls it once per point): for [`ShadeTerm::Total`] the sum of
/// the module docs in the same order, without the components it does not report. (Bracketing
/// `pow` as [`phong_pixel`] does was measured slower here: glibc's `pow` is ~65 instructions,
/// [`pow_bounds`] for the 2021 1F's `alpha = 50.5` more.)
#[inline]
pub fn shade_lights_term(
    params: &LightingParameters,
    n: Vec3,
    lights: &Lights,
    v: Vec3,
    term: ShadeTerm,
) -> f64 {
    if term != ShadeTerm::Total {
        return shade_lights(params, n, lights, v).term(term);
    }
    // `ShadeComponents::default().total` when there is no light.
    let mut total = 0.0;
    for (i, light) in lights.as_slice().iter().enumerate() {
        let p = phong_parts(params, n, light.direction, v);
        let specular = if p.r_dot_v > 0.0 {
            params.ks * p.r_dot_v.powf(params.alpha)
        } else {
            0.0
        };
        let (d, s) = (light.intensity * p.diffuse, light.intensity * specular);
        total = if i == 0 {
            p.ambient + d + s
        } else {
            total + d + s
        };
    }
    total
}

/// Four pixels of the interpolated shader: `v[k][lane]` holds, per lane, the colour (`k` = 0,
/// 1, 2) and the shade (`k` = 3). The same bytes as [`shaded_byte`] lane by lane: `c * shade`,
/// `min(1)` (NaN gives 1, as `f64::min` does), then [`color_byte`]'s rule.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn shaded_pixels_avx2(v: &[[f64; 4]; 4]) -> [[u8; 3]; 4] {
    use std::arch::x86_64::*;
    // SAFETY (loads): every pointer is to a 4-element array.
    let ld = |a: &[f64; 4]| unsafe { _mm256_loadu_pd(a.as_ptr()) };
    let c = [0, 1, 2].map(|k| ld(&v[k]));
    lanes4::pack4(lanes4::shaded_bytes4(c, ld(&v[3])))
}

/// Four pixels of the unlit shader: `v[k][lane]` holds, per lane, the colour (`k` = 0, 1, 2).
/// The same bytes as [`color_byte`] lane by lane.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn color_pixels_avx2(v: &[[f64; 4]; 3]) -> [[u8; 3]; 4] {
    use std::arch::x86_64::*;
    // SAFETY (loads): every pointer is to a 4-element array.
    let c = [0, 1, 2].map(|k| unsafe { _mm256_loadu_pd(v[k].as_ptr()) });
    lanes4::pack4(lanes4::color_bytes4(c))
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
