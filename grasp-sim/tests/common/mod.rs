//! Scenes shared by the integration tests: boxes and a cylinder built here, no fixture files.
#![allow(dead_code)]

use grasp_sim::{ColliderChoice, ObjectModel, Primitive, Protocol, SimGrasp};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Width across the test box (m).
pub const BOX_WIDTH: f64 = 0.035;
/// Height of the test box (m).
pub const BOX_HEIGHT: f64 = 0.06;

/// A 3.5 cm wide, 6 cm tall box (centred at O's origin).
pub fn test_box() -> ObjectModel {
    ObjectModel::primitive(Primitive::Cuboid {
        size: Vector3::new(BOX_WIDTH, BOX_WIDTH, BOX_HEIGHT),
    })
    .unwrap()
}

/// Grasp frame with its closing axis along O's y, approaching straight down, at height `z`
/// (m, frame O), rolled by `pitch` (rad) about G's x axis.
pub fn top_grasp(z: f64, pitch: f64) -> SimGrasp {
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let X_OG = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, z),
        down * UnitQuaternion::from_euler_angles(pitch, 0.0, 0.0),
    );
    SimGrasp::new(X_OG, BOX_WIDTH / pitch.cos()).unwrap()
}

/// A 1.75 cm radius, 6 cm tall convex cylinder mesh (32-gon), both colliders.
pub fn cylinder(choice: ColliderChoice) -> ObjectModel {
    let mesh = MeshSurface::from_raw(
        shapes::cylinder(BOX_WIDTH / 2.0, BOX_HEIGHT, 32).unwrap(),
        &RepairOptions::default(),
    )
    .unwrap();
    ObjectModel::from_mesh(&mesh, choice).unwrap()
}

/// The default protocol with `trials` trials.
pub fn protocol(trials: usize) -> Protocol {
    Protocol {
        trials,
        ..Protocol::default()
    }
}
