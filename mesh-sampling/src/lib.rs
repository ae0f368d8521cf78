//! Object meshes for grasp planning: load, repair, query, and sample two-finger candidates.
//!
//! Real meshes are messy: inverted winding, duplicated vertices, holes, triangle soups, files in
//! inches. This crate turns any of them into a [`MeshSurface`] in the object frame O that
//! answers queries fast, and says in a [`MeshReport`] what it fixed and what it could not.
//!
//! - **Loading**: [`load_raw`], [`read_obj`] (via `tobj`: polygons, vertex colours, missing
//!   `.mtl`), [`read_stl`] (via `stl_io`: ASCII and binary), with an explicit unit
//!   [`LoadOptions::scale`]. Errors are typed, with line numbers for text formats.
//! - **Repair**: [`MeshSurface::from_raw`] welds vertices ([`weld_vertices`], tolerance
//!   relative to the bounding box), drops degenerate and duplicate triangles, orients
//!   consistently and flips meshes with negative signed volume.
//! - **Queries** (the crate's own compact BVH inside, nalgebra outside):
//!   [`MeshSurface::project_point`] (closest point, triangle, outward face or pseudo-normal),
//!   [`MeshSurface::cast_ray`], [`MeshSurface::contains_point`] (closed meshes only), mass
//!   properties; and friction-cone's [`Surface`](friction_cone::Surface) trait.
//! - **Sampling** (seeded): [`sample_vertices`], [`sample_surface`], the course's random
//!   pairs [`sample_pairs`], and the antipodal sampler [`sample_antipodal`].
//! - **Test shapes**: [`shapes`] builds closed boxes, cylinders, spheres, tori and a pawn.
//!
//! All lengths are metres, all points and vectors are in the object frame O.
//!
//! # Example
//! ```
//! use mesh_sampling::{
//!     sample_antipodal, shapes, AntipodalSampling, CandidateFilter, CentreKind, MeshSurface,
//!     RepairOptions,
//! };
//! use nalgebra::Point3;
//!
//! // A pawn as it often comes from a file: every triangle on its own, winding inverted.
//! let raw = shapes::pawn(0.15, 48)?.unwelded().flipped();
//! let pawn = MeshSurface::from_raw(raw, &RepairOptions::default())?;
//! let report = pawn.report();
//! assert!(report.flipped && report.closed);
//! assert_eq!(report.components, 1);
//! assert!(report.signed_volume > 0.0);
//! assert_eq!(pawn.mass_properties().kind, CentreKind::Solid);
//!
//! // Closest point and outward normal, e.g. to put a perturbed contact back on the surface.
//! let q = pawn.project_point(&Point3::new(0.1, 0.0, 0.004))?;
//! assert!(q.n_out_O.x > 0.9);
//!
//! // 100 antipodal candidates for a 1-4 cm gripper, at least 3 cm above the table (z = 0).
//! let settings = AntipodalSampling::new(CandidateFilter::new(0.01, 0.04), 0.5, 100);
//! let candidates = sample_antipodal(&pawn, &settings, 42)?;
//! assert_eq!(candidates.grasps.len(), 100);
//! for g in &candidates.grasps {
//!     assert!(g.satisfies_line_test(0.5)?);
//!     assert!(g.contacts.iter().all(|c| c.p_OS.z >= 0.03));
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod basis;
mod bvh;
mod candidates;
mod error;
mod load;
mod mesh_surface;
mod raw;
mod repair;
mod report;
mod rest;
mod sampling;
pub mod shapes;
mod topology;

pub use candidates::{
    AntipodalSampling, CandidateFilter, CandidateGrasp, Candidates, OppositeContact, PairSampling,
    Rejections, StopReason, sample_antipodal, sample_pairs,
};
pub use error::{MeshError, QueryError, SampleError, ShapeError};
pub use load::{LoadOptions, MeshFormat, load_raw, read_obj, read_stl};
pub use mesh_surface::{Feature, MeshSurface, Projection, RayHit};
pub use raw::RawMesh;
pub use repair::{RepairOptions, weld_vertices};
pub use report::{BoundingBox, CentreKind, MassProperties, MeshReport};
pub use rest::RestingPose;
pub use sampling::{SampleSite, SurfaceSample, sample_surface, sample_vertices};
