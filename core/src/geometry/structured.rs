//! Structured data: a lattice's `dims` in (points `i` fastest, then `j`, then `k`); what
//! vtkGeometryFilter draws of it out — the outer surface of a 3-D block, the sheet of a 2-D one,
//! the polyline of a 1-D one, the point of a single point — each with its lattice cell.
//!
//! # The rule (VTK 9.7's vtkGeometryFilter, which hands 3-D blocks to vtkDataSetSurfaceFilter;
//! checked point for point by `core/tests/geometry_vtk.rs`)
//! - **3-D** (three dims > 1): six boundary sheets, in the order (normal axis `a`, side, `b`, `c`):
//!   `(x, min, y, z)`, `(x, max, z, y)`, `(y, min, z, x)`, `(y, max, x, z)`, `(z, min, x, y)`,
//!   `(z, max, y, x)`. Each sheet's quads run `c` slowest, `b` fastest; the quad at `(b, c)` is
//!   `p(b, c), p(b, c+1), p(b+1, c+1), p(b+1, c)` (it starts at its smallest point id), drawn as
//!   its fan (two triangles, diagonal `p(b, c)`–`p(b+1, c+1)`; a concave quad is ear-clipped,
//!   as every polygon is). Its cell is the lattice cell behind it.
//! - **2-D** (two dims > 1, axes `u < v`): quads in cell order (`u` fastest), the quad at
//!   `(u, v)` being `p(u, v), p(u+1, v), p(u+1, v+1), p(u, v+1)`.
//! - **1-D**: segments `(p_k, p_k+1)`, cell `k`. **0-D** (a single point): one vertex.
//! - A lattice whose point count is not `dims[0] · dims[1] · dims[2]` draws nothing (counted in
//!   [`crate::mesh::ReadStats::ignored_cells`]).

use super::Primitives;
use crate::dataset::DataSet;

/// The six boundary sheets: (normal axis, max side, b axis, c axis).
const SHEETS: [(usize, bool, usize, usize); 6] = [
    (0, false, 1, 2),
    (0, true, 2, 1),
    (1, false, 2, 0),
    (1, true, 0, 2),
    (2, false, 0, 1),
    (2, true, 1, 0),
];

/// The primitives of a structured data set, appended to `out`.
pub(crate) fn structured_primitives(set: &DataSet, out: &mut Primitives) {
    let d = set.dims;
    let expected = d[0].checked_mul(d[1]).and_then(|n| n.checked_mul(d[2]));
    if expected != Some(set.points.len()) || set.points.is_empty() {
        out.stats.ignored_cells += 1;
        return;
    }
    let used: Vec<usize> = (0..3).filter(|&a| d[a] > 1).collect();
    let point = |ijk: [usize; 3]| (ijk[0] + d[0] * (ijk[1] + d[1] * ijk[2])) as u32;
    // Cells per axis (a flat axis counts one layer of cells).
    let nc = d.map(|n| n.saturating_sub(1).max(1));
    let cell = |ijk: [usize; 3]| (ijk[0] + nc[0] * (ijk[1] + nc[1] * ijk[2])) as u32;
    match used.len() {
        0 => {
            out.vertices.push(0);
            out.vertex_cells.push(0);
        }
        1 => {
            let a = used[0];
            for k in 0..d[a] - 1 {
                let mut p = [0; 3];
                p[a] = k;
                let p0 = point(p);
                p[a] = k + 1;
                out.lines.push([p0, point(p)]);
                out.line_cells.push(k as u32);
            }
        }
        2 => {
            let (u, v) = (used[0], used[1]);
            for jv in 0..d[v] - 1 {
                for iu in 0..d[u] - 1 {
                    let at = |du: usize, dv: usize| {
                        let mut p = [0; 3];
                        p[u] = iu + du;
                        p[v] = jv + dv;
                        point(p)
                    };
                    let mut c = [0; 3];
                    c[u] = iu;
                    c[v] = jv;
                    let quad = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)];
                    out.face(&set.points, &quad, cell(c));
                }
            }
        }
        _ => {
            for (a, max, b, c) in SHEETS {
                let side = if max { d[a] - 1 } else { 0 };
                let cell_side = if max { d[a] - 2 } else { 0 };
                for ic in 0..d[c] - 1 {
                    for ib in 0..d[b] - 1 {
                        let at = |db: usize, dc: usize| {
                            let mut p = [0; 3];
                            p[a] = side;
                            p[b] = ib + db;
                            p[c] = ic + dc;
                            point(p)
                        };
                        let mut cc = [0; 3];
                        cc[a] = cell_side;
                        cc[b] = ib;
                        cc[c] = ic;
                        let quad = [at(0, 0), at(0, 1), at(1, 1), at(1, 0)];
                        out.face(&set.points, &quad, cell(cc));
                        out.stats.exterior_faces += 1;
                    }
                }
            }
            // Lattice faces between two cells, per normal axis.
            out.stats.interior_faces += (0..3)
                .map(|a| {
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    (d[a] - 2) * (d[b] - 1) * (d[c] - 1)
                })
                .sum::<usize>();
        }
    }
}
