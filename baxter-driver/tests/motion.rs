//! Cartesian paths, time parametrisation and capsule collision checks.

#![allow(non_snake_case, clippy::needless_range_loop)]

use std::f64::consts::PI;

use baxter_driver::cartesian::{
    CartesianOptions, PathError, PathStop, compute_cartesian_path, interpolate_waypoints,
};
use baxter_driver::collision::{
    AabbObstacle, Capsule, CollisionError, CollisionModel, segment_distance,
};
use baxter_driver::description::{Arm, BaxterModel, NEUTRAL};
use baxter_driver::trajectory::{TimingError, TimingOptions, time_parametrize};
use nalgebra::{DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn down_at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

fn start_down(m: &BaxterModel) -> Vec<f64> {
    let c = m.arm(Arm::Left);
    c.ik(
        &baxter_driver::ik::IkGoal::Pose(down_at(0.65, 0.3, 0.0)),
        &NEUTRAL,
        &Default::default(),
    )
    .unwrap()
    .q
    .iter()
    .copied()
    .collect()
}

/// Distance from p to the line through a and b.
fn line_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = (b - a).normalize();
    let r = p - a;
    (r - d * r.dot(&d)).norm()
}

#[test]
fn cartesian_line_is_straight_and_complete() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let q0 = start_down(&m);
    let X0 = c.fk(&q0).unwrap();
    let goal = Translation3::new(0.0, 0.0, -0.145) * X0;
    let goal2 = Translation3::new(0.1, 0.15, 0.0) * goal;
    let opts = CartesianOptions::default();
    let path = compute_cartesian_path(c, &q0, &[goal, goal2], &opts).unwrap();
    assert_eq!(path.stop, PathStop::Complete);
    assert_eq!(path.fraction, 1.0);
    // 14.5 cm in 15 steps of at most 1 cm, then 18.03 cm in 19 steps, plus the start.
    assert_eq!(path.joint_path.len(), 1 + 15 + 19);
    assert_eq!(path.poses.len(), path.joint_path.len());
    // Straightness between *and at* the steps: densely interpolate joint space.
    let (a, b) = (X0.translation.vector, goal.translation.vector);
    let mut worst: f64 = 0.0;
    for w in path.joint_path[..16].windows(2) {
        for k in 0..=10 {
            let q = w[0].lerp(&w[1], k as f64 / 10.0);
            let p = c.fk(q.as_slice()).unwrap().translation.vector;
            worst = worst.max(line_distance(&p, &a, &b));
        }
    }
    assert!(worst <= opts.eef_step / 10.0, "max deviation {worst} m");
    for (q, X) in path.joint_path.iter().zip(&path.poses) {
        let (dp, dr) = baxter_driver::chain::pose_distance(&c.fk(q.as_slice()).unwrap(), X);
        assert!(dp < 1e-5 && dr < 1e-5);
    }
}

#[test]
fn cartesian_path_stops_where_ik_fails() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let q0 = start_down(&m);
    let opts = CartesianOptions {
        ik: baxter_driver::ik::IkOptions {
            max_iterations: 2_000,
            ..Default::default()
        },
        ..Default::default()
    };
    let path = compute_cartesian_path(c, &q0, &[down_at(1.6, 0.3, 0.0)], &opts).unwrap();
    assert!(
        matches!(path.stop, PathStop::IkFailed { .. }),
        "{:?}",
        path.stop
    );
    assert!(
        path.fraction > 0.2 && path.fraction < 0.8,
        "{}",
        path.fraction
    );
    assert_eq!(
        path.joint_path.len() - 1,
        (path.fraction * 95.0).round() as usize
    );
}

#[test]
fn jump_thresholds_truncate() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let q0 = start_down(&m);
    let opts = CartesianOptions {
        max_joint_step: 1e-4,
        ..Default::default()
    };
    let path = compute_cartesian_path(c, &q0, &[down_at(0.65, 0.3, -0.1)], &opts).unwrap();
    assert_eq!(path.stop, PathStop::Jump { step: 1 });
    assert_eq!(path.fraction, 0.0);
    assert_eq!(path.joint_path.len(), 1);
    // Relative threshold: the last segment is a 0.5 m jump among 1 cm steps, but the
    // interpolation splits it; a threshold below 1 flags the first step above the mean.
    let opts = CartesianOptions {
        jump_threshold: 0.5,
        ..Default::default()
    };
    let path = compute_cartesian_path(c, &q0, &[down_at(0.65, 0.3, -0.1)], &opts).unwrap();
    assert!(matches!(path.stop, PathStop::Jump { .. }));
    assert!(path.fraction < 1.0);
}

#[test]
fn cartesian_bad_inputs() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    assert_eq!(
        compute_cartesian_path(c, &NEUTRAL, &[], &Default::default()),
        Err(PathError::NoWaypoints)
    );
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert_eq!(
        compute_cartesian_path(c, &NEUTRAL, &[nan], &Default::default()),
        Err(PathError::BadWaypoint(0))
    );
    let o = CartesianOptions {
        eef_step: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        compute_cartesian_path(c, &NEUTRAL, &[down_at(0.6, 0.3, 0.0)], &o),
        Err(PathError::BadOptions(_))
    ));
    let mut bad = NEUTRAL;
    bad[1] = 2.0;
    assert!(matches!(
        compute_cartesian_path(c, &bad, &[down_at(0.6, 0.3, 0.0)], &Default::default()),
        Err(PathError::BadStart(_))
    ));
}

#[test]
fn interpolation_counts_follow_moveit() {
    let X0 = Isometry3::identity();
    let steps = interpolate_waypoints(&X0, &[Isometry3::translation(0.105, 0.0, 0.0)], 0.01, 0.05);
    assert_eq!(steps.len(), 11);
    assert!((steps[0].translation.x - 0.105 / 11.0).abs() < 1e-15);
    let rot = Isometry3::rotation(Vector3::z() * 0.5);
    let steps = interpolate_waypoints(&X0, &[rot], 0.01, 0.05);
    assert_eq!(steps.len(), 10);
    assert!(
        (steps[4].rotation.angle() - 0.25).abs() < 1e-12,
        "slerp halfway"
    );
}

fn random_path(m: &BaxterModel) -> Vec<DVector<f64>> {
    let c = m.arm(Arm::Left);
    let q0 = start_down(m);
    compute_cartesian_path(
        c,
        &q0,
        &[down_at(0.65, 0.3, -0.15), down_at(0.55, 0.5, -0.1)],
        &Default::default(),
    )
    .unwrap()
    .joint_path
}

fn check_limits(m: &BaxterModel, path: &[DVector<f64>], opts: &TimingOptions) {
    let c = m.arm(Arm::Left);
    let t = time_parametrize(c, path, opts).unwrap();
    let vmax: Vec<f64> = c
        .velocity_limits()
        .iter()
        .map(|v| v * opts.velocity_scale)
        .collect();
    assert_eq!(t.joint_names, c.joint_names());
    assert_eq!(t.points[0].time_s, 0.0);
    assert_eq!(t.points[0].positions, path[0]);
    assert_eq!(t.points.last().unwrap().positions, *path.last().unwrap());
    assert!(
        t.points
            .last()
            .unwrap()
            .velocities
            .iter()
            .all(|v| *v == 0.0)
    );
    for w in t.points.windows(2) {
        let dt = w[1].time_s - w[0].time_s;
        assert!(dt > 0.0 && dt <= opts.sample_period_s + 1e-12);
        for j in 0..7 {
            assert!(
                w[0].velocities[j].abs() <= vmax[j] * (1.0 + 1e-12),
                "reported velocity"
            );
            let fd = (w[1].positions[j] - w[0].positions[j]) / dt;
            assert!(
                fd.abs() <= vmax[j] * (1.0 + 1e-9),
                "joint {j}: {fd} > {}",
                vmax[j]
            );
        }
    }
    // Finite-difference accelerations over the 100 Hz grid, corners included: within the limit.
    for w in t.points.windows(3) {
        let dt = w[1].time_s - w[0].time_s;
        if (w[2].time_s - w[1].time_s - dt).abs() > 1e-12 {
            continue;
        }
        for j in 0..7 {
            let a = (w[2].positions[j] - 2.0 * w[1].positions[j] + w[0].positions[j]) / (dt * dt);
            assert!(
                a.abs() <= opts.acceleration_limit * (1.0 + 1e-6),
                "joint {j} acceleration {a}"
            );
        }
    }
}

#[test]
fn sharp_corners_and_short_segments_stay_within_the_acceleration_limit() {
    // A zigzag of 1-5 mrad steps with 90-degree and reversing turns: several corners share
    // each 10 ms window, which the per-corner cap alone does not bound.
    let m = BaxterModel::new().unwrap();
    let mut path = Vec::new();
    let mut q = DVector::from_column_slice(&NEUTRAL);
    path.push(q.clone());
    for i in 0..60 {
        let step = 0.001 * (1 + i % 5) as f64;
        let j = i % 3;
        q[j] += if i % 2 == 0 { step } else { -0.5 * step };
        q[j + 3] += step;
        path.push(q.clone());
    }
    check_limits(&m, &path, &TimingOptions::default());
    check_limits(
        &m,
        &path,
        &TimingOptions {
            acceleration_limit: 0.3,
            ..Default::default()
        },
    );
    // A full reversal must stop at the turn: the path ends where it started, at rest in the middle.
    let a = DVector::from_column_slice(&NEUTRAL);
    let mut b = a.clone();
    b[0] += 0.3;
    let t = time_parametrize(
        m.arm(Arm::Left),
        &[a.clone(), b.clone(), a.clone()],
        &TimingOptions::default(),
    )
    .unwrap();
    check_limits(&m, &[a.clone(), b.clone(), a], &TimingOptions::default());
    let turn = t
        .points
        .iter()
        .min_by(|x, y| {
            (x.positions[0] - b[0])
                .abs()
                .total_cmp(&(y.positions[0] - b[0]).abs())
        })
        .unwrap();
    assert!((turn.positions[0] - b[0]).abs() < 1e-4);
    assert!(turn.velocities[0].abs() < 0.02, "{}", turn.velocities[0]);
}

#[test]
fn time_parametrisation_respects_velocity_and_acceleration_limits() {
    let m = BaxterModel::new().unwrap();
    let path = random_path(&m);
    check_limits(&m, &path, &TimingOptions::default());
    check_limits(
        &m,
        &path,
        &TimingOptions {
            velocity_scale: 0.3,
            acceleration_limit: 0.5,
            ..Default::default()
        },
    );
    // A single long joint move is velocity-bound in its middle: s0 across 2 rad at 1.5 rad/s.
    let c = m.arm(Arm::Left);
    let mut a = NEUTRAL;
    a[0] = -1.0;
    let mut b = NEUTRAL;
    b[0] = 1.0;
    let t = time_parametrize(
        c,
        &[a.to_vec().into(), b.to_vec().into()],
        &TimingOptions::default(),
    )
    .unwrap();
    // Trapezoid: 2/1.5 + 1.5/2 = 2.083 s.
    assert!(
        (t.duration_s() - (2.0 / 1.5 + 1.5 / 2.0)).abs() < 1e-9,
        "{}",
        t.duration_s()
    );
    let peak = t
        .points
        .iter()
        .map(|p| p.velocities[0].abs())
        .fold(0.0, f64::max);
    assert!((peak - 1.5).abs() < 1e-12);
    let mid = t.positions_at(t.duration_s() / 2.0).unwrap();
    assert!(mid[0].abs() < 1e-9);
    assert_eq!(t.positions_at(-1.0).unwrap()[0], -1.0);
    assert_eq!(t.positions_at(99.0).unwrap()[0], 1.0);
}

#[test]
fn timing_bad_inputs() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    assert_eq!(
        time_parametrize(c, &[], &Default::default()),
        Err(TimingError::EmptyPath)
    );
    let mut bad = NEUTRAL;
    bad[3] = 9.0;
    assert!(matches!(
        time_parametrize(
            c,
            &[NEUTRAL.to_vec().into(), bad.to_vec().into()],
            &Default::default()
        ),
        Err(TimingError::BadConfiguration { index: 1, .. })
    ));
    let o = TimingOptions {
        velocity_scale: 1.5,
        ..Default::default()
    };
    assert!(matches!(
        time_parametrize(c, &[NEUTRAL.to_vec().into()], &o),
        Err(TimingError::BadOptions(_))
    ));
    let one = time_parametrize(
        c,
        &[NEUTRAL.to_vec().into(), NEUTRAL.to_vec().into()],
        &Default::default(),
    )
    .unwrap();
    assert_eq!(one.points.len(), 1);
    assert_eq!(one.duration_s(), 0.0);
}

#[test]
fn capsule_distances() {
    let a = Capsule {
        a: Point3::new(0.0, 0.0, 0.0),
        b: Point3::new(1.0, 0.0, 0.0),
        radius: 0.1,
    };
    let b = Capsule {
        a: Point3::new(0.5, 0.5, -1.0),
        b: Point3::new(0.5, 0.5, 1.0),
        radius: 0.2,
    };
    assert!((a.distance(&b) - 0.2).abs() < 1e-12);
    let c = Capsule {
        a: Point3::new(2.0, 0.0, 0.0),
        b: Point3::new(3.0, 0.0, 0.0),
        radius: 0.1,
    };
    assert!((a.distance(&c) - 0.8).abs() < 1e-12, "collinear");
    let box_ = AabbObstacle::table(-0.2, 0.0, 1.0, -1.0, 1.0);
    let low = Capsule {
        a: Point3::new(0.5, 0.0, -0.1),
        b: Point3::new(0.5, 0.0, 0.5),
        radius: 0.05,
    };
    assert!((low.distance_to_box(&box_) - 0.05).abs() < 1e-9);
    let beside = Capsule {
        a: Point3::new(1.3, 0.0, -0.5),
        b: Point3::new(1.3, 0.0, 0.5),
        radius: 0.05,
    };
    assert!((beside.distance_to_box(&box_) - 0.25).abs() < 1e-9);
}

#[test]
fn collision_model_finds_table_and_self_contacts_with_time() {
    let m = BaxterModel::new().unwrap();
    let cm = CollisionModel::new(&m).unwrap();
    assert!(cm.checked_pairs().len() > 50);
    assert!(
        !cm.checked_pairs()
            .contains(&("left_upper_elbow", "left_lower_elbow"))
    );
    assert!(cm.checked_pairs().contains(&("left_hand", "right_hand")));
    cm.check_state(&NEUTRAL, &NEUTRAL).unwrap();
    // Table 0.1 m below the start pose: going down 0.15 m hits it.
    let cmt = cm
        .clone()
        .with_obstacle(AabbObstacle::table(-0.1, 0.3, 1.2, -1.0, 1.0));
    let c = m.arm(Arm::Left);
    let q0 = start_down(&m);
    let path =
        compute_cartesian_path(c, &q0, &[down_at(0.65, 0.3, -0.15)], &Default::default()).unwrap();
    let t = time_parametrize(c, &path.joint_path, &Default::default()).unwrap();
    match cmt.check_trajectory(Arm::Left, &t, &NEUTRAL) {
        Err(CollisionError::Trajectory {
            link_a,
            link_b,
            time_s,
            distance,
        }) => {
            assert_eq!(link_b, "table");
            assert!(
                link_a == "left_gripper" || link_a == "left_hand",
                "{link_a}"
            );
            assert!(time_s > 0.1 && time_s < t.duration_s(), "{time_s}");
            assert!(distance < 0.0);
        }
        r => panic!("expected a table collision, got {r:?}"),
    }
    cm.check_trajectory(Arm::Left, &t, &NEUTRAL).unwrap();
    // Both hands meet in front of the robot.
    let goal_l = c
        .ik(
            &baxter_driver::ik::IkGoal::Position(Point3::new(0.75, 0.0, 0.1)),
            &NEUTRAL,
            &Default::default(),
        )
        .unwrap();
    let cr = m.arm(Arm::Right);
    let goal_r = cr
        .ik(
            &baxter_driver::ik::IkGoal::Position(Point3::new(0.75, 0.0, 0.1)),
            &NEUTRAL,
            &Default::default(),
        )
        .unwrap();
    match cm.check_state(goal_l.q.as_slice(), goal_r.q.as_slice()) {
        Err(CollisionError::InContact {
            link_a,
            link_b,
            distance,
            ..
        }) => {
            assert!(
                link_a.starts_with("left_") && link_b.starts_with("right_"),
                "{link_a} {link_b}"
            );
            assert!(distance < 0.0);
        }
        r => panic!("expected a self collision, got {r:?}"),
    }
    let t = time_parametrize(
        c,
        &[NEUTRAL.to_vec().into(), goal_l.q.clone()],
        &Default::default(),
    )
    .unwrap();
    match cm.check_trajectory(Arm::Left, &t, goal_r.q.as_slice()) {
        Err(CollisionError::Trajectory { time_s, .. }) => {
            assert!(time_s > 0.0 && time_s <= t.duration_s())
        }
        r => panic!("expected a trajectory collision, got {r:?}"),
    }
    let mut wrong = t.clone();
    wrong.joint_names[0] = "x".into();
    assert!(matches!(
        cm.check_trajectory(Arm::Left, &wrong, &NEUTRAL),
        Err(CollisionError::WrongJoints { .. })
    ));
    assert!(matches!(
        cm.check_state(&NEUTRAL[..3], &NEUTRAL),
        Err(CollisionError::Kinematics(_))
    ));
    assert!(matches!(
        cm.clone().with_margin(-0.1),
        Err(CollisionError::BadMargin(_))
    ));
    assert!(matches!(
        cm.clone().with_margin(f64::NAN),
        Err(CollisionError::BadMargin(_))
    ));
    let strict = cm.clone().with_margin(5.0).unwrap();
    assert!(matches!(
        strict.check_state(&NEUTRAL, &NEUTRAL),
        Err(CollisionError::InContact { margin: 5.0, .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn segment_distance_matches_dense_sampling(
        p in proptest::array::uniform12(-1.0f64..1.0),
    ) {
        let (a1, b1) = (Point3::new(p[0], p[1], p[2]), Point3::new(p[3], p[4], p[5]));
        let (a2, b2) = (Point3::new(p[6], p[7], p[8]), Point3::new(p[9], p[10], p[11]));
        let d = segment_distance(&a1, &b1, &a2, &b2);
        let mut best = f64::INFINITY;
        let n = 200;
        for i in 0..=n {
            let x = a1 + (b1 - a1) * (i as f64 / n as f64);
            // Exact point–segment distance for the inner loop.
            let e = b2 - a2;
            let t = ((x - a2).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
            best = best.min((x - (a2 + e * t)).norm());
        }
        prop_assert!(d <= best + 1e-12);
        prop_assert!(best - d < 0.02, "{} vs sampled {}", d, best);
        // Symmetric and rigid-motion invariant.
        prop_assert!((segment_distance(&a2, &b2, &a1, &b1) - d).abs() < 1e-12);
        let X = Isometry3::new(Vector3::new(0.3, -0.2, 0.5), Vector3::new(0.4, 0.1, -0.7));
        prop_assert!((segment_distance(&(X * a1), &(X * b1), &(X * a2), &(X * b2)) - d).abs() < 1e-9);
    }

    #[test]
    fn timed_random_joint_paths_never_exceed_velocity_limits(
        pts in proptest::collection::vec(proptest::collection::vec(-1.0f64..1.0, 7), 2..6),
        scale in 0.1f64..=1.0,
    ) {
        let m = BaxterModel::new().unwrap();
        let c = m.arm(Arm::Left);
        let path: Vec<DVector<f64>> = pts
            .iter()
            .map(|p| {
                DVector::from_iterator(7, p.iter().zip(c.joints()).map(|(u, j)| {
                    let mid = 0.5 * (j.lower + j.upper);
                    mid + 0.5 * u * (j.upper - j.lower)
                }))
            })
            .collect();
        let t = time_parametrize(c, &path, &TimingOptions { velocity_scale: scale, ..Default::default() }).unwrap();
        let vmax = c.velocity_limits();
        for w in t.points.windows(2) {
            let dt = w[1].time_s - w[0].time_s;
            for j in 0..7 {
                prop_assert!(((w[1].positions[j] - w[0].positions[j]) / dt).abs() <= scale * vmax[j] * (1.0 + 1e-9));
                prop_assert!(w[0].velocities[j].abs() <= scale * vmax[j] * (1.0 + 1e-12));
            }
        }
        prop_assert_eq!(&t.points[0].positions, &path[0]);
        prop_assert_eq!(&t.points.last().unwrap().positions, path.last().unwrap());
    }
}
