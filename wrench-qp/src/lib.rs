//! The contact-force problem of grasp analysis.
//!
//! Given a grasp (contacts, friction model, wrench space; see [`friction_cone`]), find the
//! smallest contact forces that apply a target wrench `W` to the object:
//!
//! `min |alpha|^2` subject to `alpha_e >= 0` (every pyramid edge coefficient),
//! `|tau_i| <= gamma f_n,i` (soft-finger torsion) and `G alpha = W`.
//!
//! Grasp metrics solve the same grasp for 10 to 1,000 wrenches, so a [`Problem`] is built once
//! per grasp and solved many times. Two backends:
//!
//! - the dedicated solver ([`Problem::solve`]): a least-distance problem solved exactly by
//!   Lawson-Hanson NNLS on a null-space parametrisation, with an a-posteriori feasibility check;
//!   a couple of microseconds per wrench;
//! - [`ClarabelSolver`]: the same QP through Clarabel's interior-point method, and the exact
//!   circular friction cone as a second-order-cone program ([`FrictionCone::Circular`]).
//!
//! Infeasibility is an answer, not an error: [`Outcome::Infeasible`] carries a
//! [`Certificate`], either the part of `W` outside the column space of `G` or a separating
//! wrench direction (a Farkas certificate).
//!
//! # Example
//! ```
//! use friction_cone::{Contact, ContactModel, WrenchSpace};
//! use nalgebra::{Point3, Vector3, Vector6};
//! use wrench_qp::{Certificate, ClarabelSolver, FrictionCone, Outcome, Problem};
//!
//! let contacts = [
//!     Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?,
//!     Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x())?,
//! ];
//! let space = WrenchSpace::unscaled(Point3::origin())?;
//! let soft = Problem::from_contacts(&contacts, ContactModel::new(0.5, 8, 0.1)?, space)?;
//! let hard = Problem::from_contacts(&contacts, ContactModel::new(0.5, 8, 0.0)?, space)?;
//!
//! // A twist about the contact axis (x): soft fingers resist it, point contacts cannot.
//! let twist = Vector6::new(0.0, 0.0, 0.0, 0.01, 0.0, 0.0);
//! assert!(soft.solve(&twist)?.is_feasible());
//! match hard.solve(&twist)? {
//!     Outcome::Infeasible(i) => assert!(matches!(i.certificate, Certificate::OutsideRange { .. })),
//!     Outcome::Solved(_) => unreachable!("no torsion, no torque about the axis"),
//! }
//!
//! // Clarabel agrees, and can also use the exact circular cone.
//! let lift = Vector6::new(0.0, 0.0, 2.4525, 0.0, 0.0, 0.0);
//! let a = soft.solve(&lift)?.solution().unwrap().objective;
//! let b = ClarabelSolver::new(&soft, FrictionCone::Pyramid).solve(&lift)?.solution().unwrap().objective;
//! assert!((a - b).abs() < 1e-5 * a);
//! assert!(ClarabelSolver::new(&soft, FrictionCone::Circular).solve(&lift)?.is_feasible());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod clarabel_backend;
mod error;
mod nnls;
mod outcome;
mod problem;

pub use clarabel_backend::{ClarabelSolver, FrictionCone, Tolerance};
pub use error::QpError;
pub use outcome::{Certificate, Constraint, Infeasibility, Outcome, Solution};
pub use problem::{Problem, Workspace};
