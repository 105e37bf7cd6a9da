//! SPEC §6 written out again: a frame number in, the course's camera position, frame and
//! `Total = Camera · View · Device` matrix (row vectors, 1000x1000) out; world points in,
//! device points out.

use super::V3;
use std::f64::consts::PI;

pub type M4 = [[f64; 4]; 4];

/// SPEC §6 `SineParameterize(f, N, r)`. Integer arithmetic where SPEC's names are integers
/// (`nNonRamp = N - 2r`, `4r`); `(N-f)/r` is read as one factor, as the course's C code groups it.
pub fn sine_parameterize(f: i64, n: i64, r: i64) -> f64 {
    let n_non_ramp = n - 2 * r;
    let h = 1.0 / (n_non_ramp as f64 + (4 * r) as f64 / PI);
    let (f, r_f) = (f as f64, r as f64);
    if r > 0 && f < r_f {
        (1.0 - (PI / 2.0 * f / r_f).cos()) * (2.0 * h * r_f / PI)
    } else if r > 0 && f > (n - r) as f64 {
        let left = (n as f64 - f) / r_f;
        1.0 - (1.0 - (PI / 2.0 * left).cos()) * (2.0 * h * r_f / PI)
    } else {
        (f - r_f) * h + 2.0 * h * r_f / PI
    }
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `A · B`, each entry `sum_k A[i][k] B[k][j]` in k order.
pub fn mul(a: &M4, b: &M4) -> M4 {
    let mut out = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            out[i][j] =
                a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j];
        }
    }
    out
}

/// The course's camera at one frame, with its frame vectors and matrices.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    /// Position `O`.
    pub o: V3,
    pub u: V3,
    pub v: V3,
    pub w: V3,
    pub camera: M4,
    pub view: M4,
    pub device: M4,
    pub total: M4,
}

impl Camera {
    /// SPEC §6 `GetCamera(frame, nframes)`: near 5, far 200, angle π/6, `O = (40 sin 2πt,
    /// 40 cos 2πt, 40)`, focus 0, up (0, 1, 0), ramp `nframes / 10`.
    pub fn at(frame: i64, nframes: i64) -> Camera {
        let t = sine_parameterize(frame, nframes, nframes / 10);
        let o = [
            40.0 * (2.0 * PI * t).sin(),
            40.0 * (2.0 * PI * t).cos(),
            40.0,
        ];
        let (near, far, angle) = (5.0, 200.0, PI / 6.0);
        let focus = [0.0, 0.0, 0.0];
        let up = [0.0, 1.0, 0.0];
        let of = sub(o, focus);
        let w = super::unit(of);
        let u = super::unit(cross(up, of));
        let v = super::unit(cross(of, u));
        let t = [-o[0], -o[1], -o[2]];
        let camera = [
            [u[0], v[0], w[0], 0.0],
            [u[1], v[1], w[1], 0.0],
            [u[2], v[2], w[2], 0.0],
            [super::dot3(u, t), super::dot3(v, t), super::dot3(w, t), 1.0],
        ];
        let cot = 1.0 / (angle / 2.0).tan();
        let mut view = [[0.0; 4]; 4];
        view[0][0] = cot;
        view[1][1] = cot;
        view[2][2] = (far + near) / (far - near);
        view[2][3] = -1.0;
        view[3][2] = 2.0 * far * near / (far - near);
        view[3][3] = 0.0;
        let device = [
            [500.0, 0.0, 0.0, 0.0],
            [0.0, 500.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [500.0, 500.0, 0.0, 1.0],
        ];
        let total = mul(&mul(&camera, &view), &device);
        Camera {
            o,
            u,
            v,
            w,
            camera,
            view,
            device,
            total,
        }
    }

    /// `[x y z 1] · Total`, divided by w; `None` at or behind the eye (w <= 0).
    pub fn project(&self, p: V3) -> Option<V3> {
        let m = &self.total;
        let mut h = [0.0; 4];
        for (j, hj) in h.iter_mut().enumerate() {
            *hj = p[0] * m[0][j] + p[1] * m[1][j] + p[2] * m[2][j] + 1.0 * m[3][j];
        }
        (h[3] > 0.0).then(|| [h[0] / h[3], h[1] / h[3], h[2] / h[3]])
    }
}
