//! Contours: a data set, the name of one of its point scalars and iso-values in; the contour
//! [`Mesh`] out — isosurface triangles of its 3-D cells, iso-line segments of its 2-D cells and
//! iso-points of its 1-D cells, each with the cell it came from and every point array
//! interpolated onto the new points (what vtkContourFilter gives).
//!
//! # The rule
//! A corner is *inside* when its value is `> iso` (marching cubes' convention). A contour point
//! is made once per crossed edge (shared by every cell around that edge), at
//! `p0 + t (p1 - p0)`, `t = (iso - f0) / (f1 - f0)`, `p0` the end with the smaller point id;
//! point arrays are interpolated with the same `t`. Values are taken one after the other, each
//! contoured over all cells in cell order (points are not shared between values). Cells with a
//! non-finite corner value are skipped.
//! - Structured 3-D blocks, and hexahedra (higher-order ones by their corners) and voxels of
//!   unstructured grids: marching cubes with the tables of [`crate::generate::marching_cubes`]
//!   (its corner and edge numbering is VTK's hexahedron's). A cell whose corners `p1 - p0`,
//!   `p3 - p0`, `p4 - p0` form a left-handed frame has its triangles reversed, so that every
//!   triangle's normal `(B - A) x (C - A)` points from inside to outside. The contour points are VTK's (the same edge crossings); where a cube's
//!   surface is a loop of four or more points the triangles may differ from VTK's own table.
//! - Tetrahedra (and quadratic / Lagrange / Bézier ones by their corners): marching tetrahedra —
//!   one triangle, or a quad as two triangles, wound from inside to outside. This is exactly
//!   the surface VTK's vtkTetra gives.
//! - Every other 3-D cell (wedge, pyramid, prisms, polyhedron, higher-order ones by corners):
//!   split into tetrahedra around its centroid (the mean of its corners, its value the mean of
//!   theirs), over its faces fanned from their smallest point id — so two cells sharing a face
//!   split it alike and the surface has no cracks between them — then marching tetrahedra.
//!   (Between a hexahedron and a cell of another type sharing a quad face the two rules can
//!   leave a hairline gap where the contour crosses the face.)
//! - 2-D cells (and structured 2-D sheets): the triangles the geometry stage draws them as,
//!   each crossed by at most one segment. 1-D cells: a point on each crossed segment. Vertices
//!   give nothing.

use super::volume::{self, CellFaces, Volume};
use crate::dataset::{CellType, DataSet};
use crate::generate::marching_cubes::{CORNERS, EDGES, TRI_TABLE};
use crate::math::{cross, dot, sub, Vec3};
use crate::mesh::{ArrayKind, DataArray, ReadStats, SourceSummary};
use crate::Mesh;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Why a contour could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ContourError {
    /// The data set has no point array of that name.
    #[error("no point array named {name:?} (point arrays: {available})")]
    NoSuchArray {
        /// The name asked for.
        name: String,
        /// The point arrays it has, quoted, comma-separated (`none` when there are none).
        available: String,
    },
    /// The array is not a one-component scalar.
    #[error("point array {name:?} has {components} components; a contour needs a scalar (1)")]
    NotScalar {
        /// The array.
        name: String,
        /// Its components.
        components: usize,
    },
    /// The array does not have one value per point.
    #[error("point array {name:?} has {tuples} values for {points} points")]
    WrongLength {
        /// The array.
        name: String,
        /// Its tuples.
        tuples: usize,
        /// The data set's points.
        points: usize,
    },
    /// No iso-value was given.
    #[error("no contour values given")]
    NoValues,
    /// An iso-value is NaN or infinite.
    #[error("contour value {0} is not a finite number")]
    NonFiniteValue(f64),
    /// More contour points than `u32` indices can name.
    #[error("the contour has more points than 32-bit indices can name")]
    TooLarge,
}

/// A fast hasher for the edge keys (two point ids; no untrusted peer to defend against, the
/// keys are ids the data set already bounds).
#[derive(Default)]
struct EdgeHasher(u64);

impl Hasher for EdgeHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(26) ^ v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

type EdgeMap = HashMap<(u64, u64), u32, BuildHasherDefault<EdgeHasher>>;

/// A point of the input or a cell's centroid, by id: ids `>= n_points` are centroids.
type Node = u64;

/// The contour being built.
struct Builder<'a> {
    set: &'a DataSet,
    scalar: &'a crate::mesh::Values,
    n_points: u64,
    /// Centroids: their cell's corner point ids (`centroid_corners[k]` for node
    /// `n_points + k`), in corner order.
    centroid_corners: Vec<Vec<u32>>,
    centroid_pos: Vec<Vec3>,
    centroid_value: Vec<f64>,
    /// Per contour point: the edge (lower node, upper node) and `t`.
    sources: Vec<(Node, Node, f64)>,
    positions: Vec<Vec3>,
    edges: EdgeMap,
    triangles: Vec<[u32; 3]>,
    triangle_cells: Vec<u32>,
    lines: Vec<[u32; 2]>,
    line_cells: Vec<u32>,
    vertices: Vec<u32>,
    vertex_cells: Vec<u32>,
    too_large: bool,
}

impl<'a> Builder<'a> {
    fn pos(&self, n: Node) -> Vec3 {
        if n < self.n_points {
            self.set.points.get(n as usize)
        } else {
            self.centroid_pos[(n - self.n_points) as usize]
        }
    }

    fn value(&self, n: Node) -> f64 {
        if n < self.n_points {
            self.scalar.get(n as usize)
        } else {
            self.centroid_value[(n - self.n_points) as usize]
        }
    }

    /// The contour point on edge (a, b) for `iso` (made once per edge and value).
    fn point_on(&mut self, a: Node, b: Node, iso: f64) -> u32 {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        if let Some(&i) = self.edges.get(&(lo, hi)) {
            return i;
        }
        let (f0, f1) = (self.value(lo), self.value(hi));
        let t = (iso - f0) / (f1 - f0);
        let (p0, p1) = (self.pos(lo), self.pos(hi));
        let p = [
            p0[0] + t * (p1[0] - p0[0]),
            p0[1] + t * (p1[1] - p0[1]),
            p0[2] + t * (p1[2] - p0[2]),
        ];
        let index = self.positions.len();
        if index >= u32::MAX as usize {
            self.too_large = true;
            return 0;
        }
        self.positions.push(p);
        self.sources.push((lo, hi, t));
        self.edges.insert((lo, hi), index as u32);
        index as u32
    }

    /// Pushes triangle (a, b, c) wound so that its normal points along `outward`.
    fn oriented_triangle(&mut self, t: [u32; 3], outward: Vec3, cell: u32) {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let t = if dot(n, outward) < 0.0 {
            [t[0], t[2], t[1]]
        } else {
            t
        };
        self.triangles.push(t);
        self.triangle_cells.push(cell);
    }

    /// Marching tetrahedra on nodes `q` (any order).
    fn tetra(&mut self, q: [Node; 4], iso: f64, cell: u32) {
        let f = q.map(|n| self.value(n));
        let inside: Vec<usize> = (0..4).filter(|&k| f[k] > iso).collect();
        let outside: Vec<usize> = (0..4).filter(|&k| f[k] <= iso).collect();
        match inside.len() {
            1 | 3 => {
                // One corner alone on its side: a triangle on its three edges.
                let (lone, others) = if inside.len() == 1 {
                    (inside[0], outside)
                } else {
                    (outside[0], inside.clone())
                };
                let pts = [
                    self.point_on(q[lone], q[others[0]], iso),
                    self.point_on(q[lone], q[others[1]], iso),
                    self.point_on(q[lone], q[others[2]], iso),
                ];
                let (i, o) = if inside.len() == 1 {
                    (lone, others[0])
                } else {
                    (others[0], lone)
                };
                let outward = sub(self.pos(q[o]), self.pos(q[i]));
                self.oriented_triangle(pts, outward, cell);
            }
            2 => {
                // A quad on the four edges between the two pairs, in cyclic order.
                let (i0, i1, o0, o1) = (inside[0], inside[1], outside[0], outside[1]);
                let quad = [
                    self.point_on(q[i0], q[o0], iso),
                    self.point_on(q[i0], q[o1], iso),
                    self.point_on(q[i1], q[o1], iso),
                    self.point_on(q[i1], q[o0], iso),
                ];
                let outward = sub(self.pos(q[o0]), self.pos(q[i0]));
                self.oriented_triangle([quad[0], quad[1], quad[2]], outward, cell);
                self.oriented_triangle([quad[0], quad[2], quad[3]], outward, cell);
            }
            _ => {}
        }
    }

    /// Marching cubes on eight points in VTK hexahedron order.
    fn cube(&mut self, corners: [u32; 8], iso: f64, cell: u32) {
        let f = corners.map(|p| self.scalar.get(p as usize));
        let mut case = 0usize;
        for (bit, &v) in f.iter().enumerate() {
            if v > iso {
                case |= 1 << bit;
            }
        }
        if case == 0 || case == 255 {
            return;
        }
        let p = corners.map(|c| self.set.points.get(c as usize));
        let handed = dot(cross(sub(p[1], p[0]), sub(p[3], p[0])), sub(p[4], p[0]));
        let mut v = [u32::MAX; 12];
        for t in TRI_TABLE[case].chunks_exact(3) {
            if t[0] < 0 {
                break;
            }
            let mut tri = [0u32; 3];
            for (slot, &e) in tri.iter_mut().zip(t) {
                let e = e as usize;
                if v[e] == u32::MAX {
                    let [a, b] = EDGES[e];
                    v[e] = self.point_on(corners[a] as Node, corners[b] as Node, iso);
                }
                *slot = v[e];
            }
            if handed < 0.0 {
                tri.swap(1, 2);
            }
            self.triangles.push(tri);
            self.triangle_cells.push(cell);
        }
    }

    /// A 3-D cell other than a tetrahedron or a hexahedron: tetrahedra around its centroid.
    fn centroid_split(&mut self, faces: CellFaces, iso: f64, cell: u32) {
        let mut corners: Vec<u32> = Vec::new();
        let mut buf = Vec::new();
        for k in 0..faces.len() {
            buf.clear();
            faces.face_into(k, &mut buf);
            for &p in &buf {
                if !corners.contains(&p) {
                    corners.push(p);
                }
            }
        }
        if corners
            .iter()
            .any(|&p| !self.scalar.get(p as usize).is_finite())
        {
            return;
        }
        let count = corners.len() as f64;
        let mut c = [0.0; 3];
        let mut value = 0.0;
        for &p in &corners {
            let q = self.set.points.get(p as usize);
            c = [c[0] + q[0], c[1] + q[1], c[2] + q[2]];
            value += self.scalar.get(p as usize);
        }
        let (lo, hi) = corners
            .iter()
            .map(|&p| self.scalar.get(p as usize))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
        if !(lo <= iso && iso < hi) {
            return; // every corner on one side: nothing crosses
        }
        let centroid = self.n_points + self.centroid_pos.len() as u64;
        self.centroid_pos
            .push([c[0] / count, c[1] / count, c[2] / count]);
        self.centroid_value.push(value / count);
        self.centroid_corners.push(corners);
        for k in 0..faces.len() {
            buf.clear();
            faces.face_into(k, &mut buf);
            volume::rotate_to_min(&mut buf);
            for w in buf[1..].windows(2) {
                self.tetra(
                    [centroid, buf[0] as Node, w[0] as Node, w[1] as Node],
                    iso,
                    cell,
                );
            }
        }
    }

    /// Iso-line segment of one triangle of a 2-D cell.
    fn triangle_segment(&mut self, t: [u32; 3], iso: f64, cell: u32) {
        let f = t.map(|p| self.scalar.get(p as usize));
        if f.iter().any(|v| !v.is_finite()) {
            return;
        }
        let mut ends = Vec::with_capacity(2);
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            if (f[a] > iso) != (f[b] > iso) {
                ends.push(self.point_on(t[a] as Node, t[b] as Node, iso));
            }
        }
        if let [a, b] = ends[..] {
            self.lines.push([a, b]);
            self.line_cells.push(cell);
        }
    }

    /// Iso-point of one segment of a 1-D cell.
    fn segment_point(&mut self, a: u32, b: u32, iso: f64, cell: u32) {
        let (fa, fb) = (self.scalar.get(a as usize), self.scalar.get(b as usize));
        if fa.is_finite() && fb.is_finite() && (fa > iso) != (fb > iso) {
            let p = self.point_on(a as Node, b as Node, iso);
            self.vertices.push(p);
            self.vertex_cells.push(cell);
        }
    }

    fn finite(&self, pts: &[u32]) -> bool {
        pts.iter().all(|&p| self.scalar.get(p as usize).is_finite())
    }

    /// One explicit cell for one value (`scratch` holds a 2-D cell's triangles).
    fn explicit_cell(&mut self, c: usize, iso: f64, scratch: &mut super::Primitives) {
        let set = self.set;
        let pts = set.cells.cell(c);
        if pts.iter().any(|&p| p as usize >= set.points.len()) {
            return;
        }
        let cell = c as u32;
        let ty = set.cells.cell_type(c);
        match volume::cell_faces(set, c) {
            Volume::Faces(faces) => match volume::face_table(ty) {
                Some((_, 4)) => {
                    if self.finite(&pts[..4]) {
                        let q = [pts[0], pts[1], pts[2], pts[3]].map(|p| p as Node);
                        self.tetra(q, iso, cell);
                    }
                }
                Some((_, 8)) => {
                    let v: [u32; 8] = if ty == CellType::VOXEL {
                        [
                            pts[0], pts[1], pts[3], pts[2], pts[4], pts[5], pts[7], pts[6],
                        ]
                    } else {
                        std::array::from_fn(|k| pts[k])
                    };
                    if self.finite(&v) {
                        self.cube(v, iso, cell);
                    }
                }
                _ => self.centroid_split(faces, iso, cell),
            },
            Volume::Invalid => {}
            Volume::NotVolume => {
                // 2-D and 1-D cells: contoured over what they are drawn as.
                scratch.triangles.clear();
                scratch.triangle_cells.clear();
                scratch.lines.clear();
                scratch.line_cells.clear();
                if !super::cell_primitives(&set.points, ty, pts, cell, scratch) {
                    return;
                }
                for i in 0..scratch.triangles.len() {
                    self.triangle_segment(scratch.triangles[i], iso, cell);
                }
                for i in 0..scratch.lines.len() {
                    let l = scratch.lines[i];
                    self.segment_point(l[0], l[1], iso, cell);
                }
            }
        }
    }

    /// A structured data set for one value.
    fn structured(&mut self, iso: f64) {
        let set = self.set;
        let d = set.dims;
        let used = d.iter().filter(|&&n| n > 1).count();
        let point = |i: usize, j: usize, k: usize| (i + d[0] * (j + d[1] * k)) as u32;
        if used == 3 {
            let mut cell = 0u32;
            for k in 0..d[2] - 1 {
                for j in 0..d[1] - 1 {
                    for i in 0..d[0] - 1 {
                        let corners = CORNERS.map(|o| point(i + o[0], j + o[1], k + o[2]));
                        if self.finite(&corners) {
                            self.cube(corners, iso, cell);
                        }
                        cell += 1;
                    }
                }
            }
            return;
        }
        let mut prims = super::Primitives::default();
        super::structured::structured_primitives(set, &mut prims);
        for (t, &c) in prims.triangles.iter().zip(&prims.triangle_cells) {
            self.triangle_segment(*t, iso, c);
        }
        for (l, &c) in prims.lines.iter().zip(&prims.line_cells) {
            self.segment_point(l[0], l[1], iso, c);
        }
    }

    /// The value of `array` (component `k`) at node `n`.
    fn array_at(&self, a: &DataArray, k: usize, n: Node) -> f64 {
        if n < self.n_points {
            a.values.get(n as usize * a.components + k)
        } else {
            let corners = &self.centroid_corners[(n - self.n_points) as usize];
            let mut s = 0.0;
            for &p in corners {
                s += a.values.get(p as usize * a.components + k);
            }
            s / corners.len() as f64
        }
    }
}

/// The contour of one data set's point scalar `array` at each of `values` (see the module).
pub fn contour(set: &DataSet, array: &str, values: &[f64]) -> Result<Mesh, ContourError> {
    let n = set.points.len();
    let Some(scalar) = set.point_arrays.iter().find(|a| a.name == array) else {
        let names: Vec<String> = set
            .point_arrays
            .iter()
            .map(|a| format!("{:?}", a.name))
            .collect();
        return Err(ContourError::NoSuchArray {
            name: array.to_string(),
            available: if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            },
        });
    };
    if scalar.components != 1 {
        return Err(ContourError::NotScalar {
            name: array.to_string(),
            components: scalar.components,
        });
    }
    if scalar.values.len() != n {
        return Err(ContourError::WrongLength {
            name: array.to_string(),
            tuples: scalar.tuples(),
            points: n,
        });
    }
    if values.is_empty() {
        return Err(ContourError::NoValues);
    }
    if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
        return Err(ContourError::NonFiniteValue(v));
    }
    let mut b = Builder {
        set,
        scalar: &scalar.values,
        n_points: n as u64,
        centroid_corners: Vec::new(),
        centroid_pos: Vec::new(),
        centroid_value: Vec::new(),
        sources: Vec::new(),
        positions: Vec::new(),
        edges: EdgeMap::default(),
        triangles: Vec::new(),
        triangle_cells: Vec::new(),
        lines: Vec::new(),
        line_cells: Vec::new(),
        vertices: Vec::new(),
        vertex_cells: Vec::new(),
        too_large: false,
    };
    let structured_ok = set.kind.is_structured()
        && set.dims[0]
            .checked_mul(set.dims[1])
            .and_then(|m| m.checked_mul(set.dims[2]))
            == Some(n)
        && n > 0;
    let mut scratch = super::Primitives::default();
    for &iso in values {
        b.edges.clear();
        if set.kind.is_structured() {
            if structured_ok {
                b.structured(iso);
            }
        } else {
            for c in 0..set.cells.len() {
                b.explicit_cell(c, iso, &mut scratch);
            }
        }
        if b.too_large {
            return Err(ContourError::TooLarge);
        }
    }
    // Every point array, interpolated along the contour points' edges.
    let point_arrays: Vec<DataArray> = set
        .point_arrays
        .iter()
        .filter(|a| a.components > 0 && a.values.len() == n * a.components)
        .map(|a| {
            let mut values = Vec::with_capacity(b.sources.len() * a.components);
            for &(lo, hi, t) in &b.sources {
                for k in 0..a.components {
                    let (v0, v1) = (b.array_at(a, k, lo), b.array_at(a, k, hi));
                    values.push(v0 + t * (v1 - v0));
                }
            }
            DataArray {
                name: a.name.clone(),
                kind: a.kind,
                data_type: if a.data_type.is_float() {
                    a.data_type
                } else {
                    crate::mesh::ScalarType::F64
                },
                components: a.components,
                values: values.into(),
            }
        })
        // Interpolated normals are not the contour's normals: keep them as plain vectors.
        .map(|mut a| {
            if a.kind == ArrayKind::Normals {
                a.kind = ArrayKind::Vectors;
            }
            a
        })
        .collect();
    let source = SourceSummary {
        dataset_kind: set.kind,
        blocks: 1,
        cell_types: set.cells.count_by_type(),
    };
    Ok(Mesh {
        format: format!("contour of {array} ({})", set.format),
        positions: b.positions.into(),
        triangles: b.triangles,
        point_arrays,
        cell_arrays: set.cell_arrays.clone(),
        field_arrays: set.field_arrays.clone(),
        triangle_cells: b.triangle_cells,
        lines: b.lines,
        line_cells: b.line_cells,
        vertices: b.vertices,
        vertex_cells: b.vertex_cells,
        stats: ReadStats::default(),
        source,
    })
}

/// The contour of every data set of a file (blocks appended, as [`super::mesh_from_datasets`]
/// appends them). Every block must have the array.
pub fn contour_datasets(
    sets: &[DataSet],
    array: &str,
    values: &[f64],
) -> Result<Mesh, ContourError> {
    let meshes = sets
        .iter()
        .map(|s| contour(s, array, values))
        .collect::<Result<Vec<Mesh>, ContourError>>()?;
    let n = meshes.len();
    let mut mesh = if n == 1 {
        meshes.into_iter().next().unwrap_or_default()
    } else {
        super::append_meshes(meshes)
    };
    mesh.source.blocks = n;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Cells, DataSetKind};
    use crate::mesh::ScalarType;

    fn scalar(name: &str, values: Vec<f64>) -> DataArray {
        DataArray {
            name: name.into(),
            kind: ArrayKind::Scalars,
            data_type: ScalarType::F64,
            components: 1,
            values: values.into(),
        }
    }

    /// One tetra with corner 0 inside: one triangle through the midpoints of its three edges,
    /// wound towards the outside (away from corner 0).
    #[test]
    fn one_tetra_one_triangle() {
        let mut cells = Cells::new();
        cells.push(CellType::TETRA, &[0, 1, 2, 3]);
        let set = DataSet {
            kind: DataSetKind::UnstructuredGrid,
            points: vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.0, 0.0, 2.0],
            ]
            .into(),
            cells,
            point_arrays: vec![scalar("s", vec![1.0, 0.0, 0.0, 0.0])],
            ..DataSet::default()
        };
        let m = contour(&set, "s", &[0.5]).unwrap();
        assert_eq!(m.triangles.len(), 1);
        let mut pos = m.positions.to_f64_vec();
        pos.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(pos, vec![[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
        let [a, b, c] = m.triangles[0].map(|i| m.positions.get(i as usize));
        let n = cross(sub(b, a), sub(c, a));
        assert!(dot(n, [1.0, 1.0, 1.0]) > 0.0, "normal {n:?} points inward");
        assert_eq!(m.point_arrays[0].values, vec![0.5; 3]);
        assert_eq!(m.triangle_cells, vec![0]);
    }

    /// A 3x3x3 image, 0 at its centre and 1 elsewhere, contoured at 0.5: the centre is the one
    /// point not inside (not > 0.5), so the surface is an octahedron of 8 triangles through the
    /// 6 midpoints of the axis edges, its normals pointing to the centre (inside to outside).
    #[test]
    fn structured_octahedron() {
        let mut points = Vec::new();
        let mut s = Vec::new();
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    let p = [i as f64 - 1.0, j as f64 - 1.0, k as f64 - 1.0];
                    s.push(if p == [0.0; 3] { 0.0 } else { 1.0 });
                    points.push(p);
                }
            }
        }
        let set = DataSet {
            kind: DataSetKind::ImageData,
            points: points.into(),
            dims: [3, 3, 3],
            point_arrays: vec![scalar("d", s)],
            ..DataSet::default()
        };
        let m = contour(&set, "d", &[0.5]).unwrap();
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.triangles.len(), 8);
        // Closed: every edge used twice, once each way.
        let mut e: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *e.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        assert_eq!(e.len(), 12);
        assert!(e.values().all(|&v| v == 0));
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions.get(i as usize));
            let n = cross(sub(b, a), sub(c, a));
            assert!(dot(n, a) < 0.0);
        }
    }

    #[test]
    fn errors_name_the_problem() {
        let set = DataSet::default();
        assert!(matches!(
            contour(&set, "x", &[1.0]),
            Err(ContourError::NoSuchArray { .. })
        ));
        let set = DataSet {
            points: vec![[0.0; 3]; 2].into(),
            point_arrays: vec![scalar("s", vec![1.0])],
            ..DataSet::default()
        };
        assert!(matches!(
            contour(&set, "s", &[1.0]),
            Err(ContourError::WrongLength { .. })
        ));
        let set = DataSet {
            points: vec![[0.0; 3]; 1].into(),
            point_arrays: vec![scalar("s", vec![1.0])],
            ..DataSet::default()
        };
        assert_eq!(contour(&set, "s", &[]), Err(ContourError::NoValues));
        assert!(matches!(
            contour(&set, "s", &[f64::NAN]),
            Err(ContourError::NonFiniteValue(_))
        ));
    }

    /// A 2-D image (3 x 3 x 1) of the field x, contoured at 0.5: iso-line segments on x = 0.5
    /// (two per quad, one per drawn triangle crossed), joined end to end: 3 points.
    #[test]
    fn sheets_give_iso_lines() {
        let mut points = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                points.push([i as f64, j as f64, 0.0]);
            }
        }
        let s: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let set = DataSet {
            kind: DataSetKind::ImageData,
            points: points.into(),
            dims: [3, 3, 1],
            point_arrays: vec![scalar("x", s)],
            ..DataSet::default()
        };
        let m = contour(&set, "x", &[0.5]).unwrap();
        assert!(m.triangles.is_empty());
        assert!(m.positions.iter().all(|p| p[0] == 0.5));
        // The quads' diagonals (p(u,v) to p(u+1,v+1)) are crossed too: points at y = 0, 0.5,
        // 1, 1.5, 2, and four segments.
        let mut ys: Vec<f64> = m.positions.iter().map(|p| p[1]).collect();
        ys.sort_by(f64::total_cmp);
        assert_eq!(ys, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(m.lines.len(), 4);
        assert_eq!(m.line_cells, vec![0, 0, 2, 2]);
    }

    /// A wedge split around its centroid: the contour of a linear field is the plane, whatever
    /// the split (every contour point lies on x = 0.25 and the pieces cover the section).
    #[test]
    fn wedge_contour_of_a_linear_field_is_planar() {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let s: Vec<f64> = pts.iter().map(|p| p[0]).collect();
        let mut cells = Cells::new();
        cells.push(CellType::WEDGE, &[0, 1, 2, 3, 4, 5]);
        let set = DataSet {
            kind: DataSetKind::UnstructuredGrid,
            points: pts.into(),
            cells,
            point_arrays: vec![scalar("x", s)],
            ..DataSet::default()
        };
        let m = contour(&set, "x", &[0.25]).unwrap();
        assert!(!m.triangles.is_empty());
        assert!(m.positions.iter().all(|p| (p[0] - 0.25).abs() < 1e-15));
        // Area of the section x = 0.25 of the wedge: y in [0, 0.75], z in [0, 1]: 0.75.
        let area: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions.get(i as usize));
                let n = cross(sub(b, a), sub(c, a));
                dot(n, n).sqrt() / 2.0
            })
            .sum();
        assert!((area - 0.75).abs() < 1e-12, "{area}");
    }
}
