//! The ROS backend against the stand-in node (and against rospy) over a real ROS master.
//!
//! Runs only when `ROS_MASTER_URI` names a reachable master (`.ci/ros.sh` starts one);
//! otherwise each test prints a note and passes, unless `BAXTER_ROS_REQUIRED=1`, which
//! makes a missing master (or rospy) a failure.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use baxter_driver::ros::msgs::baxter_core_msgs::JointCommand;
use baxter_driver::ros::{GripperConfig, RosBaxter};
use baxter_driver::trajectory::{JointTrajectory, TimingOptions, time_parametrize};
use baxter_driver::{Arm, NEUTRAL, Robot, RobotError};
use nalgebra::DVector;

mod common;
use common::ros::{
    self, Node, busy_options, listen_to_left_joint_commands, master, required, unique,
};

const HALF_DEGREE: f64 = 0.5 * std::f64::consts::PI / 180.0;

fn spawn_sim(uri: &str, name: &str) -> Node {
    Node(
        Command::new(env!("CARGO_BIN_EXE_baxter-sim-node"))
            .args(["--master-uri", uri, "--name", &unique(name)])
            .stdout(Stdio::null())
            .spawn()
            .expect("baxter-sim-node starts"),
    )
}

fn connect(uri: &str, name: &str) -> RosBaxter {
    ros::connect(busy_options(uri, name))
}

fn trajectory(robot: &mut RosBaxter, to: &[f64], velocity_scale: f64) -> JointTrajectory {
    let q0 = robot.joint_state(Arm::Left).unwrap().positions;
    let left = robot.model().arm(Arm::Left).clone();
    let mid = (&q0 + DVector::from_column_slice(to)) * 0.5 + DVector::from_element(7, 0.05);
    let opts = TimingOptions {
        velocity_scale,
        ..TimingOptions::default()
    };
    time_parametrize(&left, &[q0, mid, DVector::from_column_slice(to)], &opts).unwrap()
}

#[test]
fn ros_enable_move_left_arm_and_gripper_with_acks() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let _sim = spawn_sim(&uri, "/baxter_sim_move");
    let mut robot = connect(&uri, "/baxter_test_move");
    assert!(!robot.is_enabled().unwrap(), "the stand-in starts disabled");
    robot.enable().unwrap();
    assert!(robot.is_enabled().unwrap());
    robot.set_speed_ratio(Arm::Left, 0.8).unwrap();
    assert!(matches!(
        robot.set_speed_ratio(Arm::Left, 1.5),
        Err(RobotError::InvalidCommand(_))
    ));

    let target = [0.3, -0.4, 0.2, 1.0, -0.2, 0.9, 0.4];
    let traj = trajectory(&mut robot, &target, 0.5);
    assert!(traj.points.len() > 50, "a real multi-sample trajectory");
    robot
        .follow_trajectory(Arm::Left, &traj, HALF_DEGREE, 5.0)
        .unwrap();
    let q = robot.joint_state(Arm::Left).unwrap().positions;
    let err = (&q - DVector::from_column_slice(&target)).amax();
    assert!(err < HALF_DEGREE, "left arm {err} rad from the target");
    // The right arm stayed at the neutral pose.
    let qr = robot.joint_state(Arm::Right).unwrap().positions;
    assert!((&qr - DVector::from_column_slice(&NEUTRAL)).amax() < 1e-9);
    // The endpoint state agrees with FK of the joint states.
    let X_BE = robot.endpoint_pose(Arm::Left).unwrap();
    let X_BE_fk = robot.model().arm(Arm::Left).fk(q.as_slice()).unwrap();
    assert!((X_BE.translation.vector - X_BE_fk.translation.vector).norm() < 0.01);

    // Gripper: uncalibrated position commands are refused; then calibrate, configure, close, open.
    assert!(matches!(
        robot.gripper_close(Arm::Left),
        Err(RobotError::GripperNotCalibrated { arm: Arm::Left })
    ));
    robot.gripper_calibrate(Arm::Left).unwrap();
    robot
        .gripper_configure(Arm::Left, &GripperConfig::default())
        .unwrap();
    let acked = robot
        .gripper_command(Arm::Left, "go", r#"{"position": 0}"#)
        .unwrap();
    assert_eq!(acked.command, "go");
    let closed = robot.wait_for_gripper(Arm::Left, 3.0).unwrap();
    assert!(closed.position_percent < 1.0, "{closed:?}");
    assert!(
        closed.missed && !closed.gripping,
        "closing on nothing misses"
    );
    robot.gripper_open(Arm::Left).unwrap();
    let open = robot.wait_for_gripper(Arm::Left, 3.0).unwrap();
    assert!(open.position_percent > 99.0, "{open:?}");
    assert!(matches!(
        robot.gripper_set_position(Arm::Left, 120.0),
        Err(RobotError::InvalidCommand(_))
    ));

    // The hand camera arrives with its intrinsics.
    let img = robot.camera_image(Arm::Left).unwrap();
    assert_eq!((img.width, img.height), (640, 400));
    assert_eq!(img.data.len(), 640 * 400 * 3);
    assert_eq!(img.intrinsics.fx, 405.0);

    // e-stop: streaming stops, commands are refused until a reset and enable.
    robot.command_joint_positions(Arm::Left, &target).unwrap();
    robot.super_stop().unwrap();
    let t0 = Instant::now();
    let r = loop {
        match robot.command_joint_positions(Arm::Left, &target) {
            Ok(()) if t0.elapsed() < Duration::from_secs(2) => robot.wait(0.02).unwrap_or(()),
            other => break other,
        }
    };
    assert_eq!(r, Err(RobotError::EStop));
    robot.reset().unwrap();
    robot.enable().unwrap();
    robot.command_joint_positions(Arm::Left, &target).unwrap();
    robot.stop().unwrap();
    robot.disable().unwrap();
    assert!(!robot.is_enabled().unwrap());
}

#[test]
fn ros_limit_violation_is_refused_and_never_published() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let _sim = spawn_sim(&uri, "/baxter_sim_limits");
    let mut robot = connect(&uri, "/baxter_test_limits");
    robot.enable().unwrap();

    // A listener of our own on the command topic records everything that goes out.
    let seen: Arc<Mutex<Vec<JointCommand>>> = Arc::default();
    let listener = {
        let seen = seen.clone();
        listen_to_left_joint_commands(&uri, "/baxter_test_listener", move |m| {
            seen.lock().unwrap().push(m)
        })
    };
    let ok = [0.1, -0.5, 0.0, 0.8, 0.0, 1.2, 0.0];
    robot.command_joint_positions(Arm::Left, &ok).unwrap();
    // `subscribe` returns once the master knows the listener; the TCP link to our publisher
    // follows the master's publisherUpdate, which the Python master on a busy CI machine has
    // been seen to deliver over a second late (an official CI run saw 36 messages in the 1.5 s
    // window). So the window opens at the first message, not at `subscribe`.
    let t0 = Instant::now();
    while seen.lock().unwrap().is_empty() {
        assert!(
            t0.elapsed() < Duration::from_secs(15),
            "no command reached the listener in 15 s"
        );
        robot.wait(0.02).unwrap();
    }
    let n_open = seen.lock().unwrap().len();
    robot.wait(1.0).unwrap();
    let mut bad = ok;
    bad[1] = 2.0; // s1's upper limit is 1.047 rad
    let r = robot.command_joint_positions(Arm::Left, &bad);
    assert!(
        matches!(&r, Err(RobotError::LimitViolation { joint, .. }) if joint == "left_s1"),
        "{r:?}"
    );
    robot.wait(0.5).unwrap();
    let n_window = seen.lock().unwrap().len() - n_open;
    robot.stop().unwrap();
    listener.stop();
    let seen = seen.lock().unwrap();
    // Streaming at 100 Hz: about 150 messages in 1.5 s, all of them the valid target; the
    // refused command must not have stopped the stream.
    assert!(n_window > 50, "only {n_window} commands seen in 1.5 s");
    for m in seen.iter() {
        assert_eq!(m.mode, JointCommand::POSITION_MODE);
        assert_eq!(
            m.command,
            ok.to_vec(),
            "a command other than the valid one went out"
        );
    }
    let q = robot.joint_state(Arm::Left).unwrap().positions;
    assert!((&q - DVector::from_column_slice(&ok)).amax() < HALF_DEGREE);
}

#[test]
fn ros_killed_stand_in_is_a_typed_error_within_2_s() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let mut sim = spawn_sim(&uri, "/baxter_sim_kill");
    let mut robot = connect(&uri, "/baxter_test_kill");
    robot.enable().unwrap();
    let target = [0.6, -0.2, 0.4, 1.2, 0.3, 0.5, 0.8];
    let traj = trajectory(&mut robot, &target, 0.1);
    assert!(traj.duration_s() > 3.0, "{} s", traj.duration_s());
    let killer = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_secs(1));
        let killed = Instant::now();
        sim.0.kill().unwrap();
        let _ = sim.0.wait();
        killed
    });
    let r = robot.follow_trajectory(Arm::Left, &traj, HALF_DEGREE, 5.0);
    let returned = Instant::now();
    let killed = killer.join().unwrap();
    assert!(
        matches!(r, Err(RobotError::LostConnection { .. })),
        "expected a lost connection, got {r:?}"
    );
    assert!(returned > killed, "the error came before the kill: {r:?}");
    let after = (returned - killed).as_secs_f64();
    assert!(after < 2.0, "error {after} s after the kill");
    // Further commands are refused as well, quickly.
    let t0 = Instant::now();
    assert!(matches!(
        robot.command_joint_positions(Arm::Left, &NEUTRAL),
        Err(RobotError::LostConnection { .. })
    ));
    assert!(t0.elapsed() < Duration::from_secs(2));
}

/// Debian's Python when it can run `imports`; otherwise a note that `test` is skipped (a
/// failure under `BAXTER_ROS_REQUIRED=1`).
fn rospy_or_skip(imports: &str, test: &str) -> Option<&'static str> {
    let python = "/usr/bin/python3";
    let has_rospy = Command::new(python)
        .args(["-c", imports])
        .status()
        .is_ok_and(|s| s.success());
    if !has_rospy {
        assert!(
            !required(),
            "BAXTER_ROS_REQUIRED=1 but {python} cannot import rospy"
        );
        eprintln!("note: skipping {test}: {python} cannot import rospy");
        return None;
    }
    Some(python)
}

#[test]
fn ros_interop_with_rospy() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let Some(python) = rospy_or_skip("import rospy, sensor_msgs.msg", "the rospy test") else {
        return;
    };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../scripts/ros_interop.py");
    let command = [0.11, -0.52, 0.03, 0.84, -0.05, 1.16, 0.07];
    let arg: Vec<String> = command.iter().map(|v| format!("{v:?}")).collect();
    let mut child = Node(
        Command::new(python)
            .args([script, &arg.join(","), "30"])
            .env("ROS_MASTER_URI", &uri)
            .stdout(Stdio::piped())
            .spawn()
            .expect("the rospy script starts"),
    );
    let (line_tx, lines) = std::sync::mpsc::channel::<String>();
    let stdout = child.0.stdout.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(stdout).lines().map_while(Result::ok) {
            if line_tx.send(l).is_err() {
                break;
            }
        }
    });
    let ready = lines.recv_timeout(Duration::from_secs(30));
    assert_eq!(ready.as_deref(), Ok("READY"));
    let mut robot = connect(&uri, "/baxter_test_interop");
    // rospy publishes right arm first, names reversed: read by name.
    let t0 = Instant::now();
    let left = loop {
        let s = robot.joint_state(Arm::Left).unwrap();
        if s.positions[0] != 0.0 || t0.elapsed() > Duration::from_secs(5) {
            break s;
        }
    };
    for k in 0..7 {
        assert!(
            (left.positions[k] - 0.1 * (k + 1) as f64).abs() < 1e-12,
            "{left:?}"
        );
    }
    let right = robot.joint_state(Arm::Right).unwrap();
    for k in 0..7 {
        assert!(
            (right.positions[k] + 0.05 * (k + 1) as f64).abs() < 1e-12,
            "{right:?}"
        );
    }
    assert!(robot.is_enabled().unwrap());
    // ROS1 connects a new subscriber asynchronously: keep the command in force (streamed)
    // until rospy has seen one.
    let t0 = Instant::now();
    let verdict = loop {
        if let Ok(l) = lines.try_recv() {
            break l;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "rospy reported nothing within 20 s"
        );
        robot.command_joint_positions(Arm::Left, &command).unwrap();
        robot.wait(0.05).unwrap();
    };
    robot.stop().unwrap();
    assert!(verdict.starts_with("OK "), "rospy says: {verdict}");
    assert!(verdict.contains("type=baxter_core_msgs/JointCommand"));
    assert!(verdict.contains("md5=19bfec8434dd568ab3c633d187c36f2e"));
    let status = child.0.wait().unwrap();
    assert!(status.success());
}

/// A master of this test's own on `port` (Debian's `rosmaster --core`), up and answering.
fn own_master(port: u16, logs: &std::path::Path) -> Node {
    let node = Node(
        Command::new("rosmaster")
            .args(["--core", "-p", &port.to_string(), "-w", "3"])
            .env("ROS_LOG_DIR", logs)
            .env("ROS_HOME", logs)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("rosmaster starts (Debian's python3-rosmaster)"),
    );
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    let t0 = Instant::now();
    while std::net::TcpStream::connect_timeout(&addr, Duration::from_millis(200)).is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "rosmaster on {port} did not come up"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    node
}

#[test]
fn ros_lost_master_is_reported_and_the_link_returns_with_it() {
    // Runs where the other scenarios run (a master and Debian's ROS packages are there), but
    // on a master of its own, which it kills and restarts.
    let Some((_uri, _serial)) = master() else {
        return;
    };
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port");
    let uri = format!("http://127.0.0.1:{port}");
    let logs = std::env::temp_dir().join(format!("baxter_ros_restart_{}", std::process::id()));
    std::fs::create_dir_all(&logs).unwrap();
    let first = own_master(port, &logs);
    let _sim = spawn_sim(&uri, "/baxter_sim_restart");
    let mut robot = connect(&uri, "/baxter_test_restart");
    robot.enable().unwrap();
    assert!(robot.joint_state(Arm::Left).is_ok());

    // The master dies: calls fail with a typed error within the 2 s connection timeout (plus
    // the supervisor's 0.25 s period), never hang.
    drop(first);
    let gone = Instant::now();
    loop {
        match robot.joint_state(Arm::Left) {
            Err(RobotError::LostConnection { .. }) => break,
            r => {
                assert!(
                    gone.elapsed() < Duration::from_secs(4),
                    "master gone {:.1} s, still {r:?}",
                    gone.elapsed().as_secs_f64()
                );
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    }
    assert!(
        gone.elapsed() >= Duration::from_secs(1),
        "reported before the timeout"
    );
    assert!(matches!(
        robot.command_joint_positions(Arm::Left, &NEUTRAL),
        Err(RobotError::LostConnection { .. })
    ));

    // It returns on the same port knowing nothing: the backend and the stand-in register
    // again, fresh joint states flow, and the robot can be enabled and commanded.
    let _second = own_master(port, &logs);
    let back = Instant::now();
    while robot.joint_state(Arm::Left).is_err() {
        assert!(
            back.elapsed() < Duration::from_secs(30),
            "the link did not come back with the master"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    robot.enable().unwrap();
    let q = robot.joint_state(Arm::Left).unwrap().positions;
    assert_eq!(q.len(), 7);
    let _ = std::fs::remove_dir_all(&logs);
}

/// A rospy listener on the left arm's `joint_command`: one line `t mode q0,...,q6` per
/// message (`t` from Python's monotonic clock, `q` in `repr`, so exact), after `READY`, until
/// its stdin closes; then it unregisters (a killed node stays registered, and the master keeps
/// calling it).
const RATE_LISTENER: &str = r#"
import struct, sys, time
import rospy
from rospy.msg import AnyMsg

def on(msg):
    buf = msg._buff
    (mode,) = struct.unpack_from("<i", buf, 0)
    (n,) = struct.unpack_from("<I", buf, 4)
    q = struct.unpack_from("<%dd" % n, buf, 8)
    sys.stdout.write("%.6f %d %s\n" % (time.monotonic(), mode, ",".join(repr(v) for v in q)))
    sys.stdout.flush()

rospy.init_node("baxter_rate_listener", anonymous=True, disable_signals=True)
rospy.Subscriber("/robot/limb/left/joint_command", AnyMsg, on, queue_size=1000)
print("READY", flush=True)
sys.stdin.read()
rospy.signal_shutdown("stdin closed")
"#;

/// One joint command as the rospy listener saw it: receive time (s), mode and target.
#[derive(Debug, Clone, PartialEq)]
struct Seen {
    t: f64,
    mode: i32,
    q: Vec<f64>,
}

/// Commands per second over `seen` (first to last receive time).
fn rate(seen: &[Seen]) -> f64 {
    let span = seen[seen.len() - 1].t - seen[0].t;
    (seen.len() - 1) as f64 / span
}

#[test]
fn ros_trajectory_samples_go_out_once_and_the_hold_streams_after() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let Some(python) = rospy_or_skip("import rospy", "the command-rate test") else {
        return;
    };
    // rospy first: its start-up takes the CPU for a while, which would age the stand-in's
    // joint states past the backend's limit on a busy machine.
    let mut listener = Node(
        Command::new(python)
            .args(["-c", RATE_LISTENER])
            .env("ROS_MASTER_URI", &uri)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("the rospy listener starts"),
    );
    let seen: Arc<Mutex<Vec<Seen>>> = Arc::default();
    let (ready_tx, ready) = std::sync::mpsc::channel::<()>();
    {
        let stdout = listener.0.stdout.take().unwrap();
        let seen = seen.clone();
        std::thread::spawn(move || {
            for l in BufReader::new(stdout).lines().map_while(Result::ok) {
                let mut parts = l.split(' ');
                let (Some(t), Some(mode), Some(q)) = (parts.next(), parts.next(), parts.next())
                else {
                    let _ = ready_tx.send(());
                    continue;
                };
                seen.lock().unwrap().push(Seen {
                    t: t.parse().unwrap(),
                    mode: mode.parse().unwrap(),
                    q: q.split(',').map(|v| v.parse().unwrap()).collect(),
                });
            }
        });
    }
    ready
        .recv_timeout(Duration::from_secs(30))
        .expect("the rospy listener is up");
    let _sim = spawn_sim(&uri, "/baxter_sim_rate");
    let mut robot = connect(&uri, "/baxter_test_rate");
    robot.enable().unwrap();

    // Hold the arm where it is until rospy has connected and sees the hold stream.
    let q0 = robot.joint_state(Arm::Left).unwrap().positions;
    robot
        .command_joint_positions(Arm::Left, q0.as_slice())
        .unwrap();
    let t0 = Instant::now();
    while seen.lock().unwrap().len() < 20 {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "rospy saw no held command within 20 s"
        );
        robot.wait(0.05).unwrap();
    }

    let target = [0.2, -0.3, 0.1, 0.9, -0.1, 1.0, 0.3];
    let traj = trajectory(&mut robot, &target, 0.5);
    assert!(traj.duration_s() > 1.0, "{} s", traj.duration_s());
    assert!(
        traj.points
            .windows(2)
            .all(|w| w[0].positions != w[1].positions),
        "every sample differs from the one before, so a repeat is a republished sample"
    );
    let before = seen.lock().unwrap().len();
    robot
        .follow_trajectory(Arm::Left, &traj, HALF_DEGREE, 5.0)
        .unwrap();
    // The trajectory's last sample stays in force: the hold stream keeps publishing it (for
    // 2 s, so that a scheduling pause of a busy machine does not decide the measured rate).
    robot.wait(2.0).unwrap();
    robot.stop().unwrap();
    // Nothing is published after the stop: let rospy drain what it has received.
    std::thread::sleep(Duration::from_millis(500));
    drop(listener.0.stdin.take());
    let t0 = Instant::now();
    while listener.0.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(50));
    }
    drop(listener);
    let seen = seen.lock().unwrap()[before..].to_vec();
    assert!(seen.iter().all(|m| m.mode == JointCommand::POSITION_MODE));

    // The trajectory: from the first command that is not the held start to the first that is
    // the final target.
    let held = q0.as_slice();
    let start = seen
        .iter()
        .position(|m| m.q != held)
        .expect("the trajectory went out");
    let last = traj.points[traj.points.len() - 1].positions.as_slice();
    let end = start
        + seen[start..]
            .iter()
            .position(|m| m.q == last)
            .expect("the final target went out");
    let moving = &seen[start..end];
    let hold = &seen[end..];
    let repeats: Vec<f64> = moving
        .windows(2)
        .filter(|w| w[0].q == w[1].q)
        .map(|w| 1e3 * (w[1].t - w[0].t))
        .collect();
    let (moving_rate, hold_rate) = (rate(moving), rate(hold));
    let mut hold_gaps: Vec<f64> = hold.windows(2).map(|w| 1e3 * (w[1].t - w[0].t)).collect();
    hold_gaps.sort_by(f64::total_cmp);
    let (median_hold_gap, longest_hold_gap) = (
        hold_gaps[hold_gaps.len() / 2],
        hold_gaps[hold_gaps.len() - 1],
    );
    eprintln!(
        "{} samples; rospy saw {} commands during the trajectory ({moving_rate:.1}/s, {} \
         repeats, gaps {repeats:.1?} ms), then {} holds ({hold_rate:.1}/s, gaps: median \
         {median_hold_gap:.1} ms, longest {longest_hold_gap:.1} ms) over {:.2} s",
        traj.points.len(),
        moving.len(),
        repeats.len(),
        hold.len(),
        hold[hold.len() - 1].t - hold[0].t
    );
    // Each sample once (the first is the held start, the last the final target); roslibrust
    // drops the oldest queued messages of a publisher whose writer falls 10 behind, which a
    // paused process can cause.
    assert!(
        moving.len() * 10 >= traj.points.len() * 9 && moving.len() < traj.points.len() * 21 / 20,
        "{} commands for {} samples",
        moving.len(),
        traj.points.len()
    );
    assert!(
        (80.0..=130.0).contains(&moving_rate),
        "{moving_rate:.1} commands/s during the trajectory; expected ~100 (one per sample)"
    );
    // A streamer that republishes the target on every tick repeats nearly every sample, 0-10
    // ms after it. A hold is due only once a sample is over 15 ms late, which a paused test
    // process on a busy machine can cause (and a delayed tick can then put two holds back to
    // back): a few repeats are tolerated.
    let close = repeats.iter().filter(|&&gap_ms| gap_ms < 5.0).count();
    assert!(
        repeats.len() * 20 <= traj.points.len() && close * 50 <= traj.points.len(),
        "{} of {} samples went out twice, {close} within 5 ms (gaps {repeats:.1?} ms)",
        repeats.len(),
        traj.points.len()
    );
    assert!(
        hold.iter().all(|m| m.q == last),
        "only the final target is held"
    );
    assert!(
        hold[hold.len() - 1].t - hold[0].t > 1.5,
        "the hold stream stopped early"
    );
    // The stream's period, from the typical gap: a busy 2-core machine pauses the process
    // for 100-250 ms at times, which lowers the mean rate (to 60-80/s in such runs) but not
    // the period the holds keep between pauses.
    assert!(
        (8.0..=12.0).contains(&median_hold_gap) && hold_rate > 50.0,
        "holds after the trajectory at {hold_rate:.1}/s, median gap {median_hold_gap:.1} ms; \
         expected the 100 Hz stream"
    );
}
