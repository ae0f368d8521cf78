#!/usr/bin/env bash
# `pick` over ROS1 end to end on one machine: a ROS master on 127.0.0.1, the baxter-sim-node
# stand-in serving a 3 cm cube on the table and publishing it on /tf, and
# `baxter-grasp pick --backend ros` reading the cube's pose from /tf and picking it.
# On the real robot, skip the master and the stand-in and point --master-uri at Baxter.
#
# Needs Debian's rosmaster (installed with apt when missing, as .ci/ros.sh does). The pick's
# JSON report goes to ros-pick-example.json (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."

OUT="${1:-ros-pick-example.json}"
# CI sets `ci` to reuse the build of the ROS tests (the release profile with CI's features).
PROFILE="${BAXTER_PROFILE:-release}"
TARGET="${CARGO_TARGET_DIR:-target}"
case "$PROFILE" in release | ci) BIN="$TARGET/release" ;; *) BIN="$TARGET/debug" ;; esac
PORT="${BAXTER_ROS_PORT:-11511}"
WORK="$(mktemp -d)"
PIDS=()
cleanup() {
    for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
    rm -rf "$WORK"
}
trap cleanup EXIT

.ci/ros.sh --install-only >/dev/null
# With the tests' profile, build what CI's `cargo test` built (same packages and features, see
# .ci/features), so nothing recompiles.
case "$PROFILE" in
    ci) source .ci/features; cargo build --release --locked --workspace --features "$CI_FEATURES" --bins --tests ;;
    *) cargo build --profile "$PROFILE" --locked -p baxter-grasp --features ros --bins ;;
esac

# A master of our own (port $PORT, not the default 11311, so a running roscore is left alone).
export ROS_MASTER_URI="http://127.0.0.1:$PORT" ROS_IP=127.0.0.1 ROS_HOME="$WORK"
ROS_LOG_DIR="$WORK" rosmaster --core -p "$PORT" -w 3 >"$WORK/master.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 1 100); do (exec 3<>"/dev/tcp/127.0.0.1/$PORT") 2>/dev/null && break; sleep 0.1; done

# The object: a 3 cm cube (OBJ, metres, frame O at its centre) standing on the table at
# z = -0.2 m in base, in front of the left arm.
cat >"$WORK/cube.obj" <<'OBJ'
v -0.015 -0.015 -0.015
v 0.015 -0.015 -0.015
v 0.015 0.015 -0.015
v -0.015 0.015 -0.015
v -0.015 -0.015 0.015
v 0.015 -0.015 0.015
v 0.015 0.015 0.015
v -0.015 0.015 0.015
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
OBJ
echo '{"position": [0.70, 0.30, -0.185], "quaternion_xyzw": [0, 0, 0, 1]}' >"$WORK/cube_pose.json"

"$BIN/baxter-sim-node" --object-mesh "$WORK/cube.obj" --object-pose "$WORK/cube_pose.json" &
PIDS+=($!)

# The pose comes from /tf (frame `cube`, the mesh's file stem); the timeouts suit a busy machine.
"$BIN/baxter-grasp" pick --backend ros --mesh "$WORK/cube.obj" --tf-frame cube \
    --ros-startup-timeout 30 --ros-max-state-age 1 --ros-connection-timeout 2 --json "$OUT"
