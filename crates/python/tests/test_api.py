"""What a Segmentation holds, checked against what it must be."""

from __future__ import annotations

import json

import numpy as np

import meshseg
from conftest import MESHES


def test_tree_patches_and_labels_agree():
    mesh = meshseg.load(MESHES[0])
    seg = meshseg.segment(mesh)
    tree = seg.tree
    root = tree[0]
    assert root["parent"] is None and root["depth"] == 0
    np.testing.assert_array_equal(root["faces"], np.arange(len(mesh.faces)))
    leaves = [n for n in tree if not n["children"]]
    assert len(leaves) == seg.segments
    # Each leaf is one segment: its triangles share one label, and the leaves cover the mesh.
    covered = np.concatenate([n["faces"] for n in leaves])
    assert sorted(covered) == list(range(len(mesh.faces)))
    for n in leaves:
        assert len(set(seg.triangle_labels[n["faces"]])) == 1
        assert n["split"] is None and n["reason"]
    for n in tree:
        for c in n["children"]:
            assert tree[c]["parent"] == n["id"] and tree[c]["depth"] == n["depth"] + 1
    split = [n for n in tree if n["split"] == "Fuzzy"]
    assert split and all(n["salience"] is not None and "salience" in n["reason"] for n in split)
    patches = seg.patches
    assert [p["label"] for p in patches] == list(range(seg.segments))
    assert [p["faces"] for p in patches] == list(np.bincount(seg.labels))
    # Areas from the arrays, independently.
    V, F = mesh.vertices, mesh.faces
    areas = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    for p in patches:
        assert abs(p["area"] - areas[seg.triangle_labels == p["label"]].sum()) < 1e-4 * areas.sum()
        assert p["boundary_length"] > 0
        # The mean shape diameter: positive and below the model's bounding-box diagonal.
        assert 0 < p["thickness"] < np.linalg.norm(V.max(axis=0) - V.min(axis=0))
    assert seg.path in ("FloydWarshall", "Dijkstra", "Scalable")
    assert seg.proxy_faces is None
    assert seg.timings["decompose"] > 0 and "decompose_distances" in seg.timings


def test_to_json_holds_the_labels_and_the_tree():
    seg = meshseg.segment(MESHES[0], segments=3)
    doc = json.loads(seg.to_json())
    assert doc["labels"] == seg.labels.tolist()
    assert doc["segments"] == 3 and len(doc["tree"]) == len(seg.tree)
    assert doc["params"]["target_segments"] == 3
    assert doc["input_faces"] == seg.mesh.n_input_faces


def test_the_proxy_path_reports_its_faces():
    seg = meshseg.segment(MESHES[0], proxy_faces=400)
    assert seg.proxy_faces is not None and 200 < seg.proxy_faces < 800
    assert seg.labels.shape == (meshseg.load(MESHES[0]).n_input_faces,)


def test_help_shows_the_docstrings():
    for f in [meshseg.segment, meshseg.load, meshseg.evaluate, meshseg.split, meshseg.merge,
              meshseg.paint, meshseg.snap, meshseg.Mesh, meshseg.Segmentation]:
        assert f.__doc__ and len(f.__doc__) > 40, f
    assert "trimesh" in meshseg.segment.__doc__
    assert "one label per input face" in meshseg.Segmentation.labels.__doc__.lower()


def test_parameters_are_the_engines_defaults():
    p = meshseg.parameters()
    assert p["epsilon"] == 0.1 and p["target_segments"] is None and p["k"] is None
    seg = meshseg.segment(MESHES[0], segments=2)
    assert set(seg.params) == set(p)


def test_the_thickness_weight_is_a_keyword_that_reaches_the_decomposition():
    assert meshseg.parameters()["thickness_weight"] == 0.0
    shuttle = next(m for m in MESHES if m.stem == "shuttle")
    plain = meshseg.segment(shuttle, segments=4)
    thick = meshseg.segment(shuttle, segments=4, thickness_weight=2.0)
    assert json.loads(thick.to_json())["params"]["thickness_weight"] == 2.0
    assert plain.segments == thick.segments == 4
    # The term lengthens arcs where the thickness changes (the shuttle's thin wings leave
    # its thick body without a sharp crease), so the parts' boundaries move.
    assert (plain.labels != thick.labels).any()
