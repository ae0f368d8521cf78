//! Contact models for grasp analysis.
//!
//! A finger touching an object at point P with inward normal n can push with any force inside
//! the Coulomb cone `|f_t| <= mu f_n` and, as a soft finger, twist with a torque
//! `|tau| <= gamma f_n` about n. This crate describes those sets so that solvers and metrics can
//! use them:
//!
//! - [`Contact`] and [`ContactFrame`]: the contact point, inward normal and a documented,
//!   reproducible tangent basis (which fixes the pyramid's rotation about n).
//! - [`ContactModel`]: the k-facet friction pyramid (inscribed or circumscribed), the optional
//!   normal generator and soft-finger torsion; [`CircularCone`]: the exact cone as a
//!   second-order-cone constraint.
//! - [`WrenchSpace`] and [`GraspMap`]: wrenches `[f; (p - c) x f / rho]` about the centre of
//!   mass c with an explicit characteristic length rho, and the 6 x m grasp map with a
//!   documented column layout.
//! - [`Surface`]: the projection query that metrics need from a mesh, implemented by mesh crates.
//!
//! All quantities are SI (m, N, N m) and expressed in the object frame O.
//!
//! # Example
//! Two fingers squeezing a 4 cm part along x:
//! ```
//! use friction_cone::{Column, Contact, ContactModel, GraspMap, WrenchSpace};
//! use nalgebra::{Point3, Vector3};
//!
//! let contacts = [
//!     Contact::new(Point3::new(0.02, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0))?,
//!     Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0))?,
//! ];
//! let model = ContactModel::new(0.5, 8, 0.1)?; // mu, k facets, gamma (m)
//! let space = WrenchSpace::new(Point3::origin(), 0.02)?; // torques about c, divided by rho
//! let g = GraspMap::new(&contacts, model, space)?;
//!
//! // 8 edges + 1 torsion column per contact.
//! assert_eq!(g.ncols(), 18);
//! // Every edge has unit normal component, so 1 N on edge 0 of contact 0 is 1 N of squeeze.
//! let mut alpha = vec![0.0; 18];
//! alpha[g.column_index(0, Column::Edge(0)).unwrap()] = 1.0;
//! assert_eq!(g.normal_force(&alpha, 0), 1.0);
//! assert!((g.contact_force_O(&alpha, 0).x + 1.0).abs() < 1e-15);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cone;
mod contact;
mod error;
mod surface;
mod wrench;

pub use cone::{CircularCone, ContactModel, PyramidFit};
pub use contact::{Contact, ContactFrame, UNIT_NORMAL_TOLERANCE};
pub use error::{ContactError, ModelError};
pub use surface::{Sphere, Surface, SurfaceError, SurfacePoint};
pub use wrench::{Column, GraspMap, WrenchSpace};

// The README's worked example is compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
