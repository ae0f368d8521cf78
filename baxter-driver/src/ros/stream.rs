//! The command stream: holds each arm's target at the stream rate, and stops streaming on a
//! stop, an error or stale states.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use roslibrust::RosMessageType;
use roslibrust::ros1::Publisher;

use super::convert::joint_command_msg;
use super::link::{Shared, arm_age, describe_age, idx, lock, lost};
use super::options::RosOptions;
use crate::description::Arm;
use crate::robot::RobotError;

/// Whether the streamer should republish a target commanded at `commanded_at` (`None`: never
/// published by a command) at `now`.
fn hold_due(commanded_at: Option<Instant>, now: Instant, hold_after: Duration) -> bool {
    commanded_at.is_none_or(|t| now.saturating_duration_since(t) >= hold_after)
}

/// Checks, at the stream rate, the robot state and joint states while a target is in force
/// (and stops streaming on a stop, an error or stale states); holds each arm's target, i.e.
/// republishes it, when no new command has been published for [`RosOptions::hold_after_s`].
pub(super) async fn stream(options: RosOptions, shared: Arc<Mutex<Shared>>) {
    let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / options.stream_rate_hz));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let max_age = Duration::from_secs_f64(options.max_state_age_s);
    let hold_after = Duration::from_secs_f64(options.hold_after_s());
    loop {
        tick.tick().await;
        let link = {
            let mut s = lock(&shared);
            if s.commands.iter().all(Option::is_none) {
                continue;
            }
            let fault = match (&s.down, &s.assembly) {
                (Some(why), _) => Some(lost(why.clone())),
                (None, Some((a, _))) if a.stopped => Some(RobotError::EStop),
                (None, Some((a, _))) if a.error => Some(RobotError::Fault(
                    "/robot/state reports an error; streaming stopped".into(),
                )),
                _ => None,
            };
            let fault = fault.or_else(|| {
                Arm::BOTH.iter().find_map(|&arm| {
                    s.commands[idx(arm)].as_ref()?;
                    match arm_age(&s, arm) {
                        Some(age) if age <= max_age => None,
                        age => Some(lost(format!(
                            "{} joint states are {}; expected updates within {} s",
                            arm.name(),
                            describe_age(age),
                            options.max_state_age_s
                        ))),
                    }
                })
            });
            if let Some(f) = fault {
                s.commands = [None, None];
                s.fault = Some(f);
                continue;
            }
            let Some(link) = s.link.clone() else { continue };
            link
        };
        for arm in Arm::BOTH {
            let i = idx(arm);
            let _order = link.command_order[i].lock().await;
            // Decided under the order lock, so a command published meanwhile is seen here.
            let msg = {
                let s = lock(&shared);
                match &s.commands[i] {
                    Some(q) if hold_due(s.commanded_at[i], Instant::now(), hold_after) => {
                        joint_command_msg(arm, q)
                    }
                    _ => continue,
                }
            };
            let _ = link.joint_command[i].publish(&msg).await;
        }
    }
}

/// Publishes `msg`, a [`RobotError::LostConnection`] when that fails or takes over `wait`.
pub(super) async fn publish_within<T: RosMessageType>(
    publisher: &Publisher<T>,
    msg: &T,
    wait: Duration,
) -> Result<(), RobotError> {
    let what = T::DESCRIPTION.ros_type_name;
    match tokio::time::timeout(wait, publisher.publish(msg)).await {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(lost(format!("publishing {what}: {e}"))),
        Err(_) => Err(lost(format!("publishing {what} timed out"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_target_is_held_from_1_5_stream_periods_after_its_command() {
        let o = RosOptions::new("http://127.0.0.1:11311");
        assert!((o.hold_after_s() - 0.015).abs() < 1e-12);
        assert!((o.hold_gap_s() - 0.025).abs() < 1e-12);
        assert!(o.hold_gap_s() < o.command_timeout_s);
        let hold_after = Duration::from_secs_f64(o.hold_after_s());
        let t = Instant::now();
        let ms = |m: u64| t + Duration::from_millis(m);
        // A trajectory's next sample, on time (10 ms) or late (14 ms): no hold before it.
        assert!(!hold_due(Some(t), ms(10), hold_after));
        assert!(!hold_due(Some(t), ms(14), hold_after));
        // No new command: held on every tick from then on.
        assert!(hold_due(Some(t), ms(15), hold_after));
        assert!(hold_due(Some(t), ms(25), hold_after));
        assert!(hold_due(Some(t), ms(1000), hold_after));
        assert!(hold_due(None, t, hold_after));
        // A clock read before the command (the streamer's tick) is not a hold.
        assert!(!hold_due(Some(ms(5)), t, hold_after));
    }
}
