"""Shared fixtures: the repository's assets and the `segment` binary that cargo built.

scripts/test.sh passes the binary's path in MESHSEG_SEGMENT_BIN. Without it the tests that
compare with the CLI skip, saying why, unless CI is set, where they fail instead.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
ASSETS = ROOT / "assets"
MESHES = sorted(ASSETS.glob("*.obj"))


@pytest.fixture(scope="session")
def segment_bin() -> Path:
    path = os.environ.get("MESHSEG_SEGMENT_BIN")
    if path and Path(path).is_file():
        return Path(path)
    reason = f"MESHSEG_SEGMENT_BIN is {path!r}: no `segment` binary to compare with"
    if os.environ.get("CI"):
        pytest.fail(reason + " (CI is set)")
    pytest.skip(reason)


def run_cli(binary: Path, *args: object, check: bool = True) -> subprocess.CompletedProcess:
    """Runs `segment ARGS...`; returns the completed process (text output)."""
    done = subprocess.run(
        [str(binary), *map(str, args)], capture_output=True, text=True, timeout=600
    )
    if check and done.returncode != 0:
        raise AssertionError(f"segment {args} failed ({done.returncode}): {done.stderr}")
    return done


def cli_labels(binary: Path, mesh: Path, out: Path, *options: object) -> np.ndarray:
    """The labels `segment MESH --out OUT OPTIONS...` writes to OUT/NAME.seg."""
    run_cli(binary, mesh, "--out", out, "--quiet", "--brief", *options)
    return read_seg_text(out / f"{mesh.stem}.seg")


def read_seg_text(path: Path) -> np.ndarray:
    """A .seg file read with numpy alone (independently of meshseg.read_seg)."""
    return np.loadtxt(path, dtype=np.int64, ndmin=1)


def cli_json(binary: Path, *args: object) -> dict:
    """`segment ARGS... --json`, parsed."""
    return json.loads(run_cli(binary, *args, "--json").stdout)


def cli_error(binary: Path, *args: object) -> str:
    """The `error: ...` message the CLI prints for a failing command, without the prefix."""
    done = run_cli(binary, *args, check=False)
    assert done.returncode != 0, f"segment {args} succeeded"
    lines = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert lines, done.stderr
    return lines[0][len("error: ") :]
