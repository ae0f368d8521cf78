//! A stand-in Baxter: a [`SimBaxter`] behind Baxter's ROS1 interface, for tests and demos
//! without the robot (the `baxter-sim-node` binary of the apps crate runs it).
//!
//! It publishes `/robot/joint_states` (both arms and the head), each arm's `endpoint_state`,
//! `/robot/state` and the grippers' states at [`SimNodeOptions::rate_hz`], and the hand
//! camera images (rendered by the simulation) at [`SimNodeOptions::camera_rate_hz`] while
//! someone subscribes. It obeys POSITION_MODE joint commands (refusing, as the simulation
//! does, targets outside the limits), stops an arm whose commands are older than the latched
//! `joint_command_timeout` (default 0.2 s), enables on `set_super_enable`, stops on
//! `set_super_stop`, resets on `set_super_reset`, and executes gripper commands with the
//! state's id (`calibrate`, `go`, `configure`, `stop`, `no_op`), acknowledging each through
//! the state's `command_sender` and `command_sequence`. When the master goes away it keeps
//! simulating and re-registers when the master returns.
//!
//! The objects added to the simulation ([`SimBaxter::add_object`]) are gripped, carried and
//! released by the grippers as in the simulation itself, and their poses are published on
//! `/tf` as `base -> <object name>` at [`SimNodeOptions::tf_rate_hz`], as the course's visual
//! tags were.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use roslibrust::ros1::{NodeHandle, Publisher};
use tokio::sync::mpsc;

use super::master::{MasterView, MasterWatch};
use super::msgs::{baxter_core_msgs as bcm, geometry_msgs, sensor_msgs, std_msgs, tf2_msgs};
use super::tf::msg_from_isometry;
use super::topics;
use crate::description::Arm;
use crate::robot::{Robot, RobotError};
use crate::sim::SimBaxter;

/// Parameters of [`serve_sim`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimNodeOptions {
    /// The ROS master, e.g. `http://127.0.0.1:11311`.
    pub master_uri: String,
    /// The node's name (default `/baxter_sim`).
    pub node_name: String,
    /// Rate of the state topics and of the simulation steps (Hz, default 100).
    pub rate_hz: f64,
    /// Rate of the hand-camera images while subscribed (Hz, default 1; 0 = never).
    pub camera_rate_hz: f64,
    /// The grippers' end-effector id (commands with another id are ignored, as Baxter does).
    pub gripper_id: u32,
    /// Joint command timeout until one is published on `joint_command_timeout` (s, default 0.2).
    pub command_timeout_s: f64,
    /// Rate of the objects' `base -> <name>` transforms on `/tf` (Hz, default 10; 0 = never).
    pub tf_rate_hz: f64,
}

impl SimNodeOptions {
    /// Defaults for a master at `master_uri`.
    pub fn new(master_uri: &str) -> Self {
        Self {
            master_uri: master_uri.to_string(),
            node_name: "/baxter_sim".into(),
            rate_hz: 100.0,
            camera_rate_hz: 1.0,
            gripper_id: 65538,
            command_timeout_s: 0.2,
            tf_rate_hz: 10.0,
        }
    }
}

enum Incoming {
    Joint(Arm, bcm::JointCommand),
    Timeout(Arm, f64),
    Enable(bool),
    Stop,
    Reset,
    Gripper(Arm, bcm::EndEffectorCommand),
}

struct Outputs {
    _node: NodeHandle,
    joint_states: Publisher<sensor_msgs::JointState>,
    state: Publisher<bcm::AssemblyState>,
    endpoint: [Publisher<bcm::EndpointState>; 2],
    gripper: [Publisher<bcm::EndEffectorState>; 2],
    image: [Publisher<sensor_msgs::Image>; 2],
    info: [Publisher<sensor_msgs::CameraInfo>; 2],
    tf: Publisher<tf2_msgs::TFMessage>,
    readers: Vec<tokio::task::JoinHandle<()>>,
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for r in &self.readers {
            r.abort();
        }
    }
}

async fn register(
    options: &SimNodeOptions,
    tx: &mpsc::UnboundedSender<Incoming>,
) -> Result<Outputs, String> {
    let node = NodeHandle::new(&options.master_uri, &options.node_name)
        .await
        .map_err(|e| format!("cannot reach the ROS master at {}: {e}", options.master_uri))?;
    let err = |t: &str, e: roslibrust::ros1::NodeError| format!("registering {t}: {e}");
    let mut readers = Vec::new();
    macro_rules! sub {
        ($ty:ty, $topic:expr, |$m:ident| $make:expr) => {{
            let t: String = $topic;
            let mut s = node
                .subscribe::<$ty>(&t, 100)
                .await
                .map_err(|e| err(&t, e))?;
            let tx = tx.clone();
            readers.push(tokio::spawn(async move {
                while let Some(m) = s.next().await {
                    if let Ok($m) = m {
                        if tx.send($make).is_err() {
                            break;
                        }
                    }
                }
            }));
        }};
    }
    macro_rules! adv {
        ($ty:ty, $topic:expr, $latch:expr) => {{
            let t: String = $topic;
            node.advertise::<$ty>(&t, 10, $latch)
                .await
                .map_err(|e| err(&t, e))?
        }};
    }
    for arm in Arm::BOTH {
        sub!(bcm::JointCommand, topics::joint_command(arm), |m| {
            Incoming::Joint(arm, m)
        });
        sub!(std_msgs::Float64, topics::joint_command_timeout(arm), |m| {
            Incoming::Timeout(arm, m.data)
        });
        sub!(bcm::EndEffectorCommand, topics::gripper_command(arm), |m| {
            Incoming::Gripper(arm, m)
        });
    }
    sub!(std_msgs::Bool, topics::SET_SUPER_ENABLE.into(), |m| {
        Incoming::Enable(m.data)
    });
    sub!(std_msgs::Empty, topics::SET_SUPER_STOP.into(), |_m| {
        Incoming::Stop
    });
    sub!(std_msgs::Empty, topics::SET_SUPER_RESET.into(), |_m| {
        Incoming::Reset
    });
    Ok(Outputs {
        joint_states: adv!(sensor_msgs::JointState, topics::JOINT_STATES.into(), false),
        state: adv!(bcm::AssemblyState, topics::ROBOT_STATE.into(), true),
        endpoint: [
            adv!(bcm::EndpointState, topics::endpoint_state(Arm::Left), false),
            adv!(
                bcm::EndpointState,
                topics::endpoint_state(Arm::Right),
                false
            ),
        ],
        gripper: [
            adv!(
                bcm::EndEffectorState,
                topics::gripper_state(Arm::Left),
                false
            ),
            adv!(
                bcm::EndEffectorState,
                topics::gripper_state(Arm::Right),
                false
            ),
        ],
        image: [
            adv!(sensor_msgs::Image, topics::camera_image(Arm::Left), false),
            adv!(sensor_msgs::Image, topics::camera_image(Arm::Right), false),
        ],
        info: [
            adv!(
                sensor_msgs::CameraInfo,
                topics::camera_info(Arm::Left),
                false
            ),
            adv!(
                sensor_msgs::CameraInfo,
                topics::camera_info(Arm::Right),
                false
            ),
        ],
        tf: adv!(tf2_msgs::TFMessage, topics::TF.into(), false),
        readers,
        _node: node,
    })
}

#[derive(Default, Clone)]
struct Handled {
    command: String,
    sender: String,
    sequence: u32,
    error: bool,
    detail: String,
}

struct Node {
    sim: SimBaxter,
    options: SimNodeOptions,
    timeout_s: [f64; 2],
    last_command: [Option<Instant>; 2],
    handled: [Handled; 2],
    seq: u32,
}

fn idx(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

fn now_stamp() -> roslibrust::codegen::integral_types::Time {
    std::time::SystemTime::now().try_into().unwrap_or_default()
}

impl Node {
    fn apply(&mut self, m: Incoming) {
        match m {
            Incoming::Joint(arm, c) => {
                if c.mode != bcm::JointCommand::POSITION_MODE {
                    return;
                }
                let names = arm.joint_names();
                let q: Option<Vec<f64>> = names
                    .iter()
                    .map(|n| {
                        let k = c.names.iter().position(|x| x == n)?;
                        c.command.get(k).copied()
                    })
                    .collect();
                // The robot ignores commands it cannot execute (disabled, outside limits).
                if let Some(q) = q
                    && self.sim.command_joint_positions(arm, &q).is_ok()
                {
                    self.last_command[idx(arm)] = Some(Instant::now());
                }
            }
            Incoming::Timeout(arm, t) => {
                if t.is_finite() && t > 0.0 {
                    self.timeout_s[idx(arm)] = t;
                }
            }
            Incoming::Enable(true) => {
                let _ = self.sim.enable();
            }
            Incoming::Enable(false) => {
                let _ = self.sim.disable();
            }
            Incoming::Stop => self.sim.trigger_estop(),
            Incoming::Reset => self.sim.reset(),
            Incoming::Gripper(arm, c) => {
                if c.id != self.options.gripper_id {
                    return;
                }
                let result = self.gripper(arm, &c);
                self.handled[idx(arm)] = Handled {
                    command: c.command.clone(),
                    sender: c.sender.clone(),
                    sequence: c.sequence,
                    error: result.is_err(),
                    detail: result.err().map(|e| e.to_string()).unwrap_or_default(),
                };
            }
        }
    }

    fn gripper(&mut self, arm: Arm, c: &bcm::EndEffectorCommand) -> Result<(), RobotError> {
        let args = || -> Result<serde_json::Value, RobotError> {
            serde_json::from_str(&c.args).map_err(|e| {
                RobotError::InvalidCommand(format!("args {:?} are not JSON: {e}", c.args))
            })
        };
        match c.command.as_str() {
            bcm::EndEffectorCommand::CMD_CALIBRATE => self.sim.gripper_calibrate(arm),
            bcm::EndEffectorCommand::CMD_GO => {
                let p = args()?
                    .get("position")
                    .and_then(serde_json::Value::as_f64)
                    .ok_or_else(|| {
                        RobotError::InvalidCommand(format!(
                            "go args {:?}; expected {{\"position\": 0..100}}",
                            c.args
                        ))
                    })?;
                self.sim.gripper_set_position(arm, p)
            }
            bcm::EndEffectorCommand::CMD_CONFIGURE => {
                let v = args()?;
                let obj = v.as_object().ok_or_else(|| {
                    RobotError::InvalidCommand(format!(
                        "configure args {:?}; expected an object",
                        c.args
                    ))
                })?;
                for (k, x) in obj {
                    if !x.as_f64().is_some_and(|x| (0.0..=100.0).contains(&x)) {
                        return Err(RobotError::InvalidCommand(format!(
                            "configure `{k}` = {x}; expected 0..100 percent"
                        )));
                    }
                }
                Ok(())
            }
            bcm::EndEffectorCommand::CMD_STOP => {
                let s = self.sim.gripper_state(arm)?;
                if s.calibrated && !s.gripping {
                    self.sim.gripper_set_position(arm, s.position_percent)?;
                }
                Ok(())
            }
            bcm::EndEffectorCommand::CMD_NO_OP => Ok(()),
            other => Err(RobotError::Unsupported(format!(
                "gripper command `{other}` in the stand-in"
            ))),
        }
    }

    fn enforce_timeouts(&mut self) {
        for arm in Arm::BOTH {
            let i = idx(arm);
            if let Some(t) = self.last_command[i]
                && t.elapsed().as_secs_f64() > self.timeout_s[i]
            {
                // Hold where it is, as Baxter does when the command stream stops.
                if let Ok(s) = self.sim.joint_state(arm) {
                    let _ = self.sim.set_joint_positions(arm, s.positions.as_slice());
                }
                self.last_command[i] = None;
            }
        }
    }

    fn joint_states(&mut self) -> sensor_msgs::JointState {
        self.seq = self.seq.wrapping_add(1);
        let mut m = sensor_msgs::JointState {
            header: std_msgs::Header {
                seq: self.seq,
                stamp: now_stamp(),
                frame_id: String::new(),
            },
            name: vec!["head_pan".into()],
            position: vec![0.0],
            velocity: vec![0.0],
            effort: vec![0.0],
        };
        for arm in Arm::BOTH {
            if let Ok(s) = self.sim.joint_state(arm) {
                m.name.extend(s.names);
                m.position.extend(s.positions.iter());
                m.velocity.extend(s.velocities.iter());
                m.effort.extend(s.efforts.iter());
            }
        }
        m
    }

    fn assembly(&mut self) -> bcm::AssemblyState {
        let stopped = self.sim.is_estopped();
        let enabled = self.sim.is_enabled().unwrap_or(false);
        bcm::AssemblyState {
            // The stand-in never homes: ready exactly when enabled and not stopped.
            ready: enabled && !stopped,
            enabled,
            stopped,
            error: false,
            estop_button: u8::from(stopped),
            estop_source: u8::from(stopped),
        }
    }

    fn endpoint(&self, arm: Arm) -> bcm::EndpointState {
        let X_BE = self.sim.gripper_pose(arm);
        let t = X_BE.translation.vector;
        let r = X_BE.rotation;
        bcm::EndpointState {
            header: std_msgs::Header {
                seq: self.seq,
                stamp: now_stamp(),
                frame_id: "base".into(),
            },
            pose: geometry_msgs::Pose {
                position: geometry_msgs::Point {
                    x: t.x,
                    y: t.y,
                    z: t.z,
                },
                orientation: geometry_msgs::Quaternion {
                    x: r.i,
                    y: r.j,
                    z: r.k,
                    w: r.w,
                },
            },
            ..Default::default()
        }
    }

    /// `base -> <name>` for every object, at its current pose.
    fn object_transforms(&self) -> tf2_msgs::TFMessage {
        let stamp = now_stamp();
        tf2_msgs::TFMessage {
            transforms: self
                .sim
                .objects()
                .iter()
                .map(|o| geometry_msgs::TransformStamped {
                    header: std_msgs::Header {
                        seq: self.seq,
                        stamp: stamp.clone(),
                        frame_id: "base".into(),
                    },
                    child_frame_id: o.name.clone(),
                    transform: msg_from_isometry(&o.X_BO),
                })
                .collect(),
        }
    }

    fn gripper_state(&mut self, arm: Arm) -> bcm::EndEffectorState {
        let g = self.sim.gripper_state(arm).ok();
        let h = &self.handled[idx(arm)];
        let b = |v: bool| u8::from(v);
        let g = g.unwrap_or(crate::robot::GripperState {
            position_percent: 0.0,
            force_percent: 0.0,
            gripping: false,
            missed: false,
            moving: false,
            calibrated: false,
        });
        bcm::EndEffectorState {
            timestamp: now_stamp(),
            id: self.options.gripper_id,
            enabled: b(self.sim.is_enabled().unwrap_or(false)),
            calibrated: b(g.calibrated),
            ready: b(!g.moving),
            moving: b(g.moving),
            gripping: b(g.gripping),
            missed: b(g.missed),
            error: b(h.error),
            reverse: 0,
            position: g.position_percent as f32,
            force: g.force_percent as f32,
            state: if h.detail.is_empty() {
                String::new()
            } else {
                serde_json::json!({ "error": h.detail }).to_string()
            },
            command: h.command.clone(),
            command_sender: h.sender.clone(),
            command_sequence: h.sequence,
        }
    }
}

/// Renders the arm's hand camera of `sim` (a copy: rendering is slow and must not hold up
/// the 100 Hz states) as `image` and `camera_info` messages.
fn camera(
    mut sim: SimBaxter,
    arm: Arm,
    seq: u32,
) -> Option<(sensor_msgs::Image, sensor_msgs::CameraInfo)> {
    let img = sim.camera_image(arm).ok()?;
    let header = std_msgs::Header {
        seq,
        stamp: now_stamp(),
        frame_id: arm.camera_link(),
    };
    let k = img.intrinsics;
    let info = sensor_msgs::CameraInfo {
        header: header.clone(),
        height: img.height,
        width: img.width,
        distortion_model: "plumb_bob".into(),
        D: vec![0.0; 5],
        K: [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        R: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P: [
            k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
        ],
        ..Default::default()
    };
    let bpp = img.encoding.bytes_per_pixel() as u32;
    let encoding = match bpp {
        1 => "mono8",
        4 => "bgra8",
        _ => "rgb8",
    };
    let msg = sensor_msgs::Image {
        header,
        height: img.height,
        width: img.width,
        encoding: encoding.into(),
        is_bigendian: 0,
        step: img.width * bpp,
        data: img.data,
    };
    Some((msg, info))
}

/// Runs `sim` behind Baxter's ROS interface until the returned future is dropped.
///
/// The simulation should be built with `command_timeout_s: None`: the node applies Baxter's
/// (wall-clock) command timeout itself. Fails only when the master cannot be reached at the
/// start; later losses of the master are survived: peers that are connected keep being
/// served, and the node registers again when a restarted master no longer knows it.
pub async fn serve_sim(sim: SimBaxter, options: SimNodeOptions) -> Result<(), RobotError> {
    if !(options.rate_hz.is_finite() && options.rate_hz > 0.0) {
        return Err(RobotError::InvalidCommand(format!(
            "rate_hz must be finite and > 0, got {}",
            options.rate_hz
        )));
    }
    if !(options.tf_rate_hz.is_finite() && options.tf_rate_hz >= 0.0) {
        return Err(RobotError::InvalidCommand(format!(
            "tf_rate_hz must be finite and >= 0, got {}",
            options.tf_rate_hz
        )));
    }
    let (tx, mut rx) = mpsc::unbounded_channel();
    let first = register(&options, &tx)
        .await
        .map_err(|detail| RobotError::LostConnection { detail })?;
    let outputs = Arc::new(Mutex::new(Some(Arc::new(first))));
    // Registration is slow (one master call per topic): never on the publishing clock.
    let supervisor = tokio::spawn(supervise(options.clone(), tx, outputs.clone()));
    let _abort = AbortOnDrop(supervisor);
    let mut node = Node {
        timeout_s: [options.command_timeout_s; 2],
        sim,
        options,
        last_command: [None, None],
        handled: Default::default(),
        seq: 0,
    };
    let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / node.options.rate_hz));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut last = Instant::now();
    let mut last_camera = Instant::now();
    let mut last_tf: Option<Instant> = None;
    let rendering = Arc::new(AtomicBool::new(false));
    loop {
        tick.tick().await;
        while let Ok(m) = rx.try_recv() {
            node.apply(m);
        }
        node.enforce_timeouts();
        let dt = last.elapsed().as_secs_f64().min(0.1);
        last = Instant::now();
        let _ = node.sim.advance(dt);
        let current = outputs.lock().unwrap_or_else(|p| p.into_inner()).clone();
        let Some(o) = current else { continue };
        let js = node.joint_states();
        let _ = o.joint_states.publish(&js).await;
        let st = node.assembly();
        let _ = o.state.publish(&st).await;
        for arm in Arm::BOTH {
            let e = node.endpoint(arm);
            let _ = o.endpoint[idx(arm)].publish(&e).await;
            let g = node.gripper_state(arm);
            let _ = o.gripper[idx(arm)].publish(&g).await;
        }
        let tf_due = node.options.tf_rate_hz > 0.0
            && last_tf.is_none_or(|t| t.elapsed().as_secs_f64() >= 1.0 / node.options.tf_rate_hz);
        if tf_due && !node.sim.objects().is_empty() {
            last_tf = Some(Instant::now());
            let m = node.object_transforms();
            let _ = o.tf.publish(&m).await;
        }
        let cam_period = if node.options.camera_rate_hz > 0.0 {
            1.0 / node.options.camera_rate_hz
        } else {
            f64::INFINITY
        };
        if last_camera.elapsed().as_secs_f64() >= cam_period && !rendering.load(Ordering::Acquire) {
            last_camera = Instant::now();
            let arms: Vec<Arm> = Arm::BOTH
                .into_iter()
                .filter(|&arm| o.image[idx(arm)].has_connected_clients())
                .collect();
            if !arms.is_empty() {
                rendering.store(true, Ordering::Release);
                let (sim, seq, o, rendering) =
                    (node.sim.clone(), node.seq, o.clone(), rendering.clone());
                tokio::spawn(async move {
                    for arm in arms {
                        let sim = sim.clone();
                        let frame = tokio::task::spawn_blocking(move || camera(sim, arm, seq))
                            .await
                            .ok()
                            .flatten();
                        if let Some((img, info)) = frame {
                            let _ = o.info[idx(arm)].publish(&info).await;
                            let _ = o.image[idx(arm)].publish(&img).await;
                        }
                    }
                    rendering.store(false, Ordering::Release);
                });
            }
        }
    }
}

struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Registers again when the master answers but no longer lists this node as the publisher of
/// the joint states (it was restarted).
async fn supervise(
    options: SimNodeOptions,
    tx: mpsc::UnboundedSender<Incoming>,
    outputs: Arc<Mutex<Option<Arc<Outputs>>>>,
) {
    let mut watch = MasterWatch::new(&options.master_uri, &options.node_name);
    loop {
        tokio::time::sleep(Duration::from_millis(500)).await;
        let view = watch
            .check(Duration::from_secs(1), |st, me| {
                st.is_publishing(topics::JOINT_STATES, me)
            })
            .await;
        if let MasterView::NotRegistered = view {
            let old = outputs.lock().unwrap_or_else(|p| p.into_inner()).take();
            if let Some(old) = old {
                tokio::task::spawn_blocking(move || drop(old));
            }
            if let Ok(o) = register(&options, &tx).await {
                *outputs.lock().unwrap_or_else(|p| p.into_inner()) = Some(Arc::new(o));
            }
        }
    }
}

/// [`serve_sim`] on a runtime of its own, blocking the calling thread (for a binary's `main`).
pub fn run_sim(sim: SimBaxter, options: SimNodeOptions) -> Result<(), RobotError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .thread_name("baxter-sim-node")
        .build()
        .map_err(|e| RobotError::Fault(format!("starting the ROS runtime: {e}")))?;
    runtime.block_on(serve_sim(sim, options))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{SimConfig, SimObject};
    use nalgebra::{Isometry3, Vector3};

    #[test]
    fn objects_are_published_as_base_to_name_transforms() {
        let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
        let X_BO = Isometry3::new(Vector3::new(0.7, 0.3, -0.18), Vector3::z() * 0.4);
        sim.add_object(SimObject::cuboid("box", Vector3::repeat(0.04), X_BO))
            .unwrap();
        let options = SimNodeOptions::new("http://127.0.0.1:11311");
        assert_eq!(options.tf_rate_hz, 10.0);
        let node = Node {
            sim,
            timeout_s: [0.2; 2],
            options,
            last_command: [None, None],
            handled: Default::default(),
            seq: 7,
        };
        let m = node.object_transforms();
        assert_eq!(m.transforms.len(), 1);
        let t = &m.transforms[0];
        assert_eq!(
            (t.header.frame_id.as_str(), t.child_frame_id.as_str()),
            ("base", "box")
        );
        let back = super::super::tf::isometry_from_msg(&t.transform).unwrap();
        assert!((back.translation.vector - X_BO.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&X_BO.rotation) < 1e-12);
    }
}
