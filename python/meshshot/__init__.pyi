# Type stubs for meshshot (help(meshshot.render) shows the full docstrings).
import os
from typing import Any, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
SHADING_MODES: Tuple[str, ...]
COLOR_MAPS: Tuple[str, ...]
EDITIONS: Tuple[str, ...]

PathLike = Union[str, os.PathLike]
Color = Union[str, Tuple[int, int, int]]
Camera = Union[str, Mapping[str, Any], Sequence[Sequence[float]]]
Image = npt.NDArray[np.uint8]
# One mesh's own options in a list of meshes (`--input FILE:key=value`): "color", "color_by",
# "opacity", "edges".
InputOptions = Mapping[str, Any]
# What `render` / `frames` draw: one mesh (any accepted object), or a list or tuple of meshes,
# each possibly a `(mesh, InputOptions)` pair.
Meshes = Union[Any, Sequence[Union[Any, Tuple[Any, InputOptions]]]]

class MeshshotError(ValueError): ...
class MeshshotOSError(MeshshotError, OSError): ...
class MeshshotWarning(UserWarning): ...

class Mesh:
    def __init__(
        self,
        points: npt.ArrayLike,
        triangles: npt.ArrayLike,
        point_arrays: Optional[Mapping[str, npt.ArrayLike]] = ...,
        cell_arrays: Optional[Mapping[str, npt.ArrayLike]] = ...,
    ) -> None: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def triangles(self) -> npt.NDArray[np.uint32]: ...
    @property
    def lines(self) -> npt.NDArray[np.uint32]: ...
    @property
    def vertices(self) -> npt.NDArray[np.uint32]: ...
    @property
    def triangle_cells(self) -> npt.NDArray[np.uint32]: ...
    @property
    def point_arrays(self) -> dict: ...
    @property
    def cell_arrays(self) -> dict: ...
    @property
    def field_arrays(self) -> dict: ...
    @property
    def format(self) -> str: ...
    def info(self) -> str: ...

def render(
    mesh: Meshes = ...,
    *,
    contour: Optional[Sequence[float]] = ...,
    contour_by: Optional[str] = ...,
    size: Union[Tuple[int, int], str] = ...,
    camera: Optional[Camera] = ...,
    shading: str = ...,
    color_by: Optional[str] = ...,
    cmap: Optional[str] = ...,
    range: Optional[Tuple[float, float]] = ...,
    light: Optional[Tuple[float, float, float]] = ...,
    ka: Optional[float] = ...,
    kd: Optional[float] = ...,
    ks: Optional[float] = ...,
    alpha: Optional[float] = ...,
    background: Optional[Color] = ...,
    threads: int = ...,
    one_sided: bool = ...,
    renormalize: bool = ...,
    line_width: int = ...,
    point_size: int = ...,
    resolution: int = ...,
    plain: bool = ...,
    output: Optional[PathLike] = ...,
    compression: str = ...,
    stats: bool = ...,
    color: Optional[Color] = ...,
    log_scale: bool = ...,
    projection: Optional[str] = ...,
    parallel_scale: Optional[float] = ...,
    view: Optional[str] = ...,
    zoom: float = ...,
    ssaa: int = ...,
    transparent: bool = ...,
    scalar_bar: bool = ...,
    scalar_bar_position: str = ...,
    scalar_bar_ticks: int = ...,
    title: Optional[str] = ...,
    text_color: Optional[Color] = ...,
    lighting: str = ...,
    edges: Union[None, bool, Color] = ...,
    edge_width: int = ...,
    opacity: float = ...,
    **more: Any,
) -> Image: ...
def frames(mesh: Meshes, n: int, **options: Any) -> Iterator[Image]: ...
def read(path: PathLike) -> Mesh: ...
def as_mesh(obj: Any) -> Mesh: ...
def demo_mesh(resolution: int = ...) -> Mesh: ...
def save_png(image: Image, path: PathLike, *, compression: str = ...) -> None: ...
def save(path: PathLike, image: Image, *, compression: str = ...) -> None: ...

class DiffReport:
    differing: int
    total: int
    largest: int
    where: Optional[Tuple[int, int]]
    width: int
    height: int
    @property
    def identical(self) -> bool: ...

def diff(a: Union[Image, PathLike], b: Union[Image, PathLike]) -> DiffReport: ...
def course(
    project: str,
    *,
    edition: str = ...,
    input: Any = ...,
    frame: int = ...,
    frames: int = ...,
    phase: int = ...,
    threads: int = ...,
    plain: bool = ...,
    output: Optional[PathLike] = ...,
    compression: str = ...,
    **more: Any,
) -> Image: ...
