"""The engine runs with the GIL released; the labels do not depend on the thread count."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import meshseg
from conftest import MESHES


def test_other_python_threads_run_while_the_engine_works():
    mesh = meshseg.load(MESHES[-1])
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.05)
    start = time.perf_counter()
    try:
        meshseg.segment(mesh)
    finally:
        end = time.perf_counter()
        done.set()
        counter.join()
    # A call that held the GIL would stop the counter for its whole length: no tick inside
    # it, one gap as long as the call. Released, the counter goes on ticking throughout.
    inside = [t for t in ticks if start <= t <= end]
    stamps = [start, *inside, end]
    gap = max(b - a for a, b in zip(stamps, stamps[1:]))
    assert len(inside) >= 10 and gap < 0.5 * (end - start), (len(inside), gap, end - start)


def test_a_thread_pool_gives_the_serial_labels():
    meshes = [meshseg.load(m) for m in MESHES]
    serial = [meshseg.segment(m, segments=4).labels for m in meshes]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(lambda m: meshseg.segment(m, segments=4).labels, meshes * 2))
    for i, labels in enumerate(parallel):
        np.testing.assert_array_equal(labels, serial[i % len(meshes)])


def test_one_engine_thread_gives_the_same_labels():
    script = (
        "import sys, meshseg\n"
        "seg = meshseg.segment(sys.argv[1])\n"
        "print(','.join(map(str, seg.labels)))\n"
    )
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    one = subprocess.run(
        [sys.executable, "-c", script, str(MESHES[1])],
        env=env, capture_output=True, text=True, check=True,
    ).stdout.strip()
    expected = ",".join(map(str, meshseg.segment(MESHES[1]).labels))
    assert one == expected
