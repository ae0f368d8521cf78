//! [`Placement::Rest`]: planning for the object where it comes to rest, grasps returned in O.

#![allow(non_snake_case)]

use grasp_planner::{
    NoProgress, Placement, PlanConfig, PlanError, Reach, RollFilter, plan, plan_with,
};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Vector3};

fn surface(raw: mesh_sampling::RawMesh) -> MeshSurface {
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

fn quick(placement: Placement) -> PlanConfig {
    PlanConfig {
        pairs: 120,
        placement,
        ..PlanConfig::physical()
    }
}

/// A 3 x 3 x 8 cm bar modelled leaning 40 degrees: far past its balance angle
/// (atan(1.5 / 4) = 20.6 degrees), so it falls onto a long side.
fn leaning_bar() -> MeshSurface {
    let bar = surface(shapes::cuboid(Vector3::new(0.03, 0.03, 0.08)).unwrap());
    bar.transformed(&Isometry3::rotation(Vector3::y() * 40f64.to_radians()))
}

#[test]
fn a_leaning_bar_is_planned_for_lying_on_its_side() {
    let mesh = leaning_bar();
    let cfg = quick(Placement::Rest);
    let result = plan(&mesh, &cfg, &NoProgress).unwrap();
    let rest = result
        .rest
        .as_ref()
        .expect("placement rest reports the resting pose");
    assert_eq!(rest.pivots, 1);
    // On its side: the mass centre 1.5 cm above the table, 1.5 cm inside the support's edges.
    assert!((rest.height - 0.015).abs() < 1e-9, "{}", rest.height);
    assert!((rest.margin - 0.015).abs() < 1e-9, "{}", rest.margin);
    assert_eq!(result.X_TO.rotation, rest.R_TO);
    assert!(!result.grasps.is_empty());

    // The same run as planning the turned mesh as modelled, grasps turned back into O.
    let turned = mesh.transformed(&result.X_TO);
    let direct = plan(&turned, &quick(Placement::AsModelled), &NoProgress).unwrap();
    assert!(direct.rest.is_none());
    assert_eq!(direct.X_TO, Isometry3::identity());
    assert_eq!(direct.grasps.len(), result.grasps.len());
    for (g, d) in result.grasps.iter().zip(&direct.grasps) {
        assert_eq!(g.score, d.score);
        assert_eq!(g.roll_index, d.roll_index);
        let X_TG = result.X_TO * g.X_OG;
        assert!((X_TG.to_homogeneous() - d.X_OG.to_homogeneous()).norm() < 1e-12);
        for (c, e) in g.candidate.contacts.iter().zip(&d.candidate.contacts) {
            assert!((result.X_TO * c.p_OS - e.p_OS).norm() < 1e-12);
            assert!(
                (result.X_TO.rotation * c.n_out_O.into_inner() - e.n_out_O.into_inner()).norm()
                    < 1e-12
            );
        }
        assert_eq!(g.rolls.len(), d.rolls.len());
        // On the table, every grasp keeps its contacts above the profile's height.
        for c in &d.candidate.contacts {
            assert!(c.p_OS.z - direct.table_z >= cfg.min_height - 1e-12);
        }
    }

    // As modelled, the leaning bar's grasps are a different set (it is planned leaning).
    let leaning = plan(&mesh, &quick(Placement::AsModelled), &NoProgress).unwrap();
    assert!(leaning.rest.is_none());
    assert_ne!(
        leaning.grasps.first().map(|g| g.X_OG),
        result.grasps.first().map(|g| g.X_OG)
    );
}

#[test]
fn an_object_at_rest_is_planned_as_modelled_bit_for_bit() {
    let pawn = surface(shapes::pawn(0.06, 48).unwrap());
    let at_rest = plan(&pawn, &quick(Placement::Rest), &NoProgress).unwrap();
    let modelled = plan(&pawn, &quick(Placement::AsModelled), &NoProgress).unwrap();
    assert_eq!(at_rest.rest.as_ref().unwrap().pivots, 0);
    assert_eq!(at_rest.X_TO, Isometry3::identity());
    assert_eq!(at_rest.grasps.len(), modelled.grasps.len());
    for (a, b) in at_rest.grasps.iter().zip(&modelled.grasps) {
        assert_eq!(a.X_OG, b.X_OG);
        assert_eq!(a.score, b.score);
        assert_eq!(a.candidate, b.candidate);
    }
}

struct Everything;

impl RollFilter for Everything {
    fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize> {
        (0..frames_O.len()).collect()
    }
    fn accept(&self, _: &Isometry3<f64>) -> bool {
        true
    }
}

#[test]
fn rest_is_refused_with_a_reach_check_and_a_flat_mesh_has_none() {
    let mesh = leaning_bar();
    let reach = Reach::new(&Everything);
    let e = plan_with(&mesh, &quick(Placement::Rest), &NoProgress, Some(&reach)).unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::Invalid {
                field: "placement",
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.field(), Some("placement"));
    // A single square sheet: its centre lies on every plane that supports it.
    let sheet = surface(mesh_sampling::RawMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [0.05, 0.0, 0.0],
            [0.05, 0.05, 0.0],
            [0.0, 0.05, 0.0],
        ]
        .into_iter()
        .map(nalgebra::Point3::from)
        .collect(),
        vec![[0, 1, 2], [0, 2, 3]],
    ));
    let e = plan(&sheet, &quick(Placement::Rest), &NoProgress).unwrap_err();
    assert!(matches!(e, PlanError::Rest(_)), "{e}");
    assert_eq!(e.field(), Some("placement"));
}

#[test]
fn a_planned_grasp_moves_with_the_object_and_back() {
    let mesh = leaning_bar();
    let result = plan(&mesh, &quick(Placement::AsModelled), &NoProgress).unwrap();
    let g = &result.grasps[0];
    let X_AO = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
    let moved = g.transformed(&X_AO);
    assert!((moved.X_OG.to_homogeneous() - (X_AO * g.X_OG).to_homogeneous()).norm() < 1e-12);
    assert_eq!(moved.candidate.width, g.candidate.width);
    assert_eq!(moved.score, g.score);
    let back = moved.transformed(&X_AO.inverse());
    assert!((back.X_OG.to_homogeneous() - g.X_OG.to_homogeneous()).norm() < 1e-12);
    for (r, s) in back.rolls.iter().zip(&g.rolls) {
        assert_eq!(r.index, s.index);
        assert!((r.X_OG.to_homogeneous() - s.X_OG.to_homogeneous()).norm() < 1e-12);
    }
    for (c, d) in back.candidate.contacts.iter().zip(&g.candidate.contacts) {
        assert!((c.p_OS - d.p_OS).norm() < 1e-12);
    }
}
