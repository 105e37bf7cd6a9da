//! f64 vectors and 4x4 matrices in the course's row-vector convention (`p' = p · M`).
//!
//! Every operation is written out in the course's order (no `mul_add`, no reassociation), since
//! these values decide pixels.

/// A point or direction `[x, y, z]`.
pub type Vec3 = [f64; 3];

/// `a + b`, component by component.
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`, component by component.
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a * s`, each component times the scalar.
#[inline]
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a · b`, summed x, then y, then z.
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b` (right-handed).
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `|a| = sqrt(x² + y² + z²)`, summed x, then y, then z.
#[inline]
pub fn length(a: Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// `a / |a|`, each component divided by the norm (the course's order). A zero vector stays zero.
#[inline]
pub fn normalize(a: Vec3) -> Vec3 {
    let n = length(a);
    if n == 0.0 || !n.is_finite() {
        return [0.0; 3];
    }
    [a[0] / n, a[1] / n, a[2] / n]
}

/// A 4x4 matrix, `m[row][col]`, used as `p' = [x y z 1] · M`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mat4(pub [[f64; 4]; 4]);

impl Mat4 {
    /// The identity: `p · IDENTITY == p`.
    pub const IDENTITY: Mat4 = Mat4([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);

    /// `self · other`, each entry summed over k = 0..3 in order (the course's `ComposeMatrices`).
    pub fn compose(&self, other: &Mat4) -> Mat4 {
        let a = &self.0;
        let b = &other.0;
        let mut out = [[0.0; 4]; 4];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j];
            }
        }
        Mat4(out)
    }

    /// `[p 1] · M` as homogeneous `[x, y, z, w]` (the course's `TransformPoint`).
    pub fn transform_point(&self, p: Vec3) -> [f64; 4] {
        let m = &self.0;
        let mut out = [0.0; 4];
        for (j, v) in out.iter_mut().enumerate() {
            *v = p[0] * m[0][j] + p[1] * m[1][j] + p[2] * m[2][j] + m[3][j];
        }
        out
    }
}
