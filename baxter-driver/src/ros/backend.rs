//! [`RosBaxter`]: the [`Robot`] trait over Baxter's own ROS1 topics.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use nalgebra::{DVector, Isometry3, Quaternion, Translation3, UnitQuaternion};
use roslibrust::RosMessageType;
use roslibrust::ros1::{NodeHandle, Publisher};
use tokio::runtime::Runtime;
use tokio::task::JoinHandle;

use super::master::{MasterView, MasterWatch};
use super::msgs::{baxter_core_msgs as bcm, sensor_msgs, std_msgs, tf2_msgs};
use super::tf::{TfError, TfTree, isometry_from_msg};
use super::topics;
use crate::description::{Arm, BaxterModel};
use crate::robot::{
    CameraIntrinsics, GripperState, Image, ImageEncoding, JointState, Robot, RobotError,
    check_command,
};

/// Parameters of a [`RosBaxter`] connection.
#[derive(Debug, Clone, PartialEq)]
pub struct RosOptions {
    /// The ROS master, e.g. `http://127.0.0.1:11311`.
    pub master_uri: String,
    /// This node's name (global).
    pub node_name: String,
    /// Joint states older than this refuse a motion command (s, default 0.1).
    pub max_state_age_s: f64,
    /// How long [`RosBaxter::connect`] waits for the master and the robot's first states
    /// (s, default 5).
    pub startup_timeout_s: f64,
    /// States (joint, robot, gripper) older than this, or a master that does not answer for
    /// this long, count as a lost connection (s, default 1).
    pub connection_timeout_s: f64,
    /// How long [`Robot::enable`] publishes `set_super_enable` before giving up (s, default 5).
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

    fn validate(&self) -> Result<(), RobotError> {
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

#[derive(Default)]
struct Shared {
    /// name → (position, velocity, effort, received).
    joints: HashMap<String, (f64, f64, f64, Instant)>,
    assembly: Option<(bcm::AssemblyState, Instant)>,
    grippers: [Option<(bcm::EndEffectorState, Instant)>; 2],
    endpoints: [Option<(bcm::EndpointState, Instant)>; 2],
    images: [Option<(sensor_msgs::Image, Instant)>; 2],
    infos: [Option<sensor_msgs::CameraInfo>; 2],
    /// The newest transform of every frame on `/tf` (once subscribed).
    tf: TfTree,
    /// The last `/tf` transform refused, for error messages.
    tf_refused: Option<String>,
    /// The target in force, per arm: held at the stream rate when no new one comes.
    commands: [Option<Vec<f64>>; 2],
    /// When [`RosBaxter::command_joint_positions`] last published each arm's target: the
    /// streamer holds it only once that is [`RosOptions::hold_after_s`] old, so a trajectory's
    /// samples go out once each instead of once more by the streamer.
    commanded_at: [Option<Instant>; 2],
    /// A fault seen by the streamer: reported by the next call, cleared by enable/reset.
    fault: Option<RobotError>,
    link: Option<Arc<Link>>,
    /// Why the link is down, when it is.
    down: Option<String>,
    sequence: u32,
}

struct Link {
    /// Keeps the node (and so every registration) alive.
    node: NodeHandle,
    joint_command: [Publisher<bcm::JointCommand>; 2],
    /// Held while publishing on `joint_command` and updating the arm's target: a hold of the
    /// old target decided just before a new command must not go out after it.
    command_order: [tokio::sync::Mutex<()>; 2],
    command_timeout: [Publisher<std_msgs::Float64>; 2],
    speed_ratio: [Publisher<std_msgs::Float64>; 2],
    enable: Publisher<std_msgs::Bool>,
    stop: Publisher<std_msgs::Empty>,
    reset: Publisher<std_msgs::Empty>,
    gripper: [Publisher<bcm::EndEffectorCommand>; 2],
    readers: Vec<JoinHandle<()>>,
    /// Camera readers, started by the first [`Robot::camera_image`] of each arm: a camera
    /// subscription makes the robot send ~1 MB images, so none is made until asked for.
    cameras: Mutex<Vec<JoinHandle<()>>>,
    camera_subscribed: Mutex<[bool; 2]>,
    /// `/tf` is subscribed by the first [`RosBaxter::lookup_transform`] (its reader joins
    /// `cameras`): on a robot it carries every link at 100 Hz or more.
    tf_subscribed: Mutex<bool>,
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
async fn subscribe_camera(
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
async fn subscribe_tf(link: &Link, shared: &Arc<Mutex<Shared>>) -> Result<(), String> {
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

fn idx(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

fn lock(s: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    // A panicked reader task leaves consistent data (whole-field writes): keep going.
    s.lock().unwrap_or_else(|p| p.into_inner())
}

/// Baxter over ROS1: implements [`Robot`] on the robot's own topics (see the module docs of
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
    model: BaxterModel,
    options: RosOptions,
    shared: Arc<Mutex<Shared>>,
    runtime: Runtime,
    start: Instant,
    sender: String,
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

fn lost(detail: impl Into<String>) -> RobotError {
    RobotError::LostConnection {
        detail: detail.into(),
    }
}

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
async fn supervise(options: RosOptions, shared: Arc<Mutex<Shared>>) {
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

/// Whether the streamer should republish a target commanded at `commanded_at` (`None`: never
/// published by a command) at `now`.
fn hold_due(commanded_at: Option<Instant>, now: Instant, hold_after: Duration) -> bool {
    commanded_at.is_none_or(|t| now.saturating_duration_since(t) >= hold_after)
}

/// Checks, at the stream rate, the robot state and joint states while a target is in force
/// (and stops streaming on a stop, an error or stale states); holds each arm's target, i.e.
/// republishes it, when no new command has been published for [`RosOptions::hold_after_s`].
async fn stream(options: RosOptions, shared: Arc<Mutex<Shared>>) {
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
async fn publish_within<T: RosMessageType>(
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

fn joint_command_msg(arm: Arm, q: &[f64]) -> bcm::JointCommand {
    bcm::JointCommand {
        mode: bcm::JointCommand::POSITION_MODE,
        command: q.to_vec(),
        names: arm.joint_names().to_vec(),
    }
}

fn arm_age(s: &Shared, arm: Arm) -> Option<Duration> {
    let mut oldest: Option<Instant> = None;
    for n in arm.joint_names() {
        let (_, _, _, t) = s.joints.get(&n)?;
        oldest = Some(oldest.map_or(*t, |o| o.min(*t)));
    }
    oldest.map(|t| t.elapsed())
}

/// Refuses a motion when the arm's joint states are missing or older than `max_age_s`.
fn fresh_enough_to_move(s: &Shared, arm: Arm, max_age_s: f64) -> Result<(), RobotError> {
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

fn describe_age(age: Option<Duration>) -> String {
    match age {
        Some(a) => format!("{:.3} s old", a.as_secs_f64()),
        None => "missing".into(),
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

    fn link(&self) -> Result<Arc<Link>, RobotError> {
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

    fn take_fault(&self) -> Result<(), RobotError> {
        match lock(&self.shared).fault.take() {
            Some(f) => Err(f),
            None => Ok(()),
        }
    }

    fn publish<T: RosMessageType>(
        &self,
        pick: impl FnOnce(&Link) -> &Publisher<T>,
        msg: &T,
    ) -> Result<(), RobotError> {
        let link = self.link()?;
        let wait = Duration::from_secs_f64(self.options.connection_timeout_s);
        self.runtime
            .block_on(publish_within(pick(&link), msg, wait))
    }

    fn assembly(&self) -> Result<bcm::AssemblyState, RobotError> {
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
    fn poll<T>(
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
        let (p, o) = (&e.pose.position, &e.pose.orientation);
        let q = Quaternion::new(o.w, o.x, o.y, o.z);
        if !(q.norm() > 0.5 && [p.x, p.y, p.z].iter().all(|v| v.is_finite())) {
            return Err(RobotError::Fault(format!(
                "{} has an invalid pose",
                topics::endpoint_state(arm)
            )));
        }
        Ok(Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z),
            UnitQuaternion::from_quaternion(q),
        ))
    }

    fn gripper_msg(&self, arm: Arm) -> Result<bcm::EndEffectorState, RobotError> {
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

    fn image_from_msg(
        &self,
        arm: Arm,
        m: &sensor_msgs::Image,
        info: &sensor_msgs::CameraInfo,
        stamp_s: f64,
        q: &[f64],
    ) -> Result<Image, RobotError> {
        let encoding = match m.encoding.as_str() {
            "rgb8" => ImageEncoding::Rgb8,
            "bgra8" => ImageEncoding::Bgra8,
            "mono8" => ImageEncoding::Mono8,
            other => {
                return Err(RobotError::Unsupported(format!(
                    "image encoding `{other}`; expected rgb8, bgra8 or mono8"
                )));
            }
        };
        let row = m.width as usize * encoding.bytes_per_pixel();
        let step = m.step as usize;
        if step < row || m.data.len() < step * m.height as usize {
            return Err(RobotError::Fault(format!(
                "image {}x{} step {} has {} bytes; expected at least {}",
                m.width,
                m.height,
                m.step,
                m.data.len(),
                step * m.height as usize
            )));
        }
        let mut data = Vec::with_capacity(row * m.height as usize);
        for r in 0..m.height as usize {
            data.extend_from_slice(&m.data[r * step..r * step + row]);
        }
        let k = &info.K;
        let chain = self.model.arm(arm);
        let cam = chain
            .frame_id(&arm.camera_link())
            .map_err(|e| RobotError::Fault(format!("camera frame: {e}")))?;
        let X_BC = chain.frame_pose_unchecked(q, cam);
        Ok(Image {
            width: m.width,
            height: m.height,
            encoding,
            data,
            intrinsics: CameraIntrinsics {
                fx: k[0],
                fy: k[4],
                cx: k[2],
                cy: k[5],
            },
            X_BC,
            stamp_s,
        })
    }
}

impl Robot for RosBaxter {
    fn model(&self) -> &BaxterModel {
        &self.model
    }

    /// Publishes `set_super_enable` true every 50 ms until `/robot/state` says enabled
    /// (at most [`RosOptions::enable_timeout_s`]); a stopped robot is [`RobotError::EStop`].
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
    /// [`RosOptions::connection_timeout_s`].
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
    /// [`RosOptions::hold_after_s`] on, at the stream rate) until the next command.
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
        let g = self.gripper_msg(arm)?;
        Ok(GripperState {
            position_percent: f64::from(g.position),
            force_percent: f64::from(g.force),
            gripping: g.gripping == 1,
            missed: g.missed == 1,
            moving: g.moving == 1,
            calibrated: g.calibrated == 1,
        })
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
        self.image_from_msg(arm, &m, &info, stamp, q.positions.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn no_master_is_a_typed_error_within_the_timeout() {
        let mut o = RosOptions::new("http://127.0.0.1:9");
        o.startup_timeout_s = 0.5;
        let t0 = Instant::now();
        let r = RosBaxter::connect(o);
        assert!(matches!(r, Err(RobotError::LostConnection { .. })), "{r:?}");
        assert!(t0.elapsed() < Duration::from_secs(3));
    }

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

    #[test]
    fn joint_command_is_position_mode_with_names() {
        let m = joint_command_msg(Arm::Left, &[0.1; 7]);
        assert_eq!(m.mode, 1);
        assert_eq!(m.names[0], "left_s0");
        assert_eq!(m.names[6], "left_w2");
        assert_eq!(m.command, vec![0.1; 7]);
    }
}
