//! Forward kinematics, Jacobian and URDF loading.

#![allow(non_snake_case)]

use baxter_driver::chain::{Chain, pose_distance};
use baxter_driver::description::{Arm, BaxterModel, NEUTRAL};
use baxter_driver::error::{KinematicsError, ModelError};
use baxter_driver::urdf_model::{CollisionShape, UrdfModel};
use nalgebra::{Matrix6, Vector3};
use proptest::prelude::*;

fn model() -> BaxterModel {
    BaxterModel::new().unwrap()
}

fn in_limits(chain: &Chain) -> impl Strategy<Value = Vec<f64>> {
    let ranges: Vec<_> = chain.joints().iter().map(|j| j.lower..=j.upper).collect();
    ranges
}

#[test]
fn neutral_gripper_poses_match_published_values() {
    let m = model();
    let p = m.arm(Arm::Left).fk(&NEUTRAL).unwrap().translation.vector;
    assert!(
        (p - Vector3::new(0.63588, 0.83089, 0.19450)).amax() < 1e-5,
        "{p}"
    );
    // The right arm mirrors the left across the x–z plane.
    let r = m.arm(Arm::Right).fk(&NEUTRAL).unwrap().translation.vector;
    assert!((r - Vector3::new(p.x, -p.y, p.z)).amax() < 1e-4, "{r}");
}

#[test]
fn chain_structure_and_limits() {
    let m = model();
    let c = m.arm(Arm::Left);
    assert_eq!(c.dof(), 7);
    assert_eq!(c.root(), "base");
    assert_eq!(c.tip(), "left_gripper");
    assert_eq!(c.joint_names(), Arm::Left.joint_names().to_vec());
    assert_eq!(c.velocity_limits(), vec![1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0]);
    assert_eq!(c.lower_limits()[3], -0.05);
    assert_eq!(c.upper_limits()[1], 1.047);
    let mid = c.mid_range();
    assert!((mid[3] - 1.284).abs() < 1e-12);
    assert!(c.frame_names().any(|f| f == "left_hand_camera"));
    assert!(!c.frame_names().any(|f| f.starts_with("right_upper")));
    assert_eq!(c.frame_dof(c.frame_id("torso").unwrap()), 0);
    assert_eq!(c.frame_dof(c.frame_id("left_lower_elbow").unwrap()), 4);
    assert_eq!(c.joints()[0].effort, 50.0);
}

#[test]
fn hand_camera_and_gripper_offsets() {
    let m = model();
    let c = m.arm(Arm::Left);
    let X_BH = c.link_pose(&NEUTRAL, "left_hand").unwrap();
    let X_BE = c.fk(&NEUTRAL).unwrap();
    let X_HE = X_BH.inverse() * X_BE;
    assert!((X_HE.translation.vector - Vector3::new(0.0, 0.0, 0.025)).norm() < 1e-12);
    let X_HC = X_BH.inverse() * c.link_pose(&NEUTRAL, "left_hand_camera").unwrap();
    assert!((X_HC.translation.vector - Vector3::new(0.03825, 0.012, 0.015355)).norm() < 1e-12);
    // Camera x axis is the hand's -y (yaw of -90°).
    assert!((X_HC.rotation * Vector3::x() - (-Vector3::y())).norm() < 1e-8);
    let mut all = Vec::new();
    c.all_frame_poses(&NEUTRAL, &mut all).unwrap();
    let k = c.frame_names().position(|f| f == "left_gripper").unwrap();
    assert_eq!(all[k], X_BE);
}

#[test]
fn bad_inputs_get_typed_errors() {
    let m = model();
    let c = m.arm(Arm::Left);
    assert_eq!(
        c.fk(&[0.0; 6]),
        Err(KinematicsError::WrongLength {
            expected: 7,
            got: 6
        })
    );
    let mut q = NEUTRAL;
    q[2] = f64::NAN;
    assert!(matches!(
        c.fk(&q),
        Err(KinematicsError::NonFinite { index: 2, .. })
    ));
    assert!(matches!(
        c.jacobian(&q),
        Err(KinematicsError::NonFinite { .. })
    ));
    assert!(matches!(
        c.manipulability(&q),
        Err(KinematicsError::NonFinite { .. })
    ));
    assert!(matches!(
        c.link_pose(&NEUTRAL, "right_hand"),
        Err(KinematicsError::UnknownFrame(_))
    ));
    let mut q = NEUTRAL;
    q[3] = -0.2;
    assert!(matches!(
        c.check_limits(&q),
        Err(KinematicsError::OutOfLimits { .. })
    ));
    let u = m.urdf();
    assert!(matches!(
        u.chain("base", "nope"),
        Err(ModelError::UnknownLink(_))
    ));
    assert!(matches!(
        u.chain("left_gripper", "base"),
        Err(ModelError::NotAChain { .. })
    ));
    assert!(matches!(
        u.chain("left_hand", "right_hand"),
        Err(ModelError::NotAChain { .. })
    ));
    assert!(matches!(
        UrdfModel::from_urdf_str("<robot"),
        Err(ModelError::Parse(_))
    ));
    let bad_axis = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    assert!(matches!(
        UrdfModel::from_urdf_str(bad_axis).unwrap().chain("a", "b"),
        Err(ModelError::BadAxis { .. })
    ));
    let bad_lim = bad_axis
        .replace("0 0 0", "0 0 1")
        .replace("velocity=\"1\"", "velocity=\"0\"");
    assert!(matches!(
        UrdfModel::from_urdf_str(&bad_lim).unwrap().chain("a", "b"),
        Err(ModelError::BadLimits { .. })
    ));
    let floating = bad_axis.replace("revolute", "floating");
    assert!(matches!(
        UrdfModel::from_urdf_str(&floating).unwrap().chain("a", "b"),
        Err(ModelError::UnsupportedJoint { .. })
    ));
}

/// A planar arm written inline: revolute, fixed, continuous and prismatic joints.
const PLANAR: &str = r#"<robot name="planar">
  <link name="world"/><link name="l1"/><link name="l1b"/><link name="l2"/><link name="tool"/>
  <joint name="q1" type="revolute"><parent link="world"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/></joint>
  <joint name="f" type="fixed"><parent link="l1"/><child link="l1b"/><origin xyz="0.3 0 0" rpy="0 0 0"/></joint>
  <joint name="q2" type="continuous"><parent link="l1b"/><child link="l2"/><axis xyz="0 0 2"/>
    <limit effort="1" velocity="3"/></joint>
  <joint name="d" type="prismatic"><parent link="l2"/><child link="tool"/><origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="0.5"/></joint>
</robot>"#;

#[test]
fn generic_urdf_chain_matches_closed_form() {
    let c = UrdfModel::from_urdf_str(PLANAR)
        .unwrap()
        .chain("world", "tool")
        .unwrap();
    assert_eq!(c.dof(), 3);
    assert_eq!(c.lower_limits()[1], -std::f64::consts::PI);
    let (q1, q2, d) = (0.4f64, -1.1f64, 0.05f64);
    let p = c.fk(&[q1, q2, d]).unwrap().translation.vector;
    let l2 = 0.2 + d;
    let want = Vector3::new(
        0.3 * q1.cos() + l2 * (q1 + q2).cos(),
        0.3 * q1.sin() + l2 * (q1 + q2).sin(),
        0.1,
    );
    assert!((p - want).norm() < 1e-12, "{p} vs {want}");
    let J = c.jacobian(&[q1, q2, d]).unwrap();
    // Prismatic column: the tool's x axis, no rotation.
    assert!((J[(0, 2)] - (q1 + q2).cos()).abs() < 1e-12 && J[(5, 2)] == 0.0);
    assert!((J[(5, 0)] - 1.0).abs() < 1e-12 && (J[(5, 1)] - 1.0).abs() < 1e-12);
    assert_eq!(
        c.manipulability(&[q1, q2, d]).unwrap(),
        0.0,
        "3 joints cannot span 6-D"
    );
    let l1 = c.link_pose(&[q1, q2, d], "l1b").unwrap().translation.vector;
    assert!((l1 - Vector3::new(0.3 * q1.cos(), 0.3 * q1.sin(), 0.1)).norm() < 1e-12);
}

#[test]
fn collision_primitives_become_capsules() {
    let m = model();
    let caps = m.urdf().collision_capsules("left_upper_shoulder").unwrap();
    assert_eq!(caps.len(), 1);
    let CollisionShape::Capsule { a, b, radius } = &caps[0] else {
        panic!()
    };
    assert_eq!(*radius, 0.06);
    assert!((a.z - 0.0).abs() < 1e-12 && (b.z - 0.2722).abs() < 1e-12);
    assert!(
        m.urdf()
            .collision_capsules("left_hand_camera")
            .unwrap()
            .is_empty()
    );
    assert!(m.urdf().collision_capsules("nope").is_err());
    assert_eq!(m.urdf().name(), "baxter");
    assert_eq!(
        m.urdf().link_names().count(),
        30,
        "base, torso and 14 links per arm"
    );
}

#[test]
fn manipulability_is_sqrt_det_jjt() {
    let m = model();
    let c = m.arm(Arm::Left);
    let J = c.jacobian(&NEUTRAL).unwrap();
    let JJt: Matrix6<f64> = &J * J.transpose();
    let w = c.manipulability(&NEUTRAL).unwrap();
    assert!((w - JJt.determinant().sqrt()).abs() < 1e-12 * w.max(1.0));
    assert!(w > 1e-3, "{w}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn jacobian_matches_finite_differences(q in in_limits(BaxterModel::new().unwrap().arm(Arm::Left))) {
        let m = model();
        let c = m.arm(Arm::Left);
        let J = c.jacobian(&q).unwrap();
        let X0 = c.fk(&q).unwrap();
        let h = 1e-6;
        for i in 0..7 {
            let mut qp = q.clone();
            qp[i] += h;
            let mut qm = q.clone();
            qm[i] -= h;
            let (Xp, Xm) = (c.fk(&qp).unwrap(), c.fk(&qm).unwrap());
            let v = (Xp.translation.vector - Xm.translation.vector) / (2.0 * h);
            let w = (Xp.rotation * Xm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for k in 0..3 {
                prop_assert!((J[(k, i)] - v[k]).abs() < 1e-6, "v col {} row {}: {} vs {}", i, k, J[(k, i)], v[k]);
                prop_assert!((J[(k + 3, i)] - w[k]).abs() < 1e-6, "w col {} row {}", i, k);
            }
        }
        // A frame part-way along the chain: columns past it are zero.
        let id = c.frame_id("left_lower_elbow").unwrap();
        let Je = c.frame_jacobian(&q, id).unwrap();
        prop_assert!(Je.columns(4, 3).iter().all(|x| *x == 0.0));
        prop_assert!(Je.column(0).norm() > 0.0);
        let _ = X0;
    }

    #[test]
    fn frames_compose_rigidly(q in in_limits(BaxterModel::new().unwrap().arm(Arm::Right))) {
        let m = model();
        let c = m.arm(Arm::Right);
        let X_BW = c.link_pose(&q, "right_wrist").unwrap();
        let X_BE = c.fk(&q).unwrap();
        let X_WE = X_BW.inverse() * X_BE;
        // wrist → hand (0.11355) → gripper (0.025), pure translation along z.
        prop_assert!((X_WE.translation.vector - Vector3::new(0.0, 0.0, 0.13855)).norm() < 1e-12);
        prop_assert!(X_WE.rotation.angle() < 1e-12);
        let (dp, dr) = pose_distance(&X_BE, &c.frame_pose(&q, c.tip_id()).unwrap());
        prop_assert!(dp == 0.0 && dr < 1e-7, "{} {}", dp, dr);
    }
}
