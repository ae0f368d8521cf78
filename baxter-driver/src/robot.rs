//! The [`Robot`] trait: what a Baxter backend (simulated or real over ROS1) offers.
//!
//! Semantics follow Baxter's own interface so a ROS1 backend maps one-to-one:
//! joint commands are POSITION_MODE targets that the backend keeps streaming (at 100 Hz on
//! the robot) until the next command; [`Robot::wait`] lets time pass while it does so;
//! gripper positions are Baxter's 0 (closed) … 100 (open) percent.

use nalgebra::{DVector, Isometry3};
use thiserror::Error;

use crate::description::{Arm, BaxterModel};
use crate::trajectory::JointTrajectory;

/// Everything a robot call can fail with.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The robot (or this arm) is not enabled.
    #[error("robot is not enabled; expected enable() before {what}")]
    NotEnabled {
        /// The refused operation.
        what: String,
    },
    /// A joint command outside the joint's limits (nothing was sent).
    #[error(
        "joint `{joint}` command {value} rad is outside [{lower}, {upper}]; nothing was commanded"
    )]
    LimitViolation {
        /// Joint name.
        joint: String,
        /// Commanded value (rad).
        value: f64,
        /// Lower limit (rad).
        lower: f64,
        /// Upper limit (rad).
        upper: f64,
    },
    /// Something did not happen in time.
    #[error("timed out after {waited_s:.3} s waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// Time waited (s).
        waited_s: f64,
    },
    /// The connection to the robot (ROS master or robot) is gone.
    #[error("lost connection to the robot: {detail}")]
    LostConnection {
        /// What was observed.
        detail: String,
    },
    /// The robot is e-stopped; reset it before commanding.
    #[error("robot is e-stopped; expected a reset before commanding")]
    EStop,
    /// The robot reports an error state.
    #[error("robot fault: {0}")]
    Fault(String),
    /// The gripper must be calibrated before position commands.
    #[error("{arm:?} gripper is not calibrated; expected gripper_calibrate() first")]
    GripperNotCalibrated {
        /// Which gripper.
        arm: Arm,
    },
    /// A malformed command (wrong length, NaN, bad trajectory).
    #[error("invalid command: {0}")]
    InvalidCommand(String),
    /// The backend does not offer this (e.g. a camera the simulation does not render).
    #[error("not available on this robot: {0}")]
    Unsupported(String),
}

/// Joint states of one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    /// Joint names (`left_s0` … `left_w2`).
    pub names: Vec<String>,
    /// Positions (rad).
    pub positions: DVector<f64>,
    /// Velocities (rad/s).
    pub velocities: DVector<f64>,
    /// Efforts (N·m); zeros where the backend does not measure them.
    pub efforts: DVector<f64>,
    /// Time stamp of the measurement (s, backend clock).
    pub stamp_s: f64,
}

/// State of one electric parallel gripper (Baxter's EndEffectorState fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperState {
    /// Opening, 0 (closed) … 100 (open) percent of the stroke.
    pub position_percent: f64,
    /// Grip force, percent of the gripper's maximum force.
    pub force_percent: f64,
    /// Holding an object between the fingers.
    pub gripping: bool,
    /// The last close ended without an object.
    pub missed: bool,
    /// The fingers are moving.
    pub moving: bool,
    /// Calibrated (position commands allowed).
    pub calibrated: bool,
}

/// Pixel layout of an [`Image`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ImageEncoding {
    /// 3 bytes per pixel, red green blue.
    Rgb8,
    /// 4 bytes per pixel, blue green red alpha (Baxter's hand cameras).
    Bgra8,
    /// 1 byte per pixel.
    Mono8,
}

impl ImageEncoding {
    /// Bytes per pixel.
    pub fn bytes_per_pixel(self) -> usize {
        match self {
            ImageEncoding::Rgb8 => 3,
            ImageEncoding::Bgra8 => 4,
            ImageEncoding::Mono8 => 1,
        }
    }
}

/// Pinhole intrinsics (pixels), principal point from the top-left pixel's corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraIntrinsics {
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels).
    pub cx: f64,
    /// Principal point y (pixels).
    pub cy: f64,
}

/// A camera image with what is needed to use it geometrically.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// Pixel layout.
    pub encoding: ImageEncoding,
    /// Row-major pixels, `width * height * bytes_per_pixel` bytes, no padding.
    pub data: Vec<u8>,
    /// Intrinsics of the camera (optical frame: x right, y down, z forward).
    pub intrinsics: CameraIntrinsics,
    /// Pose of the optical frame C in `base` at exposure, `X_BC`.
    #[allow(non_snake_case)]
    pub X_BC: Isometry3<f64>,
    /// Time stamp (s, backend clock).
    pub stamp_s: f64,
}

/// A Baxter backend. Every call can fail with a typed [`RobotError`].
pub trait Robot {
    /// The kinematic model the backend checks commands against.
    fn model(&self) -> &BaxterModel;

    /// Enables the motors.
    fn enable(&mut self) -> Result<(), RobotError>;

    /// Disables the motors (the arms stop where they are).
    fn disable(&mut self) -> Result<(), RobotError>;

    /// Whether the motors are enabled.
    fn is_enabled(&mut self) -> Result<bool, RobotError>;

    /// Current joint states of an arm.
    fn joint_state(&mut self, arm: Arm) -> Result<JointState, RobotError>;

    /// Commands joint positions (rad, s0 … w2) in POSITION_MODE; the target is held (streamed)
    /// until the next command. A target outside the limits is refused and nothing moves.
    fn command_joint_positions(&mut self, arm: Arm, q: &[f64]) -> Result<(), RobotError>;

    /// Lets `duration_s` seconds pass while the current commands stay in force.
    fn wait(&mut self, duration_s: f64) -> Result<(), RobotError>;

    /// The backend's clock (s): virtual time for a simulation, time since start otherwise.
    fn time_s(&self) -> f64;

    /// Stops both arms where they are (the command becomes the current position) and the grippers.
    fn stop(&mut self) -> Result<(), RobotError>;

    /// Calibrates a gripper (required once before position commands).
    fn gripper_calibrate(&mut self, arm: Arm) -> Result<(), RobotError>;

    /// Commands the gripper opening, 0 (closed) … 100 (open) percent.
    fn gripper_set_position(&mut self, arm: Arm, percent: f64) -> Result<(), RobotError>;

    /// Gripper state.
    fn gripper_state(&mut self, arm: Arm) -> Result<GripperState, RobotError>;

    /// The arm's hand camera image, where the backend has one.
    fn camera_image(&mut self, arm: Arm) -> Result<Image, RobotError>;

    /// The pose of frame `source` in frame `target`, `X_TS`, from the robot's transform tree
    /// (ROS1's `/tf` on the robot), waiting at most `timeout_s` for a fresh one.
    ///
    /// # Errors
    /// [`RobotError::Unsupported`] on a backend without a transform tree (the default, and the
    /// simulation: its objects are where the caller put them);
    /// [`RobotError::Timeout`] when the frames do not arrive in time.
    fn lookup_transform(
        &mut self,
        target: &str,
        source: &str,
        timeout_s: f64,
    ) -> Result<Isometry3<f64>, RobotError> {
        let _ = timeout_s;
        Err(RobotError::Unsupported(format!(
            "a transform tree to look up `{source}` in `{target}`"
        )))
    }

    /// Opens the gripper fully.
    fn gripper_open(&mut self, arm: Arm) -> Result<(), RobotError> {
        self.gripper_set_position(arm, 100.0)
    }

    /// Closes the gripper fully (it stops on an object in between).
    fn gripper_close(&mut self, arm: Arm) -> Result<(), RobotError> {
        self.gripper_set_position(arm, 0.0)
    }

    /// Waits until the gripper stops moving, polling every 10 ms, at most `timeout_s`.
    fn wait_for_gripper(&mut self, arm: Arm, timeout_s: f64) -> Result<GripperState, RobotError> {
        let t0 = self.time_s();
        loop {
            let s = self.gripper_state(arm)?;
            if !s.moving {
                return Ok(s);
            }
            let waited = self.time_s() - t0;
            if waited >= timeout_s {
                return Err(RobotError::Timeout {
                    what: format!("{} gripper to stop moving", arm.name()),
                    waited_s: waited,
                });
            }
            self.wait(0.01)?;
        }
    }

    /// Streams a trajectory: each sample is commanded at its time, then waits until every
    /// joint is within `tolerance` rad of the last sample (at most `settle_timeout_s`).
    ///
    /// The whole trajectory is checked against the joint limits and names before anything
    /// moves.
    fn follow_trajectory(
        &mut self,
        arm: Arm,
        trajectory: &JointTrajectory,
        tolerance: f64,
        settle_timeout_s: f64,
    ) -> Result<(), RobotError> {
        let chain = self.model().arm(arm);
        if trajectory.joint_names != chain.joint_names() {
            return Err(RobotError::InvalidCommand(format!(
                "trajectory joints {:?}, expected {:?}",
                trajectory.joint_names,
                chain.joint_names()
            )));
        }
        if trajectory.points.is_empty() {
            return Err(RobotError::InvalidCommand(
                "empty trajectory; expected at least one sample".into(),
            ));
        }
        for p in &trajectory.points {
            check_command(self.model(), arm, p.positions.as_slice())?;
        }
        let mut t_prev = 0.0;
        for p in &trajectory.points {
            let dt = p.time_s - t_prev;
            if dt > 0.0 {
                self.wait(dt)?;
            }
            t_prev = p.time_s;
            self.command_joint_positions(arm, p.positions.as_slice())?;
        }
        let target = trajectory.points[trajectory.points.len() - 1]
            .positions
            .clone();
        move_settle(self, arm, &target, tolerance, settle_timeout_s)
    }

    /// Commands `q` and waits until every joint is within `tolerance` rad (at most `timeout_s`).
    fn move_to_joint_positions(
        &mut self,
        arm: Arm,
        q: &[f64],
        tolerance: f64,
        timeout_s: f64,
    ) -> Result<(), RobotError> {
        self.command_joint_positions(arm, q)?;
        move_settle(
            self,
            arm,
            &DVector::from_column_slice(q),
            tolerance,
            timeout_s,
        )
    }
}

fn move_settle<R: Robot + ?Sized>(
    robot: &mut R,
    arm: Arm,
    target: &DVector<f64>,
    tolerance: f64,
    timeout_s: f64,
) -> Result<(), RobotError> {
    let t0 = robot.time_s();
    loop {
        let s = robot.joint_state(arm)?;
        if (&s.positions - target).amax() <= tolerance {
            return Ok(());
        }
        let waited = robot.time_s() - t0;
        if waited >= timeout_s {
            return Err(RobotError::Timeout {
                what: format!(
                    "{} arm to reach its target within {tolerance} rad",
                    arm.name()
                ),
                waited_s: waited,
            });
        }
        robot.wait(0.01)?;
    }
}

/// Checks a joint command for `arm`: 7 finite values within the limits.
pub fn check_command(model: &BaxterModel, arm: Arm, q: &[f64]) -> Result<(), RobotError> {
    let chain = model.arm(arm);
    if q.len() != chain.dof() {
        return Err(RobotError::InvalidCommand(format!(
            "{} values for the {} arm, expected {}",
            q.len(),
            arm.name(),
            chain.dof()
        )));
    }
    for (&v, j) in q.iter().zip(chain.joints()) {
        if !v.is_finite() {
            return Err(RobotError::InvalidCommand(format!(
                "`{}` command is {v}; expected a finite angle",
                j.name
            )));
        }
        if v < j.lower || v > j.upper {
            return Err(RobotError::LimitViolation {
                joint: j.name.clone(),
                value: v,
                lower: j.lower,
                upper: j.upper,
            });
        }
    }
    Ok(())
}
