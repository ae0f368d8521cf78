"""Command line: ``python -m baxter_grasp_ray --binary B (--meshes DIR | --manifest F) --out DIR --shards N [-- ARGS]``.

Everything after ``--`` goes to every shard's ``baxter-grasp batch`` as it is. Exit codes follow
the binary's: 0 all shards done, 1 a shard failed at run time after its retries (or the shard
manifests disagree), 2 bad input (a flag here, or a shard the binary refused).
"""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional

from .batch import MANIFEST_NAME, BatchError, run_batch


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m baxter_grasp_ray",
        usage="%(prog)s --binary B (--meshes DIR | --manifest FILE) --out DIR --shards N [options] [-- BATCH_ARGS ...]",
        epilog="example: %(prog)s --binary target/release/baxter-grasp --meshes meshes/ --out out/grasps "
        "--shards 8 -- --candidates 50 --seed 1",
        description="Run `baxter-grasp batch` as one Ray task per shard, then merge the shard manifests "
        f"into OUT/{MANIFEST_NAME}. Arguments after `--` go to every shard's command.",
    )
    p.add_argument("--binary", required=True, help="the baxter-grasp executable (a path, or a name on the workers' PATH)")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--meshes", metavar="DIR", help="folder of .obj/.stl meshes")
    source.add_argument("--manifest", metavar="FILE", help="JSON-lines object list")
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the shard files and the merged manifest")
    p.add_argument("--shards", required=True, type=int, metavar="N", help="number of shards (Ray tasks)")
    p.add_argument("--address", help="Ray cluster to join: host:port, ray://host:port, or auto (the one `ray start` last started here); default: RAY_ADDRESS, else a new local one")
    p.add_argument("--max-retries", type=int, default=3, metavar="R", help="retries per shard (default 3)")
    p.add_argument("--cpus-per-task", type=float, default=1, metavar="C", help="CPUs per shard task and the binary's threads (default 1)")
    p.add_argument("--record-pids", action="store_true", help="write each attempt's worker PID to OUT/.pids/ (for tests)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``) and return its exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    extra: List[str] = []
    if "--" in argv:
        cut = argv.index("--")
        argv, extra = argv[:cut], argv[cut + 1 :]
    args = _parser().parse_args(argv)
    try:
        # The returned dataset is for the Python API; here the shard files and the merged
        # manifest are the result.
        run_batch(
            args.binary,
            args.out,
            args.shards,
            meshes=args.meshes,
            manifest=args.manifest,
            extra_args=extra,
            address=args.address,
            max_retries=args.max_retries,
            quiet=args.quiet,
            record_pids=args.record_pids,
            cpus_per_task=args.cpus_per_task,
        )
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BatchError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2 if e.bad_input else 1
    except OSError as e:  # the out folder cannot be made, say
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
