"""`edges=`, `edge_width=` and `opacity=` of `meshshot.render` / `frames` against the command
line's `--edges`, `--edge-width` and `--opacity`: the same bytes (the file written by PyVista's,
that is VTK's, writer)."""

import pyvista as pv
import pytest

import meshshot
from conftest import assert_same_image

SMALL = ["--size", "160x120"]


def _plane(tmp_path):
    # A tilted grid of quads (each quad one cell): edges show the quads, not their triangles.
    path = tmp_path / "plane.vtk"
    pv.Plane(i_resolution=6, j_resolution=4).rotate_x(50).elevation().save(path)
    return path


def test_edges_as_the_command_line_draws_them(cli, tmp_path):
    path = _plane(tmp_path)
    assert_same_image(
        meshshot.render(path, size=(160, 120), edges=True),
        cli.render(path, *SMALL, "--edges"),
    )
    assert_same_image(
        meshshot.render(path, size=(160, 120), edges="white", edge_width=3),
        cli.render(path, *SMALL, "--edges=white", "--edge-width", "3"),
    )
    plain = meshshot.render(path, size=(160, 120))
    assert_same_image(meshshot.render(path, size=(160, 120), edges=False), plain)
    assert (meshshot.render(path, size=(160, 120), edges="white") != plain).any()


def test_frames_take_the_edges_and_opacity(cli, tmp_path):
    path = _plane(tmp_path)
    frames = list(meshshot.frames(path, 3, size=(160, 120), edges="red", opacity=0.5))
    for i, frame in enumerate(frames):
        assert_same_image(
            frame,
            cli.render(path, *SMALL, "--edges=red", "--opacity", "0.5", "--camera", f"orbit:{i}/3"),
        )


def test_bad_edge_and_opacity_values_are_refused():
    with pytest.raises(meshshot.MeshshotError, match="opacity"):
        meshshot.render(None, size=(16, 16), resolution=8, opacity=1.5)
    with pytest.raises(meshshot.MeshshotError, match="edge_width"):
        meshshot.render(None, size=(16, 16), resolution=8, edges=True, edge_width=0)
    with pytest.raises(meshshot.MeshshotError):
        meshshot.render(None, size=(16, 16), resolution=8, edges="no-such-colour")
