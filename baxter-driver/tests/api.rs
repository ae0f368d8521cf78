//! Smaller public helpers: arms, frames, URDF origins, sampling, stop, camera-frame IK.

#![allow(non_snake_case)]

use std::f64::consts::FRAC_PI_2;

use baxter_driver::ik::{IkGoal, IkOptions, IkSolver};
use baxter_driver::protocol::sample_configurations;
use baxter_driver::robot::ImageEncoding;
use baxter_driver::urdf_model::pose_from_xyz_rpy;
use baxter_driver::{Arm, BaxterModel, NEUTRAL, Robot, SimBaxter, SimConfig};
use nalgebra::{UnitQuaternion, Vector3};

#[test]
fn arm_names() {
    assert_eq!(Arm::Left.other(), Arm::Right);
    assert_eq!(Arm::Right.name(), "right");
    assert_eq!(Arm::Right.joint_names()[6], "right_w2");
    assert_eq!(Arm::Left.camera_link(), "left_hand_camera");
    assert_eq!(Arm::Right.gripper_link(), "right_gripper");
    assert_eq!(ImageEncoding::Bgra8.bytes_per_pixel(), 4);
    assert_eq!(ImageEncoding::Rgb8.bytes_per_pixel(), 3);
    assert_eq!(ImageEncoding::Mono8.bytes_per_pixel(), 1);
}

#[test]
fn urdf_rpy_is_fixed_axis_xyz() {
    let (r, p, y) = (0.3, -0.2, 1.1);
    let X = pose_from_xyz_rpy([1.0, 2.0, 3.0], [r, p, y]);
    let want = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
    assert!(X.rotation.angle_to(&want) < 1e-12);
    assert_eq!(X.translation.vector, Vector3::new(1.0, 2.0, 3.0));
    let yaw = pose_from_xyz_rpy([0.0; 3], [0.0, 0.0, FRAC_PI_2]);
    assert!((yaw.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
}

#[test]
fn sampled_configurations_are_seeded_and_within_limits() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let a = sample_configurations(c, 50, 9);
    assert_eq!(a, sample_configurations(c, 50, 9));
    assert_ne!(a, sample_configurations(c, 50, 10));
    for q in &a {
        c.check_limits(q.as_slice()).unwrap();
    }
    // Uniform: the mean of e1 over many samples is near its mid-range 1.284 rad.
    let mean = sample_configurations(c, 4000, 1)
        .iter()
        .map(|q| q[3])
        .sum::<f64>()
        / 4000.0;
    assert!((mean - 1.284).abs() < 0.05, "{mean}");
}

#[test]
fn ik_for_the_hand_camera_frame() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Right);
    let cam = c.frame_id("right_hand_camera").unwrap();
    let q = [0.2, -0.3, 0.1, 1.2, -0.2, 0.9, 0.4];
    let X_BC = c.frame_pose(&q, cam).unwrap();
    let mut solver = IkSolver::for_frame(c, cam);
    assert_eq!(solver.chain().tip(), "right_gripper");
    let s = solver
        .solve(&IkGoal::Pose(X_BC), &NEUTRAL, &IkOptions::default())
        .unwrap();
    let got = c.frame_pose(s.q.as_slice(), cam).unwrap();
    assert!((got.translation.vector - X_BC.translation.vector).norm() < 1e-5);
    assert!(got.rotation.angle_to(&X_BC.rotation) < 1e-5);
}

#[test]
fn stop_freezes_arms_and_grippers() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    assert_eq!(sim.config().time_step_s, 0.001);
    let mut q = NEUTRAL;
    q[0] = 0.5;
    sim.set_joint_positions(Arm::Right, &q).unwrap();
    assert_eq!(sim.joint_state(Arm::Right).unwrap().positions[0], 0.5);
    sim.enable().unwrap();
    sim.gripper_calibrate(Arm::Right).unwrap();
    sim.gripper_close(Arm::Right).unwrap();
    sim.command_joint_positions(Arm::Right, &NEUTRAL).unwrap();
    sim.wait(0.1).unwrap();
    sim.stop().unwrap();
    let q_stop = sim.joint_state(Arm::Right).unwrap().positions;
    let g_stop = sim.gripper_state(Arm::Right).unwrap();
    assert!(
        q_stop[0] > 0.0 && q_stop[0] < 0.5,
        "moving when stopped: {}",
        q_stop[0]
    );
    assert!(g_stop.position_percent < 100.0 && g_stop.position_percent > 80.0);
    sim.wait(0.5).unwrap();
    assert_eq!(sim.joint_state(Arm::Right).unwrap().positions, q_stop);
    let g = sim.gripper_state(Arm::Right).unwrap();
    assert_eq!(g.position_percent, g_stop.position_percent);
    assert!(!g.moving && !g.missed && g.calibrated);
}
