"""Every error is a Python exception with the CLI's message, never a crash."""

from __future__ import annotations

import numpy as np
import pytest

import meshseg
from conftest import MESHES, cli_error

TRIANGLE_V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TRIANGLE_F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])


def test_a_missing_file_is_file_not_found_with_the_cli_message(segment_bin, tmp_path):
    missing = tmp_path / "missing.obj"
    with pytest.raises(FileNotFoundError) as e:
        meshseg.load(missing)
    assert str(e.value) == cli_error(segment_bin, missing, "--quiet")
    with pytest.raises(FileNotFoundError):
        meshseg.segment(str(missing))


def test_a_malformed_file_is_a_mesh_error_with_the_cli_message(segment_bin, tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(meshseg.MeshError) as e:
        meshseg.segment(bad)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error(segment_bin, bad, "--quiet", "--out", tmp_path / "o")
    unknown = tmp_path / "mesh.xyz"
    unknown.write_text("1 2 3\n")
    with pytest.raises(meshseg.MeshError, match="unknown mesh format"):
        meshseg.load(unknown)


def test_a_file_of_only_degenerate_faces_says_so_as_the_cli_does(segment_bin, tmp_path):
    bad = tmp_path / "flat.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\nf 2 3 3\n")
    with pytest.raises(ValueError) as e:
        meshseg.segment(bad)
    assert str(e.value) == cli_error(segment_bin, bad, "--quiet", "--out", tmp_path / "o")


@pytest.mark.parametrize(
    "vertices,faces,message",
    [
        (TRIANGLE_V[:, :2], TRIANGLE_F, r"vertices must have shape \(n, 3\), got \[4, 2\]"),
        (TRIANGLE_V.astype(np.int64), TRIANGLE_F, "vertices must be float32 or float64, got int64"),
        (TRIANGLE_V, TRIANGLE_F.astype(np.float64), "faces must be an integer array"),
        (TRIANGLE_V, TRIANGLE_F[:, :2], r"faces must have shape \(m, 3\)"),
        (TRIANGLE_V, TRIANGLE_F[:0], "faces is empty"),
        (TRIANGLE_V[:0], TRIANGLE_F, "vertices is empty"),
        (TRIANGLE_V, TRIANGLE_F + 1, r"faces\[1\] refers to vertex 4, but there are 4 vertices"),
        (TRIANGLE_V, TRIANGLE_F - 1, r"faces\[0\] refers to vertex -1"),
        (np.where(np.eye(4, 3) > 0, np.nan, TRIANGLE_V), TRIANGLE_F, "vertex 0 has a coordinate that is not a finite number"),
        (np.where(np.eye(4, 3) > 0, np.inf, TRIANGLE_V), TRIANGLE_F, "not a finite number"),
        (TRIANGLE_V * 1e300, TRIANGLE_F, "not a finite number"),
    ],
)
def test_bad_arrays_are_value_errors(vertices, faces, message):
    with pytest.raises(ValueError, match=message):
        meshseg.segment(vertices, faces)
    with pytest.raises(ValueError, match=message):
        meshseg.Mesh(vertices, faces)


def test_a_good_tetrahedron_segments():
    # The arrays of the cases above are fine as they are.
    assert meshseg.segment(TRIANGLE_V, TRIANGLE_F).labels.shape == (4,)


def test_an_unknown_keyword_is_a_type_error_listing_the_valid_ones():
    with pytest.raises(TypeError) as e:
        meshseg.segment(TRIANGLE_V, TRIANGLE_F, epsilonn=0.1)
    message = str(e.value)
    assert "epsilonn" in message
    for name in meshseg.parameters():
        assert name in message
    assert "segments" in message


def test_a_keyword_of_the_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="min_faces"):
        meshseg.segment(TRIANGLE_V, TRIANGLE_F, min_faces="many")


@pytest.mark.parametrize(
    "keyword,value,option,reason",
    [
        ("epsilon", 0.7, "--epsilon", "must be a number in [0, 0.5)"),
        ("delta", 1.5, "--delta", "must be a number in [0, 1]"),
        ("k", 1, "--k", "must be in [2, 64]"),
        ("pair_candidates", 17, "--pair-candidates", "must be at most 16"),
        ("proxy_faces", 50, "--proxy-faces", "must be at least 100"),
        ("detail", 2.0, "--detail", "must be coarse, normal, fine or a number in [0, 1]"),
        ("thickness_weight", 11.0, "--thickness-weight", "must be a number in [0, 10]"),
    ],
)
def test_out_of_range_is_a_value_error_with_the_cli_range(
    keyword, value, option, reason, segment_bin, tmp_path
):
    with pytest.raises(ValueError) as e:
        meshseg.segment(TRIANGLE_V, TRIANGLE_F, **{keyword: value})
    assert reason in str(e.value) and keyword in str(e.value)
    done_error = cli_error_or_usage(segment_bin, MESHES[0], option, value, tmp_path)
    assert reason in done_error


def cli_error_or_usage(binary, mesh, option, value, tmp_path):
    import subprocess

    done = subprocess.run(
        [str(binary), str(mesh), option, str(value), "--out", str(tmp_path), "--quiet"],
        capture_output=True,
        text=True,
    )
    assert done.returncode != 0
    return done.stderr


def test_enum_keywords_take_snake_case_or_the_library_spelling():
    a = meshseg.segment(TRIANGLE_V, TRIANGLE_F, geodesic="edge_midpoint", distance_path="dijkstra")
    b = meshseg.segment(TRIANGLE_V, TRIANGLE_F, geodesic="EdgeMidpoint", distance_path="Dijkstra")
    assert a.params == b.params and a.params["geodesic"] == "EdgeMidpoint"
    with pytest.raises(ValueError, match="unknown variant"):
        meshseg.segment(TRIANGLE_V, TRIANGLE_F, geodesic="straight")


def test_a_panic_in_rust_is_an_internal_error_not_a_crash():
    with pytest.raises(meshseg.InternalError, match="boom"):
        meshseg._meshseg._panic("boom")
    # The interpreter goes on.
    assert meshseg.segment(TRIANGLE_V, TRIANGLE_F).segments >= 1


def test_labels_that_do_not_fit_are_value_errors():
    mesh = meshseg.Mesh(TRIANGLE_V, TRIANGLE_F)
    with pytest.raises(ValueError, match="3 labels for 4 input polygons"):
        meshseg.merge(mesh, np.array([0, 0, 1]), [0, 1])
    with pytest.raises(ValueError, match="1-D integer array"):
        meshseg.merge(mesh, np.zeros(4), [0, 1])
    with pytest.raises(ValueError, match=r"labels\[1\] = -2"):
        meshseg.merge(mesh, np.array([0, -2, 0, 0]), [0, 1])
