#!/usr/bin/env bash
# CI step for the Ray driver (ray/): installs it in a venv, starts a one-node Ray cluster on
# 127.0.0.1, and runs ray/tests/test_ray_batch.py against the release binary, which an earlier
# step built (this script builds no Rust): BAXTER_GRASP_BIN, default target/release/baxter-grasp.
# The fixtures come from FIXTURES, default ../shared/fixtures beside the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

export BAXTER_GRASP_BIN="${BAXTER_GRASP_BIN:-$ROOT/target/release/baxter-grasp}"
# `fake` (the test's stand-in for the binary) is no path.
if [ "$BAXTER_GRASP_BIN" != fake ]; then
    BAXTER_GRASP_BIN=$(realpath "$BAXTER_GRASP_BIN")
    if [ ! -x "$BAXTER_GRASP_BIN" ]; then
        echo "error: $BAXTER_GRASP_BIN is not an executable; build it first (cargo build --release)" >&2
        exit 1
    fi
fi

# Debian's python3 comes without venv and pip, which are packages of their own.
if ! command -v python3 >/dev/null || ! python3 -c 'import ensurepip, venv' 2>/dev/null; then
    SUDO=
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq python3 python3-venv python3-pip >/dev/null
fi

# One venv, kept between runs on the same machine (target/ is not committed).
VENV=$ROOT/target/ray-venv
if ! "$VENV/bin/python" -c '' 2>/dev/null; then
    rm -rf "$VENV"
    python3 -m venv "$VENV"
fi
start=$SECONDS
# The package leaves Ray and pyarrow unpinned for its users; CI pins the versions it was
# tested with (ray/tests/constraints.txt), so that a new Ray release cannot turn CI red.
"$VENV/bin/pip" install --disable-pip-version-check --progress-bar off -q -c ray/tests/constraints.txt ./ray
# pip builds ./ray in place; what it leaves is ignored by ray/.gitignore.
echo "pip install ./ray: $((SECONDS - start)) s ($("$VENV/bin/python" -c 'import ray, pyarrow; print("ray", ray.__version__, "pyarrow", pyarrow.__version__)'))"

# Ray's settings for a throwaway one-node cluster on loopback:
# - every address 127.0.0.1: Ray otherwise swaps a loopback --node-ip-address for the
#   machine's own interface address (this setting keeps it on Linux as on macOS/Windows);
# - no token authentication (Ray >= 2.6x wants a token for `ray start` by default): nothing
#   but this machine can reach the cluster;
# - no 30 s drain when the head gets SIGTERM, and no usage statistics.
export RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 RAY_AUTH_MODE=disabled
export RAY_GRACEFUL_SHUTDOWN_DRAIN_TIMEOUT_S=0 RAY_USAGE_STATS_ENABLED=0
PORT=$("$VENV/bin/python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export RAY_ADDRESS=127.0.0.1:$PORT
HEAD_LOG=$ROOT/target/ray-head.log
# The cluster's own temporary folder (sessions, logs, sockets; a short path, for the sockets),
# rather than /tmp/ray: there Ray would leave this cluster's address as the machine's "current
# cluster", which a later ray.init() without an address tries to join, dead as it is.
RAY_TMP=$(mktemp -d /tmp/ray-ci.XXXXXX)

# `ray start --block` keeps the head's processes as its children: stopping that one process
# (by its PID) stops the cluster, and no other Ray on the machine is touched (`ray stop` would).
"$VENV/bin/ray" start --head --node-ip-address 127.0.0.1 --port "$PORT" --num-cpus 2 --temp-dir "$RAY_TMP" \
    --disable-usage-stats --include-dashboard=false --block >"$HEAD_LOG" 2>&1 </dev/null &
RAY_PID=$!
stop_ray() {
    if kill -TERM "$RAY_PID" 2>/dev/null; then
        for _ in $(seq 100); do
            kill -0 "$RAY_PID" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL "$RAY_PID" 2>/dev/null || true
        wait "$RAY_PID" 2>/dev/null || true
    fi
    rm -rf "$RAY_TMP"
}
trap stop_ray EXIT

start=$SECONDS
until grep -q 'Ray runtime started' "$HEAD_LOG"; do
    if ! kill -0 "$RAY_PID" 2>/dev/null || [ $((SECONDS - start)) -gt 90 ]; then
        echo "error: the Ray head did not start; its log ($HEAD_LOG):" >&2
        cat "$HEAD_LOG" >&2
        exit 1
    fi
    sleep 0.2
done
echo "ray head on $RAY_ADDRESS: $((SECONDS - start)) s"

"$VENV/bin/python" ray/tests/test_ray_batch.py
