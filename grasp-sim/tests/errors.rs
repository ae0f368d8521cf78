//! Bad input gets a typed error, never a panic.

mod common;

use common::{protocol, test_box, top_grasp};
use grasp_sim::{ColliderChoice, ObjectModel, SimError, SimGrasp, simulate};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RawMesh, RepairOptions};
use nalgebra::{Isometry3, Point3};

#[test]
fn widths_outside_the_gripper_are_refused() {
    let gripper = ParallelGripper::baxter();
    let wide = SimGrasp::new(Isometry3::identity(), 0.06).unwrap();
    let e = simulate(&wide, &test_box(), &gripper, &protocol(1), 0).unwrap_err();
    assert!(matches!(e, SimError::WidthOutOfRange { width, .. } if width == 0.06));
    assert!(e.to_string().contains("0.051666"), "{e}");
    let narrow = SimGrasp::new(Isometry3::identity(), 0.005).unwrap();
    assert!(simulate(&narrow, &test_box(), &gripper, &protocol(1), 0).is_err());
}

#[test]
fn bad_protocols_are_refused_before_any_trial() {
    let mut p = protocol(4);
    p.lift_height = -0.2;
    let e = simulate(
        &top_grasp(0.0, 0.0),
        &test_box(),
        &ParallelGripper::baxter(),
        &p,
        0,
    )
    .unwrap_err();
    assert_eq!(
        e,
        SimError::InvalidParameter {
            name: "lift_height",
            value: -0.2,
            expected: "positive and finite (m)"
        }
    );
    let mut p = protocol(4);
    p.engine.length_unit = 0.0;
    assert!(grasp_sim::settle(&test_box(), &p).is_err());
}

#[test]
fn open_meshes_have_no_mass_and_are_refused() {
    let raw = RawMesh::new(
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.01, 0.0, 0.0),
            Point3::new(0.0, 0.01, 0.0),
            Point3::new(0.0, 0.0, 0.01),
        ],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2]],
    );
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let e = ObjectModel::from_mesh(&mesh, ColliderChoice::Decomposition).unwrap_err();
    assert_eq!(e, SimError::OpenMesh { boundary_edges: 3 });
}

#[test]
fn non_finite_grasps_are_refused() {
    let mut X = Isometry3::identity();
    X.translation.x = f64::NAN;
    assert_eq!(
        SimGrasp::new(X, 0.03).unwrap_err(),
        SimError::NonFiniteGrasp { what: "X_OG" }
    );
    assert!(
        SimGrasp::from_contacts(
            Point3::origin(),
            Point3::new(0.0, 0.03, 0.0),
            nalgebra::Vector3::y()
        )
        .is_err(),
        "approach parallel to the closing axis"
    );
}
