#!/usr/bin/env bash
# ROS1 integration tests: Debian's rosmaster and rospy, a master of our own on 127.0.0.1,
# the ROS backend against the stand-in node and against rospy. Called from .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."

PORT="${BAXTER_ROS_PORT:-11411}"
LOG_DIR="$(mktemp -d)"
MASTER_PID=""

stop_master() {
    if [ -n "$MASTER_PID" ] && kill -0 "$MASTER_PID" 2>/dev/null; then
        kill "$MASTER_PID" 2>/dev/null || true
        wait "$MASTER_PID" 2>/dev/null || true
    fi
    MASTER_PID=""
}
cleanup() {
    stop_master
    rm -rf "$LOG_DIR"
}
trap cleanup EXIT

echo "--- ROS1 packages (Debian)"
if ! command -v rosmaster >/dev/null 2>&1 || ! /usr/bin/python3 -c 'import rospy, std_msgs.msg, sensor_msgs.msg, geometry_msgs.msg' 2>/dev/null \
    || ! dpkg -s libssl-dev pkg-config >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        python3-rosmaster python3-rospy python3-std-msgs python3-sensor-msgs \
        python3-geometry-msgs python3-genpy ros-std-msgs libssl-dev pkg-config >/dev/null
fi
command -v rosmaster
/usr/bin/python3 -c 'import rospy, genpy, sensor_msgs.msg; print("rospy", rospy.__file__)'
if [ "${1:-}" = "--install-only" ]; then
    exit 0
fi

echo "--- rosmaster --core on 127.0.0.1:$PORT, a fresh one per test binary"
if (exec 3<>"/dev/tcp/127.0.0.1/$PORT") 2>/dev/null; then
    echo "port $PORT is already taken; set BAXTER_ROS_PORT" >&2
    exit 1
fi
export ROS_MASTER_URI="http://127.0.0.1:$PORT"
export ROS_IP=127.0.0.1
export ROS_HOME="$LOG_DIR"
# A fresh master for each test binary: a master keeps every node that earlier scenarios started
# and killed on its books and calls their dead URIs on each registration (3 worker threads);
# in stop 25's runs a late binary once found it not answering for 30 s.
start_master() {
    stop_master
    ROS_LOG_DIR="$LOG_DIR" rosmaster --core -p "$PORT" -w 3 >"$LOG_DIR/master.log" 2>&1 &
    MASTER_PID=$!
    for _ in $(seq 1 100); do
        if (exec 3<>"/dev/tcp/127.0.0.1/$PORT") 2>/dev/null; then return 0; fi
        if ! kill -0 "$MASTER_PID" 2>/dev/null; then cat "$LOG_DIR/master.log" >&2; exit 1; fi
        sleep 0.1
    done
    echo "rosmaster did not come up" >&2
    cat "$LOG_DIR/master.log" >&2
    exit 1
}

echo "--- ROS tests (a missing master or rospy fails them)"
export BAXTER_ROS_REQUIRED=1
run() {
    local out="$LOG_DIR/test.log" status=0 ran
    start_master
    "$@" 2>&1 | tee "$out" || status=$?
    if [ "$status" -ne 0 ]; then
        echo "--- failed ($status); the master's log:" >&2
        tail -n 50 "$LOG_DIR/master.log" >&2 || true
        exit 1
    fi
    ran=$(grep -Eo '^test result: ok\. [0-9]+ passed' "$out" | awk '{s += $4} END {print s + 0}')
    if [ "$ran" -lt "$EXPECTED" ]; then
        echo "expected at least $EXPECTED ROS tests to run, $ran did" >&2
        exit 1
    fi
}
START=$(date +%s)
# The build of .ci/test's workspace run (same profile, packages and features), so nothing
# recompiles.
source .ci/features
ROS_CARGO=("${CI_CARGO_TEST[@]}")
EXPECTED=5 run "${ROS_CARGO[@]}" --test ros_messages
EXPECTED=12 run "${ROS_CARGO[@]}" --lib ros::
# One scenario at a time: Baxter's topic names are global on the master.
EXPECTED=6 run "${ROS_CARGO[@]}" --test ros_baxter -- --test-threads=1
# `baxter-grasp pick --backend ros --tf-frame` against the stand-in with an object in its scene.
EXPECTED=2 run "${ROS_CARGO[@]}" --test ros_pick -- --test-threads=1
EXPECTED=1 run "${ROS_CARGO[@]}" --test ros_camera
# The README's ROS block, as written: master, stand-in and pick from /tf, by the script.
BAXTER_PROFILE=ci BAXTER_ROS_PORT=$((PORT + 100)) scripts/ros-pick-example.sh "$LOG_DIR/ros-pick-example.json"
grep -q '"success": true' "$LOG_DIR/ros-pick-example.json" || { echo "the README's ROS example did not place the cube" >&2; exit 1; }
echo "--- ROS tests passed ($(( $(date +%s) - START )) s including the build)"
