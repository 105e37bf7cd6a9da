//! A second, deliberately naive renderer written from /work/shared/SPEC.md alone: a mesh's
//! positions, scalars, colours and normals and an edition's rules in, the bytes and depths the
//! course's rules give out. It shares no code with `core/src/` (it does not even import
//! `meshshot_core`): its own `ceil441`/`floor441`, colour map, camera matrices, Phong and a
//! one-pixel-at-a-time rasterizer of SPEC §2's row and column rules. The tests compare the
//! library's output with it.
//!
//! Every formula is written in the order SPEC writes it (`a + t * (b - a)`, dot products left to
//! right, `Total = (Camera · View) · Device`), so where the library follows SPEC the two agree
//! bit for bit. Where SPEC leaves a choice open the choice made here is marked `SPEC is silent`.
#![allow(dead_code)]

pub mod camera;
pub mod rng;
pub mod scenes;

/// SPEC §1: `ceil441(f) = ceil(f - 1e-5)`.
pub fn ceil441(f: f64) -> f64 {
    (f - 1e-5).ceil()
}

/// SPEC §1: `floor441(f) = floor(f + 1e-5)`.
pub fn floor441(f: f64) -> f64 {
    (f + 1e-5).floor()
}

/// SPEC §1: a channel in [0, 1] stored as `ceil441(255 * c)`. SPEC is silent on a channel that
/// interpolation pushed outside [0, 1] (a column up to 1e-5 beyond a span's end extrapolates,
/// and a very thin span can extrapolate a lot): such a byte is clamped to 0..=255.
pub fn byte_of(c: f64) -> u8 {
    let b = ceil441(255.0 * c);
    if b <= 0.0 {
        0
    } else if b >= 255.0 {
        255
    } else {
        b as u8
    }
}

/// SPEC §5: `ceil441(255 * min(1, c * shade))`.
pub fn shaded_byte_of(c: f64, shade: f64) -> u8 {
    byte_of((c * shade).min(1.0))
}

/// SPEC §4's breakpoints and colours.
pub const MAP_BREAKPOINTS: [f64; 8] = [1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0];
pub const MAP_COLORS: [[f64; 3]; 8] = [
    [71.0, 71.0, 219.0],
    [0.0, 0.0, 91.0],
    [0.0, 255.0, 255.0],
    [0.0, 128.0, 0.0],
    [255.0, 255.0, 0.0],
    [255.0, 96.0, 0.0],
    [107.0, 0.0, 0.0],
    [224.0, 76.0, 76.0],
];

/// SPEC §4: the scalar cast to f32, then piecewise linear; `None` outside [1, 6) (fatal in the
/// course).
pub fn course_color(scalar: f64) -> Option<[f64; 3]> {
    let v = scalar as f32 as f64;
    for i in 0..7 {
        let (lo, hi) = (MAP_BREAKPOINTS[i], MAP_BREAKPOINTS[i + 1]);
        if lo <= v && v < hi {
            let p = (v - lo) / (hi - lo);
            let (from, to) = (MAP_COLORS[i], MAP_COLORS[i + 1]);
            return Some([
                (from[0] + p * (to[0] - from[0])) / 255.0,
                (from[1] + p * (to[1] - from[1])) / 255.0,
                (from[2] + p * (to[2] - from[2])) / 255.0,
            ]);
        }
    }
    None
}

pub type V3 = [f64; 3];

pub fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn unit(a: V3) -> V3 {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The material and geometry of the Phong model (SPEC §5 and §7).
#[derive(Debug, Clone, Copy)]
pub struct Phong {
    pub ka: f64,
    pub kd: f64,
    pub ks: f64,
    pub alpha: f64,
    /// `|L.N|` (2016, 2019) or `max(0, L.N)` (2021).
    pub two_sided: bool,
    /// Normalise `R` before `R.V` (2021).
    pub normalize_r: bool,
}

/// One term or the sum (the course's component images).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    Total,
    Ambient,
    Diffuse,
    Specular,
}

/// SPEC §5/§7: `diffuse = |L.N|` or `max(0, L.N)`, `R = 2(L.N)N - L` (normalised in 2021),
/// `spec = Ks * max(0, R.V)^alpha` with `R.V <= 0` giving 0, `shade = Ka + Kd*diffuse + spec`.
/// A direct `powf`, nothing clever.
pub fn phong(m: &Phong, n: V3, l: V3, v: V3, term: Term) -> f64 {
    let ldotn = l[0] * n[0] + l[1] * n[1] + l[2] * n[2];
    let diffuse = if m.two_sided {
        ldotn.abs()
    } else if ldotn > 0.0 {
        ldotn
    } else {
        0.0
    };
    let mut r = [
        2.0 * ldotn * n[0] - l[0],
        2.0 * ldotn * n[1] - l[1],
        2.0 * ldotn * n[2] - l[2],
    ];
    if m.normalize_r {
        r = unit(r);
    }
    let rdotv = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
    let spec = if rdotv > 0.0 {
        m.ks * rdotv.powf(m.alpha)
    } else {
        0.0
    };
    match term {
        Term::Total => m.ka + m.kd * diffuse + spec,
        Term::Ambient => m.ka,
        Term::Diffuse => m.kd * diffuse,
        Term::Specular => spec,
    }
}

/// SPEC §5: the 2016 edition's light and material (Ka 0.3, Kd 0.7, Ks 5.3, alpha 7.5).
pub const LIGHT_2016: V3 = [-0.6, 0.0, -0.8];
pub const PHONG_2016: Phong = Phong {
    ka: 0.3,
    kd: 0.7,
    ks: 5.3,
    alpha: 7.5,
    two_sided: true,
    normalize_r: false,
};
/// SPEC §7: the 2019 edition (Ks 2.3, alpha 2.5, the same light).
pub const PHONG_2019: Phong = Phong {
    ks: 2.3,
    alpha: 2.5,
    ..PHONG_2016
};
/// SPEC §7: the 2021 edition (Ks 2.8, alpha 50.5, one-sided, R normalised).
pub const PHONG_2021: Phong = Phong {
    ka: 0.3,
    kd: 0.7,
    ks: 2.8,
    alpha: 50.5,
    two_sided: false,
    normalize_r: true,
};

/// How world positions become pixels.
#[derive(Debug, Clone, Copy)]
pub enum Mapping {
    /// Positions are pixels (1B, 1D).
    Pixels,
    /// SPEC §5: `X = (x+10)*50`, `Y = (y+10)*50`, `Z = (z-10)*0.05`.
    Fixed1E,
    /// SPEC §6: `GetCamera(frame, frames)`, 1000x1000.
    Camera { frame: i64, frames: i64 },
}

/// Where the shade comes from.
#[derive(Debug, Clone, Copy)]
pub enum Lighting {
    None,
    /// Per pixel from the interpolated (not renormalised) normal, constant `L` and `V`.
    PerPixel {
        m: Phong,
        l: V3,
        v: V3,
    },
    /// Per vertex with `V = norm(O - P)`; `l: None` means `L = norm(O - F)` (2021).
    PerVertex {
        m: Phong,
        l: Option<V3>,
    },
}

/// One of the course's setups, built from SPEC's words (never from the library's presets).
#[derive(Debug, Clone, Copy)]
pub struct Rules {
    pub width: usize,
    pub height: usize,
    pub mapping: Mapping,
    pub lighting: Lighting,
    pub depth_test: bool,
    /// Every triangle takes its first vertex's colour (1C, 1D phases 1 and 2).
    pub flat_color: bool,
    pub term: Term,
}

impl Rules {
    /// 1D (SPEC §2-§4): pixel space, interpolated colours, z-buffer.
    pub fn project_1d() -> Rules {
        Rules {
            width: 1000,
            height: 1000,
            mapping: Mapping::Pixels,
            lighting: Lighting::None,
            depth_test: true,
            flat_color: false,
            term: Term::Total,
        }
    }

    /// The 2023 course's 1D phases: 1 = vertex-0 colour, no depth test; 2 = with the z-buffer.
    pub fn project_1d_phase(phase: u8) -> Rules {
        Rules {
            depth_test: phase >= 2,
            flat_color: phase < 3,
            ..Rules::project_1d()
        }
    }

    /// 1B: pixel space, no depth test.
    pub fn project_1b() -> Rules {
        Rules {
            depth_test: false,
            ..Rules::project_1d()
        }
    }

    /// 1E of an edition (SPEC's table, §5, §6).
    pub fn project_1e(edition: u32, frame: i64) -> Rules {
        match edition {
            2016 => Rules {
                mapping: Mapping::Fixed1E,
                // SPEC §5: V = (0, 0, -1) with L = (-0.6, 0, -0.8).
                lighting: Lighting::PerPixel {
                    m: PHONG_2016,
                    l: LIGHT_2016,
                    v: [0.0, 0.0, -1.0],
                },
                ..Rules::project_1d()
            },
            _ => Rules {
                mapping: Mapping::Camera {
                    frame,
                    frames: 1000,
                },
                ..Rules::project_1d()
            },
        }
    }

    /// 1F of an edition (SPEC §7).
    pub fn project_1f(edition: u32, frame: i64) -> Rules {
        let mapping = Mapping::Camera {
            frame,
            frames: 1000,
        };
        let lighting = match edition {
            2016 => {
                // Constant V = -norm(O - F), the look direction.
                let w = camera::Camera::at(frame, 1000).w;
                Lighting::PerPixel {
                    m: PHONG_2016,
                    l: LIGHT_2016,
                    v: [-w[0], -w[1], -w[2]],
                }
            }
            2019 => Lighting::PerVertex {
                m: PHONG_2019,
                l: Some(LIGHT_2016),
            },
            _ => Lighting::PerVertex {
                m: PHONG_2021,
                l: None,
            },
        };
        Rules {
            mapping,
            lighting,
            ..Rules::project_1d()
        }
    }

    pub fn with_term(self, term: Term) -> Rules {
        Rules { term, ..self }
    }
}

/// What the naive renderer reads: plain arrays, no library types.
#[derive(Debug, Clone, Default)]
pub struct Input {
    pub positions: Vec<V3>,
    pub triangles: Vec<[usize; 3]>,
    /// Per point: the `hardyglobal` scalar (through the course's map) ...
    pub scalars: Option<Vec<f64>>,
    /// ... or an RGB colour in [0, 1].
    pub colors: Option<Vec<V3>>,
    pub normals: Option<Vec<V3>>,
}

/// The result: bottom row first, `3 * (row * width + col)`, and the depth buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
    pub depth: Vec<f64>,
    /// Per pixel, the index of the triangle whose fragment was written last (`usize::MAX`: none).
    pub owner: Vec<usize>,
}

/// A device-space corner: x, y and the interpolated values `[z, r, g, b, nx, ny, nz, shade]`.
#[derive(Debug, Clone, Copy)]
pub struct Corner {
    pub x: f64,
    pub y: f64,
    pub v: [f64; 8],
}

/// `a + t * (b - a)` for every value (SPEC §2).
fn lerp8(a: &[f64; 8], b: &[f64; 8], t: f64) -> [f64; 8] {
    let mut out = [0.0; 8];
    for k in 0..8 {
        out[k] = a[k] + t * (b[k] - a[k]);
    }
    out
}

/// The point of edge `a`-`b` on row `r`: `t = (r - y_a) / (y_b - y_a)`.
fn on_edge(a: &Corner, b: &Corner, r: f64) -> (f64, [f64; 8]) {
    let t = (r - a.y) / (b.y - a.y);
    (a.x + t * (b.x - a.x), lerp8(&a.v, &b.v, t))
}

/// The pixels `first..=last` of `0..limit` that satisfy `ceil441(lo) <= p <= floor441(hi)`.
fn pixels_between(lo: f64, hi: f64, limit: usize) -> std::ops::RangeInclusive<usize> {
    let first = ceil441(lo);
    let last = floor441(hi);
    if first.is_nan() || last.is_nan() || first > last || last < 0.0 || first > (limit - 1) as f64 {
        #[allow(clippy::reversed_empty_ranges)]
        return 1..=0;
    }
    (first.max(0.0) as usize)..=(last.min((limit - 1) as f64) as usize)
}

/// SPEC §2 for one triangle, one pixel at a time: the rows `r` with
/// `ceil441(y_lo) <= r <= floor441(y_hi)`, and on each the columns `c` with
/// `ceil441(x_left) <= c <= floor441(x_right)` between the long edge and the active short edge.
/// (Not the bounding box: a row up to 1e-5 outside an edge's height extrapolates along it, and
/// along a nearly horizontal edge that can move far.) Calls `frag(col, row, values)` for each
/// covered pixel.
pub fn rasterize(
    tri: [Corner; 3],
    width: usize,
    height: usize,
    mut frag: impl FnMut(usize, usize, &[f64; 8]),
) {
    // Sort by y; SPEC is silent on ties, a stable sort keeps the input order.
    let mut s = tri;
    s.sort_by(|a, b| a.y.partial_cmp(&b.y).unwrap());
    let [lo, mid, hi] = s;
    if hi.y == lo.y {
        // SPEC is silent on a triangle of no height: it covers nothing here (the generators
        // never make one).
        return;
    }
    for row in pixels_between(lo.y, hi.y, height) {
        let r = row as f64;
        let long = on_edge(&lo, &hi, r);
        // Below y_mid the short edge is lo-mid, from y_mid up mid-hi; a horizontal one is
        // never divided by (the other short edge meets the same end point).
        let lower = if r < mid.y {
            mid.y != lo.y
        } else {
            hi.y == mid.y
        };
        let short = if lower {
            on_edge(&lo, &mid, r)
        } else {
            on_edge(&mid, &hi, r)
        };
        // `left` is the smaller x; SPEC is silent on equal x (then the span has one column
        // and takes the left end's values): the long edge's point is taken as left.
        let (left, right) = if short.0 < long.0 {
            (short, long)
        } else {
            (long, short)
        };
        let dx = right.0 - left.0;
        for col in pixels_between(left.0, right.0, width) {
            let t = if dx != 0.0 {
                (col as f64 - left.0) / dx
            } else {
                0.0
            };
            frag(col, row, &lerp8(&left.1, &right.1, t));
        }
    }
}

/// Renders `input` under `rules` with [`rasterize`] and SPEC's pixel rules, triangles in input
/// order.
/// Panics on what the course treats as fatal (a scalar outside the map).
pub fn render(input: &Input, rules: &Rules) -> Image {
    let (w, h) = (rules.width, rules.height);
    let cam = match rules.mapping {
        Mapping::Camera { frame, frames } => Some(camera::Camera::at(frame, frames)),
        _ => None,
    };
    let corner_of = |i: usize| -> Corner {
        let p = input.positions[i];
        let d = match rules.mapping {
            Mapping::Pixels => p,
            Mapping::Fixed1E => [
                (p[0] + 10.0) * 50.0,
                (p[1] + 10.0) * 50.0,
                (p[2] - 10.0) * 0.05,
            ],
            Mapping::Camera { .. } => {
                let c = cam.as_ref().unwrap();
                c.project(p)
                    .unwrap_or_else(|| panic!("point {i} {p:?} is behind the eye"))
            }
        };
        let color = match (&input.scalars, &input.colors) {
            (Some(s), _) => course_color(s[i])
                .unwrap_or_else(|| panic!("point {i}: scalar {} outside [1, 6)", s[i])),
            (None, Some(c)) => c[i],
            (None, None) => panic!("no colours"),
        };
        let n = input.normals.as_ref().map_or([0.0; 3], |n| n[i]);
        let shade = match rules.lighting {
            Lighting::PerVertex { m, l } => {
                let c = cam.as_ref().expect("per-vertex shading needs the camera");
                let light = l.unwrap_or(c.w);
                let view = unit([c.o[0] - p[0], c.o[1] - p[1], c.o[2] - p[2]]);
                phong(&m, n, light, view, rules.term)
            }
            _ => 1.0,
        };
        Corner {
            x: d[0],
            y: d[1],
            v: [d[2], color[0], color[1], color[2], n[0], n[1], n[2], shade],
        }
    };
    let corners: Vec<Corner> = (0..input.positions.len()).map(corner_of).collect();
    let mut img = Image {
        width: w,
        height: h,
        rgb: vec![0; 3 * w * h],
        // SPEC §2.4: the z-buffer starts at -1.
        depth: vec![-1.0; w * h],
        owner: vec![usize::MAX; w * h],
    };
    for (id, t) in input.triangles.iter().enumerate() {
        let tri = [corners[t[0]], corners[t[1]], corners[t[2]]];
        let first_color = [tri[0].v[1], tri[0].v[2], tri[0].v[3]];
        rasterize(tri, w, h, |col, row, v| {
            let idx = row * w + col;
            // SPEC §2.4: kept when z >= zbuf (a later triangle wins a tie).
            if rules.depth_test && (v[0] < img.depth[idx] || v[0].is_nan()) {
                return;
            }
            img.depth[idx] = v[0];
            img.owner[idx] = id;
            let c = if rules.flat_color {
                first_color
            } else {
                [v[1], v[2], v[3]]
            };
            let bytes = match rules.lighting {
                Lighting::None => [byte_of(c[0]), byte_of(c[1]), byte_of(c[2])],
                Lighting::PerPixel { m, l, v: view } => {
                    let s = phong(&m, [v[4], v[5], v[6]], l, view, rules.term);
                    [
                        shaded_byte_of(c[0], s),
                        shaded_byte_of(c[1], s),
                        shaded_byte_of(c[2], s),
                    ]
                }
                Lighting::PerVertex { .. } => [
                    shaded_byte_of(c[0], v[7]),
                    shaded_byte_of(c[1], v[7]),
                    shaded_byte_of(c[2], v[7]),
                ],
            };
            img.rgb[3 * idx..3 * idx + 3].copy_from_slice(&bytes);
        });
    }
    img
}
