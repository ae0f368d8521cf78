//! SimBaxter behaviour: scripted grasps, misses, refusals, limits, determinism.

#![allow(non_snake_case, clippy::needless_range_loop)]

use std::f64::consts::PI;

use baxter_driver::cartesian::{CartesianOptions, compute_cartesian_path};
use baxter_driver::description::{Arm, NEUTRAL};
use baxter_driver::ik::{IkGoal, IkOptions};
use baxter_driver::robot::{Robot, RobotError};
use baxter_driver::sim::{GripperModel, ObjectShape, SimBaxter, SimConfig, SimObject};
use baxter_driver::trajectory::{TimingOptions, time_parametrize};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

const TABLE_Z: f64 = -0.2;

fn down_at(p: Point3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(p.coords),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

fn sim_with_box() -> (SimBaxter, usize) {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    let X_BO = Isometry3::translation(0.65, 0.35, TABLE_Z + 0.025);
    let i = sim
        .add_object(SimObject::cuboid(
            "box",
            Vector3::new(0.05, 0.05, 0.05),
            X_BO,
        ))
        .unwrap();
    sim.enable().unwrap();
    sim.gripper_calibrate(Arm::Left).unwrap();
    (sim, i)
}

/// Moves the left gripper in a straight line to `X_BE`, timed at 100 Hz.
fn line_to(sim: &mut SimBaxter, X_BE: Isometry3<f64>) {
    let chain = sim.model().arm(Arm::Left).clone();
    let q0: Vec<f64> = sim
        .joint_state(Arm::Left)
        .unwrap()
        .positions
        .iter()
        .copied()
        .collect();
    let path = compute_cartesian_path(&chain, &q0, &[X_BE], &CartesianOptions::default()).unwrap();
    assert_eq!(path.fraction, 1.0, "{:?}", path.stop);
    let traj = time_parametrize(&chain, &path.joint_path, &TimingOptions::default()).unwrap();
    sim.follow_trajectory(Arm::Left, &traj, 1e-4, 2.0).unwrap();
}

/// Goes from neutral to `X_BE` in joint space (IK from the current state).
fn joint_move_to(sim: &mut SimBaxter, X_BE: Isometry3<f64>) {
    let chain = sim.model().arm(Arm::Left).clone();
    let q0: Vec<f64> = sim
        .joint_state(Arm::Left)
        .unwrap()
        .positions
        .iter()
        .copied()
        .collect();
    let sol = chain
        .ik(
            &IkGoal::Pose(X_BE),
            &q0,
            &IkOptions {
                max_solutions: 4,
                ..IkOptions::default()
            },
        )
        .unwrap();
    let traj = time_parametrize(
        &chain,
        &[q0.clone().into(), sol.q],
        &TimingOptions::default(),
    )
    .unwrap();
    sim.follow_trajectory(Arm::Left, &traj, 1e-4, 2.0).unwrap();
}

fn pick(sim: &mut SimBaxter, offset: Vector3<f64>) -> bool {
    sim.gripper_open(Arm::Left).unwrap();
    let p = Point3::new(0.65, 0.35, TABLE_Z + 0.025) + offset;
    joint_move_to(sim, down_at(p + Vector3::new(0.0, 0.0, 0.1)));
    line_to(sim, down_at(p));
    sim.gripper_close(Arm::Left).unwrap();
    let s = sim.wait_for_gripper(Arm::Left, 3.0).unwrap();
    line_to(sim, down_at(p + Vector3::new(0.0, 0.0, 0.1)));
    s.gripping
}

#[test]
fn scripted_box_grasp_lifts_and_places_the_box() {
    let (mut sim, i) = sim_with_box();
    assert!(pick(&mut sim, Vector3::zeros()));
    let s = sim.gripper_state(Arm::Left).unwrap();
    assert!(s.gripping && !s.missed && s.force_percent > 0.0);
    assert!(
        (s.position_percent - 50.0).abs() < 1e-6,
        "5 cm box in a 10 cm gripper: {}",
        s.position_percent
    );
    assert_eq!(sim.held_object(Arm::Left), Some(i));
    let z = sim.objects()[i].X_BO.translation.z;
    assert!(
        (z - (TABLE_Z + 0.125)).abs() < 1e-3,
        "box lifted by 10 cm, centre at {z}"
    );
    // Carry it sideways and release: it lands on the table at the new place.
    line_to(&mut sim, down_at(Point3::new(0.65, 0.45, TABLE_Z + 0.125)));
    let p = sim.objects()[i].X_BO.translation.vector;
    assert!((p.y - 0.45).abs() < 1e-3);
    sim.gripper_open(Arm::Left).unwrap();
    sim.wait(0.1).unwrap();
    assert_eq!(sim.held_object(Arm::Left), None);
    let o = &sim.objects()[i];
    assert!((o.lowest_z_B() - TABLE_Z).abs() < 1e-12);
    assert!((o.X_BO.translation.y - 0.45).abs() < 1e-3);
}

#[test]
fn closing_five_cm_off_the_box_misses() {
    let (mut sim, i) = sim_with_box();
    let X_before = sim.objects()[i].X_BO;
    assert!(!pick(&mut sim, Vector3::new(0.05, 0.0, 0.0)));
    let s = sim.gripper_state(Arm::Left).unwrap();
    assert!(s.missed && !s.gripping && !s.moving);
    assert!(
        s.position_percent.abs() < 1e-9,
        "closed fully: {}",
        s.position_percent
    );
    assert_eq!(sim.objects()[i].X_BO, X_before, "the box did not move");
}

#[test]
fn off_centre_box_is_pushed_to_the_centre_between_the_fingers() {
    let (mut sim, i) = sim_with_box();
    assert!(pick(&mut sim, Vector3::new(0.0, 0.02, 0.0)));
    let X_BE = sim.gripper_pose(Arm::Left);
    let p_EO = X_BE.inverse() * Point3::from(sim.objects()[i].X_BO.translation.vector);
    assert!(p_EO.y.abs() < 1e-9 && p_EO.x.abs() < 1e-3, "{p_EO}");
}

#[test]
fn point_sampled_objects_can_be_gripped() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    // A 4 cm cube's faces sampled on a 5 mm grid.
    let mut pts = Vec::new();
    for a in 0..=8 {
        for b in 0..=8 {
            let (u, v) = (-0.02 + 0.005 * a as f64, -0.02 + 0.005 * b as f64);
            for s in [-0.02, 0.02] {
                pts.push(Point3::new(s, u, v));
                pts.push(Point3::new(u, s, v));
                pts.push(Point3::new(u, v, s));
            }
        }
    }
    let obj = SimObject {
        name: "sampled".into(),
        X_BO: Isometry3::translation(0.65, 0.35, TABLE_Z + 0.025),
        shape: ObjectShape::Points {
            points_O: pts,
            radius: 0.0025,
        },
        color: [0, 200, 0],
    };
    let i = sim.add_object(obj).unwrap();
    sim.enable().unwrap();
    sim.gripper_calibrate(Arm::Left).unwrap();
    assert!(pick(&mut sim, Vector3::zeros()));
    let s = sim.gripper_state(Arm::Left).unwrap();
    assert!(
        (s.position_percent - 45.0).abs() < 1e-6,
        "{}",
        s.position_percent
    );
    assert!(sim.objects()[i].X_BO.translation.z > TABLE_Z + 0.12);
}

/// A 2 cm block between Baxter's narrow fingers (5.17 cm open, 1 cm wide pads, 13.5 mm thick)
/// joined to a plate from `plate_y` to `plate_y` + 1 cm along E's y; returns the pick's
/// gripper state and width (m).
fn grip_block_with_plate(plate_y: f64) -> (bool, f64, Option<usize>) {
    let gripper = GripperModel {
        max_opening_m: 0.051_667,
        pad_half_width_m: 0.005,
        ..GripperModel::default()
    };
    let mut sim = SimBaxter::new(SimConfig {
        gripper,
        ..SimConfig::default()
    })
    .unwrap();
    let grid = |y0: f64, y1: f64| {
        let mut pts = Vec::new();
        for a in 0..=4 {
            for b in 0..=8 {
                let y = y0 + (y1 - y0) * a as f64 / 4.0;
                pts.push(Point3::new(-0.004 + 0.001 * b as f64, y, 0.0));
            }
        }
        pts
    };
    let mut pts = grid(-0.01, 0.01);
    pts.extend(grid(plate_y, plate_y + 0.01));
    sim.add_object(SimObject {
        name: "block".into(),
        X_BO: Isometry3::translation(0.65, 0.35, TABLE_Z + 0.025),
        shape: ObjectShape::Points {
            points_O: pts,
            radius: 0.001,
        },
        color: [0, 200, 0],
    })
    .unwrap();
    sim.enable().unwrap();
    sim.gripper_calibrate(Arm::Left).unwrap();
    let held = pick(&mut sim, Vector3::zeros());
    let s = sim.gripper_state(Arm::Left).unwrap();
    let width = s.position_percent / 100.0 * gripper.max_opening_m;
    (held, width, sim.held_object(Arm::Left))
}

#[test]
fn what_lies_past_a_fingers_back_does_not_stop_it() {
    // The open finger's face is 2.58 cm from E and its back 3.93 cm: a plate from 4.5 cm is
    // beyond it (like a pawn's head above a finger in its neck), and the block is held.
    let (held, width, object) = grip_block_with_plate(0.045);
    assert!(held, "held by the block");
    assert!(
        (width - 0.022).abs() < 1e-6,
        "the block and its points' radius: {width}"
    );
    assert_eq!(object, Some(0));
    // A plate from 3 cm is where the open finger is (2.58-3.93 cm): the finger is in the
    // object, which holds nothing between the pads.
    let (held, width, object) = grip_block_with_plate(0.03);
    assert!(!held && width.abs() < 1e-9 && object.is_none(), "{width}");
}

#[test]
fn out_of_limit_command_is_refused_and_nothing_moves() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    sim.enable().unwrap();
    let mut q = NEUTRAL;
    q[3] = 3.0; // e1 upper limit is 2.618 rad
    let err = sim.command_joint_positions(Arm::Left, &q).unwrap_err();
    match err {
        RobotError::LimitViolation {
            joint,
            value,
            upper,
            ..
        } => {
            assert_eq!(joint, "left_e1");
            assert_eq!(value, 3.0);
            assert!((upper - 2.618).abs() < 1e-12);
        }
        e => panic!("expected LimitViolation, got {e:?}"),
    }
    sim.wait(1.0).unwrap();
    let s = sim.joint_state(Arm::Left).unwrap();
    assert_eq!(s.positions.as_slice(), &NEUTRAL[..]);
    assert!(s.velocities.iter().all(|v| *v == 0.0));
    let mut t = baxter_driver::trajectory::JointTrajectory {
        joint_names: Arm::Left.joint_names().to_vec(),
        points: Vec::new(),
    };
    assert!(matches!(
        sim.follow_trajectory(Arm::Left, &t, 1e-3, 1.0),
        Err(RobotError::InvalidCommand(_))
    ));
    t.points.push(baxter_driver::trajectory::TrajectoryPoint {
        time_s: 0.0,
        positions: q.to_vec().into(),
        velocities: nalgebra::DVector::zeros(7),
    });
    assert!(matches!(
        sim.follow_trajectory(Arm::Left, &t, 1e-3, 1.0),
        Err(RobotError::LimitViolation { .. })
    ));
    assert!(matches!(
        sim.command_joint_positions(Arm::Left, &[0.0; 6]),
        Err(RobotError::InvalidCommand(_))
    ));
    let mut nan = NEUTRAL;
    nan[0] = f64::NAN;
    assert!(matches!(
        sim.command_joint_positions(Arm::Left, &nan),
        Err(RobotError::InvalidCommand(_))
    ));
    assert_eq!(
        sim.joint_state(Arm::Left).unwrap().positions.as_slice(),
        &NEUTRAL[..]
    );
}

#[test]
fn typed_errors_for_disabled_uncalibrated_and_estop() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    assert!(!sim.is_enabled().unwrap());
    assert!(matches!(
        sim.command_joint_positions(Arm::Left, &NEUTRAL),
        Err(RobotError::NotEnabled { .. })
    ));
    sim.enable().unwrap();
    assert!(matches!(
        sim.gripper_close(Arm::Right),
        Err(RobotError::GripperNotCalibrated { arm: Arm::Right })
    ));
    assert!(matches!(
        sim.gripper_set_position(Arm::Right, 120.0),
        Err(RobotError::InvalidCommand(_))
    ));
    sim.trigger_estop();
    assert!(matches!(
        sim.command_joint_positions(Arm::Left, &NEUTRAL),
        Err(RobotError::EStop)
    ));
    assert!(matches!(sim.enable(), Err(RobotError::EStop)));
    sim.reset();
    sim.enable().unwrap();
    sim.command_joint_positions(Arm::Left, &NEUTRAL).unwrap();
    sim.disable().unwrap();
    assert!(!sim.is_enabled().unwrap());
    assert!(matches!(
        sim.wait(f64::NAN),
        Err(RobotError::InvalidCommand(_))
    ));
}

#[test]
fn joints_track_with_first_order_filter_within_velocity_limits() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    sim.enable().unwrap();
    let mut target = NEUTRAL;
    target[0] = 1.0; // s0: 1.5 rad/s limit
    target[5] = -1.0; // w1: 4 rad/s limit
    sim.command_joint_positions(Arm::Left, &target).unwrap();
    let vmax = sim.model().arm(Arm::Left).velocity_limits();
    let mut peak = [0.0f64; 7];
    for _ in 0..300 {
        sim.wait(0.01).unwrap();
        let s = sim.joint_state(Arm::Left).unwrap();
        for j in 0..7 {
            assert!(s.velocities[j].abs() <= vmax[j] * (1.0 + 1e-12));
            peak[j] = peak[j].max(s.velocities[j].abs());
        }
    }
    assert!(
        (peak[0] - 1.5).abs() < 1e-9,
        "s0 saturates at its limit: {}",
        peak[0]
    );
    let s = sim.joint_state(Arm::Left).unwrap();
    assert!((s.positions[0] - 1.0).abs() < 1e-6 && (s.positions[5] + 1.0).abs() < 1e-6);
    // First-order tail: once unsaturated, the error decays by e^-1 per 50 ms.
    let mut sim2 = SimBaxter::new(SimConfig::default()).unwrap();
    sim2.enable().unwrap();
    let mut small = NEUTRAL;
    small[2] = 0.01;
    sim2.command_joint_positions(Arm::Left, &small).unwrap();
    sim2.wait(0.05).unwrap();
    let e = 0.01 - sim2.joint_state(Arm::Left).unwrap().positions[2];
    assert!((e - 0.01 * (-1.0f64).exp()).abs() < 1e-6, "{e}");
}

#[test]
fn command_timeout_stops_an_arm_that_is_not_streamed() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    sim.enable().unwrap();
    let mut target = NEUTRAL;
    target[0] = 1.5;
    sim.command_joint_positions(Arm::Left, &target).unwrap();
    sim.advance(0.5).unwrap();
    let q = sim.joint_state(Arm::Left).unwrap().positions[0];
    assert!(
        q > 0.2 && q < 0.35,
        "moved for about 0.2 s at 1.5 rad/s: {q}"
    );
    sim.advance(0.5).unwrap();
    assert_eq!(sim.joint_state(Arm::Left).unwrap().positions[0], q);
}

#[test]
fn simulation_is_deterministic() {
    let run = || {
        let (mut sim, i) = sim_with_box();
        pick(&mut sim, Vector3::new(0.003, -0.004, 0.0));
        (
            sim.objects()[i].X_BO,
            sim.joint_state(Arm::Left).unwrap().positions,
            sim.time_s(),
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn hand_camera_sees_the_box_below() {
    let (mut sim, _) = sim_with_box();
    joint_move_to(&mut sim, down_at(Point3::new(0.65, 0.35, TABLE_Z + 0.3)));
    let img = sim.camera_image(Arm::Left).unwrap();
    assert_eq!(img.data.len(), (img.width * img.height * 3) as usize);
    let red = img.data.chunks(3).filter(|p| p == &[200, 30, 30]).count();
    let table = img.data.chunks(3).filter(|p| p == &[150, 150, 150]).count();
    // A 5 cm face at about 0.25 m with f = 405 px spans about 80 px: ~6,400 pixels.
    assert!(red > 3000 && red < 12000, "red pixels: {red}");
    assert!(table > 100_000, "table pixels: {table}");
    // The box centre projects near where the pinhole model says.
    let p_C = img.X_BC.inverse() * Point3::new(0.65, 0.35, TABLE_Z + 0.05);
    let u = img.intrinsics.fx * p_C.x / p_C.z + img.intrinsics.cx;
    let v = img.intrinsics.fy * p_C.y / p_C.z + img.intrinsics.cy;
    let (mut su, mut sv, mut n) = (0.0, 0.0, 0.0);
    for (k, p) in img.data.chunks(3).enumerate() {
        if p == [200, 30, 30] {
            su += (k as u32 % img.width) as f64 + 0.5;
            sv += (k as u32 / img.width) as f64 + 0.5;
            n += 1.0;
        }
    }
    assert!(
        (su / n - u).abs() < 3.0 && (sv / n - v).abs() < 3.0,
        "centroid ({}, {}) vs ({u}, {v})",
        su / n,
        sv / n
    );
}

#[test]
fn bad_configs_and_objects_are_refused() {
    use baxter_driver::sim::SimError;
    let bad = SimConfig {
        time_step_s: 0.0,
        ..SimConfig::default()
    };
    assert!(matches!(SimBaxter::new(bad), Err(SimError::BadConfig(_))));
    let bad = SimConfig {
        speed_ratio: 1.5,
        ..SimConfig::default()
    };
    assert!(matches!(SimBaxter::new(bad), Err(SimError::BadConfig(_))));
    let bad = SimConfig {
        command_timeout_s: Some(-1.0),
        ..SimConfig::default()
    };
    assert!(matches!(SimBaxter::new(bad), Err(SimError::BadConfig(_))));
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    let flat = SimObject::cuboid("flat", Vector3::new(0.05, 0.0, 0.05), Isometry3::identity());
    assert!(matches!(
        sim.add_object(flat),
        Err(SimError::BadObject { .. })
    ));
    let nan = SimObject::cuboid(
        "nan",
        Vector3::new(0.05, 0.05, 0.05),
        Isometry3::translation(f64::NAN, 0.0, 0.0),
    );
    assert!(matches!(
        sim.add_object(nan),
        Err(SimError::BadObject { .. })
    ));
    let empty = SimObject {
        name: "empty".into(),
        X_BO: Isometry3::identity(),
        shape: ObjectShape::Points {
            points_O: vec![],
            radius: 0.0,
        },
        color: [0, 0, 0],
    };
    assert!(matches!(
        sim.add_object(empty),
        Err(SimError::BadObject { .. })
    ));
    assert!(sim.objects().is_empty());
    assert!(!sim.is_estopped());
    sim.trigger_estop();
    assert!(sim.is_estopped());
}

#[test]
fn the_simulation_has_no_transform_tree_and_says_so() {
    let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
    let e = sim.lookup_transform("base", "pawn", 1.0).unwrap_err();
    assert_eq!(
        e,
        RobotError::Unsupported("a transform tree to look up `pawn` in `base`".into())
    );
    assert!(
        e.to_string().starts_with("not available on this robot"),
        "{e}"
    );
}
