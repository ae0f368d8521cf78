//! The analytic scenes of the issue: a box from above, a wall only the swept check sees, a
//! grasp below the table, and a tube whose hole one finger must enter.

mod common;

use std::f64::consts::PI;

use common::{MeshBuf, cuboid, tube};
use gripper_collision::{
    Checks, ContactPair, Method, Obstacle, ParallelGripper, Part, Stage, TablePlane, check_roll,
    check_rolls, count_colliding_rolls, first_feasible,
};
use nalgebra::{Point3, Vector3};

/// 6 x 3 x 5 cm box on the table z = 0, grasped across its 3 cm width at mid-height.
fn box_scene() -> (MeshBuf, ContactPair) {
    let b = cuboid(
        Point3::new(-0.03, -0.015, 0.0),
        Point3::new(0.03, 0.015, 0.05),
    );
    let g = ContactPair::new(
        Point3::new(0.0, -0.015, 0.025),
        Point3::new(0.0, 0.015, 0.025),
    )
    .unwrap();
    (b, g)
}

/// A 2 mm thin wall beside finger 1's approach path, off the x = 0 plane of the segments.
fn wall() -> MeshBuf {
    cuboid(
        Point3::new(0.002, -0.035, 0.0),
        Point3::new(0.004, -0.030, 0.07),
    )
}

#[test]
fn box_across_its_width_from_above_is_feasible_at_theta_0() {
    let (mesh, grasp) = box_scene();
    let object = mesh.object();
    let gripper = ParallelGripper::baxter();
    for checks in [Checks::swept(&object), Checks::segments(&object)] {
        let (theta, X_OG) = first_feasible(&grasp, &gripper, &checks).unwrap();
        assert_eq!(theta, 0.0);
        assert!((X_OG.rotation * Vector3::z() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
        assert!((X_OG.rotation * Vector3::y() - Vector3::y()).norm() < 1e-12);
        assert!((X_OG.translation.vector - Vector3::new(0.0, 0.0, 0.025)).norm() < 1e-15);
    }
    let report = check_rolls(&grasp, &gripper, &Checks::swept(&object));
    assert!(report.width_in_range);
    assert_eq!(report.rolls.len(), 100);
    assert!((report.width - 0.03).abs() < 1e-15);
    assert_eq!(report.first_feasible().unwrap().theta, 0.0);
    // From below (theta = pi) the fingers start under the table and go through the object.
    let below = &report.rolls[50];
    assert!((below.theta - PI).abs() < 1e-12);
    assert!(!below.is_feasible());
    assert!(
        below
            .collisions
            .iter()
            .any(|c| c.obstacle == Obstacle::Table && c.stage == Stage::Approach)
    );
    // Approaches within 90 degrees of vertical stay above the table: theta in [0, pi/2] and
    // [3 pi/2, 2 pi) are feasible; a palm 2.5 cm deep cannot pass the table much beyond.
    for r in &report.rolls {
        let from_above = (r.X_OG.rotation * Vector3::z()).z <= 0.0;
        if from_above {
            assert!(
                r.is_feasible(),
                "theta {} should be feasible: {:?}",
                r.theta,
                r.collisions
            );
        }
    }
    let feasible = report.feasible_count();
    assert!((51..100).contains(&feasible), "{feasible}");
    assert_eq!(
        count_colliding_rolls(&grasp, &gripper, &Checks::swept(&object)),
        100 - feasible
    );
}

#[test]
fn a_wall_only_the_swept_check_catches() {
    let (mut mesh, grasp) = box_scene();
    mesh.add(&wall());
    let object = mesh.object();
    let gripper = ParallelGripper::baxter();
    let one_roll = |m: Method| {
        Checks::swept(&object)
            .with_method(m)
            .with_orientations(1)
            .unwrap()
    };
    // The course check passes theta = 0: all five segments lie in the plane x = 0 of G and the
    // wall is at 2-4 mm off it.
    let seg = check_roll(&grasp, &gripper, &one_roll(Method::Segments), 0.0);
    assert!(seg.is_feasible(), "{:?}", seg.collisions);
    assert_eq!(
        first_feasible(&grasp, &gripper, &one_roll(Method::Segments)).map(|r| r.0),
        Some(0.0)
    );
    // The swept check: the open finger 1 (10 mm wide, at y from -39.3 to -25.8 mm) comes
    // down on the wall's top at z = 0.07. Its tip starts at z = 0.025 + 0.2 and meets the wall
    // after 0.155 m, i.e. at time 0.155 / 0.2 = 0.775.
    let full = check_roll(&grasp, &gripper, &one_roll(Method::Swept), 0.0);
    // Two findings: the approach hits the wall, and the open finger's start pose for closing
    // (the approach's end) is inside it.
    assert_eq!(full.collisions.len(), 2, "{:?}", full.collisions);
    assert_eq!(full.collisions[1].stage, Stage::Closing);
    assert_eq!(full.collisions[1].time, 0.0);
    let c = full.collisions[0];
    assert_eq!(
        (c.stage, c.part, c.obstacle),
        (Stage::Approach, Part::Finger1, Obstacle::Object)
    );
    assert!((c.time - 0.775).abs() < 1e-9, "{}", c.time);
    assert!((c.travel - 0.155).abs() < 1e-9, "{}", c.travel);
    assert!((c.p_O.z - 0.07).abs() < 1e-9, "{:?}", c.p_O);
    assert!(
        (0.002 - 1e-9..=0.004 + 1e-9).contains(&c.p_O.x),
        "{:?}",
        c.p_O
    );
    assert!(
        (-0.035 - 1e-9..=-0.030 + 1e-9).contains(&c.p_O.y),
        "{:?}",
        c.p_O
    );
    assert_eq!(
        first_feasible(&grasp, &gripper, &one_roll(Method::Swept)),
        None
    );
    // Over all rolls the swept check still finds a way around the wall.
    let (theta, _) = first_feasible(&grasp, &gripper, &Checks::swept(&object)).unwrap();
    assert!(theta > 0.0);
}

#[test]
fn a_grasp_below_the_table_is_rejected() {
    let (mesh, grasp) = box_scene();
    let object = mesh.object();
    let gripper = ParallelGripper::baxter();
    // The table at 3 cm: the contacts (2.5 cm) and the fingertips are under it.
    let checks = Checks::swept(&object)
        .with_table(TablePlane::Height(0.03))
        .unwrap();
    assert_eq!(checks.table_height(), Some(0.03));
    assert_eq!(first_feasible(&grasp, &gripper, &checks), None);
    let report = check_rolls(&grasp, &gripper, &checks);
    assert_eq!(report.feasible_count(), 0);
    for r in &report.rolls {
        let table = r
            .collisions
            .iter()
            .find(|c| c.stage == Stage::ClosedPose && c.obstacle == Obstacle::Table)
            .expect("every closed pose reaches below the table");
        assert!(table.p_O.z < 0.03);
    }
    // At theta = 0, the approach's fingertips cross z = 0.03 after 0.195 of 0.2 m.
    let approach = report.rolls[0]
        .collisions
        .iter()
        .find(|c| c.stage == Stage::Approach && c.part == Part::Finger1)
        .unwrap();
    assert_eq!(approach.obstacle, Obstacle::Table);
    assert!((approach.time - 0.975).abs() < 1e-8, "{}", approach.time);
    assert!((approach.p_O.z - 0.03).abs() < 1e-8);
    // The course check knows no table: it passes the same grasp.
    let course = Checks::segments(&object);
    assert_eq!(course.table(), TablePlane::None);
    assert_eq!(
        first_feasible(&grasp, &gripper, &course).map(|r| r.0),
        Some(0.0)
    );
    // Given the table, the segment from the U centre stays above it but the fingertip
    // segments start below it.
    let course = course.with_table(TablePlane::Height(0.03)).unwrap();
    let r = check_roll(&grasp, &gripper, &course, 0.0);
    assert!(
        r.collisions
            .iter()
            .any(|c| c.part == Part::Segment(0) && c.obstacle == Obstacle::Table)
    );
    assert!(!r.collisions.iter().any(|c| c.part == Part::Segment(4)));
}

/// Tube about z, 10 cm tall: finger 1 must go into the bore to reach the inner wall.
fn nozzle(r_in: f64, wall: f64) -> (MeshBuf, ContactPair) {
    let mesh = tube(r_in, r_in + wall, 0.1, 64);
    let grasp = ContactPair::new(
        Point3::new(r_in, 0.0, 0.07),
        Point3::new(r_in + wall, 0.0, 0.07),
    )
    .unwrap();
    (mesh, grasp)
}

#[test]
fn a_finger_that_must_enter_a_narrow_hole_is_caught_only_by_the_complete_check() {
    // Bore radius 8.5 mm, wall 38 mm. The segment starts (closed tip at x = 1.75 mm, open
    // tip at x = -5.1 mm) are inside the bore, so every segment passes down the hole; the
    // 10 x 13.5 mm finger does not fit: its pad edges reach 9 mm from the axis.
    let (mesh, grasp) = nozzle(0.0085, 0.038);
    let object = mesh.object();
    let gripper = ParallelGripper::baxter();
    let course = Checks::segments(&object);
    assert_eq!(
        first_feasible(&grasp, &gripper, &course).map(|r| r.0),
        Some(0.0)
    );
    let swept = Checks::swept(&object);
    let r = check_roll(&grasp, &gripper, &swept, 0.0);
    assert!(r.collisions.iter().any(|c| c.part == Part::Finger1
        && c.stage == Stage::Approach
        && c.obstacle == Obstacle::Object));
    assert!(
        r.collisions
            .iter()
            .any(|c| c.part == Part::Finger1 && c.stage == Stage::ClosedPose)
    );
    assert!(!r.collisions.iter().any(|c| c.part == Part::Finger2));
    // The open finger meets the tube's top rim at z = 0.1: tip from 0.27 down to 0.1.
    let hit = r
        .collisions
        .iter()
        .find(|c| c.stage == Stage::Approach)
        .unwrap();
    assert!((hit.p_O.z - 0.1).abs() < 1e-9, "{:?}", hit.p_O);
    assert!((hit.time - 0.85).abs() < 1e-9, "{}", hit.time);
    assert_eq!(first_feasible(&grasp, &gripper, &swept), None);
}

#[test]
fn a_finger_that_fits_the_hole_passes() {
    // Bore radius 2 cm: the finger's corners stay within 19.7 mm of the axis.
    let (mesh, grasp) = nozzle(0.02, 0.02);
    let object = mesh.object();
    let gripper = ParallelGripper::baxter();
    let r = check_roll(&grasp, &gripper, &Checks::swept(&object), 0.0);
    assert!(r.is_feasible(), "{:?}", r.collisions);
}

#[test]
fn closing_onto_a_bump_between_open_and_closed_is_caught() {
    // A 2 mm bump on the box face at y = -0.015, below the pads' path: the closing finger 1
    // moving from y = -25.8 mm to the face meets it.
    let (mut mesh, grasp) = box_scene();
    mesh.add(&cuboid(
        Point3::new(-0.002, -0.020, 0.03),
        Point3::new(0.002, -0.015, 0.032),
    ));
    let object = mesh.object();
    let gripper = ParallelGripper::baxter();
    let r = check_roll(&grasp, &gripper, &Checks::swept(&object), 0.0);
    let c = r
        .collisions
        .iter()
        .find(|c| c.stage == Stage::Closing)
        .unwrap_or_else(|| panic!("{:?}", r.collisions));
    assert_eq!(c.part, Part::Finger1);
    // Relieved pad face starts at -(0.051667 / 2 + 0.001) and meets the bump at y = -0.020.
    let start = gripper.open_width() / 2.0 + 0.001;
    let travel = start - 0.020;
    assert!((c.travel - travel).abs() < 1e-9, "{} vs {travel}", c.travel);
    assert!((c.p_O.y + 0.020).abs() < 1e-9);
    // The closed pose itself overlaps the bump too.
    assert!(
        r.collisions
            .iter()
            .any(|c| c.stage == Stage::ClosedPose && c.part == Part::Finger1)
    );
}

#[test]
fn widths_outside_the_opening_range_are_not_placed() {
    let b = cuboid(
        Point3::new(-0.03, -0.03, 0.0),
        Point3::new(0.03, 0.03, 0.05),
    );
    let object = b.object();
    let grasp = ContactPair::new(
        Point3::new(0.0, -0.03, 0.025),
        Point3::new(0.0, 0.03, 0.025),
    )
    .unwrap();
    let gripper = ParallelGripper::baxter();
    let report = check_rolls(&grasp, &gripper, &Checks::swept(&object));
    assert!(!report.width_in_range);
    assert!(report.rolls.is_empty());
    assert_eq!(
        first_feasible(&grasp, &gripper, &Checks::swept(&object)),
        None
    );
    assert_eq!(
        count_colliding_rolls(&grasp, &gripper, &Checks::swept(&object)),
        0
    );
}

/// The box with a 3 mm ridge on finger 1's face 1 cm below the contact: the closed pose at
/// the contacts' width overlaps the ridge, but fingers closing until they first touch stop
/// on it, and the open fingers (5.17 cm apart) pass it on the way down.
#[test]
fn a_ridge_below_the_contact_refuses_the_closed_pose_but_not_the_approach() {
    let (mut mesh, grasp) = box_scene();
    mesh.add(&cuboid(
        Point3::new(-0.03, -0.018, 0.010),
        Point3::new(0.03, -0.015, 0.015),
    ));
    let object = mesh.object();
    // The pads' centre 1.5 cm behind the fingertips, so the fingers reach past the ridge.
    let gripper = ParallelGripper::new(gripper_collision::GripperParams {
        contact_depth: 0.015,
        ..*ParallelGripper::baxter().params()
    })
    .unwrap();
    let roll = |m: Method| {
        Checks::swept(&object)
            .with_method(m)
            .with_orientations(1)
            .unwrap()
    };
    let swept = check_roll(&grasp, &gripper, &roll(Method::Swept), 0.0);
    assert!(
        swept
            .collisions
            .iter()
            .any(|c| (c.stage, c.part) == (Stage::ClosedPose, Part::Finger1)),
        "{:?}",
        swept.collisions
    );
    assert!(
        swept.collisions.iter().all(|c| c.stage != Stage::Approach),
        "{:?}",
        swept.collisions
    );
    let approach = check_roll(&grasp, &gripper, &roll(Method::Approach), 0.0);
    assert!(approach.is_feasible(), "{:?}", approach.collisions);
    assert_eq!(
        first_feasible(&grasp, &gripper, &Checks::approach(&object)).map(|r| r.0),
        Some(0.0)
    );
    // A ridge wider than the open gap's clearance (1.2 cm proud) stops the approach too.
    let (mut blocked, _) = box_scene();
    blocked.add(&cuboid(
        Point3::new(-0.03, -0.027, 0.010),
        Point3::new(0.03, -0.015, 0.015),
    ));
    let object = blocked.object();
    let approach = check_roll(
        &grasp,
        &gripper,
        &Checks::approach(&object).with_orientations(1).unwrap(),
        0.0,
    );
    assert!(
        approach
            .collisions
            .iter()
            .any(|c| (c.stage, c.part, c.obstacle)
                == (Stage::Approach, Part::Finger1, Obstacle::Object)),
        "{:?}",
        approach.collisions
    );
    assert!(
        approach
            .collisions
            .iter()
            .all(|c| c.stage == Stage::Approach)
    );
}

/// A 3 x 3 x 1.2 cm tile on the table z = 0, grasped across its width at mid-height, by fingers
/// that reach 1.5 cm past the contacts (pads centred on them).
fn low_tile() -> (MeshBuf, ContactPair, ParallelGripper) {
    let tile = cuboid(
        Point3::new(-0.015, -0.015, 0.0),
        Point3::new(0.015, 0.015, 0.012),
    );
    let grasp = ContactPair::new(
        Point3::new(0.0, -0.015, 0.006),
        Point3::new(0.0, 0.015, 0.006),
    )
    .unwrap();
    let gripper = ParallelGripper::new(gripper_collision::GripperParams {
        contact_depth: 0.015,
        ..gripper_collision::GripperParams::default()
    })
    .unwrap();
    (tile, grasp, gripper)
}

#[test]
fn fingers_that_reach_past_a_low_objects_contacts_back_off_from_the_table() {
    let (mesh, grasp, gripper) = low_tile();
    let object = mesh.object();
    let approach = Checks::approach(&object);
    assert_eq!(approach.table(), TablePlane::LowestPoint);
    // From above the fingertips would end 9 mm below the table.
    let top = check_roll(&grasp, &gripper, &approach, 0.0);
    assert!(
        top.collisions.iter().any(|c| c.obstacle == Obstacle::Table),
        "{top:?}"
    );
    // Backing off by up to 1.15 cm: from above the tips stop on the table, 6 mm past the
    // contacts, so G is 9 mm behind them.
    let backoff = approach.with_table_backoff(0.0115).unwrap();
    assert_eq!(backoff.table_backoff(), 0.0115);
    let (theta, X_OG) = first_feasible(&grasp, &gripper, &backoff).unwrap();
    assert_eq!(theta, 0.0);
    let z_O = X_OG.rotation * Vector3::z();
    assert!((z_O - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
    let back = X_OG.translation.vector - grasp.midpoint_O().coords;
    assert!(
        (back - Vector3::new(0.0, 0.0, 0.009)).norm() < 1e-6,
        "{back}"
    );
    let report = check_rolls(&grasp, &gripper, &backoff);
    let first = report.first_feasible().unwrap();
    assert_eq!((first.theta, first.X_OG), (theta, X_OG));
    // Tilted 90 degrees the approach is level: backing off lifts nothing, the frame stays.
    let side = &report.rolls[25];
    assert!(
        (side.X_OG.translation.vector - grasp.midpoint_O().coords).norm() < 1e-15,
        "{:?}",
        side.X_OG
    );
    // Backing off 8 mm is not enough from above; a negative limit is refused.
    let short = approach.with_table_backoff(0.008).unwrap();
    assert!(!check_roll(&grasp, &gripper, &short, 0.0).is_feasible());
    assert!(approach.with_table_backoff(-0.001).is_err());
    assert!(approach.with_table_backoff(f64::NAN).is_err());
}
