//! The [`Robot`] trait for [`RosBaxter`]: Baxter's own topics behind the crate's interface.

use std::time::{Duration, Instant};

use nalgebra::{DVector, Isometry3};

use super::RosBaxter;
use super::convert::{gripper_state_from_msg, image_from_msg, joint_command_msg};
use super::link::{arm_age, describe_age, fresh_enough_to_move, idx, lock, lost, subscribe_camera};
use super::msgs::{baxter_core_msgs as bcm, std_msgs};
use super::options::go_args;
use super::stream::publish_within;
use super::topics;
use crate::description::{Arm, BaxterModel};
use crate::robot::{GripperState, Image, JointState, Robot, RobotError, check_command};

impl Robot for RosBaxter {
    fn model(&self) -> &BaxterModel {
        &self.model
    }

    /// Publishes `set_super_enable` true every 50 ms until `/robot/state` says enabled
    /// (at most [`RosOptions::enable_timeout_s`](super::RosOptions::enable_timeout_s)); a
    /// stopped robot is [`RobotError::EStop`].
    fn enable(&mut self) -> Result<(), RobotError> {
        self.poll("the robot to enable", self.options.enable_timeout_s, |r| {
            let a = r.assembly()?;
            if a.stopped {
                return Err(RobotError::EStop);
            }
            if a.enabled {
                return Ok(Some(()));
            }
            r.publish(|l| &l.enable, &std_msgs::Bool { data: true })?;
            std::thread::sleep(Duration::from_millis(40));
            Ok(None)
        })?;
        lock(&self.shared).fault = None;
        Ok(())
    }

    fn disable(&mut self) -> Result<(), RobotError> {
        lock(&self.shared).commands = [None, None];
        self.poll("the robot to disable", self.options.enable_timeout_s, |r| {
            if !r.assembly()?.enabled {
                return Ok(Some(()));
            }
            r.publish(|l| &l.enable, &std_msgs::Bool { data: false })?;
            std::thread::sleep(Duration::from_millis(40));
            Ok(None)
        })
    }

    fn is_enabled(&mut self) -> Result<bool, RobotError> {
        Ok(self.assembly()?.enabled)
    }

    /// The latest joint states; [`RobotError::LostConnection`] when they are older than
    /// [`RosOptions::connection_timeout_s`](super::RosOptions::connection_timeout_s).
    fn joint_state(&mut self, arm: Arm) -> Result<JointState, RobotError> {
        self.link()?;
        let s = lock(&self.shared);
        let age = arm_age(&s, arm);
        match age {
            Some(a) if a.as_secs_f64() <= self.options.connection_timeout_s => {}
            _ => {
                return Err(lost(format!(
                    "{} joint states are {}; expected updates within {} s",
                    arm.name(),
                    describe_age(age),
                    self.options.connection_timeout_s
                )));
            }
        }
        let names = arm.joint_names().to_vec();
        let get = |k: usize| -> DVector<f64> {
            DVector::from_iterator(
                7,
                names.iter().map(|n| {
                    let v = s.joints[n];
                    [v.0, v.1, v.2][k]
                }),
            )
        };
        let newest = names
            .iter()
            .map(|n| s.joints[n].3)
            .max()
            .unwrap_or(self.start);
        Ok(JointState {
            positions: get(0),
            velocities: get(1),
            efforts: get(2),
            stamp_s: newest.saturating_duration_since(self.start).as_secs_f64(),
            names,
        })
    }

    /// Checks `q` (finite, within limits), the robot state and the joint states' age before
    /// anything is published; then publishes `q` once, and the streamer holds it (from
    /// [`RosOptions::hold_after_s`](super::RosOptions::hold_after_s) on, at the stream rate)
    /// until the next command.
    fn command_joint_positions(&mut self, arm: Arm, q: &[f64]) -> Result<(), RobotError> {
        self.take_fault()?;
        check_command(&self.model, arm, q)?;
        let a = self.assembly()?;
        if a.stopped {
            return Err(RobotError::EStop);
        }
        if a.error {
            return Err(RobotError::Fault("/robot/state reports an error".into()));
        }
        if !a.enabled {
            return Err(RobotError::NotEnabled {
                what: "commanding joint positions".into(),
            });
        }
        fresh_enough_to_move(&lock(&self.shared), arm, self.options.max_state_age_s)?;
        let link = self.link()?;
        let i = idx(arm);
        let msg = joint_command_msg(arm, q);
        let wait = Duration::from_secs_f64(self.options.connection_timeout_s);
        self.runtime.block_on(async {
            let _order = link.command_order[i].lock().await;
            publish_within(&link.joint_command[i], &msg, wait).await?;
            let mut s = lock(&self.shared);
            s.commands[i] = Some(q.to_vec());
            s.commanded_at[i] = Some(Instant::now());
            Ok(())
        })
    }

    /// Sleeps while the streamer keeps the commands in force; returns early with the fault
    /// when streaming stopped (stop, error, stale states, lost master).
    fn wait(&mut self, duration_s: f64) -> Result<(), RobotError> {
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(RobotError::InvalidCommand(format!(
                "wait duration must be finite and >= 0 s, got {duration_s}"
            )));
        }
        let end = Instant::now() + Duration::from_secs_f64(duration_s);
        loop {
            self.take_fault()?;
            {
                let s = lock(&self.shared);
                if s.link.is_none() && s.commands.iter().any(Option::is_some) {
                    drop(s);
                    self.link()?;
                }
            }
            let now = Instant::now();
            if now >= end {
                return Ok(());
            }
            std::thread::sleep((end - now).min(Duration::from_millis(5)));
        }
    }

    fn time_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Stops streaming (the robot holds the arms after its command timeout) and sends the
    /// grippers Baxter's `stop` (not awaited).
    fn stop(&mut self) -> Result<(), RobotError> {
        lock(&self.shared).commands = [None, None];
        for arm in Arm::BOTH {
            if let Ok(g) = self.gripper_msg(arm) {
                let msg = bcm::EndEffectorCommand {
                    id: g.id,
                    command: bcm::EndEffectorCommand::CMD_STOP.into(),
                    args: String::new(),
                    sender: self.sender.clone(),
                    sequence: 0,
                };
                self.publish(|l| &l.gripper[idx(arm)], &msg)?;
            }
        }
        Ok(())
    }

    /// Sends `calibrate`, waits for the acknowledgement and then for `calibrated`.
    fn gripper_calibrate(&mut self, arm: Arm) -> Result<(), RobotError> {
        self.gripper_command(arm, bcm::EndEffectorCommand::CMD_CALIBRATE, "")?;
        let what = format!("{} gripper to calibrate", arm.name());
        self.poll(&what, self.options.enable_timeout_s, |r| {
            Ok((r.gripper_msg(arm)?.calibrated == 1).then_some(()))
        })
    }

    /// Sends `go` with `{"position": percent}` and waits for the acknowledgement.
    fn gripper_set_position(&mut self, arm: Arm, percent: f64) -> Result<(), RobotError> {
        if !(percent.is_finite() && (0.0..=100.0).contains(&percent)) {
            return Err(RobotError::InvalidCommand(format!(
                "gripper position must be in [0, 100] percent, got {percent}"
            )));
        }
        if self.gripper_msg(arm)?.calibrated != 1 {
            return Err(RobotError::GripperNotCalibrated { arm });
        }
        self.gripper_command(arm, bcm::EndEffectorCommand::CMD_GO, &go_args(percent))
            .map(|_| ())
    }

    fn gripper_state(&mut self, arm: Arm) -> Result<GripperState, RobotError> {
        Ok(gripper_state_from_msg(&self.gripper_msg(arm)?))
    }

    /// The latest hand-camera image with its `camera_info` intrinsics; `X_BC` from the
    /// current joint states.
    fn camera_image(&mut self, arm: Arm) -> Result<Image, RobotError> {
        let q = self.joint_state(arm)?;
        let link = self.link()?;
        let wait = Duration::from_secs_f64(self.options.startup_timeout_s);
        self.runtime.block_on(async {
            match tokio::time::timeout(wait, subscribe_camera(&link, arm, &self.shared)).await {
                Ok(r) => r.map_err(lost),
                Err(_) => Err(lost(format!(
                    "subscribing to {} took over {} s",
                    topics::camera_image(arm),
                    self.options.startup_timeout_s
                ))),
            }
        })?;
        let what = format!("an image on {}", topics::camera_image(arm));
        // The first image after subscribing may take a camera period and a connection.
        let (m, info, t) = self.poll(&what, self.options.startup_timeout_s, |r| {
            let s = lock(&r.shared);
            Ok(match (&s.images[idx(arm)], &s.infos[idx(arm)]) {
                (Some((m, t)), Some(i)) => Some((m.clone(), i.clone(), *t)),
                _ => None,
            })
        })?;
        let stamp = t.saturating_duration_since(self.start).as_secs_f64();
        image_from_msg(&self.model, arm, &m, &info, stamp, q.positions.as_slice())
    }

    /// `/tf` through [`RosBaxter::lookup_transform`].
    fn lookup_transform(
        &mut self,
        target: &str,
        source: &str,
        timeout_s: f64,
    ) -> Result<Isometry3<f64>, RobotError> {
        RosBaxter::lookup_transform(self, target, source, timeout_s)
    }
}
