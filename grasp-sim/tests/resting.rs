//! Two methods, one answer: the physics engine lets an object put down as modelled settle on
//! the table ([`settle`]), and mesh-sampling's quasi-static walk predicts where it comes to rest
//! ([`MeshSurface::resting_pose`]). They agree on the face it ends on.

use grasp_sim::{ColliderChoice, ObjectModel, Protocol, settle};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Vector3};

/// The angle (degrees) between the down direction the walk predicts, turned by the settled pose,
/// and the world's down: 0 when the engine ended on the predicted face.
fn disagreement(mesh: &MeshSurface) -> (f64, usize) {
    let object = ObjectModel::from_mesh(mesh, ColliderChoice::Mesh).unwrap();
    let rest = mesh.resting_pose(&object.p_OC(), &-Vector3::z()).unwrap();
    let X_WO = settle(&object, &Protocol::default()).unwrap();
    let angle = (X_WO.rotation * rest.down_O.into_inner())
        .angle(&-Vector3::z())
        .to_degrees();
    (angle, rest.pivots)
}

fn tilted(size: Vector3<f64>, deg: f64) -> MeshSurface {
    let raw = shapes::cuboid(size).unwrap();
    MeshSurface::from_raw(raw, &RepairOptions::default())
        .unwrap()
        .transformed(&Isometry3::rotation(Vector3::y() * deg.to_radians()))
}

#[test]
fn physics_settles_on_the_face_the_walk_predicts() {
    // A 2 x 2 x 8 cm bar balances at atan(1 / 4) = 14 degrees: below it rocks back onto its
    // end, past it falls onto its side.
    let bar = Vector3::new(0.02, 0.02, 0.08);
    for (deg, pivots) in [(0.0, 0), (8.0, 1), (25.0, 1), (60.0, 1)] {
        let (angle, p) = disagreement(&tilted(bar, deg));
        assert_eq!(p, pivots, "{deg} degrees");
        assert!(
            angle < 3.0,
            "{deg} degrees: the engine ended {angle} degrees off"
        );
    }
    // An L of two boxes standing on its short leg's end, its mass over the long leg: it tips
    // over onto the long leg's side.
    let long = shapes::cuboid(Vector3::new(0.08, 0.02, 0.02)).unwrap();
    let mut leg = shapes::cuboid(Vector3::new(0.02, 0.02, 0.04)).unwrap();
    for p in &mut leg.positions {
        *p += Vector3::new(-0.03, 0.0, -0.03);
    }
    let n = long.positions.len() as u32;
    let mut l = long;
    l.positions.extend(leg.positions);
    l.triangles
        .extend(leg.triangles.iter().map(|t| [t[0] + n, t[1] + n, t[2] + n]));
    let l = MeshSurface::from_raw(l, &RepairOptions::default()).unwrap();
    let (angle, pivots) = disagreement(&l);
    assert!(pivots >= 1);
    assert!(angle < 3.0, "the L: the engine ended {angle} degrees off");
}
