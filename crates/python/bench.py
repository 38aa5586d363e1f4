#!/usr/bin/env python3
"""What the Python binding costs over the Rust library, and how fast arrays go in.

    python crates/python/bench.py --segment target/release/segment [--mesh M.obj] [--runs 5]

1. Overhead on one ~20,000-face mesh (default: assets/dumbbell.obj with every triangle
   split in four, 23,632 faces; or --mesh). The Rust library's time is the decomposition
   time the `segment` binary measures around `decompose_with` (its NAME.json,
   timings.decompose), the same mesh and parameters; Python's is the wall time of
   `meshseg.segment(mesh)` on a loaded Mesh, measured around the call. Runs alternate
   (Rust, Python, Rust, …) so that both see the same machine; the medians are compared.
   The overhead inside one call (its wall time minus the engine's own decompose time) is
   printed too: it is what the binding adds with no run-to-run noise in it.
2. Conversion of a 1,000,000-face mesh: (n, 3) float64 and (m, 3) int64 arrays into the
   engine's storage (`Mesh(V, F).timings["read"]`, float32/int32 and F-ordered too), the
   mesh build beside it, and the arrays and labels back out.

Build the wheel with the release profile first (`pip install ./crates/python`) and the
binary with `cargo build --release --bin segment`, so that both run the same optimised
engine. Targets: overhead ≤ 3 %, conversion ≤ 50 ms.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import meshseg

ROOT = Path(__file__).resolve().parents[2]


def split_in_four(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each triangle into four at its edge midpoints (shared midpoints made once)."""
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    unique, inverse = np.unique(edges, axis=0, return_inverse=True)
    mids = len(V) + inverse.reshape(3, -1).T  # per face: midpoints of (01, 12, 20)
    V2 = np.concatenate([V, 0.5 * (V[unique[:, 0]] + V[unique[:, 1]])])
    a, b, c = F.T
    ab, bc, ca = mids.T
    F2 = np.concatenate([np.stack(t, 1) for t in ([a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca])])
    return V2, F2


def write_obj(path: Path, V: np.ndarray, F: np.ndarray) -> None:
    with open(path, "w") as f:
        np.savetxt(f, V, fmt="v %.9g %.9g %.9g")
        np.savetxt(f, F + 1, fmt="f %d %d %d")


def torus(faces: int) -> tuple[np.ndarray, np.ndarray]:
    """A bumpy torus of about `faces` triangles."""
    m = int(np.sqrt(faces / 4))
    n = faces // (2 * m)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n, endpoint=False),
                       np.linspace(0, 2 * np.pi, m, endpoint=False), indexing="ij")
    r = 1 + 0.3 * np.cos(5 * u)
    V = np.stack([(2 + r * np.cos(v)) * np.cos(u), (2 + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    a, b = i * m + j, ((i + 1) % n) * m + j
    c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return V.reshape(-1, 3), F


def rust_decompose_seconds(segment: Path, mesh: Path, out: Path) -> float:
    subprocess.run([str(segment), str(mesh), "--out", str(out), "--quiet", "--brief"],
                   check=True, stdout=subprocess.DEVNULL)
    return json.loads((out / f"{mesh.stem}.json").read_text())["timings"]["decompose"]


def overhead(segment: Path, mesh_path: Path | None, runs: int, tmp: Path) -> None:
    if mesh_path is None:
        base = meshseg.load(ROOT / "assets" / "dumbbell.obj")
        V, F = split_in_four(base.vertices, base.faces)
        mesh_path = tmp / "dumbbell4.obj"
        write_obj(mesh_path, V, F)
    mesh = meshseg.load(mesh_path)
    print(f"1. overhead: {mesh_path.name}, {mesh.n_input_faces} faces, automatic mode, {runs} runs each")
    rust, python, inside = [], [], []
    labels = None
    for _ in range(runs):
        rust.append(rust_decompose_seconds(segment, mesh_path, tmp / "out"))
        start = time.perf_counter()
        seg = meshseg.segment(mesh)
        python.append(time.perf_counter() - start)
        inside.append(python[-1] - seg.timings["decompose"])
        labels = seg.labels
    cli = np.loadtxt(tmp / "out" / f"{mesh_path.stem}.seg", dtype=np.int64)
    same = "equal" if np.array_equal(cli, labels) else "DIFFERENT"
    r, p = min(rust), min(python)
    rm, pm = statistics.median(rust), statistics.median(python)
    print(f"   Rust library (segment's decompose time): best {r * 1000:8.1f} ms  runs {fmt(rust)}")
    print(f"   Python meshseg.segment (wall):           best {p * 1000:8.1f} ms  runs {fmt(python)}")
    print(f"   overhead: best Python / best Rust = {p / r:.4f} ({(p / r - 1) * 100:+.2f} %), target ≤ +3 %; "
          f"medians {pm / rm:.4f} ({(pm / rm - 1) * 100:+.2f} %)")
    print(f"   inside one call (wall − engine decompose): median {statistics.median(inside) * 1000:.2f} ms "
          f"= {statistics.median(inside) / r * 100:.2f} % of the engine's time; labels {same} to the CLI's")


def fmt(seconds: list[float]) -> str:
    return " ".join(f"{s * 1000:.0f}" for s in seconds)


def conversion(faces: int, runs: int) -> None:
    V, F = torus(faces)
    print(f"2. conversion: {len(F)} faces, {len(V)} vertices, best of {runs}")
    cases = {
        "float64/int64 C": (V, F),
        "float32/int32 C": (V.astype(np.float32), F.astype(np.int32)),
        "float64/int64 F": (np.asfortranarray(V), np.asfortranarray(F)),
    }
    for name, (v, f) in cases.items():
        read, build, total = [], [], []
        for _ in range(runs):
            start = time.perf_counter()
            mesh = meshseg.Mesh(v, f)
            total.append(time.perf_counter() - start)
            read.append(mesh.timings["read"])
            build.append(mesh.timings["build"])
        print(f"   {name}: arrays in {min(read) * 1000:6.1f} ms (target ≤ 50 ms); "
              f"mesh build {min(build) * 1000:7.1f} ms; Mesh(V, F) in all {min(total) * 1000:7.1f} ms")
    out = []
    for _ in range(runs):
        start = time.perf_counter()
        mesh.vertices, mesh.faces, mesh.face_source
        out.append(time.perf_counter() - start)
    print(f"   arrays out (vertices, faces, face_source): {min(out) * 1000:.1f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--segment", type=Path, default=ROOT / "target" / "release" / "segment")
    parser.add_argument("--mesh", type=Path, help="the ~20k-face mesh (default: a subdivided asset)")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--faces", type=int, default=1_000_000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        overhead(args.segment, args.mesh, args.runs, Path(tmp))
    conversion(args.faces, args.runs)


if __name__ == "__main__":
    main()
