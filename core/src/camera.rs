//! The camera (SPEC §6): a frame number in, the course's camera and its camera / view / device
//! matrices (row-vector convention) out; world points in, device-space points out.

use crate::math::{cross, dot, normalize, sub, Mat4, Vec3};
use std::f64::consts::PI;

/// The course's `Camera` struct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Distance from the eye to the near plane (world units; 5 on the course's path): depths
    /// from `near` to `far` map onto view-space z in [-1, 1].
    pub near: f64,
    /// Distance from the eye to the far plane (world units; 200 on the course's path).
    pub far: f64,
    /// Vertical field of view in radians.
    pub angle: f64,
    /// The eye, in world coordinates.
    pub position: Vec3,
    /// The point looked at, in world coordinates; the view direction is `focus - position`.
    pub focus: Vec3,
    /// The up hint (need not be unit or orthogonal to the view direction; [`Camera::frame`]
    /// orthonormalizes it).
    pub up: Vec3,
}

/// The camera's orthonormal frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraFrame {
    /// Unit screen-right axis, `norm(up x (O - F))`.
    pub u: Vec3,
    /// Unit screen-up axis, `norm((O - F) x U)`.
    pub v: Vec3,
    /// Unit axis from the focus towards the eye, `norm(O - F)` (the camera looks along `-w`).
    pub w: Vec3,
    /// The origin of the frame: the eye position `O`.
    pub o: Vec3,
}

/// The course's `SineParameterize(curFrame, nFrames, ramp)`: eases in and out of the path.
/// Written in the course's operation order (integer arithmetic where the C code has ints).
pub fn sine_parameterize(cur_frame: i64, n_frames: i64, ramp: i64) -> f64 {
    let n_non_ramp = n_frames - 2 * ramp;
    let height = 1.0 / (n_non_ramp as f64 + (4 * ramp) as f64 / PI);
    if ramp > 0 && cur_frame < ramp {
        let factor = 2.0 * height * ramp as f64 / PI;
        let eval = (PI / 2.0 * cur_frame as f64 / ramp as f64).cos();
        return (1.0 - eval) * factor;
    } else if ramp > 0 && cur_frame > n_frames - ramp {
        let amount_left = n_frames - cur_frame;
        let factor = 2.0 * height * ramp as f64 / PI;
        let eval = (PI / 2.0 * (amount_left as f64 / ramp as f64)).cos();
        return 1.0 - (1.0 - eval) * factor;
    }
    let amount_in_quad = cur_frame as f64 - ramp as f64;
    let quad_part = amount_in_quad * height;
    let curve_part = height * (2 * ramp) as f64 / PI;
    quad_part + curve_part
}

/// The course's `GetCamera(frame, nframes)`: a circle of radius 40 at height 40 around the
/// origin, eased by [`sine_parameterize`] with a ramp of `nframes / 10`.
pub fn get_camera(frame: i64, nframes: i64) -> Camera {
    let t = sine_parameterize(frame, nframes, nframes / 10);
    Camera {
        near: 5.0,
        far: 200.0,
        angle: PI / 6.0,
        position: [
            40.0 * (2.0 * PI * t).sin(),
            40.0 * (2.0 * PI * t).cos(),
            40.0,
        ],
        focus: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
    }
}

impl Camera {
    /// `W = norm(O - F)`, `U = norm(up x (O - F))`, `V = norm((O - F) x U)`.
    pub fn frame(&self) -> CameraFrame {
        let o_minus_f = sub(self.position, self.focus);
        let w = normalize(o_minus_f);
        let u = normalize(cross(self.up, o_minus_f));
        let v = normalize(cross(o_minus_f, u));
        CameraFrame {
            u,
            v,
            w,
            o: self.position,
        }
    }

    /// World to camera space: rows 0-2 `(U_i, V_i, W_i, 0)`, row 3 `(U.t, V.t, W.t, 1)`, t = -O.
    pub fn camera_transform(&self) -> Mat4 {
        let f = self.frame();
        let t = [-f.o[0], -f.o[1], -f.o[2]];
        Mat4([
            [f.u[0], f.v[0], f.w[0], 0.0],
            [f.u[1], f.v[1], f.w[1], 0.0],
            [f.u[2], f.v[2], f.w[2], 0.0],
            [dot(f.u, t), dot(f.v, t), dot(f.w, t), 1.0],
        ])
    }

    /// Camera to view space (perspective). `aspect` = width / height; the course's square image
    /// has 1. For wider images x is scaled by 1/aspect so the vertical angle is kept.
    pub fn view_transform(&self, aspect: f64) -> Mat4 {
        let cot = 1.0 / (self.angle / 2.0).tan();
        let (n, f) = (self.near, self.far);
        let mut m = [[0.0; 4]; 4];
        m[0][0] = if aspect == 1.0 { cot } else { cot / aspect };
        m[1][1] = cot;
        m[2][2] = (f + n) / (f - n);
        m[2][3] = -1.0;
        m[3][2] = 2.0 * f * n / (f - n);
        m[3][3] = 0.0;
        Mat4(m)
    }

    /// `Camera · View · Device` for a `width` x `height` image.
    pub fn total_transform(&self, width: usize, height: usize) -> Mat4 {
        let aspect = width as f64 / height as f64;
        self.camera_transform()
            .compose(&self.view_transform(aspect))
            .compose(&device_transform(width, height))
    }
}

/// View space ([-1, 1]^2) to pixels: `[0][0] = W/2`, `[1][1] = H/2`, `[3][0] = W/2`,
/// `[3][1] = H/2`, `[2][2] = [3][3] = 1`.
pub fn device_transform(width: usize, height: usize) -> Mat4 {
    let (hw, hh) = (width as f64 / 2.0, height as f64 / 2.0);
    Mat4([
        [hw, 0.0, 0.0, 0.0],
        [0.0, hh, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [hw, hh, 0.0, 1.0],
    ])
}

/// `p · M` divided by w; `None` when w <= 0 (at or behind the eye) or the result is not finite.
#[inline]
pub fn to_device(m: &Mat4, p: Vec3) -> Option<Vec3> {
    let h = m.transform_point(p);
    if h[3] <= 0.0 || h[3].is_nan() {
        return None;
    }
    let out = [h[0] / h[3], h[1] / h[3], h[2] / h[3]];
    out.iter().all(|v| v.is_finite()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_parameterize_runs_from_zero_to_one() {
        assert_eq!(sine_parameterize(0, 1000, 100), 0.0);
        assert!((sine_parameterize(1000, 1000, 100) - 1.0).abs() < 1e-12);
        let mut last = -1.0;
        for f in 0..=1000 {
            let t = sine_parameterize(f, 1000, 100);
            assert!(t >= last, "monotone at {f}");
            last = t;
        }
    }

    #[test]
    fn frame_zero_matches_hand_values() {
        let c = get_camera(0, 1000);
        assert_eq!(c.position, [0.0, 40.0, 40.0]);
        let f = c.frame();
        assert_eq!(f.u, [1.0, 0.0, 0.0]);
        assert!((f.w[1] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
    }
}
