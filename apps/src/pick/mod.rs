//! Pick-and-place execution: the course's sequence, planned before anything moves, executed on
//! any [`baxter_driver::Robot`] backend with verification and retries.
//!
//! - [`pose`]: the object's pose `X_BO` in Baxter's `base` frame B, from JSON or from a located
//!   cube.
//! - [`grasps`]: grasps `X_OG` from the planner's JSON or from a planning run.
//! - [`sequence`]: the course's waypoints (overhead, 20 cm behind the grasp along the approach,
//!   grasp, 20 cm up, 15 cm over in y, 20 cm down, 32 cm up), every distance a parameter.
//! - [`motion`]: IK, Cartesian segments, time parametrisation and collision checks for one
//!   grasp; a grasp whose sequence cannot be planned is rejected with a typed reason.
//! - [`execute`]: runs the plan on a robot, checks the gripper after closing (gripping, not
//!   missed, at a width consistent with the grasp), backs off and tries the next grasp, and
//!   stops the arm on any driver error.
//! - [`backend`]: `--backend sim|ros` (the simulation, a fault-injecting simulation, or
//!   `RosBaxter` with feature `ros`: connection and `/tf` look-ups).
//! - [`scene`]: an object mesh as a simulated object, its table; shared with `baxter-sim-node`.
//! - [`report`], [`svg`]: the JSON report and the picture of the arm's path.
//!
//! Frames: B is `base`, O the object, G the grasp/gripper frame (origin between the finger
//! pads, y the closing axis, z the approach from palm to fingertips), C a camera. `X_BG =
//! X_BO * X_OG`.

pub mod backend;
pub mod error;
pub mod execute;
pub mod grasps;
pub mod motion;
pub mod pose;
pub mod report;
pub mod run;
pub mod scene;
pub mod sequence;
pub mod svg;
