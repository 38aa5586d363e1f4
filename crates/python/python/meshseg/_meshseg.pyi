"""Type stubs of the compiled module meshseg._meshseg (see meshseg's docstrings)."""

import os
import pathlib
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Labels = Union[_Path, npt.ArrayLike]
_MeshLike = Any  # Mesh, a path, or an object with .vertices and .faces

__version__: str

class MeshError(ValueError):
    """A mesh file that cannot be read or built into a mesh."""

class InternalError(RuntimeError):
    """A bug in meshseg (a panic in its Rust code)."""

class Mesh:
    """A triangle mesh as `segment` builds it from a file or from arrays."""

    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """(n, 3) vertex positions of the built mesh."""
    @property
    def faces(self) -> npt.NDArray[np.int64]:
        """(m, 3) triangles of the built mesh."""
    @property
    def face_source(self) -> npt.NDArray[np.int64]:
        """(m,) input polygon of each triangle."""
    @property
    def n_input_faces(self) -> int:
        """Polygons of the input: the length of every labelling."""
    @property
    def repairs(self) -> dict[str, Any]:
        """What the builder repaired, by kind, with `clean` and `summary`."""
    @property
    def path(self) -> Optional[pathlib.Path]:
        """The file it was read from, or None."""
    @property
    def timings(self) -> dict[str, float]:
        """Seconds to read (or convert) and to build."""

class Segmentation:
    """The result of `segment`."""

    @property
    def labels(self) -> npt.NDArray[np.int32]:
        """One label per input face, as `segment` writes to NAME.seg."""
    @property
    def triangle_labels(self) -> npt.NDArray[np.int32]:
        """One label per triangle of `mesh.faces`."""
    @property
    def segments(self) -> int: ...
    @property
    def mesh(self) -> Mesh: ...
    @property
    def tree(self) -> list[dict[str, Any]]:
        """Nodes: id, parent, children, depth, faces, split, decision, reason, salience."""
    @property
    def patches(self) -> list[dict[str, Any]]:
        """Per patch: label, faces, triangles, area, boundary_length, thickness (the
        area-weighted mean shape diameter, in the input's units)."""
    @property
    def path(self) -> Optional[str]:
        """The root split's distance computation."""
    @property
    def proxy_faces(self) -> Optional[int]:
        """Faces of the proxy when the multi-resolution path ran."""
    @property
    def timings(self) -> dict[str, float]: ...
    @property
    def params(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def save_seg(self, path: _Path) -> None: ...

def load(path: _Path) -> Mesh: ...
def _segment(
    mesh: _MeshLike,
    faces: Optional[npt.ArrayLike] = None,
    *,
    progress: Optional[Callable[[float], Any]] = None,
    **params: Any,
) -> Segmentation: ...
def parameters() -> dict[str, Any]: ...
def read_seg(path: _Path) -> npt.NDArray[np.int32]: ...
def evaluate(
    labels: _Labels,
    reference: Union[_Labels, Sequence[_Labels]],
    mesh: _MeshLike,
) -> dict[str, float]: ...
def split(mesh: _MeshLike, labels: _Labels, a: int, b: int) -> npt.NDArray[np.int32]: ...
def merge(mesh: _MeshLike, labels: _Labels, patches: Sequence[int]) -> npt.NDArray[np.int32]: ...
def paint(
    mesh: _MeshLike,
    labels: _Labels,
    faces: Sequence[int],
    patch: int,
    *,
    snap: Optional[int] = None,
) -> npt.NDArray[np.int32]: ...
def snap(mesh: _MeshLike, labels: _Labels, rings: int) -> npt.NDArray[np.int32]: ...
def _panic(message: str) -> None: ...
