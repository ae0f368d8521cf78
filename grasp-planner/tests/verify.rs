//! [`plan_verified`] and [`verify`]: the planner's best grasps tried in grasp-sim and re-ranked
//! by the lower end of their success interval.

#![cfg(feature = "sim")]
#![allow(non_snake_case)]

use grasp_planner::{
    JudgeError, NoProgress, PlanConfig, PlanError, VerifyConfig, plan, plan_verified, sub_seed,
    verify,
};
use grasp_sim::{DecompositionParams, ObjectModel, Protocol, SimGrasp, simulate};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Vector3};

/// A 3 x 3 x 8 cm bar modelled leaning 40 degrees: the physical profile plans it lying down.
fn leaning_bar() -> MeshSurface {
    MeshSurface::from_raw(
        shapes::cuboid(Vector3::new(0.03, 0.03, 0.08)).unwrap(),
        &RepairOptions::default(),
    )
    .unwrap()
    .transformed(&Isometry3::rotation(Vector3::y() * 40f64.to_radians()))
}

fn cfg() -> PlanConfig {
    PlanConfig {
        pairs: 120,
        top: 3,
        ..PlanConfig::physical()
    }
}

fn vc() -> VerifyConfig {
    VerifyConfig {
        pool: 6,
        budget_s: 60.0,
        ..VerifyConfig::new(4)
    }
}

#[test]
fn the_best_grasps_are_ranked_by_their_trials() {
    let mesh = leaning_bar();
    let (result, verified) = plan_verified(&mesh, &cfg(), &NoProgress, &vc()).unwrap();
    assert_eq!(verified.len(), 3);
    assert_eq!(result.grasps.len(), 3);
    let bounds: Vec<f64> = verified.iter().map(|v| v.lower_bound().unwrap()).collect();
    assert!(bounds.windows(2).all(|w| w[0] >= w[1]), "{bounds:?}");

    // Each grasp's trials are grasp-sim's own on the bar lying at rest, seeded by its rank in
    // the planner's pool of 6.
    let pool = plan(&mesh, &PlanConfig { top: 6, ..cfg() }, &NoProgress).unwrap();
    let placed = mesh.transformed(&pool.X_TO);
    let object = ObjectModel::from_mesh_with_mass(
        &placed,
        grasp_sim::ColliderChoice::Auto,
        &DecompositionParams::default(),
        grasp_sim::MassSource::Auto,
    )
    .unwrap();
    let protocol = Protocol {
        trials: 4,
        object_mass: 0.25,
        ..Protocol::default()
    };
    for (v, g) in verified.iter().zip(&result.grasps) {
        assert_eq!(v.grasp.X_OG, g.X_OG);
        assert_eq!(pool.grasps[v.planned_rank].X_OG, g.X_OG);
        let grasp = SimGrasp::new(pool.X_TO * g.X_OG, g.candidate.width).unwrap();
        let again = simulate(
            &grasp,
            &object,
            &cfg().gripper,
            &protocol,
            sub_seed(cfg().seed, 2000 + v.planned_rank as u64),
        )
        .unwrap();
        let s = v.simulated.as_ref().unwrap();
        assert_eq!((s.successes, s.trials), (again.successes, again.trials));
        assert_eq!(s.wilson_95, again.wilson_95);
    }
    // The bar lies on its side and the top grasps hold.
    assert!(verified[0].simulated.as_ref().unwrap().successes >= 3);

    // Same seed, same answer.
    let (_, twice) = plan_verified(&mesh, &cfg(), &NoProgress, &vc()).unwrap();
    let ranks =
        |v: &[grasp_planner::VerifiedGrasp]| v.iter().map(|g| g.planned_rank).collect::<Vec<_>>();
    assert_eq!(ranks(&verified), ranks(&twice));
}

#[test]
fn no_budget_keeps_the_planners_order_and_bad_settings_are_refused() {
    let mesh = leaning_bar();
    let result = plan(&mesh, &cfg(), &NoProgress).unwrap();
    let none = verify(
        &mesh,
        &cfg(),
        &result,
        &VerifyConfig {
            budget_s: 0.0,
            ..vc()
        },
    )
    .unwrap();
    assert!(
        none.iter()
            .all(|v| v.simulated.is_none() && v.lower_bound().is_none())
    );
    assert_eq!(
        none.iter().map(|v| v.planned_rank).collect::<Vec<_>>(),
        (0..result.grasps.len()).collect::<Vec<_>>()
    );
    for bad in [
        VerifyConfig { trials: 0, ..vc() },
        VerifyConfig {
            budget_s: f64::NAN,
            ..vc()
        },
    ] {
        let e = verify(&mesh, &cfg(), &result, &bad).unwrap_err();
        assert!(
            matches!(
                e,
                JudgeError::Plan(PlanError::Invalid {
                    field: "verify",
                    ..
                })
            ),
            "{e}"
        );
    }
}
