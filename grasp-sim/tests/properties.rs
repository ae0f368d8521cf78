//! Invariants: rigid motion of the object frame, and the statistics' laws.

use grasp_metrics::{Z_95, wilson_interval};
use grasp_sim::{
    ColliderChoice, Noise, ObjectModel, Outcome, Protocol, SimGrasp, run_trial, settle, spearman,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// One noise-free trial of a grasp across a 3.5 x 3.5 x 6 cm box mesh whose frame O is moved
/// by `X_AO` (the mesh and the grasp move together, so the physical scene is the same up to
/// a turn about the vertical).
fn deterministic_trial(X_AO: &Isometry3<f64>, z: f64) -> grasp_sim::TrialRecord {
    let raw = shapes::cuboid(Vector3::new(0.035, 0.035, 0.06))
        .unwrap()
        .transformed(X_AO);
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let object = ObjectModel::from_mesh(&mesh, ColliderChoice::Mesh).unwrap();
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let grasp = SimGrasp::new(
        Isometry3::from_parts(Translation3::new(0.0, 0.0, z), down),
        0.035,
    )
    .unwrap()
    .transformed(X_AO);
    let protocol = Protocol {
        noise: Noise::none(0.5),
        ..Protocol::default()
    };
    let X_WO = settle(&object, &protocol).unwrap();
    run_trial(
        &grasp,
        &object,
        &ParallelGripper::baxter(),
        &protocol,
        &X_WO,
        0,
        0,
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn turning_and_moving_the_object_frame_keeps_the_outcome(
        yaw in -3.1f64..3.1,
        x in -0.5f64..0.5,
        y in -0.5f64..0.5,
        z in -0.5f64..0.5,
        height in prop::sample::select(vec![0.0, 0.028]),
    ) {
        let reference = deterministic_trial(&Isometry3::identity(), height);
        let X_AO = Isometry3::new(Vector3::new(x, y, z), Vector3::new(0.0, 0.0, yaw));
        let moved = deterministic_trial(&X_AO, height);
        prop_assert_eq!(moved.outcome, reference.outcome);
        prop_assert!((moved.rise - reference.rise).abs() < 2e-3, "{:?} {:?}", moved, reference);
        if reference.outcome == Outcome::Success {
            for i in 0..2 {
                prop_assert!((moved.finger_forces[i] - reference.finger_forces[i]).abs() < 3.0);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn wilson_interval_contains_the_rate_and_narrows(s in 0usize..200, extra in 0usize..200) {
        // The success rates' intervals are grasp-metrics' Wilson interval at Z_95.
        let wilson_95 = |s, n| wilson_interval(s, n, Z_95);
        let n = s + extra;
        let (lo, hi) = wilson_95(s, n);
        prop_assert!(0.0 <= lo && lo <= hi && hi <= 1.0);
        if n > 0 {
            let p = s as f64 / n as f64;
            prop_assert!(lo <= p + 1e-12 && p <= hi + 1e-12);
            // Four times the trials at the same rate: a narrower interval.
            let (lo4, hi4) = wilson_95(4 * s, 4 * n);
            prop_assert!(hi4 - lo4 < hi - lo);
        }
    }

    #[test]
    fn spearman_ignores_monotone_maps_and_flips_with_order(
        pairs in prop::collection::vec((-1e3f64..1e3, -1e3f64..1e3), 5..40),
    ) {
        let (a, b): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
        let Ok(c) = spearman(&a, &b) else { return Ok(()) };
        let squashed: Vec<f64> = a.iter().map(|v| (v / 100.0).tanh() * 5.0 + 1.0).collect();
        let c2 = spearman(&squashed, &b).unwrap();
        prop_assert!((c.rho - c2.rho).abs() < 1e-12);
        let negated: Vec<f64> = a.iter().map(|v| -v).collect();
        prop_assert!((spearman(&negated, &b).unwrap().rho + c.rho).abs() < 1e-12);
        prop_assert!(c.ci_95.0 <= c.rho && c.rho <= c.ci_95.1);
        prop_assert!((spearman(&b, &a).unwrap().rho - c.rho).abs() < 1e-12);
    }
}
