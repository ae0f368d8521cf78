//! Jaw closing, the hold check and the probability of force closure on generated meshes.

#![allow(non_snake_case)]

use grasp_planner::{
    HoldFailure, HoldModel, JawClosure, PlanError, PoseNoise, close_jaws, hold, pfc,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn cuboid(x: f64, y: f64, z: f64) -> MeshSurface {
    MeshSurface::from_raw(
        shapes::cuboid(Vector3::new(x, y, z)).unwrap(),
        &RepairOptions::default(),
    )
    .unwrap()
}

/// G at `p_OG` (m), closing along O's y, approaching along O's z, turned `yaw` about z.
fn pose(p_OG: Vector3<f64>, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(p_OG),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

fn gripper() -> ParallelGripper {
    ParallelGripper::baxter()
}

#[test]
fn jaws_find_the_faces_they_close_on_and_report_misses() {
    let cube = cuboid(0.03, 0.03, 0.03);
    let open = gripper().open_width();
    // G 5 mm towards +y of the cube's centre brings finger 1 (at -y) 5 mm nearer its face:
    // it travels 5 mm less, finger 2 5 mm more, and the width is the cube's.
    let (c, width) = close_jaws(&cube, &pose(Vector3::new(0.0, 0.005, 0.0), 0.0), &gripper())
        .unwrap()
        .closed()
        .unwrap();
    assert!((width - 0.03).abs() < 1e-9, "{width}");
    assert!((c[0].travel - (open / 2.0 - 0.015 - 0.005)).abs() < 1e-9);
    assert!((c[1].travel - (open / 2.0 - 0.015 + 0.005)).abs() < 1e-9);
    assert!((c[1].p_OC.y - 0.015).abs() < 1e-12 && c[1].n_out_O.y > 0.999);
    // The fingertips stop 2 cm short of the cube's bottom face: every ray passes under it.
    let above = close_jaws(
        &cube,
        &pose(Vector3::new(0.0, 0.0, -0.035), 0.0),
        &gripper(),
    );
    assert_eq!(above.unwrap(), JawClosure::Missed { jaw: 0 });
    // A 5 mm plate is thinner than the 1 cm closed gap: the jaws close without gripping.
    let plate = cuboid(0.03, 0.005, 0.03);
    let thin = close_jaws(&plate, &Isometry3::identity(), &gripper()).unwrap();
    assert!(matches!(thin, JawClosure::Missed { .. }), "{thin:?}");
    // A pose that is not a number is a typed error, not a panic.
    let nan = pose(Vector3::new(f64::NAN, 0.0, 0.0), 0.0);
    assert!(matches!(
        close_jaws(&cube, &nan, &gripper()),
        Err(PlanError::JawRay { jaw: 0, .. })
    ));
}

#[test]
fn a_grip_holds_inside_the_cone_and_near_the_centre_of_mass_only() {
    let cube = cuboid(0.03, 0.03, 0.03);
    let model = HoldModel::new(Point3::origin());
    // mu 0.5: the cone's half-angle is 26.6 degrees; turning the jaws about z leans the
    // contact line by the same angle from the faces' normals.
    let held = hold(
        &cube,
        &pose(Vector3::zeros(), 20f64.to_radians()),
        &gripper(),
        &model,
    )
    .unwrap()
    .unwrap();
    let expected = 0.5f64.atan() - 20f64.to_radians();
    assert!((held.cone_margin - expected).abs() < 1e-9, "{held:?}");
    assert!(
        held.torque_ratio < 1e-9,
        "the line passes through the centre of mass"
    );
    let slanted = hold(
        &cube,
        &pose(Vector3::zeros(), 30f64.to_radians()),
        &gripper(),
        &model,
    );
    assert!(matches!(
        slanted.unwrap(),
        Err(HoldFailure::OutsideCone { margin }) if margin < 0.0
    ));
    // A 20 cm bar held 8 cm from its middle: 0.25 kg x 9.81 x 0.08 m = 0.196 N m against
    // 2 x 2/3 x 0.5 x 30 N x 0.004 m = 0.08 N m of torsional friction.
    let bar = cuboid(0.2, 0.03, 0.03);
    let far = hold(
        &bar,
        &pose(Vector3::new(0.08, 0.0, 0.0), 0.0),
        &gripper(),
        &model,
    );
    let Err(HoldFailure::Weight {
        torque,
        torque_limit,
        ..
    }) = far.unwrap()
    else {
        panic!("a grip 8 cm from the centre of mass must drop the bar")
    };
    assert!((torque - 0.25 * 9.81 * 0.08).abs() < 1e-9, "{torque}");
    assert!((torque_limit - 0.08).abs() < 1e-12, "{torque_limit}");
    // 2 cm off: 0.049 N m, held at 61 % of the limit.
    let near = hold(
        &bar,
        &pose(Vector3::new(0.02, 0.0, 0.0), 0.0),
        &gripper(),
        &model,
    )
    .unwrap()
    .unwrap();
    assert!((near.torque_ratio - 0.25 * 9.81 * 0.02 / 0.08).abs() < 1e-9);
    let bad = HoldModel { mu: -0.1, ..model };
    assert!(matches!(
        hold(&cube, &Isometry3::identity(), &gripper(), &bad),
        Err(PlanError::Invalid {
            field: "hold.mu",
            ..
        })
    ));
}

#[test]
fn pfc_separates_a_safe_grip_from_a_marginal_one_and_is_seeded() {
    let bar = cuboid(0.2, 0.03, 0.03);
    let model = HoldModel::new(Point3::origin());
    let noise = PoseNoise::default();
    let run = |x: f64, seed| {
        pfc(
            &bar,
            &pose(Vector3::new(x, 0.0, 0.0), 0.0),
            &gripper(),
            &model,
            &noise,
            200,
            seed,
        )
        .unwrap()
    };
    let centre = run(0.0, 1);
    assert!(centre.probability() > 0.95, "{centre:?}");
    assert_eq!(run(0.0, 1), centre, "same seed, same draws");
    // 3 cm off the centre of mass the torque is 0.074 N m, just under the nominal 0.08:
    // friction drawn below its median already drops it, so about half the samples hold.
    let marginal = run(0.03, 1);
    assert!(
        marginal.probability() > 0.1 && marginal.probability() < 0.9,
        "{marginal:?}"
    );
    assert!(
        marginal.wilson_95.0 < marginal.probability()
            && marginal.probability() < marginal.wilson_95.1
    );
    assert!(
        marginal.wilson_95.1 < centre.wilson_95.0,
        "{marginal:?} vs {centre:?}"
    );
    // Without noise every sample is the nominal pose.
    let exact = PoseNoise {
        translation_m: 0.0,
        rotation_rad: 0.0,
        log_mu: 0.0,
    };
    let p = pfc(
        &bar,
        &pose(Vector3::new(0.05, 0.0, 0.0), 0.0),
        &gripper(),
        &model,
        &exact,
        10,
        0,
    )
    .unwrap();
    assert_eq!((p.successes, p.samples), (0, 10));
    for (noise, samples, field) in [
        (
            PoseNoise {
                translation_m: -1.0,
                ..exact
            },
            10,
            "noise.translation_m",
        ),
        (
            PoseNoise {
                log_mu: f64::NAN,
                ..exact
            },
            10,
            "noise.log_mu",
        ),
        (exact, 0, "samples"),
    ] {
        let e = pfc(
            &bar,
            &Isometry3::identity(),
            &gripper(),
            &model,
            &noise,
            samples,
            0,
        );
        assert!(
            matches!(e, Err(PlanError::Invalid { field: f, .. }) if f == field),
            "{e:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Moving the object and the gripper together moves the contacts with them and leaves the
    /// width and the outcome alone.
    #[test]
    fn jaw_contacts_move_with_the_object(
        t in prop::array::uniform3(-0.5f64..0.5),
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -3.0f64..3.0,
        dy in -0.008f64..0.008,
        yaw in -0.4f64..0.4,
    ) {
        let axis = Vector3::from(axis);
        prop_assume!(axis.norm() > 1e-3);
        let X_AO = Isometry3::from_parts(
            Translation3::from(Vector3::from(t)),
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle),
        );
        let box_O = cuboid(0.025, 0.035, 0.04);
        let box_A = box_O.transformed(&X_AO);
        let X_OG = pose(Vector3::new(0.0, dy, 0.005), yaw);
        let in_O = close_jaws(&box_O, &X_OG, &gripper()).unwrap();
        let in_A = close_jaws(&box_A, &(X_AO * X_OG), &gripper()).unwrap();
        match (in_O.closed(), in_A.closed()) {
            (Some((c_O, w_O)), Some((c_A, w_A))) => {
                prop_assert!((w_O - w_A).abs() < 1e-9, "{} vs {}", w_O, w_A);
                for (a, b) in c_O.iter().zip(&c_A) {
                    prop_assert!(((X_AO * a.p_OC) - b.p_OC).norm() < 1e-9);
                    prop_assert!(((X_AO * a.n_out_O.into_inner()) - b.n_out_O.into_inner()).norm() < 1e-9);
                }
            }
            (a, b) => prop_assert_eq!(a.is_some(), b.is_some()),
        }
    }
}
