//! Vertex normals: positions and triangles in, one normal per point out (the lecture's averaging).
//!
//! # The algorithm (CIS 441 lecture)
//! 1. Each triangle `(A, B, C)` (its corners in the order stored) gets the face normal
//!    `normalize((C - A) x (B - A))` ([`face_normal`]).
//! 2. Each vertex's normal is the sum of the face normals of the triangles that use it, divided
//!    by how many there are, and then normalised.
//!
//! Everything is `f64`, in that order: triangles are visited in input order and each adds its
//! normal to its corners `A`, `B`, `C` in that order, so the result is deterministic.
//!
//! # Sign
//! `(C - A) x (B - A)` points to the side from which `A, B, C` run **clockwise**. The meshes
//! `crate::generate` makes (like the course's and gen_mesh.py's) are wound counter-clockwise seen
//! from outside, so for them this formula points *inward*; it is kept as the lecture writes it.
//!
//! # Edge cases (documented behaviour)
//! - A degenerate triangle (zero area) has face normal (0, 0, 0); it still counts as incident.
//! - A vertex used by no triangle, or whose incident normals cancel, gets (0, 0, 0).
//! - A triangle with an index out of range is skipped (neither its normal nor its count is
//!   added anywhere).

use crate::math::{cross, normalize, sub, Vec3};
use crate::storage::{Coords, Point};

/// The lecture's face normal `normalize((c - a) x (b - a))`; (0, 0, 0) for a degenerate triangle.
#[inline]
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    normalize(cross(sub(c, a), sub(b, a)))
}

/// One normal per position: the normalised average of the incident triangles' [`face_normal`]s.
///
/// See the module documentation for the order of operations and the edge cases.
pub fn vertex_normals(positions: &Coords, triangles: &[[u32; 3]]) -> Vec<[f64; 3]> {
    crate::with_coords!(positions, |v| vertex_normals_of(v, triangles))
}

/// [`vertex_normals`] of positions in either storage width (`[f64; 3]` or `[f32; 3]`, read as
/// `f64`).
pub fn vertex_normals_of<P: Point>(positions: &[P], triangles: &[[u32; 3]]) -> Vec<[f64; 3]> {
    let n = positions.len();
    let mut sums = vec![[0.0f64; 3]; n];
    let mut counts = vec![0u32; n];
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        if a >= n || b >= n || c >= n {
            continue;
        }
        let f = face_normal(
            positions[a].wide(),
            positions[b].wide(),
            positions[c].wide(),
        );
        for v in [a, b, c] {
            let s = &mut sums[v];
            s[0] += f[0];
            s[1] += f[1];
            s[2] += f[2];
            counts[v] += 1;
        }
    }
    sums.iter()
        .zip(&counts)
        .map(|(s, &k)| {
            if k == 0 {
                return [0.0; 3];
            }
            let k = f64::from(k);
            normalize([s[0] / k, s[1] / k, s[2] / k])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_normal_of_a_counter_clockwise_triangle_points_down() {
        // (1,0,0) - (0,0,0) = x, (0,1,0) - (0,0,0) = y: (C-A) x (B-A) = y x x = -z.
        let n = face_normal([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(n, [0.0, 0.0, -1.0]);
    }

    #[test]
    fn degenerate_triangle_has_zero_normal() {
        let p = [1.0, 2.0, 3.0];
        assert_eq!(face_normal(p, p, [2.0, 4.0, 6.0]), [0.0; 3]);
    }

    #[test]
    fn flat_square_has_equal_normals() {
        // Two counter-clockwise (seen from +z) triangles of the unit square.
        let pos = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let tris = [[0, 1, 2], [0, 2, 3]];
        let n = vertex_normals_of(&pos, &tris);
        assert_eq!(n, vec![[0.0, 0.0, -1.0]; 4]);
        // Reversing the winding flips every normal.
        let n = vertex_normals_of(&pos, &[[0, 2, 1], [0, 3, 2]]);
        assert_eq!(n, vec![[0.0, 0.0, 1.0]; 4]);
    }

    #[test]
    fn cube_corner_averages_three_faces() {
        // Corner at the origin with three unit faces in the coordinate planes, wound so that
        // the formula gives -x, -y, -z (pointing away from the cube [0,1]^3): the corner's
        // normal is -(1,1,1)/sqrt(3).
        let pos = [
            [0.0, 0.0, 0.0], // 0: the corner
            [1.0, 0.0, 0.0], // 1
            [0.0, 1.0, 0.0], // 2
            [0.0, 0.0, 1.0], // 3
        ];
        // z=0 face (0,1,2): (C-A) x (B-A) = y x x = -z.
        // x=0 face (0,2,3): z x y = -x.   y=0 face (0,3,1): x x z = -y.
        let tris = [[0, 1, 2], [0, 2, 3], [0, 3, 1]];
        assert_eq!(face_normal(pos[0], pos[2], pos[3]), [-1.0, 0.0, 0.0]);
        assert_eq!(face_normal(pos[0], pos[3], pos[1]), [0.0, -1.0, 0.0]);
        let n = vertex_normals_of(&pos, &tris);
        let s = -1.0 / 3.0f64.sqrt();
        for (got, want) in n[0].iter().zip([s, s, s]) {
            assert!((got - want).abs() < 1e-15, "{:?}", n[0]);
        }
        // Vertex 1 is in the z=0 and y=0 faces: normalize(-z - y).
        let h = -1.0 / 2.0f64.sqrt();
        for (got, want) in n[1].iter().zip([0.0, h, h]) {
            assert!((got - want).abs() < 1e-15, "{:?}", n[1]);
        }
    }

    #[test]
    fn unused_vertex_and_bad_index() {
        let pos = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [5.0; 3]];
        let n = vertex_normals_of(&pos, &[[0, 1, 2], [0, 1, 99]]);
        assert_eq!(n[0], [0.0, 0.0, -1.0]);
        assert_eq!(n[3], [0.0; 3]);
    }
}
