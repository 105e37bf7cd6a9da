"""`meshshot.read` and `meshshot.Mesh`: what the library read, checked against VTK's own
reading of the same file (through PyVista); `info()` against `meshshot info`; the in-memory
adapters against the file each package writes; what is and is not copied."""

import meshio
import numpy as np
import pyvista as pv
import trimesh

import meshshot
from meshshot import _adapt


def test_read_matches_vtk(tmp_path):
    s = pv.Sphere(theta_resolution=10, phi_resolution=7).elevation()
    path = tmp_path / "s.vtk"
    s.save(path)
    vtk_side = pv.read(path)  # VTK's reader: the reference
    m = meshshot.read(path)
    assert isinstance(m, meshshot.Mesh)
    assert m.points.dtype == np.float64 and m.points.shape == (vtk_side.n_points, 3)
    np.testing.assert_array_equal(m.points, np.asarray(vtk_side.points, dtype=np.float64))
    assert m.triangles.dtype == np.uint32
    np.testing.assert_array_equal(m.triangles, vtk_side.faces.reshape(-1, 4)[:, 1:])
    np.testing.assert_array_equal(m.point_arrays["Elevation"], vtk_side.point_data["Elevation"])
    np.testing.assert_array_equal(m.point_arrays["Normals"], vtk_side.point_data["Normals"])
    assert m.point_arrays["Normals"].shape == (vtk_side.n_points, 3)
    np.testing.assert_array_equal(m.triangle_cells, np.arange(vtk_side.n_cells))
    assert m.n_points == vtk_side.n_points and m.n_triangles == vtk_side.n_cells
    lo, hi = m.bounds()
    b = vtk_side.bounds
    np.testing.assert_array_equal(lo, (b[0], b[2], b[4]))
    np.testing.assert_array_equal(hi, (b[1], b[3], b[5]))
    assert "legacy VTK" in m.format
    assert "points" in repr(m)


def test_info_is_the_cli_report(cli, tmp_path):
    path = tmp_path / "s.vtk"
    pv.Sphere(theta_resolution=10, phi_resolution=7).elevation().save(path)
    assert meshshot.read(path).info() == cli.run("info", path).stdout


def _report_without_format(text):
    return [line for line in text.splitlines() if not line.startswith("format:")]


def test_in_memory_meshes_hold_what_their_files_hold(tmp_path):
    # The same report (cells, drawn primitives, arrays and their types) as the file each
    # package's own writer makes; only the format line differs.
    s = pv.Sphere(theta_resolution=10, phi_resolution=7).elevation()
    s.cell_data["c"] = np.arange(s.n_cells, dtype=np.int32)
    s.point_data["f"] = np.ones(s.n_points, dtype=np.float32)
    s.set_active_scalars("Elevation")
    p = tmp_path / "s.vtk"
    s.save(p)
    assert _report_without_format(meshshot.as_mesh(s).info()) == _report_without_format(meshshot.read(p).info())

    grid = pv.ImageData(dimensions=(3, 3, 2)).cast_to_unstructured_grid()
    p = tmp_path / "g.vtk"
    grid.save(p)
    assert _report_without_format(meshshot.as_mesh(grid).info()) == _report_without_format(meshshot.read(p).info())

    m = meshio.Mesh(
        np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], float),
        [("quad", np.array([[0, 1, 2, 3]])), ("triangle", np.array([[1, 4, 2]]))],
        point_data={"u": np.arange(5.0)},
        cell_data={"k": [np.array([7.0]), np.array([9.0])]},
    )
    p = tmp_path / "m.vtk"
    meshio.write(p, m)
    assert _report_without_format(meshshot.as_mesh(m).info()) == _report_without_format(meshshot.read(p).info())


def test_trimesh_colours_are_the_ply_readers():
    box = trimesh.creation.box()
    box.visual.vertex_colors = np.tile(np.array([[255, 0, 51, 255]], np.uint8), (8, 1))
    m = meshshot.as_mesh(box)
    np.testing.assert_array_equal(m.point_arrays["RGBA"][0], [1.0, 0.0, 0.2, 1.0])
    assert meshshot.as_mesh(trimesh.creation.box()).point_arrays == {}


def test_what_is_copied():
    # float64 C-contiguous points and int64 / int32 / uint32 / uint64 C-contiguous indices are
    # handed to the library in place; anything else is converted by numpy first.
    p = np.random.default_rng(0).random((1000, 3))
    assert np.shares_memory(_adapt.points_array(p), p)
    assert not np.shares_memory(_adapt.points_array(p.astype(np.float32)), p)
    f = np.asfortranarray(p)
    assert not np.shares_memory(_adapt.points_array(f), f)
    for dtype in (np.int64, np.int32, np.uint32, np.uint64):
        t = np.arange(30, dtype=dtype).reshape(10, 3)
        assert np.shares_memory(_adapt.index_array(t, "t"), t), dtype
    t16 = np.arange(30, dtype=np.int16).reshape(10, 3)
    assert _adapt.index_array(t16, "t").dtype == np.int64
    # PyVista's float32 points are converted; trimesh's float64 vertices are not.
    box = trimesh.creation.box()
    v = box.vertices
    assert np.shares_memory(_adapt.points_array(v), v)


def test_mesh_arrays_are_copies():
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    m = meshshot.Mesh(pts, [[0, 1, 2]], point_arrays={"s": [1.0, 2.0, 3.0]}, cell_arrays={"c": [5.0]})
    a = m.points
    a[0, 0] = 99.0
    assert m.points[0, 0] == 0.0
    np.testing.assert_array_equal(m.point_arrays["s"], [1, 2, 3])
    np.testing.assert_array_equal(m.cell_arrays["c"], [5])
    assert m.lines.shape == (0, 2) and m.vertices.shape == (0,)


def test_demo_mesh():
    m = meshshot.demo_mesh(16)
    assert m.n_triangles > 100 and m.points.shape[1] == 3
    np.testing.assert_array_equal(meshshot.render(m, size=(40, 30)), meshshot.render(None, size=(40, 30), resolution=16))
