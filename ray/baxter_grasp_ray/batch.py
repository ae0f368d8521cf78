"""Run ``baxter-grasp batch`` shards as Ray tasks, merge their manifests, read their grasps.

One Ray task per shard runs the binary with ``--shard I/N``; the binary writes
``shard-IIIII-of-NNNNN.parquet`` and ``shard-IIIII-of-NNNNN.manifest.json`` into the out
folder. The folder must be one that every Ray node and the driver see (a local folder on a
one-machine cluster, a shared file system otherwise), since the driver merges the manifests
and reads the Parquet files from it.
"""

from __future__ import annotations

import ctypes
import json
import logging
import os
import signal
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Union

import ray
import ray.data

PathLike = Union[str, "os.PathLike[str]"]

#: The merged manifest's file name in the out folder.
MANIFEST_NAME = "manifest.json"
#: The object statuses a shard manifest may report; the merged counts always list these three.
STATUSES = ("ok", "no_feasible", "error")
#: The folder, inside the out folder, of the worker PID files that ``record_pids`` writes.
PID_DIR = ".pids"

# Lines of the binary's stderr kept in a failure's message.
_TAIL_LINES = 20


def shard_stem(shard: int, shards: int) -> str:
    """The binary's file stem for shard ``shard`` (0-based) of ``shards``: ``shard-00002-of-00004``."""
    return f"shard-{shard:05d}-of-{shards:05d}"


def pid_file_name(shard: int, shards: int, attempt: int) -> str:
    """The PID file of ``attempt`` (1 for the first run, 2 for the first retry, ...) of a shard."""
    return f"{shard_stem(shard, shards)}.attempt-{attempt}.pid"


class ShardError(Exception):
    """One run of the binary for one shard failed.

    ``shard`` is the shard's index, ``returncode`` the binary's exit status (negative: the
    signal that killed it; ``None``: it could not be started) and ``detail`` what went wrong,
    with the tail of the binary's stderr.
    """

    def __init__(self, shard: int, returncode: Optional[int], detail: str):
        # Every argument goes to Exception so that the exception pickles (Ray ships it back).
        super().__init__(shard, returncode, detail)
        self.shard = shard
        self.returncode = returncode
        self.detail = detail

    def __str__(self) -> str:
        return f"shard {self.shard}: {self.detail}"


class ShardFailed(ShardError):
    """A runtime failure of the binary (exit 1, killed by a signal, no manifest after exit 0).

    Ray retries the task on this exception (``retry_exceptions``).
    """


class ShardBadInput(ShardError):
    """The binary refused its input (exit 2) or could not be started: retrying cannot help, so Ray does not."""


class BatchError(RuntimeError):
    """The batch did not complete: shards that still failed after their retries, or manifests that disagree.

    ``failures`` maps each failed shard to its error text (empty when the manifests are at
    fault); ``bad_input`` is true when every failed shard was refused as bad input.
    """

    def __init__(self, message: str, failures: Optional[Dict[int, str]] = None, bad_input: bool = False):
        super().__init__(message)
        self.failures = dict(failures or {})
        self.bad_input = bad_input


def _resolve_prctl():
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


# Resolved once here, not in the forked child: the child should do as little as possible
# between fork and exec.
_PRCTL = _resolve_prctl()
_PR_SET_PDEATHSIG = 1


def _die_with_worker() -> None:
    # preexec_fn of the binary: the kernel SIGKILLs it when the worker that started it dies.
    # Without this, a killed worker leaves the binary running as an orphan, still writing the
    # shard that Ray's retry writes again at the same time.
    _PRCTL(_PR_SET_PDEATHSIG, signal.SIGKILL)


def _claim_attempt(pid_dir: str, shard: int, shards: int) -> int:
    """Write this worker's PID into the first free attempt's PID file and return that attempt number."""
    os.makedirs(pid_dir, exist_ok=True)
    tmp = os.path.join(pid_dir, f".{shard_stem(shard, shards)}.{os.getpid()}.tmp")
    with open(tmp, "w") as f:
        f.write(f"{os.getpid()}\n")
    try:
        attempt = 1
        while True:
            # A hard link appears whole and fails if the name exists: a reader never sees a
            # half-written file, and two attempts never claim one number.
            try:
                os.link(tmp, os.path.join(pid_dir, pid_file_name(shard, shards, attempt)))
                return attempt
            except FileExistsError:
                attempt += 1
    finally:
        os.unlink(tmp)


def _describe(returncode: int) -> str:
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit {returncode}"


def _tail(text: str) -> str:
    lines = text.strip().splitlines()[-_TAIL_LINES:]
    return "\n".join("    " + line for line in lines)


def _shard_task(
    cmd: List[str], shard: int, shards: int, out: str, cwd: str, pid_dir: Optional[str], threads: int
) -> Dict[str, Any]:
    """The Ray task's body: run the binary for one shard and sum up the manifest it wrote."""
    start = time.monotonic()
    attempt = _claim_attempt(pid_dir, shard, shards) if pid_dir else None
    env = dict(os.environ)
    # The binary's thread pool (rayon) sizes itself to the whole machine by default; keep it to
    # the CPUs that Ray reserved for this task. A RAYON_NUM_THREADS the cluster sets wins.
    env.setdefault("RAYON_NUM_THREADS", str(threads))
    try:
        proc = subprocess.run(
            cmd,
            # Relative paths in the extra arguments mean what they meant to the driver, where
            # this node has the driver's folder.
            cwd=cwd if os.path.isdir(cwd) else None,
            env=env,
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            errors="replace",
            preexec_fn=_die_with_worker if _PRCTL is not None else None,
        )
    except OSError as e:
        raise ShardBadInput(shard, None, f"cannot run {cmd[0]}: {e}") from None
    if proc.returncode != 0:
        detail = f"{' '.join(cmd)}: {_describe(proc.returncode)}\n{_tail(proc.stderr or proc.stdout)}"
        error = ShardBadInput if proc.returncode == 2 else ShardFailed
        raise error(shard, proc.returncode, detail)
    manifest_path = os.path.join(out, shard_stem(shard, shards) + ".manifest.json")
    try:
        with open(manifest_path) as f:
            manifest = json.load(f)
    except (OSError, ValueError) as e:
        raise ShardFailed(shard, 0, f"the binary exited 0 but its manifest cannot be read: {e}") from None
    return {
        "shard": shard,
        "objects": len(manifest.get("objects", [])),
        "rows": manifest.get("rows"),
        "attempt": attempt,
        "pid": os.getpid(),
        "seconds": time.monotonic() - start,
    }


# Not a decorator: this way Ray pickles the task by reference to this module, which each
# worker imports (the package must be installed on every node), instead of by value with
# copies of its globals (a ctypes function among them, which cannot be pickled).
_run_shard = ray.remote(_shard_task)


def _write_json(path: str, value: Any) -> None:
    # Temporary name, then rename, like the binary: a reader never sees half a manifest.
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(value, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)


def merge_manifests(out: PathLike, shards: int) -> Dict[str, Any]:
    """Merge the ``shards`` shard manifests in ``out`` into ``out/manifest.json`` and return it.

    The merged manifest holds every object in the original object order (each with its
    ``shard`` and its 0-based ``index`` in the whole set), the total ``rows`` and
    ``objects_count``, ``status_counts`` per status, and ``shard_files`` with each shard's
    files, rows and ``config_sha256``. The shards must agree on ``config_sha256``,
    ``program`` and ``seed``, which the merged manifest then states once.

    Works on any out folder the binary filled, with or without Ray (a SLURM array, say).
    Raises :class:`BatchError` when a shard manifest is missing, unreadable or disagrees.
    """
    out = os.fspath(out)
    manifests = []
    for i in range(shards):
        path = os.path.join(out, shard_stem(i, shards) + ".manifest.json")
        try:
            with open(path) as f:
                m = json.load(f)
        except (OSError, ValueError) as e:
            raise BatchError(f"shard manifest {path}: {e}") from None
        if m.get("shard") != i or m.get("shards") != shards:
            raise BatchError(f"{path} says shard {m.get('shard')} of {m.get('shards')}, expected {i} of {shards}")
        manifests.append(m)

    agreed = {}
    for key in ("config_sha256", "program", "seed"):
        values = {json.dumps(m.get(key)) for m in manifests}
        if len(values) != 1:
            raise BatchError(f"the shard manifests in {out} disagree on {key}: {', '.join(sorted(values))}")
        agreed[key] = manifests[0].get(key)

    # Object k of the whole set is object k // N of shard k % N (the binary deals them out
    # round-robin), so object j of shard i is object i + j * N.
    objects = [
        dict(obj, shard=i, index=i + j * shards) for i, m in enumerate(manifests) for j, obj in enumerate(m["objects"])
    ]
    objects.sort(key=lambda o: o["index"])
    if [o["index"] for o in objects] != list(range(len(objects))):
        counts = [len(m["objects"]) for m in manifests]
        raise BatchError(f"the shards' object counts {counts} do not come from one object list dealt to {shards} shards")

    status_counts = {status: 0 for status in STATUSES}
    for obj in objects:
        status_counts[obj["status"]] = status_counts.get(obj["status"], 0) + 1

    merged = {
        "shards": shards,
        **agreed,
        "rows": sum(m["rows"] for m in manifests),
        "objects_count": len(objects),
        "status_counts": status_counts,
        "shard_files": [
            {
                "shard": i,
                "parquet": m.get("parquet", shard_stem(i, shards) + ".parquet"),
                "manifest": shard_stem(i, shards) + ".manifest.json",
                "rows": m["rows"],
                "objects": len(m["objects"]),
                "config_sha256": m["config_sha256"],
            }
            for i, m in enumerate(manifests)
        ],
        "objects": objects,
    }
    _write_json(os.path.join(out, MANIFEST_NAME), merged)
    return merged


def _read_parquet(paths: List[str]) -> "ray.data.Dataset":
    # Ray 2.61's new Parquet datasource ("V2") lists the files in 8 threads, each importing
    # fsspec's HTTP file system to check the paths' scheme. Without aiohttp (which ray[data]
    # does not install) those imports race, and most reads fail with "cannot import name
    # 'HTTPFileSystem'" (5 of 6 here). The V1 datasource resolves the paths in one thread;
    # the dataset keeps the context it was made with, so the flag is set only around this call.
    context = ray.data.DataContext.get_current()
    if not hasattr(context, "use_datasource_v2"):
        return ray.data.read_parquet(paths)
    saved = context.use_datasource_v2
    context.use_datasource_v2 = False
    try:
        return ray.data.read_parquet(paths)
    finally:
        context.use_datasource_v2 = saved


def _log(quiet: bool, message: str) -> None:
    if not quiet:
        print(f"baxter-grasp-ray: {message}", file=sys.stderr, flush=True)


def run_batch(
    binary: PathLike,
    out: PathLike,
    shards: int,
    meshes: Optional[PathLike] = None,
    manifest: Optional[PathLike] = None,
    extra_args: Sequence[str] = (),
    address: Optional[str] = None,
    max_retries: int = 3,
    quiet: bool = False,
    record_pids: bool = False,
    cpus_per_task: float = 1,
) -> "ray.data.Dataset":
    """Run ``binary batch`` as ``shards`` Ray tasks and return a dataset over the shards' grasps.

    Give exactly one of ``meshes`` (a folder of .obj/.stl files) and ``manifest`` (a JSON-lines
    object list); ``out`` is the folder the shard files and the merged ``manifest.json`` go to.
    ``extra_args`` are passed to every shard's command as they are (``--candidates 10``, ...);
    ``--quiet`` is added unless they hold it. The binary runs in the driver's working folder
    where a node has it, so relative paths mean the same as for the driver.

    ``address=None`` joins the cluster that ``RAY_ADDRESS`` names, else starts a local one for
    this run; an address string (``"127.0.0.1:6379"``, ``"ray://host:10001"``) joins that
    cluster, and ``"auto"`` the one last started on this machine with ``ray start``. An already
    initialised Ray is used as it is.

    Each task is retried up to ``max_retries`` times, both when its worker dies (a system
    failure: a killed worker, a lost node) and when the binary fails at run time (exit 1, a
    signal); a bad input (exit 2) is not retried. A shard the binary had finished before is
    skipped by the binary itself, so re-running a failed batch redoes only the missing shards.

    Progress (shards done of the total) goes to stderr unless ``quiet``. With ``record_pids``
    each attempt first writes its worker's PID to ``out/.pids/shard-IIIII-of-NNNNN.attempt-A.pid``
    (A = 1, 2, ...; earlier runs' files are removed first), so a test can kill a worker mid-task.
    ``cpus_per_task`` is the CPUs Ray reserves per task, also the binary's thread count
    (``RAYON_NUM_THREADS``, unless the environment sets it).

    Returns ``ray.data.read_parquet`` over the shard files, in shard order (Ray Data keeps the
    order of rows only when ``DataContext.execution_options.preserve_order`` is set).
    Raises :class:`ValueError` for bad arguments and :class:`BatchError` when a shard still
    failed after its retries or the shard manifests disagree (the merged manifest is then not
    written).
    """
    if (meshes is None) == (manifest is None):
        raise ValueError("give exactly one of meshes= and manifest=")
    if shards < 1:
        raise ValueError(f"shards must be at least 1, got {shards}")
    if max_retries < 0:
        raise ValueError(f"max_retries must be at least 0, got {max_retries}")

    out = os.path.abspath(out)
    os.makedirs(out, exist_ok=True)
    binary = os.fspath(binary)
    # A bare name is looked up on each worker's PATH; a path is made absolute for the workers.
    if os.sep in binary:
        binary = os.path.abspath(binary)
    source = ["--meshes", os.path.abspath(meshes)] if meshes is not None else ["--manifest", os.path.abspath(manifest)]
    extra = [os.fspath(a) for a in extra_args]
    if "--quiet" not in extra:
        extra.append("--quiet")

    pid_dir = None
    if record_pids:
        pid_dir = os.path.join(out, PID_DIR)
        os.makedirs(pid_dir, exist_ok=True)
        for name in os.listdir(pid_dir):
            if name.endswith(".pid"):
                os.unlink(os.path.join(pid_dir, name))

    if not ray.is_initialized():
        # Not Ray's own default for None, which also tries the cluster last started on this
        # machine: after that cluster has stopped, it waits for it forever.
        if address is None and not os.environ.get("RAY_ADDRESS"):
            address = "local"
        ray.init(address=address, logging_level=logging.WARNING if quiet else logging.INFO)

    started = time.monotonic()
    cwd = os.getcwd()
    refs = {}
    for i in range(shards):
        cmd = [binary, "batch", *source, "--out", out, "--shard", f"{i}/{shards}", *extra]
        task = _run_shard.options(
            name=f"baxter-grasp batch {shard_stem(i, shards)}",
            num_cpus=cpus_per_task,
            max_retries=max_retries,
            retry_exceptions=[ShardFailed],
        )
        refs[task.remote(cmd, i, shards, out, cwd, pid_dir, max(1, int(cpus_per_task)))] = i
    _log(quiet, f"{shards} shard(s) submitted, out {out}")

    pending = list(refs)
    failures: Dict[int, str] = {}
    bad_input = True
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                i = refs[ref]
                done = shards - len(pending)
                try:
                    info = ray.get(ref)
                except ShardError as e:
                    # Ray raises a RayTaskError that is also the task's exception class; its
                    # cause holds the plain message without Ray's traceback.
                    failures[i] = str(getattr(e, "cause", e))
                    bad_input = bad_input and isinstance(e, ShardBadInput)
                except ray.exceptions.RayError as e:
                    failures[i] = f"shard {i}: {e}"
                    bad_input = False
                else:
                    attempt = f", attempt {info['attempt']}" if info["attempt"] else ""
                    _log(
                        quiet,
                        f"{done}/{shards} shards done (shard {i}: {info['objects']} objects, "
                        f"{info['rows']} rows{attempt}, {info['seconds']:.1f} s)",
                    )
                    continue
                _log(quiet, f"{done}/{shards} shards done (shard {i} FAILED)")
    except BaseException:
        # Interrupted (Ctrl-C, say): stop the shards still running rather than leave them behind.
        for ref in pending:
            ray.cancel(ref, force=True)
        raise

    if failures:
        listing = "\n".join(failures[i] for i in sorted(failures))
        raise BatchError(
            f"{len(failures)} of {shards} shard(s) failed (a bad input at once, anything else after "
            f"up to {max_retries} retries):\n{listing}",
            failures,
            bad_input,
        )
    merged = merge_manifests(out, shards)
    _log(
        quiet,
        f"all {shards} shards done in {time.monotonic() - started:.1f} s: {merged['objects_count']} objects "
        f"({', '.join(f'{k} {v}' for k, v in merged['status_counts'].items())}), {merged['rows']} rows, "
        f"{os.path.join(out, MANIFEST_NAME)}",
    )
    return _read_parquet([os.path.join(out, shard_stem(i, shards) + ".parquet") for i in range(shards)])
