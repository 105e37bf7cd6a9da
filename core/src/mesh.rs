//! Mesh: what a mesh file holds (positions, triangles, named point/cell/field arrays), nothing more.
//!
//! Readers (`io::vtk`, `io::tris_txt`, `generate`) produce a [`Mesh`]; nothing downstream knows
//! the file format. Positions and values are read as `f64` whatever their type on disk; a file's
//! `f32` ones are stored as `f32` ([`Coords`], [`Values`]: half the memory, widened exactly at
//! every read), everything else as `f64` (every integer type up to 32 bits converts exactly). The
//! on-disk type is kept as a name so that `meshshot info` can report it and the course's `f32`
//! cast of scalars can be applied.

pub use crate::storage::{Coords, Point, Real, Slice, Values};

/// What role a data array plays, as its VTK keyword says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArrayKind {
    /// `SCALARS name type [ncomp]` (optionally with a `LOOKUP_TABLE`).
    Scalars,
    /// `COLOR_SCALARS name ncomp`: colours in [0, 1] (or bytes / 255 in binary files).
    ColorScalars,
    /// `NORMALS name type`: three components.
    Normals,
    /// `VECTORS name type`: three components.
    Vectors,
    /// `TEXTURE_COORDINATES`, `TENSORS`: read, kept, not used for rendering.
    Other,
    /// An array of a `FIELD` block.
    Field,
}

/// The type of an array's values on disk (every reader maps its own names onto these).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum ScalarType {
    /// One bit per value (legacy VTK `bit`).
    Bit,
    /// Signed 8-bit integer (legacy `char`, XML `Int8`).
    I8,
    /// Unsigned 8-bit integer (legacy `unsigned_char`, XML `UInt8`).
    U8,
    /// Signed 16-bit integer (legacy `short`, XML `Int16`).
    I16,
    /// Unsigned 16-bit integer (legacy `unsigned_short`, XML `UInt16`).
    U16,
    /// Signed 32-bit integer (legacy `int`, XML `Int32`).
    I32,
    /// Unsigned 32-bit integer (legacy `unsigned_int`, XML `UInt32`).
    U32,
    /// Signed 64-bit integer (legacy `long`, XML `Int64`); beyond 2^53 the `f64` value rounds.
    I64,
    /// Unsigned 64-bit integer (legacy `unsigned_long`, XML `UInt64`); beyond 2^53 the `f64`
    /// value rounds.
    U64,
    /// IEEE single precision (legacy `float`, XML `Float32`); converts to `f64` exactly.
    F32,
    /// IEEE double precision (legacy `double`, XML `Float64`); the default for arrays made in
    /// memory.
    #[default]
    F64,
}

impl ScalarType {
    /// The legacy VTK name (`float`, `double`, `unsigned_char`, `int`, `long`, ...).
    pub fn legacy_name(self) -> &'static str {
        match self {
            ScalarType::Bit => "bit",
            ScalarType::I8 => "char",
            ScalarType::U8 => "unsigned_char",
            ScalarType::I16 => "short",
            ScalarType::U16 => "unsigned_short",
            ScalarType::I32 => "int",
            ScalarType::U32 => "unsigned_int",
            ScalarType::I64 => "long",
            ScalarType::U64 => "unsigned_long",
            ScalarType::F32 => "float",
            ScalarType::F64 => "double",
        }
    }

    /// The VTK XML name (`Float32`, `UInt8`, `Int64`, ...; `bit` is `Bit`).
    pub fn xml_name(self) -> &'static str {
        match self {
            ScalarType::Bit => "Bit",
            ScalarType::I8 => "Int8",
            ScalarType::U8 => "UInt8",
            ScalarType::I16 => "Int16",
            ScalarType::U16 => "UInt16",
            ScalarType::I32 => "Int32",
            ScalarType::U32 => "UInt32",
            ScalarType::I64 => "Int64",
            ScalarType::U64 => "UInt64",
            ScalarType::F32 => "Float32",
            ScalarType::F64 => "Float64",
        }
    }

    /// Bytes per value (`Bit`: 0, packed).
    pub fn size(self) -> usize {
        match self {
            ScalarType::Bit => 0,
            ScalarType::I8 | ScalarType::U8 => 1,
            ScalarType::I16 | ScalarType::U16 => 2,
            ScalarType::I32 | ScalarType::U32 | ScalarType::F32 => 4,
            ScalarType::I64 | ScalarType::U64 | ScalarType::F64 => 8,
        }
    }

    /// True for `F32` and `F64`.
    pub fn is_float(self) -> bool {
        matches!(self, ScalarType::F32 | ScalarType::F64)
    }
}

impl std::fmt::Display for ScalarType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.legacy_name())
    }
}

/// One named array: `values.len() == tuples * components`.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    /// The array's name as the file gives it, with legacy VTK's `%xx` escapes decoded
    /// (e.g. `hardyglobal`); arrays are looked up by it.
    pub name: String,
    /// The role the file's keyword gives the array (scalars, normals, colours, ...).
    pub kind: ArrayKind,
    /// The value type on disk (`f32` for a `float` / `Float32` array, ...).
    pub data_type: ScalarType,
    /// Values per tuple (1 for a plain scalar, 3 for normals and vectors).
    pub components: usize,
    /// Every value, tuple after tuple (`values.get(t * components + c)` is component `c` of
    /// tuple `t`), stored as `f32` when the file's type is `f32`, else as `f64`.
    pub values: Values,
}

impl DataArray {
    /// Number of tuples (`values.len() / components`).
    pub fn tuples(&self) -> usize {
        self.values.len().checked_div(self.components).unwrap_or(0)
    }

    /// Tuple `i`: its `components` values, borrowed in their storage width.
    #[inline]
    pub fn tuple(&self, i: usize) -> Slice<'_> {
        self.values
            .slice(i * self.components..(i + 1) * self.components)
    }

    /// Smallest and largest finite value of component `c` (`None` when there is none).
    pub fn range(&self, c: usize) -> Option<(f64, f64)> {
        let (n, k) = (self.tuples(), self.components);
        crate::with_values!(&self.values, |v| {
            let mut out: Option<(f64, f64)> = None;
            for t in 0..n {
                let v = v[t * k + c].wide();
                if v.is_finite() {
                    out = Some(match out {
                        None => (v, v),
                        Some((lo, hi)) => (lo.min(v), hi.max(v)),
                    });
                }
            }
            out
        })
    }
}

/// Counters a reader fills in so that `meshshot info` can say what it did to the cells.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReadStats {
    /// Polygons with more than three corners, split as fans.
    pub polygons_split: usize,
    /// Triangles produced by splitting polygons and strips (beyond the first of each cell).
    pub triangles_from_splits: usize,
    /// Triangle strips read.
    pub strips: usize,
    /// Polygons or strips with fewer than three corners (ignored).
    pub degenerate_cells: usize,
    /// Triangles skipped because a corner has a NaN or infinite coordinate.
    pub nonfinite_triangles: usize,
    /// Cells that draw nothing (unknown types, empty cells), counted by the geometry stage.
    pub ignored_cells: usize,
    /// Concave polygons triangulated by ear clipping (not as fans).
    pub polygons_ear_clipped: usize,
    /// Degenerate or self-intersecting polygons that ear clipping could not cut, drawn as fans.
    pub polygons_fan_fallback: usize,
    /// Faces of volume cells kept as the exterior surface (drawn).
    pub exterior_faces: usize,
    /// Faces of volume cells hidden because two cells share them (not drawn).
    pub interior_faces: usize,
}

/// What the input held, as `meshshot info` reports it (the data set before the geometry stage).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SourceSummary {
    /// The input's data set kind (of its first block).
    pub dataset_kind: crate::dataset::DataSetKind,
    /// Blocks or pieces (1 for a plain file; 0 for a mesh made in memory).
    pub blocks: usize,
    /// The input's cells by type.
    pub cell_types: Vec<(crate::dataset::CellType, usize)>,
}

/// A triangle mesh as read from a file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Where it came from, e.g. `legacy VTK 3.0, BINARY, POLYDATA` (for `meshshot info`).
    pub format: String,
    /// Every point of the input (world coordinates, as read, non-finite ones included); the
    /// primitives index into it, and points no primitive uses are kept for the point arrays.
    /// Stored as `f32` when the file's points are `f32`.
    pub positions: Coords,
    /// Indices into `positions`, in input order (the order decides depth ties).
    pub triangles: Vec<[u32; 3]>,
    /// POINT_DATA arrays, one tuple per position.
    pub point_arrays: Vec<DataArray>,
    /// CELL_DATA arrays, one tuple per input cell (not per triangle after splitting).
    pub cell_arrays: Vec<DataArray>,
    /// Dataset-level FIELD arrays (e.g. the course's `avtOriginalBounds`).
    pub field_arrays: Vec<DataArray>,
    /// The input cell each triangle came from (index into `cell_arrays`' tuples), or empty when
    /// the mesh has no cells of its own (generated meshes, the triangle text format).
    pub triangle_cells: Vec<u32>,
    /// Line segments to draw (from lines, poly-lines, 1-D structured data), in input order.
    pub lines: Vec<[u32; 2]>,
    /// The input cell of each segment.
    pub line_cells: Vec<u32>,
    /// Points to draw (from vertex and poly-vertex cells), in input order.
    pub vertices: Vec<u32>,
    /// The input cell of each drawn point.
    pub vertex_cells: Vec<u32>,
    /// What the reader and the geometry stage did to the cells (splits, drops), for
    /// `meshshot info`.
    pub stats: ReadStats,
    /// What the input held.
    pub source: SourceSummary,
}

impl Mesh {
    /// The first point array with this name.
    pub fn point_array(&self, name: &str) -> Option<&DataArray> {
        self.point_arrays.iter().find(|a| a.name == name)
    }

    /// The first point array of this kind.
    pub fn point_array_of_kind(&self, kind: ArrayKind) -> Option<&DataArray> {
        self.point_arrays.iter().find(|a| a.kind == kind)
    }

    /// Point normals: the first `NORMALS` point array, if it has three components.
    pub fn point_normals(&self) -> Option<&DataArray> {
        self.point_array_of_kind(ArrayKind::Normals)
            .filter(|a| a.components == 3)
    }

    /// The scalar used for colour by default: the first one-component `SCALARS` point array.
    pub fn default_scalar(&self) -> Option<&DataArray> {
        self.point_arrays
            .iter()
            .find(|a| a.kind == ArrayKind::Scalars && a.components == 1)
    }

    /// Axis-aligned bounds of the finite positions, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        crate::with_coords!(&self.positions, |v| {
            let mut out: Option<([f64; 3], [f64; 3])> = None;
            for p in v {
                let p = p.wide();
                if !p.iter().all(|v| v.is_finite()) {
                    continue;
                }
                out = Some(match out {
                    None => (p, p),
                    Some((lo, hi)) => (
                        [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                        [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
                    ),
                });
            }
            out
        })
    }
}
