//! The link to the master: the state the topic readers keep, the node's registrations,
//! the supervisor that rebuilds them when the master returns, and the liveness checks on the
//! states' ages.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use roslibrust::ros1::{NodeHandle, Publisher};
use tokio::task::JoinHandle;

use super::master::{MasterView, MasterWatch};
use super::msgs::{baxter_core_msgs as bcm, sensor_msgs, std_msgs, tf2_msgs};
use super::options::RosOptions;
use super::tf::{TfError, TfTree, isometry_from_msg};
use super::topics;
use crate::description::Arm;
use crate::robot::RobotError;

/// What the topic readers, the supervisor, the streamer and the calls share: the newest
/// message of every subscribed topic with when it arrived, the targets in force and the link.
#[derive(Default)]
pub(super) struct Shared {
    /// name → (position, velocity, effort, received).
    pub(super) joints: HashMap<String, (f64, f64, f64, Instant)>,
    pub(super) assembly: Option<(bcm::AssemblyState, Instant)>,
    pub(super) grippers: [Option<(bcm::EndEffectorState, Instant)>; 2],
    pub(super) endpoints: [Option<(bcm::EndpointState, Instant)>; 2],
    pub(super) images: [Option<(sensor_msgs::Image, Instant)>; 2],
    pub(super) infos: [Option<sensor_msgs::CameraInfo>; 2],
    /// The newest transform of every frame on `/tf` (once subscribed).
    pub(super) tf: TfTree,
    /// The last `/tf` transform refused, for error messages.
    pub(super) tf_refused: Option<String>,
    /// The target in force, per arm: held at the stream rate when no new one comes.
    pub(super) commands: [Option<Vec<f64>>; 2],
    /// When [`RosBaxter::command_joint_positions`](super::RosBaxter::command_joint_positions) last published each arm's target: the
    /// streamer holds it only once that is [`RosOptions::hold_after_s`] old, so a trajectory's
    /// samples go out once each instead of once more by the streamer.
    pub(super) commanded_at: [Option<Instant>; 2],
    /// A fault seen by the streamer: reported by the next call, cleared by enable/reset.
    pub(super) fault: Option<RobotError>,
    pub(super) link: Option<Arc<Link>>,
    /// Why the link is down, when it is.
    pub(super) down: Option<String>,
    pub(super) sequence: u32,
}

/// One registration with the master: the node, its publishers and its topic readers.
pub(super) struct Link {
    /// Keeps the node (and so every registration) alive.
    pub(super) node: NodeHandle,
    pub(super) joint_command: [Publisher<bcm::JointCommand>; 2],
    /// Held while publishing on `joint_command` and updating the arm's target: a hold of the
    /// old target decided just before a new command must not go out after it.
    pub(super) command_order: [tokio::sync::Mutex<()>; 2],
    pub(super) command_timeout: [Publisher<std_msgs::Float64>; 2],
    pub(super) speed_ratio: [Publisher<std_msgs::Float64>; 2],
    pub(super) enable: Publisher<std_msgs::Bool>,
    pub(super) stop: Publisher<std_msgs::Empty>,
    pub(super) reset: Publisher<std_msgs::Empty>,
    pub(super) gripper: [Publisher<bcm::EndEffectorCommand>; 2],
    pub(super) readers: Vec<JoinHandle<()>>,
    /// Camera readers, started by the first [`Robot::camera_image`](crate::Robot::camera_image) of each arm: a camera
    /// subscription makes the robot send ~1 MB images, so none is made until asked for.
    pub(super) cameras: Mutex<Vec<JoinHandle<()>>>,
    pub(super) camera_subscribed: Mutex<[bool; 2]>,
    /// `/tf` is subscribed by the first [`RosBaxter::lookup_transform`](super::RosBaxter::lookup_transform) (its reader joins
    /// `cameras`): on a robot it carries every link at 100 Hz or more.
    pub(super) tf_subscribed: Mutex<bool>,
}

impl Drop for Link {
    fn drop(&mut self) {
        for r in &self.readers {
            r.abort();
        }
        for r in self
            .cameras
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .iter()
        {
            r.abort();
        }
    }
}

/// Subscribes to the arm's camera image and info (once per link).
pub(super) async fn subscribe_camera(
    link: &Link,
    arm: Arm,
    shared: &Arc<Mutex<Shared>>,
) -> Result<(), String> {
    let i = idx(arm);
    if link
        .camera_subscribed
        .lock()
        .unwrap_or_else(|p| p.into_inner())[i]
    {
        return Ok(());
    }
    let e = |t: String, e: roslibrust::ros1::NodeError| format!("registering {t}: {e}");
    let mut image = link
        .node
        .subscribe::<sensor_msgs::Image>(&topics::camera_image(arm), 2)
        .await
        .map_err(|err| e(topics::camera_image(arm), err))?;
    let mut info = link
        .node
        .subscribe::<sensor_msgs::CameraInfo>(&topics::camera_info(arm), 2)
        .await
        .map_err(|err| e(topics::camera_info(arm), err))?;
    let (s1, s2) = (shared.clone(), shared.clone());
    let readers = [
        tokio::spawn(async move {
            while let Some(m) = image.next().await {
                if let Ok(m) = m {
                    lock(&s1).images[i] = Some((m, Instant::now()));
                }
            }
        }),
        tokio::spawn(async move {
            while let Some(m) = info.next().await {
                if let Ok(m) = m {
                    lock(&s2).infos[i] = Some(m);
                }
            }
        }),
    ];
    link.cameras
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .extend(readers);
    link.camera_subscribed
        .lock()
        .unwrap_or_else(|p| p.into_inner())[i] = true;
    Ok(())
}

/// Subscribes to `/tf` (once per link); every transform goes into the shared tree.
pub(super) async fn subscribe_tf(link: &Link, shared: &Arc<Mutex<Shared>>) -> Result<(), String> {
    if *link.tf_subscribed.lock().unwrap_or_else(|p| p.into_inner()) {
        return Ok(());
    }
    let mut sub = link
        .node
        .subscribe::<tf2_msgs::TFMessage>(topics::TF, 100)
        .await
        .map_err(|e| format!("registering {}: {e}", topics::TF))?;
    let shared = shared.clone();
    let reader = tokio::spawn(async move {
        while let Some(m) = sub.next().await {
            let Ok(m) = m else { continue };
            let now = Instant::now();
            let mut s = lock(&shared);
            for t in &m.transforms {
                let stored = isometry_from_msg(&t.transform)
                    .map_err(|reason| TfError::BadTransform {
                        parent: t.header.frame_id.clone(),
                        child: t.child_frame_id.clone(),
                        reason,
                    })
                    .and_then(|X| s.tf.insert(&t.header.frame_id, &t.child_frame_id, X, now));
                if let Err(e) = stored {
                    s.tf_refused = Some(e.to_string());
                }
            }
        }
    });
    link.cameras
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .push(reader);
    *link.tf_subscribed.lock().unwrap_or_else(|p| p.into_inner()) = true;
    Ok(())
}

/// The index of `arm` in the per-arm arrays (left 0, right 1).
pub(super) fn idx(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

/// Locks the shared state, whether or not a reader panicked while holding it.
pub(super) fn lock(s: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    // A panicked reader task leaves consistent data (whole-field writes): keep going.
    s.lock().unwrap_or_else(|p| p.into_inner())
}

/// A [`RobotError::LostConnection`] with `detail`.
pub(super) fn lost(detail: impl Into<String>) -> RobotError {
    RobotError::LostConnection {
        detail: detail.into(),
    }
}

/// Registers a new node with the master: every subscription and publisher, and the latched
/// command timeout.
async fn connect_link(options: &RosOptions, shared: &Arc<Mutex<Shared>>) -> Result<Link, String> {
    let node = NodeHandle::new(&options.master_uri, &options.node_name)
        .await
        .map_err(|e| format!("cannot reach the ROS master at {}: {e}", options.master_uri))?;
    let e = |t: &str, e: roslibrust::ros1::NodeError| format!("registering {t}: {e}");
    macro_rules! adv {
        ($ty:ty, $topic:expr, $latch:expr) => {{
            let t: String = $topic;
            node.advertise::<$ty>(&t, 10, $latch)
                .await
                .map_err(|err| e(&t, err))?
        }};
    }
    let mut readers = Vec::new();
    macro_rules! sub {
        ($ty:ty, $topic:expr, |$s:ident, $m:ident| $body:expr) => {{
            let t: String = $topic;
            let mut sub = node
                .subscribe::<$ty>(&t, 10)
                .await
                .map_err(|err| e(&t, err))?;
            let shared = shared.clone();
            readers.push(tokio::spawn(async move {
                while let Some(msg) = sub.next().await {
                    if let Ok($m) = msg {
                        let mut $s = lock(&shared);
                        $body;
                    }
                }
            }));
        }};
    }
    sub!(
        sensor_msgs::JointState,
        topics::JOINT_STATES.into(),
        |s, m| {
            let now = Instant::now();
            for (i, n) in m.name.iter().enumerate() {
                let p = m.position.get(i).copied().unwrap_or(f64::NAN);
                let v = m.velocity.get(i).copied().unwrap_or(0.0);
                let f = m.effort.get(i).copied().unwrap_or(0.0);
                s.joints.insert(n.clone(), (p, v, f, now));
            }
        }
    );
    sub!(bcm::AssemblyState, topics::ROBOT_STATE.into(), |s, m| {
        s.assembly = Some((m, Instant::now()))
    });
    for arm in Arm::BOTH {
        let i = idx(arm);
        sub!(bcm::EndEffectorState, topics::gripper_state(arm), |s, m| {
            s.grippers[i] = Some((m, Instant::now()))
        });
        sub!(bcm::EndpointState, topics::endpoint_state(arm), |s, m| {
            s.endpoints[i] = Some((m, Instant::now()))
        });
    }
    let link = Link {
        joint_command: [
            adv!(bcm::JointCommand, topics::joint_command(Arm::Left), false),
            adv!(bcm::JointCommand, topics::joint_command(Arm::Right), false),
        ],
        command_order: [tokio::sync::Mutex::new(()), tokio::sync::Mutex::new(())],
        command_timeout: [
            adv!(
                std_msgs::Float64,
                topics::joint_command_timeout(Arm::Left),
                true
            ),
            adv!(
                std_msgs::Float64,
                topics::joint_command_timeout(Arm::Right),
                true
            ),
        ],
        speed_ratio: [
            adv!(std_msgs::Float64, topics::set_speed_ratio(Arm::Left), true),
            adv!(std_msgs::Float64, topics::set_speed_ratio(Arm::Right), true),
        ],
        enable: adv!(std_msgs::Bool, topics::SET_SUPER_ENABLE.into(), false),
        stop: adv!(std_msgs::Empty, topics::SET_SUPER_STOP.into(), false),
        reset: adv!(std_msgs::Empty, topics::SET_SUPER_RESET.into(), false),
        gripper: [
            adv!(
                bcm::EndEffectorCommand,
                topics::gripper_command(Arm::Left),
                false
            ),
            adv!(
                bcm::EndEffectorCommand,
                topics::gripper_command(Arm::Right),
                false
            ),
        ],
        readers,
        cameras: Mutex::new(Vec::new()),
        camera_subscribed: Mutex::new([false; 2]),
        tf_subscribed: Mutex::new(false),
        node,
    };
    let timeout = std_msgs::Float64 {
        data: options.command_timeout_s,
    };
    for p in &link.command_timeout {
        p.publish(&timeout)
            .await
            .map_err(|e| format!("publishing joint_command_timeout: {e}"))?;
    }
    Ok(link)
}

/// Keeps a link up: connects, watches the master, reports it lost when it stops answering for
/// [`RosOptions::connection_timeout_s`], and registers again when a restarted master no
/// longer knows this node.
pub(super) async fn supervise(options: RosOptions, shared: Arc<Mutex<Shared>>) {
    let period = Duration::from_millis(250);
    let timeout = Duration::from_secs_f64(options.connection_timeout_s);
    let mut watch = MasterWatch::new(&options.master_uri, &options.node_name);
    let mut unreachable_since: Option<Instant> = None;
    loop {
        let have_link = lock(&shared).link.is_some();
        if have_link {
            let view = watch
                .check(timeout, |st, me| st.is_subscribed(topics::JOINT_STATES, me))
                .await;
            match view {
                MasterView::Registered => {
                    unreachable_since = None;
                    lock(&shared).down = None;
                }
                MasterView::NotRegistered => {
                    unreachable_since = None;
                    let old = {
                        let mut s = lock(&shared);
                        s.down = Some(format!(
                            "the ROS master at {} no longer knows this node (restarted?); \
                             registering again",
                            options.master_uri
                        ));
                        s.link.take()
                    };
                    // Dropping the node unregisters it: not on this task's clock.
                    if let Some(old) = old {
                        tokio::task::spawn_blocking(move || drop(old));
                    }
                }
                MasterView::Unreachable(why) => {
                    let since = *unreachable_since.get_or_insert_with(Instant::now);
                    if since.elapsed() >= timeout {
                        lock(&shared).down = Some(format!(
                            "the ROS master at {} has not answered for {:.1} s: {why}",
                            options.master_uri,
                            since.elapsed().as_secs_f64()
                        ));
                    }
                }
            }
        } else {
            let r = tokio::time::timeout(
                Duration::from_secs_f64(options.startup_timeout_s),
                connect_link(&options, &shared),
            )
            .await;
            let mut s = lock(&shared);
            match r {
                Ok(Ok(link)) => {
                    s.link = Some(Arc::new(link));
                    s.down = None;
                }
                Ok(Err(e)) => s.down = Some(e),
                Err(_) => {
                    s.down = Some(format!(
                        "registering with the ROS master at {} took over {} s",
                        options.master_uri, options.startup_timeout_s
                    ))
                }
            }
        }
        tokio::time::sleep(period).await;
    }
}

/// The age of the arm's oldest joint state; `None` when a joint has none.
pub(super) fn arm_age(s: &Shared, arm: Arm) -> Option<Duration> {
    let mut oldest: Option<Instant> = None;
    for n in arm.joint_names() {
        let (_, _, _, t) = s.joints.get(&n)?;
        oldest = Some(oldest.map_or(*t, |o| o.min(*t)));
    }
    oldest.map(|t| t.elapsed())
}

/// Refuses a motion when the arm's joint states are missing or older than `max_age_s`.
pub(super) fn fresh_enough_to_move(s: &Shared, arm: Arm, max_age_s: f64) -> Result<(), RobotError> {
    let age = arm_age(s, arm);
    if age.is_none_or(|a| a.as_secs_f64() > max_age_s) {
        return Err(lost(format!(
            "{} joint states are {}; refusing to move on states older than {max_age_s} s",
            arm.name(),
            describe_age(age),
        )));
    }
    Ok(())
}

/// `"0.123 s old"`, or `"missing"`.
pub(super) fn describe_age(age: Option<Duration>) -> String {
    match age {
        Some(a) => format!("{:.3} s old", a.as_secs_f64()),
        None => "missing".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_is_refused_on_states_older_than_the_default_0_1_s() {
        let max_age = RosOptions::new("http://127.0.0.1:11311").max_state_age_s;
        assert_eq!(max_age, 0.1);
        let mut s = Shared::default();
        let missing = fresh_enough_to_move(&s, Arm::Left, max_age);
        assert!(
            matches!(&missing, Err(RobotError::LostConnection { detail }) if detail.contains("missing")),
            "{missing:?}"
        );
        let now = Instant::now();
        let old = now - Duration::from_millis(150);
        for n in Arm::Left.joint_names() {
            s.joints.insert(n, (0.0, 0.0, 0.0, now));
        }
        assert_eq!(fresh_enough_to_move(&s, Arm::Left, max_age), Ok(()));
        // One joint's state is stale: the whole arm is.
        s.joints.insert("left_w2".into(), (0.0, 0.0, 0.0, old));
        let stale = fresh_enough_to_move(&s, Arm::Left, max_age);
        assert!(
            matches!(&stale, Err(RobotError::LostConnection { detail }) if detail.contains("older than 0.1 s")),
            "{stale:?}"
        );
        // The right arm has no states at all.
        assert!(fresh_enough_to_move(&s, Arm::Right, max_age).is_err());
        assert_eq!(fresh_enough_to_move(&s, Arm::Left, 0.5), Ok(()));
    }
}
