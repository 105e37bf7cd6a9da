"""Shared fixtures: the `meshshot` command line (the reference every image is compared with)
and a PNG decoder that is not meshshot's (Pillow)."""

import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]


def _cli_path():
    """`MESHSHOT_BIN`, else the workspace's debug or release build of the CLI."""
    env = os.environ.get("MESHSHOT_BIN")
    if env:
        return Path(env)
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "meshshot"
        if p.exists():
            return p
    raise RuntimeError(
        "the meshshot CLI is needed as the reference: run `cargo build -p meshshot` at the "
        "project root, or set MESHSHOT_BIN to the binary"
    )


class Cli:
    """Runs `meshshot SUBCOMMAND ...` and returns what it wrote."""

    def __init__(self, path, tmp):
        self.path = path
        self.tmp = tmp
        self.count = 0

    def run(self, *args, check=True):
        r = subprocess.run([str(self.path), *map(str, args)], capture_output=True, text=True, timeout=600)
        if check and r.returncode != 0:
            raise AssertionError(f"meshshot {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr}")
        return r

    def image(self, subcommand, *args):
        """The image `meshshot SUBCOMMAND ARGS -o out.png` writes, decoded by Pillow, and the
        file's bytes."""
        self.count += 1
        out = self.tmp / f"cli-{self.count}.png"
        self.run(subcommand, *args, "-o", out)
        return decode_png(out), out.read_bytes()

    def render(self, *args):
        return self.image("render", *args)[0]

    def error(self, *args):
        """The one-line message of a failing command, as the Python package words it: without
        the `meshshot: error: ` prefix (or, for a value the argument parser refused, clap's
        `error: invalid value 'V' for '--flag <FLAG>': ` frame), flags named as keywords
        (`--color-by` -> `color_by`)."""
        r = self.run(*args, check=False)
        assert r.returncode == 2, f"expected exit 2, got {r.returncode}: {r.stderr}"
        lines = [l for l in r.stderr.splitlines() if l.startswith("meshshot: error: ")]
        if lines:
            assert len(lines) == 1, r.stderr
            message = lines[0][len("meshshot: error: "):]
        else:
            m = re.match(r"error: invalid value '.*' for '--[a-z-]+ <[A-Z_]+>': (.*)$", r.stderr.splitlines()[0])
            assert m, r.stderr
            message = m.group(1)
        return re.sub(r"--([a-z][a-z-]*)", lambda f: f.group(1).replace("-", "_"), message)


def decode_png(path):
    with Image.open(path) as im:
        assert im.mode == "RGB", im.mode
        return np.asarray(im).copy()


@pytest.fixture
def cli(tmp_path):
    return Cli(_cli_path(), tmp_path)


def assert_same_image(got, want):
    """Byte-for-byte equality, with a readable account when they differ."""
    assert isinstance(got, np.ndarray)
    assert got.dtype == np.uint8 and want.dtype == np.uint8
    assert got.shape == want.shape, f"shape {got.shape} != {want.shape}"
    diff = np.any(got != want, axis=-1)
    n = int(diff.sum())
    if n:
        rows, cols = np.nonzero(diff)
        raise AssertionError(
            f"{n} pixels differ (first at row {rows[0]}, column {cols[0]}: "
            f"{got[rows[0], cols[0]].tolist()} != {want[rows[0], cols[0]].tolist()})"
        )
    # Something was drawn: an all-background comparison proves little.
    assert (want != want[0, 0]).any(), "the reference image is one flat colour"
