//! UV sphere: a number of stacks in, a radius-8 sphere centred at the origin out (`4 s (s - 1)` triangles).
//!
//! `s` stacks (polar angle `θ_k = k π / s` from +z) and `2 s` slices (azimuth
//! `φ_j = j 2π / (2 s)`). Points: the north pole, then rings `k = 1 .. s-1` of `2 s` points
//! each (`j` ascending), then the south pole. Triangles: the north cap fan, the bands between
//! consecutive rings (two per quad), the south cap fan, all counter-clockwise seen from
//! outside. The normal is the exact unit direction `(sin θ cos φ, sin θ sin φ, cos θ)` and the
//! position is 8 times it, so the sphere spans [-8, 8]³, inside the course's fixed [-10, 10]
//! 1E mapping. The scalar is `1 + 4.999 (0.5 + 0.5 sin(0.45 x + 0.3 z) cos(0.35 y - 0.2 z))`.

use std::f64::consts::PI;

/// Sphere radius.
pub const RADIUS: f64 = 8.0;

/// The scalar of a point of the sphere (in [1, 6)).
fn scalar(p: [f64; 3]) -> f64 {
    let s = 0.5 + 0.5 * (0.45 * p[0] + 0.3 * p[2]).sin() * (0.35 * p[1] - 0.2 * p[2]).cos();
    super::to_hardyglobal(s)
}

/// The UV sphere with `stacks` stacks and `2 stacks` slices (see the module docs).
///
/// # Panics
/// If `stacks < 2` or the points do not fit `u32` indices.
pub fn sphere(stacks: usize) -> crate::Mesh {
    assert!(stacks >= 2, "sphere needs at least 2 stacks, got {stacks}");
    let slices = 2 * stacks;
    let np = (stacks - 1) * slices + 2;
    assert!(
        np as u64 <= u64::from(u32::MAX),
        "sphere stacks={stacks} is too large"
    );
    let mut positions = Vec::with_capacity(np);
    let mut normals = Vec::with_capacity(3 * np);
    let mut scalars = Vec::with_capacity(np);
    let mut push = |n: [f64; 3]| {
        let p = [RADIUS * n[0], RADIUS * n[1], RADIUS * n[2]];
        positions.push(p);
        normals.extend_from_slice(&n);
        scalars.push(scalar(p));
    };
    push([0.0, 0.0, 1.0]);
    let dphi = 2.0 * PI / slices as f64;
    let (cphi, sphi): (Vec<f64>, Vec<f64>) = (0..slices)
        .map(|j| {
            let phi = j as f64 * dphi;
            (phi.cos(), phi.sin())
        })
        .unzip();
    for k in 1..stacks {
        let theta = k as f64 * PI / stacks as f64;
        let (st, ct) = theta.sin_cos();
        for j in 0..slices {
            push([st * cphi[j], st * sphi[j], ct]);
        }
    }
    push([0.0, 0.0, -1.0]);

    let ring = |k: usize, j: usize| (1 + (k - 1) * slices + j % slices) as u32;
    let south = (np - 1) as u32;
    let mut triangles = Vec::with_capacity(4 * stacks * (stacks - 1));
    for j in 0..slices {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for k in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b, c, d) = (
                ring(k, j),
                ring(k + 1, j),
                ring(k + 1, j + 1),
                ring(k, j + 1),
            );
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for j in 0..slices {
        triangles.push([ring(stacks - 1, j), south, ring(stacks - 1, j + 1)]);
    }
    super::assemble(
        format!("meshshot generate sphere (stacks={stacks})"),
        positions,
        triangles,
        scalars,
        normals,
    )
}

/// The stack count (at least 2) whose `4 s (s - 1)` is nearest `t`.
pub fn stacks_for_triangles(t: usize) -> usize {
    let s = ((1.0 + (1.0 + t as f64).sqrt()) / 2.0).floor() as usize;
    let count = |s: usize| 4 * s as u64 * (s as u64).saturating_sub(1);
    let t = t as u64;
    let best = if t.abs_diff(count(s + 1)) < t.abs_diff(count(s)) {
        s + 1
    } else {
        s
    };
    best.max(2)
}

/// The sphere with about `t` triangles (see [`stacks_for_triangles`]).
pub fn sphere_with_triangles(t: usize) -> crate::Mesh {
    sphere(stacks_for_triangles(t))
}
