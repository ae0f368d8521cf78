//! Which robot runs the pick, and the simulated scene.
//!
//! Everything downstream takes `&mut dyn Robot`, so a ROS backend plugs in by implementing
//! [`baxter_driver::Robot`]; this build offers the simulation only and says so for `ros`.

use baxter_driver::collision::AabbObstacle;
use baxter_driver::{
    Arm, BaxterModel, GripperState, Image, JointState, Robot, RobotError, SimBaxter, SimObject,
};
use mesh_sampling::{MeshSurface, sample_surface};
use nalgebra::{Isometry3, Point3};

use super::error::PickError;

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendKind {
    /// The deterministic simulated Baxter (baxter-driver's `SimBaxter`).
    Sim,
    /// The robot (or `baxter-sim-node`) over ROS1.
    Ros,
}

/// Checks that this build can run `kind`.
///
/// # Errors
/// [`PickError::NoRosBackend`] for [`BackendKind::Ros`].
pub fn require_available(kind: BackendKind) -> Result<(), PickError> {
    match kind {
        BackendKind::Sim => Ok(()),
        BackendKind::Ros => Err(PickError::NoRosBackend),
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

/// The table as a collision obstacle: its top at `top_z` (m, base), spanning x 0.35..1.3 m and
/// y -1..1 m in front of Baxter.
pub fn table_obstacle(top_z: f64) -> AabbObstacle {
    AabbObstacle::table(top_z, 0.35, 1.3, -1.0, 1.0)
}

/// A simulated rigid object for `mesh` at `X_BO`: `samples` area-uniform surface points plus
/// the mesh's vertices, each a sphere of about half the mean sample spacing.
pub fn sim_object(
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    samples: usize,
    seed: u64,
) -> SimObject {
    let mut points_O: Vec<Point3<f64>> = sample_surface(mesh, samples, seed)
        .into_iter()
        .map(|s| s.p_OS)
        .collect();
    points_O.extend(mesh.vertices().iter().copied());
    let area = mesh.report().surface_area.max(0.0);
    let radius = 0.5 * (area / points_O.len().max(1) as f64).sqrt();
    SimObject {
        name: name.to_string(),
        X_BO,
        shape: baxter_driver::ObjectShape::Points { points_O, radius },
        color: [90, 90, 200],
    }
}

/// The lowest point of `mesh` at `X_BO`, in base z (m): where the table top is.
pub fn lowest_z_B(mesh: &MeshSurface, X_BO: &Isometry3<f64>) -> f64 {
    mesh.vertices()
        .iter()
        .map(|p| (X_BO * p).z)
        .fold(f64::INFINITY, f64::min)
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
    fn ros_is_refused_sim_is_available() {
        assert!(require_available(BackendKind::Sim).is_ok());
        assert_eq!(
            require_available(BackendKind::Ros).unwrap_err(),
            PickError::NoRosBackend
        );
        assert_eq!(Arm::from(ArmArg::Right), Arm::Right);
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
