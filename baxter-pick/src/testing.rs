//! Test doubles for code built on this crate (feature `testing`).

use baxter_driver::{
    Arm, BaxterModel, GripperState, Image, JointState, Robot, RobotError, SimBaxter,
};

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

impl crate::Simulated for FaultySim {
    fn sim(&self) -> &SimBaxter {
        &self.sim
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
    fn lookup_transform(
        &mut self,
        target: &str,
        source: &str,
        timeout_s: f64,
    ) -> Result<nalgebra::Isometry3<f64>, RobotError> {
        self.sim.lookup_transform(target, source, timeout_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use baxter_driver::SimConfig;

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
