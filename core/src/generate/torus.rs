//! Tilted torus: `nv` in, exactly gen_mesh.py's `torus(nv)` mesh out (same points, triangles, normals, scalars).
//!
//! R = 6, r = 2.5, `nu = 2 nv` steps around the big circle (`u`), `nv` around the tube (`v`),
//! rotated 35° about x. Point `i nv + j` is `(u_i, v_j)` with `u_i = i · (2π / nu)` and
//! `v_j = j · (2π / nv)`; each grid square `(i, j)` gives the triangles
//! `(p00, p10, p11)`, `(p00, p11, p01)` in that order, periodic in both directions, so there
//! are exactly `4 nv²` triangles. Every expression is evaluated in numpy's order in `f64`
//! (Rust's `sin`/`cos` call the same libm numpy uses on Linux), so the values are bit-identical
//! to gen_mesh.py's, which the llvmpipe benchmarks render.

use std::f64::consts::PI;

/// gen_mesh.py's `torus(nv)` (see the module docs). `nv = 0` gives an empty mesh.
///
/// # Panics
/// If `2 nv²` points do not fit `u32` indices (`nv > 46_340`).
pub fn torus(nv: usize) -> crate::Mesh {
    let nu = 2 * nv;
    assert!(
        (nu as u64) * (nv as u64) <= u64::from(u32::MAX),
        "torus nv={nv} is too large"
    );
    let (big_r, r) = (6.0f64, 2.5f64);
    let du = 2.0 * PI / nu as f64;
    let dv = 2.0 * PI / nv as f64;
    let u: Vec<f64> = (0..nu).map(|i| i as f64 * du).collect();
    let v: Vec<f64> = (0..nv).map(|j| j as f64 * dv).collect();
    let (cu, su): (Vec<f64>, Vec<f64>) = u.iter().map(|&x| (x.cos(), x.sin())).unzip();
    let (cv, sv): (Vec<f64>, Vec<f64>) = v.iter().map(|&x| (x.cos(), x.sin())).unzip();
    let sin3u: Vec<f64> = u.iter().map(|&x| (3.0 * x).sin()).collect();
    // np.deg2rad(35.0) is 35.0 * (π / 180).
    let a = 35.0 * (PI / 180.0);
    let (ca, sa) = (a.cos(), a.sin());

    let np = nu * nv;
    let mut positions = Vec::with_capacity(np);
    let mut normals = Vec::with_capacity(3 * np);
    let mut scalars = Vec::with_capacity(np);
    for i in 0..nu {
        for j in 0..nv {
            let ring = big_r + r * cv[j];
            let x = ring * cu[i];
            let y = ring * su[i];
            let z = r * sv[j];
            let (nx, ny, nz) = (cv[j] * cu[i], cv[j] * su[i], sv[j]);
            positions.push([x, ca * y - sa * z, sa * y + ca * z]);
            normals.extend_from_slice(&[nx, ca * ny - sa * nz, sa * ny + ca * nz]);
            let s = 0.5 + 0.5 * sin3u[i] * (2.0 * v[j] + u[i]).cos();
            scalars.push(super::to_hardyglobal(s));
        }
    }

    let mut triangles = Vec::with_capacity(2 * np);
    for i in 0..nu {
        let i1 = (i + 1) % nu;
        for j in 0..nv {
            let j1 = (j + 1) % nv;
            let p00 = (i * nv + j) as u32;
            let p10 = (i1 * nv + j) as u32;
            let p01 = (i * nv + j1) as u32;
            let p11 = (i1 * nv + j1) as u32;
            triangles.push([p00, p10, p11]);
            triangles.push([p00, p11, p01]);
        }
    }
    super::assemble(
        format!("meshshot generate torus (nv={nv})"),
        positions,
        triangles,
        scalars,
        normals,
    )
}

/// `nv = round(sqrt(n / 4))`, at least 1: the `nv` whose `4 nv²` is nearest `n`.
pub fn nv_for_triangles(n: usize) -> usize {
    ((n as f64 / 4.0).sqrt().round() as usize).max(1)
}

/// The torus with about `n` triangles (`nv = round(sqrt(n / 4))`, at least 1).
pub fn torus_with_triangles(n: usize) -> crate::Mesh {
    torus(nv_for_triangles(n))
}
