"""`meshshot.course` against `meshshot course` and, where `MESHSHOT_REFDATA` is set, against
the course's own answer images."""

import os
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import meshshot
from conftest import assert_same_image, decode_png


def refdata():
    env = os.environ.get("MESHSHOT_REFDATA")
    if not env:
        pytest.skip("skipped: MESHSHOT_REFDATA not set (the course's reference images)")
    return Path(env)


def test_1a_and_1b_equal_the_cli(cli):
    for project in ("1a", "1b"):
        want, _ = cli.image("course", project)
        assert_same_image(meshshot.course(project), want)


def test_1e_and_1f_equal_the_cli(cli, tmp_path):
    path = tmp_path / "sphere.vtk"
    s = pv.Sphere(radius=8.0, theta_resolution=30, phi_resolution=20).elevation(low_point=(0, 0, -8), high_point=(0, 0, 8), scalar_range=(1.0, 5.9))
    s.save(path)
    for project, edition, frame in (("1e", "2016", 0), ("1e", "2019", 250), ("1f", "2021", 500), ("1f", "2016", 750)):
        want, _ = cli.image("course", project, "--input", path, "--edition", edition, "--frame", frame)
        got = meshshot.course(project, edition=edition, input=path, frame=frame)
        assert_same_image(got, want)
        # Any mesh form works as the input.
        assert_same_image(meshshot.course(project, edition=edition, input=s, frame=frame), want)


def test_1d_phases_equal_the_cli(cli, tmp_path):
    path = tmp_path / "tri.vtk"
    tri = pv.PolyData(
        np.array([[100, 100, 0], [300, 120, -0.5], [120, 300, 0.5], [400, 400, 0.2]], float),
        faces=np.array([3, 0, 1, 2, 3, 1, 3, 2]),
    )
    tri.point_data["hardyglobal"] = np.array([1.5, 2.5, 3.5, 5.5])
    tri.save(path)
    for phase in (1, 2, 3):
        want, _ = cli.image("course", "1d", "--input", path, "--phase", phase)
        assert_same_image(meshshot.course("1d", input=path, phase=phase), want)


def test_course_output_file(cli, tmp_path):
    out = tmp_path / "py.png"
    meshshot.course("1b", output=out)
    _, want_bytes = cli.image("course", "1b")
    assert out.read_bytes() == want_bytes


def test_course_errors():
    with pytest.raises(meshshot.MeshshotError, match="course project 1d needs an input mesh"):
        meshshot.course("1d")
    with pytest.raises(meshshot.MeshshotError, match="unknown course project '2a'"):
        meshshot.course("2a")
    with pytest.raises(meshshot.MeshshotError, match="unknown edition '2000'"):
        meshshot.course("1e", edition="2000", input=(np.eye(3), [[0, 1, 2]]))
    with pytest.raises(meshshot.MeshshotError, match="frame 1001 is outside 0..=1000"):
        meshshot.course("1f", input=(np.eye(3), [[0, 1, 2]]), frame=1001)


def test_course_answers_from_refdata():
    ref = refdata()
    assert_same_image(meshshot.course("1a"), decode_png(ref / "2016/1a/allColors.png"))
    assert_same_image(meshshot.course("1b"), decode_png(ref / "2016/1b/100triangles.png"))
    assert_same_image(
        meshshot.course("1d", input=ref / "2016/1d/proj1d_geometry.vtk"),
        decode_png(ref / "2016/1d/allTriangles.png"),
    )
