"""frames(), save(), diff() and PyVista's camera-position form, against render() itself and
against hand-made images."""

import numpy as np
import pytest

import meshshot


def test_frames_are_the_orbit_renders():
    mesh = meshshot.demo_mesh(8)
    got = list(meshshot.frames(mesh, 3, size=(40, 30)))
    assert len(got) == 3
    for i, img in enumerate(got):
        assert np.array_equal(img, meshshot.render(mesh, size=(40, 30), camera=f"orbit:{i}/3"))
    with pytest.raises(TypeError, match="camera"):
        next(meshshot.frames(mesh, 2, camera="orbit:0/2"))


def test_pyvista_camera_position_is_the_explicit_camera():
    mesh = meshshot.demo_mesh(8)
    a = meshshot.render(mesh, size=(40, 40), camera=[(0, -40, 30), (0, 0, 0), (0, 0, 1)])
    b = meshshot.render(mesh, size=(40, 40), camera="eye=0,-40,30:focus=0,0,0:up=0,0,1")
    assert np.array_equal(a, b)


def test_diff_counts_like_the_cli(tmp_path):
    a = np.zeros((4, 5, 3), np.uint8)
    b = a.copy()
    assert meshshot.diff(a, b).identical
    b[1, 2] = (0, 7, 3)
    b[3, 4] = (1, 0, 0)
    r = meshshot.diff(a, b)
    assert (r.differing, r.total, r.largest, r.where) == (2, 20, 7, (2, 1))
    assert "2 of 20 pixels differ (5x4); largest channel difference 7 at (2, 1)" == repr(r)
    assert not meshshot.diff(a, np.zeros((4, 6, 3), np.uint8)).identical
    # Files: save() then diff() of the file against the array it came from.
    p = tmp_path / "b.png"
    meshshot.save(p, b)
    pytest.importorskip("PIL")
    assert meshshot.diff(p, b).identical
