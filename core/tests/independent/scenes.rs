//! Random scenes that reach every rule: a seed in, an [`Input`] out. Triangles of every size,
//! corners on and within a hair of pixel centres (the 1e-5 of `ceil441`/`floor441`), flat tops
//! and bottoms, triangles partly or wholly off the image, exact depth ties (constant-z planes and
//! repeated triangles in new colours), scalars on, near and between the colour map's breakpoints
//! (some only inside [1, 6) after the f32 cast), colours on and near k/255, and normals near the
//! mirror direction so that the specular term is large, small and zero.

use super::rng::Rng;
use super::{unit, Input, V3};

/// Offsets from a pixel centre that sit on either side of the 1e-5 tolerance.
pub const NEAR_INTEGER: [f64; 9] = [0.0, 5e-6, -5e-6, 9.9e-6, -9.9e-6, 2e-5, -2e-5, 1e-6, 0.5];

fn scalar(rng: &mut Rng) -> f64 {
    let bp = super::MAP_BREAKPOINTS;
    let v = match rng.below(10) {
        0 | 1 => bp[rng.below(7)],
        2 => bp[1 + rng.below(6)] - 1e-9, // f32 rounds it onto the breakpoint
        3 => bp[rng.below(7)] + 3e-8,
        // Below 1 in f64, exactly 1 after the f32 cast: inside the map only with the cast.
        4 => 1.0 - 1e-9,
        _ => rng.range(1.0, 6.0),
    };
    // Keep clear of 6 (outside the map after the cast).
    if (v as f32) >= 6.0 {
        5.5
    } else {
        v
    }
}

fn color(rng: &mut Rng) -> V3 {
    let mut c = [0.0; 3];
    for ch in &mut c {
        *ch = match rng.below(4) {
            0 => rng.below(256) as f64 / 255.0,
            1 => ((rng.below(255) as f64) + rng.pick(&NEAR_INTEGER[1..8])).max(0.0) / 255.0,
            _ => rng.unit(),
        };
    }
    c
}

/// A triangle's three corners in a `w` x `h` space: a centre, a size, random offsets; some
/// coordinates snapped near integers, some flat edges. Never of zero height.
fn corners(rng: &mut Rng, w: f64, h: f64, sizes: &[f64], snap: bool) -> [[f64; 2]; 3] {
    let size = rng.pick(sizes);
    let (cx, cy) = (rng.range(-0.1 * w, 1.1 * w), rng.range(-0.1 * h, 1.1 * h));
    let mut p = [[0.0; 2]; 3];
    for q in &mut p {
        *q = [
            cx + rng.range(-0.5, 0.5) * size,
            cy + rng.range(-0.5, 0.5) * size,
        ];
        for v in q.iter_mut() {
            if snap && rng.chance(0.3) {
                *v = v.round() + rng.pick(&NEAR_INTEGER);
            }
        }
    }
    if rng.chance(0.15) {
        // A flat top or bottom.
        let (a, b) = (rng.below(3), rng.below(3));
        p[a][1] = p[b][1];
    }
    if p[0][1] == p[1][1] && p[1][1] == p[2][1] {
        p[2][1] += 0.75 * size.max(1.0);
    }
    p
}

/// 1B/1D-like scenes in pixel space (1000x1000): `n` triangles, depths in [-1, 0].
pub fn pixel_scene(seed: u64, n: usize) -> Input {
    let mut rng = Rng::new(seed);
    let mut inp = Input {
        scalars: Some(Vec::new()),
        colors: Some(Vec::new()),
        ..Input::default()
    };
    let sizes = [0.7, 2.5, 12.0, 60.0, 250.0, 900.0];
    while inp.triangles.len() < n {
        let repeat = !inp.triangles.is_empty() && rng.chance(0.15);
        let pts: [V3; 3] = if repeat {
            // The same corners again (rotated), new colours: exact ties at every pixel.
            let t = inp.triangles[rng.below(inp.triangles.len())];
            let rot = rng.below(3);
            [0, 1, 2].map(|k| inp.positions[t[(k + rot) % 3]])
        } else {
            let c = corners(&mut rng, 1000.0, 1000.0, &sizes, true);
            let plane = rng.chance(0.3).then(|| rng.pick(&[-1.0, -0.5, -0.25, 0.0]));
            c.map(|[x, y]| [x, y, plane.unwrap_or_else(|| rng.range(-1.0, 0.0))])
        };
        let base = inp.positions.len();
        for p in pts {
            inp.positions.push(p);
            inp.scalars.as_mut().unwrap().push(scalar(&mut rng));
            inp.colors.as_mut().unwrap().push(color(&mut rng));
        }
        inp.triangles.push([base, base + 1, base + 2]);
    }
    inp
}

/// A normal near `mirror` (spread 0: on it), either sign, of length 0.8 to 1.2 (SPEC §5: the
/// interpolated normal is not renormalised, so lengths matter).
fn normal_near(rng: &mut Rng, mirror: V3) -> V3 {
    let spread = rng.pick(&[0.0, 0.03, 0.1, 0.3, 0.8, 3.0]);
    let d = [
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
    ];
    let n = unit([
        mirror[0] + spread * d[0],
        mirror[1] + spread * d[1],
        mirror[2] + spread * d[2],
    ]);
    let len = rng.range(0.8, 1.2) * if rng.chance(0.25) { -1.0 } else { 1.0 };
    [n[0] * len, n[1] * len, n[2] * len]
}

/// World-space scenes (x, y, z in about [-10, 10]): `n` triangles. With `fixed_1e` the corners
/// are chosen in SPEC §5's pixels (`x = X / 50 - 10`), some near pixel centres; otherwise in
/// world units (seen through the camera). `mirror(p)` is the normal whose reflection of the
/// light is the view direction at `p`.
pub fn world_scene(seed: u64, n: usize, fixed_1e: bool, mirror: impl Fn(V3) -> V3) -> Input {
    let mut rng = Rng::new(seed);
    let mut inp = Input {
        scalars: Some(Vec::new()),
        normals: Some(Vec::new()),
        ..Input::default()
    };
    let sizes = [0.03, 0.15, 0.6, 2.5, 9.0];
    while inp.triangles.len() < n {
        let repeat = !inp.triangles.is_empty() && rng.chance(0.15);
        let pts: [V3; 3] = if repeat {
            let t = inp.triangles[rng.below(inp.triangles.len())];
            let rot = rng.below(3);
            [0, 1, 2].map(|k| inp.positions[t[(k + rot) % 3]])
        } else {
            let c = if fixed_1e {
                let px_sizes = sizes.map(|s| s * 50.0);
                corners(&mut rng, 1000.0, 1000.0, &px_sizes, true)
                    .map(|[x, y]| [x / 50.0 - 10.0, y / 50.0 - 10.0])
            } else {
                corners(&mut rng, 20.0, 20.0, &sizes, false).map(|[x, y]| [x - 10.0, y - 10.0])
            };
            let plane = rng.chance(0.25).then(|| rng.range(-10.0, 10.0));
            c.map(|[x, y]| [x, y, plane.unwrap_or_else(|| rng.range(-10.0, 10.0))])
        };
        let base = inp.positions.len();
        for p in pts {
            inp.positions.push(p);
            inp.scalars.as_mut().unwrap().push(scalar(&mut rng));
            let m = mirror(p);
            inp.normals.as_mut().unwrap().push(normal_near(&mut rng, m));
        }
        inp.triangles.push([base, base + 1, base + 2]);
    }
    inp
}
