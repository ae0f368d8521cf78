//! Which robot runs the pick: the simulation (with a fault-injecting wrapper for tests), or
//! Baxter over ROS1 (`RosBaxter`, feature `ros`), and the simulated scene.
//!
//! Everything downstream takes `&mut dyn Robot`, so both run the same planning, execution and
//! verification. A build without the `ros` feature refuses `--backend ros` with a typed error.

use baxter_driver::{
    Arm, BaxterModel, GripperState, Image, JointState, Robot, RobotError, SimBaxter,
};

use super::error::PickError;
pub use super::scene::{lowest_z_B, object_name, sim_object, table_obstacle};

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
/// [`PickError::NoRosBackend`] for [`BackendKind::Ros`] in a build without the `ros` feature.
pub fn require_available(kind: BackendKind) -> Result<(), PickError> {
    match kind {
        BackendKind::Sim => Ok(()),
        #[cfg(feature = "ros")]
        BackendKind::Ros => Ok(()),
        #[cfg(not(feature = "ros"))]
        BackendKind::Ros => Err(PickError::NoRosBackend),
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
    let idle = |stage: &str, source: RobotError| PickError::Robot {
        stage: stage.into(),
        attempt: 0,
        source,
        stop: "nothing was moving".into(),
    };
    let master = o.master_uri.clone();
    let mut robot = RosBaxter::connect(o).map_err(|e| match e {
        RobotError::InvalidCommand(m) => PickError::BadParameter(format!("ROS connection: {m}")),
        e => idle(&format!("connect to {master}"), e),
    })?;
    robot.enable().map_err(|e| idle("enable", e))?;
    Ok(robot)
}

/// The pose of `frame` in `base` from `/tf`, `X_BO`, waiting at most `timeout_s`.
///
/// # Errors
/// [`PickError::TfFrame`] naming the frame when no fresh transform chain to `base` arrives in
/// time (with the frames that did), [`PickError::Robot`] when the connection is lost.
#[cfg(feature = "ros")]
pub fn tf_pose(
    robot: &mut baxter_driver::ros::RosBaxter,
    frame: &str,
    timeout_s: f64,
) -> Result<nalgebra::Isometry3<f64>, PickError> {
    match robot.lookup_transform("base", frame, timeout_s) {
        Ok(X) => Ok(X),
        Err(RobotError::Timeout { what, waited_s }) => Err(PickError::TfFrame {
            frame: frame.to_string(),
            reason: format!("waited {waited_s:.1} s for {what}"),
        }),
        Err(RobotError::InvalidCommand(m)) => Err(PickError::BadParameter(m)),
        Err(e) => Err(PickError::Robot {
            stage: format!("read /tf frame `{frame}`"),
            attempt: 0,
            source: e,
            stop: "nothing was moving".into(),
        }),
    }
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

/// A [`SimBaxter`] that can be told to press its e-stop at a virtual time, to test the safe
/// stop mid-sequence. Otherwise it is the simulation itself.
#[derive(Debug, Clone)]
pub struct FaultySim {
    /// The simulation.
    pub sim: SimBaxter,
    /// Press the e-stop when the clock reaches this (s); `None` never.
    pub estop_at_s: Option<f64>,
}

impl FaultySim {
    /// The simulation, never faulting.
    pub fn new(sim: SimBaxter) -> Self {
        Self {
            sim,
            estop_at_s: None,
        }
    }

    fn due(&mut self) {
        if let Some(t) = self.estop_at_s
            && self.sim.time_s() >= t
        {
            self.sim.trigger_estop();
            self.estop_at_s = None;
        }
    }
}

impl Robot for FaultySim {
    fn model(&self) -> &BaxterModel {
        self.sim.model()
    }
    fn enable(&mut self) -> Result<(), RobotError> {
        self.due();
        self.sim.enable()
    }
    fn disable(&mut self) -> Result<(), RobotError> {
        self.sim.disable()
    }
    fn is_enabled(&mut self) -> Result<bool, RobotError> {
        self.sim.is_enabled()
    }
    fn joint_state(&mut self, arm: Arm) -> Result<JointState, RobotError> {
        self.sim.joint_state(arm)
    }
    fn command_joint_positions(&mut self, arm: Arm, q: &[f64]) -> Result<(), RobotError> {
        self.due();
        self.sim.command_joint_positions(arm, q)
    }
    fn wait(&mut self, duration_s: f64) -> Result<(), RobotError> {
        if let Some(t) = self.estop_at_s {
            let now = self.sim.time_s();
            if now + duration_s >= t {
                self.sim.wait((t - now).max(0.0))?;
                self.sim.trigger_estop();
                self.estop_at_s = None;
                return Err(RobotError::EStop);
            }
        }
        if self.sim.is_estopped() {
            return Err(RobotError::EStop);
        }
        self.sim.wait(duration_s)
    }
    fn time_s(&self) -> f64 {
        self.sim.time_s()
    }
    fn stop(&mut self) -> Result<(), RobotError> {
        self.sim.stop()
    }
    fn gripper_calibrate(&mut self, arm: Arm) -> Result<(), RobotError> {
        self.due();
        self.sim.gripper_calibrate(arm)
    }
    fn gripper_set_position(&mut self, arm: Arm, percent: f64) -> Result<(), RobotError> {
        self.due();
        self.sim.gripper_set_position(arm, percent)
    }
    fn gripper_state(&mut self, arm: Arm) -> Result<GripperState, RobotError> {
        self.sim.gripper_state(arm)
    }
    fn camera_image(&mut self, arm: Arm) -> Result<Image, RobotError> {
        self.sim.camera_image(arm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use baxter_driver::SimConfig;

    #[test]
    #[cfg(not(feature = "ros"))]
    fn ros_is_refused_sim_is_available() {
        assert!(require_available(BackendKind::Sim).is_ok());
        assert_eq!(
            require_available(BackendKind::Ros).unwrap_err(),
            PickError::NoRosBackend
        );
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
        assert_eq!(e.into_app().exit_code(), 1);
    }

    #[test]
    fn estop_fires_at_its_time_and_stops_waiting() {
        let mut r = FaultySim::new(SimBaxter::new(SimConfig::default()).unwrap());
        r.estop_at_s = Some(0.5);
        r.enable().unwrap();
        r.wait(0.3).unwrap();
        assert_eq!(r.wait(0.3).unwrap_err(), RobotError::EStop);
        assert!((r.time_s() - 0.5).abs() < 2e-3, "{}", r.time_s());
        assert!(r.sim.is_estopped());
        assert_eq!(r.wait(0.1).unwrap_err(), RobotError::EStop);
    }
}
