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
    let X_BG = robot.model().arm(Arm::Left).fk(q.as_slice()).unwrap();
    assert!((X_BE.translation.vector - X_BG.translation.vector).norm() < 0.01);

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
    robot.wait(1.0).unwrap();
    let mut bad = ok;
    bad[1] = 2.0; // s1's upper limit is 1.047 rad
    let r = robot.command_joint_positions(Arm::Left, &bad);
    assert!(
        matches!(&r, Err(RobotError::LimitViolation { joint, .. }) if joint == "left_s1"),
        "{r:?}"
    );
    robot.wait(0.5).unwrap();
    let n_before = seen.lock().unwrap().len();
    robot.stop().unwrap();
    listener.stop();
    let seen = seen.lock().unwrap();
    // Streaming at 100 Hz: about 150 messages in 1.5 s, all of them the valid target.
    assert!(n_before > 50, "only {n_before} commands seen in 1.5 s");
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

#[test]
fn ros_interop_with_rospy() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let python = "/usr/bin/python3";
    let has_rospy = Command::new(python)
        .args(["-c", "import rospy, sensor_msgs.msg"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_rospy {
        assert!(
            !required(),
            "BAXTER_ROS_REQUIRED=1 but {python} cannot import rospy"
        );
        eprintln!("note: skipping the rospy test: {python} cannot import rospy");
        return;
    }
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
