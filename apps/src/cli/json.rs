//! JSON shapes shared by the grasp commands. Field names are the stable interface.

use gripper_collision::{GripperParams, ParallelGripper};
use mesh_sampling::{MeshReport, MeshSurface};
use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

/// `[x, y, z]`.
pub fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// `[x, y, z]`.
pub fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A pose as its 4x4 homogeneous matrix, one inner array per row.
pub fn rows4(X: &Isometry3<f64>) -> [[f64; 4]; 4] {
    let m = X.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// What repair did to the mesh and what it could not fix: mesh-sampling's [`MeshReport`]
/// (its `serde` form, the bounding box as `bbox_min`/`bbox_max`) and the centre of mass used.
#[derive(Debug, Serialize)]
pub struct MeshReportJson {
    /// The repair report's fields, flattened into this record.
    #[serde(flatten)]
    pub report: MeshReport,
    /// Centre of mass used (m, frame O).
    pub center_of_mass: [f64; 3],
    /// `"solid"` (closed mesh) or `"surface"` (area-weighted centroid of an open mesh).
    pub center_of_mass_kind: &'static str,
}

impl MeshReportJson {
    /// The report of a loaded mesh.
    pub fn of(mesh: &MeshSurface) -> Self {
        let m = mesh.mass_properties();
        Self {
            report: *mesh.report(),
            center_of_mass: p3(&m.p_OC),
            center_of_mass_kind: match m.kind {
                mesh_sampling::CentreKind::Solid => "solid",
                _ => "surface",
            },
        }
    }
}

/// The gripper model: gripper-collision's [`GripperParams`] (every dimension in metres in its
/// grasp frame G) under a model name.
#[derive(Debug, Serialize)]
pub struct GripperJson {
    /// Model name.
    pub model: &'static str,
    /// The gripper's dimensions, flattened into this record.
    #[serde(flatten)]
    pub params: GripperParams,
}

impl GripperJson {
    /// Describes `g`; `widened` says the opening range was extended beyond Baxter's.
    pub fn of(g: &ParallelGripper, widened: bool) -> Self {
        Self {
            model: if widened {
                "baxter-electric-narrow-widened"
            } else {
                "baxter-electric-narrow"
            },
            params: *g.params(),
        }
    }
}
