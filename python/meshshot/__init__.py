"""meshshot: a fast, byte-exact CPU renderer for triangle meshes.

Meshes in (a path, a ``meshshot.Mesh``, ``(points, triangles)`` arrays, a PyVista data set, a
``trimesh.Trimesh``, a ``meshio.Mesh``), images out as numpy arrays of shape
``(height, width, 3)``, dtype uint8, top row first (what ``matplotlib.pyplot.imshow`` and
``PIL.Image.fromarray`` expect). The same options give the same bytes as ``meshshot render``.

    >>> import meshshot
    >>> image = meshshot.render(None, size=(320, 240))      # the demo scene
    >>> image.shape, image.dtype
    ((240, 320, 3), dtype('uint8'))
"""

import difflib as _difflib
import os as _os
import sys as _sys
import warnings as _warnings

import numpy as _np

from . import _meshshot
from ._adapt import as_mesh
from ._errors import MeshshotError, MeshshotOSError, MeshshotWarning

Mesh = _meshshot.Mesh
__version__ = _meshshot.__version__

#: Shading modes, colour maps and course editions by name.
SHADING_MODES = tuple(_meshshot.SHADING_MODES)
COLOR_MAPS = tuple(_meshshot.COLOR_MAPS)
EDITIONS = tuple(_meshshot.EDITIONS)

__all__ = [
    "render",
    "read",
    "as_mesh",
    "demo_mesh",
    "save_png",
    "save",
    "diff",
    "frames",
    "course",
    "Mesh",
    "MeshshotError",
    "MeshshotOSError",
    "MeshshotWarning",
    "SHADING_MODES",
    "COLOR_MAPS",
    "EDITIONS",
    "__version__",
]

_RENDER_OPTIONS = (
    "contour", "contour_by", "size", "camera", "shading", "color_by", "cmap", "color_map", "range", "light", "ka", "kd",
    "ks", "alpha", "one_sided", "renormalize", "background", "resolution", "threads", "plain",
    "output", "compression", "stats", "line_width", "point_size", "color", "log_scale",
    "projection", "parallel_scale", "view", "zoom", "ssaa", "transparent", "scalar_bar",
    "scalar_bar_position", "scalar_bar_ticks", "title", "text_color", "lighting",
    "projection", "parallel_scale", "view", "zoom", "edges", "edge_width", "opacity",
)


def _unknown_keywords(function, given, known):
    """The TypeError for keywords a function does not take, naming every one of them."""
    names = sorted(given)
    hints = []
    for n in names:
        close = _difflib.get_close_matches(n, known, n=1)
        if close:
            hints.append(f"{n!r}: did you mean {close[0]!r}?")
    listed = ", ".join(repr(n) for n in names)
    message = f"{function}() got unexpected keyword argument{'s' if len(names) > 1 else ''} {listed}"
    if hints:
        message += " (" + "; ".join(hints) + ")"
    return TypeError(message)


def _count(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, _np.integer)):
        raise TypeError(f"{name}: expected a whole number, got {type(value).__name__}")
    if value < 0:
        raise MeshshotError(f"{name} {value}: must be 0 or more")
    return int(value)


def _mesh_or_demo(mesh, contour, contour_by):
    if contour is None:
        if contour_by is not None:
            raise MeshshotError("contour_by needs contour (the values of the isosurfaces)")
        return None if mesh is None else as_mesh(mesh)
    if mesh is None:
        raise MeshshotError("contour needs an input mesh")
    return as_mesh(mesh, contour=contour, contour_by=contour_by)


#: The keys of one input's own options in a list of meshes (``--input FILE:key=value``).
_INPUT_KEYS = ("color", "color_by", "opacity", "edges")


def _is_input(x):
    """Whether ``x`` is one entry of a list of meshes: a path, a ``meshshot.Mesh``, a
    ``(mesh, options)`` pair, or a mesh object (PyVista, trimesh, meshio). Arrays and plain
    sequences are not: ``(points, triangles)`` stays one mesh."""
    if isinstance(x, (str, bytes, _os.PathLike, Mesh)):
        return True
    if isinstance(x, tuple) and len(x) == 2 and isinstance(x[1], dict):
        return True
    return not isinstance(x, (list, tuple, _np.ndarray, int, float, _np.generic)) and x is not None


def _several(mesh):
    """The entries of a list or tuple of meshes, or ``None`` when ``mesh`` is one mesh."""
    # An empty list is an empty list of meshes (refused as such).
    if isinstance(mesh, (list, tuple)) and all(_is_input(x) for x in mesh):
        return list(mesh)
    return None


def _inputs_of(entries, contour, contour_by):
    """A list of meshes as ``_render`` takes it: each converted once, with its own options
    (``None``: the shared one) checked for unknown keys."""
    out = []
    for i, entry in enumerate(entries):
        if isinstance(entry, tuple) and len(entry) == 2 and isinstance(entry[1], dict):
            m, style = entry
        else:
            m, style = entry, {}
        unknown = set(style) - set(_INPUT_KEYS)
        if unknown:
            e = _unknown_keywords(f"render(): inputs[{i}]", unknown, _INPUT_KEYS)
            raise TypeError(str(e).replace(" keyword argument", " option"))
        if m is None:
            raise MeshshotError(f"inputs[{i}]: no mesh (None draws the demo scene only on its own)")
        m = m if isinstance(m, Mesh) and contour is None else _mesh_or_demo(m, contour, contour_by)
        opacity = style.get("opacity")
        out.append(
            (
                m,
                style.get("color"),
                None if style.get("color_by") is None else str(style["color_by"]),
                None if opacity is None else float(opacity),
                "edges" in style,
                style.get("edges"),
            )
        )
    return out


def _empty_image_reason(info, camera_hint):
    """Why nothing was drawn, as far as the scene knows (the command line's words)."""
    n, behind, nonfinite = info["input_triangles"], info["behind_eye"], info["nonfinite"]
    if n == 0:
        return "the mesh has no triangles"
    if behind + nonfinite >= n:
        return f"of its {n} triangles, {behind} are behind the eye and {nonfinite} have non-finite coordinates"
    return (
        f"none of its {n} triangles covers a pixel centre ({behind} behind the eye, {nonfinite} non-finite): "
        f"the camera looks away from the mesh or the mesh is too small to see{camera_hint}"
    )


def render(
    mesh=None,
    *,
    contour=None,
    contour_by=None,
    size=(1000, 1000),
    camera=None,
    shading="phong",
    color_by=None,
    cmap=None,
    range=None,
    light=None,
    ka=None,
    kd=None,
    ks=None,
    alpha=None,
    background=None,
    threads=0,
    one_sided=False,
    renormalize=True,
    line_width=1,
    point_size=1,
    resolution=96,
    plain=False,
    output=None,
    compression="fast",
    stats=False,
    color=None,
    log_scale=False,
    projection=None,
    parallel_scale=None,
    view=None,
    zoom=1.0,
    ssaa=1,
    transparent=False,
    scalar_bar=False,
    scalar_bar_position="right",
    scalar_bar_ticks=5,
    title=None,
    text_color=None,
    lighting="headlight",
    edges=None,
    edge_width=1,
    opacity=1.0,
    **more,
):
    """Renders a mesh as ``meshshot render`` does, with its defaults; returns the image.

    mesh: a path (``str`` / ``os.PathLike``), a ``meshshot.Mesh``, ``(points, triangles)``
        array-likes, a PyVista data set or MultiBlock, a ``trimesh.Trimesh``, a ``meshio.Mesh``;
        ``None`` renders the built-in demo scene (``resolution`` grid cells per axis).
        A list or tuple of meshes draws them together, in order, framed as one, as
        ``meshshot render --input A --input B`` does; each entry may be a pair
        ``(mesh, {"color": ..., "color_by": ..., "opacity": ..., "edges": ...})`` of its own
        options over the shared ones (``--input FILE:color=..:color-by=..:opacity=..:edges=..``;
        ``"edges": None`` or ``False`` draws none on that mesh). Meshes coloured by arrays of
        one name share one colour map over their joint range.
    contour: values: draw the isosurfaces of a point scalar at them instead of the surface
        (``contour_by`` names the scalar; default the first one-component point array). Needs
        the data set itself: a path or a PyVista / meshio / trimesh object or arrays.
    size: ``(width, height)`` or ``"WIDTHxHEIGHT"``, each 1 to 32768 (default 1000x1000).
    camera: ``"orbit:FRAME/N"`` (the course's path scaled to the mesh; default ``orbit:0/1000``),
        ``"eye=x,y,z:focus=x,y,z:up=x,y,z:angle=deg"``, or a dict ``{"eye": (x, y, z),
        "focus": ..., "up": ... (default (0, 1, 0)), "angle": degrees (default 30)}``.
    shading: ``"phong"`` (per pixel), ``"gouraud"`` (per vertex), ``"flat"`` or ``"none"``.
    color_by: the point array to colour by (default: the first scalar, else a colour array).
    cmap (alias color_map): ``"course"``, or matplotlib's ``"viridis"``, ``"plasma"``,
        ``"inferno"``, ``"magma"``, ``"cividis"``, ``"turbo"``, ``"coolwarm"``, ``"jet"``,
        ``"gray"``, each also reversed (``"_r"``) (default: course when the data lies in [1, 6),
        else viridis).
    range: ``(lo, hi)`` mapped onto the colour map (default: the data's range).
    light: direction ``(x, y, z)`` towards the light (default: from the camera).
    ka, kd, ks, alpha: ambient, diffuse, specular coefficients and specular exponent
        (defaults 0.3, 0.7, 0.5, 20).
    background: a colour name, ``"#rrggbb"``, ``"r,g,b"`` or ``(r, g, b)`` bytes (default black).
    threads: worker threads, 0 = all cores (the image is the same for every count).
    one_sided: one-sided diffuse ``max(0, L.N)`` instead of ``|L.N|``.
    renormalize: renormalise interpolated normals per pixel (``False`` is the course's way).
    line_width, point_size: pixels (1 to 64) of drawn segments (line cells) and points (vertex
        cells).
    plain: render on the plain (specification) path: the same bytes, one thread.
    output: also write the image there, PNG or PNM by extension (``compression``: ``"fast"``,
        ``"default"`` or ``"best"``), the bytes ``meshshot render -o`` writes.
    stats: print the stage times and triangle counts to stderr, as ``--stats`` does.
    color: one colour for the whole mesh, overriding its data (a name, ``"#rrggbb"``, ``(r, g, b)``).
    log_scale: map log10 of the scalars (the range must be positive).
    projection: ``"perspective"`` (default) or ``"orthographic"`` (``parallel_scale``: half the
        picture's height in world units; default: the mesh fits).
    view: an axis view in place of ``camera``: ``"xy"``, ``"xz"``, ``"yz"``, ``"yx"``, ``"zx"``,
        ``"zy"``, ``"iso"`` (PyVista's conventions); ``zoom`` > 1 is closer.
    lighting: ``"headlight"`` (one light at the camera, or where ``light`` points) or
        ``"three-point"`` (VTK's light kit: key, fill and back light fixed to the camera).
    ssaa: anti-aliasing, 1 to 8: render N times larger and box-filter each NxN block.
    transparent: an RGBA image whose alpha is 0 where nothing was drawn (``background`` gives
        those pixels' RGB), as ``--background transparent``.
    scalar_bar: draw the colour map's bar with its range and the array's name
        (``scalar_bar_position``: ``"right"`` or ``"bottom"``; ``scalar_bar_ticks``: 3 to 7).
    title: text along the top edge; text_color: its colour and the bar's (default black or
        white, whichever reads on the background).
    edges: draw each cell's edges over the surface (``--edges``): ``True`` in ParaView's
        (0, 0, 128), a colour, or ``None`` / ``False`` (default: none); ``edge_width`` pixels
        wide (1 to 64; every segment of the render takes that width).
    opacity: 0 to 1 (``--opacity``), the opacity of every primitive (default 1, opaque).

    Returns a ``(height, width, 3)`` uint8 array, top row first (``(height, width, 4)`` when
    ``transparent``). Raises ``MeshshotError``
    (a ``ValueError``; ``MeshshotOSError`` for files) with the message the command line prints,
    and ``TypeError`` for keywords it does not take. The GIL is released while rendering.
    """
    if "color_map" in more:
        if cmap is not None:
            raise TypeError("render() got both 'cmap' and its alias 'color_map'")
        cmap = more.pop("color_map")
    if more:
        raise _unknown_keywords("render", more, _RENDER_OPTIONS)
    threads = _count("threads", threads)
    resolution = _count("resolution", resolution)
    if output is not None:
        _meshshot._check_output(_os.fsdecode(_os.fspath(output)))
    several = _several(mesh)
    if several is not None:
        m, inputs = None, _inputs_of(several, contour, contour_by)
    else:
        m, inputs = _mesh_or_demo(mesh, contour, contour_by), None
    image, info = _meshshot._render(
        m,
        size=size,
        camera=_camera_position(camera),
        shading=shading,
        color_by=color_by,
        cmap=cmap,
        range=range,
        light=light,
        ka=ka,
        kd=kd,
        ks=ks,
        alpha=alpha,
        one_sided=bool(one_sided),
        renormalize=bool(renormalize),
        background=background,
        line_width=_count("line_width", line_width),
        point_size=_count("point_size", point_size),
        resolution=resolution,
        threads=threads,
        plain=bool(plain),
        color=color,
        log_scale=bool(log_scale),
        projection=projection,
        parallel_scale=None if parallel_scale is None else float(parallel_scale),
        view=view,
        zoom=float(zoom),
        ssaa=_count("ssaa", ssaa),
        transparent=bool(transparent),
        scalar_bar=bool(scalar_bar),
        scalar_bar_position=scalar_bar_position,
        scalar_bar_ticks=_count("scalar_bar_ticks", scalar_bar_ticks),
        title=None if title is None else str(title),
        text_color=text_color,
        lighting=lighting,
        edges=edges,
        edge_width=_count("edge_width", edge_width),
        opacity=float(opacity),
        inputs=inputs,
    )
    if output is not None:
        save_png(image, output, compression=compression)
    if stats:
        print(
            f"stats: setup {info['setup_ms']:.1f} ms, render {info['render_ms']:.1f} ms\n"
            f"stats: {info['input_triangles']} triangles in the mesh, {info['behind_eye']} behind "
            f"the eye, {info['nonfinite']} non-finite",
            file=_sys.stderr,
        )
    for i, clamped in enumerate(info["clamped_scalars"]):
        if clamped is not None and clamped[0] > 0:
            n, lo, hi = clamped
            which = "" if inputs is None else f"inputs[{i}]: "
            _warnings.warn(
                f"{which}{n} point scalars outside the colour map's range [{_rust_float(lo)}, {_rust_float(hi)}] were clamped",
                MeshshotWarning,
                stacklevel=2,
            )
    if info["covered_pixels"] == 0:
        _warnings.warn(
            "the image is empty (no pixel covered): " + _empty_image_reason(info, " (see camera)"),
            MeshshotWarning,
            stacklevel=2,
        )
    return image


def _camera_position(camera):
    """PyVista's camera position ``[(eye), (focus), (up)]`` as the dict ``_render`` takes; any
    other value unchanged."""
    if isinstance(camera, (list, tuple)) and len(camera) == 3 and all(
        isinstance(c, (list, tuple, _np.ndarray)) and len(c) == 3 for c in camera
    ):
        eye, focus, up = camera
        return {"eye": tuple(eye), "focus": tuple(focus), "up": tuple(up)}
    return camera


def frames(mesh, n, **options):
    """Yields the ``n`` images of the orbit path around ``mesh`` (``camera="orbit:i/n"`` for
    ``i`` in ``0..n``), each as ``render(mesh, camera=..., **options)`` would make it; the mesh
    is converted once. The same frames as ``meshshot movie --frames n``. A list of meshes (as
    ``render`` takes it) is the movie of ``meshshot movie --input A --input B``."""
    n = _count("n", n)
    if "camera" in options:
        raise TypeError("frames(): the camera is the orbit path; do not pass camera=")
    several = _several(mesh)
    if several is not None:
        contour, contour_by = options.pop("contour", None), options.pop("contour_by", None)
        # Each mesh converted once; its own options kept as given.
        converted = (m for m, *_ in _inputs_of(several, contour, contour_by))
        entries = [
            (m, dict(x[1])) if isinstance(x, tuple) and len(x) == 2 and isinstance(x[1], dict) else m
            for m, x in zip(converted, several)
        ]
        for i in range(n):
            yield render(entries, camera=f"orbit:{i}/{n}", **options)
        return
    m = mesh if mesh is None or isinstance(mesh, Mesh) or isinstance(mesh, (str, _os.PathLike)) else as_mesh(mesh)
    if isinstance(m, (str, _os.PathLike)) and options.get("contour") is None:
        m = read(m)
    for i in range(n):
        yield render(m, camera=f"orbit:{i}/{n}", **options)


def save(path, image, *, compression="fast"):
    """Writes ``image`` to ``path`` (PNG, or PNM for ``.pnm`` / ``.ppm``), atomically: the
    argument order of the issue's API; the same as ``save_png(image, path)``."""
    save_png(image, path, compression=compression)


class DiffReport:
    """What ``diff`` found, as ``meshshot diff`` reports it: ``differing`` pixels of ``total``,
    the ``largest`` channel difference and ``where`` (column, row from the top) it first occurs."""

    def __init__(self, differing, total, largest, where, width, height):
        self.differing, self.total, self.largest = differing, total, largest
        self.where, self.width, self.height = where, width, height

    @property
    def identical(self):
        return self.differing == 0

    def __repr__(self):
        if self.differing == 0:
            return f"0 of {self.total} pixels differ ({self.width}x{self.height})"
        return (
            f"{self.differing} of {self.total} pixels differ ({self.width}x{self.height}); "
            f"largest channel difference {self.largest} at {self.where}"
        )


def _image_array(x, what):
    if isinstance(x, (str, _os.PathLike)):
        try:
            from PIL import Image  # decoding files needs Pillow; arrays need nothing
        except ImportError as e:
            raise MeshshotError(f"{what}: reading image files needs Pillow (pip install pillow)") from e
        return _np.asarray(Image.open(_os.fspath(x)).convert("RGB"))
    a = _np.asarray(x)
    if a.dtype != _np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4):
        raise MeshshotError(f"{what}: expected a (height, width, 3) uint8 image, got {a.dtype} {a.shape}")
    return a[:, :, :3]


def diff(a, b):
    """Compares two images (arrays as ``render`` returns them, or image files) pixel by pixel.
    Images of different sizes differ: the report has ``differing == total`` of the larger."""
    x, y = _image_array(a, "a"), _image_array(b, "b")
    if x.shape != y.shape:
        h, w = max(x.shape[0], y.shape[0]), max(x.shape[1], y.shape[1])
        return DiffReport(h * w, h * w, 255, (0, 0), w, h)
    d = _np.abs(x.astype(_np.int16) - y.astype(_np.int16))
    per_pixel = d.max(axis=2)
    differing = int(_np.count_nonzero(per_pixel))
    largest = int(per_pixel.max()) if differing else 0
    where = None
    if differing:
        r, c = _np.unravel_index(int(_np.argmax(per_pixel == largest)), per_pixel.shape)
        where = (int(c), int(r))
    return DiffReport(differing, per_pixel.size, largest, where, x.shape[1], x.shape[0])


def _rust_float(v):
    """A float as Rust's Display writes it (``1``, ``0.5``, ``1e-7`` -> ``0.0000001``)."""
    if v == int(v) and abs(v) < 1e16:
        return str(int(v))
    return repr(v)


def read(path):
    """Reads a mesh file (legacy VTK, STL, PLY, OBJ, the course's triangle text, ...: every
    format ``meshshot`` reads) into a ``meshshot.Mesh``."""
    return _meshshot.read(_os.fsdecode(_os.fspath(path)))


def demo_mesh(resolution=96):
    """The built-in demo scene's mesh (what ``render(None)`` draws)."""
    return _meshshot.demo_mesh(_count("resolution", resolution))


def save_png(image, path, *, compression="fast"):
    """Writes a ``(height, width, 3)`` uint8 image (top row first) to ``path``: PNG, or binary
    PNM for ``.pnm`` / ``.ppm``; atomically, the bytes ``meshshot render -o`` writes. A
    ``(height, width, 4)`` image (``transparent=True``) is written as an RGBA PNG (PNM has no
    alpha channel)."""
    _meshshot._check_output(_os.fsdecode(_os.fspath(path)))
    a = _np.asarray(image)
    if a.dtype != _np.uint8:
        raise TypeError(f"image: expected dtype uint8, got {a.dtype}")
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise MeshshotError(f"image: expected shape (height, width, 3) or (height, width, 4), got {a.shape}")
    _meshshot._save_image(_np.ascontiguousarray(a), _os.fsdecode(_os.fspath(path)), compression)


def course(
    project,
    *,
    edition="2016",
    input=None,
    frame=0,
    frames=1000,
    phase=3,
    threads=0,
    plain=False,
    output=None,
    compression="fast",
    **more,
):
    """A course project's image, as ``meshshot course PROJECT`` makes it.

    project: ``"1a"`` to ``"1f"``; edition: ``"2016"``, ``"2019"`` or ``"2021"`` (1E and 1F);
    input: the project's mesh (1C to 1F; any mesh ``render`` accepts); frame / frames: the
    camera frame on the course's path (1E, 1F); phase: 1D's step (1, 2 or 3).
    Returns a ``(height, width, 3)`` uint8 array; ``output`` also writes it.
    """
    if more:
        raise _unknown_keywords(
            "course", more,
            ("edition", "input", "frame", "frames", "phase", "threads", "plain", "output", "compression"),
        )
    image = _meshshot._course(
        project,
        edition=str(edition),
        input=None if input is None else as_mesh(input),
        frame=int(frame),
        frames=int(frames),
        phase=_count("phase", phase),
        threads=_count("threads", threads),
        plain=bool(plain),
    )
    if output is not None:
        save_png(image, output, compression=compression)
    return image
