//! Bad input gets a typed error, never a panic.

mod common;

use common::{protocol, test_box, top_grasp};
use grasp_sim::{
    ColliderChoice, DecompositionParams, MassSource, ObjectModel, SimError, SimGrasp, simulate,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RawMesh, RepairOptions, shapes};
use nalgebra::{Isometry3, Point3, Vector3};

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
    let mut p = protocol(4);
    p.engine.prediction_distance = f64::NAN;
    assert!(matches!(
        grasp_sim::settle(&test_box(), &p),
        Err(SimError::InvalidParameter {
            name: "engine.prediction_distance",
            ..
        })
    ));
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
fn an_open_mesh_takes_its_mass_from_the_convex_hull() {
    // A 4 x 2 x 1 cm box without its top face: open, so it has no solid of its own.
    let closed = shapes::cuboid(Vector3::new(0.04, 0.02, 0.01)).unwrap();
    let mut open = closed.clone();
    open.triangles.retain(|t| {
        !t.iter()
            .all(|&i| (closed.positions[i as usize].z - 0.005).abs() < 1e-12)
    });
    assert_eq!(open.triangles.len(), closed.triangles.len() - 2);
    let mesh = MeshSurface::from_raw(open, &RepairOptions::default()).unwrap();
    assert!(matches!(
        ObjectModel::from_mesh(&mesh, ColliderChoice::Mesh),
        Err(SimError::OpenMesh { .. })
    ));
    let params = DecompositionParams::default();
    let hull = ObjectModel::from_mesh_with_mass(
        &mesh,
        ColliderChoice::Mesh,
        &params,
        MassSource::ConvexHull,
    )
    .unwrap();
    assert!(
        (hull.volume() - 0.04 * 0.02 * 0.01).abs() < 1e-12,
        "{}",
        hull.volume()
    );
    assert!(hull.p_OC().coords.norm() < 1e-12, "{}", hull.p_OC());
    // A uniform box's inertia about its centre: m (b^2 + c^2) / 12 about x.
    let I = hull.inertia(0.25);
    assert!((I[(0, 0)] - 0.25 * (0.02f64.powi(2) + 0.01f64.powi(2)) / 12.0).abs() < 1e-12);
    assert!((I[(2, 2)] - 0.25 * (0.04f64.powi(2) + 0.02f64.powi(2)) / 12.0).abs() < 1e-12);
    // The same as the closed box's own mass model.
    let solid = MeshSurface::from_raw(closed, &RepairOptions::default()).unwrap();
    let own = ObjectModel::from_mesh(&solid, ColliderChoice::Mesh).unwrap();
    assert!((own.inertia(0.25) - I).norm() < 1e-12);
    // Auto takes the hull for the open box and the mesh for the closed one, and says so.
    let auto = |m: &MeshSurface| {
        ObjectModel::from_mesh_with_mass(m, ColliderChoice::Mesh, &params, MassSource::Auto)
            .unwrap()
    };
    let (open_auto, closed_auto) = (auto(&mesh), auto(&solid));
    assert_eq!(open_auto.mass_source(), MassSource::ConvexHull);
    assert_eq!(open_auto.volume(), hull.volume());
    assert_eq!(closed_auto.mass_source(), MassSource::Mesh);
    assert_eq!(own.mass_source(), MassSource::Mesh);
    assert_eq!(hull.mass_source(), MassSource::ConvexHull);
    assert_eq!(
        [MassSource::Mesh, MassSource::ConvexHull, MassSource::Auto].map(MassSource::name),
        ["mesh", "hull", "auto"]
    );
}

#[test]
fn a_flat_mesh_has_no_hull_volume() {
    let raw = RawMesh::new(
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.01, 0.0, 0.0),
            Point3::new(0.0, 0.01, 0.0),
            Point3::new(0.01, 0.01, 0.0),
        ],
        vec![[0, 1, 2], [1, 3, 2]],
    );
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let e = ObjectModel::from_mesh_with_mass(
        &mesh,
        ColliderChoice::Mesh,
        &DecompositionParams::default(),
        MassSource::ConvexHull,
    )
    .unwrap_err();
    assert!(matches!(e, SimError::FlatHull { .. }), "{e}");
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
