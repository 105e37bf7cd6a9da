"""Meshes in every accepted form in, a ``meshshot.Mesh`` out.

Paths are read by the library's readers. PyVista data sets, ``trimesh.Trimesh`` objects and
``meshio.Mesh`` objects are recognised by their attributes (none of those packages is
imported) and handed to the library as the data sets a file of theirs would hold, so that the
mesh goes through the same geometry stage as a file and draws the same: PyVista as its legacy
VTK writer (``.save("x.vtk")``) writes it, meshio as ``meshio.write("x.vtk", m)`` writes it,
trimesh as its PLY export writes it.

Copies: the library owns its mesh, so points, indices and arrays are copied once into it.
Before that, numpy converts only what does not fit: points that are float64 and C-contiguous,
and indices that are C-contiguous int64, int32, uint32 or uint64, are read in place; anything
else (float32 points, int16 indices, strided views) is first converted by numpy (one more
temporary copy). Array values are read as float64 (float32 and integers convert exactly).
"""

import os

import numpy as np

from . import _meshshot
from ._errors import MeshshotError

# VTK cell type codes (vtkCellType.h).
VERTEX, POLY_VERTEX, LINE, POLY_LINE, TRIANGLE, POLYGON = 1, 2, 3, 4, 5, 7

# meshio's cell type names and their VTK codes (meshio's own table, _vtk_common.py).
MESHIO_TO_VTK = {
    "empty": 0,
    "vertex": 1,
    "line": 3,
    "triangle": 5,
    "polygon": 7,
    "pixel": 8,
    "quad": 9,
    "tetra": 10,
    "voxel": 11,
    "hexahedron": 12,
    "wedge": 13,
    "pyramid": 14,
    "penta_prism": 15,
    "hexa_prism": 16,
    "line3": 21,
    "triangle6": 22,
    "quad8": 23,
    "tetra10": 24,
    "hexahedron20": 25,
    "wedge15": 26,
    "pyramid13": 27,
    "quad9": 28,
    "hexahedron27": 29,
    "quad6": 30,
    "wedge12": 31,
    "wedge18": 32,
    "hexahedron24": 33,
    "triangle7": 34,
    "line4": 35,
    "VTK_LAGRANGE_CURVE": 68,
    "VTK_LAGRANGE_TRIANGLE": 69,
    "VTK_LAGRANGE_QUADRILATERAL": 70,
    "VTK_LAGRANGE_TETRAHEDRON": 71,
    "VTK_LAGRANGE_HEXAHEDRON": 72,
    "VTK_LAGRANGE_WEDGE": 73,
    "VTK_LAGRANGE_PYRAMID": 74,
    "VTK_BEZIER_CURVE": 75,
    "VTK_BEZIER_TRIANGLE": 76,
    "VTK_BEZIER_QUADRILATERAL": 77,
    "VTK_BEZIER_TETRAHEDRON": 78,
    "VTK_BEZIER_HEXAHEDRON": 79,
    "VTK_BEZIER_WEDGE": 80,
    "VTK_BEZIER_PYRAMID": 81,
}

# meshio orders a linear wedge as gmsh does; its VTK writer reorders it (meshio_to_vtk_order).
MESHIO_WEDGE_TO_VTK = [0, 2, 1, 3, 5, 4]

_INDEX_TYPES = (np.int64, np.int32, np.uint32, np.uint64)

# The order vtkDataWriter writes a data set's attributes in, then its plain (FIELD) arrays.
_KIND_ORDER = {"scalars": 0, "color_scalars": 0, "vectors": 1, "normals": 2, "other": 3, "field": 4}


def points_array(points, what="points"):
    """``(n, 3)`` float64 C-contiguous (no copy when it already is; 2-D points get z = 0)."""
    p = np.asarray(points)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise MeshshotError(f"{what}: expected an (n, 3) array of x, y, z, got shape {p.shape}")
    if p.dtype.kind not in "iuf":
        raise TypeError(f"{what}: expected numbers, got dtype {p.dtype}")
    if p.shape[1] == 2:
        p = np.hstack([p, np.zeros((len(p), 1), dtype=p.dtype)])
    return np.ascontiguousarray(p, dtype=np.float64)


def index_array(a, what):
    """Flat C-contiguous indices (no copy for int64 / int32 / uint32 / uint64)."""
    c = np.asarray(a)
    if c.dtype.kind not in "iu":
        if c.size == 0:
            c = c.astype(np.int64)
        else:
            raise TypeError(f"{what}: expected integer indices, got dtype {c.dtype}")
    if not any(c.dtype == t for t in _INDEX_TYPES):
        c = c.astype(np.int64)
    return np.ascontiguousarray(c).reshape(-1)


def data_array(name, values, kind):
    """``(name, (rows, components) float64, kind, dtype name)``, or None for non-numbers."""
    v = np.asarray(values)
    if v.dtype.kind not in "biuf":
        return None  # strings and objects draw nothing
    dtype = v.dtype.name
    if v.ndim == 0:
        v = v.reshape(1, 1)
    elif v.ndim == 1:
        v = v.reshape(-1, 1)
    elif v.ndim > 2:
        v = v.reshape(len(v), -1)
    if kind == "color_scalars" and dtype == "uint8":
        # As the readers store binary colour bytes: divided by 255.
        v = v.astype(np.float64) / 255.0
    return (str(name), np.ascontiguousarray(v, dtype=np.float64), kind, dtype)


def _ordered(arrays):
    arrays = [a for a in arrays if a is not None]
    return sorted(arrays, key=lambda a: _KIND_ORDER[a[2]])


def _plain_arrays(arrays, what):
    """A user's dict of arrays: one-component arrays are scalars, uint8 arrays of 3 or 4
    components colours, every other array a plain (field) array."""
    if arrays is None:
        return []
    if not hasattr(arrays, "items"):
        raise TypeError(f"{what}: expected a dict of name -> array, got {type(arrays).__name__}")
    out = []
    for name, values in arrays.items():
        v = np.asarray(values)
        comps = 1 if v.ndim <= 1 else int(np.prod(v.shape[1:]))
        if comps == 1:
            kind = "scalars"
        elif v.dtype == np.uint8 and comps in (3, 4):
            kind = "color_scalars"
        else:
            kind = "field"
        out.append(data_array(name, v, kind))
    return _ordered(out)


def _set(kind, points, blocks, point_arrays=(), cell_arrays=(), field_arrays=(), dims=None, name=""):
    return (kind, points, dims, list(blocks), list(point_arrays), list(cell_arrays), list(field_arrays), name)


def from_arrays(points, triangles, point_arrays=None, cell_arrays=None, contour=None, contour_by=None):
    """A mesh from ``(n, 3)`` points and ``(m, 3)`` triangle indices (rows of 4 or more corners
    are polygons, of 2 segments, of 1 points); arrays have one row per point / per row of
    ``triangles``."""
    p = points_array(points)
    t = np.asarray(triangles)
    if t.ndim != 2:
        raise MeshshotError(f"triangles: expected an (m, 3) array of point indices, got shape {t.shape}")
    width = t.shape[1]
    vtk_type = {1: VERTEX, 2: LINE, 3: TRIANGLE}.get(width, POLYGON)
    block = ("fixed", index_array(t, "triangles"), vtk_type, width)
    ds = _set(
        "PolyData",
        p,
        [block],
        _plain_arrays(point_arrays, "point_arrays"),
        _plain_arrays(cell_arrays, "cell_arrays"),
    )
    return _meshshot._build_mesh("<arrays>", "numpy arrays", [ds], contour, contour_by)


# --- PyVista ------------------------------------------------------------------------------------


def _pyvista_arrays(attrs, tuples_kind):
    """A PyVista DataSetAttributes as the legacy VTK writer writes it: the active scalars as
    SCALARS (COLOR_SCALARS when uint8), the active vectors, normals and texture coordinates as
    theirs, every other array as a FIELD array."""
    roles = {}
    for attr, kind in (
        ("active_texture_coordinates_name", "other"),
        ("active_normals_name", "normals"),
        ("active_vectors_name", "vectors"),
        ("active_scalars_name", "scalars"),
    ):
        name = getattr(attrs, attr, None)
        if name is not None:
            roles.setdefault(name, kind)
    out = []
    for name in list(attrs.keys()):
        values = np.asarray(attrs[name])
        kind = roles.get(name, "field") if tuples_kind else "field"
        if kind == "scalars" and values.dtype == np.uint8:
            kind = "color_scalars"
        out.append(data_array(name, values, kind))
    return _ordered(out)


def _pyvista_kind(ds):
    name = type(ds).__name__
    if name in ("ImageData", "UniformGrid"):
        return "ImageData"
    if name == "RectilinearGrid":
        return "RectilinearGrid"
    return "StructuredGrid"


def _pyvista_sets(ds, block_name=""):
    """The data sets of a PyVista object (a MultiBlock's blocks in order)."""
    if hasattr(ds, "n_blocks") and not hasattr(ds, "points"):
        sets = []
        keys = list(ds.keys()) if hasattr(ds, "keys") else [""] * len(ds)
        for key, block in zip(keys, ds):
            if block is not None:
                sets.extend(_pyvista_sets(block, key or ""))
        return sets
    points = points_array(ds.points)
    pd = _pyvista_arrays(ds.point_data, True)
    cd = _pyvista_arrays(ds.cell_data, True)
    fd = _pyvista_arrays(ds.field_data, False) if hasattr(ds, "field_data") else []
    if all(hasattr(ds, a) for a in ("verts", "lines", "faces", "strips")):
        blocks = [
            ("padded", index_array(getattr(ds, section), section), vtk_section, None)
            for section, vtk_section in (("verts", "verts"), ("lines", "lines"), ("faces", "polys"), ("strips", "strips"))
        ]
        return [_set("PolyData", points, blocks, pd, cd, fd, name=block_name)]
    if hasattr(ds, "celltypes") and hasattr(ds, "cells"):
        types = np.ascontiguousarray(np.asarray(ds.celltypes), dtype=np.uint8)
        polyhedra = None
        if (types == 42).any() and hasattr(ds, "polyhedron_faces"):
            polyhedra = (
                index_array(ds.polyhedron_faces, "polyhedron faces"),
                index_array(ds.polyhedron_face_locations, "polyhedron face locations"),
            )
        blocks = [("typed", index_array(ds.cells, "cells"), types, polyhedra)]
        return [_set("UnstructuredGrid", points, blocks, pd, cd, fd, name=block_name)]
    if hasattr(ds, "dimensions"):
        dims = tuple(int(d) for d in ds.dimensions)
        return [_set(_pyvista_kind(ds), points, [], pd, cd, fd, dims=dims, name=block_name)]
    # A point set without cells: nothing to draw (the library says so).
    return [_set("PolyData", points, [], pd, cd, fd, name=block_name)]


def _is_pyvista(obj):
    if hasattr(obj, "n_blocks") and hasattr(obj, "keys") and not hasattr(obj, "points"):
        return True  # a MultiBlock
    return hasattr(obj, "point_data") and hasattr(obj, "cell_data") and hasattr(obj, "n_points")


# --- meshio -------------------------------------------------------------------------------------


def _is_meshio(obj):
    return hasattr(obj, "points") and hasattr(obj, "cells") and hasattr(obj, "cell_data") and hasattr(obj, "point_data")


def _meshio_set(m):
    points = points_array(m.points)
    blocks = []
    counts = []
    for block in m.cells:
        cell_type = getattr(block, "type", None)
        data = getattr(block, "data", None)
        if cell_type is None:
            cell_type, data = block[0], block[1]
        if cell_type not in MESHIO_TO_VTK:
            raise MeshshotError(
                f"meshio cell type {cell_type!r} is not supported in memory; "
                "write the mesh to a .vtu or .vtk file and render that"
            )
        d = np.asarray(data)
        if d.ndim != 2:
            raise MeshshotError(f"meshio cells {cell_type!r}: expected a 2-D array, got shape {d.shape}")
        if cell_type == "wedge":
            d = d[:, MESHIO_WEDGE_TO_VTK]
        counts.append(len(d))
        blocks.append(("fixed", index_array(d, f"meshio cells {cell_type!r}"), MESHIO_TO_VTK[cell_type], d.shape[1]))

    def padded_2d(values):
        # meshio's VTK writer pads 2-component arrays to 3.
        v = np.asarray(values)
        if v.ndim == 2 and v.shape[1] == 2:
            v = np.hstack([v, np.zeros((len(v), 1), dtype=v.dtype)])
        return v

    # meshio's VTK writer writes every array as a FIELD array (no role).
    pd = [data_array(k, padded_2d(v), "field") for k, v in m.point_data.items()]
    cd = []
    for k, per_block in m.cell_data.items():
        parts = [padded_2d(v) for v in per_block]
        if len(parts) != len(counts):
            raise MeshshotError(f"meshio cell_data {k!r}: {len(parts)} blocks for {len(counts)} cell blocks")
        parts = [p.reshape(len(p), -1) if p.ndim > 1 else p for p in parts]
        cd.append(data_array(k, np.concatenate(parts) if parts else np.zeros(0), "field"))
    return _set("UnstructuredGrid", points, blocks, _ordered(pd), _ordered(cd))


# --- trimesh ------------------------------------------------------------------------------------


def _is_trimesh(obj):
    return hasattr(obj, "vertices") and hasattr(obj, "faces")


def _trimesh_set(t):
    points = points_array(t.vertices, "vertices")
    faces = np.asarray(t.faces)
    if faces.ndim != 2 or (len(faces) and faces.shape[1] != 3):
        raise MeshshotError(f"trimesh faces: expected an (m, 3) array, got shape {faces.shape}")
    blocks = [("fixed", index_array(faces, "faces"), TRIANGLE, 3)]
    pd = []
    visual = getattr(t, "visual", None)
    if getattr(visual, "kind", None) == "vertex":
        colors = np.asarray(visual.vertex_colors)
        if colors.ndim == 2 and colors.shape[1] in (3, 4) and len(colors) == len(points):
            # As trimesh's PLY export writes them and the PLY reader names them.
            pd.append(data_array("RGBA" if colors.shape[1] == 4 else "RGB", colors, "color_scalars"))
    return _set("PolyData", points, blocks, pd)


# --- dispatch -----------------------------------------------------------------------------------


def as_mesh(obj, *, contour=None, contour_by=None):
    """Any accepted mesh in, a ``meshshot.Mesh`` out: a ``meshshot.Mesh`` (as is), a path
    (``str`` / ``os.PathLike``: read by the library), a tuple ``(points, triangles)``, a PyVista
    data set or MultiBlock, a ``meshio.Mesh``, or a ``trimesh.Trimesh``. With ``contour``
    values: the isosurfaces of the point scalar ``contour_by`` (default: the first one) instead
    of the surface."""
    values = None if contour is None else [float(v) for v in np.atleast_1d(np.asarray(contour, dtype=np.float64))]
    extra = {"contour": values, "contour_by": contour_by}
    if isinstance(obj, _meshshot.Mesh):
        if values is not None:
            raise MeshshotError(
                "contour needs the data set itself (a meshshot.Mesh holds only what is drawn): "
                "pass the path, or the PyVista, meshio or trimesh object"
            )
        return obj
    if isinstance(obj, (str, bytes, os.PathLike)):
        return _meshshot.read(os.fsdecode(obj), **extra)
    if isinstance(obj, (tuple, list)) and len(obj) == 2:
        return from_arrays(obj[0], obj[1], **extra)
    if _is_pyvista(obj):
        sets = _pyvista_sets(obj)
        return _meshshot._build_mesh(f"<PyVista {type(obj).__name__}>", f"PyVista {type(obj).__name__}", sets, **extra)
    if _is_meshio(obj):
        return _meshshot._build_mesh("<meshio Mesh>", "meshio Mesh (UNSTRUCTURED_GRID)", [_meshio_set(obj)], **extra)
    if _is_trimesh(obj):
        return _meshshot._build_mesh(f"<trimesh {type(obj).__name__}>", f"trimesh {type(obj).__name__}", [_trimesh_set(obj)], **extra)
    hint = ""
    if hasattr(obj, "geometry") and hasattr(obj, "dump"):
        hint = " (a trimesh Scene: pass scene.to_geometry() or scene.dump(concatenate=True))"
    raise TypeError(
        f"cannot render a {type(obj).__module__}.{type(obj).__name__}{hint}: expected a path, "
        "a meshshot.Mesh, (points, triangles), a PyVista data set, a meshio.Mesh or a trimesh.Trimesh"
    )
