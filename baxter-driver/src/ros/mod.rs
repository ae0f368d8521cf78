//! The real Baxter over ROS1 (feature `ros`), with roslibrust's native ROS1 client.
//!
//! - [`RosBaxter`] implements [`Robot`](crate::Robot) on Baxter's own topics
//!   ([`topics`]): POSITION_MODE `joint_command` streamed at 100 Hz with a latched
//!   `joint_command_timeout`, `set_speed_ratio`, `/robot/joint_states`, `endpoint_state`,
//!   `/robot/state`, `set_super_enable`/`set_super_stop`/`set_super_reset`, the grippers'
//!   command and state (acknowledged through `command_sender`/`command_sequence`) and the hand
//!   cameras' `image` and `camera_info`.
//! - Safety: nothing outside the joint limits is published ([`check_command`](crate::robot::check_command)
//!   runs first); a motion is refused on joint states older than
//!   [`RosOptions::max_state_age_s`] (0.1 s); streaming stops and the next call reports
//!   [`RobotError::EStop`](crate::RobotError::EStop) or [`RobotError::Fault`](crate::RobotError::Fault)
//!   when `/robot/state` shows a stop or an error, and
//!   [`RobotError::LostConnection`](crate::RobotError::LostConnection) when the states or the
//!   master go away (within [`RosOptions::connection_timeout_s`]); the connection is rebuilt
//!   when the master returns.
//! - [`serve_sim`] puts a [`SimBaxter`](crate::SimBaxter) behind the same interface (the
//!   `baxter-sim-node` binary), so the whole path runs over a real master without a robot.
//! - `/tf`: [`RosBaxter::lookup_transform`] reads the pose of any frame (a tagged object, say)
//!   in any other from the transforms on `/tf`, chained through the frame tree ([`tf`]); the
//!   stand-in publishes `base -> <object>` for the objects in its scene.
//! - [`msgs`]: the message types, generated at build time from the crate's `msg/` definitions;
//!   their md5 sums equal the robot's.
//!
//! ```no_run
//! use baxter_driver::ros::{RosBaxter, RosOptions};
//! use baxter_driver::{Arm, NEUTRAL, Robot};
//!
//! let mut robot = RosBaxter::connect(RosOptions::from_env())?; // ROS_MASTER_URI
//! robot.enable()?;
//! robot.move_to_joint_positions(Arm::Left, &NEUTRAL, 0.005, 10.0)?;
//! robot.gripper_calibrate(Arm::Left)?;
//! robot.gripper_close(Arm::Left)?;
//! # Ok::<(), baxter_driver::RobotError>(())
//! ```

mod baxter;
mod convert;
mod link;
mod master;
pub mod msgs;
mod options;
mod robot_impl;
mod sim_node;
mod stream;
pub mod tf;
/// Baxter's topic names, also without the `ros` feature as [`crate::topics`].
pub use crate::topics;

pub use baxter::RosBaxter;
pub use options::{GripperConfig, RosOptions, go_args};
pub use sim_node::{SimNodeOptions, run_sim, serve_sim};
