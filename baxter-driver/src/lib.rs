//! Baxter's kinematics, motion and gripper, with a deterministic simulated Baxter.
//!
//! - [`description`]: the crate's own URDF of Baxter's two 7-joint arms ([`BAXTER_URDF`]),
//!   loaded with `urdf-rs` into a [`BaxterModel`]; any other URDF chain loads the same way
//!   through [`UrdfModel`].
//! - [`chain`]: forward kinematics to any link, the geometric Jacobian, manipulability.
//! - [`ik`]: damped-least-squares IK with joint limits, random restarts, seed, tolerance
//!   and time budget; [`protocol`] reruns TRAC-IK's published benchmark.
//! - [`cartesian`], [`trajectory`], [`collision`]: MoveIt-style Cartesian paths, 100 Hz
//!   time parametrisation within velocity/acceleration limits, capsule self-collision and
//!   table checks.
//! - [`robot`]: the [`Robot`] trait every backend implements; [`sim`]: [`SimBaxter`].
//! - `ros` (feature `ros`): `RosBaxter`, the real robot over ROS1, and a stand-in node that
//!   serves a [`SimBaxter`] on Baxter's topics.
//!
//! Frames follow monogram notation: `X_BE` is the pose of the gripper's endpoint frame E (the `*_gripper` link) in Baxter's
//! `base` frame B. Units are SI (m, rad, s); gripper positions are Baxter's percent.
//!
//! # Example: plan a straight-line approach and execute it on the simulated robot
//!
//! ```
//! use std::f64::consts::PI;
//! use baxter_driver::{Arm, BaxterModel, NEUTRAL, Robot, SimBaxter, SimConfig};
//! use baxter_driver::cartesian::{compute_cartesian_path, CartesianOptions};
//! use baxter_driver::ik::{IkGoal, IkOptions};
//! use baxter_driver::trajectory::{time_parametrize, TimingOptions};
//! use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
//!
//! let model = BaxterModel::new()?;
//! let left = model.arm(Arm::Left);
//! // Neutral pose: the left gripper is at about (0.636, 0.831, 0.195) m in base.
//! let X_BE = left.fk(&NEUTRAL)?;
//! assert!((X_BE.translation.x - 0.63588).abs() < 1e-5);
//!
//! // Gripper pointing down 10 cm above a point on the table, then straight down.
//! let down = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI);
//! let above = Isometry3::from_parts(Translation3::new(0.65, 0.35, -0.05), down);
//! let at = Isometry3::from_parts(Translation3::new(0.65, 0.35, -0.15), down);
//! let q_above = left.ik(&IkGoal::Pose(above), &NEUTRAL, &IkOptions::default())?.q;
//! let path = compute_cartesian_path(left, q_above.as_slice(), &[at], &CartesianOptions::default())?;
//! assert_eq!(path.fraction, 1.0);
//! let traj = time_parametrize(left, &path.joint_path, &TimingOptions::default())?;
//!
//! let mut sim = SimBaxter::new(SimConfig::default())?;
//! sim.enable()?;
//! sim.move_to_joint_positions(Arm::Left, q_above.as_slice(), 1e-4, 5.0)?;
//! sim.follow_trajectory(Arm::Left, &traj, 1e-4, 2.0)?;
//! let reached = sim.gripper_pose(Arm::Left);
//! assert!((reached.translation.vector - at.translation.vector).norm() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cartesian;
pub mod chain;
pub mod collision;
pub mod description;
pub mod error;
pub mod ik;
pub mod protocol;
pub mod robot;
#[cfg(feature = "ros")]
pub mod ros;
pub mod sim;
pub mod topics;
pub mod trajectory;
pub mod urdf_model;

pub use chain::{Chain, FrameId, JointInfo, JointKind};
pub use description::{Arm, BAXTER_URDF, BaxterModel, NEUTRAL};
pub use error::{IkError, KinematicsError, ModelError};
pub use ik::{IkGoal, IkOptions, IkSolution, IkSolver};
pub use robot::{GripperState, Image, JointState, Robot, RobotError};
pub use sim::{GripperModel, ObjectShape, SimBaxter, SimConfig, SimError, SimObject};
pub use urdf_model::UrdfModel;

/// The README's examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
