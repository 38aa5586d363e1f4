"""evaluate equals `segment eval`; split/merge/paint/snap equal `segment edit`."""

from __future__ import annotations

import numpy as np
import pytest

import meshseg
from conftest import ASSETS, cli_json, cli_labels, read_seg_text, run_cli

REFERENCED = sorted(p for p in ASSETS.glob("*.obj") if p.with_suffix(".seg").exists())


@pytest.mark.parametrize("mesh", REFERENCED, ids=lambda p: p.stem)
def test_evaluate_equals_segment_eval(mesh, segment_bin, tmp_path):
    candidate = cli_labels(segment_bin, mesh, tmp_path, "--segments", 4)
    candidate_path = tmp_path / f"{mesh.stem}.seg"
    reference = mesh.with_suffix(".seg")
    expected = cli_json(segment_bin, "eval", mesh, candidate_path, reference)["mean"]
    for labels, ref, m in [
        (candidate, read_seg_text(reference), meshseg.load(mesh)),
        (candidate_path, reference, str(mesh)),
    ]:
        scores = meshseg.evaluate(labels, ref, m)
        assert scores.keys() == expected.keys()
        for k, v in expected.items():
            assert scores[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k


def test_evaluate_averages_several_references(segment_bin, tmp_path):
    mesh = REFERENCED[0]
    reference = mesh.with_suffix(".seg")
    other = tmp_path / "other.seg"
    meshseg.segment(mesh, segments=2).save_seg(other)
    candidate = tmp_path / "cand.seg"
    meshseg.segment(mesh, segments=6).save_seg(candidate)
    expected = cli_json(segment_bin, "eval", mesh, candidate, reference, other)["mean"]
    scores = meshseg.evaluate(candidate, [reference, other], mesh)
    for k, v in expected.items():
        assert scores[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
    # Against itself every error is zero.
    assert all(v == 0 for v in meshseg.evaluate(candidate, candidate, mesh).values())


@pytest.fixture(scope="module")
def start(tmp_path_factory):
    """A mesh, a 4-segment labelling of it and that labelling's file."""
    mesh = REFERENCED[0]
    labels = meshseg.segment(mesh, segments=4).labels
    path = tmp_path_factory.mktemp("edit") / "start.seg"
    np.savetxt(path, labels, fmt="%d")
    return mesh, labels, path


def cli_edit(binary, mesh, labels_path, out, *options):
    run_cli(binary, "edit", mesh, labels_path, "--out", out, *options)
    return read_seg_text(out)


def test_split_equals_segment_edit(start, segment_bin, tmp_path):
    mesh, labels, path = start
    patch = np.flatnonzero(labels == labels[0])
    a, b = int(patch[0]), int(patch[-1])
    expected = cli_edit(segment_bin, mesh, path, tmp_path / "o.seg", "--split", a, b)
    got = meshseg.split(meshseg.load(mesh), labels, a, b)
    np.testing.assert_array_equal(got, expected)
    assert got.max() == labels.max() + 1


def test_merge_equals_segment_edit(start, segment_bin, tmp_path):
    mesh, labels, path = start
    expected = cli_edit(segment_bin, mesh, path, tmp_path / "o.seg", "--merge", 1, 2)
    got = meshseg.merge(mesh, path, [1, 2])
    np.testing.assert_array_equal(got, expected)
    assert got.max() == labels.max() - 1


def test_paint_and_snap_equal_segment_edit(start, segment_bin, tmp_path):
    mesh, labels, path = start
    faces = np.flatnonzero(labels == 1)[:40]
    listed = ",".join(map(str, faces))
    expected = cli_edit(
        segment_bin, mesh, path, tmp_path / "p.seg", "--paint", listed, "--label", 0
    )
    np.testing.assert_array_equal(meshseg.paint(mesh, labels, faces.tolist(), 0), expected)
    expected = cli_edit(
        segment_bin, mesh, path, tmp_path / "ps.seg", "--paint", listed, "--label", 0, "--snap", 3
    )
    np.testing.assert_array_equal(meshseg.paint(mesh, labels, faces.tolist(), 0, snap=3), expected)
    expected = cli_edit(segment_bin, mesh, path, tmp_path / "s.seg", "--snap", 2)
    np.testing.assert_array_equal(meshseg.snap(mesh, labels, 2), expected)


def test_edit_errors_are_value_errors(start):
    mesh, labels, _ = start
    other = int(np.flatnonzero(labels != labels[0])[0])
    with pytest.raises(ValueError, match="a split cuts one patch"):
        meshseg.split(mesh, labels, 0, other)
    with pytest.raises(ValueError, match="face 99999999 is out of range"):
        meshseg.paint(mesh, labels, [99999999], 0)
