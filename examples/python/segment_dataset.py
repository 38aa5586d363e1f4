#!/usr/bin/env python3
"""Segment a folder of meshes on a Dask cluster: one NAME.seg and one NAME.json per mesh.

    python examples/python/segment_dataset.py MESHES/ OUT/                # a LocalCluster here
    python examples/python/segment_dataset.py MESHES/ OUT/ --scheduler tcp://scheduler:8786
    python examples/python/segment_dataset.py MESHES/ OUT/ --segments 6 --detail fine

Every mesh file under MESHES (.obj, .off, .ply, .stl, in sorted order) is one task; its
outputs go to OUT under the same relative folder: NAME.seg (one label per input face, as
`segment` writes it) and NAME.json (`Segmentation.to_json()`). Each file is written under a
temporary name and renamed into place, the JSON last, so a mesh whose JSON exists is done:
a rerun (after a crash, a pre-empted worker, new meshes added) skips those and segments the
rest. Parameters are `meshseg.segment`'s keywords (`--param name=value` for any of them).

A worker runs one mesh at a time and the engine takes all the cores of its machine (the GIL
is released while it works), so start one single-threaded worker per machine:
`dask worker tcp://scheduler:8786 --nworkers 1 --nthreads 1`.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

EXTENSIONS = {".obj", ".off", ".ply", ".stl"}


def find_meshes(root: Path) -> list[Path]:
    """Mesh files under `root`, sorted (so that every run and every node agrees)."""
    return sorted(p for p in root.rglob("*") if p.suffix.lower() in EXTENSIONS and p.is_file())


def outputs(mesh: Path, root: Path, out: Path) -> tuple[Path, Path]:
    """OUT/REL/NAME.seg and OUT/REL/NAME.json for `mesh` under `root`."""
    base = out / mesh.relative_to(root).with_suffix("")
    return base.with_suffix(".seg"), base.with_suffix(".json")


def segment_one(mesh: str, seg_path: str, json_path: str, params: dict) -> dict:
    """Segments one mesh and writes its two files atomically; runs on a worker."""
    import meshseg

    start = time.perf_counter()
    seg_file, json_file = Path(seg_path), Path(json_path)
    seg_file.parent.mkdir(parents=True, exist_ok=True)
    try:
        seg = meshseg.segment(mesh, **params)
        seg.save_seg(seg_file)  # atomic: written beside, then renamed
        temporary = json_file.with_name(f".{json_file.name}.{os.getpid()}.tmp")
        temporary.write_text(seg.to_json())
        os.replace(temporary, json_file)
    except (OSError, ValueError) as e:
        return {"mesh": mesh, "ok": False, "error": str(e)}
    return {
        "mesh": mesh,
        "ok": True,
        "segments": seg.segments,
        "faces": seg.mesh.n_input_faces,
        "seconds": time.perf_counter() - start,
    }


def parse_value(text: str):
    """A --param value: None, an int, a float, or the text."""
    if text.lower() in ("none", "off"):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("meshes", type=Path, help="folder of mesh files")
    parser.add_argument("out", type=Path, help="output folder")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    parser.add_argument("--segments", type=int, help="segments per mesh (default: automatic)")
    parser.add_argument("--detail", help="coarse, normal, fine or a number in [0, 1]")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="any other keyword of meshseg.segment, e.g. --param epsilon=0.08")
    args = parser.parse_args(argv)

    params: dict = {}
    if args.segments is not None:
        params["segments"] = args.segments
    if args.detail is not None:
        params["detail"] = parse_value(args.detail)
    for item in args.param:
        name, _, value = item.partition("=")
        params[name] = parse_value(value)
    # Check the keywords here, once, rather than on every worker.
    import meshseg

    unknown = set(params) - set(meshseg.parameters()) - {"segments"}
    if unknown:
        parser.error(f"unknown parameter(s) {', '.join(sorted(unknown))}; "
                     f"the parameters are: {', '.join(meshseg.parameters())}")

    meshes = find_meshes(args.meshes)
    todo, skipped = [], 0
    for mesh in meshes:
        seg_path, json_path = outputs(mesh, args.meshes, args.out)
        if json_path.exists() and seg_path.exists():
            skipped += 1
        else:
            todo.append((str(mesh), str(seg_path), str(json_path)))
    print(f"{len(meshes)} meshes: {skipped} done before, {len(todo)} to segment", flush=True)
    if not todo:
        return 0

    from dask.distributed import Client, LocalCluster, as_completed

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    failed = 0
    try:
        futures = [client.submit(segment_one, *job, params, pure=False) for job in todo]
        for future in as_completed(futures):
            result = future.result()
            if result["ok"]:
                print(f"{result['mesh']}: {result['segments']} segments of {result['faces']} "
                      f"faces in {result['seconds']:.2f} s", flush=True)
            else:
                failed += 1
                print(f"error: {result['error']}", file=sys.stderr, flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(json.dumps({"meshes": len(meshes), "skipped": skipped,
                      "segmented": len(todo) - failed, "failed": failed}))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
