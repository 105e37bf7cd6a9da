//! DataSet: what a mesh file holds, as the file gives it — points, cells by VTK type (or a
//! structured block), point / cell / field data — before the geometry stage decides what is drawn.
//!
//! Readers produce [`DataSet`]s and never triangulate or drop cells; [`crate::geometry`] turns
//! them into a drawable [`crate::Mesh`]. Cell order is the file's order (VTK's order for legacy
//! POLYDATA: vertices, lines, polygons, strips), because input order decides depth ties.

use crate::mesh::{Coords, DataArray};
use std::collections::{BTreeMap, TryReserveError};

/// A VTK cell type code (`vtkCellType.h`); unknown codes are kept and reported, not drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CellType(pub u8);

#[allow(missing_docs)] // VTK's own names (vtkCellType.h)
impl CellType {
    pub const EMPTY: CellType = CellType(0);
    pub const VERTEX: CellType = CellType(1);
    pub const POLY_VERTEX: CellType = CellType(2);
    pub const LINE: CellType = CellType(3);
    pub const POLY_LINE: CellType = CellType(4);
    pub const TRIANGLE: CellType = CellType(5);
    pub const TRIANGLE_STRIP: CellType = CellType(6);
    pub const POLYGON: CellType = CellType(7);
    pub const PIXEL: CellType = CellType(8);
    pub const QUAD: CellType = CellType(9);
    pub const TETRA: CellType = CellType(10);
    pub const VOXEL: CellType = CellType(11);
    pub const HEXAHEDRON: CellType = CellType(12);
    pub const WEDGE: CellType = CellType(13);
    pub const PYRAMID: CellType = CellType(14);
    pub const PENTAGONAL_PRISM: CellType = CellType(15);
    pub const HEXAGONAL_PRISM: CellType = CellType(16);
    pub const QUADRATIC_EDGE: CellType = CellType(21);
    pub const QUADRATIC_TRIANGLE: CellType = CellType(22);
    pub const QUADRATIC_QUAD: CellType = CellType(23);
    pub const QUADRATIC_TETRA: CellType = CellType(24);
    pub const QUADRATIC_HEXAHEDRON: CellType = CellType(25);
    pub const QUADRATIC_WEDGE: CellType = CellType(26);
    pub const QUADRATIC_PYRAMID: CellType = CellType(27);
    pub const BIQUADRATIC_QUAD: CellType = CellType(28);
    pub const TRIQUADRATIC_HEXAHEDRON: CellType = CellType(29);
    pub const QUADRATIC_LINEAR_QUAD: CellType = CellType(30);
    pub const QUADRATIC_LINEAR_WEDGE: CellType = CellType(31);
    pub const BIQUADRATIC_QUADRATIC_WEDGE: CellType = CellType(32);
    pub const BIQUADRATIC_QUADRATIC_HEXAHEDRON: CellType = CellType(33);
    pub const BIQUADRATIC_TRIANGLE: CellType = CellType(34);
    pub const CUBIC_LINE: CellType = CellType(35);
    pub const QUADRATIC_POLYGON: CellType = CellType(36);
    pub const TRIQUADRATIC_PYRAMID: CellType = CellType(37);
    pub const POLYHEDRON: CellType = CellType(42);
    pub const LAGRANGE_CURVE: CellType = CellType(68);
    pub const LAGRANGE_TRIANGLE: CellType = CellType(69);
    pub const LAGRANGE_QUADRILATERAL: CellType = CellType(70);
    pub const LAGRANGE_TETRAHEDRON: CellType = CellType(71);
    pub const LAGRANGE_HEXAHEDRON: CellType = CellType(72);
    pub const LAGRANGE_WEDGE: CellType = CellType(73);
    pub const LAGRANGE_PYRAMID: CellType = CellType(74);
    pub const BEZIER_CURVE: CellType = CellType(75);
    pub const BEZIER_TRIANGLE: CellType = CellType(76);
    pub const BEZIER_QUADRILATERAL: CellType = CellType(77);
    pub const BEZIER_TETRAHEDRON: CellType = CellType(78);
    pub const BEZIER_HEXAHEDRON: CellType = CellType(79);
    pub const BEZIER_WEDGE: CellType = CellType(80);
    pub const BEZIER_PYRAMID: CellType = CellType(81);
}

impl CellType {
    /// VTK's name for the type (`vtkCellTypes::GetClassNameFromTypeId` without the `vtk`).
    pub fn name(self) -> &'static str {
        match self.0 {
            0 => "Empty",
            1 => "Vertex",
            2 => "PolyVertex",
            3 => "Line",
            4 => "PolyLine",
            5 => "Triangle",
            6 => "TriangleStrip",
            7 => "Polygon",
            8 => "Pixel",
            9 => "Quad",
            10 => "Tetra",
            11 => "Voxel",
            12 => "Hexahedron",
            13 => "Wedge",
            14 => "Pyramid",
            15 => "PentagonalPrism",
            16 => "HexagonalPrism",
            21 => "QuadraticEdge",
            22 => "QuadraticTriangle",
            23 => "QuadraticQuad",
            24 => "QuadraticTetra",
            25 => "QuadraticHexahedron",
            26 => "QuadraticWedge",
            27 => "QuadraticPyramid",
            28 => "BiQuadraticQuad",
            29 => "TriQuadraticHexahedron",
            30 => "QuadraticLinearQuad",
            31 => "QuadraticLinearWedge",
            32 => "BiQuadraticQuadraticWedge",
            33 => "BiQuadraticQuadraticHexahedron",
            34 => "BiQuadraticTriangle",
            35 => "CubicLine",
            36 => "QuadraticPolygon",
            37 => "TriQuadraticPyramid",
            42 => "Polyhedron",
            68 => "LagrangeCurve",
            69 => "LagrangeTriangle",
            70 => "LagrangeQuadrilateral",
            71 => "LagrangeTetrahedron",
            72 => "LagrangeHexahedron",
            73 => "LagrangeWedge",
            74 => "LagrangePyramid",
            75 => "BezierCurve",
            76 => "BezierTriangle",
            77 => "BezierQuadrilateral",
            78 => "BezierTetrahedron",
            79 => "BezierHexahedron",
            80 => "BezierWedge",
            81 => "BezierPyramid",
            _ => "unknown cell type",
        }
    }
}

/// Explicit cells, in file order: cell `c` has type [`Cells::cell_type`]`(c)` and the point ids
/// [`Cells::cell`]`(c)`.
///
/// Stored compactly while every cell has one type and one size (the common case: a list of
/// triangles costs 12 bytes a cell, with no type byte and no offset per cell), and as types +
/// offsets + connectivity once a cell of another type or size is pushed. Which form a list
/// takes changes nothing a reader of it sees ([`Cells::uniform`] tells).
#[derive(Debug, Clone, Default)]
pub struct Cells {
    layout: Layout,
    /// The faces of each `POLYHEDRON` cell, by cell index: each face a list of point ids.
    pub polyhedron_faces: BTreeMap<usize, Vec<Vec<u32>>>,
}

/// How [`Cells`] holds its cells.
#[derive(Debug, Clone)]
enum Layout {
    /// No cell yet; room asked for by [`Cells::try_reserve`], as triples (so that a list of
    /// triangles uses it as it is, and any other list as the flat ids it converts to for free).
    Empty(Vec<[u32; 3]>),
    /// Every cell has type `ty` and three points.
    Threes { ty: CellType, cells: Vec<[u32; 3]> },
    /// Every cell has type `ty` and `size` points (not three): cell `c` is
    /// `ids[c * size..(c + 1) * size]`; `len` counts the cells (`size` may be 0).
    Uniform {
        ty: CellType,
        size: usize,
        len: usize,
        ids: Vec<u32>,
    },
    /// Any types and sizes: cell `c` is `ids[offsets[c]..offsets[c + 1]]`
    /// (`offsets.len() == types.len() + 1`, `offsets[0] == 0`, non-decreasing).
    Mixed {
        types: Vec<CellType>,
        offsets: Vec<usize>,
        ids: Vec<u32>,
    },
}

impl Default for Layout {
    fn default() -> Layout {
        Layout::Empty(Vec::new())
    }
}

/// Equal when they hold the same cells (types, point ids, polyhedron faces), whichever form.
impl PartialEq for Cells {
    fn eq(&self, other: &Cells) -> bool {
        self.len() == other.len()
            && self.polyhedron_faces == other.polyhedron_faces
            && (0..self.len())
                .all(|c| self.cell_type(c) == other.cell_type(c) && self.cell(c) == other.cell(c))
    }
}

impl Cells {
    /// No cells.
    pub fn new() -> Cells {
        Cells::default()
    }

    /// Cells that are all `TRIANGLE`s, from their corners (moved, not copied).
    pub fn from_triangles(triangles: Vec<[u32; 3]>) -> Cells {
        Cells {
            layout: Layout::Threes {
                ty: CellType::TRIANGLE,
                cells: triangles,
            },
            polyhedron_faces: BTreeMap::new(),
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        match &self.layout {
            Layout::Empty(_) => 0,
            Layout::Threes { cells, .. } => cells.len(),
            Layout::Uniform { len, .. } => *len,
            Layout::Mixed { types, .. } => types.len(),
        }
    }

    /// True when there are no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `Some((type, points per cell))` while every cell (and there is at least one) has that
    /// type and size: the compact form. `None` for no cells or mixed ones.
    pub fn uniform(&self) -> Option<(CellType, usize)> {
        match &self.layout {
            Layout::Threes { ty, cells } if !cells.is_empty() => Some((*ty, 3)),
            Layout::Uniform { ty, size, len, .. } if *len > 0 => Some((*ty, *size)),
            _ => None,
        }
    }

    /// Room for `cells` more cells of `ids` more point ids in all, or the allocator's refusal
    /// (for lists whose size comes from a file: an error, never an abort).
    pub fn try_reserve(&mut self, cells: usize, ids: usize) -> Result<(), TryReserveError> {
        match &mut self.layout {
            Layout::Empty(room) => room.try_reserve_exact(cells.max(ids.div_ceil(3))),
            Layout::Threes { cells: v, .. } => v.try_reserve_exact(cells.max(ids.div_ceil(3))),
            Layout::Uniform { ids: v, .. } => v.try_reserve_exact(ids),
            Layout::Mixed {
                types,
                offsets,
                ids: v,
            } => {
                types.try_reserve_exact(cells)?;
                offsets.try_reserve_exact(cells)?;
                v.try_reserve_exact(ids)
            }
        }
    }

    /// Appends one cell.
    ///
    /// # Panics
    /// When memory runs out (as `Vec::push`); readers use [`Cells::try_push`].
    pub fn push(&mut self, ty: CellType, points: &[u32]) {
        if let Err(e) = self.try_push(ty, points) {
            panic!("Cells::push: {e}");
        }
    }

    /// Appends one cell, or returns the allocator's refusal (nothing appended then). A cell of
    /// another type or size than a compact list's turns the list into the mixed form.
    pub fn try_push(&mut self, ty: CellType, points: &[u32]) -> Result<(), TryReserveError> {
        let n = points.len();
        if let Layout::Empty(room) = &mut self.layout {
            let room = std::mem::take(room);
            self.layout = if n == 3 {
                Layout::Threes { ty, cells: room }
            } else {
                Layout::Uniform {
                    ty,
                    size: n,
                    len: 0,
                    ids: room.into_flattened(),
                }
            };
        }
        let same = match &self.layout {
            Layout::Threes { ty: t, .. } => *t == ty && n == 3,
            Layout::Uniform { ty: t, size, .. } => *t == ty && *size == n,
            _ => true,
        };
        if !same {
            self.make_mixed()?;
        }
        match &mut self.layout {
            Layout::Empty(_) => unreachable!("set above"),
            Layout::Threes { cells, .. } => {
                cells.try_reserve(1)?;
                cells.push([points[0], points[1], points[2]]);
            }
            Layout::Uniform { len, ids, .. } => {
                ids.try_reserve(n)?;
                ids.extend_from_slice(points);
                *len += 1;
            }
            Layout::Mixed {
                types,
                offsets,
                ids,
            } => {
                types.try_reserve(1)?;
                offsets.try_reserve(1)?;
                ids.try_reserve(n)?;
                types.push(ty);
                ids.extend_from_slice(points);
                offsets.push(ids.len());
            }
        }
        Ok(())
    }

    /// Turns a compact list into the mixed form (types and offsets written out; the point ids
    /// move, they are not copied). On an allocation failure nothing changes.
    fn make_mixed(&mut self) -> Result<(), TryReserveError> {
        let (ty, size, len, cap) = match &self.layout {
            Layout::Empty(_) | Layout::Mixed { .. } => return Ok(()),
            Layout::Threes { ty, cells } => (*ty, 3, cells.len(), cells.capacity()),
            Layout::Uniform { ty, size, len, ids } => {
                (*ty, *size, *len, (ids.capacity() / size.max(&1)).max(*len))
            }
        };
        let mut types = Vec::new();
        types.try_reserve_exact(cap.max(len + 1))?;
        let mut offsets = Vec::new();
        offsets.try_reserve_exact(cap.max(len + 1) + 1)?;
        types.resize(len, ty);
        offsets.extend((0..=len).map(|c| c * size));
        let ids = match std::mem::take(&mut self.layout) {
            Layout::Threes { cells, .. } => cells.into_flattened(),
            Layout::Uniform { ids, .. } => ids,
            _ => unreachable!("matched above"),
        };
        self.layout = Layout::Mixed {
            types,
            offsets,
            ids,
        };
        Ok(())
    }

    /// Appends every cell of `other` (and its polyhedron faces) after these. An empty list
    /// takes `other` as it is (moved, not copied); otherwise `other`'s ids are copied once and
    /// `other` is dropped right after. On an allocation failure `self` may have turned mixed
    /// but holds the same cells.
    pub fn try_append(&mut self, other: Cells) -> Result<(), TryReserveError> {
        if other.is_empty() {
            return Ok(());
        }
        let base = self.len();
        if base == 0 {
            let faces = std::mem::take(&mut self.polyhedron_faces);
            *self = other;
            self.polyhedron_faces.extend(faces);
            return Ok(());
        }
        let Cells {
            layout,
            polyhedron_faces,
        } = other;
        match (&mut self.layout, layout) {
            (Layout::Threes { ty, cells }, Layout::Threes { ty: t, cells: more }) if *ty == t => {
                cells.try_reserve_exact(more.len())?;
                cells.extend_from_slice(&more);
            }
            (
                Layout::Uniform { ty, size, len, ids },
                Layout::Uniform {
                    ty: t,
                    size: s,
                    len: l,
                    ids: more,
                },
            ) if *ty == t && *size == s => {
                ids.try_reserve_exact(more.len())?;
                ids.extend_from_slice(&more);
                *len += l;
            }
            (_, layout) => {
                let other = Cells {
                    layout,
                    polyhedron_faces: BTreeMap::new(),
                };
                self.make_mixed()?;
                let Layout::Mixed {
                    types,
                    offsets,
                    ids,
                } = &mut self.layout
                else {
                    unreachable!("made mixed above");
                };
                let n = other.len();
                let more = other.connectivity();
                types.try_reserve_exact(n)?;
                offsets.try_reserve_exact(n)?;
                ids.try_reserve_exact(more.len())?;
                let start = ids.len();
                ids.extend_from_slice(more);
                for c in 0..n {
                    types.push(other.cell_type(c));
                    offsets.push(start + other.offset(c + 1));
                }
            }
        }
        self.polyhedron_faces
            .extend(polyhedron_faces.into_iter().map(|(c, f)| (base + c, f)));
        Ok(())
    }

    /// The type of cell `c` (`c < len()`).
    pub fn cell_type(&self, c: usize) -> CellType {
        match &self.layout {
            Layout::Empty(_) => panic!("cell {c} of an empty cell list"),
            Layout::Threes { ty, cells } => {
                assert!(c < cells.len(), "cell {c} of {}", cells.len());
                *ty
            }
            Layout::Uniform { ty, len, .. } => {
                assert!(c < *len, "cell {c} of {len}");
                *ty
            }
            Layout::Mixed { types, .. } => types[c],
        }
    }

    /// Every cell's type, in order.
    pub fn types(&self) -> impl ExactSizeIterator<Item = CellType> + '_ {
        (0..self.len()).map(|c| self.cell_type(c))
    }

    /// The point ids of cell `c`.
    pub fn cell(&self, c: usize) -> &[u32] {
        match &self.layout {
            Layout::Empty(_) => panic!("cell {c} of an empty cell list"),
            Layout::Threes { cells, .. } => &cells[c],
            Layout::Uniform { size, len, ids, .. } => {
                assert!(c < *len, "cell {c} of {len}");
                &ids[c * size..(c + 1) * size]
            }
            Layout::Mixed { offsets, ids, .. } => &ids[offsets[c]..offsets[c + 1]],
        }
    }

    /// Where cell `c`'s point ids start in [`Cells::connectivity`] (`c <= len()`: `offset(len())`
    /// is the end).
    pub fn offset(&self, c: usize) -> usize {
        match &self.layout {
            Layout::Empty(_) => 0,
            Layout::Threes { .. } => 3 * c,
            Layout::Uniform { size, .. } => c * size,
            Layout::Mixed { offsets, .. } => offsets[c],
        }
    }

    /// Every cell's point ids, cell after cell (indices into [`DataSet::points`]; readers check
    /// the range, a set built by hand may not).
    pub fn connectivity(&self) -> &[u32] {
        match &self.layout {
            Layout::Empty(_) => &[],
            Layout::Threes { cells, .. } => cells.as_flattened(),
            Layout::Uniform { ids, .. } | Layout::Mixed { ids, .. } => ids,
        }
    }

    /// The triangles themselves when every cell is a `TRIANGLE` (moved out, not copied: what
    /// the geometry stage draws as it is); the cells back otherwise.
    #[allow(clippy::result_large_err)] // the cells given back are the caller's own
    pub fn into_triangles(self) -> Result<Vec<[u32; 3]>, Cells> {
        match self.layout {
            Layout::Threes { ty, cells }
                if ty == CellType::TRIANGLE && self.polyhedron_faces.is_empty() =>
            {
                Ok(cells)
            }
            layout => Err(Cells { layout, ..self }),
        }
    }

    /// How many cells of each type, in type order.
    pub fn count_by_type(&self) -> Vec<(CellType, usize)> {
        if let Some((ty, _)) = self.uniform() {
            return vec![(ty, self.len())];
        }
        let mut m: BTreeMap<CellType, usize> = BTreeMap::new();
        for t in self.types() {
            *m.entry(t).or_default() += 1;
        }
        m.into_iter().collect()
    }
}

/// The kind of data set, as VTK names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DataSetKind {
    /// Points and cells of 0, 1 and 2 dimensions (`.vtp`, legacy POLYDATA, STL, PLY, OBJ).
    #[default]
    PolyData,
    /// Points and cells of any type (`.vtu`, legacy UNSTRUCTURED_GRID).
    UnstructuredGrid,
    /// A regular lattice: origin + spacing (`.vti`, legacy STRUCTURED_POINTS).
    ImageData,
    /// A lattice with one coordinate array per axis (`.vtr`, legacy RECTILINEAR_GRID).
    RectilinearGrid,
    /// A curvilinear lattice with explicit points (`.vts`, legacy STRUCTURED_GRID).
    StructuredGrid,
}

impl DataSetKind {
    /// VTK's class-style name (`PolyData`, `UnstructuredGrid`, ...).
    pub fn name(self) -> &'static str {
        match self {
            DataSetKind::PolyData => "PolyData",
            DataSetKind::UnstructuredGrid => "UnstructuredGrid",
            DataSetKind::ImageData => "ImageData",
            DataSetKind::RectilinearGrid => "RectilinearGrid",
            DataSetKind::StructuredGrid => "StructuredGrid",
        }
    }

    /// True for the three lattice kinds (their points come with [`DataSet::dims`]).
    pub fn is_structured(self) -> bool {
        matches!(
            self,
            DataSetKind::ImageData | DataSetKind::RectilinearGrid | DataSetKind::StructuredGrid
        )
    }
}

/// One data set as a file holds it (one block of a multiblock file, one piece of a parallel one).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DataSet {
    /// Where it came from, e.g. `VTK XML 1.0 UnstructuredGrid, appended, zlib` (for `meshshot info`).
    pub format: String,
    /// The VTK data set kind; a structured kind means [`DataSet::dims`] describes the cells.
    pub kind: DataSetKind,
    /// Every point; for structured kinds, `dims[0] * dims[1] * dims[2]` of them with `i` fastest,
    /// then `j`, then `k` (readers expand origin/spacing and coordinate arrays into points).
    /// Stored as `f32` when the file's points are `f32`.
    pub points: Coords,
    /// Points per axis of a structured kind (`[0, 0, 0]` otherwise). Cells are implicit: the
    /// lattice's hexahedra (3-D), quads (2-D) or segments (1-D), `i` fastest.
    pub dims: [usize; 3],
    /// Explicit cells (empty for structured kinds).
    pub cells: Cells,
    /// One tuple per point.
    pub point_arrays: Vec<DataArray>,
    /// One tuple per cell (explicit or implicit, in cell order).
    pub cell_arrays: Vec<DataArray>,
    /// Data-set-level arrays (any tuple count).
    pub field_arrays: Vec<DataArray>,
    /// A name for the block or piece (`.vtm` block name, piece file), empty when there is none.
    pub block_name: String,
}

impl DataSet {
    /// Number of cells, explicit or implicit.
    pub fn cell_count(&self) -> usize {
        if self.kind.is_structured() {
            let c = |n: usize| n.saturating_sub(1).max(if n == 0 { 0 } else { 1 });
            let [a, b, d] = self.dims;
            if a == 0 || b == 0 || d == 0 {
                return 0;
            }
            let used = self.dims.iter().filter(|&&n| n > 1).count();
            if used == 0 {
                return 1; // a single point: one vertex cell
            }
            c(a) * c(b) * c(d)
        } else {
            self.cells.len()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell as (type, points), through the accessors a reader of `Cells` uses.
    fn listed(c: &Cells) -> Vec<(CellType, Vec<u32>)> {
        (0..c.len())
            .map(|i| (c.cell_type(i), c.cell(i).to_vec()))
            .collect()
    }

    #[test]
    fn a_list_stays_compact_while_uniform_and_turns_mixed_on_another_push() {
        let mut c = Cells::new();
        assert_eq!((c.len(), c.uniform(), c.connectivity()), (0, None, &[][..]));
        c.push(CellType::TRIANGLE, &[0, 1, 2]);
        c.push(CellType::TRIANGLE, &[2, 1, 3]);
        assert_eq!(c.uniform(), Some((CellType::TRIANGLE, 3)));
        assert_eq!(c.connectivity(), [0, 1, 2, 2, 1, 3]);
        assert_eq!((c.offset(0), c.offset(1), c.offset(2)), (0, 3, 6));
        // Same size, another type: mixed.
        c.push(CellType::POLYGON, &[4, 5, 6]);
        assert_eq!(c.uniform(), None);
        // Another size.
        c.push(CellType::QUAD, &[0, 1, 2, 3]);
        c.push(CellType::VERTEX, &[7]);
        c.push(CellType::POLYGON, &[]);
        assert_eq!(c.len(), 6);
        assert_eq!(
            listed(&c),
            vec![
                (CellType::TRIANGLE, vec![0, 1, 2]),
                (CellType::TRIANGLE, vec![2, 1, 3]),
                (CellType::POLYGON, vec![4, 5, 6]),
                (CellType::QUAD, vec![0, 1, 2, 3]),
                (CellType::VERTEX, vec![7]),
                (CellType::POLYGON, vec![]),
            ]
        );
        assert_eq!(
            (0..=6).map(|i| c.offset(i)).collect::<Vec<_>>(),
            [0, 3, 6, 9, 13, 14, 14]
        );
        assert_eq!(c.connectivity(), [0, 1, 2, 2, 1, 3, 4, 5, 6, 0, 1, 2, 3, 7]);
        assert_eq!(
            c.count_by_type(),
            // In type order: VERTEX (1), TRIANGLE (5), POLYGON (7), QUAD (9).
            [
                (CellType::VERTEX, 1),
                (CellType::TRIANGLE, 2),
                (CellType::POLYGON, 2),
                (CellType::QUAD, 1)
            ]
        );
        // A mixed list is not handed out as triangles.
        assert!(c.into_triangles().is_err());
    }

    #[test]
    fn uniform_lists_of_other_sizes_and_empty_cells() {
        let mut c = Cells::new();
        c.try_reserve(2, 8).unwrap();
        c.push(CellType::TETRA, &[0, 1, 2, 3]);
        c.push(CellType::TETRA, &[1, 2, 3, 4]);
        assert_eq!(c.uniform(), Some((CellType::TETRA, 4)));
        assert_eq!(c.cell(1), [1, 2, 3, 4]);
        assert_eq!(c.offset(2), 8);
        assert_eq!(c.count_by_type(), [(CellType::TETRA, 2)]);
        let mut e = Cells::new();
        e.push(CellType::POLYGON, &[]);
        e.push(CellType::POLYGON, &[]);
        assert_eq!((e.len(), e.uniform()), (2, Some((CellType::POLYGON, 0))));
        assert_eq!(e.cell(1), [] as [u32; 0]);
        // Triangles of one type but not TRIANGLE stay compact but are not "the triangles".
        let mut s = Cells::new();
        s.push(CellType::TRIANGLE_STRIP, &[0, 1, 2]);
        assert_eq!(s.uniform(), Some((CellType::TRIANGLE_STRIP, 3)));
        assert!(s.into_triangles().is_err());
    }

    #[test]
    fn the_same_cells_compare_equal_in_either_form() {
        let mut compact = Cells::new();
        compact.push(CellType::TRIANGLE, &[0, 1, 2]);
        compact.push(CellType::TRIANGLE, &[1, 2, 3]);
        // The same two triangles, the list having been mixed on the way (a quad appended to a
        // copy, then a list built as mixed from the start).
        let mut mixed = Cells::new();
        mixed.push(CellType::QUAD, &[0, 1, 2, 3]);
        assert_ne!(mixed, compact);
        let mut other = Cells::new();
        other.push(CellType::TRIANGLE, &[0, 1, 2]);
        other.push(CellType::POLYGON, &[9, 9, 9, 9]);
        assert_ne!(other, compact);
        let mut m = Cells::new();
        m.push(CellType::TRIANGLE, &[0, 1, 2]);
        m.make_mixed().unwrap();
        m.push(CellType::TRIANGLE, &[1, 2, 3]);
        assert_eq!(m.uniform(), None);
        assert_eq!(m, compact);
        assert_eq!(Cells::new(), Cells::default());
    }

    #[test]
    fn append_moves_a_lone_list_and_copies_several_in_order() {
        let tris = vec![[0, 1, 2], [2, 1, 3]];
        let lone = Cells::from_triangles(tris.clone());
        let ptr = lone.connectivity().as_ptr();
        let mut out = Cells::new();
        out.try_append(Cells::new()).unwrap();
        out.try_append(lone).unwrap();
        // Moved: the very same buffer.
        assert_eq!(out.connectivity().as_ptr(), ptr);
        let mut lines = Cells::new();
        lines.push(CellType::LINE, &[5, 6]);
        let mut grid = Cells::new();
        grid.push(CellType::POLYHEDRON, &[0, 1, 2, 3]);
        grid.polyhedron_faces
            .insert(0, vec![vec![0, 1, 2], vec![0, 1, 3]]);
        let mut all = Cells::new();
        all.try_append(grid).unwrap();
        all.try_append(out).unwrap();
        all.try_append(lines).unwrap();
        assert_eq!(
            listed(&all),
            vec![
                (CellType::POLYHEDRON, vec![0, 1, 2, 3]),
                (CellType::TRIANGLE, vec![0, 1, 2]),
                (CellType::TRIANGLE, vec![2, 1, 3]),
                (CellType::LINE, vec![5, 6]),
            ]
        );
        assert_eq!(all.polyhedron_faces.keys().collect::<Vec<_>>(), [&0]);
        // Faces of a later list are renumbered by the cells before it.
        let mut poly = Cells::new();
        poly.push(CellType::POLYHEDRON, &[0, 1, 2, 3]);
        poly.polyhedron_faces.insert(0, vec![vec![0, 1, 2]]);
        let mut two = Cells::from_triangles(tris.clone());
        two.try_append(poly).unwrap();
        assert_eq!(two.polyhedron_faces.keys().collect::<Vec<_>>(), [&2]);
        // Two triangle lists stay compact.
        let mut t = Cells::from_triangles(tris.clone());
        t.try_append(Cells::from_triangles(vec![[7, 8, 9]]))
            .unwrap();
        assert_eq!(t.uniform(), Some((CellType::TRIANGLE, 3)));
        assert_eq!(
            t.into_triangles().unwrap(),
            [[0, 1, 2], [2, 1, 3], [7, 8, 9]]
        );
    }

    #[test]
    fn room_that_cannot_exist_is_an_error() {
        let mut c = Cells::new();
        assert!(c.try_reserve(usize::MAX / 4, 0).is_err());
        c.push(CellType::LINE, &[0, 1]);
        assert!(c.try_reserve(0, usize::MAX / 2).is_err());
        c.push(CellType::VERTEX, &[0]);
        assert!(c.try_reserve(usize::MAX / 2, 0).is_err());
        assert_eq!(c.len(), 2);
    }
}
