"""meshseg.segment gives exactly the labels the `segment` CLI writes, on every asset."""

from __future__ import annotations

import numpy as np
import pytest

import meshseg
from conftest import MESHES, cli_labels, read_seg_text


@pytest.mark.parametrize("mesh", MESHES, ids=lambda p: p.stem)
def test_automatic_labels_equal_the_cli(mesh, segment_bin, tmp_path):
    expected = cli_labels(segment_bin, mesh, tmp_path)
    seg = meshseg.segment(mesh)
    assert seg.labels.dtype == np.int32
    assert seg.labels.shape == (meshseg.load(mesh).n_input_faces,)
    np.testing.assert_array_equal(seg.labels, expected)
    assert seg.segments == expected.max() + 1


@pytest.mark.parametrize("mesh", MESHES, ids=lambda p: p.stem)
def test_target_segments_equal_the_cli(mesh, segment_bin, tmp_path):
    expected = cli_labels(segment_bin, mesh, tmp_path, "--segments", 5)
    np.testing.assert_array_equal(meshseg.segment(str(mesh), segments=5).labels, expected)
    # The field's own name is the same keyword.
    loaded = meshseg.load(mesh)
    np.testing.assert_array_equal(
        meshseg.segment(loaded, target_segments=5).labels, expected
    )


def test_options_reach_the_engine_as_the_cli_options_do(segment_bin, tmp_path):
    mesh = MESHES[0]
    expected = cli_labels(
        segment_bin, mesh, tmp_path, "--k", 3, "--boundary", "greedy", "--epsilon", 0.05
    )
    seg = meshseg.segment(mesh, k=3, boundary="greedy", epsilon=0.05)
    np.testing.assert_array_equal(seg.labels, expected)
    assert seg.params["boundary"] == "Greedy" and seg.params["k"] == 3


def test_polygon_input_is_labelled_per_input_polygon(segment_bin, tmp_path):
    """A mesh of quads: one label per quad, as the CLI writes them."""
    n = 24
    lines = []
    for j in range(n + 1):
        for i in range(n + 1):
            # A folded sheet: two flat halves meeting at a concave crease.
            x, y = i / n, j / n
            lines.append(f"v {x} {y} {abs(x - 0.5)}")
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            lines.append(f"f {a} {a + 1} {a + n + 2} {a + n + 1}")
    path = tmp_path / "sheet.obj"
    path.write_text("\n".join(lines) + "\n")
    expected = cli_labels(segment_bin, path, tmp_path / "out", "--segments", 2)
    seg = meshseg.segment(path, segments=2)
    assert seg.labels.shape == (n * n,)
    assert seg.mesh.faces.shape == (2 * n * n, 3)
    np.testing.assert_array_equal(seg.labels, expected)


def test_save_seg_writes_the_cli_file_byte_for_byte(segment_bin, tmp_path):
    mesh = MESHES[-1]
    cli_labels(segment_bin, mesh, tmp_path / "cli")
    seg = meshseg.segment(mesh)
    seg.save_seg(tmp_path / "py.seg")
    assert (tmp_path / "py.seg").read_bytes() == (tmp_path / "cli" / f"{mesh.stem}.seg").read_bytes()
    np.testing.assert_array_equal(meshseg.read_seg(tmp_path / "py.seg"), seg.labels)
    np.testing.assert_array_equal(read_seg_text(tmp_path / "py.seg"), seg.labels)
