"""numpy arrays of every accepted dtype and order, and trimesh objects, give the labels of
the same mesh read from its file."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import meshseg
from conftest import MESHES, cli_labels

MESH = MESHES[0]


@pytest.fixture(scope="module")
def reference():
    """The mesh's arrays as read from the file, and the labels of the file itself."""
    mesh = meshseg.load(MESH)
    assert mesh.repairs["clean"], "the test mesh needs no repairs, so arrays and file agree"
    return mesh.vertices, mesh.faces, meshseg.segment(mesh, segments=4).labels


def test_the_loaded_mesh_holds_the_file(reference):
    V, F, _ = reference
    lines = MESH.read_text().splitlines()
    v = np.array([[float(x) for x in l.split()[1:4]] for l in lines if l.startswith("v ")])
    f = np.array([[int(x.split("/")[0]) - 1 for x in l.split()[1:4]] for l in lines if l.startswith("f ")])
    np.testing.assert_allclose(V, v, rtol=1e-6)
    np.testing.assert_array_equal(F, f)
    assert V.dtype == np.float64 and F.dtype == np.int64
    mesh = meshseg.load(MESH)
    np.testing.assert_array_equal(mesh.face_source, np.arange(len(f)))
    assert mesh.n_input_faces == len(f)


@pytest.mark.parametrize(
    "vdtype,fdtype,order",
    list(itertools.product([np.float32, np.float64], [np.int32, np.int64], ["C", "F"])),
)
def test_every_dtype_and_order_gives_the_same_labels(reference, vdtype, fdtype, order):
    V, F, expected = reference
    v = np.asarray(V, dtype=vdtype, order=order)
    f = np.asarray(F, dtype=fdtype, order=order)
    assert v.flags[f"{order}_CONTIGUOUS"]
    np.testing.assert_array_equal(meshseg.segment(v, f, segments=4).labels, expected)


def test_strided_views_are_read_in_place(reference):
    V, F, expected = reference
    wide = np.zeros((len(V), 7))
    wide[:, 1:4] = V
    view = wide[:, 1:4]
    assert not view.flags["C_CONTIGUOUS"] and not view.flags["F_CONTIGUOUS"]
    reversed_faces = np.ascontiguousarray(F[::-1])[::-1]
    assert reversed_faces.strides[0] < 0
    np.testing.assert_array_equal(
        meshseg.segment(view, reversed_faces, segments=4).labels, expected
    )


def test_mesh_from_arrays_and_lists(reference):
    V, F, expected = reference
    mesh = meshseg.Mesh(V, F)
    assert mesh.path is None and mesh.n_input_faces == len(F)
    np.testing.assert_array_equal(meshseg.segment(mesh, segments=4).labels, expected)
    np.testing.assert_array_equal(
        meshseg.segment(V.tolist(), F.tolist(), segments=4).labels, expected
    )


def test_trimesh_objects(reference, segment_bin, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    V, F, expected = reference
    tm = trimesh.Trimesh(vertices=V, faces=F, process=False)
    np.testing.assert_array_equal(meshseg.segment(tm, segments=4).labels, expected)
    # A file loaded by trimesh, against the CLI on the same file.
    loaded = trimesh.load(MESH, process=False, force="mesh")
    assert len(loaded.faces) == len(F)
    np.testing.assert_array_equal(
        meshseg.segment(loaded).labels, cli_labels(segment_bin, MESH, tmp_path)
    )
