//! The physical sanity checks. Default runs use few trials (enough to separate the
//! cases); the `#[ignore]`d sweeps use 100 per case (`cargo test --release -- --ignored`).

mod common;

use common::{BOX_HEIGHT, BOX_WIDTH, cylinder, protocol, test_box, top_grasp};
use grasp_sim::{
    Actuation, ColliderChoice, FailureMode, Noise, Outcome, Protocol, TrialSummary, simulate,
};
use gripper_collision::ParallelGripper;

fn run(grasp: &grasp_sim::SimGrasp, object: &grasp_sim::ObjectModel, p: &Protocol) -> TrialSummary {
    simulate(grasp, object, &ParallelGripper::baxter(), p, 11).unwrap()
}

fn rate(s: &TrialSummary) -> f64 {
    s.success_rate().unwrap()
}

fn antipodal_box_holds(trials: usize) -> TrialSummary {
    let s = run(&top_grasp(0.0, 0.0), &test_box(), &protocol(trials));
    assert_eq!(s.invalid, 0);
    assert!(rate(&s) >= 0.9, "{s:?}");
    // The pads hold the box: it rose with the palm and barely moved between the fingers.
    for r in &s.records {
        assert!((r.rise - 0.2).abs() < 0.01, "{r:?}");
        assert!(
            r.finger_forces.iter().all(|&f| f > 20.0 && f < 40.0),
            "{r:?}"
        );
    }
    assert!(s.mean_slip.unwrap() < 0.002);
    s
}

#[test]
fn antipodal_grasp_across_a_box_holds() {
    antipodal_box_holds(12);
}

#[test]
#[ignore = "100-trial sweep; run with --release --ignored"]
fn antipodal_grasp_across_a_box_holds_sweep() {
    let s = antipodal_box_holds(100);
    println!(
        "antipodal: {} / {} {:?}",
        s.successes,
        s.valid(),
        s.wilson_95
    );
}

fn pitched_fails(trials: usize) -> TrialSummary {
    let s = run(
        &top_grasp(0.0, 40f64.to_radians()),
        &test_box(),
        &protocol(trials),
    );
    assert!(rate(&s) <= 0.1, "{s:?}");
    s
}

#[test]
fn grasp_pitched_40_degrees_off_the_normals_fails() {
    let s = pitched_fails(6);
    // Tilted 40 degrees, the open fingers run into the box's top edge on the way in.
    assert!(s.failure_modes.approach_collision >= 5, "{s:?}");
}

#[test]
#[ignore = "100-trial sweep; run with --release --ignored"]
fn grasp_pitched_40_degrees_off_the_normals_fails_sweep() {
    let s = pitched_fails(100);
    println!(
        "pitched: {} / {} {:?} {:?}",
        s.successes,
        s.valid(),
        s.wilson_95,
        s.failure_modes
    );
}

fn thin_pad_is_worse(trials: usize) -> (TrialSummary, TrialSummary) {
    let full = run(&top_grasp(0.0, 0.0), &test_box(), &protocol(trials));
    // Fingertips 2 mm below the top face: 2 mm of pad on the box.
    let thin = run(
        &top_grasp(BOX_HEIGHT / 2.0 - 0.002, 0.0),
        &test_box(),
        &protocol(trials),
    );
    assert!(rate(&thin) < rate(&full), "thin {thin:?} full {full:?}");
    assert!(thin.failure_modes.no_grip + thin.failure_modes.drop_during_lift > 0);
    (full, thin)
}

#[test]
fn two_millimetres_of_pad_hold_less_often_than_a_full_pad() {
    thin_pad_is_worse(12);
}

#[test]
#[ignore = "100-trial sweep; run with --release --ignored"]
fn two_millimetres_of_pad_hold_less_often_than_a_full_pad_sweep() {
    let (full, thin) = thin_pad_is_worse(100);
    println!(
        "full pad {} / {}; 2 mm pad {} / {} {:?}",
        full.successes,
        full.valid(),
        thin.successes,
        thin.valid(),
        thin.failure_modes
    );
}

fn slippery(grip_force: f64, trials: usize) -> TrialSummary {
    let p = Protocol {
        object_mass: 0.25,
        noise: Noise {
            friction_range: [0.1, 0.1],
            ..Noise::default()
        },
        actuation: Actuation {
            grip_force,
            ..Actuation::default()
        },
        trials,
        ..Protocol::default()
    };
    run(&top_grasp(0.0, 0.0), &test_box(), &p)
}

#[test]
fn a_heavy_box_with_friction_0_1_slips_where_coulomb_says_so() {
    // Two contacts carry at most 2 mu F: 2 N at 10 N grip, less than the 2.45 N weight.
    let s = slippery(10.0, 6);
    assert_eq!(s.successes, 0, "{s:?}");
    assert_eq!(s.failure_modes.drop_during_lift, 6);
    assert!(s.mean_slip.unwrap() > 0.04, "{s:?}");
    assert!(
        s.records
            .iter()
            .all(|r| r.outcome == Outcome::Failure(FailureMode::DropDuringLift))
    );
    // At Baxter's 30 N they carry 6 N against 2.45 N weight + 0.3 N of lift and shake.
    let s = slippery(30.0, 6);
    assert_eq!(s.successes, 6, "{s:?}");
}

#[test]
#[ignore = "100-trial sweep; run with --release --ignored"]
fn a_heavy_box_with_friction_0_1_slips_sweep() {
    for force in [10.0, 20.0, 30.0] {
        let s = slippery(force, 100);
        println!(
            "0.25 kg, mu 0.1, {force} N: {} / {} slip {:?} {:?}",
            s.successes,
            s.valid(),
            s.mean_slip,
            s.failure_modes
        );
    }
}

fn colliders_agree(z: f64, trials: usize) -> (TrialSummary, TrialSummary) {
    let grasp = top_grasp(z, 0.0);
    let p = protocol(trials);
    let d = run(&grasp, &cylinder(ColliderChoice::Decomposition), &p);
    let m = run(&grasp, &cylinder(ColliderChoice::Mesh), &p);
    let inside = |x: f64, (lo, hi): (f64, f64)| lo <= x && x <= hi;
    assert!(
        inside(rate(&d), m.wilson_95) && inside(rate(&m), d.wilson_95),
        "{d:?} {m:?}"
    );
    (d, m)
}

#[test]
fn decomposition_and_mesh_agree_on_a_convex_object() {
    // A full-pad grasp, and one 2 mm below the top face whose rate lies between 0 and 1.
    let (d, m) = colliders_agree(0.0, 6);
    assert_eq!((d.successes, m.successes), (6, 6));
    colliders_agree(BOX_HEIGHT / 2.0 - 0.002, 10);
}

#[test]
#[ignore = "100-trial sweep; run with --release --ignored"]
fn decomposition_and_mesh_agree_on_a_convex_object_sweep() {
    for z in [0.0, BOX_HEIGHT / 2.0 - 0.002] {
        let (d, m) = colliders_agree(z, 100);
        println!(
            "cylinder, contacts at z = {z}: decomposition {} / {} {:?}, mesh {} / {} {:?}",
            d.successes,
            d.valid(),
            d.wilson_95,
            m.successes,
            m.valid(),
            m.wilson_95
        );
    }
}

/// A box as wide along the closing axis (O's y) as the open jaws less `2 * gap`, and a noiseless
/// grasp across it, straight down or tilted by `tilt_deg` about the closing axis (so each
/// finger slides past its face at the same gap all the way down), in an engine whose
/// speculative contacts reach `prediction` (m).
fn passing(gap: f64, tilt_deg: f64, prediction: f64) -> TrialSummary {
    let gripper = ParallelGripper::baxter();
    let width = gripper.open_width() - 2.0 * gap;
    let object = grasp_sim::ObjectModel::primitive(grasp_sim::Primitive::Cuboid {
        size: nalgebra::Vector3::new(BOX_WIDTH, width, BOX_HEIGHT),
    })
    .unwrap();
    let tilt = nalgebra::UnitQuaternion::from_euler_angles(0.0, tilt_deg.to_radians(), 0.0);
    let X_OG = top_grasp(0.0, 0.0).X_OG() * tilt;
    let grasp = grasp_sim::SimGrasp::new(X_OG, width.min(gripper.open_width() - 1e-3)).unwrap();
    let mut p = Protocol {
        trials: 2,
        noise: Noise::none(0.5),
        ..Protocol::default()
    };
    p.engine.prediction_distance = prediction;
    run(&grasp, &object, &p)
}

#[test]
fn open_fingers_pass_a_face_a_millimetre_away_once_contacts_are_not_speculative() {
    // With speculative contacts only within 0.5 mm, a finger sliding down 0.75-2 mm from a
    // face does not abort the approach, and the grasp then holds.
    for gap in [0.00075, 0.001, 0.002] {
        for tilt in [0.0, 5.0] {
            let s = passing(gap, tilt, 0.0005);
            assert_eq!(s.successes, 2, "gap {gap} m, tilt {tilt} deg: {s:?}");
        }
    }
    // The default's 2 mm push the tilted fingers off a face 1 mm away (the documented limit).
    let s = passing(0.001, 5.0, Protocol::default().engine.prediction_distance);
    assert_eq!(s.failure_modes.approach_collision, 2, "{s:?}");
    // A face 1 mm inside the open jaws is in the way under both.
    for prediction in [0.0005, 0.002] {
        for tilt in [0.0, 5.0] {
            let s = passing(-0.001, tilt, prediction);
            assert!(
                s.records
                    .iter()
                    .all(|r| r.outcome == Outcome::Failure(FailureMode::ApproachCollision)),
                "tilt {tilt} deg, prediction {prediction} m: {s:?}"
            );
        }
    }
}
