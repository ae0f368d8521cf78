"""A stand-in for ``baxter-grasp batch``, for testing the Ray driver without the Rust binary.

Follows the subcommand's contract: the object list (a mesh folder sorted by name, or a JSON-lines
manifest), object k in shard k mod N, ``--shard I/N`` or the SLURM / Kubernetes variables, the
Parquet file then the manifest (each written to a temporary name and renamed), a shard skipped
when both files exist with the same configuration, exit 0 / 1 / 2. Its grasps are made-up
numbers drawn from the seed and the mesh's hash, so they are deterministic like the real ones.
It sleeps ``FAKE_BATCH_SLEEP`` seconds (default 3) before writing, so a test can kill it mid-run.

Run as ``python fake_baxter_grasp.py batch ...``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import sys
import time

import pyarrow as pa
import pyarrow.parquet as pq

PROGRAM = "baxter-grasp 0.1.0 (fake)"
METRICS = ["robust_force_closure", "ferrari_canny", "gravity", "pfc"]


def fail(code: int, message: str) -> None:
    print(f"error: {message}", file=sys.stderr)
    sys.exit(code)


def parse_shard(args: argparse.Namespace) -> tuple:
    if args.shard:
        try:
            i, n = (int(x) for x in args.shard.split("/"))
        except ValueError:
            fail(2, f"--shard {args.shard}: expected I/N")
    elif "SLURM_ARRAY_TASK_ID" in os.environ:
        i, n = int(os.environ["SLURM_ARRAY_TASK_ID"]), int(os.environ["SLURM_ARRAY_TASK_COUNT"])
    elif "JOB_COMPLETION_INDEX" in os.environ and args.shard_count:
        i, n = int(os.environ["JOB_COMPLETION_INDEX"]), args.shard_count
    else:
        i, n = 0, 1
    if not 0 <= i < n:
        fail(2, f"shard {i}/{n}: expected 0 <= I < N")
    return i, n


def objects(args: argparse.Namespace) -> list:
    if args.meshes:
        names = sorted(f for f in os.listdir(args.meshes) if f.lower().endswith((".obj", ".stl")))
        return [
            {"id": os.path.splitext(f)[0], "mesh": os.path.join(args.meshes, f), "scale": args.scale, "mass": 0.25}
            for f in names
        ]
    base = os.path.dirname(os.path.abspath(args.manifest))
    found = []
    with open(args.manifest) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                entry = json.loads(line)
                mesh = os.path.join(base, entry["mesh"])
            except (ValueError, KeyError) as e:
                fail(2, f"{args.manifest} line {n}: {e}")
            found.append(
                {
                    "id": entry.get("id") or os.path.splitext(os.path.basename(mesh))[0],
                    "mesh": mesh,
                    "scale": entry.get("scale", args.scale),
                    "mass": entry.get("mass", 0.25),
                }
            )
    return found


def sha256(path: str):
    try:
        with open(path, "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()
    except OSError:
        return None


def grasp_rows(obj: dict, sha: str, args: argparse.Namespace) -> list:
    rng = random.Random(f"{args.seed}:{sha}:{obj['scale']}")
    rows = []
    for g in range(args.candidates):
        planned = g < max(1, args.candidates // 2)
        row = {
            "object_id": obj["id"],
            "mesh_sha256": sha,
            "planned": planned,
            "rank": g if planned else None,
            "X_OG": [rng.uniform(-1, 1) for _ in range(16)],
            "contacts": [rng.uniform(-0.03, 0.03) for _ in range(6)],
            "normals": [rng.uniform(-1, 1) for _ in range(6)],
            "width": rng.uniform(0.01, 0.04),
            "roll": rng.uniform(-3.14, 3.14),
            "sim_trials": args.simulate if args.simulate else None,
            "sim_success_rate": rng.random() if args.simulate else None,
        }
        row.update({m: rng.random() for m in METRICS})
        rows.append(row)
    return rows


SCHEMA = pa.schema(
    [
        ("object_id", pa.string()),
        ("mesh_sha256", pa.string()),
        ("planned", pa.bool_()),
        ("rank", pa.uint32()),
        ("X_OG", pa.list_(pa.float64(), 16)),
        ("contacts", pa.list_(pa.float64(), 6)),
        ("normals", pa.list_(pa.float64(), 6)),
        ("width", pa.float64()),
        ("roll", pa.float64()),
        *[(m, pa.float64()) for m in METRICS],
        ("sim_trials", pa.uint32()),
        ("sim_success_rate", pa.float64()),
    ]
)


def main() -> None:
    if sys.argv[1:2] != ["batch"]:
        fail(2, "the fake knows only `batch`")
    p = argparse.ArgumentParser(prog="baxter-grasp batch")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--meshes")
    src.add_argument("--manifest")
    p.add_argument("--out", required=True)
    p.add_argument("--shard")
    p.add_argument("--shard-count", type=int)
    p.add_argument("--candidates", type=int, default=5)
    p.add_argument("--simulate", type=int, default=0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scale", type=float, default=1.0)
    p.add_argument("--quiet", action="store_true")
    try:
        args = p.parse_args(sys.argv[2:])
    except SystemExit:
        sys.exit(2)
    shard, shards = parse_shard(args)
    everything = objects(args)
    mine = [(obj, sha256(obj["mesh"])) for obj in everything[shard::shards]]

    config = {
        "objects": [[o["id"], o["mesh"], sha256(o["mesh"]), o["scale"], o["mass"]] for o in everything],
        "shards": shards,
        "candidates": args.candidates,
        "simulate": args.simulate,
        "seed": args.seed,
    }
    config_sha = hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()
    stem = os.path.join(args.out, f"shard-{shard:05d}-of-{shards:05d}")
    try:
        with open(stem + ".manifest.json") as f:
            if os.path.exists(stem + ".parquet") and json.load(f)["config_sha256"] == config_sha:
                return  # done before with this configuration
    except (OSError, ValueError, KeyError):
        pass

    time.sleep(float(os.environ.get("FAKE_BATCH_SLEEP", "3")))
    rows, entries = [], []
    for obj, sha in mine:
        if sha is None:
            status, reason, got = "error", f"cannot read {obj['mesh']}", []
        elif int(sha[:2], 16) % 5 == 0:
            status, reason, got = "no_feasible", "no collision-free grasp (fake)", []
        else:
            status, reason, got = "ok", None, grasp_rows(obj, sha, args)
        rows += got
        entries.append({"id": obj["id"], "mesh": obj["mesh"], "sha256": sha, "status": status, "reason": reason, "rows": len(got)})
    manifest = {
        "shard": shard,
        "shards": shards,
        "config_sha256": config_sha,
        "program": PROGRAM,
        "seed": args.seed,
        "rows": len(rows),
        "objects": entries,
    }
    try:
        os.makedirs(args.out, exist_ok=True)
        pq.write_table(pa.Table.from_pylist(rows, schema=SCHEMA), stem + ".parquet.tmp")
        os.replace(stem + ".parquet.tmp", stem + ".parquet")
        with open(stem + ".manifest.json.tmp", "w") as f:
            json.dump(manifest, f)
        os.replace(stem + ".manifest.json.tmp", stem + ".manifest.json")
    except OSError as e:
        fail(1, f"cannot write {stem}: {e}")
    if not args.quiet:
        print(f"shard {shard}/{shards}: {len(entries)} objects, {len(rows)} rows", file=sys.stderr)


if __name__ == "__main__":
    main()
