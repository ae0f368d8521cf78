//! `baxter-grasp pick --backend ros --cube-from-camera` against `baxter-sim-node` over a real
//! ROS master: one image from the left hand camera topic, the camera's pose from FK of the
//! joint states and the hand-camera mount, the cube located in `base`.
//!
//! Runs only when `ROS_MASTER_URI` names a reachable master (`.ci/ros.sh` starts one);
//! otherwise it prints a note and passes, unless `BAXTER_ROS_REQUIRED=1`.

#![allow(non_snake_case)]

use std::f64::consts::{FRAC_PI_2, PI};
use std::process::{Command, Stdio};
use std::time::Instant;

use baxter_driver::{Arm, IkGoal, NEUTRAL, Robot};
use mesh_sampling::shapes;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

mod common;
use common::ros::{BUSY_TIMEOUT_ARGS, Node, busy_options, connect, master, unique};
use common::{BIN, pose_json, s, tmp, write_obj};

const TABLE_Z: f64 = -0.2;

#[test]
fn ros_cube_from_the_hand_camera_topic_is_located_in_base() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let t0 = Instant::now();
    let size = 0.05;
    let obj = write_obj(
        &shapes::cuboid(Vector3::repeat(size)).unwrap(),
        "ros_cube.obj",
    );
    let yaw = 0.3;
    let X_BCube = Isometry3::new(
        Vector3::new(0.62, 0.05, TABLE_Z + size / 2.0),
        Vector3::z() * yaw,
    );
    let pose = tmp("ros_cube_pose.json");
    std::fs::write(&pose, pose_json(&X_BCube)).unwrap();
    let _sim = Node(
        Command::new(env!("CARGO_BIN_EXE_baxter-sim-node"))
            .args([
                "--master-uri",
                &uri,
                "--name",
                &unique("/baxter_sim_camera"),
                "--object-mesh",
                s(&obj),
                "--object-pose",
                s(&pose),
                "--object-box",
                "--camera-rate",
                "2",
            ])
            .stdout(Stdio::null())
            .spawn()
            .expect("baxter-sim-node starts"),
    );

    // Put the left hand camera over the cube, pointing down, then let go of the robot.
    {
        let mut robot = connect(busy_options(&uri, "/baxter_test_camera"));
        robot.enable().unwrap();
        let look = Isometry3::from_parts(
            Translation3::new(0.57, 0.08, TABLE_Z + 0.42),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
        );
        let q = robot
            .model()
            .arm(Arm::Left)
            .ik(&IkGoal::Pose(look), &NEUTRAL, &Default::default())
            .unwrap()
            .q;
        robot
            .move_to_joint_positions(Arm::Left, q.as_slice(), 2e-3, 15.0)
            .unwrap();
    }

    // A place pose out of reach: the pick locates the cube, plans, and moves nothing.
    let far = tmp("ros_cube_far.json");
    std::fs::write(&far, pose_json(&Isometry3::translation(2.0, 0.0, 0.0))).unwrap();
    let out = tmp("ros_cube.json");
    let r = Command::new(BIN)
        .args([
            "pick",
            "--mesh",
            s(&obj),
            "--backend",
            "ros",
            "--master-uri",
            &uri,
            "--cube-from-camera",
            "--cube-size",
            "0.05",
            "--cube-color",
            "red",
            "--table-z",
            "-0.2",
            "--place-pose",
            s(&far),
            // A 5 cm cube: the narrow fingers open to 5.2 cm.
            "--fingers",
            "wide",
        ])
        .args(BUSY_TIMEOUT_ARGS)
        .args(["--quiet", "--json", s(&out)])
        .output()
        .expect("run baxter-grasp");
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("so the arm did not move"), "{stderr}");
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    eprintln!(
        "camera test took {:.1} s; located {}",
        t0.elapsed().as_secs_f64(),
        j["pose_source"]
    );
    assert_eq!(j["backend"], "ros");
    assert_eq!(j["pose_source"]["kind"], "hand_camera");
    assert_eq!(j["pose_source"]["path"], "/cameras/left_hand_camera/image");
    let c = &j["pose_source"]["cube_center"];
    let centre = Vector3::new(
        c[0].as_f64().unwrap(),
        c[1].as_f64().unwrap(),
        c[2].as_f64().unwrap(),
    );
    let err = (centre - X_BCube.translation.vector).norm();
    assert!(
        err < 0.01,
        "cube located {err} m from where it is: {centre}"
    );
    // A cube's yaw is defined up to quarter turns.
    let got = j["pose_source"]["cube_yaw_rad"].as_f64().unwrap();
    let d = (got - yaw).rem_euclid(FRAC_PI_2);
    assert!(d.min(FRAC_PI_2 - d) < 0.05, "yaw {got} rad, expected {yaw}");
    assert!(j["waypoints"].as_array().unwrap().is_empty());
    assert!(j["gripper_events"].as_array().unwrap().is_empty());
}
