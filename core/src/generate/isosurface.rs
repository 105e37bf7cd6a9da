//! Blobby isosurface: cells per axis in, the marching-cubes surface of a sum of Gaussians over [-10, 10]³ out.
//!
//! # The field
//! `f(p) = Σ_b w_b · g_b(x) · g_b(y) · g_b(z)`, `g_b(t) = exp(-(t - c_b,t)² / σ_b²)`, summed
//! over [`BLOBS`] in order (each term evaluated as `((w · g(z)) · g(y)) · g(x)`, so the grid
//! samples, computed from per-axis tables, are bit-identical to [`field`] at the grid points).
//! The surface is `f = `[`ISO`]: a round body with four tetrahedral arms, circled by a tilted
//! ring of fourteen small blobs; it fits inside radius 9, and the field is far below `ISO` on
//! the grid's boundary, so the surface is closed.
//!
//! # The mesh
//! [`super::marching_cubes`] on `r` cells per axis (inside = `f > ISO`): vertices welded along
//! grid edges, watertight, counter-clockwise seen from outside. Normals are the unit
//! `-∇f` (analytic gradient, pointing outward) at each vertex (the edge direction if the gradient
//! vanishes). The scalar `hardyglobal` is a second, independent smooth field,
//! `1 + 4.999 (0.5 + 0.5 sin(0.5 x + 0.3 y) cos(0.4 z - 0.2 x))`, in [1, 6).
//! Triangles ≈ [`TRIANGLES_PER_RES2`] `· r²`. Deterministic at any thread count.

use super::marching_cubes::{marching_cubes, Grid};
use rayon::prelude::*;

/// One Gaussian: centre, width σ, weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// The centre `c_b`, in world coordinates.
    pub center: [f64; 3],
    /// The width `σ_b` (world units): the term falls to `1/e` of its peak at distance `σ_b`
    /// along an axis.
    pub sigma: f64,
    /// The peak value `w_b` (at the centre) of the term.
    pub weight: f64,
}

/// The iso value.
pub const ISO: f64 = 0.5;
/// Default cells per axis.
pub const DEFAULT_RESOLUTION: usize = 64;
/// Fewer cells than this lose the ring.
pub const MIN_RESOLUTION: usize = 8;
/// More cells than this take minutes (2048³ cells).
pub const MAX_RESOLUTION: usize = 2048;
/// Measured: triangles / r² is 3.92-3.97 from r = 32 to r = 512 (3.78 at r = 16).
pub const TRIANGLES_PER_RES2: f64 = 3.96;

/// The grid: [-10, 10]³. Its lower bound on every axis.
pub const LO: f64 = -10.0;
/// The grid's upper bound on every axis.
pub const HI: f64 = 10.0;

/// The blobs, body first, then the arms, then the ring.
pub static BLOBS: std::sync::LazyLock<Vec<Blob>> = std::sync::LazyLock::new(|| {
    let mut b = vec![Blob {
        center: [0.0, 0.0, 0.0],
        sigma: 3.4,
        weight: 1.0,
    }];
    let a = 5.0 / 3.0f64.sqrt();
    for s in [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ] {
        b.push(Blob {
            center: [a * s[0], a * s[1], a * s[2]],
            sigma: 2.3,
            weight: 0.9,
        });
    }
    let (ct, st) = (30.0f64.to_radians().cos(), 30.0f64.to_radians().sin());
    for m in 0..14 {
        let t = m as f64 * (2.0 * std::f64::consts::PI / 14.0);
        let (x, y) = (6.5 * t.cos(), 6.5 * t.sin());
        b.push(Blob {
            center: [x, ct * y, st * y],
            sigma: 1.5,
            weight: 0.8,
        });
    }
    b
});

#[inline]
fn g(t: f64, c: f64, k: f64) -> f64 {
    let d = t - c;
    (-(d * d) * k).exp()
}

/// The field at `p` (see the module docs).
pub fn field(p: [f64; 3]) -> f64 {
    let mut sum = 0.0;
    for b in BLOBS.iter() {
        let k = 1.0 / (b.sigma * b.sigma);
        sum +=
            b.weight * g(p[2], b.center[2], k) * g(p[1], b.center[1], k) * g(p[0], b.center[0], k);
    }
    sum
}

/// `∇f` at `p`.
pub fn gradient(p: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for b in BLOBS.iter() {
        let k = 1.0 / (b.sigma * b.sigma);
        let v =
            b.weight * g(p[2], b.center[2], k) * g(p[1], b.center[1], k) * g(p[0], b.center[0], k);
        for (o, (&pi, &ci)) in out.iter_mut().zip(p.iter().zip(&b.center)) {
            *o += v * (-2.0 * k * (pi - ci));
        }
    }
    out
}

/// The colour field, in [1, 6).
pub fn scalar(p: [f64; 3]) -> f64 {
    let s = 0.5 + 0.5 * (0.5 * p[0] + 0.3 * p[1]).sin() * (0.4 * p[2] - 0.2 * p[0]).cos();
    super::to_hardyglobal(s)
}

/// Grid samples of [`field`] from per-axis tables (bit-identical to [`field`]).
struct Sampler {
    n: usize,
    /// `t[axis][b n + i]` = `g_b(coord(i))` on that axis.
    t: [Vec<f64>; 3],
}

impl Sampler {
    fn new(grid: Grid) -> Sampler {
        let n = grid.samples_per_axis();
        let table = |axis: usize| -> Vec<f64> {
            let mut t = Vec::with_capacity(BLOBS.len() * n);
            for b in BLOBS.iter() {
                let k = 1.0 / (b.sigma * b.sigma);
                t.extend((0..n).map(|i| g(grid.coord(i), b.center[axis], k)));
            }
            t
        };
        Sampler {
            n,
            t: [table(0), table(1), table(2)],
        }
    }

    /// Slice `k`: `out[j n + i]` = the field at sample `(i, j, k)`.
    fn slice(&self, k: usize, out: &mut [f64]) {
        let n = self.n;
        let [tx, ty, tz] = &self.t;
        let wz: Vec<f64> = BLOBS
            .iter()
            .enumerate()
            .map(|(bi, b)| b.weight * tz[bi * n + k])
            .collect();
        out.par_chunks_mut(n).enumerate().for_each(|(j, row)| {
            row.fill(0.0);
            for (bi, &w) in wz.iter().enumerate() {
                let f = w * ty[bi * n + j];
                for (r, &x) in row.iter_mut().zip(&tx[bi * n..(bi + 1) * n]) {
                    *r += f * x;
                }
            }
        });
    }
}

/// The isosurface mesh at `res` cells per axis (see the module docs).
///
/// # Panics
/// If `res == 0`.
pub fn isosurface(res: usize) -> crate::Mesh {
    let grid = Grid {
        res,
        lo: LO,
        hi: HI,
    };
    let sampler = Sampler::new(grid);
    // The fallback direction of each vertex, as axis * 2 + (outward negative).
    let mut fallback: Vec<u8> = Vec::new();
    let surface = marching_cubes(
        grid,
        ISO,
        |k, out| sampler.slice(k, out),
        |_, outward| {
            let axis = outward.iter().position(|&d| d != 0.0).unwrap_or(0);
            fallback.push(axis as u8 * 2 + u8::from(outward[axis] < 0.0));
        },
    );
    let positions = surface.positions;
    let (normals, scalars): (Vec<[f64; 3]>, Vec<f64>) = positions
        .par_iter()
        .zip(&fallback)
        .map(|(&p, &fb)| {
            let gr = gradient(p);
            let mut nrm = crate::math::normalize([-gr[0], -gr[1], -gr[2]]);
            if nrm == [0.0; 3] {
                nrm[(fb / 2) as usize] = if fb % 2 == 0 { 1.0 } else { -1.0 };
            }
            (nrm, scalar(p))
        })
        .unzip();
    let normals = normals.into_iter().flatten().collect();
    super::assemble(
        format!("meshshot generate isosurface (resolution={res})"),
        positions,
        surface.triangles,
        scalars,
        normals,
    )
}

/// The isosurface with about `t` triangles: `r = round(sqrt(t / TRIANGLES_PER_RES2))`,
/// clamped to [`MIN_RESOLUTION`]..=[`MAX_RESOLUTION`].
pub fn isosurface_with_triangles(t: usize) -> crate::Mesh {
    isosurface(super::Kind::Isosurface.resolution_for_triangles(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_samples_equal_the_field() {
        let grid = Grid {
            res: 8,
            lo: LO,
            hi: HI,
        };
        let n = grid.samples_per_axis();
        let sampler = Sampler::new(grid);
        let mut out = vec![0.0; n * n];
        for k in [0, 3, 8] {
            sampler.slice(k, &mut out);
            for j in 0..n {
                for i in 0..n {
                    let p = [grid.coord(i), grid.coord(j), grid.coord(k)];
                    assert_eq!(out[j * n + i].to_bits(), field(p).to_bits(), "{i} {j} {k}");
                }
            }
        }
    }

    #[test]
    fn boundary_is_outside() {
        let grid = Grid {
            res: 64,
            lo: LO,
            hi: HI,
        };
        let mut max: f64 = 0.0;
        for a in 0..=64 {
            for b in 0..=64 {
                let (u, v) = (grid.coord(a), grid.coord(b));
                for p in [
                    [LO, u, v],
                    [HI, u, v],
                    [u, LO, v],
                    [u, HI, v],
                    [u, v, LO],
                    [u, v, HI],
                ] {
                    max = max.max(field(p));
                }
            }
        }
        assert!(max < 0.01 * ISO, "{max}");
    }

    #[test]
    fn gradient_matches_central_differences() {
        for p in [[1.0, 2.0, -0.5], [5.0, 0.3, 3.0], [-2.0, -6.0, 1.0]] {
            let gr = gradient(p);
            for d in 0..3 {
                let h = 1e-5;
                let (mut a, mut b) = (p, p);
                a[d] += h;
                b[d] -= h;
                let fd = (field(a) - field(b)) / (2.0 * h);
                assert!((fd - gr[d]).abs() < 1e-7, "{p:?} {d}: {fd} vs {}", gr[d]);
            }
        }
    }
}
