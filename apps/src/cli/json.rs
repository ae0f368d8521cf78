//! JSON shapes shared by the grasp commands. Field names are the stable interface.

use gripper_collision::ParallelGripper;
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

/// What repair did to the mesh and what it could not fix.
#[derive(Debug, Serialize)]
pub struct MeshReportJson {
    /// Vertices as read.
    pub input_vertices: usize,
    /// Triangles as read.
    pub input_triangles: usize,
    /// Vertices merged into others by welding.
    pub welded_vertices: usize,
    /// Vertices no triangle used.
    pub unreferenced_vertices: usize,
    /// Zero-area triangles removed.
    pub degenerate_triangles: usize,
    /// Duplicate triangles removed.
    pub duplicate_triangles: usize,
    /// Triangles whose winding was reversed to agree with their neighbours.
    pub reoriented_triangles: usize,
    /// Whether the whole mesh was flipped (negative signed volume).
    pub flipped: bool,
    /// Weld tolerance (m).
    pub weld_tolerance: f64,
    /// Vertices after repair.
    pub vertices: usize,
    /// Triangles after repair.
    pub triangles: usize,
    /// Edges after repair.
    pub edges: usize,
    /// Edges with one triangle.
    pub boundary_edges: usize,
    /// Edges with more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges whose triangles disagree on orientation.
    pub inconsistent_edges: usize,
    /// Connected components.
    pub components: usize,
    /// Whether the mesh bounds a volume.
    pub closed: bool,
    /// Signed volume (m^3).
    pub signed_volume: f64,
    /// Surface area (m^2).
    pub surface_area: f64,
    /// Bounding box minimum corner (m, frame O).
    pub bbox_min: [f64; 3],
    /// Bounding box maximum corner (m, frame O).
    pub bbox_max: [f64; 3],
    /// Centre of mass used (m, frame O).
    pub center_of_mass: [f64; 3],
    /// `"solid"` (closed mesh) or `"surface"` (area-weighted centroid of an open mesh).
    pub center_of_mass_kind: &'static str,
}

impl MeshReportJson {
    /// The report of a loaded mesh.
    pub fn of(mesh: &MeshSurface) -> Self {
        let r: &MeshReport = mesh.report();
        let m = mesh.mass_properties();
        Self {
            input_vertices: r.input_vertices,
            input_triangles: r.input_triangles,
            welded_vertices: r.welded_vertices,
            unreferenced_vertices: r.unreferenced_vertices,
            degenerate_triangles: r.degenerate_triangles,
            duplicate_triangles: r.duplicate_triangles,
            reoriented_triangles: r.reoriented_triangles,
            flipped: r.flipped,
            weld_tolerance: r.weld_tolerance,
            vertices: r.vertices,
            triangles: r.triangles,
            edges: r.edges,
            boundary_edges: r.boundary_edges,
            non_manifold_edges: r.non_manifold_edges,
            inconsistent_edges: r.inconsistent_edges,
            components: r.components,
            closed: r.closed,
            signed_volume: r.signed_volume,
            surface_area: r.surface_area,
            bbox_min: p3(&r.bounding_box.min),
            bbox_max: p3(&r.bounding_box.max),
            center_of_mass: p3(&m.p_OC),
            center_of_mass_kind: match m.kind {
                mesh_sampling::CentreKind::Solid => "solid",
                _ => "surface",
            },
        }
    }
}

/// The gripper model, every dimension in metres in its grasp frame G.
#[derive(Debug, Serialize)]
pub struct GripperJson {
    /// Model name.
    pub model: &'static str,
    /// Finger length along z_G (m).
    pub finger_length: f64,
    /// Finger width along x_G (m).
    pub finger_width: f64,
    /// Finger thickness along y_G (m).
    pub finger_thickness: f64,
    /// Palm box (x, y, z) in G (m).
    pub palm_size: [f64; 3],
    /// Fingertips to palm front face (m).
    pub palm_offset: f64,
    /// Smallest contact distance (m).
    pub opening_min: f64,
    /// Largest contact distance (m).
    pub opening_max: f64,
    /// Gap change closed to open (m).
    pub stroke: f64,
    /// Fingertip reach past the contacts (m).
    pub contact_depth: f64,
    /// Contact pad depth (m).
    pub pad_clearance: f64,
}

impl GripperJson {
    /// Describes `g`; `widened` says the opening range was extended beyond Baxter's.
    pub fn of(g: &ParallelGripper, widened: bool) -> Self {
        let p = g.params();
        Self {
            model: if widened {
                "baxter-electric-narrow-widened"
            } else {
                "baxter-electric-narrow"
            },
            finger_length: p.finger_length,
            finger_width: p.finger_width,
            finger_thickness: p.finger_thickness,
            palm_size: v3(&p.palm_size),
            palm_offset: p.palm_offset,
            opening_min: p.opening_min,
            opening_max: p.opening_max,
            stroke: p.stroke,
            contact_depth: p.contact_depth,
            pad_clearance: p.pad_clearance,
        }
    }
}
