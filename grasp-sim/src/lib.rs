//! Physics trials that tell whether a planned two-finger grasp actually holds.
//!
//! Grasp metrics score contacts; a robot either lifts the object or drops it. Without a
//! robot, this crate is the stand-in: it runs many seeded rapier3d-f64 trials of a grasp
//! with a parallel-jaw gripper (Baxter's by default, from `gripper-collision`) and reports a
//! success rate with its Wilson interval, how the failures happened, and how far the object
//! slipped, so that every metric can be judged against it (see [`spearman`]).
//!
//! # Model
//! - **Object** ([`ObjectModel`]): a closed mesh from `mesh-sampling` with a convex
//!   decomposition ([`ColliderChoice::Decomposition`], VHACD at resolution 64, fast, fills
//!   hollows: see [`DecompositionReport::volume_ratio`]) or the exact triangle mesh
//!   ([`ColliderChoice::Mesh`], 3-20x slower), or the first unless it fills more than
//!   [`AUTO_MAX_VOLUME_RATIO`] of the mesh's volume, then the second
//!   ([`ColliderChoice::Auto`], what a judge of grasps on hollow objects needs), or a
//!   [`Primitive`] for known shapes. Mass centre and inertia always come from the exact solid.
//! - **Gripper**: a kinematic palm with its own collider; two dynamic fingers on prismatic
//!   joints, each driven by a velocity motor limited to [`Actuation::grip_force`] (30 N)
//!   with a damping factor of 1e6, so the force limit is the real one; a spring-damper holds
//!   the fingers' midpoint on the palm (Baxter's fingers share a rack). Kinematic fingers
//!   would push with unlimited force, so they are not used.
//! - **Engine** ([`Engine`]): 480 Hz, 4 solver iterations, contacts at 1 kHz natural
//!   frequency (rapier's 30 Hz default lets 30 N fingers sink 2 cm into a box), length unit
//!   0.1 m to match the objects' scale. [`Protocol::half_step_rerun`] repeats every trial at
//!   half the step as a check of step-size sensitivity.
//!
//! # Protocol ([`Protocol`], every number a field)
//! Settle the object on the table once (table top z = 0 in the world frame W, gravity -z);
//! per trial, build a fresh world with seeded noise (contacts moved by sigma 5 mm in their
//! tangent plane, friction uniform in [0.4, 0.6]); approach with open jaws along the grasp's
//! approach axis from 10 cm out (a contact above 2 N aborts: [`FailureMode::ApproachCollision`]),
//! close for 1 s ([`FailureMode::NoGrip`] if a finger then carries 0.2 N or less), lift
//! 20 cm in 1 s with a minimum-jerk profile ([`FailureMode::DropDuringLift`]), shake at
//! +-10 cm/s, 2 Hz, 2 cycles along each world axis ([`FailureMode::DropDuringShake`]).
//! Success: the object rose at least 18 cm and both fingers carry more than 0.2 N. A trial
//! whose object exceeds 2 m/s or sinks 5 mm into the table is invalid, not failed.
//!
//! Trials run in parallel (rayon); trial `i` draws from its own ChaCha8 stream of the seed,
//! so a summary depends only on the inputs and the seed, not on the thread count.
//!
//! # Frames and units
//! Metres, kilograms, newtons, seconds. The grasp frame G follows `gripper-collision`:
//! origin at the contact midpoint, y the closing axis from contact 1 to contact 2, z the
//! approach from palm to fingertips; [`SimGrasp`] holds `X_OG` in the object frame O.
//!
//! # Example
//! A 3.5 cm box grasped across its faces at mid-height, from above:
//! ```
//! use grasp_sim::{Actuation, FailureMode, Noise, ObjectModel, Outcome, Primitive, Protocol, SimGrasp, simulate};
//! use gripper_collision::ParallelGripper;
//! use nalgebra::{Isometry3, Vector3};
//!
//! let object = ObjectModel::primitive(Primitive::Cuboid { size: Vector3::new(0.035, 0.035, 0.06) })?;
//! // G at the box centre, y across the box, z (approach) pointing down.
//! let X_OG = Isometry3::rotation(Vector3::new(std::f64::consts::PI, 0.0, 0.0));
//! let grasp = SimGrasp::new(X_OG, 0.035)?;
//! let protocol = Protocol { trials: 2, ..Protocol::default() };
//! let summary = simulate(&grasp, &object, &ParallelGripper::baxter(), &protocol, 7)?;
//! assert_eq!((summary.successes, summary.invalid), (2, 0));
//! assert!(summary.records.iter().all(|r| (r.rise - 0.2).abs() < 0.01));
//!
//! // A 0.25 kg box at friction 0.1 with a 10 N grip: two contacts carry 2 mu F = 2 N,
//! // less than its 2.45 N weight, so it slides out while lifting.
//! let weak = Protocol {
//!     object_mass: 0.25,
//!     noise: Noise { friction_range: [0.1, 0.1], ..Noise::default() },
//!     actuation: Actuation { grip_force: 10.0, ..Actuation::default() },
//!     ..protocol
//! };
//! let s = simulate(&grasp, &object, &ParallelGripper::baxter(), &weak, 7)?;
//! assert_eq!(s.failure_modes.drop_during_lift, 2);
//! assert!(s.records.iter().all(|r| r.outcome == Outcome::Failure(FailureMode::DropDuringLift)));
//! # Ok::<(), grasp_sim::SimError>(())
//! ```

mod convert;
mod error;
mod grasp;
mod object;
mod protocol;
mod stats;
mod summary;
mod trial;

pub use error::SimError;
pub use grasp::SimGrasp;
pub use object::{
    AUTO_MAX_VOLUME_RATIO, ColliderChoice, ColliderKind, DecompositionParams, DecompositionReport,
    MassSource, ObjectModel, Primitive,
};
pub use protocol::{Actuation, Engine, Noise, Protocol};
pub use stats::{RankCorrelation, average_precision, spearman, top_k_mean};
pub use summary::{
    FailureCounts, HalfStepCheck, InvalidCounts, TrialSummary, run_trial, settle, simulate,
};
pub use trial::{FailureMode, InvalidReason, Outcome, TrialRecord};
