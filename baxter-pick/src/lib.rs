//! Pick and place on any Baxter backend ([`baxter_driver::Robot`]: the simulation or the robot
//! over ROS1): the course's waypoint sequence, planned before anything moves, executed with
//! gripper verification and retries.
//!
//! A pick is three steps, each its own part of the crate:
//! 1. **Where is the object?** An [`ObjectPoseSource`] gives `X_BO`: a [`KnownPose`], a cube
//!    located in an image ([`CubeInImage`]) or in the arm's [`HandCamera`], or a [`TfFrame`]
//!    read from the robot's transform tree.
//! 2. **Which grasps?** [`plan_grasps`] runs [`grasp_planner`] with the arm's whole sequence
//!    as part of feasibility ([`ReachCheck`]: IK within the joint limits at every waypoint,
//!    complete collision-free Cartesian segments, the arm clear of the table), so the grasps
//!    it returns are ones the arm can execute. Or take grasps as given ([`GraspSource`]).
//! 3. **Execute.** [`pick_on`] plans each grasp's sequence ([`MotionPlanner`]), runs the first
//!    executable one, checks the gripper after closing (holding, at the grasp's width), backs
//!    off and tries the next grasp, and stops the arm on any driver error.
//!
//! [`pick`] is steps 2 and 3 together, the entry point `baxter-grasp pick` and `demo` share.
//! [`pick_in_sim`] and [`pick_and_relocate`] add where the object ended ([`PickReport`]), on
//! a simulation built with [`sim_with_object`] or on a robot; [`each_grasp_alone`] tries every
//! grasp in a fresh simulation. [`demo::DemoScene::run`] is the whole demo: a pawn and a cube
//! located, planned and picked on the simulated Baxter.
//!
//! ```
//! use baxter_driver::{Arm, Robot, SimBaxter, SimConfig, SimObject};
//! use baxter_pick::{GraspSource, KnownPose, ObjectPoseSource, PickSetup, pick};
//! use grasp_planner::{PlanConfig, Sampler, gripper_for, robust_force_closure};
//! use mesh_sampling::{MeshSurface, RepairOptions, shapes};
//! use nalgebra::{Isometry3, Vector3};
//!
//! // A 3 cm x 3 cm x 6 cm box standing on the table, O at its centre.
//! let size = Vector3::new(0.03, 0.03, 0.06);
//! let mesh = MeshSurface::from_raw(shapes::cuboid(size)?, &RepairOptions::default())?;
//! let located = KnownPose { X_BO: Isometry3::translation(0.7, 0.3, -0.17) }.locate(None, &mesh)?;
//! assert!((located.table_z + 0.2).abs() < 1e-12); // the box rests on the table
//!
//! let mut sim = SimBaxter::new(SimConfig { table_top_z: located.table_z, ..SimConfig::default() })?;
//! sim.add_object(SimObject::cuboid("box", size, located.X_BO))?;
//! sim.enable()?;
//!
//! // Plan on the box with the arm's reach check, then pick it and place it 15 cm over in y.
//! let mut config = PlanConfig::course(robust_force_closure());
//! config.sampler = Sampler::Antipodal;
//! config.min_height = 0.01;
//! let setup = PickSetup::new(Arm::Left, located.table_z);
//! let grasps = GraspSource::Plan { config: Box::new(config), reach_check: true };
//! let outcome = pick(&mut sim, &mesh, &located.X_BO, &setup, &grasps)?;
//! let run = outcome.run.expect("grasps were planned");
//! assert!(run.result.is_ok(), "{:?}", run.result);
//! let moved = sim.objects()[0].X_BO.translation.vector - located.X_BO.translation.vector;
//! assert!((moved - Vector3::new(0.0, 0.15, 0.0)).norm() < 0.01, "{moved}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Frames: B is Baxter's `base`, O the object, G the planner's grasp frame (origin at the
//! contacts' midpoint, y the closing axis, z the approach from palm to fingertips), E the
//! gripper's endpoint (the finger pads' centre, what IK and FK place: `X_BE = X_BO X_OG X_GE`,
//! `X_GE` the tool offset back along z), C a camera. Where a camera's pose is a world pose
//! (cube-vision's `X_WC`), the world W is B.
//!
//! Feature `testing`: `testing::FaultySim`, a simulation that presses its e-stop at a chosen
//! time, for testing the safe stop of code built on this crate.

pub mod demo;
mod error;
mod execute;
mod grasps;
mod motion;
mod pick;
mod pose;
mod pose_source;
mod reach;
mod scene;
mod sequence;
mod session;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
mod vision;

pub use error::{PickError, Rejection, summarize};
pub use execute::{
    ExecParams, ExecutionLog, GripperEvent, VerifyParams, WaypointRecord, execute_pick,
};
pub use grasps::{PickGrasp, from_plan};
pub use motion::{
    GraspMotion, MotionOptions, MotionPlanner, Segment, default_overhead, pointing_down,
};
pub use pick::{GraspSource, PickOutcome, PickRun, PickSetup, pick, pick_on, sim_gripper};
pub use pose::{PoseError, pose_from_position_quaternion, rigid_from_row_major};
pub use pose_source::{
    CubeInImage, HandCamera, KnownPose, LocatedObject, ObjectPoseSource, PoseOrigin, TfFrame,
};
pub use reach::{PickPlan, ReachCheck, plan_grasps};
pub use scene::{ArmScene, lowest_z_B, sim_object, table_obstacle};
pub use sequence::{PlaceTarget, SequenceParams, WAYPOINTS};
pub use session::{
    GraspTrial, PickFailure, PickReport, Placement, Simulated, each_grasp_alone, pick_and_relocate,
    pick_in_sim, sim_with_object,
};
pub use vision::{LocatedCube, cube_pose, locate_cube, vision_input};

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
