//! `--backend sim|ros` and `--arm`: which robot runs the pick, the simulation or Baxter over
//! ROS1 (`RosBaxter`, feature `ros`), and how to connect to it.
//!
//! Everything downstream takes `&mut dyn Robot` (baxter-pick), so both run the same planning,
//! execution and verification. A build without the `ros` feature refuses `--backend ros`.

use baxter_driver::Arm;
#[cfg(feature = "ros")]
use baxter_driver::{Robot, RobotError};
#[cfg(feature = "ros")]
use baxter_pick::PickError;

use crate::error::AppError;

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendKind {
    /// The deterministic simulated Baxter (baxter-driver's `SimBaxter`).
    Sim,
    /// The robot (or `baxter-sim-node`) over ROS1.
    Ros,
}

impl BackendKind {
    /// `sim` or `ros`, as the report names it.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Sim => "sim",
            BackendKind::Ros => "ros",
        }
    }
}

/// Checks that this build can run `kind`.
///
/// # Errors
/// Bad input for [`BackendKind::Ros`] in a build without the `ros` feature, saying how to
/// rebuild.
pub fn require_available(kind: BackendKind) -> Result<(), AppError> {
    match kind {
        BackendKind::Sim => Ok(()),
        #[cfg(feature = "ros")]
        BackendKind::Ros => Ok(()),
        #[cfg(not(feature = "ros"))]
        BackendKind::Ros => Err(AppError::BadInput(
            "this build has no ROS backend; rebuild with --features ros (or use --backend sim, the default)"
                .into(),
        )),
    }
}

#[cfg_attr(not(feature = "ros"), allow(dead_code))]
/// How `--backend ros` connects (`RosBaxter`'s options; `None` keeps the robot's defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct RosConnect {
    /// The master; `None` is `$ROS_MASTER_URI`, else `http://127.0.0.1:11311`.
    pub master_uri: Option<String>,
    /// Longest wait for the master and the robot's first states (s).
    pub startup_timeout_s: f64,
    /// Joint states older than this refuse a motion (s; the robot's default 0.1).
    pub max_state_age_s: Option<f64>,
    /// States or a master silent this long are a lost connection (s; default 1).
    pub connection_timeout_s: Option<f64>,
}

/// Connects `RosBaxter` to the robot (or `baxter-sim-node`) and enables it.
///
/// # Errors
/// [`PickError::Robot`] at stage `connect` or `enable` (e.g. no master, no robot states within
/// the start-up timeout, a stopped robot); nothing was moving.
#[cfg(feature = "ros")]
pub fn connect_ros(c: &RosConnect) -> Result<baxter_driver::ros::RosBaxter, PickError> {
    use baxter_driver::ros::{RosBaxter, RosOptions};
    let mut o = match &c.master_uri {
        Some(uri) => RosOptions::new(uri),
        None => RosOptions::from_env(),
    };
    o.startup_timeout_s = c.startup_timeout_s;
    if let Some(v) = c.max_state_age_s {
        o.max_state_age_s = v;
    }
    if let Some(v) = c.connection_timeout_s {
        o.connection_timeout_s = v;
    }
    let master = o.master_uri.clone();
    let mut robot = RosBaxter::connect(o).map_err(|e| match e {
        RobotError::InvalidCommand(m) => PickError::BadParameter(format!("ROS connection: {m}")),
        e => PickError::before_motion(format!("connect to {master}"), e),
    })?;
    robot
        .enable()
        .map_err(|e| PickError::before_motion("enable", e))?;
    Ok(robot)
}

/// `--arm`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ArmArg {
    /// Baxter's left arm (+y in base).
    Left,
    /// Baxter's right arm (-y in base).
    Right,
}

impl From<ArmArg> for Arm {
    fn from(a: ArmArg) -> Arm {
        match a {
            ArmArg::Left => Arm::Left,
            ArmArg::Right => Arm::Right,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(not(feature = "ros"))]
    fn ros_is_refused_sim_is_available() {
        assert!(require_available(BackendKind::Sim).is_ok());
        let e = require_available(BackendKind::Ros).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("rebuild with --features ros"), "{e}");
        assert_eq!(Arm::from(ArmArg::Right), Arm::Right);
    }

    #[test]
    #[cfg(feature = "ros")]
    fn both_backends_are_available_with_ros() {
        assert!(require_available(BackendKind::Sim).is_ok());
        assert!(require_available(BackendKind::Ros).is_ok());
        assert_eq!(
            (BackendKind::Sim.name(), BackendKind::Ros.name()),
            ("sim", "ros")
        );
    }

    #[test]
    #[cfg(feature = "ros")]
    fn no_master_is_a_typed_connect_error() {
        let c = RosConnect {
            master_uri: Some("http://127.0.0.1:9".into()),
            startup_timeout_s: 0.5,
            max_state_age_s: None,
            connection_timeout_s: None,
        };
        let e = connect_ros(&c).unwrap_err();
        assert!(
            matches!(&e, PickError::Robot { stage, source: RobotError::LostConnection { .. }, .. }
                if stage == "connect to http://127.0.0.1:9"),
            "{e:?}"
        );
        assert_eq!(super::super::app_error(e).exit_code(), 1);
    }
}
