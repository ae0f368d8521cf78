//! Inverse kinematics: round trips, TRAC-IK's protocol (small), typed failures.

#![allow(non_snake_case)]

use std::time::Duration;

use baxter_driver::chain::pose_distance;
use baxter_driver::description::{Arm, BaxterModel, NEUTRAL};
use baxter_driver::error::IkError;
use baxter_driver::ik::{IkGoal, IkOptions, IkSolver};
use baxter_driver::protocol::run_ik_protocol;
use nalgebra::{Isometry3, Point3};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Deterministic budget for tests that compare runs: iterations, not wall-clock time.
fn deterministic() -> IkOptions {
    IkOptions {
        time_budget: Duration::from_secs(10),
        max_iterations: 20_000,
        ..IkOptions::default()
    }
}

#[test]
fn trac_ik_protocol_200_poses_per_arm() {
    let m = BaxterModel::new().unwrap();
    for arm in Arm::BOTH {
        // Generous wall-clock budget: the default test profile and a loaded machine are
        // slower than the release benchmark (which uses the 5 ms budget).
        let opts = IkOptions {
            time_budget: Duration::from_millis(50),
            ..IkOptions::default()
        };
        let r = run_ik_protocol(m.arm(arm), 200, 7, &opts);
        assert_eq!(r.poses, 200);
        assert!(r.successes >= 199, "{arm:?}: {r:?}");
        assert!(
            r.mean_iterations > 1.0 && r.mean_iterations < 2_000.0,
            "{r:?}"
        );
        assert!(r.median_time_s <= r.max_time_s && r.mean_time_s > 0.0);
        assert!(r.success_rate() >= 0.995);
    }
}

#[test]
fn solutions_reach_the_pose_within_tolerance_and_limits() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut solver = IkSolver::new(c);
    for _ in 0..100 {
        let q: Vec<f64> = c
            .joints()
            .iter()
            .map(|j| rng.random_range(j.lower..=j.upper))
            .collect();
        let X = c.fk(&q).unwrap();
        let s = solver
            .solve(&IkGoal::Pose(X), &c.mid_range(), &deterministic())
            .unwrap();
        c.check_limits(s.q.as_slice()).unwrap();
        let (dp, dr) = pose_distance(&c.fk(s.q.as_slice()).unwrap(), &X);
        assert!(
            (dp * dp + dr * dr).sqrt() <= 1e-5 * (1.0 + 1e-9),
            "{dp} {dr}"
        );
        assert!(s.residual <= 1e-5);
    }
}

#[test]
fn position_only_ik() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Right);
    let p = Point3::new(0.7, -0.4, 0.1);
    let s = c
        .ik(&IkGoal::Position(p), &NEUTRAL, &deterministic())
        .unwrap();
    let got = c.fk(s.q.as_slice()).unwrap().translation.vector;
    assert!((got - p.coords).norm() <= 1e-5);
}

#[test]
fn unreachable_pose_reports_best_residual() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let far = Isometry3::translation(3.0, 0.0, 0.0);
    let opts = IkOptions {
        max_iterations: 3_000,
        ..deterministic()
    };
    match c.ik(&IkGoal::Pose(far), &NEUTRAL, &opts) {
        Err(IkError::Unreachable { best_residual }) => {
            // Baxter's reach is about 1.1 m from the shoulder at (0.06, 0.26, 0.4).
            assert!(
                best_residual > 1.5 && best_residual < 3.5,
                "{best_residual}"
            );
        }
        r => panic!("expected Unreachable, got {r:?}"),
    }
    // A zero time budget still runs the attempt from the seed, and nothing more.
    let opts = IkOptions {
        time_budget: Duration::ZERO,
        ..IkOptions::default()
    };
    let mut solver = IkSolver::new(c);
    assert!(matches!(
        solver.solve(&IkGoal::Pose(far), &NEUTRAL, &opts),
        Err(IkError::Unreachable { .. })
    ));
    let near = c.fk(&[0.05, -0.5, 0.05, 0.8, 0.05, 1.2, 0.05]).unwrap();
    let s = solver.solve(&IkGoal::Pose(near), &NEUTRAL, &opts).unwrap();
    assert_eq!(s.restarts, 0);
    assert!(s.iterations <= opts.iterations_per_attempt);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let X = c.fk(&NEUTRAL).unwrap();
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert_eq!(
        c.ik(&IkGoal::Pose(nan), &NEUTRAL, &IkOptions::default()),
        Err(IkError::BadTarget)
    );
    assert_eq!(
        c.ik(
            &IkGoal::Position(Point3::new(0.0, f64::INFINITY, 0.0)),
            &NEUTRAL,
            &IkOptions::default()
        ),
        Err(IkError::BadTarget)
    );
    let mut seed = NEUTRAL;
    seed[3] = -1.0;
    assert!(matches!(
        c.ik(&IkGoal::Pose(X), &seed, &IkOptions::default()),
        Err(IkError::BadSeed(_))
    ));
    assert!(matches!(
        c.ik(&IkGoal::Pose(X), &NEUTRAL[..6], &IkOptions::default()),
        Err(IkError::BadSeed(_))
    ));
    let o = IkOptions {
        tolerance: 0.0,
        ..IkOptions::default()
    };
    assert!(matches!(
        c.ik(&IkGoal::Pose(X), &NEUTRAL, &o),
        Err(IkError::BadOptions(_))
    ));
    let o = IkOptions {
        max_solutions: 0,
        ..IkOptions::default()
    };
    assert!(matches!(
        c.ik(&IkGoal::Pose(X), &NEUTRAL, &o),
        Err(IkError::BadOptions(_))
    ));
    // Already at the goal: zero iterations, the seed itself.
    let s = c
        .ik(&IkGoal::Pose(X), &NEUTRAL, &IkOptions::default())
        .unwrap();
    assert_eq!(s.iterations, 0);
    assert_eq!(s.q.as_slice(), &NEUTRAL[..]);
}

#[test]
fn more_solutions_only_bring_the_answer_closer_to_the_seed() {
    let m = BaxterModel::new().unwrap();
    let c = m.arm(Arm::Left);
    let X = c.fk(&[1.0, -1.2, 2.0, 2.0, -2.0, 1.5, 2.5]).unwrap();
    let seed = NEUTRAL;
    let dist = |q: &nalgebra::DVector<f64>| {
        q.iter()
            .zip(&seed)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let one = c.ik(&IkGoal::Pose(X), &seed, &deterministic()).unwrap();
    let many = c
        .ik(
            &IkGoal::Pose(X),
            &seed,
            &IkOptions {
                max_solutions: 8,
                ..deterministic()
            },
        )
        .unwrap();
    assert!(dist(&many.q) <= dist(&one.q) + 1e-12);
    assert!(many.restarts >= 7, "{}", many.restarts);
    // Same seed, same answer.
    let again = c
        .ik(
            &IkGoal::Pose(X),
            &seed,
            &IkOptions {
                max_solutions: 8,
                ..deterministic()
            },
        )
        .unwrap();
    assert_eq!(again, many);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn round_trip_from_a_nearby_seed_stays_close(
        // Away from the limits and from the elbow (e1 = 0) and wrist (w1 = 0) singularities,
        // where damped least squares converges only linearly.
        q in BaxterModel::new().unwrap().arm(Arm::Right).joints().iter().enumerate().map(|(i, j)| match i {
            3 => 0.4..=(j.upper - 0.1),
            5 => 0.4..=(j.upper - 0.1),
            _ => (j.lower + 0.1)..=(j.upper - 0.1),
        }).collect::<Vec<_>>(),
        d in proptest::collection::vec(-0.05f64..0.05, 7),
    ) {
        let m = BaxterModel::new().unwrap();
        let c = m.arm(Arm::Right);
        let X = c.fk(&q).unwrap();
        let seed: Vec<f64> = q.iter().zip(&d).map(|(a, b)| a + b).collect();
        let s = c.ik(&IkGoal::Pose(X), &seed, &deterministic()).unwrap();
        let (dp, dr) = pose_distance(&c.fk(s.q.as_slice()).unwrap(), &X);
        prop_assert!(dp <= 1e-5 && dr <= 1e-5);
        prop_assert_eq!(s.restarts, 0);
        // Damped least squares from 0.05 rad away lands near the original configuration.
        let dq = s.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        prop_assert!(dq < 0.3, "{}", dq);
    }
}

/// The full TRAC-IK protocol (10,000 poses per arm, 5 ms budget): run it with
/// `cargo test --release -p baxter-driver --test ik -- --ignored` on an idle machine
/// (wall-clock budgets make the success rate sensitive to CPU contention).
#[test]
#[ignore = "10,000-pose protocol: run in release on an idle machine"]
fn trac_ik_protocol_10000_poses() {
    let m = BaxterModel::new().unwrap();
    for arm in Arm::BOTH {
        let r = run_ik_protocol(m.arm(arm), 10_000, 2024, &IkOptions::default());
        println!(
            "{arm:?}: {:.2} % success, mean {:.4} ms, median {:.4} ms, max {:.3} ms",
            100.0 * r.success_rate(),
            1e3 * r.mean_time_s,
            1e3 * r.median_time_s,
            1e3 * r.max_time_s
        );
        assert!(r.success_rate() >= 0.999, "{arm:?}: {r:?}");
        assert!(r.mean_time_s <= 0.15e-3, "{arm:?}: {r:?}");
    }
}
