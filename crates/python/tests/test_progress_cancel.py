"""Progress reaches the callback (or a tqdm bar); Ctrl-C cancels promptly."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

import meshseg
from conftest import MESHES


def test_the_callback_sees_fractions_rising_to_one():
    seen = []
    seg = meshseg.segment(MESHES[0], progress=seen.append)
    assert seg.segments >= 2
    assert seen, "no progress reported"
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert seen == sorted(set(seen)), "each fraction once, rising"
    assert seen[-1] == 1.0


def test_progress_true_draws_a_tqdm_bar(capsys):
    pytest.importorskip("tqdm")
    meshseg.segment(MESHES[0], progress=True)
    err = capsys.readouterr().err
    assert "meshseg" in err and "100%" in err


def test_an_exception_in_the_callback_stops_the_run_and_propagates():
    calls = []

    def stop(fraction):
        calls.append(fraction)
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        meshseg.segment(MESHES[0], progress=stop)
    assert len(calls) == 1


# A run of several seconds: a 160k-face torus, through the exact path (no proxy), in a
# child process that reports when the engine has started.
CHILD = r"""
import sys, time
import numpy as np
import meshseg

n, m = 400, 200
u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n, endpoint=False),
                   np.linspace(0, 2 * np.pi, m, endpoint=False), indexing="ij")
r = 1 + 0.3 * np.cos(3 * u)
V = np.stack([(2 + r * np.cos(v)) * np.cos(u), (2 + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1).reshape(-1, 3)
i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
a, b = i * m + j, ((i + 1) % n) * m + j
c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
mesh = meshseg.Mesh(V, F)
print("started", flush=True)
try:
    meshseg.segment(mesh, proxy_faces=None)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter(), flush=True)
"""


def test_ctrl_c_raises_keyboard_interrupt_within_a_fraction_of_a_second():
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD], stdout=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout.readline().strip() == "started"
        time.sleep(1.0)  # well inside the engine's run
        assert child.poll() is None, "the run ended before the signal"
        sent = time.perf_counter()
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=30)
        exited = time.perf_counter()
    finally:
        child.kill()
    words = out.split()
    assert words[0] == "interrupted", out
    latency = float(words[1]) - sent
    print(f"KeyboardInterrupt {latency * 1000:.0f} ms after SIGINT, exit after {(exited - sent) * 1000:.0f} ms")
    assert latency < 0.5, latency
