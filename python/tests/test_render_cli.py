"""`meshshot.render` against `meshshot render`: for every kind of input and option, the numpy
array equals, byte for byte, the PNG the command line writes for the same data and options.
The files the CLI reads are written by PyVista's (VTK's), trimesh's and meshio's own writers."""

import meshio
import numpy as np
import pytest
import pyvista as pv
import trimesh

import meshshot
from conftest import assert_same_image, decode_png

SMALL = ["--size", "160x120"]


def test_demo_scene_with_the_cli_defaults(cli):
    # No option at all: 1000x1000, orbit:0/1000, Phong, the demo isosurface at resolution 96.
    got = meshshot.render(None)
    assert got.shape == (1000, 1000, 3) and got.dtype == np.uint8
    assert got.flags["C_CONTIGUOUS"]
    assert_same_image(got, cli.render())


def test_demo_scene_small_and_resolution(cli):
    assert_same_image(meshshot.render(None, size=(160, 120)), cli.render(*SMALL))
    assert_same_image(
        meshshot.render(None, size="160x120", resolution=20),
        cli.render(*SMALL, "--resolution", "20"),
    )


def _elevated_sphere():
    s = pv.Sphere(theta_resolution=24, phi_resolution=18)
    return s.elevation()  # active point scalars "Elevation", normals "Normals"


def test_legacy_vtk_path(cli, tmp_path):
    path = tmp_path / "sphere.vtk"
    _elevated_sphere().save(path)  # VTK's legacy writer (binary, version 5.1)
    assert_same_image(meshshot.render(path, size=(160, 120)), cli.render(path, *SMALL))
    assert_same_image(meshshot.render(str(path), size=(160, 120)), cli.render(path, *SMALL))
    assert_same_image(meshshot.render(meshshot.read(path), size=(160, 120)), cli.render(path, *SMALL))


def test_legacy_vtk_ascii_path(cli, tmp_path):
    path = tmp_path / "sphere_ascii.vtk"
    _elevated_sphere().save(path, binary=False)
    assert_same_image(meshshot.render(path, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_sphere_in_memory(cli, tmp_path):
    # Binary: VTK's ASCII writer rounds float32 values (to about 7 digits), so an ASCII file
    # holds other numbers than the data set.
    s = pv.Sphere()
    path = tmp_path / "s.vtk"
    s.save(path)
    assert_same_image(meshshot.render(s, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_scalars_normals_and_field_arrays(cli, tmp_path):
    s = _elevated_sphere()
    s.point_data["other"] = np.arange(s.n_points, dtype=np.int32)  # written as a FIELD array
    s.set_active_scalars("Elevation")
    s.cell_data["cell_id"] = np.arange(s.n_cells, dtype=np.float64)
    path = tmp_path / "s.vtk"
    s.save(path)
    assert_same_image(meshshot.render(s, size=(160, 120)), cli.render(path, *SMALL))
    # Colouring by a FIELD array by name works on both sides.
    assert_same_image(
        meshshot.render(s, size=(160, 120), color_by="other"),
        cli.render(path, *SMALL, "--color-by", "other"),
    )
    m = meshshot.as_mesh(s)
    assert set(m.point_arrays) == {"Elevation", "Normals", "other"}
    np.testing.assert_array_equal(m.cell_arrays["cell_id"], s.cell_data["cell_id"])


def test_pyvista_colour_bytes(cli, tmp_path):
    s = pv.Sphere(theta_resolution=16, phi_resolution=12)
    rng = np.random.default_rng(7)
    s.point_data["rgb"] = rng.integers(0, 256, size=(s.n_points, 3), dtype=np.uint8)
    s.set_active_scalars("rgb")  # VTK writes uint8 active scalars as COLOR_SCALARS
    path = tmp_path / "rgb.vtk"
    s.save(path)
    assert "COLOR_SCALARS rgb 3" in path.read_bytes().decode("latin-1")
    assert_same_image(meshshot.render(s, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_polygons_lines_and_strips(cli, tmp_path):
    plane = pv.Plane(i_resolution=5, j_resolution=4)  # quads
    line = pv.Line((0, 0, 1), (1, 1, 1), resolution=4)
    strip = pv.PolyData(
        np.array([[0, 0, -1], [1, 0, -1], [0, 1, -1], [1, 1, -1], [0, 2, -1]], float),
        strips=np.array([5, 0, 1, 2, 3, 4]),
    )
    merged = plane.merge(line, merge_points=False).merge(strip, merge_points=False)
    assert merged.n_cells > 0
    for mesh in (plane, pv.PolyData(merged.points, faces=merged.faces, lines=merged.lines, strips=merged.strips)):
        path = tmp_path / "poly.vtk"
        mesh.save(path)
        assert_same_image(meshshot.render(mesh, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_unstructured_grid(cli, tmp_path):
    grid = pv.ImageData(dimensions=(4, 3, 3)).cast_to_unstructured_grid()  # hexahedra
    grid.point_data["d"] = np.linalg.norm(grid.points - 1.0, axis=1)
    tet = pv.examples.cells.Tetrahedron() if hasattr(pv, "examples") else None
    path = tmp_path / "ug.vtk"
    grid.save(path)
    assert_same_image(meshshot.render(grid, size=(160, 120)), cli.render(path, *SMALL))
    if tet is not None:
        path = tmp_path / "tet.vtk"
        tet.save(path)
        assert_same_image(meshshot.render(tet, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_polyhedron(cli, tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    faces = [4, 3, 0, 1, 2, 3, 0, 1, 3, 3, 0, 2, 3, 3, 1, 2, 3]
    grid = pv.UnstructuredGrid(np.array([len(faces)] + faces), np.array([42], np.uint8), pts)
    path = tmp_path / "polyhedron.vtk"
    grid.save(path)
    assert_same_image(meshshot.render(grid, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_image_data(cli, tmp_path):
    img = pv.ImageData(dimensions=(6, 5, 4), spacing=(0.5, 1.0, 0.25), origin=(1, 2, 3))
    img.point_data["v"] = np.arange(img.n_points, dtype=np.float32)
    path = tmp_path / "img.vtk"
    img.save(path)  # legacy STRUCTURED_POINTS
    assert_same_image(meshshot.render(img, size=(160, 120)), cli.render(path, *SMALL))


def test_pyvista_multiblock_equals_its_blocks_appended(cli, tmp_path):
    a = pv.Sphere(center=(0, 0, 0), radius=0.5).elevation()
    b = pv.Cube(center=(1.5, 0, 0))
    mb = pv.MultiBlock({"a": a, "b": b})
    both = meshshot.render(mb, size=(160, 120))
    # The same blocks as one file: VTK's append (points renumbered, cells in block order).
    merged = a.merge(b, merge_points=False)
    path = tmp_path / "merged.vtk"
    pv.PolyData(merged.points, faces=merged.faces).save(path)
    assert both.shape == (120, 160, 3)
    assert (both != 0).any()
    # Geometry equal; colour differs (b has no Elevation), so compare the covered pixels.
    cli_img = cli.render(path, *SMALL)
    np.testing.assert_array_equal(np.any(both != 0, axis=-1), np.any(cli_img != 0, axis=-1))


def test_trimesh_box_as_stl_and_ply(cli, tmp_path):
    box = trimesh.creation.box()
    stl = tmp_path / "box.stl"
    box.export(stl)
    ply = tmp_path / "box.ply"
    ply.write_bytes(trimesh.exchange.ply.export_ply(box, vertex_normal=False))
    got = meshshot.render(box, size=(160, 120))
    assert_same_image(got, cli.render(stl, *SMALL))
    assert_same_image(got, cli.render(ply, *SMALL))


def test_trimesh_vertex_colours(cli, tmp_path):
    ico = trimesh.creation.icosphere(subdivisions=2)
    # PLY holds float32 coordinates: give the mesh values float32 can hold, so both sides match.
    ico = trimesh.Trimesh(ico.vertices.astype(np.float32).astype(np.float64), ico.faces, process=False)
    rng = np.random.default_rng(3)
    ico.visual.vertex_colors = rng.integers(0, 256, size=(len(ico.vertices), 4), dtype=np.uint8)
    assert ico.visual.kind == "vertex"
    ply = tmp_path / "ico.ply"
    ply.write_bytes(trimesh.exchange.ply.export_ply(ico, vertex_normal=False))
    assert_same_image(meshshot.render(ico, size=(160, 120)), cli.render(ply, *SMALL))


def test_meshio_mesh_with_cell_data(cli, tmp_path):
    points = np.array(
        [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0.2], [1, 1, 0.5], [2, 1, 0.1], [0.5, 2, 0.3], [1.5, 2, 0.9]],
        dtype=np.float64,
    )
    cells = [
        ("triangle", np.array([[0, 1, 4], [0, 4, 3], [3, 4, 6]])),
        ("quad", np.array([[1, 2, 5, 4], [4, 5, 7, 6]])),
    ]
    m = meshio.Mesh(
        points,
        cells,
        point_data={"t": np.linspace(1.0, 5.0, len(points))},
        cell_data={"region": [np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0])]},
    )
    path = tmp_path / "m.vtk"
    meshio.write(path, m)  # meshio's legacy writer (5.1, FIELD arrays)
    assert_same_image(meshshot.render(m, size=(160, 120)), cli.render(path, *SMALL))
    assert_same_image(
        meshshot.render(m, size=(160, 120), color_by="t"),
        cli.render(path, *SMALL, "--color-by", "t"),
    )
    mesh = meshshot.as_mesh(m)
    np.testing.assert_array_equal(mesh.cell_arrays["region"], [1, 2, 3, 4, 5])
    # Two quads become four triangles, each keeping its cell.
    np.testing.assert_array_equal(mesh.triangle_cells, [0, 1, 2, 3, 3, 4, 4])


def test_meshio_wedge_order(cli, tmp_path):
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1]], float)
    m = meshio.Mesh(points, [("wedge", np.array([[0, 1, 2, 3, 4, 5]]))])
    path = tmp_path / "w.vtk"
    meshio.write(path, m)
    assert_same_image(meshshot.render(m, size=(160, 120)), cli.render(path, *SMALL))


def test_numpy_arrays(cli, tmp_path):
    sphere = pv.Sphere(theta_resolution=20, phi_resolution=14)
    points = np.asarray(sphere.points, dtype=np.float64)
    triangles = sphere.faces.reshape(-1, 4)[:, 1:]
    path = tmp_path / "arrays.vtk"
    meshio.write(path, meshio.Mesh(points, [("triangle", triangles)]))
    want = cli.render(path, *SMALL)
    assert_same_image(meshshot.render((points, triangles), size=(160, 120)), want)
    assert_same_image(meshshot.render([points.tolist(), triangles.astype(np.uint32)], size=(160, 120)), want)
    assert_same_image(meshshot.render(meshshot.Mesh(points, triangles), size=(160, 120)), want)
    # A point scalar: the first one colours the mesh, as a SCALARS array in a file does.
    t = points[:, 2] * 3.0
    mesh = meshshot.Mesh(points, triangles, point_arrays={"t": t})
    pd = pv.PolyData(points, faces=sphere.faces)
    pd.point_data["t"] = t
    path2 = tmp_path / "arrays_t.vtk"
    pd.save(path2)
    assert_same_image(meshshot.render(mesh, size=(160, 120)), cli.render(path2, *SMALL))


@pytest.fixture
def sphere_file(tmp_path):
    path = tmp_path / "sphere.vtk"
    _elevated_sphere().save(path)
    return path


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        ({"camera": "orbit:250/1000"}, ["--camera", "orbit:250/1000"]),
        ({"camera": "orbit:1000/1000"}, ["--camera", "orbit:1000/1000"]),
        (
            {"camera": "eye=0.3,2,4:focus=0,0,0:up=0,1,0:angle=40"},
            ["--camera", "eye=0.3,2,4:focus=0,0,0:up=0,1,0:angle=40"],
        ),
        (
            {"camera": {"eye": (0.3, 2, 4), "focus": [0, 0, 0], "up": (0, 1, 0), "angle": 40}},
            ["--camera", "eye=0.3,2,4:focus=0,0,0:up=0,1,0:angle=40"],
        ),
        ({"camera": {"eye": np.array([3.0, -1, 2]), "focus": (0, 0.1, 0)}}, ["--camera", "eye=3,-1,2:focus=0,0.1,0"]),
        ({"shading": "gouraud"}, ["--shading", "gouraud"]),
        ({"shading": "flat"}, ["--shading", "flat"]),
        ({"shading": "none"}, ["--shading", "none"]),
        ({"cmap": "gray"}, ["--color-map", "gray"]),
        ({"color_map": "course"}, ["--color-map", "course"]),
        ({"range": (-0.2, 0.3)}, ["--range=-0.2,0.3"]),
        ({"light": (1, 1, 0.5)}, ["--light", "1,1,0.5"]),
        ({"ka": 0.1, "kd": 0.5, "ks": 2.0, "alpha": 7.5}, ["--ka", "0.1", "--kd", "0.5", "--ks", "2", "--alpha", "7.5"]),
        ({"one_sided": True, "light": (0, 0, -1)}, ["--one-sided", "--light=0,0,-1"]),
        ({"renormalize": False}, ["--renormalize", "false"]),
        ({"background": "#102030"}, ["--background", "#102030"]),
        ({"background": (16, 32, 48)}, ["--background", "16,32,48"]),
        ({"background": "steelblue"}, ["--background", "#4682b4"]),
        ({"size": (97, 211)}, ["--size", "97x211"]),
        ({"color_by": "Elevation", "shading": "gouraud", "threads": 1}, ["--color-by", "Elevation", "--shading", "gouraud", "--threads", "1"]),
        ({"plain": True}, ["--plain"]),
    ],
)
def test_options(cli, sphere_file, kwargs, flags):
    kwargs = dict(kwargs)
    size = kwargs.pop("size", (160, 120))
    size_flags = [] if "--size" in flags else SMALL
    got = meshshot.render(sphere_file, size=size, **kwargs)
    assert_same_image(got, cli.render(sphere_file, *size_flags, *flags))


def test_threads_and_paths_give_the_same_bytes(sphere_file):
    base = meshshot.render(sphere_file, size=(300, 200), threads=0)
    for kw in ({"threads": 1}, {"threads": 2}, {"threads": 7}, {"plain": True}):
        np.testing.assert_array_equal(meshshot.render(sphere_file, size=(300, 200), **kw), base)


def test_output_file_has_the_cli_bytes(cli, sphere_file, tmp_path):
    for name, compression in (("a.png", "fast"), ("b.png", "best"), ("c.pnm", "fast")):
        out = tmp_path / f"py-{name}"
        img = meshshot.render(sphere_file, size=(160, 120), output=out, compression=compression)
        cli_out = tmp_path / f"cli-{name}"
        cli.run("render", sphere_file, *SMALL, "--compression", compression, "-o", cli_out)
        assert out.read_bytes() == cli_out.read_bytes(), name
        if name.endswith(".png"):
            np.testing.assert_array_equal(decode_png(out), img)
    # save_png writes the same file from the array.
    again = tmp_path / "again.png"
    cli_a = tmp_path / "cli-a.png"
    meshshot.save_png(meshshot.render(sphere_file, size=(160, 120)), again)
    assert again.read_bytes() == cli_a.read_bytes()


def test_contours_equal_the_cli(cli, tmp_path):
    img = pv.ImageData(dimensions=(14, 12, 10), spacing=(0.2, 0.2, 0.2), origin=(-1.3, -1.1, -0.9))
    img.point_data["r"] = np.linalg.norm(img.points, axis=1).astype(np.float32)
    img.point_data["x"] = img.points[:, 0].copy()
    img.set_active_scalars("r")
    path = tmp_path / "field.vtk"
    img.save(path)
    for kwargs, flags in (
        ({"contour": [0.8]}, ["--contour", "0.8"]),
        ({"contour": (0.5, 1.0), "contour_by": "r"}, ["--contour", "0.5,1.0", "--contour-by", "r"]),
        ({"contour": 0.1, "contour_by": "x", "shading": "flat"}, ["--contour=0.1", "--contour-by", "x", "--shading", "flat"]),
    ):
        want = cli.render(path, *SMALL, *flags)
        assert_same_image(meshshot.render(path, size=(160, 120), **kwargs), want)
        assert_same_image(meshshot.render(img, size=(160, 120), **kwargs), want)


def test_contour_errors_have_the_cli_message(cli, tmp_path):
    img = pv.ImageData(dimensions=(5, 5, 5))
    img.point_data["r"] = np.linalg.norm(img.points, axis=1)
    path = tmp_path / "field.vtk"
    img.save(path)
    for kwargs, flags in (
        ({"contour": [100.0]}, ["--contour", "100"]),
        ({"contour": [1.0], "contour_by": "nope"}, ["--contour", "1", "--contour-by", "nope"]),
    ):
        want = cli.error("render", path, "--size", "20x20", *flags, "-o", tmp_path / "x.png")
        with pytest.raises(meshshot.MeshshotError) as e:
            meshshot.render(path, size=(20, 20), **kwargs)
        assert str(e.value) == want
    with pytest.raises(meshshot.MeshshotError, match="contour needs an input mesh"):
        meshshot.render(None, contour=[1.0])
    with pytest.raises(meshshot.MeshshotError, match="contour_by needs contour"):
        meshshot.render(path, contour_by="r")
    with pytest.raises(meshshot.MeshshotError, match="contour needs the data set itself"):
        meshshot.render(meshshot.read(path), contour=[1.0])


def test_lines_and_points_equal_the_cli(cli, tmp_path):
    rng = np.random.default_rng(11)
    pts = rng.random((40, 3))
    lines = np.concatenate([[5, 0, 1, 2, 3, 4], [2, 5, 6], [3, 7, 8, 9]])
    verts = np.concatenate([[1, i] for i in range(10, 40)])
    mesh = pv.PolyData(pts, lines=lines, verts=verts)
    mesh.point_data["s"] = pts[:, 0] * 4.0
    path = tmp_path / "lp.vtk"
    mesh.save(path)
    for kwargs, flags in (
        ({}, []),
        ({"line_width": 3, "point_size": 5}, ["--line-width", "3", "--point-size", "5"]),
    ):
        assert_same_image(meshshot.render(mesh, size=(160, 120), **kwargs), cli.render(path, *SMALL, *flags))
    with pytest.raises(meshshot.MeshshotError, match="line_width 0: must be 1 to 64"):
        meshshot.render(mesh, line_width=0)
