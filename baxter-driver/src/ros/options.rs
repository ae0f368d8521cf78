//! [`RosOptions`], the parameters of a [`RosBaxter`](super::RosBaxter) connection, and the
//! gripper's configuration and command arguments.

use crate::robot::RobotError;

/// Parameters of a [`RosBaxter`](super::RosBaxter) connection.
#[derive(Debug, Clone, PartialEq)]
pub struct RosOptions {
    /// The ROS master, e.g. `http://127.0.0.1:11311`.
    pub master_uri: String,
    /// This node's name (global).
    pub node_name: String,
    /// Joint states older than this refuse a motion command (s, default 0.1).
    pub max_state_age_s: f64,
    /// How long [`RosBaxter::connect`](super::RosBaxter::connect) waits for the master and the robot's first states
    /// (s, default 5).
    pub startup_timeout_s: f64,
    /// States (joint, robot, gripper) older than this, or a master that does not answer for
    /// this long, count as a lost connection (s, default 1).
    pub connection_timeout_s: f64,
    /// How long [`Robot::enable`](crate::Robot::enable) publishes `set_super_enable` before giving up (s, default 5).
    pub enable_timeout_s: f64,
    /// How long a gripper command may take to be acknowledged (s, default 2).
    pub gripper_ack_timeout_s: f64,
    /// The robot stops an arm whose commands are older than this; published latched on
    /// `joint_command_timeout` (s, default 0.2). Must exceed [`RosOptions::hold_gap_s`].
    pub command_timeout_s: f64,
    /// Joint command streaming rate (Hz, default 100): the rate at which the last target is
    /// held (republished) once no new command has been published for
    /// [`RosOptions::hold_after_s`].
    pub stream_rate_hz: f64,
}

impl RosOptions {
    /// Defaults for a master at `master_uri`.
    pub fn new(master_uri: &str) -> Self {
        Self {
            master_uri: master_uri.to_string(),
            node_name: format!("/baxter_driver_{}", std::process::id()),
            max_state_age_s: 0.1,
            startup_timeout_s: 5.0,
            connection_timeout_s: 1.0,
            enable_timeout_s: 5.0,
            gripper_ack_timeout_s: 2.0,
            command_timeout_s: 0.2,
            stream_rate_hz: 100.0,
        }
    }

    /// Defaults for the master named by `ROS_MASTER_URI` (or `http://127.0.0.1:11311`).
    pub fn from_env() -> Self {
        Self::new(
            &std::env::var("ROS_MASTER_URI").unwrap_or_else(|_| "http://127.0.0.1:11311".into()),
        )
    }

    /// Every duration and rate finite and positive, and a command timeout the holds beat.
    pub(super) fn validate(&self) -> Result<(), RobotError> {
        let positive = [
            ("max_state_age_s", self.max_state_age_s),
            ("startup_timeout_s", self.startup_timeout_s),
            ("connection_timeout_s", self.connection_timeout_s),
            ("enable_timeout_s", self.enable_timeout_s),
            ("gripper_ack_timeout_s", self.gripper_ack_timeout_s),
            ("command_timeout_s", self.command_timeout_s),
            ("stream_rate_hz", self.stream_rate_hz),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(RobotError::InvalidCommand(format!(
                    "option {name} must be finite and > 0, got {v}"
                )));
            }
        }
        if self.command_timeout_s <= self.hold_gap_s() {
            return Err(RobotError::InvalidCommand(format!(
                "option command_timeout_s ({} s) must exceed the longest gap between joint \
                 commands, 2.5 periods of stream_rate_hz ({} s), or the robot would stop the \
                 arm between them",
                self.command_timeout_s,
                self.hold_gap_s()
            )));
        }
        Ok(())
    }

    /// How long after the last published command the streamer starts holding it (s): 1.5
    /// periods of [`RosOptions::stream_rate_hz`].
    ///
    /// A trajectory's samples arrive at about the stream rate, some a little late (sleep and
    /// scheduling jitter): holding after exactly one period would put a repeat of the previous
    /// sample just before many of them.
    pub fn hold_after_s(&self) -> f64 {
        1.5 / self.stream_rate_hz
    }

    /// The longest the robot goes without a joint command while one is in force (s):
    /// [`RosOptions::hold_after_s`] plus the streamer's period, since holds start on its tick.
    pub fn hold_gap_s(&self) -> f64 {
        self.hold_after_s() + 1.0 / self.stream_rate_hz
    }
}

/// Gripper parameters sent with Baxter's `configure` command (percent of each maximum).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperConfig {
    /// Finger speed (percent).
    pub velocity: f64,
    /// Force while moving (percent).
    pub moving_force: f64,
    /// Force while holding (percent).
    pub holding_force: f64,
    /// Position dead zone (percent).
    pub dead_zone: f64,
}

impl Default for GripperConfig {
    fn default() -> Self {
        Self {
            velocity: 50.0,
            moving_force: 40.0,
            holding_force: 30.0,
            dead_zone: 5.0,
        }
    }
}

impl GripperConfig {
    /// The `args` JSON Baxter expects, e.g.
    /// `{"velocity":50,"moving_force":40,"holding_force":30,"dead_zone":5}`; each value must
    /// be in [0, 100].
    pub fn to_json(&self) -> Result<String, RobotError> {
        let fields = [
            ("velocity", self.velocity),
            ("moving_force", self.moving_force),
            ("holding_force", self.holding_force),
            ("dead_zone", self.dead_zone),
        ];
        let mut parts = Vec::with_capacity(4);
        for (k, v) in fields {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return Err(RobotError::InvalidCommand(format!(
                    "gripper {k} must be in [0, 100] percent, got {v}"
                )));
            }
            parts.push(format!("\"{k}\":{v}"));
        }
        Ok(format!("{{{}}}", parts.join(",")))
    }
}

/// The `go` command's args for an opening of `percent` (0 closed … 100 open).
pub fn go_args(percent: f64) -> String {
    format!("{{\"position\":{percent}}}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::RosBaxter;

    #[test]
    fn gripper_args_are_baxters_json() {
        assert_eq!(
            GripperConfig::default().to_json().unwrap(),
            r#"{"velocity":50,"moving_force":40,"holding_force":30,"dead_zone":5}"#
        );
        assert_eq!(go_args(37.5), r#"{"position":37.5}"#);
        let bad = GripperConfig {
            velocity: 120.0,
            ..GripperConfig::default()
        };
        assert!(matches!(bad.to_json(), Err(RobotError::InvalidCommand(_))));
    }

    #[test]
    fn bad_options_are_refused_before_connecting() {
        let mut o = RosOptions::new("http://127.0.0.1:1");
        o.max_state_age_s = f64::NAN;
        assert!(matches!(
            RosBaxter::connect(o),
            Err(RobotError::InvalidCommand(_))
        ));
        // A command timeout the holds cannot beat (2.5 periods of 100 Hz is 25 ms).
        let mut o = RosOptions::new("http://127.0.0.1:1");
        o.command_timeout_s = 0.02;
        let r = RosBaxter::connect(o);
        assert!(
            matches!(&r, Err(RobotError::InvalidCommand(m)) if m.contains("command_timeout_s")),
            "{r:?}"
        );
    }
}
