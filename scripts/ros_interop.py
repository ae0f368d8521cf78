#!/usr/bin/python3
"""Interoperability check of baxter-driver's ROS backend against rospy (a client we did not write).

Run with Debian's /usr/bin/python3 (python3-rospy). Publishes /robot/joint_states (shuffled
names, both arms and the head) and an enabled /robot/state, then subscribes to
/robot/limb/left/joint_command as rospy.AnyMsg and checks the connection header's type and
md5 and the decoded payload against the expected command given on the command line.

Prints "READY" once publishing, then one line "OK ..." or "FAIL ..." and exits 0 / 1.
Usage: ros_interop.py EXPECTED_Q0,...,EXPECTED_Q6 [timeout_s]
"""
import struct
import sys

import genpy
import rospy
from rospy.msg import AnyMsg
from sensor_msgs.msg import JointState

JOINT_COMMAND_MD5 = "19bfec8434dd568ab3c633d187c36f2e"
SUFFIXES = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]


class AssemblyState(genpy.Message):
    """baxter_core_msgs/AssemblyState (no Python package for it on Debian)."""

    _md5sum = "356d9dd237ce73b2667da9235f541933"
    _type = "baxter_core_msgs/AssemblyState"
    _has_header = False
    _full_text = ("bool ready\nbool enabled\nbool stopped\nbool error\nuint8 estop_button\n"
                  "uint8 estop_source\n")
    __slots__ = ["ready", "enabled", "stopped", "error", "estop_button", "estop_source"]
    _slot_types = ["bool", "bool", "bool", "bool", "uint8", "uint8"]

    def __init__(self, *args, **kwds):
        super().__init__(*args, **kwds)
        for s in self.__slots__:
            if getattr(self, s, None) is None:
                setattr(self, s, 0)

    def serialize(self, buff):
        buff.write(struct.pack("<6B", int(self.ready), int(self.enabled), int(self.stopped),
                               int(self.error), self.estop_button, self.estop_source))

    def deserialize(self, data):
        (self.ready, self.enabled, self.stopped, self.error, self.estop_button,
         self.estop_source) = struct.unpack("<6B", data[:6])
        return self


def arm_positions(arm):
    # Distinct, recognisable values within Baxter's limits: left 0.1*(k+1), right -0.05*(k+1).
    return [(0.1 if arm == "left" else -0.05) * (k + 1) for k in range(7)]


def decode_joint_command(buf):
    off = 0
    (mode,) = struct.unpack_from("<i", buf, off)
    off += 4
    (n,) = struct.unpack_from("<I", buf, off)
    off += 4
    command = list(struct.unpack_from("<%dd" % n, buf, off))
    off += 8 * n
    (m,) = struct.unpack_from("<I", buf, off)
    off += 4
    names = []
    for _ in range(m):
        (k,) = struct.unpack_from("<I", buf, off)
        off += 4
        names.append(buf[off:off + k].decode())
        off += k
    if off != len(buf):
        raise ValueError("%d trailing bytes" % (len(buf) - off))
    return mode, command, names


def main():
    expected = [float(v) for v in sys.argv[1].split(",")]
    timeout = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
    rospy.init_node("baxter_interop", anonymous=True, disable_signals=True)
    result = {}

    def on_command(msg):
        if "line" in result:
            return
        header = msg._connection_header
        try:
            mode, command, names = decode_joint_command(msg._buff)
        except Exception as e:  # noqa: BLE001 - report any decoding failure
            result["line"] = "FAIL undecodable payload: %s" % e
            return
        problems = []
        if header.get("type") != "baxter_core_msgs/JointCommand":
            problems.append("type %r" % header.get("type"))
        if header.get("md5sum") != JOINT_COMMAND_MD5:
            problems.append("md5 %r" % header.get("md5sum"))
        if mode != 1:
            problems.append("mode %d, expected POSITION_MODE=1" % mode)
        if names != ["left_" + s for s in SUFFIXES]:
            problems.append("names %r" % names)
        if len(command) != 7 or any(abs(a - b) > 1e-12 for a, b in zip(command, expected)):
            problems.append("command %r, expected %r" % (command, expected))
        result["line"] = ("FAIL " + "; ".join(problems)) if problems else (
            "OK type=%s md5=%s mode=%d command=%s" % (header["type"], header["md5sum"], mode,
                                                      ",".join(repr(c) for c in command)))

    rospy.Subscriber("/robot/limb/left/joint_command", AnyMsg, on_command)
    js_pub = rospy.Publisher("/robot/joint_states", JointState, queue_size=10)
    st_pub = rospy.Publisher("/robot/state", AssemblyState, queue_size=10, latch=True)
    state = AssemblyState(ready=True, enabled=True, stopped=False, error=False, estop_button=0,
                          estop_source=0)
    names, positions = ["head_pan"], [0.25]
    for arm in ("right", "left"):  # right first: the reader must map by name, not index
        names += [arm + "_" + s for s in SUFFIXES]
        positions += arm_positions(arm)
    order = list(reversed(range(len(names))))
    rate = rospy.Rate(100)
    start = rospy.get_time()
    print("READY", flush=True)
    while "line" not in result and rospy.get_time() - start < timeout:
        js = JointState()
        js.header.stamp = rospy.Time.now()
        js.name = [names[i] for i in order]
        js.position = [positions[i] for i in order]
        js.velocity = [0.0] * len(names)
        js.effort = [0.0] * len(names)
        js_pub.publish(js)
        st_pub.publish(state)  # Baxter publishes its state continuously, not only on change
        rate.sleep()
    line = result.get("line", "FAIL no joint_command within %.1f s" % timeout)
    print(line, flush=True)
    rospy.signal_shutdown("done")
    sys.exit(0 if line.startswith("OK") else 1)


if __name__ == "__main__":
    main()
