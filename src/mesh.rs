//! Mesh: what a mesh file holds (positions, triangles, named point/cell/field arrays), nothing more.
//!
//! Readers (`io::vtk`, `io::tris_txt`, `generate`) produce a [`Mesh`]; nothing downstream knows
//! the file format. Values are stored as `f64` whatever their type on disk (every integer type up
//! to 32 bits and every `f32` converts to `f64` exactly); the on-disk type is kept as a name so
//! that `meshshot info` can report it and the course's `f32` cast of scalars can be applied.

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

/// One named array: `values.len() == tuples * components`.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    pub name: String,
    pub kind: ArrayKind,
    /// The type name as written in the file (`float`, `double`, `int`, `unsigned_char`, ...).
    pub data_type: String,
    pub components: usize,
    pub values: Vec<f64>,
}

impl DataArray {
    /// Number of tuples (`values.len() / components`).
    pub fn tuples(&self) -> usize {
        self.values.len().checked_div(self.components).unwrap_or(0)
    }

    /// Tuple `i` as a slice of `components` values.
    pub fn tuple(&self, i: usize) -> &[f64] {
        &self.values[i * self.components..(i + 1) * self.components]
    }

    /// Smallest and largest finite value of component `c` (`None` when there is none).
    pub fn range(&self, c: usize) -> Option<(f64, f64)> {
        let mut out: Option<(f64, f64)> = None;
        for t in 0..self.tuples() {
            let v = self.values[t * self.components + c];
            if v.is_finite() {
                out = Some(match out {
                    None => (v, v),
                    Some((lo, hi)) => (lo.min(v), hi.max(v)),
                });
            }
        }
        out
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
    /// VERTICES / LINES cells read and ignored.
    pub ignored_cells: usize,
}

/// A triangle mesh as read from a file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Where it came from, e.g. `legacy VTK 3.0, BINARY, POLYDATA` (for `meshshot info`).
    pub format: String,
    pub positions: Vec<[f64; 3]>,
    /// Indices into `positions`, in input order (the order decides depth ties).
    pub triangles: Vec<[u32; 3]>,
    /// POINT_DATA arrays, one tuple per position.
    pub point_arrays: Vec<DataArray>,
    /// CELL_DATA arrays, one tuple per input cell (not per triangle after splitting).
    pub cell_arrays: Vec<DataArray>,
    /// Dataset-level FIELD arrays (e.g. the course's `avtOriginalBounds`).
    pub field_arrays: Vec<DataArray>,
    pub stats: ReadStats,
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
        let mut out: Option<([f64; 3], [f64; 3])> = None;
        for p in &self.positions {
            if !p.iter().all(|v| v.is_finite()) {
                continue;
            }
            out = Some(match out {
                None => (*p, *p),
                Some((lo, hi)) => (
                    [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                    [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
                ),
            });
        }
        out
    }
}
