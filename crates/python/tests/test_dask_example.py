"""examples/python/segment_dataset.py on a LocalCluster of 2 workers over the assets."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

import meshseg
from conftest import ASSETS, MESHES, ROOT, read_seg_text

SCRIPT = ROOT / "examples" / "python" / "segment_dataset.py"


def run(*args):
    return subprocess.run(
        [sys.executable, str(SCRIPT), *map(str, args)],
        capture_output=True, text=True, timeout=600,
    )


def test_the_dask_example_writes_one_seg_and_one_json_per_mesh_and_reruns_idempotently(tmp_path):
    pytest.importorskip("dask.distributed")
    data = tmp_path / "data"
    (data / "sub").mkdir(parents=True)
    for mesh in MESHES[:3]:
        shutil.copy(mesh, data)
    shutil.copy(MESHES[3], data / "sub")
    out = tmp_path / "out"
    done = run(data, out, "--workers", 2, "--segments", 4)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert summary == {"meshes": 4, "skipped": 0, "segmented": 4, "failed": 0}
    for mesh in sorted(data.rglob("*.obj")):
        base = out / mesh.relative_to(data).with_suffix("")
        labels = read_seg_text(base.with_suffix(".seg"))
        np.testing.assert_array_equal(labels, meshseg.segment(mesh, segments=4).labels)
        doc = json.loads(base.with_suffix(".json").read_text())
        assert doc["labels"] == labels.tolist() and doc["segments"] == 4
    written = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    assert len(written) == 8, sorted(written)

    # A rerun does nothing; a new mesh is the only one segmented.
    again = run(data, out, "--workers", 2, "--segments", 4)
    assert again.returncode == 0, again.stderr
    assert "4 done before, 0 to segment" in again.stdout
    shutil.copy(ASSETS / "table.obj", data / "table2.obj")
    third = run(data, out, "--workers", 2, "--segments", 4)
    assert third.returncode == 0, third.stderr
    assert json.loads(third.stdout.strip().splitlines()[-1])["segmented"] == 1
    assert {p: p.stat().st_mtime_ns for p in written} == written
