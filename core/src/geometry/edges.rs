//! A mesh's drawn edges ("Surface With Edges"): a [`Mesh`]'s triangles and their source cells
//! in; the edges of the cells they came from — each once, in first-appearance order — out.
//!
//! # The rule
//! Every edge of every triangle (`(a, b)`, `(b, c)`, `(c, a)` of triangle `[a, b, c]`) is drawn,
//! except an *inner* edge: one that exactly two triangles have, both from the same input cell
//! ([`Mesh::triangle_cells`]) and lying in one plane as far as the cell's faces tell — their
//! normals `(B-A) x (C-A)` agree to within 30 degrees (`n1 . n2 >= cos 30° |n1| |n2|`), or one
//! of them has zero area. So a polygon split into a fan or by ear clipping shows only its own
//! outline, and the exterior faces of a 3-D cell (which all carry the cell's id) keep the edges
//! where two faces meet (they meet at 60 degrees or more for every linear VTK cell with
//! sensible corners) while losing their faces' diagonals. A warped quad whose two halves bend
//! by more than 30 degrees shows its diagonal. A mesh without source cells (generated meshes,
//! the triangle text format) has every triangle as its own cell: all its edges are drawn.
//!
//! An edge shared by two cells, or by three or more triangles, is drawn once.
//!
//! # The order
//! Edges come in the order of their first appearance: triangle by triangle in mesh order, and
//! in each triangle `(a, b)`, `(b, c)`, `(c, a)`; an edge keeps the direction it first had.

use crate::math::{cross, dot, sub, Vec3};
use crate::Mesh;

/// The cosine of the largest angle between the normals of two triangles of one cell whose
/// shared edge is an inner one (30 degrees).
pub const INNER_EDGE_COS: f64 = 0.866_025_403_784_438_6;

/// The edges to draw over `mesh`'s surface, by the module's rule, each `[from, to]` (indices into
/// `mesh.positions`), in first-appearance order. A triangle with an index outside the positions
/// has no normal: its edges count as not in one plane with any other (the scene stage reports
/// the index).
pub fn cell_edges(mesh: &Mesh) -> Vec<[u32; 2]> {
    let triangles = &mesh.triangles;
    // One record per triangle side: the unordered pair packed into one key, then where it
    // appears (3 * triangle + side), so one sort groups the sides of an edge in order.
    let mut sides: Vec<(u64, u64)> = Vec::with_capacity(triangles.len() * 3);
    for (t, tri) in triangles.iter().enumerate() {
        for s in 0..3 {
            let (a, b) = (tri[s], tri[(s + 1) % 3]);
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            sides.push((key, 3 * t as u64 + s as u64));
        }
    }
    // The keys are unique (each side's place is), so any sort gives the same order.
    if sides.len() > 1 << 16 {
        use rayon::slice::ParallelSliceMut;
        sides.par_sort_unstable();
    } else {
        sides.sort_unstable();
    }
    let where_of = |at: u64| ((at / 3) as u32, (at % 3) as usize);
    let cell_of = |t: u32| -> u64 {
        match mesh.triangle_cells.get(t as usize) {
            Some(&c) if mesh.triangle_cells.len() == triangles.len() => c as u64,
            // No cells of its own: each triangle its own cell (beyond any u32 cell id).
            _ => u64::from(u32::MAX) + 1 + t as u64,
        }
    };
    let normal = |t: u32| -> Option<Vec3> {
        let tri = triangles[t as usize];
        let p = |k: u32| mesh.positions.try_get(k as usize);
        let (a, b, c) = (p(tri[0])?, p(tri[1])?, p(tri[2])?);
        Some(cross(sub(b, a), sub(c, a)))
    };
    let one_plane = |t1: u32, t2: u32| -> bool {
        let (Some(n1), Some(n2)) = (normal(t1), normal(t2)) else {
            return false;
        };
        let (l1, l2) = (dot(n1, n1), dot(n2, n2));
        if l1 == 0.0 || l2 == 0.0 {
            return true;
        }
        let d = dot(n1, n2);
        // n1.n2 >= cos |n1||n2|, squared to stay off square roots (d must be positive).
        d > 0.0 && d * d >= INNER_EDGE_COS * INNER_EDGE_COS * (l1 * l2)
    };
    // The first appearance of each drawn edge (3 * triangle + side).
    let mut firsts: Vec<u64> = Vec::new();
    let mut i = 0;
    while i < sides.len() {
        let key = sides[i].0;
        let mut j = i + 1;
        while j < sides.len() && sides[j].0 == key {
            j += 1;
        }
        let inner = j - i == 2 && {
            let (t1, t2) = (where_of(sides[i].1).0, where_of(sides[i + 1].1).0);
            cell_of(t1) == cell_of(t2) && one_plane(t1, t2)
        };
        // A triangle with two equal corners has a side (k, k): nothing to draw.
        if !inner && (key >> 32) != (key & 0xffff_ffff) {
            firsts.push(sides[i].1);
        }
        i = j;
    }
    firsts.sort_unstable();
    firsts
        .into_iter()
        .map(|at| {
            let (t, s) = where_of(at);
            let tri = triangles[t as usize];
            [tri[s], tri[(s + 1) % 3]]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>, cells: Vec<u32>) -> Mesh {
        Mesh {
            positions: positions.into(),
            triangles,
            triangle_cells: cells,
            ..Mesh::default()
        }
    }

    #[test]
    fn a_fanned_quad_shows_its_outline_only() {
        // The unit square 0-1-2-3 as the fan (0,1,2), (0,2,3): the diagonal 0-2 is inner.
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let quad = mesh(p.clone(), vec![[0, 1, 2], [0, 2, 3]], vec![0, 0]);
        assert_eq!(cell_edges(&quad), vec![[0, 1], [1, 2], [2, 3], [3, 0]]);
        // As two triangle cells, the diagonal is drawn (once, as the first triangle has it).
        let two = mesh(p, vec![[0, 1, 2], [0, 2, 3]], vec![0, 1]);
        assert_eq!(
            cell_edges(&two),
            vec![[0, 1], [1, 2], [2, 0], [2, 3], [3, 0]]
        );
    }

    #[test]
    fn faces_of_one_volume_cell_keep_the_edge_where_they_meet() {
        // Two faces of one cube cell meeting at the edge 0-1 at 90 degrees: the edge is kept.
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let m = mesh(p, vec![[0, 1, 2], [1, 0, 3]], vec![7, 7]);
        assert_eq!(cell_edges(&m).len(), 5);
    }

    #[test]
    fn no_cells_means_every_triangle_is_its_own() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let m = mesh(p, vec![[0, 1, 2], [0, 2, 3]], vec![]);
        assert_eq!(cell_edges(&m).len(), 5);
        // A degenerate side (k, k) draws nothing, and an out-of-range index does not panic.
        let m = mesh(vec![[0.0; 3]; 2], vec![[0, 0, 1], [0, 1, 9]], vec![0, 0]);
        assert_eq!(cell_edges(&m), vec![[0, 1], [1, 9], [9, 0]]);
    }
}
