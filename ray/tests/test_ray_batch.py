"""End-to-end test of baxter_grasp_ray: 4 shards on a Ray cluster, one worker killed mid-task.

Run as a script (``python ray/tests/test_ray_batch.py``) with the package installed. It

1. writes a JSON-lines manifest of the fixtures ``random/000.obj`` ... ``019.obj`` at scale 0.006;
2. runs its 4 shards with ``run_batch`` and, while shard 1's binary runs, SIGKILLs the Ray
   worker of that task (its PID from the PID file the task writes): the run must finish all
   the same, shard 1 retried in a new worker, and the killed worker's binary must die with it;
3. runs the same 4 shards locally (plain subprocess, a fresh out folder) and checks that every
   shard's Parquet table and manifest objects equal the Ray run's, that the merged manifest
   sums them up, and that the returned dataset counts every row;
4. removes one shard's files and re-runs: the binary redoes that shard alone;
5. runs a binary that fails once per shard with exit 1 (each shard retried, then done), and
   a bad flag (exit 2: a BatchError, with no retry).

The Ray run of step 2 calls the binary through a wrapper that waits ``HOLD_SECONDS`` and then
execs it (the same process, so the worker's death signal reaches the binary too): the test
finds the worker's child during the wait, and kills the worker right after the exec.

Environment: ``BAXTER_GRASP_BIN`` (default ``<repo>/target/release/baxter-grasp``; ``fake``
runs ``fake_baxter_grasp.py`` beside this file), ``FIXTURES`` (default
``<repo>/../shared/fixtures``), ``RAY_TEST_WORK`` (scratch folder, default
``<repo>/target/ray-test``, emptied first) and ``RAY_ADDRESS`` (the cluster; unset: the last one
started on this machine, else a new local one).
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pyarrow.parquet as pq
import ray

import baxter_grasp_ray
from baxter_grasp_ray import BatchError, merge_manifests, pid_file_name, run_batch, shard_stem

REPO = Path(__file__).resolve().parents[2]
SHARDS = 4
KILLED_SHARD = 1
HOLD_SECONDS = 1.0
# Small settings, passed through to every shard's `baxter-grasp batch`.
EXTRA_ARGS = ["--candidates", "10", "--seed", "7", "--quiet"]

passed = 0


def check(condition: bool, what: str) -> None:
    """An assert that survives `python -O` and counts the checks for the closing line."""
    global passed
    if not condition:
        raise AssertionError(what)
    passed += 1


def write_wrapper(path: Path, command: list, hold: float = 0, fail_once_dir: Path = None) -> str:
    """An executable that becomes `command` plus its own arguments, after waiting `hold` seconds.

    With `fail_once_dir`, its first call for each `--shard` exits 1 instead (a runtime failure).
    """
    path.write_text(
        f"#!{sys.executable}\n"
        "import os, sys, time\n"
        f"fail_once_dir = {str(fail_once_dir) if fail_once_dir else None!r}\n"
        "if fail_once_dir:\n"
        "    os.makedirs(fail_once_dir, exist_ok=True)\n"
        "    shard = sys.argv[sys.argv.index('--shard') + 1].replace('/', '-of-')\n"
        "    try:\n"
        "        os.close(os.open(os.path.join(fail_once_dir, shard), os.O_CREAT | os.O_EXCL | os.O_WRONLY))\n"
        "        sys.exit('error: this shard fails once (test)')\n"
        "    except FileExistsError:\n"
        "        pass\n"
        f"time.sleep({hold})\n"
        f"command = {command!r}\n"
        "os.execv(command[0], command + sys.argv[1:])\n"
    )
    path.chmod(0o755)
    return str(path)


def binary_command() -> list:
    """The command prefix that runs the binary: the real one, or the fake through this Python."""
    chosen = os.environ.get("BAXTER_GRASP_BIN", str(REPO / "target/release/baxter-grasp"))
    if chosen == "fake":
        return [sys.executable, str(Path(__file__).with_name("fake_baxter_grasp.py"))]
    path = Path(chosen).resolve()
    if not os.access(path, os.X_OK):
        sys.exit(f"error: BAXTER_GRASP_BIN {path} is not an executable (build it first, or BAXTER_GRASP_BIN=fake)")
    return [str(path)]


def write_object_list(path: Path, fixtures: Path) -> list:
    meshes = [fixtures / "random" / f"{k:03d}.obj" for k in range(20)]
    missing = [str(m) for m in meshes if not m.is_file()]
    check(not missing, f"the fixtures exist (set FIXTURES to the shared fixtures folder): missing {missing}")
    ids = []
    with open(path, "w") as f:
        for k, mesh in enumerate(meshes):
            ids.append(f"random-{k:03d}")
            # Mesh paths are relative to the manifest's folder.
            line = {"mesh": os.path.relpath(mesh, path.parent), "id": ids[-1], "scale": 0.006, "mass": 0.25}
            f.write(json.dumps(line) + "\n")
    return ids


def proc_stat(pid: int):
    """(state, parent PID) of a process, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            after_name = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return after_name[0], int(after_name[1])


def cmdline(pid: int) -> list:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0")
    except OSError:
        return []


def alive(pid: int) -> bool:
    stat = proc_stat(pid)
    return stat is not None and stat[0] not in ("Z", "X")


def kill_worker_mid_task(pid_file: Path, wrapper: str, shard_arg: str, killed: dict) -> None:
    """Wait for the shard's first attempt to exec the binary, then SIGKILL the worker that runs it."""
    deadline = time.monotonic() + 120
    while not pid_file.exists():
        if time.monotonic() > deadline:
            killed["error"] = f"no {pid_file} within 120 s"
            return
        time.sleep(0.02)
    worker = int(pid_file.read_text())
    # The worker's child: the wrapper, which waits HOLD_SECONDS before it execs the binary.
    child = None
    while child is None and time.monotonic() < deadline:
        for entry in os.listdir("/proc"):
            if entry.isdigit() and (proc_stat(int(entry)) or ("", 0))[1] == worker and shard_arg in cmdline(int(entry)):
                child = int(entry)
        time.sleep(0.01)
    while child is not None and alive(child):
        if wrapper not in cmdline(child):  # exec'd: the binary itself runs now
            os.kill(worker, signal.SIGKILL)
            killed.update(worker=worker, binary=child, at=time.monotonic())
            return
        time.sleep(0.002)
    killed["error"] = f"worker {worker} never ran the binary for shard {shard_arg} (child {child})"


def attempts(out: Path) -> dict:
    """The attempt PID files of a run, by attempt number."""
    found: dict = {}
    for p in (out / baxter_grasp_ray.PID_DIR).glob("*.pid"):
        found.setdefault(int(p.name.rsplit("attempt-", 1)[1][: -len(".pid")]), []).append(p.name)
    return found


def main() -> None:
    started = time.monotonic()
    # Ray Data logs its plans and progress at INFO; the test's own lines are enough.
    logging.getLogger("ray.data").setLevel(logging.WARNING)
    fixtures = Path(os.environ.get("FIXTURES", REPO.parent / "shared" / "fixtures")).resolve()
    work = Path(os.environ.get("RAY_TEST_WORK", REPO / "target" / "ray-test")).resolve()
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    command = binary_command()
    binary = command[0] if len(command) == 1 else write_wrapper(work / "fake", command)
    objects_file = work / "objects.jsonl"
    ids = write_object_list(objects_file, fixtures)
    ray_out, local_out = work / "ray-out", work / "local-out"

    # 1. The Ray run, with one worker killed while its task runs the binary.
    held = write_wrapper(work / "hold-then-run", [binary], hold=HOLD_SECONDS)
    killed: dict = {}
    pid_file = ray_out / baxter_grasp_ray.PID_DIR / pid_file_name(KILLED_SHARD, SHARDS, 1)
    killer = threading.Thread(
        target=kill_worker_mid_task, args=(pid_file, held, f"{KILLED_SHARD}/{SHARDS}", killed), daemon=True
    )
    killer.start()
    ray_started = time.monotonic()
    ds = run_batch(held, ray_out, SHARDS, manifest=objects_file, extra_args=EXTRA_ARGS, max_retries=3, record_pids=True)
    ray_seconds = time.monotonic() - ray_started
    killer.join(timeout=5)
    check("error" not in killed and "worker" in killed, f"a worker was killed while its binary ran: {killed}")

    retry_file = ray_out / baxter_grasp_ray.PID_DIR / pid_file_name(KILLED_SHARD, SHARDS, 2)
    check(retry_file.exists(), f"shard {KILLED_SHARD} was retried ({retry_file})")
    check(int(retry_file.read_text()) != killed["worker"], "the retry ran in another worker")
    check(attempts(ray_out).get(2) == [retry_file.name] and 3 not in attempts(ray_out), f"no other retry: {attempts(ray_out)}")
    # The binary's parent-death signal: the killed worker's binary did not live on.
    deadline = time.monotonic() + 5
    while alive(killed["binary"]) and time.monotonic() < deadline:
        time.sleep(0.05)
    check(not alive(killed["binary"]), f"the killed worker's binary (PID {killed['binary']}) died with it")

    # 2. The same shards locally, one plain subprocess each.
    t = time.monotonic()
    for i in range(SHARDS):
        cmd = [binary, "batch", "--manifest", str(objects_file), "--out", str(local_out), "--shard", f"{i}/{SHARDS}", *EXTRA_ARGS]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        check(proc.returncode == 0, f"local shard {i} exited 0: {proc.returncode} {proc.stderr.strip()}")
    local_seconds = time.monotonic() - t

    total_rows = 0
    for i in range(SHARDS):
        stem = shard_stem(i, SHARDS)
        ray_table, local_table = pq.read_table(ray_out / f"{stem}.parquet"), pq.read_table(local_out / f"{stem}.parquet")
        check(ray_table.equals(local_table), f"shard {i}: the Ray run's table equals the local run's, row for row")
        ray_manifest = json.loads((ray_out / f"{stem}.manifest.json").read_text())
        local_manifest = json.loads((local_out / f"{stem}.manifest.json").read_text())
        for key in ("objects", "rows", "config_sha256", "seed", "program"):
            check(ray_manifest[key] == local_manifest[key], f"shard {i}: the manifests agree on {key}")
        check(ray_manifest["rows"] == ray_table.num_rows, f"shard {i}: the manifest counts the table's rows")
        total_rows += ray_table.num_rows

    merged = json.loads((ray_out / baxter_grasp_ray.MANIFEST_NAME).read_text())
    check([o["id"] for o in merged["objects"]] == ids, "the merged manifest lists every object in the object list's order")
    check(merged["rows"] == total_rows and merged["objects_count"] == len(ids), "the merged manifest's totals")
    check(sum(merged["status_counts"].values()) == len(ids), f"the status counts cover every object: {merged['status_counts']}")
    check(merged == merge_manifests(local_out, SHARDS), "the local run's merged manifest is the Ray run's")
    t = time.monotonic()
    count = ds.count()
    count_seconds = time.monotonic() - t
    check(count == total_rows, f"the dataset counts {count} rows, the shards {total_rows}")

    # 3. A re-run after losing one shard's files: the binary skips the finished shards.
    kept = ray_out / f"{shard_stem(0, SHARDS)}.parquet"
    kept_mtime = kept.stat().st_mtime_ns
    lost = shard_stem(SHARDS - 1, SHARDS)
    for suffix in (".parquet", ".manifest.json"):
        (ray_out / f"{lost}{suffix}").unlink()
    t = time.monotonic()
    again = run_batch(binary, ray_out, SHARDS, manifest=objects_file, extra_args=EXTRA_ARGS, quiet=True)
    rerun_seconds = time.monotonic() - t
    check(kept.stat().st_mtime_ns == kept_mtime, "the re-run left a finished shard alone")
    check(pq.read_table(ray_out / f"{lost}.parquet").equals(pq.read_table(local_out / f"{lost}.parquet")), "the re-run redid the lost shard")
    check(again.count() == total_rows, "the re-run's dataset counts every row")

    # 4. Exit 1 (a runtime failure) is retried; exit 2 (bad input) is not.
    t = time.monotonic()
    flaky = write_wrapper(work / "fail-once", [binary], fail_once_dir=work / "failed-once")
    retry_out = work / "retry-out"
    run_batch(flaky, retry_out, SHARDS, manifest=objects_file, extra_args=EXTRA_ARGS, quiet=True, record_pids=True)
    check(len(attempts(retry_out).get(2, [])) == SHARDS, f"every shard that exited 1 was retried: {attempts(retry_out)}")
    check(merge_manifests(retry_out, SHARDS)["rows"] == total_rows, "the retried shards hold every row")
    try:
        run_batch(binary, work / "bad-out", 2, manifest=objects_file, extra_args=["--candidates", "nope"], quiet=True, record_pids=True)
        refused = None
    except BatchError as e:
        refused = e
    check(refused is not None and refused.bad_input and sorted(refused.failures) == [0, 1], f"a bad flag fails every shard as bad input: {refused!r}")
    check(sorted(attempts(work / "bad-out")) == [1], "a bad input is not retried")
    failures_seconds = time.monotonic() - t
    # Disconnect first, so that the workers' last log lines come before the summary.
    ray.shutdown()

    print(
        f"ray batch: {len(ids)} objects in {SHARDS} shards, {total_rows} rows "
        f"({', '.join(f'{k} {v}' for k, v in merged['status_counts'].items())}); "
        f"Ray run {ray_seconds:.1f} s (shard {KILLED_SHARD}'s worker killed {killed['at'] - ray_started:.1f} s in, "
        f"retried; shards held {HOLD_SECONDS:.0f} s), local run {local_seconds:.1f} s, dataset count {count_seconds:.1f} s, "
        f"re-run {rerun_seconds:.1f} s, failure runs {failures_seconds:.1f} s, total {time.monotonic() - started:.1f} s"
    )


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print(f"FAILED: {e}", file=sys.stderr)
        print(f"ray batch: {passed} passed, 1 failed")
        sys.exit(1)
    print(f"ray batch: {passed} passed, 0 failed")
