"""meshseg: decompose 3D meshes into meaningful parts.

Katz & Tal's hierarchical decomposition by fuzzy clustering and minimum cuts, the engine
of the `segment` command-line tool, for numpy and trimesh users::

    import meshseg
    mesh = meshseg.load("bunny.obj")      # or meshseg.Mesh(V, F), or a trimesh.Trimesh
    seg = meshseg.segment(mesh)           # automatic, as `segment bunny.obj`
    seg.labels                            # one label per input face, as bunny.seg

The engine runs with the GIL released (threads run in parallel), reports progress
(``progress=callable`` or ``progress=True`` for a tqdm bar) and stops on Ctrl-C.
"""

from __future__ import annotations

from typing import Any, Callable, Optional, Union

from . import _meshseg
from ._meshseg import (
    InternalError,
    Mesh,
    MeshError,
    Segmentation,
    evaluate,
    load,
    merge,
    paint,
    parameters,
    read_seg,
    snap,
    split,
)

__version__: str = _meshseg.__version__

__all__ = [
    "InternalError",
    "Mesh",
    "MeshError",
    "Segmentation",
    "evaluate",
    "load",
    "merge",
    "paint",
    "parameters",
    "read_seg",
    "segment",
    "snap",
    "split",
]

Progress = Union[bool, Callable[[float], Any], None]


def segment(
    mesh: Any,
    faces: Any = None,
    *,
    progress: Progress = None,
    **params: Any,
) -> Segmentation:
    """Decompose a mesh into parts, as the ``segment`` CLI does.

    ``mesh`` is a :class:`meshseg.Mesh` (from :func:`load` or ``Mesh(V, F)``), a path to a
    mesh file (.obj, .off, .ply, .stl), an (n, 3) float32/float64 vertex array given with
    ``faces`` (an (m, 3) int32/int64 array; C- or F-ordered, read in place), or any object
    with ``.vertices`` and ``.faces`` such as ``trimesh.Trimesh(..., process=False)``.

    Every field of the engine's parameters is a keyword (``meshseg.parameters()`` lists
    them with their defaults), e.g. ``segments=6`` (alias of ``target_segments``: read the
    hierarchy off as 6 segments), ``k=4`` (the root's split into 4), ``detail="fine"``,
    ``epsilon=0.08``, ``boundary="greedy"``, ``proxy_faces=None``. Without ``k`` and
    ``segments`` the decomposition is automatic (binary splits kept while salient).
    An unknown keyword raises TypeError listing the valid ones; a value out of range
    raises ValueError naming the range.

    ``progress`` is a callable taking the fraction done (0 to 1), or ``True`` for a tqdm
    bar (tqdm must be installed). Ctrl-C raises KeyboardInterrupt within a fraction of a
    second and leaves nothing half done.

    Returns a :class:`Segmentation`: ``labels`` (one per input face, int32), ``tree``,
    ``patches``, ``path``, ``proxy_faces``, ``timings``, ``to_json()``, ``save_seg()``.

    Raises FileNotFoundError for a missing file, meshseg.MeshError (a ValueError) for a
    file that is not a usable mesh, ValueError for bad arrays (shape, dtype, NaN or
    infinite coordinates, indices out of range, no faces), and meshseg.InternalError
    should the engine fail on a bug.
    """
    if progress is True:
        return _with_tqdm(mesh, faces, params)
    callback: Optional[Callable[[float], Any]] = progress or None
    return _meshseg._segment(mesh, faces, progress=callback, **params)


def _with_tqdm(mesh: Any, faces: Any, params: dict) -> Segmentation:
    """`segment` drawing a tqdm bar of the percentage done."""
    try:
        from tqdm.auto import tqdm
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "progress=True draws a tqdm bar: install tqdm (pip install tqdm) "
            "or pass a callable"
        ) from e
    with tqdm(total=100, unit="%", desc="meshseg") as bar:

        def report(fraction: float) -> None:
            bar.update(max(0, round(100 * fraction) - bar.n))

        seg = _meshseg._segment(mesh, faces, progress=report, **params)
        report(1.0)
        return seg
