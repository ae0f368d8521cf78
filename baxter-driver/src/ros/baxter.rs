//! [`RosBaxter`]: the connection, its supervisor and streamer tasks, and the calls beyond
//! the [`Robot`](crate::Robot) trait.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use nalgebra::Isometry3;
use roslibrust::RosMessageType;
use roslibrust::ros1::Publisher;
use tokio::runtime::Runtime;
use tokio::task::JoinHandle;

use super::convert::pose_from_msg;
use super::link::{Link, Shared, arm_age, idx, lock, lost, subscribe_tf, supervise};
use super::master::{MasterView, MasterWatch};
use super::msgs::{baxter_core_msgs as bcm, std_msgs};
use super::options::{GripperConfig, RosOptions};
use super::stream::{publish_within, stream};
use super::topics;
use crate::description::{Arm, BaxterModel};
use crate::robot::RobotError;

/// Baxter over ROS1: implements [`Robot`](crate::Robot) on the robot's own topics (see the module docs of
/// [`crate::ros`]), with a supervisor that reconnects when the master returns.
///
/// Joint commands are checked against the model's limits before anything is published, refused
/// when the joint states are older than [`RosOptions::max_state_age_s`], and published in
/// POSITION_MODE once each; a target not followed by another within
/// [`RosOptions::hold_after_s`] is held (republished) at [`RosOptions::stream_rate_hz`] until
/// the next command or a stop, so a trajectory streamed at that rate goes out once per sample
/// and the robot's command timeout never stops a held arm. Streaming stops, and the next call
/// reports it, when `/robot/state` shows a stop or an error, or when the joint states go stale
/// (checked at the stream rate while any target is in force, trajectories included).
pub struct RosBaxter {
    pub(super) model: BaxterModel,
    pub(super) options: RosOptions,
    pub(super) shared: Arc<Mutex<Shared>>,
    /// Runs the supervisor, the streamer and the readers; calls block on it.
    pub(super) runtime: Runtime,
    /// The zero of [`Robot::time_s`](crate::Robot::time_s) and of the stamps this backend reports.
    pub(super) start: Instant,
    /// `command_sender` of this node's gripper commands, matched in their acknowledgements.
    pub(super) sender: String,
    tasks: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for RosBaxter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RosBaxter")
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl Drop for RosBaxter {
    fn drop(&mut self) {
        for t in &self.tasks {
            t.abort();
        }
        // Dropping the node's topics unregisters them from the master on this runtime: give
        // that (at most 2 s) a chance to finish, or the master keeps calling a dead node.
        let link = lock(&self.shared).link.take();
        let Some(link) = link else { return };
        let (uri, name) = (
            self.options.master_uri.clone(),
            self.options.node_name.clone(),
        );
        self.runtime.block_on(async move {
            drop(link);
            let mut watch = MasterWatch::new(&uri, &name);
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_secs(2) {
                tokio::time::sleep(Duration::from_millis(50)).await;
                let view = watch
                    .check(Duration::from_millis(500), |st, me| {
                        st.is_subscribed(topics::JOINT_STATES, me)
                            || Arm::BOTH
                                .iter()
                                .any(|&a| st.is_publishing(&topics::joint_command(a), me))
                    })
                    .await;
                if !matches!(view, MasterView::Registered) {
                    break;
                }
            }
        });
    }
}

impl RosBaxter {
    /// Connects to the master in `options` with the embedded model: waits (at most
    /// [`RosOptions::startup_timeout_s`]) for the master and for the robot's joint states
    /// and `/robot/state`, and publishes the command timeout (latched).
    pub fn connect(options: RosOptions) -> Result<Self, RobotError> {
        let model = BaxterModel::new().map_err(|e| RobotError::Fault(format!("model: {e}")))?;
        Self::with_model(model, options)
    }

    /// As [`RosBaxter::connect`] with another model (whose limits commands are checked against).
    pub fn with_model(model: BaxterModel, options: RosOptions) -> Result<Self, RobotError> {
        options.validate()?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .thread_name("baxter-ros")
            .build()
            .map_err(|e| RobotError::Fault(format!("starting the ROS runtime: {e}")))?;
        let shared = Arc::new(Mutex::new(Shared::default()));
        let tasks = vec![
            runtime.spawn(supervise(options.clone(), shared.clone())),
            runtime.spawn(stream(options.clone(), shared.clone())),
        ];
        let robot = Self {
            model,
            sender: format!("baxter_driver_{}", std::process::id()),
            options,
            shared,
            runtime,
            start: Instant::now(),
            tasks,
        };
        let t0 = Instant::now();
        let limit = Duration::from_secs_f64(robot.options.startup_timeout_s);
        loop {
            let ready = {
                let s = lock(&robot.shared);
                let fresh =
                    |t: &Instant| t.elapsed().as_secs_f64() <= robot.options.connection_timeout_s;
                s.link.is_some()
                    && s.down.is_none()
                    && s.assembly.as_ref().is_some_and(|(_, t)| fresh(t))
                    && Arm::BOTH.iter().all(|&a| arm_age(&s, a).is_some())
            };
            if ready {
                return Ok(robot);
            }
            if t0.elapsed() >= limit {
                let s = lock(&robot.shared);
                let detail = match (&s.link, &s.down) {
                    (None, Some(why)) => why.clone(),
                    (None, None) => format!("no answer from {}", robot.options.master_uri),
                    _ => format!(
                        "no joint states on {} or state on {} within {} s",
                        topics::JOINT_STATES,
                        topics::ROBOT_STATE,
                        robot.options.startup_timeout_s
                    ),
                };
                return Err(lost(detail));
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// The connection parameters.
    pub fn options(&self) -> &RosOptions {
        &self.options
    }

    /// The link, or [`RobotError::LostConnection`] saying why it is down.
    pub(super) fn link(&self) -> Result<Arc<Link>, RobotError> {
        let s = lock(&self.shared);
        if let Some(why) = &s.down {
            return Err(lost(why.clone()));
        }
        match &s.link {
            Some(l) => Ok(l.clone()),
            None => {
                Err(lost(s.down.clone().unwrap_or_else(|| {
                    "not connected to the ROS master".into()
                })))
            }
        }
    }

    /// Reports (once) a fault the streamer saw.
    pub(super) fn take_fault(&self) -> Result<(), RobotError> {
        match lock(&self.shared).fault.take() {
            Some(f) => Err(f),
            None => Ok(()),
        }
    }

    /// Publishes `msg` on the link's publisher `pick` picks, within the connection timeout.
    pub(super) fn publish<T: RosMessageType>(
        &self,
        pick: impl FnOnce(&Link) -> &Publisher<T>,
        msg: &T,
    ) -> Result<(), RobotError> {
        let link = self.link()?;
        let wait = Duration::from_secs_f64(self.options.connection_timeout_s);
        self.runtime
            .block_on(publish_within(pick(&link), msg, wait))
    }

    /// The latest `/robot/state`, if it is within the connection timeout.
    pub(super) fn assembly(&self) -> Result<bcm::AssemblyState, RobotError> {
        self.link()?;
        let s = lock(&self.shared);
        match &s.assembly {
            Some((a, t)) if t.elapsed().as_secs_f64() <= self.options.connection_timeout_s => {
                Ok(a.clone())
            }
            Some((_, t)) => Err(lost(format!(
                "{} is {:.3} s old; expected updates within {} s",
                topics::ROBOT_STATE,
                t.elapsed().as_secs_f64(),
                self.options.connection_timeout_s
            ))),
            None => Err(lost(format!("no message on {}", topics::ROBOT_STATE))),
        }
    }

    /// Polls `done` every 10 ms for at most `timeout_s`.
    pub(super) fn poll<T>(
        &self,
        what: &str,
        timeout_s: f64,
        mut done: impl FnMut(&Self) -> Result<Option<T>, RobotError>,
    ) -> Result<T, RobotError> {
        let t0 = Instant::now();
        loop {
            if let Some(v) = done(self)? {
                return Ok(v);
            }
            let waited = t0.elapsed().as_secs_f64();
            if waited >= timeout_s {
                return Err(RobotError::Timeout {
                    what: what.into(),
                    waited_s: waited,
                });
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Publishes `set_super_stop`: the robot stops and disables (as the e-stop does).
    pub fn super_stop(&mut self) -> Result<(), RobotError> {
        lock(&self.shared).commands = [None, None];
        self.publish(|l| &l.stop, &std_msgs::Empty {})
    }

    /// Publishes `set_super_reset` and waits until `/robot/state` shows neither a stop nor an
    /// error (at most [`RosOptions::enable_timeout_s`]); clears a reported fault.
    pub fn reset(&mut self) -> Result<(), RobotError> {
        self.poll("the robot to reset", self.options.enable_timeout_s, |r| {
            let a = r.assembly()?;
            if !a.stopped && !a.error {
                return Ok(Some(()));
            }
            r.publish(|l| &l.reset, &std_msgs::Empty {})?;
            std::thread::sleep(Duration::from_millis(40));
            Ok(None)
        })?;
        lock(&self.shared).fault = None;
        Ok(())
    }

    /// Publishes the arm's speed ratio, the fraction of the velocity limits it may use, in (0, 1].
    pub fn set_speed_ratio(&mut self, arm: Arm, ratio: f64) -> Result<(), RobotError> {
        if !(ratio.is_finite() && ratio > 0.0 && ratio <= 1.0) {
            return Err(RobotError::InvalidCommand(format!(
                "speed ratio must be in (0, 1], got {ratio}"
            )));
        }
        self.publish(
            |l| &l.speed_ratio[idx(arm)],
            &std_msgs::Float64 { data: ratio },
        )
    }

    /// The pose of frame `source` in frame `target` from `/tf`, `X_TS` (e.g. `("base",
    /// "pawn")` for a tagged object's `X_BO`), chained through the frame tree.
    ///
    /// Subscribes to `/tf` on the first call, and accepts only transforms received after the
    /// call began, so a moved object is never reported where it was. Frame names may carry
    /// ROS1's leading `/`.
    ///
    /// # Errors
    /// [`RobotError::Timeout`] naming both frames (and the frames that did arrive) when no
    /// fresh chain arrives within `timeout_s`; [`RobotError::LostConnection`];
    /// [`RobotError::InvalidCommand`] for a bad timeout or an empty frame name.
    pub fn lookup_transform(
        &mut self,
        target: &str,
        source: &str,
        timeout_s: f64,
    ) -> Result<Isometry3<f64>, RobotError> {
        if !(timeout_s.is_finite() && timeout_s > 0.0) {
            return Err(RobotError::InvalidCommand(format!(
                "tf timeout must be finite and > 0 s, got {timeout_s}"
            )));
        }
        if super::tf::frame_name(target).is_empty() || super::tf::frame_name(source).is_empty() {
            return Err(RobotError::InvalidCommand(format!(
                "tf frame names must not be empty, got {target:?} and {source:?}"
            )));
        }
        let since = Instant::now();
        let link = self.link()?;
        let wait = Duration::from_secs_f64(self.options.startup_timeout_s);
        self.runtime.block_on(async {
            match tokio::time::timeout(wait, subscribe_tf(&link, &self.shared)).await {
                Ok(r) => r.map_err(lost),
                Err(_) => Err(lost(format!(
                    "subscribing to {} took over {} s",
                    topics::TF,
                    self.options.startup_timeout_s
                ))),
            }
        })?;
        let mut last = String::new();
        let what = || format!("the transform {target} -> {source} on {}", topics::TF);
        let r = self.poll(&what(), timeout_s, |r| {
            r.link()?;
            let s = lock(&r.shared);
            match s.tf.lookup(target, source, Some(since)) {
                Ok(X) => Ok(Some(X)),
                Err(e) => {
                    last = match &s.tf_refused {
                        Some(refused) => format!("{e}; last refused: {refused}"),
                        None => e.to_string(),
                    };
                    Ok(None)
                }
            }
        });
        match r {
            Err(RobotError::Timeout { waited_s, .. }) => Err(RobotError::Timeout {
                what: format!("{} ({last})", what()),
                waited_s,
            }),
            other => other,
        }
    }

    /// The arm's endpoint pose in `base` from its `endpoint_state`, `X_BE`.
    pub fn endpoint_pose(&mut self, arm: Arm) -> Result<Isometry3<f64>, RobotError> {
        self.link()?;
        let s = lock(&self.shared);
        let Some((e, t)) = &s.endpoints[idx(arm)] else {
            return Err(lost(format!(
                "no message on {}",
                topics::endpoint_state(arm)
            )));
        };
        if t.elapsed().as_secs_f64() > self.options.connection_timeout_s {
            return Err(lost(format!(
                "{} is {:.3} s old",
                topics::endpoint_state(arm),
                t.elapsed().as_secs_f64()
            )));
        }
        pose_from_msg(&e.pose).ok_or_else(|| {
            RobotError::Fault(format!(
                "{} has an invalid pose",
                topics::endpoint_state(arm)
            ))
        })
    }

    /// The latest gripper state, if it is within the connection timeout.
    pub(super) fn gripper_msg(&self, arm: Arm) -> Result<bcm::EndEffectorState, RobotError> {
        self.link()?;
        let s = lock(&self.shared);
        match &s.grippers[idx(arm)] {
            Some((g, t)) if t.elapsed().as_secs_f64() <= self.options.connection_timeout_s => {
                Ok(g.clone())
            }
            _ => Err(lost(format!(
                "no recent message on {}",
                topics::gripper_state(arm)
            ))),
        }
    }

    /// Sends one gripper command (id from the gripper's state) and waits until the state
    /// acknowledges it (`command_sender` and `command_sequence` match); returns that state.
    pub fn gripper_command(
        &mut self,
        arm: Arm,
        command: &str,
        args: &str,
    ) -> Result<bcm::EndEffectorState, RobotError> {
        self.take_fault()?;
        let id = self.gripper_msg(arm)?.id;
        let sequence = {
            let mut s = lock(&self.shared);
            s.sequence = s.sequence.wrapping_add(1);
            s.sequence
        };
        let msg = bcm::EndEffectorCommand {
            id,
            command: command.into(),
            args: args.into(),
            sender: self.sender.clone(),
            sequence,
        };
        self.publish(|l| &l.gripper[idx(arm)], &msg)?;
        let what = format!("{} gripper to acknowledge `{command}`", arm.name());
        let state = self.poll(&what, self.options.gripper_ack_timeout_s, |r| {
            let g = r.gripper_msg(arm)?;
            Ok((g.command_sender == r.sender && g.command_sequence == sequence).then_some(g))
        })?;
        if state.error != 0 {
            return Err(RobotError::Fault(format!(
                "{} gripper reports an error after `{command}` (state {:?})",
                arm.name(),
                state.state
            )));
        }
        Ok(state)
    }

    /// Sends Baxter's `configure` with `config` as JSON args, acknowledged.
    pub fn gripper_configure(
        &mut self,
        arm: Arm,
        config: &GripperConfig,
    ) -> Result<(), RobotError> {
        let args = config.to_json()?;
        self.gripper_command(arm, bcm::EndEffectorCommand::CMD_CONFIGURE, &args)
            .map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_master_is_a_typed_error_within_the_timeout() {
        let mut o = RosOptions::new("http://127.0.0.1:9");
        o.startup_timeout_s = 0.5;
        let t0 = Instant::now();
        let r = RosBaxter::connect(o);
        assert!(matches!(r, Err(RobotError::LostConnection { .. })), "{r:?}");
        assert!(t0.elapsed() < Duration::from_secs(3));
    }
}
