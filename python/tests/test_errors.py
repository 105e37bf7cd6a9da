"""Errors: library errors arrive as `meshshot.MeshshotError` (a ValueError) or
`meshshot.MeshshotOSError` (also an OSError) with the one-line message `meshshot` prints;
wrong keywords and types are TypeErrors; bad arrays never crash the interpreter."""

import errno
import warnings
import subprocess
import sys

import numpy as np
import pytest
import pyvista as pv

import meshshot


@pytest.fixture
def sphere_file(tmp_path):
    path = tmp_path / "sphere.vtk"
    pv.Sphere(theta_resolution=12, phi_resolution=8).save(path)
    return path


@pytest.mark.parametrize(
    "camera",
    [
        "orbit:5/2",
        "orbit:-1/10",
        "eye=0,0,5:focus=0,0,0:angle=200",
        "eye=0,0,5:focus=0,0,0:zoom=2",
        "eye=0,0,5",
        "eye=0,0,1:focus=0,0,1",
        "eye=0,0,5:focus=0,0,0:up=0,0,1",
    ],
)
def test_bad_camera_strings_raise_the_cli_message(cli, sphere_file, camera):
    want = cli.error("render", sphere_file, "--size", "20x20", "--camera", camera, "-o", sphere_file.with_suffix(".png"))
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.render(sphere_file, size=(20, 20), camera=camera)
    assert str(e.value) == want
    assert isinstance(e.value, ValueError)


def test_camera_dict_errors():
    with pytest.raises(meshshot.MeshshotError, match="unknown camera key \"zoom\""):
        meshshot.render(None, size=(8, 8), resolution=8, camera={"eye": (0, 0, 5), "focus": (0, 0, 0), "zoom": 2})
    with pytest.raises(meshshot.MeshshotError, match="the camera needs focus"):
        meshshot.render(None, size=(8, 8), resolution=8, camera={"eye": (0, 0, 5)})
    with pytest.raises(meshshot.MeshshotError, match=r"must be in \(0, 180\) degrees"):
        meshshot.render(None, size=(8, 8), resolution=8, camera={"eye": (0, 0, 5), "focus": (0, 0, 0), "angle": 180})
    with pytest.raises(meshshot.MeshshotError, match="is not a finite number"):
        meshshot.render(None, size=(8, 8), resolution=8, camera={"eye": (0, float("nan"), 5), "focus": (0, 0, 0)})
    with pytest.raises(TypeError, match="camera"):
        meshshot.render(None, size=(8, 8), resolution=8, camera=5)
    with pytest.raises(TypeError, match="camera eye"):
        meshshot.render(None, size=(8, 8), resolution=8, camera={"eye": (0, 5), "focus": (0, 0, 0)})


def test_missing_file_is_an_os_error_with_the_cli_message(cli, tmp_path):
    missing = tmp_path / "no_such_mesh.vtk"
    want = cli.error("render", missing, "-o", tmp_path / "x.png")
    for call in (lambda: meshshot.render(missing), lambda: meshshot.read(missing)):
        with pytest.raises(meshshot.MeshshotOSError) as e:
            call()
        assert str(e.value) == want
        assert isinstance(e.value, OSError) and isinstance(e.value, meshshot.MeshshotError)
        assert e.value.errno == errno.ENOENT


def test_bad_file_content_has_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.vtk"
    bad.write_bytes(b"# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0\n1 1\n")
    want = cli.error("render", bad, "-o", tmp_path / "x.png")
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.render(bad)
    assert str(e.value) == want
    assert not isinstance(e.value, OSError)


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        ({"color_by": "nope"}, ["--color-by", "nope"]),
        ({"ka": -1.0}, ["--ka=-1"]),
        ({"alpha": float("inf")}, ["--alpha", "inf"]),
        ({"light": (0, 0, 0)}, ["--light", "0,0,0"]),
    ],
)
def test_view_errors_have_the_cli_message(cli, sphere_file, kwargs, flags):
    want = cli.error("render", sphere_file, "--size", "20x20", *flags, "-o", sphere_file.with_suffix(".png"))
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.render(sphere_file, size=(20, 20), **kwargs)
    assert str(e.value) == want


def test_unknown_keywords_are_type_errors_naming_them():
    with pytest.raises(TypeError) as e:
        meshshot.render(None, size=(8, 8), kaa=1, shadows=2)
    assert "'kaa'" in str(e.value) and "'shadows'" in str(e.value) and "did you mean 'ka'" in str(e.value)
    with pytest.raises(TypeError, match="'shadng'"):
        meshshot.render(None, shadng="flat")
    with pytest.raises(TypeError, match="'cmap' and its alias 'color_map'"):
        meshshot.render(None, cmap="gray", color_map="gray")
    with pytest.raises(TypeError, match="'edtion'"):
        meshshot.course("1a", edtion="2016")


def test_bad_option_values():
    small = {"resolution": 8}
    with pytest.raises(meshshot.MeshshotError, match="the width must be a whole number from 1 to 32768"):
        meshshot.render(None, size=(0, 10), **small)
    with pytest.raises(meshshot.MeshshotError, match="the height must be"):
        meshshot.render(None, size="10x40000", **small)
    with pytest.raises(TypeError, match="size"):
        meshshot.render(None, size=10, **small)
    with pytest.raises(meshshot.MeshshotError, match="unknown shading mode 'glossy'"):
        meshshot.render(None, size=(8, 8), shading="glossy", **small)
    with pytest.raises(meshshot.MeshshotError, match="unknown colour map 'jett'"):
        meshshot.render(None, size=(8, 8), cmap="jett", **small)
    with pytest.raises(meshshot.MeshshotError, match="hi must be larger than lo"):
        meshshot.render(None, size=(8, 8), range=(1, 1), **small)
    with pytest.raises(meshshot.MeshshotError, match="is not a byte"):
        meshshot.render(None, size=(8, 8), background=(256, 0, 0), **small)
    with pytest.raises(meshshot.MeshshotError, match="unknown colour"):
        meshshot.render(None, size=(8, 8), background="notacolour", **small)
    with pytest.raises(TypeError, match="background"):
        meshshot.render(None, size=(8, 8), background=(0.5, 0.5, 0.5), **small)
    with pytest.raises(meshshot.MeshshotError, match="threads -1"):
        meshshot.render(None, size=(8, 8), threads=-1, **small)
    with pytest.raises(meshshot.MeshshotError, match="resolution 7"):
        meshshot.render(None, size=(8, 8), resolution=7)
    with pytest.raises(meshshot.MeshshotError, match="unknown PNG compression"):
        meshshot.save_png(np.zeros((2, 2, 3), np.uint8), "x.png", compression="max")


def test_bad_arrays_raise_and_never_crash():
    pts = np.zeros((3, 3))
    with pytest.raises(meshshot.MeshshotError, match="cell 0 refers to point 9, but there are 3 points"):
        meshshot.render((pts, [[0, 1, 9]]), size=(8, 8))
    with pytest.raises(meshshot.MeshshotError, match="refers to point -1"):
        meshshot.render((pts, np.array([[0, 1, -1]], np.int32)), size=(8, 8))
    with pytest.raises(meshshot.MeshshotError, match="expected an \\(n, 3\\) array"):
        meshshot.render((np.zeros((3, 4)), [[0, 1, 2]]), size=(8, 8))
    with pytest.raises(TypeError, match="integer indices"):
        meshshot.render((pts, [[0.0, 1.0, 2.0]]), size=(8, 8))
    with pytest.raises(meshshot.MeshshotError, match="nothing to draw"):
        meshshot.render((pts, np.zeros((0, 3), np.int64)), size=(8, 8))
    with pytest.raises(meshshot.MeshshotError, match="2 rows, but the data set has 3 points"):
        meshshot.Mesh(pts, [[0, 1, 2]], point_arrays={"s": [1.0, 2.0]})
    # A PyVista-style padded cell array that claims more points than it holds.
    with pytest.raises(meshshot.MeshshotError, match="claims 5 points"):
        meshshot._meshshot._build_mesh(
            "<test>", "test", [("PolyData", pts, None, [("padded", np.array([5, 0, 1], np.int64), "polys", None)], [], [], [], "")]
        )
    with pytest.raises(TypeError, match="cannot render a builtins.int"):
        meshshot.render(42)
    # Non-finite points are not an error: their triangles are dropped, as from a file.
    pts2 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 0]], float)
    img = meshshot.render((pts2, [[0, 1, 2], [0, 1, 3]]), size=(16, 16))
    assert img.shape == (16, 16, 3)


def test_a_panic_becomes_a_python_exception():
    # PyO3 turns a Rust panic into pyo3_runtime.PanicException (a BaseException).
    with pytest.raises(BaseException) as e:
        meshshot._meshshot._raise_test_error("panic")
    assert type(e.value).__name__ == "PanicException"
    assert "deliberate panic" in str(e.value)
    # The interpreter is fine afterwards.
    assert meshshot.render(None, size=(8, 8), resolution=8).shape == (8, 8, 3)


def test_a_panic_does_not_abort_the_process():
    code = (
        "import meshshot\n"
        "try:\n"
        "    meshshot._meshshot._raise_test_error('panic')\n"
        "except BaseException as e:\n"
        "    print('caught', type(e).__name__)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "caught PanicException" in r.stdout


def test_writing_errors(tmp_path, cli):
    img = meshshot.render(None, size=(8, 8), resolution=8)
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.save_png(img, tmp_path / "x.jpg")
    want = cli.error("render", "--size", "8x8", "--resolution", "8", "-o", tmp_path / "x.jpg")
    assert str(e.value) == want
    missing = tmp_path / "no_such_dir" / "x.png"
    want = cli.error("render", "--size", "8x8", "--resolution", "8", "-o", missing)
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.save_png(img, missing)
    assert str(e.value) == want
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.render(None, size=(8, 8), resolution=8, output=missing)
    assert str(e.value) == want
    with pytest.raises(TypeError, match="uint8"):
        meshshot.save_png(img.astype(np.float32), tmp_path / "x.png")
    with pytest.raises(meshshot.MeshshotError, match="shape"):
        meshshot.save_png(img[:, :, 0], tmp_path / "x.png")


def _cli_warnings(cli, *args):
    r = cli.run(*args)
    return [l[len("warning: "):] for l in r.stderr.splitlines() if l.startswith("warning: ")]


def test_clamping_warnings_are_the_clis(cli, tmp_path, recwarn):
    s = pv.Sphere(theta_resolution=12, phi_resolution=8).elevation()  # Elevation in [-0.5, 0.5]
    path = tmp_path / "s.vtk"
    s.save(path)
    out = tmp_path / "x.png"
    # The data's own range clamps nothing, on either side.
    meshshot.render(s, size=(20, 20))
    meshshot.render(s, size=(20, 20), range=(-0.5, 0.5))
    assert not [w for w in recwarn if issubclass(w.category, meshshot.MeshshotWarning)]
    assert _cli_warnings(cli, "render", path, "--size", "20x20", "-o", out) == []
    # A narrower range: the same warnings as the command line's (its words, its count).
    want = _cli_warnings(cli, "render", path, "--size", "20x20", "--range=-0.25,0.25", "-o", out)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        meshshot.render(s, size=(20, 20), range=(-0.25, 0.25))
    assert [str(w.message) for w in got if issubclass(w.category, meshshot.MeshshotWarning)] == want


def test_an_empty_image_warns_with_the_cli_reason(cli, tmp_path):
    path = tmp_path / "s.vtk"
    pv.Sphere().save(path)
    away = "eye=0,0,5:focus=0,0,10"
    r = cli.run("render", path, "--size", "20x20", "--camera", away, "-o", tmp_path / "x.png")
    want = [l[len("warning: "):] for l in r.stderr.splitlines() if l.startswith("warning: the image is empty")]
    assert len(want) == 1, r.stderr
    with pytest.warns(meshshot.MeshshotWarning) as w:
        img = meshshot.render(path, size=(20, 20), camera=away)
    assert not img.any()
    assert [str(x.message) for x in w] == [want[0].replace("--camera", "camera")]


def test_stats_go_to_stderr(capsys):
    meshshot.render(None, size=(20, 20), resolution=8, stats=True)
    err = capsys.readouterr().err
    assert err.startswith("stats: setup ") and "triangles in the mesh" in err
