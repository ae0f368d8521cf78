//! Cross-check of baxter-driver's own Baxter description against Rethink's published
//! `baxter.urdf` (loaded through the same generic URDF chain loader).

#![allow(non_snake_case)]

use baxter_driver::chain::pose_distance;
use baxter_driver::protocol::sample_configurations;
use baxter_driver::{Arm, BaxterModel, NEUTRAL};

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/fixtures/baxter/baxter.urdf"
);

fn published() -> BaxterModel {
    let xml = std::fs::read_to_string(FIXTURE).expect("fixture baxter.urdf is readable");
    BaxterModel::from_urdf_str(&xml).expect("published URDF loads")
}

#[test]
fn gripper_poses_agree_with_the_published_urdf_over_1000_configurations() {
    let ours = BaxterModel::new().unwrap();
    let theirs = published();
    for arm in Arm::BOTH {
        let (a, b) = (ours.arm(arm), theirs.arm(arm));
        assert_eq!(a.joint_names(), b.joint_names());
        assert_eq!(a.lower_limits(), b.lower_limits());
        assert_eq!(a.upper_limits(), b.upper_limits());
        assert_eq!(a.velocity_limits(), b.velocity_limits());
        let mut worst = (0.0f64, 0.0f64);
        for q in sample_configurations(a, 1000, 42 + arm as u64) {
            let (dp, dr) =
                pose_distance(&a.fk(q.as_slice()).unwrap(), &b.fk(q.as_slice()).unwrap());
            worst = (worst.0.max(dp), worst.1.max(dr));
        }
        assert!(
            worst.0 <= 1e-9 && worst.1 <= 1e-9,
            "{arm:?}: worst {worst:?} (m, rad)"
        );
        // The hand camera mount agrees too.
        let cam = arm.camera_link();
        let (dp, dr) = pose_distance(
            &a.link_pose(&NEUTRAL, &cam).unwrap(),
            &b.link_pose(&NEUTRAL, &cam).unwrap(),
        );
        assert!(dp <= 1e-9 && dr <= 1e-9, "{cam}: {dp} {dr}");
    }
}

#[test]
fn neutral_left_gripper_in_base() {
    let p = published()
        .arm(Arm::Left)
        .fk(&NEUTRAL)
        .unwrap()
        .translation
        .vector;
    assert!(
        (p.x - 0.63588).abs() < 1e-5
            && (p.y - 0.83089).abs() < 1e-5
            && (p.z - 0.19450).abs() < 1e-5,
        "{p}"
    );
}
