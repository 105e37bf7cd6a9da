//! DataSet: what a mesh file holds, as the file gives it — points, cells by VTK type (or a
//! structured block), point / cell / field data — before the geometry stage decides what is drawn.
//!
//! Readers produce [`DataSet`]s and never triangulate or drop cells; [`crate::geometry`] turns
//! them into a drawable [`crate::Mesh`]. Cell order is the file's order (VTK's order for legacy
//! POLYDATA: vertices, lines, polygons, strips), because input order decides depth ties.

use crate::mesh::{Coords, DataArray};
use std::collections::BTreeMap;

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

/// Explicit cells: cell `c` has type `types[c]` and points
/// `connectivity[offsets[c]..offsets[c + 1]]` (so `offsets.len() == types.len() + 1`, `offsets[0] == 0`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cells {
    /// The type of each cell, in file order.
    pub types: Vec<CellType>,
    /// Where each cell's point ids start in `connectivity`, plus one final entry for the end
    /// (non-decreasing, last == `connectivity.len()`).
    pub offsets: Vec<usize>,
    /// Every cell's point ids (indices into [`DataSet::points`]; readers check the range, a set
    /// built by hand may not), cell after cell.
    pub connectivity: Vec<u32>,
    /// The faces of each `POLYHEDRON` cell, by cell index: each face a list of point ids.
    pub polyhedron_faces: BTreeMap<usize, Vec<Vec<u32>>>,
}

impl Cells {
    /// No cells (`offsets == [0]`).
    pub fn new() -> Cells {
        Cells {
            offsets: vec![0],
            ..Cells::default()
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.types.len()
    }

    /// True when there are no cells.
    pub fn is_empty(&self) -> bool {
        self.types.is_empty()
    }

    /// Appends one cell.
    pub fn push(&mut self, ty: CellType, points: &[u32]) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.types.push(ty);
        self.connectivity.extend_from_slice(points);
        self.offsets.push(self.connectivity.len());
    }

    /// The point ids of cell `c`.
    pub fn cell(&self, c: usize) -> &[u32] {
        &self.connectivity[self.offsets[c]..self.offsets[c + 1]]
    }

    /// How many cells of each type, in type order.
    pub fn count_by_type(&self) -> Vec<(CellType, usize)> {
        let mut m: BTreeMap<CellType, usize> = BTreeMap::new();
        for &t in &self.types {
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
