"""Several meshes in one picture from Python: `meshshot.render([a, b], ...)` (each entry a mesh
or a `(mesh, {"color", "color_by", "opacity", "edges"})` pair) and `frames([a, b], n)` against
the command line's `render --input A[:key=value...] --input B...` and `movie`: the arrays equal
the PNGs it writes, byte for byte (the files written by PyVista's, that is VTK's, writer)."""

import numpy as np
import pyvista as pv
import pytest

import meshshot
from conftest import assert_same_image, decode_png

SMALL = ["--size", "96x72"]
PY_SMALL = dict(size=(96, 72))


def _two(tmp_path):
    # A sphere and a tilted plane beside it, each with VTK's "Elevation" point scalar (over
    # different ranges: the two share one colour map over their joint range).
    a, b = tmp_path / "sphere.vtk", tmp_path / "plane.vtk"
    pv.Sphere(theta_resolution=16, phi_resolution=12).elevation().save(a)
    pv.Plane(i_resolution=5, j_resolution=4).rotate_x(50).translate((1.2, 0.3, 0)).elevation(
        low_point=(0, -1, 0), high_point=(0, 2, 0)
    ).save(b)
    return a, b


def test_a_list_of_meshes_equals_render_with_inputs(cli, tmp_path):
    a, b = _two(tmp_path)
    want = cli.render("--input", a, "--input", b, *SMALL)
    assert_same_image(meshshot.render([a, b], **PY_SMALL), want)
    # A tuple, str paths, meshshot.Mesh and PyVista objects: the same picture.
    assert_same_image(meshshot.render((str(a), meshshot.read(b)), **PY_SMALL), want)
    assert_same_image(meshshot.render([pv.read(a), pv.read(b)], **PY_SMALL), want)
    # Both meshes are in it: not the picture of either alone.
    assert (want != cli.render("--input", a, *SMALL)).any()
    assert (want != cli.render("--input", b, *SMALL)).any()


def test_per_mesh_options_equal_the_input_options(cli, tmp_path):
    a, b = _two(tmp_path)
    got = meshshot.render(
        [(a, {"color": "red", "opacity": 0.5}), (b, {"color_by": "Elevation", "edges": "black"})],
        **PY_SMALL,
        edge_width=2,
        shading="gouraud",
    )
    want = cli.render(
        "--input", f"{a}:color=red:opacity=0.5", "--input", f"{b}:color-by=Elevation:edges=black",
        *SMALL, "--edge-width", "2", "--shading", "gouraud",
    )
    assert_same_image(got, want)
    # Shared edges, off on one mesh; a colour as a tuple.
    got = meshshot.render([(a, {"edges": False}), (b, {"color": (0, 200, 50)})], **PY_SMALL, edges=True)
    want = cli.render("--edges", "--input", f"{a}:edges=off", "--input", f"{b}:color=0,200,50", *SMALL)
    assert_same_image(got, want)


def test_the_finished_picture_of_several(cli, tmp_path):
    a, b = _two(tmp_path)
    out = tmp_path / "cli.png"
    cli.run(
        "render", "--input", a, "--input", f"{b}:edges=white", *SMALL, "--ssaa", "2",
        "--scalar-bar", "--title", "two", "--background", "transparent", "-o", out,
    )
    from PIL import Image

    with Image.open(out) as im:
        assert im.mode == "RGBA"
        want = np.asarray(im).copy()
    got = meshshot.render([a, (b, {"edges": "white"})], **PY_SMALL, ssaa=2, scalar_bar=True, title="two", transparent=True)
    assert got.shape == (72, 96, 4)
    assert_same_image(got, want)


def test_frames_of_several_equal_the_movie(cli, tmp_path):
    a, b = _two(tmp_path)
    entries = [a, (b, {"color_by": "Elevation", "opacity": 0.7})]
    frames = list(meshshot.frames(entries, 3, **PY_SMALL))
    movie = tmp_path / "movie"
    cli.run("movie", "-q", "--frames", "3", "-o", movie, "--input", a, "--input", f"{b}:color-by=Elevation:opacity=0.7", *SMALL)
    for i, frame in enumerate(frames):
        assert_same_image(frame, decode_png(movie / f"frame{i:04d}.png"))
    assert (frames[0] != frames[1]).any()


def test_points_and_triangles_stay_one_mesh(cli, tmp_path):
    # `(points, triangles)` is one mesh, not a list of two.
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)
    triangles = np.array([[0, 1, 2]], dtype=np.uint32)
    path = tmp_path / "tri.vtk"
    pv.PolyData(points, np.array([3, 0, 1, 2])).save(path)
    assert_same_image(meshshot.render((points, triangles), **PY_SMALL, color="white"), cli.render(path, *SMALL, "--color", "white"))


def test_bad_entries_are_refused(tmp_path):
    a, b = _two(tmp_path)
    with pytest.raises(TypeError, match="'colour': did you mean 'color'"):
        meshshot.render([a, (b, {"colour": "red"})], **PY_SMALL)
    with pytest.raises(meshshot.MeshshotError, match=r"inputs\[1\].*opacity"):
        meshshot.render([a, (b, {"opacity": 1.5})], **PY_SMALL)
    with pytest.raises(meshshot.MeshshotError, match=r"inputs\[0\].*nonesuch"):
        meshshot.render([(a, {"color_by": "nonesuch"}), b], **PY_SMALL)
    with pytest.raises(meshshot.MeshshotError, match=r"inputs\[1\] color"):
        meshshot.render([a, (b, {"color": "no-such-colour"})], **PY_SMALL)
    with pytest.raises(meshshot.MeshshotError, match=r"inputs\[0\] edges"):
        meshshot.render([(a, {"edges": "maybe"}), b], **PY_SMALL)
    with pytest.raises(meshshot.MeshshotError, match="empty"):
        meshshot.render([], **PY_SMALL)
    with pytest.raises(meshshot.MeshshotOSError):
        meshshot.render([a, tmp_path / "missing.vtk"], **PY_SMALL)
