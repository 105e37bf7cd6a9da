//! Height field: `n` in, exactly gen_mesh.py's `heightfield(n)` mesh out (`z = f(x, y)` over [-10, 10]², `2 (n - 1)²` triangles).
//!
//! The grid is numpy's `linspace(-10, 10, n)`: `g_k = k · (20 / (n - 1)) + (-10)`, with the
//! last value set to exactly 10. Point `i n + j` is `(g_i, g_j, z)` with
//! `z = 3 sin(0.5 x) cos(0.4 y) + 1.5 sin(0.3 x y / 3)`; the normal is the normalised
//! `(-dz/dx, -dz/dy, 1)` of gen_mesh.py's (slightly inexact, kept as is) derivative formulas;
//! the scalar is `1 + 4.999 (z - zmin) / (zmax - zmin + 1e-12)`. Each grid square gives
//! `(p00, p10, p11)`, `(p00, p11, p01)`. Every expression is evaluated in numpy's order in `f64`,
//! so the values are bit-identical to gen_mesh.py's.

/// gen_mesh.py's `heightfield(n)` (see the module docs).
///
/// # Panics
/// If `n < 2` or `n²` points do not fit `u32` indices.
pub fn height_field(n: usize) -> crate::Mesh {
    assert!(n >= 2, "height field needs n >= 2, got {n}");
    assert!(
        (n as u64) * (n as u64) <= u64::from(u32::MAX),
        "height field n={n} is too large"
    );
    let g = linspace(-10.0, 10.0, n);
    let np = n * n;
    let mut positions = Vec::with_capacity(np);
    let mut normals = Vec::with_capacity(3 * np);
    // Per-axis factors, as numpy computes them element by element.
    let sx: Vec<f64> = g.iter().map(|&x| (0.5 * x).sin()).collect();
    let cx: Vec<f64> = g.iter().map(|&x| (0.5 * x).cos()).collect();
    let sy: Vec<f64> = g.iter().map(|&y| (0.4 * y).sin()).collect();
    let cy: Vec<f64> = g.iter().map(|&y| (0.4 * y).cos()).collect();
    for i in 0..n {
        let x = g[i];
        for j in 0..n {
            let y = g[j];
            let z = 3.0 * sx[i] * cy[j] + 1.5 * (0.3 * x * y / 3.0).sin();
            let c = (0.1 * x * y).cos();
            let dzdx = 1.5 * cx[i] * cy[j] + 1.5 * c * 0.1 * y;
            let dzdy = -1.2 * sx[i] * sy[j] + 1.5 * c * 0.1 * x;
            positions.push([x, y, z]);
            // nrm /= np.linalg.norm(nrm, axis=-1): sqrt((a*a + b*b) + c*c), then divide.
            let (a, b) = (-dzdx, -dzdy);
            let len = (a * a + b * b + 1.0 * 1.0).sqrt();
            normals.extend_from_slice(&[a / len, b / len, 1.0 / len]);
        }
    }
    let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &positions {
        zmin = zmin.min(p[2]);
        zmax = zmax.max(p[2]);
    }
    let denom = zmax - zmin + 1e-12;
    let scalars = positions
        .iter()
        .map(|p| super::to_hardyglobal((p[2] - zmin) / denom))
        .collect();

    let mut triangles = Vec::with_capacity(2 * (n - 1) * (n - 1));
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            let p00 = (i * n + j) as u32;
            let p10 = ((i + 1) * n + j) as u32;
            let p01 = (i * n + j + 1) as u32;
            let p11 = ((i + 1) * n + j + 1) as u32;
            triangles.push([p00, p10, p11]);
            triangles.push([p00, p11, p01]);
        }
    }
    super::assemble(
        format!("meshshot generate height-field (n={n})"),
        positions,
        triangles,
        scalars,
        normals,
    )
}

/// numpy's `linspace(start, stop, num)` (endpoint included): `k · step + start`, last = `stop`.
fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    let div = num.saturating_sub(1);
    let step = (stop - start) / div as f64;
    let mut y: Vec<f64> = (0..num).map(|k| k as f64 * step + start).collect();
    if num > 1 {
        y[num - 1] = stop;
    }
    y
}

/// The `n` (at least 2) whose `2 (n - 1)²` is nearest `t`: `round(sqrt(t / 2)) + 1`.
pub fn n_for_triangles(t: usize) -> usize {
    ((t as f64 / 2.0).sqrt().round() as usize + 1).max(2)
}

/// The height field with about `t` triangles (see [`n_for_triangles`]).
pub fn height_field_with_triangles(t: usize) -> crate::Mesh {
    height_field(n_for_triangles(t))
}

#[cfg(test)]
mod tests {
    #[test]
    fn linspace_matches_numpy_shape() {
        let g = super::linspace(-10.0, 10.0, 5);
        assert_eq!(g, vec![-10.0, -5.0, 0.0, 5.0, 10.0]);
    }
}
