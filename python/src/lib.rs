//! `meshshot._meshshot`, the extension module under the `meshshot` Python package: numpy arrays
//! and option values in; the library's mesh building, rendering and course images (through
//! `meshshot_core::api`) in between; a `Mesh` object, numpy images and Python exceptions out.
//!
//! Thin by design: the package's Python code (`python/meshshot/`) recognises PyVista, trimesh
//! and meshio objects and hands over plain numpy arrays; everything that decides a pixel is the
//! library's, called as `meshshot render` calls it. The GIL is released while meshes are built,
//! read and rendered.

use meshshot_core::api::{self, ApiError, CourseProject, CourseSpec, OverlayError, OverlaySpec};
use meshshot_core::chunked::ChunkLimits;
use meshshot_core::course::Edition;
use meshshot_core::dataset::{CellType, Cells, DataSet, DataSetKind};
use meshshot_core::framing::{
    clamped_by, input_color_sources, parse_vec3, scene_of_inputs, CameraSpec, FramingError,
    InputStyle, MapName, PictureError, ProjectionKind, ViewPreset, ViewSpec,
};
use meshshot_core::io::image::{write_image, write_picture, PngCompression, RgbImage};
use meshshot_core::io::{Location, ReadError};
use meshshot_core::mesh::{ArrayKind, DataArray, ScalarType, Values};
use meshshot_core::named::Named;
use meshshot_core::overlay::BarPosition;
use meshshot_core::postprocess::Picture;
use meshshot_core::render::{render, RenderPath};
use meshshot_core::scene::ShadingMode;
use meshshot_core::shade::LightingPreset;
use meshshot_core::text::{Color, Size};
use meshshot_core::Mesh;
use numpy::ndarray::{Array2, Array3};
use numpy::PyUntypedArrayMethods;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use std::convert::Infallible;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

// ---------------------------------------------------------------------------------------------
// Errors: the command line's one line, as a `meshshot.MeshshotError` (a ValueError) or, when the
// cause is the operating system's, a `meshshot.MeshshotOSError` (also an OSError, errno set).

/// The error and its causes, `: `-separated: what `meshshot` prints after `meshshot: error: `.
fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// The operating system's error somewhere in the chain, if any.
fn os_error<'e>(e: &'e (dyn std::error::Error + 'static)) -> Option<&'e std::io::Error> {
    let mut cur = Some(e);
    while let Some(c) = cur {
        if let Some(io) = c.downcast_ref::<std::io::Error>() {
            return Some(io);
        }
        cur = c.source();
    }
    None
}

/// A `meshshot._errors` class by name.
fn error_class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, pyo3::types::PyType>> {
    Ok(py
        .import("meshshot._errors")?
        .getattr(name)?
        .cast_into::<pyo3::types::PyType>()?)
}

/// A `MeshshotError` with `message`.
fn value_error(py: Python<'_>, message: String) -> PyErr {
    match error_class(py, "MeshshotError") {
        Ok(t) => PyErr::from_type(t, (message,)),
        Err(e) => e,
    }
}

/// The Python exception for a library error.
fn to_py(py: Python<'_>, e: &(dyn std::error::Error + 'static)) -> PyErr {
    let message = one_line(e);
    let Some(io) = os_error(e) else {
        return value_error(py, message);
    };
    let errno = io.raw_os_error();
    let make = || -> PyResult<PyErr> {
        let t = error_class(py, "MeshshotOSError")?;
        let exc = t.call1((message.clone(),))?;
        if let Some(n) = errno {
            exc.setattr("errno", n)?;
        }
        Ok(PyErr::from_value(exc))
    };
    make().unwrap_or_else(|e| e)
}

fn api_err(py: Python<'_>, e: ApiError) -> PyErr {
    match e {
        ApiError::Framing(f) => framing_err(py, &f),
        other => to_py(py, &other),
    }
}

/// The keyword a view error is about (the command line names its flag the same way).
fn framing_hint(e: &FramingError) -> Option<&'static str> {
    Some(match e {
        FramingError::NoSuchArray(_) => "color_by",
        FramingError::EyeAtFocus | FramingError::UpParallel { .. } => "camera",
        FramingError::BadNumber { name, .. } => match *name {
            "ka" => "ka",
            "kd" => "kd",
            "ks" => "ks",
            "alpha" => "alpha",
            "zoom" => "zoom",
            "parallel_scale" => "parallel_scale",
            "ssaa" => "ssaa",
            _ => "camera",
        },
        FramingError::BadLight(_) => "light",
        FramingError::LightWithKit => "light or lighting",
        FramingError::OutOfRange { .. } => "the input's coordinates, or camera",
        FramingError::LogScale { .. } | FramingError::LogScaleCourse => "log_scale",
        FramingError::Empty | FramingError::TooManyPoints | FramingError::NeedsPrepare => {
            return None
        }
    })
}

/// A view error as `HINT: message`, as the command line prints it (with keywords for flags).
fn framing_err(py: Python<'_>, e: &FramingError) -> PyErr {
    match framing_hint(e) {
        Some(h) => bad(py, format!("{h}: {}", one_line(e))),
        None => to_py(py, e),
    }
}

fn bad(py: Python<'_>, message: impl Into<String>) -> PyErr {
    value_error(py, message.into())
}

// ---------------------------------------------------------------------------------------------
// The Mesh class.

/// A mesh as meshshot draws it: points, triangles, segments and points to draw, and the named
/// point, cell and field arrays. Immutable; made by `meshshot.read(path)`,
/// `meshshot.as_mesh(obj)` or `meshshot.Mesh(points, triangles, point_arrays=None,
/// cell_arrays=None)`. Every array attribute is a fresh numpy copy.
#[pyclass(name = "Mesh", module = "meshshot", frozen)]
pub struct PyMesh {
    mesh: Arc<Mesh>,
}

fn array_dict<'py>(py: Python<'py>, arrays: &[DataArray]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for a in arrays {
        let k = a.components.max(1);
        let arr = if k == 1 {
            PyArray1::from_vec(py, a.values.to_vec()).into_any()
        } else {
            let values = Array2::from_shape_vec((a.tuples(), k), a.values.to_vec())
                .map_err(|e| bad(py, format!("array {:?}: {e}", a.name)))?;
            PyArray2::from_owned_array(py, values).into_any()
        };
        // The first array of a name wins, as in the library's look-ups.
        if !d.contains(&a.name)? {
            d.set_item(&a.name, arr)?;
        }
    }
    Ok(d)
}

fn pairs_u32<'py, const N: usize>(py: Python<'py>, v: &[[u32; N]]) -> Bound<'py, PyArray2<u32>> {
    let flat: Vec<u32> = v.iter().flatten().copied().collect();
    let arr = Array2::from_shape_vec((v.len(), N), flat).expect("N values per row");
    PyArray2::from_owned_array(py, arr)
}

#[pymethods]
impl PyMesh {
    /// `Mesh(points, triangles, point_arrays=None, cell_arrays=None)`: points `(n, 3)`,
    /// triangles `(m, 3)` indices (rows of 4 or more are polygons), arrays as dicts of name ->
    /// array with one row per point / triangle.
    #[new]
    #[pyo3(signature = (points, triangles, point_arrays=None, cell_arrays=None))]
    fn new(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        triangles: &Bound<'_, PyAny>,
        point_arrays: Option<&Bound<'_, PyAny>>,
        cell_arrays: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyMesh> {
        let made = py.import("meshshot._adapt")?.call_method1(
            "from_arrays",
            (points, triangles, point_arrays, cell_arrays),
        )?;
        let made = made.cast::<PyMesh>()?;
        Ok(PyMesh {
            mesh: made.get().mesh.clone(),
        })
    }

    /// Every point, `(n, 3)` float64.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.mesh.positions.iter().flatten().collect();
        let arr = Array2::from_shape_vec((self.mesh.positions.len(), 3), flat).expect("3 per row");
        PyArray2::from_owned_array(py, arr)
    }

    /// The triangles drawn, `(m, 3)` uint32 point indices, in drawing order.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        pairs_u32(py, &self.mesh.triangles)
    }

    /// The line segments drawn, `(k, 2)` uint32.
    #[getter]
    fn lines<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        pairs_u32(py, &self.mesh.lines)
    }

    /// The points drawn as points (vertex cells), `(k,)` uint32.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_vec(py, self.mesh.vertices.clone())
    }

    /// The input cell of each triangle, `(m,)` uint32 (empty when the mesh has no cells).
    #[getter]
    fn triangle_cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_vec(py, self.mesh.triangle_cells.clone())
    }

    /// Point arrays: name -> `(n,)` or `(n, components)` float64.
    #[getter]
    fn point_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        array_dict(py, &self.mesh.point_arrays)
    }

    /// Cell arrays (one row per input cell): name -> `(c,)` or `(c, components)` float64.
    #[getter]
    fn cell_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        array_dict(py, &self.mesh.cell_arrays)
    }

    /// Data-set-level arrays: name -> float64 array.
    #[getter]
    fn field_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        array_dict(py, &self.mesh.field_arrays)
    }

    /// Where the mesh came from (`legacy VTK 5.1, BINARY, POLYDATA`, `PyVista PolyData`, ...).
    #[getter]
    fn format(&self) -> String {
        self.mesh.format.clone()
    }

    /// Number of points.
    #[getter]
    fn n_points(&self) -> usize {
        self.mesh.positions.len()
    }

    /// Number of triangles drawn.
    #[getter]
    fn n_triangles(&self) -> usize {
        self.mesh.triangles.len()
    }

    /// Bounds of the finite points, `((xmin, ymin, zmin), (xmax, ymax, zmax))`, or None.
    fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        self.mesh.bounds()
    }

    /// The report `meshshot info FILE` prints.
    fn info(&self) -> String {
        meshshot_core::info::describe(&self.mesh)
    }

    fn __repr__(&self) -> String {
        format!(
            "<meshshot.Mesh: {} points, {} triangles, {} segments, {} vertices; {} point arrays, {} cell arrays>",
            self.mesh.positions.len(),
            self.mesh.triangles.len(),
            self.mesh.lines.len(),
            self.mesh.vertices.len(),
            self.mesh.point_arrays.len(),
            self.mesh.cell_arrays.len()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Building a mesh from arrays (the package's adapters call this with plain numpy arrays).

/// Point indices as numpy gives them (no conversion copy for these four types).
#[derive(FromPyObject)]
enum IndexArray<'py> {
    I64(PyReadonlyArray1<'py, i64>),
    I32(PyReadonlyArray1<'py, i32>),
    U32(PyReadonlyArray1<'py, u32>),
    U64(PyReadonlyArray1<'py, u64>),
}

/// A contiguous index slice of any of the accepted types.
#[derive(Clone, Copy)]
enum Ix<'a> {
    I64(&'a [i64]),
    I32(&'a [i32]),
    U32(&'a [u32]),
    U64(&'a [u64]),
}

impl Ix<'_> {
    fn len(&self) -> usize {
        match self {
            Ix::I64(s) => s.len(),
            Ix::I32(s) => s.len(),
            Ix::U32(s) => s.len(),
            Ix::U64(s) => s.len(),
        }
    }

    /// Value `i` as a signed 128-bit number (every accepted type fits).
    #[inline]
    fn at(&self, i: usize) -> i128 {
        match self {
            Ix::I64(s) => s[i] as i128,
            Ix::I32(s) => s[i] as i128,
            Ix::U32(s) => s[i] as i128,
            Ix::U64(s) => s[i] as i128,
        }
    }
}

impl<'py> IndexArray<'py> {
    fn slice(&self) -> Result<Ix<'_>, numpy::AsSliceError> {
        Ok(match self {
            IndexArray::I64(a) => Ix::I64(a.as_slice()?),
            IndexArray::I32(a) => Ix::I32(a.as_slice()?),
            IndexArray::U32(a) => Ix::U32(a.as_slice()?),
            IndexArray::U64(a) => Ix::U64(a.as_slice()?),
        })
    }
}

/// Errors of one data set being built, named like a reader's: `NAME: SECTION: what`.
struct Where<'a> {
    name: &'a str,
}

impl Where<'_> {
    fn err(&self, section: &str, message: String) -> ReadError {
        ReadError::invalid(self.name, section, Location::File, message)
    }
}

/// Appends cells from one block description to `cells`.
///
/// Blocks (tuples): `("fixed", conn, vtk_type, width)`: `conn` flat, `width` points per cell,
/// all of type `vtk_type`; `("padded", conn, section, None)`: VTK's `[n, id0, ..., n, ...]` with
/// the legacy POLYDATA section rule for the type (`verts`, `lines`, `polys`, `strips`);
/// `("typed", conn, types, polyhedra)`: padded cells with one VTK type each, `polyhedra`
/// `None` or `(faces, face_locations)` in PyVista's form.
fn add_block(
    py: Python<'_>,
    w: &Where<'_>,
    block: &Bound<'_, PyTuple>,
    n_points: usize,
    cells: &mut Cells,
) -> PyResult<()> {
    let kind: String = block.get_item(0)?.extract()?;
    let conn: IndexArray = block.get_item(1)?.extract()?;
    let conn = conn
        .slice()
        .map_err(|e| bad(py, format!("{}: cells: {e}", w.name)))?;
    let section = match kind.as_str() {
        "fixed" => "cells".to_string(),
        "padded" => block.get_item(2)?.extract::<String>()?,
        _ => "cells".to_string(),
    };
    let id = |i: usize, cell: usize| -> Result<u32, ReadError> {
        let v = conn.at(i);
        if v < 0 || v >= n_points as i128 {
            return Err(w.err(
                &section,
                format!("cell {cell} refers to point {v}, but there are {n_points} points"),
            ));
        }
        Ok(v as u32)
    };
    let mut pts: Vec<u32> = Vec::new();
    match kind.as_str() {
        "fixed" => {
            let ty: u8 = block.get_item(2)?.extract()?;
            let width: usize = block.get_item(3)?.extract()?;
            if width == 0 || conn.len() % width != 0 {
                return Err(to_py(
                    py,
                    &w.err(
                        &section,
                        format!("{} indices are not rows of {width}", conn.len()),
                    ),
                ));
            }
            let n = conn.len() / width;
            reserve(py, w, cells, n, conn.len())?;
            for c in 0..n {
                pts.clear();
                for k in 0..width {
                    pts.push(id(c * width + k, cells.len()).map_err(|e| to_py(py, &e))?);
                }
                cells.push(CellType(ty), &pts);
            }
        }
        "padded" | "typed" => {
            let types: Option<PyReadonlyArray1<u8>> = if kind == "typed" {
                Some(block.get_item(2)?.extract()?)
            } else {
                None
            };
            let types = match &types {
                Some(t) => Some(
                    t.as_slice()
                        .map_err(|e| bad(py, format!("{}: cell types: {e}", w.name)))?,
                ),
                None => None,
            };
            let polyhedra = if kind == "typed" {
                polyhedra_of(py, w, &block.get_item(3)?, n_points)?
            } else {
                None
            };
            // The type of each cell: given one by one, or by the section's rule.
            let rule = match types {
                Some(_) => (CellType::EMPTY, 0, CellType::EMPTY),
                None => section_rule(&section).ok_or_else(|| {
                    bad(
                        py,
                        format!(
                            "{}: unknown cell section {section:?} (verts, lines, polys, strips)",
                            w.name
                        ),
                    )
                })?,
            };
            reserve(py, w, cells, 0, conn.len())?;
            let mut next_polyhedron = 0usize;
            let (mut i, mut c) = (0usize, 0usize);
            while i < conn.len() {
                let n = conn.at(i);
                if n < 0 || (n as u128) > (conn.len() - i - 1) as u128 {
                    return Err(to_py(
                        py,
                        &w.err(
                            &section,
                            format!(
                                "cell {c} claims {n} points, but {} values remain in the cell array",
                                conn.len() - i - 1
                            ),
                        ),
                    ));
                }
                let n = n as usize;
                pts.clear();
                for k in 0..n {
                    pts.push(id(i + 1 + k, c).map_err(|e| to_py(py, &e))?);
                }
                let ty = match types {
                    None if n == rule.1 => rule.0,
                    None => rule.2,
                    Some(t) => CellType(*t.get(c).ok_or_else(|| {
                        bad(
                            py,
                            format!(
                                "{}: cells: there are more cells than the {} cell types",
                                w.name,
                                t.len()
                            ),
                        )
                    })?),
                };
                if ty == CellType::POLYHEDRON {
                    if let Some(faces) = polyhedra.as_ref().and_then(|p| p.get(next_polyhedron)) {
                        cells.polyhedron_faces.insert(cells.len(), faces.clone());
                    }
                    next_polyhedron += 1;
                }
                cells.push(ty, &pts);
                i += 1 + n;
                c += 1;
            }
            if let Some(t) = types {
                if t.len() != c {
                    return Err(bad(
                        py,
                        format!("{}: cells: {} cell types for {c} cells", w.name, t.len()),
                    ));
                }
            }
        }
        other => {
            return Err(PyTypeError::new_err(format!(
                "unknown cell block kind {other:?}"
            )))
        }
    }
    Ok(())
}

/// Room for `n` more cells and `ids` more point ids, or the error that names the data set.
fn reserve(py: Python<'_>, w: &Where<'_>, cells: &mut Cells, n: usize, ids: usize) -> PyResult<()> {
    let fail = |_| {
        bad(
            py,
            format!("{}: cells: {n} cells cannot be allocated", w.name),
        )
    };
    cells.try_reserve(n, ids).map_err(fail)?;
    Ok(())
}

/// The legacy POLYDATA rule for a section: `(type, n, other)`: a cell of `n` points has `type`,
/// any other `other` (VTK's legacy reader: 1 point a vertex, 2 a line, 3 a triangle).
fn section_rule(section: &str) -> Option<(CellType, usize, CellType)> {
    Some(match section {
        "verts" => (CellType::VERTEX, 1, CellType::POLY_VERTEX),
        "lines" => (CellType::LINE, 2, CellType::POLY_LINE),
        "polys" => (CellType::TRIANGLE, 3, CellType::POLYGON),
        "strips" => (CellType::TRIANGLE_STRIP, 0, CellType::TRIANGLE_STRIP),
        _ => return None,
    })
}

/// PyVista's polyhedra: `faces` = `[n, ids..., n, ids...]` over every polyhedron's faces,
/// `locations` = per polyhedron `[n_faces, face, face, ...]`. The faces of each polyhedron in
/// order.
fn polyhedra_of(
    py: Python<'_>,
    w: &Where<'_>,
    obj: &Bound<'_, PyAny>,
    n_points: usize,
) -> PyResult<Option<Vec<Vec<Vec<u32>>>>> {
    if obj.is_none() {
        return Ok(None);
    }
    let (faces, locations): (IndexArray, IndexArray) = obj.extract()?;
    let err = |m: String| bad(py, format!("{}: polyhedron faces: {m}", w.name));
    let faces = faces.slice().map_err(|e| err(e.to_string()))?;
    let locations = locations.slice().map_err(|e| err(e.to_string()))?;
    let mut all: Vec<Vec<u32>> = Vec::new();
    let mut i = 0usize;
    while i < faces.len() {
        let n = faces.at(i);
        if n < 0 || (n as u128) > (faces.len() - i - 1) as u128 {
            return Err(err(format!("face {} runs past the end", all.len())));
        }
        let mut f = Vec::with_capacity(n as usize);
        for k in 0..n as usize {
            let v = faces.at(i + 1 + k);
            if v < 0 || v >= n_points as i128 {
                return Err(err(format!(
                    "face {} refers to point {v}, but there are {n_points} points",
                    all.len()
                )));
            }
            f.push(v as u32);
        }
        all.push(f);
        i += 1 + n as usize;
    }
    let mut out = Vec::new();
    let mut i = 0usize;
    while i < locations.len() {
        let n = locations.at(i);
        if n < 0 || (n as u128) > (locations.len() - i - 1) as u128 {
            return Err(err(format!("polyhedron {} runs past the end", out.len())));
        }
        let mut cell = Vec::with_capacity(n as usize);
        for k in 0..n as usize {
            let f = locations.at(i + 1 + k);
            let face = usize::try_from(f)
                .ok()
                .and_then(|f| all.get(f))
                .ok_or_else(|| err(format!("face {f} does not exist ({} faces)", all.len())))?;
            cell.push(face.clone());
        }
        out.push(cell);
        i += 1 + n as usize;
    }
    Ok(Some(out))
}

fn kind_of(s: &str) -> Option<ArrayKind> {
    Some(match s {
        "scalars" => ArrayKind::Scalars,
        "color_scalars" => ArrayKind::ColorScalars,
        "normals" => ArrayKind::Normals,
        "vectors" => ArrayKind::Vectors,
        "other" => ArrayKind::Other,
        "field" => ArrayKind::Field,
        _ => return None,
    })
}

fn scalar_type_of(s: &str) -> ScalarType {
    match s {
        "int8" => ScalarType::I8,
        "uint8" | "bool" => ScalarType::U8,
        "int16" => ScalarType::I16,
        "uint16" => ScalarType::U16,
        "int32" => ScalarType::I32,
        "uint32" => ScalarType::U32,
        "int64" => ScalarType::I64,
        "uint64" => ScalarType::U64,
        "float32" => ScalarType::F32,
        _ => ScalarType::F64,
    }
}

/// `(name, values (tuples, components) float64, kind, numpy dtype name)` tuples as arrays, each
/// with `tuples` rows when `tuples` is given.
fn data_arrays(
    py: Python<'_>,
    w: &Where<'_>,
    what: &str,
    list: &Bound<'_, PyList>,
    tuples: Option<usize>,
) -> PyResult<Vec<DataArray>> {
    let mut out = Vec::with_capacity(list.len());
    for item in list.iter() {
        let (name, values, kind, dtype): (String, PyReadonlyArray2<f64>, String, String) =
            item.extract()?;
        let kind = kind_of(&kind)
            .ok_or_else(|| PyTypeError::new_err(format!("unknown array kind {kind:?}")))?;
        let [rows, components] = [values.shape()[0], values.shape()[1]];
        if let Some(n) = tuples {
            if rows != n {
                return Err(to_py(
                    py,
                    &w.err(
                        &format!("{what} array {name:?}"),
                        format!("{rows} rows, but the data set has {n} {what}s"),
                    ),
                ));
            }
        }
        let slice = values
            .as_slice()
            .map_err(|e| bad(py, format!("{}: array {name:?}: {e}", w.name)))?;
        let no_memory = || {
            bad(
                py,
                format!("{}: array {name:?} cannot be allocated", w.name),
            )
        };
        let data_type = scalar_type_of(&dtype);
        // A float32 array came widened (numpy's exact conversion): kept as f32 again, as the
        // readers keep a file's float arrays.
        let values = if data_type == ScalarType::F32 {
            let mut v: Vec<f32> = Vec::new();
            v.try_reserve_exact(slice.len()).map_err(|_| no_memory())?;
            v.extend(slice.iter().map(|&x| x as f32));
            Values::F32(v)
        } else {
            let mut v = Vec::new();
            v.try_reserve_exact(slice.len()).map_err(|_| no_memory())?;
            v.extend_from_slice(slice);
            Values::F64(v)
        };
        out.push(DataArray {
            name,
            kind,
            data_type,
            components,
            values,
        });
    }
    Ok(out)
}

fn dataset_kind(s: &str) -> PyResult<DataSetKind> {
    Ok(match s {
        "PolyData" => DataSetKind::PolyData,
        "UnstructuredGrid" => DataSetKind::UnstructuredGrid,
        "ImageData" => DataSetKind::ImageData,
        "RectilinearGrid" => DataSetKind::RectilinearGrid,
        "StructuredGrid" => DataSetKind::StructuredGrid,
        other => {
            return Err(PyTypeError::new_err(format!(
                "unknown data set kind {other:?}"
            )))
        }
    })
}

/// One data set from its parts: `(kind, points (n, 3) float64 C-contiguous, dims or None,
/// blocks, point_arrays, cell_arrays, field_arrays, block_name)`.
fn dataset_of(
    py: Python<'_>,
    w: &Where<'_>,
    format: &str,
    set: &Bound<'_, PyTuple>,
) -> PyResult<DataSet> {
    let kind = dataset_kind(&set.get_item(0)?.extract::<String>()?)?;
    let points: PyReadonlyArray2<f64> = set.get_item(1)?.extract()?;
    if points.shape()[1] != 3 {
        return Err(bad(
            py,
            format!(
                "{}: points: {} columns, expected 3 (x, y, z)",
                w.name,
                points.shape()[1]
            ),
        ));
    }
    let flat = points
        .as_slice()
        .map_err(|e| bad(py, format!("{}: points: {e}", w.name)))?;
    let mut positions: Vec<[f64; 3]> = Vec::new();
    positions
        .try_reserve_exact(flat.len() / 3)
        .map_err(|_| bad(py, format!("{}: points cannot be allocated", w.name)))?;
    positions.extend(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
    let n = positions.len();
    let dims: Option<[usize; 3]> = set.get_item(2)?.extract()?;
    let mut cells = Cells::new();
    for block in set.get_item(3)?.cast::<PyList>()?.iter() {
        add_block(py, w, block.cast::<PyTuple>()?, n, &mut cells)?;
    }
    let mut ds = DataSet {
        format: format.to_string(),
        kind,
        points: positions.into(),
        dims: dims.unwrap_or([0; 3]),
        cells,
        block_name: set.get_item(7)?.extract()?,
        ..DataSet::default()
    };
    if kind.is_structured() {
        let d = ds.dims;
        if d.iter().try_fold(1usize, |a, &b| a.checked_mul(b)) != Some(n) {
            return Err(bad(
                py,
                format!("{}: dimensions {d:?} do not match the {n} points", w.name),
            ));
        }
    }
    let n_cells = ds.cell_count();
    ds.point_arrays = data_arrays(py, w, "point", set.get_item(4)?.cast::<PyList>()?, Some(n))?;
    ds.cell_arrays = data_arrays(
        py,
        w,
        "cell",
        set.get_item(5)?.cast::<PyList>()?,
        Some(n_cells),
    )?;
    ds.field_arrays = data_arrays(py, w, "field", set.get_item(6)?.cast::<PyList>()?, None)?;
    Ok(ds)
}

/// A mesh from data sets given as arrays, through the geometry stage every file goes through
/// (what is drawn equals what `meshshot render` draws from the same data in a file).
/// With `contour` values, the isosurfaces of the point scalar `contour_by` (default: the first)
/// instead of the surface, as `meshshot render --contour` makes them.
#[pyfunction]
#[pyo3(signature = (name, format, sets, contour=None, contour_by=None))]
fn _build_mesh(
    py: Python<'_>,
    name: String,
    format: String,
    sets: &Bound<'_, PyList>,
    contour: Option<Vec<f64>>,
    contour_by: Option<String>,
) -> PyResult<PyMesh> {
    let w = Where { name: &name };
    let mut out = Vec::with_capacity(sets.len());
    for set in sets.iter() {
        out.push(dataset_of(py, &w, &format, set.cast::<PyTuple>()?)?);
    }
    let mut mesh = match contour {
        None => py
            .detach(|| meshshot_core::geometry::mesh_from_datasets(out, &name))
            .map_err(|e| to_py(py, &e))?,
        Some(values) => py
            .detach(|| api::contour_mesh(&out, &name, contour_by.as_deref(), &values))
            .map_err(|e| api_err(py, e))?,
    };
    mesh.format = format;
    Ok(PyMesh {
        mesh: Arc::new(mesh),
    })
}

/// `read(path) -> Mesh`: a mesh file, read as `meshshot info` and `meshshot render` read it;
/// with `contour` values, its isosurfaces instead (`render --contour`).
#[pyfunction]
#[pyo3(signature = (path, contour=None, contour_by=None))]
fn read(
    py: Python<'_>,
    path: PathBuf,
    contour: Option<Vec<f64>>,
    contour_by: Option<String>,
) -> PyResult<PyMesh> {
    let mesh = match contour {
        None => py
            .detach(|| meshshot_core::io::read_mesh(&path))
            .map_err(|e| to_py(py, &e))?,
        Some(values) => {
            let sets = py
                .detach(|| meshshot_core::io::read_datasets(&path))
                .map_err(|e| to_py(py, &e))?;
            let name = path.to_str().unwrap_or("input").to_string();
            py.detach(|| api::contour_mesh(&sets, &name, contour_by.as_deref(), &values))
                .map_err(|e| api_err(py, e))?
        }
    };
    Ok(PyMesh {
        mesh: Arc::new(mesh),
    })
}

/// The demo scene's mesh (`meshshot render` without input), `resolution` cells per axis.
#[pyfunction]
#[pyo3(signature = (resolution=96))]
fn demo_mesh(py: Python<'_>, resolution: usize) -> PyResult<PyMesh> {
    let mesh = py
        .detach(|| api::demo_mesh(resolution))
        .map_err(|e| api_err(py, e))?;
    Ok(PyMesh {
        mesh: Arc::new(mesh),
    })
}

// ---------------------------------------------------------------------------------------------
// Options: Python values in, the library's types out (strings through the library's FromStr).

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `"WxH"` or `(width, height)`.
fn size_of(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Size> {
    let text = if let Ok(s) = obj.cast::<PyString>() {
        s.to_cow()?.to_string()
    } else if let Ok((w, h)) = obj.extract::<(i64, i64)>() {
        // The library's parser checks the sides (and words the message).
        format!("{w}x{h}")
    } else {
        return Err(PyTypeError::new_err(format!(
            "size: expected (width, height) or \"WIDTHxHEIGHT\", got {}",
            type_name(obj)
        )));
    };
    text.parse::<Size>().map_err(|e| bad(py, e))
}

/// Three finite numbers: `"x,y,z"` or a sequence of three.
fn vec3_of(py: Python<'_>, what: &str, obj: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    if let Ok(s) = obj.cast::<PyString>() {
        return parse_vec3(&s.to_cow()?).map_err(|e| bad(py, format!("{what}: {e}")));
    }
    let v: [f64; 3] = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what}: expected three numbers (x, y, z) or \"x,y,z\", got {}",
            type_name(obj)
        ))
    })?;
    if let Some(bad_value) = v.iter().find(|x| !x.is_finite()) {
        return Err(bad(
            py,
            format!("{what}: {bad_value} is not a finite number"),
        ));
    }
    Ok(v)
}

/// The CLI's camera strings (the library's `FromStr`), or a dict `{eye, focus, up, angle}`.
fn camera_of(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<CameraSpec> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(ViewSpec::default().camera);
    };
    if let Ok(s) = obj.cast::<PyString>() {
        return s.to_cow()?.parse::<CameraSpec>().map_err(|e| bad(py, e));
    }
    let Ok(d) = obj.cast::<PyDict>() else {
        return Err(PyTypeError::new_err(format!(
            "camera: expected a string (\"orbit:FRAME/N\", \"eye=x,y,z:focus=x,y,z\") or a dict {{eye, focus, up, angle}}, got {}",
            type_name(obj)
        )));
    };
    let (mut eye, mut focus, mut up, mut angle) = (None, None, [0.0, 1.0, 0.0], 30.0);
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            PyTypeError::new_err("camera: the dict's keys must be strings (eye, focus, up, angle)")
        })?;
        match key.as_str() {
            "eye" => eye = Some(vec3_of(py, "camera eye", &v)?),
            "focus" => focus = Some(vec3_of(py, "camera focus", &v)?),
            "up" => up = vec3_of(py, "camera up", &v)?,
            "angle" => {
                angle = v
                    .extract::<f64>()
                    .ok()
                    .filter(|a| *a > 0.0 && *a < 180.0)
                    .ok_or_else(|| {
                        bad(
                            py,
                            format!(
                                "angle {} must be in (0, 180) degrees",
                                v.repr().map(|r| r.to_string()).unwrap_or_default()
                            ),
                        )
                    })?
            }
            other => {
                return Err(bad(
                    py,
                    format!("unknown camera key {other:?} (eye, focus, up, angle)"),
                ))
            }
        }
    }
    Ok(CameraSpec::Explicit {
        eye: eye.ok_or_else(|| bad(py, "the camera needs eye=x,y,z"))?,
        focus: focus.ok_or_else(|| bad(py, "the camera needs focus=x,y,z"))?,
        up,
        angle,
    })
}

/// A colour: a name, `"#rrggbb"`, `"r,g,b"` (the library's `FromStr`), or `(r, g, b)` bytes.
fn color_of(py: Python<'_>, what: &str, obj: &Bound<'_, PyAny>) -> PyResult<[u8; 3]> {
    let text = if let Ok(s) = obj.cast::<PyString>() {
        s.to_cow()?.to_string()
    } else if let Ok([r, g, b]) = obj.extract::<[i64; 3]>() {
        format!("{r},{g},{b}")
    } else {
        return Err(PyTypeError::new_err(format!(
            "{what}: expected a colour name, \"#rrggbb\" or (r, g, b) bytes 0-255, got {}",
            obj.repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| type_name(obj))
        )));
    };
    text.parse::<Color>().map(|c| c.0).map_err(|e| bad(py, e))
}

/// `(lo, hi)` or `"lo,hi"`: finite, `hi > lo`.
fn range_of(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
    let (lo, hi) = if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let parts: Vec<&str> = s.split(',').collect();
        let num = |p: &str| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| bad(py, format!("range {s:?}: {p:?} is not a number")))
        };
        if parts.len() != 2 {
            return Err(bad(py, format!("range {s:?}: expected lo,hi")));
        }
        (num(parts[0])?, num(parts[1])?)
    } else {
        obj.extract::<(f64, f64)>().map_err(|_| {
            PyTypeError::new_err(format!(
                "range: expected (lo, hi) or \"lo,hi\", got {}",
                type_name(obj)
            ))
        })?
    };
    if !lo.is_finite() || !hi.is_finite() {
        return Err(bad(
            py,
            format!("range ({lo}, {hi}): both ends must be finite numbers"),
        ));
    }
    if hi <= lo {
        return Err(bad(
            py,
            format!("range ({lo}, {hi}): hi must be larger than lo"),
        ));
    }
    Ok((lo, hi))
}

fn named_of<T: Named>(py: Python<'_>, what: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let s: String = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what}: expected one of {}, got {}",
            T::NAMES
                .iter()
                .map(|(n, _)| format!("{n:?}"))
                .collect::<Vec<_>>()
                .join(", "),
            type_name(obj)
        ))
    })?;
    T::from_name(&s).map_err(|e| bad(py, e.to_string()))
}

fn render_path(plain: bool, threads: usize) -> RenderPath {
    if plain {
        RenderPath::Plain
    } else {
        RenderPath::Fast { threads }
    }
}

/// A top-row-first RGB image as a `(height, width, 3)` uint8 array, without copying.
fn image_array(py: Python<'_>, img: RgbImage) -> PyResult<Bound<'_, PyArray3<u8>>> {
    let arr = Array3::from_shape_vec((img.height, img.width, 3), img.rgb)
        .map_err(|e| bad(py, format!("image: {e}")))?;
    Ok(PyArray3::from_owned_array(py, arr))
}

/// A top-row-first picture as a `(height, width, channels)` uint8 array, without copying.
fn picture_array(py: Python<'_>, p: Picture) -> PyResult<Bound<'_, PyArray3<u8>>> {
    let arr = Array3::from_shape_vec((p.height, p.width, p.channels), p.pixels)
        .map_err(|e| bad(py, format!("image: {e}")))?;
    Ok(PyArray3::from_owned_array(py, arr))
}

/// One input of a picture of several as the package hands it over: the mesh, its colour, the
/// array it is coloured by, its opacity, whether `edges` was given, and the edges' value.
type InputTuple<'py> = (
    Bound<'py, PyMesh>,
    Option<Bound<'py, PyAny>>,
    Option<String>,
    Option<f64>,
    bool,
    Option<Bound<'py, PyAny>>,
);

/// An input's own choices (as `--input FILE:key=value...`): `edges` given as `None` / `False`
/// is no edges, `True` ParaView's colour, else a colour.
fn input_style(py: Python<'_>, i: usize, t: &InputTuple<'_>) -> PyResult<InputStyle> {
    let (_, color, color_by, opacity, edges_given, edges) = t;
    let what = |key: &str| format!("inputs[{i}] {key}");
    // A colour that does not parse: the message names the entry and its key.
    let color_named = |key: &str, c: &Bound<'_, PyAny>| {
        color_of(py, &what(key), c).map_err(|e| {
            if e.is_instance_of::<PyTypeError>(py) {
                e
            } else {
                bad(py, format!("{}: {}", what(key), e.value(py)))
            }
        })
    };
    Ok(InputStyle {
        color: match color.as_ref().filter(|c| !c.is_none()) {
            Some(c) => Some(color_named("color", c)?),
            None => None,
        },
        color_by: color_by.clone(),
        opacity: *opacity,
        edges: match (edges_given, edges.as_ref().filter(|e| !e.is_none())) {
            (false, _) => None,
            (true, None) => Some(None),
            (true, Some(e)) => Some(match e.extract::<bool>() {
                Ok(false) => None,
                Ok(true) => Some(meshshot_core::framing::EdgeStyle::default().color),
                Err(_) => Some(color_named("edges", e)?),
            }),
        },
    })
}

/// A picture-of-several error as the command line words it, the input named by its index.
fn picture_api_err(e: PictureError) -> ApiError {
    match e {
        PictureError::Framing {
            input: None,
            source,
        } => ApiError::Framing(source),
        PictureError::Framing {
            input: Some(i),
            source,
        } => ApiError::Invalid(format!("inputs[{i}]: {}", one_line(&source))),
        PictureError::Scene { input, source } => ApiError::Invalid(format!(
            "inputs[{input}]: building the scene: {}",
            one_line(&source)
        )),
        other => ApiError::Invalid(other.to_string()),
    }
}

/// The render behind `meshshot.render` (the package's wrapper documents the options): the
/// image and a dict of what happened (stage times, triangle counts, clamped scalars). With
/// `inputs` (and no `mesh`), the picture of several meshes `meshshot render --input ...` makes:
/// each input its own scene with its own choices over the shared ones, framed on the union.
#[pyfunction]
#[pyo3(signature = (mesh, *, size, camera, shading, color_by, cmap, range, light, ka, kd, ks,
    alpha, one_sided, renormalize, background, line_width, point_size, resolution, threads, plain,
    color=None, log_scale=false, projection=None, parallel_scale=None, view=None, zoom=1.0,
    ssaa=1, transparent=false, scalar_bar=false, scalar_bar_position=None, scalar_bar_ticks=5,
    title=None, text_color=None, lighting=None, edges=None, edge_width=1, opacity=1.0,
    inputs=None))]
#[allow(clippy::too_many_arguments)]
fn _render<'py>(
    py: Python<'py>,
    mesh: Option<&Bound<'py, PyMesh>>,
    size: &Bound<'py, PyAny>,
    camera: Option<&Bound<'py, PyAny>>,
    shading: &Bound<'py, PyAny>,
    color_by: Option<String>,
    cmap: Option<&Bound<'py, PyAny>>,
    range: Option<&Bound<'py, PyAny>>,
    light: Option<&Bound<'py, PyAny>>,
    ka: Option<f64>,
    kd: Option<f64>,
    ks: Option<f64>,
    alpha: Option<f64>,
    one_sided: bool,
    renormalize: bool,
    background: Option<&Bound<'py, PyAny>>,
    line_width: u32,
    point_size: u32,
    resolution: usize,
    threads: usize,
    plain: bool,
    color: Option<&Bound<'py, PyAny>>,
    log_scale: bool,
    projection: Option<&Bound<'py, PyAny>>,
    parallel_scale: Option<f64>,
    view: Option<&Bound<'py, PyAny>>,
    zoom: f64,
    ssaa: usize,
    transparent: bool,
    scalar_bar: bool,
    scalar_bar_position: Option<&Bound<'py, PyAny>>,
    scalar_bar_ticks: usize,
    title: Option<String>,
    text_color: Option<&Bound<'py, PyAny>>,
    lighting: Option<&Bound<'py, PyAny>>,
    edges: Option<&Bound<'py, PyAny>>,
    edge_width: u32,
    opacity: f64,
    inputs: Option<Vec<InputTuple<'py>>>,
) -> PyResult<(Bound<'py, PyArray3<u8>>, Bound<'py, PyDict>)> {
    if !(1..=8).contains(&ssaa) {
        return Err(bad(py, format!("ssaa {ssaa}: must be 1 to 8")));
    }
    if !(3..=7).contains(&scalar_bar_ticks) {
        return Err(bad(
            py,
            format!("scalar_bar_ticks {scalar_bar_ticks}: must be 3 to 7"),
        ));
    }
    let position = match scalar_bar_position.filter(|p| !p.is_none()) {
        Some(p) => named_of::<BarPosition>(py, "scalar_bar_position", p)?,
        None => BarPosition::Right,
    };
    let text_color = match text_color.filter(|c| !c.is_none()) {
        Some(c) => Some(color_of(py, "text_color", c)?),
        None => None,
    };
    for (name, px) in [
        ("line_width", line_width),
        ("point_size", point_size),
        ("edge_width", edge_width),
    ] {
        if !(1..=64).contains(&px) {
            return Err(bad(py, format!("{name} {px}: must be 1 to 64 pixels")));
        }
    }
    let defaults = ViewSpec::default();
    let size = size_of(py, size)?;
    let spec = ViewSpec {
        width: size.width,
        height: size.height,
        camera: camera_of(py, camera)?,
        shading: named_of::<ShadingMode>(py, "shading", shading)?,
        color_by,
        color_map: cmap
            .filter(|c| !c.is_none())
            .map(|c| named_of::<MapName>(py, "cmap", c))
            .transpose()?,
        range: range
            .filter(|r| !r.is_none())
            .map(|r| range_of(py, r))
            .transpose()?,
        light: light
            .filter(|l| !l.is_none())
            .map(|l| vec3_of(py, "light", l))
            .transpose()?,
        ka: ka.unwrap_or(defaults.ka),
        kd: kd.unwrap_or(defaults.kd),
        ks: ks.unwrap_or(defaults.ks),
        alpha: alpha.unwrap_or(defaults.alpha),
        two_sided: !one_sided,
        renormalize,
        background: match background.filter(|b| !b.is_none()) {
            Some(b) => color_of(py, "background", b)?,
            None => defaults.background,
        },
        line_width,
        point_size,
        color: match color.filter(|c| !c.is_none()) {
            Some(c) => Some(color_of(py, "color", c)?),
            None => None,
        },
        log_scale,
        projection: match projection.filter(|p| !p.is_none()) {
            Some(p) => named_of::<ProjectionKind>(py, "projection", p)?,
            None => ProjectionKind::default(),
        },
        parallel_scale,
        view: view
            .filter(|v| !v.is_none())
            .map(|v| named_of::<ViewPreset>(py, "view", v))
            .transpose()?,
        zoom,
        ssaa,
        transparent,
        lighting: match lighting.filter(|l| !l.is_none()) {
            Some(l) => named_of::<LightingPreset>(py, "lighting", l)?,
            None => LightingPreset::default(),
        },
        // `edges=True`: ParaView's edge colour; a colour: that one; None / False: no edges.
        edges: match edges.filter(|e| !e.is_none()) {
            None => None,
            Some(e) => match e.extract::<bool>() {
                Ok(false) => None,
                Ok(true) => Some(meshshot_core::framing::EdgeStyle {
                    width: edge_width,
                    ..Default::default()
                }),
                Err(_) => Some(meshshot_core::framing::EdgeStyle {
                    color: color_of(py, "edges", e)?,
                    width: edge_width,
                }),
            },
        },
        opacity,
    };
    // What needs no mesh is checked first, as the command line does.
    spec.validate().map_err(|e| framing_err(py, &e))?;
    api::check_image_memory(spec.width * ssaa, spec.height * ssaa).map_err(|e| api_err(py, e))?;
    let several: Option<Vec<(Arc<Mesh>, InputStyle)>> = match &inputs {
        None => None,
        Some(list) => Some(
            list.iter()
                .enumerate()
                .map(|(i, t)| Ok((t.0.get().mesh.clone(), input_style(py, i, t)?)))
                .collect::<PyResult<Vec<_>>>()?,
        ),
    };
    if several.as_ref().is_some_and(|s| s.is_empty()) {
        return Err(bad(py, "inputs: the list of meshes is empty"));
    }
    let mesh = mesh.map(|m| m.get().mesh.clone());
    let path = render_path(plain, threads);
    let choice = OverlaySpec {
        title,
        scalar_bar,
        position,
        ticks: scalar_bar_ticks,
        text_color,
    };
    let outcome = py.detach(move || -> Result<_, ApiError> {
        if let Some(several) = several {
            return render_several(&several, &spec, path, edge_width, choice);
        }
        let t0 = Instant::now();
        let mesh = match mesh {
            Some(m) => m,
            None => Arc::new(api::demo_mesh(resolution)?),
        };
        let t1 = Instant::now();
        // A mesh too big for one scene is drawn in chunks (the same bytes, less memory).
        let chunked = match path {
            RenderPath::Fast { threads } => {
                api::view_in_chunks(&mesh, &spec, threads, ChunkLimits::default())
            }
            RenderPath::Plain => None,
        };
        let (fb, scene_stats, t2) = match chunked {
            Some(done) => {
                let done = done?;
                (done.framebuffer, done.scene_stats, t1 + done.build)
            }
            None => {
                let (scene, render_opts) = api::view_scene(&mesh, &spec)?;
                let t2 = Instant::now();
                (render(&scene, &render_opts, path), scene.stats, t2)
            }
        };
        let t3 = Instant::now();
        let covered = fb.depth.iter().filter(|&&d| d != -1.0).count();
        // As `meshshot render`: the plain image, or the finished picture (filtered down by
        // `ssaa`, RGBA when transparent, the title and scalar bar drawn on it).
        let overlay = api::overlay(choice, spec.background, || {
            meshshot_core::framing::scalar_bar_source(&mesh, &spec)
        })
        .map_err(|e| match e {
            OverlayError::Source(e) => ApiError::from(e),
            OverlayError::NoScalar => ApiError::Invalid(
                "scalar_bar: the mesh is not coloured by a scalar (it has a solid colour or a colour array); see color_by".into(),
            ),
        })?;
        let mut img = meshshot_core::postprocess::finish(&fb, ssaa, transparent);
        meshshot_core::overlay::draw(&mut img, &overlay);
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        let stats = (
            [ms(t0, t1), ms(t1, t2), ms(t2, t3)],
            [
                scene_stats.input_triangles,
                scene_stats.behind_eye,
                scene_stats.nonfinite,
                covered,
            ],
            vec![meshshot_core::framing::clamped_scalars(&mesh, &spec)?],
        );
        Ok((img, stats))
    });
    let (img, ([load_ms, setup_ms, render_ms], [input, behind, nonfinite, covered], clamped)) =
        outcome.map_err(|e| api_err(py, e))?;
    let info = PyDict::new(py);
    info.set_item("demo_ms", load_ms)?;
    info.set_item("setup_ms", setup_ms)?;
    info.set_item("render_ms", render_ms)?;
    info.set_item("input_triangles", input)?;
    info.set_item("behind_eye", behind)?;
    info.set_item("nonfinite", nonfinite)?;
    info.set_item("covered_pixels", covered)?;
    // `(count, lo, hi)` for each input (one, or each of `inputs`): the scalars outside the
    // colour map's range (an end is inside); `None` for an input not coloured by a scalar.
    info.set_item("clamped_scalars", clamped)?;
    Ok((picture_array(py, img)?, info))
}

/// What [`_render`] computes for a picture of several inputs (without the GIL): the finished
/// picture and the same account as one mesh's, with each input's clamped scalars.
fn render_several(
    several: &[(Arc<Mesh>, InputStyle)],
    spec: &ViewSpec,
    path: RenderPath,
    edge_width: u32,
    choice: OverlaySpec,
) -> Result<RenderAccount, ApiError> {
    let t1 = Instant::now();
    let inputs: Vec<(&Mesh, ViewSpec)> = several
        .iter()
        // An input's `edges` are drawn at `edge_width`, with or without the shared edges (as
        // `render --input FILE:edges=C --edge-width W`).
        .map(|(m, style)| (m.as_ref(), style.apply_with_width(spec, edge_width)))
        .collect();
    let (scene, render_opts) = scene_of_inputs(&inputs, spec).map_err(picture_api_err)?;
    let t2 = Instant::now();
    let fb = render(&scene, &render_opts, path);
    let t3 = Instant::now();
    let covered = fb.depth.iter().filter(|&&d| d != -1.0).count();
    let sources = input_color_sources(&inputs).map_err(picture_api_err)?;
    let overlay = api::overlay(choice, spec.background, || {
        Ok::<_, Infallible>(api::field_source(&sources))
    })
    .map_err(|e| match e {
        OverlayError::Source(never) => match never {},
        OverlayError::NoScalar => ApiError::Invalid(
            "scalar_bar: no input is coloured by a scalar (each has a solid colour or a colour array); see color_by".into(),
        ),
    })?;
    let mut img = meshshot_core::postprocess::finish(&fb, spec.ssaa, spec.transparent);
    meshshot_core::overlay::draw(&mut img, &overlay);
    let clamped = inputs
        .iter()
        .zip(sources)
        .map(|((m, _), source)| clamped_by(m, source))
        .collect();
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    Ok((
        img,
        (
            [0.0, ms(t1, t2), ms(t2, t3)],
            [
                scene.stats.input_triangles,
                scene.stats.behind_eye,
                scene.stats.nonfinite,
                covered,
            ],
            clamped,
        ),
    ))
}

/// A render's picture and account: stage times (demo, setup, render, ms), triangle counts
/// (input, behind the eye, non-finite, covered pixels) and each input's clamped scalars.
type RenderAccount = (
    Picture,
    ([f64; 3], [usize; 4], Vec<Option<(usize, f64, f64)>>),
);

/// `save_image(image, path, compression)`: a `(height, width, 3 or 4)` uint8 C-contiguous array
/// (top row first) written as PNG or PNM by the extension, atomically, as the CLI writes it.
#[pyfunction]
#[pyo3(signature = (image, path, compression="fast"))]
fn _save_image(
    py: Python<'_>,
    image: PyReadonlyArray3<u8>,
    path: PathBuf,
    compression: &str,
) -> PyResult<()> {
    let compression = PngCompression::from_name(compression).map_err(|e| bad(py, e.to_string()))?;
    let shape = image.shape().to_vec();
    if shape[2] != 3 && shape[2] != 4 {
        return Err(bad(
            py,
            format!("image: {} channels, expected 3 (RGB) or 4 (RGBA)", shape[2]),
        ));
    }
    let bytes = image
        .as_slice()
        .map_err(|e| bad(py, format!("image: {e}")))?
        .to_vec();
    if shape[2] == 4 {
        let pic = Picture {
            width: shape[1],
            height: shape[0],
            channels: 4,
            pixels: bytes,
        };
        return py
            .detach(|| write_picture(&pic, &path, compression))
            .map_err(|e| to_py(py, &e));
    }
    let img = RgbImage {
        width: shape[1],
        height: shape[0],
        rgb: bytes,
    };
    py.detach(|| write_image(&img, &path, compression))
        .map_err(|e| to_py(py, &e))
}

/// Checks an output image path before any work (extension, folder), as the command line does.
#[pyfunction]
fn _check_output(py: Python<'_>, path: PathBuf) -> PyResult<()> {
    api::check_image_output(&path)
        .map(|_| ())
        .map_err(|e| api_err(py, e))
}

/// The course image behind `meshshot.course`.
#[pyfunction]
#[pyo3(signature = (project, *, edition, input, frame, frames, phase, threads, plain))]
#[allow(clippy::too_many_arguments)]
fn _course<'py>(
    py: Python<'py>,
    project: &Bound<'py, PyAny>,
    edition: &Bound<'py, PyAny>,
    input: Option<&Bound<'py, PyMesh>>,
    frame: i64,
    frames: i64,
    phase: u8,
    threads: usize,
    plain: bool,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let spec = CourseSpec {
        project: named_of::<CourseProject>(py, "project", project)?,
        edition: named_of::<Edition>(py, "edition", edition)?,
        phase,
        frame,
        frames,
    };
    // The course presets take the mesh by value; a copy keeps the caller's Mesh intact.
    let input = input.map(|m| (*m.get().mesh).clone());
    let path = render_path(plain, threads);
    let img = py
        .detach(move || api::course_image(&spec, input, path))
        .map_err(|e| api_err(py, e))?;
    image_array(py, img)
}

/// Raises a library error on purpose: for the package's tests of error translation.
#[pyfunction]
fn _raise_test_error(py: Python<'_>, which: &str) -> PyResult<()> {
    match which {
        "os" => Err(to_py(
            py,
            &ReadError::io("nowhere.vtk", std::io::Error::from_raw_os_error(2)),
        )),
        "panic" => panic!("a deliberate panic in meshshot's extension"),
        _ => Err(bad(py, "a deliberate meshshot error")),
    }
}

#[pymodule]
fn _meshshot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMesh>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(demo_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(_build_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(_render, m)?)?;
    m.add_function(wrap_pyfunction!(_save_image, m)?)?;
    m.add_function(wrap_pyfunction!(_check_output, m)?)?;
    m.add_function(wrap_pyfunction!(_course, m)?)?;
    m.add_function(wrap_pyfunction!(_raise_test_error, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "SHADING_MODES",
        ShadingMode::NAMES
            .iter()
            .map(|(n, _)| *n)
            .collect::<Vec<_>>(),
    )?;
    m.add(
        "COLOR_MAPS",
        MapName::NAMES.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
    )?;
    m.add(
        "EDITIONS",
        Edition::NAMES.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
    )?;
    Ok(())
}
