//! Grasp quality metrics on top of [`friction_cone`] and [`wrench_qp`].
//!
//! Every metric scores a [`ContactGrasp`] (contacts in the object frame O, a [`ContactModel`] and
//! a [`WrenchSpace`] `w = [f; (p - c) x f / rho]` with an explicit `rho`, reported back by every
//! result):
//!
//! - force closure three ways: [`force_closure_line`] (Nguyen's two-contact line test),
//!   [`force_closure_span`] (the generators positively span R^6) and [`force_closure_qp`]
//!   (the course's QP for `+-e_i`); [`min_friction`] in closed form;
//! - gravity: [`gravity_resistance`] (course `1 / (1 + J)`) and [`gravity_margin`] (an LP with a
//!   per-contact force limit);
//! - Ferrari-Canny: [`ferrari_canny_sampled`] (course, random unit wrenches) and the exact
//!   [`epsilon_l1`] / [`epsilon_linf`] through a pure-Rust 6-D [`ConvexHull6`] (the
//!   L-infinity hull of two contacts through their Cayley polytope in R^7, the same Quickhull);
//! - [`robust_force_closure`] under contact perturbations projected onto a [`Surface`];
//! - [`Metric`] / [`GraspMetric`]: any of them by name.
//!
//! The soft-finger generators are `[f_j; ((p - c) x f_j + s gamma n) / rho]`, `s = +-1`
//! ([`friction_cone::GraspMap::wrench_generators`]), each with unit normal force.
//!
//! # Example
//! ```
//! use friction_cone::{Contact, ContactModel, Sphere, WrenchSpace};
//! use grasp_metrics::{ContactGrasp, EpsilonStatus, GraspMetric, Metric, epsilon_l1, force_closure_line};
//! use nalgebra::{Point3, Vector3};
//!
//! // Two fingers squeezing a 2 cm-radius ball along x; rho = the ball's radius.
//! let ball = Sphere::new(Point3::origin(), 0.02).unwrap();
//! let contacts = [
//!     Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?,
//!     Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x())?,
//! ];
//! let model = ContactModel::new(0.5, 8, 0.1)?;
//! let grasp = ContactGrasp::with_surface_rho(&contacts, model, Point3::origin(), &ball)?;
//! assert_eq!(grasp.rho(), 0.02);
//!
//! assert!(force_closure_line(&grasp)?.closure);
//! let eps = epsilon_l1(&grasp)?;
//! assert_eq!(eps.status, EpsilonStatus::ForceClosure);
//! assert!(eps.epsilon > 0.0 && eps.epsilon < 1.0);
//!
//! // The planner picks metrics by name.
//! let robust = Metric::from_name("robust_force_closure")?;
//! let score = robust.score(&grasp, Some(&ball))?;
//! assert!((0.0..=1.0).contains(&score));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cayley;
mod closure;
mod epsilon;
mod error;
mod grasp;
mod gravity;
mod hull;
mod lp;
mod metric;
mod robust;
mod sampled;

pub use closure::{
    LineTest, MinFriction, QpClosure, RANK_TOLERANCE, SPAN_LP_TOLERANCE, SpanCertificate, SpanTest,
    force_closure_line, force_closure_qp, force_closure_span, line_test_contacts, min_friction,
    min_friction_contacts,
};
pub use epsilon::{
    Epsilon, EpsilonStatus, MAX_MINKOWSKI_POINTS, epsilon_l1, epsilon_linf, epsilon_linf_with,
    epsilon_of_points,
};
pub use error::MetricError;
pub use grasp::{COINCIDENT_TOLERANCE, ContactGrasp};
pub use gravity::{
    DEFAULT_F_MAX, Gravity, GravityMargin, GravityResistance, gravity_margin, gravity_resistance,
};
pub use hull::{AFFINE_TOLERANCE, COPLANAR_TOLERANCE, ConvexHull6, HullFacet};
pub use metric::{GraspMetric, Metric};
pub use robust::{
    ClosureTest, RobustForceClosure, RobustParams, StopRule, Z_95, robust_force_closure,
    wilson_interval,
};
pub use sampled::{
    SampledFerrariCanny, SampledParams, WrenchSampling, ferrari_canny_sampled, sample_unit_wrenches,
};

pub use friction_cone::{Contact, ContactModel, Surface, WrenchSpace};

// The README's worked example is compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
