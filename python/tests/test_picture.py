"""The picture options from Python (ssaa, transparent, scalar_bar, title, text_color, lighting)
against `meshshot render` and `meshshot movie` with the same flags: the arrays equal, byte for
byte, the PNGs the command line writes (decoded by Pillow, RGBA kept)."""

import numpy as np
import pytest
from PIL import Image

import meshshot
from conftest import assert_same_image

SMALL = ["--size", "96x72", "--resolution", "24"]
PY_SMALL = dict(size=(96, 72), resolution=24)
FLAGS = [
    "--ssaa", "2", "--background", "transparent", "--scalar-bar", "--title", "Demo",
    "--text-color", "red", "--lighting", "three-point",
]
OPTIONS = dict(ssaa=2, transparent=True, scalar_bar=True, title="Demo", text_color="red", lighting="three-point")


def decode(path):
    with Image.open(path) as im:
        return im.mode, np.asarray(im).copy()


def test_render_with_every_picture_option_equals_the_cli(cli, tmp_path):
    out = tmp_path / "cli.png"
    cli.run("render", *SMALL, *FLAGS, "-o", out)
    mode, want = decode(out)
    assert mode == "RGBA"
    got = meshshot.render(None, **PY_SMALL, **OPTIONS)
    assert got.shape == (72, 96, 4)
    assert_same_image(got, want)
    alpha = got[:, :, 3]
    assert (alpha == 0).any() and (alpha == 255).any()
    # save() writes the bytes `render -o` writes.
    mine = tmp_path / "mine.png"
    meshshot.save(mine, got)
    assert mine.read_bytes() == out.read_bytes()


@pytest.mark.parametrize(
    "flags, options",
    [
        (["--lighting", "three-point"], dict(lighting="three-point")),
        (["--ssaa", "3", "--lighting", "three-point", "--shading", "gouraud"], dict(ssaa=3, lighting="three-point", shading="gouraud")),
        (["--title", "T", "--scalar-bar", "--scalar-bar-position", "bottom", "--scalar-bar-ticks", "3"],
         dict(title="T", scalar_bar=True, scalar_bar_position="bottom", scalar_bar_ticks=3)),
        (["--background", "transparent"], dict(transparent=True)),
    ],
)
def test_each_option_alone_equals_the_cli(cli, tmp_path, flags, options):
    out = tmp_path / "cli.png"
    cli.run("render", *SMALL, *flags, "-o", out)
    _, want = decode(out)
    assert_same_image(meshshot.render(None, **PY_SMALL, **options), want)


def test_frames_with_picture_options_equal_the_movie(cli, tmp_path):
    d = tmp_path / "movie"
    cli.run("movie", "-q", "--frames", "3", *SMALL, *FLAGS, "-o", d)
    got = list(meshshot.frames(None, 3, **PY_SMALL, **OPTIONS))
    assert len(got) == 3
    for i, image in enumerate(got):
        mode, want = decode(d / f"frame{i:04d}.png")
        assert mode == "RGBA"
        assert_same_image(image, want)
    assert (got[0] != got[1]).any(), "the camera moves"


def test_picture_option_errors(cli, tmp_path):
    with pytest.raises(meshshot.MeshshotError, match="ssaa 9: must be 1 to 8"):
        meshshot.render(None, **PY_SMALL, ssaa=9)
    with pytest.raises(meshshot.MeshshotError, match="scalar_bar_ticks 8: must be 3 to 7"):
        meshshot.render(None, **PY_SMALL, scalar_bar=True, scalar_bar_ticks=8)
    with pytest.raises(meshshot.MeshshotError, match="lighting preset 'studio'"):
        meshshot.render(None, **PY_SMALL, lighting="studio")
    with pytest.raises(meshshot.MeshshotError) as e:
        meshshot.render(None, **PY_SMALL, lighting="three-point", light=(1, 0, 0))
    assert str(e.value) == cli.error("render", *SMALL, "--lighting", "three-point", "--light", "1,0,0")
    with pytest.raises(meshshot.MeshshotError, match="not coloured by a scalar"):
        meshshot.render(None, **PY_SMALL, scalar_bar=True, color="white")
    with pytest.raises(meshshot.MeshshotError, match="no alpha channel"):
        meshshot.save_png(meshshot.render(None, **PY_SMALL, transparent=True), tmp_path / "x.pnm")
