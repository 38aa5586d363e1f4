#!/usr/bin/env python3
"""Face-order stability: does a mesh get the same parts when its faces are written in
another order? Another exporter writes the same mesh in another order (issue #24).

    python examples/python/face_order.py ../shared/data/psb-dev [ID...]

For each benchmark model (all 38 of the development slice by default) it decomposes the
mesh as written and with its faces shuffled and each face's corners rotated (a fixed seed),
automatically and with 6 segments, maps the second labelling back to the first face order
and prints the Rand Index distance between the two (0: the same parts), then the means.
Needs the meshseg package (scripts/test.sh installs it into target/python-venv).
"""

from __future__ import annotations

import sys
import time

import numpy as np

import meshseg


def main() -> None:
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    psb = sys.argv[1]
    ids = [int(i) for i in sys.argv[2:]] or [
        i for base in range(1, 400, 20) if base != 261 for i in (base, base + 1)
    ]
    rng = np.random.default_rng(20261222)
    auto, six = [], []
    for model in ids:
        mesh = meshseg.load(f"{psb}/off/{model}.off")
        vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        order = rng.permutation(len(faces))
        turn = (np.arange(3)[None, :] + rng.integers(0, 3, len(faces))[:, None]) % 3
        shuffled = np.take_along_axis(faces[order], turn, axis=1)
        built = meshseg.Mesh(vertices, faces)
        start = time.time()
        line = f"{model:4d}"
        for name, params, out in (("auto", {}, auto), ("k=6", {"segments": 6}, six)):
            first = meshseg.segment(vertices, faces, **params).labels
            second = meshseg.segment(vertices, shuffled, **params).labels
            back = np.empty_like(second)
            back[order] = second
            ri = meshseg.evaluate(back, first, built)["rand_index_error"]
            out.append(ri)
            parts = f"{len(set(first.tolist()))} vs {len(set(second.tolist()))} parts"
            line += f"   {name} RI {ri:.4f} ({parts})"
        print(f"{line}   {time.time() - start:.1f} s", flush=True)
    for name, values in (("auto", auto), ("k=6", six)):
        above = sum(v > 0.005 for v in values)
        print(
            f"{name}: mean RI distance {np.mean(values):.4f}, max {np.max(values):.4f}, "
            f"{above} of {len(values)} models above 0.005"
        )


if __name__ == "__main__":
    main()
