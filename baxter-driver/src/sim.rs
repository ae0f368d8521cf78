//! [`SimBaxter`]: a deterministic kinematic Baxter in virtual time.
//!
//! Joints track POSITION_MODE commands through a first-order filter (time constant τ)
//! saturated at each joint's velocity limit times the speed ratio, integrated with a fixed
//! step. Commands outside the joint limits are refused. Each gripper moves its coupled
//! fingers at a finite speed; closing stops when both fingers touch an object between
//! them, which is then held and moves with the hand; opening releases it and it drops
//! straight down onto the table plane (a kinematic drop: orientation kept). A close that
//! ends fully shut without an object reports `missed`.
//!
//! The gripper's endpoint frame E is the arm's `*_gripper` link, taken as the centre between
//! the finger pads: the fingers slide along E's y axis, the pads span
//! `|x| ≤ pad_half_width_m` and `|z| ≤ pad_half_length_m` in E, and each finger is
//! `finger_thickness_m` thick behind its pad. What lies past a finger's back does not stop
//! it; an object with material where a finger is (the finger inside it) is not between them.

#![allow(non_snake_case)]

use nalgebra::{DVector, Isometry3, Matrix3, Point3, Translation3, Vector3};

use thiserror::Error;

use crate::chain::FrameId;
use crate::description::{Arm, BaxterModel, NEUTRAL};
use crate::error::ModelError;
use crate::robot::{
    CameraIntrinsics, GripperState, Image, ImageEncoding, JointState, Robot, RobotError,
    check_command,
};

/// Why a simulation could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The robot description is unusable.
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    /// A configuration parameter out of range.
    #[error("invalid simulation parameter: {0}")]
    BadConfig(String),
    /// An object with a non-finite pose or a degenerate shape.
    #[error("invalid object `{name}`: {reason}")]
    BadObject {
        /// Object name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// Collision description of a simulated object, in its own frame O.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ObjectShape {
    /// A box centred on O with these half extents along O's axes (m).
    Box {
        /// Half extents (m).
        half_extents: Vector3<f64>,
    },
    /// Surface samples `p_O` (m), each a sphere of `radius` (m): e.g. points sampled from a mesh.
    Points {
        /// Points in O (m).
        points_O: Vec<Point3<f64>>,
        /// Radius of every sample (m), about half the sample spacing.
        radius: f64,
    },
}

/// A rigid object in the simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimObject {
    /// Name (for reports).
    pub name: String,
    /// Pose of the object frame O in `base`.
    pub X_BO: Isometry3<f64>,
    /// Collision description in O.
    pub shape: ObjectShape,
    /// Colour in rendered camera images (RGB).
    pub color: [u8; 3],
}

impl SimObject {
    /// A box of full size `size` (m) at `X_BO`.
    pub fn cuboid(name: &str, size: Vector3<f64>, X_BO: Isometry3<f64>) -> Self {
        Self {
            name: name.to_string(),
            X_BO,
            shape: ObjectShape::Box {
                half_extents: size * 0.5,
            },
            color: [200, 30, 30],
        }
    }

    /// Lowest point of the object in `base` (m).
    pub fn lowest_z_B(&self) -> f64 {
        match &self.shape {
            ObjectShape::Box { half_extents } => box_corners(half_extents)
                .iter()
                .map(|c| (self.X_BO * c).z)
                .fold(f64::INFINITY, f64::min),
            ObjectShape::Points { points_O, radius } => points_O
                .iter()
                .map(|p| (self.X_BO * p).z - radius)
                .fold(f64::INFINITY, f64::min),
        }
    }
}

fn box_corners(h: &Vector3<f64>) -> [Point3<f64>; 8] {
    let mut out = [Point3::origin(); 8];
    for (i, c) in out.iter_mut().enumerate() {
        let s = |b: usize| if i & b == 0 { -1.0 } else { 1.0 };
        *c = Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z);
    }
    out
}

/// Geometry and speed of the simulated electric parallel gripper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperModel {
    /// Opening at 100 % (m).
    pub max_opening_m: f64,
    /// Opening speed of the coupled fingers (m/s).
    pub speed_m_per_s: f64,
    /// Half width of a finger pad along E's x (m).
    pub pad_half_width_m: f64,
    /// Half length of a finger pad along E's z (m).
    pub pad_half_length_m: f64,
    /// Finger thickness behind the pad along E's y (m): material there is inside the finger;
    /// further out it is behind the finger and does not touch it.
    pub finger_thickness_m: f64,
    /// Force reported while holding (percent of maximum).
    pub holding_force_percent: f64,
}

impl Default for GripperModel {
    fn default() -> Self {
        Self {
            max_opening_m: 0.1,
            speed_m_per_s: 0.1,
            pad_half_width_m: 0.01,
            pad_half_length_m: 0.015,
            finger_thickness_m: 0.0135,
            holding_force_percent: 30.0,
        }
    }
}

/// Parameters of [`SimBaxter`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Integration step (s, default 0.001).
    pub time_step_s: f64,
    /// Time constant τ of the joint command filter (s, default 0.05).
    pub filter_time_constant_s: f64,
    /// Fraction of the velocity limits joints may use, in (0, 1] (default 1).
    pub speed_ratio: f64,
    /// A joint command older than this stops the arm where it is (s; `None` = never,
    /// Baxter's default is 0.2). [`Robot::wait`] counts as streaming; [`SimBaxter::advance`] does not.
    pub command_timeout_s: Option<f64>,
    /// Height of the table top in `base` (m, default -0.2): released objects land on it.
    pub table_top_z: f64,
    /// The grippers.
    pub gripper: GripperModel,
    /// Hand camera intrinsics and size (pixels) for rendered images.
    pub camera: (u32, u32, CameraIntrinsics),
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            time_step_s: 0.001,
            filter_time_constant_s: 0.05,
            speed_ratio: 1.0,
            command_timeout_s: Some(0.2),
            table_top_z: -0.2,
            gripper: GripperModel::default(),
            camera: (
                640,
                400,
                CameraIntrinsics {
                    fx: 405.0,
                    fy: 405.0,
                    cx: 320.0,
                    cy: 200.0,
                },
            ),
        }
    }
}

#[derive(Debug, Clone)]
struct ArmSim {
    q: Vec<f64>,
    qd: Vec<f64>,
    cmd: Option<Vec<f64>>,
    cmd_time: f64,
    gripper_frame: FrameId,
    camera_frame: FrameId,
}

#[derive(Debug, Clone)]
struct GripperSim {
    opening: f64,
    target: f64,
    calibrated: bool,
    held: Option<(usize, Isometry3<f64>)>,
    missed: bool,
    moving: bool,
}

/// A deterministic kinematic simulation of Baxter implementing [`Robot`].
#[derive(Debug, Clone)]
pub struct SimBaxter {
    model: BaxterModel,
    config: SimConfig,
    time: f64,
    enabled: bool,
    estop: bool,
    arms: [ArmSim; 2],
    grippers: [GripperSim; 2],
    objects: Vec<SimObject>,
}

fn idx(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

impl SimBaxter {
    /// A simulated Baxter with the embedded model, both arms at the neutral pose,
    /// disabled, grippers open and uncalibrated, no objects.
    pub fn new(config: SimConfig) -> Result<Self, SimError> {
        Self::with_model(BaxterModel::new()?, config)
    }

    /// As [`SimBaxter::new`] with another model.
    pub fn with_model(model: BaxterModel, config: SimConfig) -> Result<Self, SimError> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::BadConfig(format!(
                    "{name} must be finite and > 0, got {v}"
                )))
            }
        };
        positive("time_step_s", config.time_step_s)?;
        positive("filter_time_constant_s", config.filter_time_constant_s)?;
        positive("gripper.max_opening_m", config.gripper.max_opening_m)?;
        positive("gripper.speed_m_per_s", config.gripper.speed_m_per_s)?;
        positive("gripper.pad_half_width_m", config.gripper.pad_half_width_m)?;
        positive(
            "gripper.finger_thickness_m",
            config.gripper.finger_thickness_m,
        )?;
        positive(
            "gripper.pad_half_length_m",
            config.gripper.pad_half_length_m,
        )?;
        if !(config.speed_ratio > 0.0 && config.speed_ratio <= 1.0) {
            return Err(SimError::BadConfig(format!(
                "speed_ratio must be in (0, 1], got {}",
                config.speed_ratio
            )));
        }
        if let Some(t) = config.command_timeout_s {
            positive("command_timeout_s", t)?;
        }
        if !config.table_top_z.is_finite() {
            return Err(SimError::BadConfig(format!(
                "table_top_z must be finite, got {}",
                config.table_top_z
            )));
        }
        let arm = |a: Arm| -> Result<ArmSim, SimError> {
            let c = model.arm(a);
            let g = c
                .frame_id(&a.gripper_link())
                .map_err(|_| ModelError::UnknownLink(a.gripper_link()))?;
            let cam = c
                .frame_id(&a.camera_link())
                .map_err(|_| ModelError::UnknownLink(a.camera_link()))?;
            Ok(ArmSim {
                q: NEUTRAL.to_vec(),
                qd: vec![0.0; 7],
                cmd: None,
                cmd_time: 0.0,
                gripper_frame: g,
                camera_frame: cam,
            })
        };
        let g = GripperSim {
            opening: config.gripper.max_opening_m,
            target: config.gripper.max_opening_m,
            calibrated: false,
            held: None,
            missed: false,
            moving: false,
        };
        Ok(Self {
            arms: [arm(Arm::Left)?, arm(Arm::Right)?],
            grippers: [g.clone(), g],
            model,
            config,
            time: 0.0,
            enabled: false,
            estop: false,
            objects: Vec::new(),
        })
    }

    /// Adds an object; returns its index. The pose must be finite and the shape
    /// non-degenerate (positive half extents; at least one finite point, radius ≥ 0).
    pub fn add_object(&mut self, object: SimObject) -> Result<usize, SimError> {
        let bad = |reason: &str| SimError::BadObject {
            name: object.name.clone(),
            reason: reason.to_string(),
        };
        let finite_pose = object.X_BO.translation.vector.iter().all(|v| v.is_finite())
            && object.X_BO.rotation.coords.iter().all(|v| v.is_finite());
        if !finite_pose {
            return Err(bad("pose is not finite; expected a finite X_BO"));
        }
        match &object.shape {
            ObjectShape::Box { half_extents } => {
                if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
                    return Err(bad("box half extents must be finite and > 0 m"));
                }
            }
            ObjectShape::Points { points_O, radius } => {
                let finite = points_O
                    .iter()
                    .all(|p| p.coords.iter().all(|v| v.is_finite()));
                if points_O.is_empty() || !finite {
                    return Err(bad("expected at least one point, all finite"));
                }
                if !(radius.is_finite() && *radius >= 0.0) {
                    return Err(bad("point radius must be finite and >= 0 m"));
                }
            }
        }
        self.objects.push(object);
        Ok(self.objects.len() - 1)
    }

    /// Whether the e-stop is pressed (see [`SimBaxter::trigger_estop`]).
    pub fn is_estopped(&self) -> bool {
        self.estop
    }

    /// The objects, in insertion order, at their current poses.
    pub fn objects(&self) -> &[SimObject] {
        &self.objects
    }

    /// Index of the object held by `arm`'s gripper, if any.
    pub fn held_object(&self, arm: Arm) -> Option<usize> {
        self.grippers[idx(arm)].held.map(|(i, _)| i)
    }

    /// Places an arm at `q` instantly (a test or scene set-up helper; limits are checked).
    pub fn set_joint_positions(&mut self, arm: Arm, q: &[f64]) -> Result<(), RobotError> {
        check_command(&self.model, arm, q)?;
        let a = &mut self.arms[idx(arm)];
        a.q.copy_from_slice(q);
        a.qd.iter_mut().for_each(|v| *v = 0.0);
        a.cmd = None;
        self.carry_held();
        Ok(())
    }

    /// Presses the e-stop: both arms stop and commands fail with [`RobotError::EStop`].
    pub fn trigger_estop(&mut self) {
        self.estop = true;
        self.enabled = false;
        for a in &mut self.arms {
            a.cmd = None;
            a.qd.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    /// Releases the e-stop (the robot stays disabled until enabled).
    pub fn reset(&mut self) {
        self.estop = false;
    }

    /// Pose of the gripper's endpoint frame E (the `*_gripper` link) in `base`, `X_BE`.
    pub fn gripper_pose(&self, arm: Arm) -> Isometry3<f64> {
        let a = &self.arms[idx(arm)];
        self.model
            .arm(arm)
            .frame_pose_unchecked(&a.q, a.gripper_frame)
    }

    /// The simulation's parameters.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Advances virtual time by `duration_s` without refreshing the command stamps
    /// (as if nobody streamed): commands older than the timeout stop the arm.
    pub fn advance(&mut self, duration_s: f64) -> Result<(), RobotError> {
        self.run(duration_s, false)
    }

    fn run(&mut self, duration_s: f64, streaming: bool) -> Result<(), RobotError> {
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(RobotError::InvalidCommand(format!(
                "wait duration must be finite and >= 0 s, got {duration_s}"
            )));
        }
        let h = self.config.time_step_s;
        let steps = (duration_s / h - 1e-9).ceil().max(0.0) as usize;
        for _ in 0..steps {
            if streaming {
                for a in &mut self.arms {
                    a.cmd_time = self.time;
                }
            }
            self.step(h);
        }
        Ok(())
    }

    fn step(&mut self, h: f64) {
        let alpha = 1.0 - (-h / self.config.filter_time_constant_s).exp();
        for arm in Arm::BOTH {
            let vmax: Vec<f64> = self
                .model
                .arm(arm)
                .velocity_limits()
                .iter()
                .map(|v| v * self.config.speed_ratio)
                .collect();
            let a = &mut self.arms[idx(arm)];
            if let (Some(t), Some(_)) = (self.config.command_timeout_s, &a.cmd)
                && self.time - a.cmd_time > t
            {
                a.cmd = None;
            }
            match (&a.cmd, self.enabled) {
                (Some(c), true) => {
                    for j in 0..7 {
                        let dq = ((c[j] - a.q[j]) * alpha).clamp(-vmax[j] * h, vmax[j] * h);
                        a.q[j] += dq;
                        a.qd[j] = dq / h;
                    }
                }
                _ => a.qd.iter_mut().for_each(|v| *v = 0.0),
            }
        }
        self.time += h;
        self.carry_held();
        for arm in Arm::BOTH {
            self.step_gripper(arm, h);
        }
    }

    fn carry_held(&mut self) {
        for arm in Arm::BOTH {
            if let Some((o, X_EO)) = self.grippers[idx(arm)].held {
                self.objects[o].X_BO = self.gripper_pose(arm) * X_EO;
            }
        }
    }

    /// Extent `[y_lo, y_hi]` (m) along E's y of object `o` between the pads, whose inner faces
    /// are `half_gap` from E: what lies inside the pad slab and within the gap. `None` when
    /// nothing is, or when a finger is in the object.
    ///
    /// A sampled surface point whose sphere reaches past a face touches it (the fingers open
    /// beside a surface the planner found clear, within the samples' radius); its centre more
    /// than half the finger's thickness past the face is inside the finger or where it came
    /// through closing from fully open. Points past the fully open finger's back, a body that
    /// goes on behind it, do not stop the fingers. A box, convex, that reaches past a face
    /// holds that finger inside it.
    fn jaw_extent(
        &self,
        X_BE: &Isometry3<f64>,
        o: &SimObject,
        half_gap: f64,
    ) -> Option<(f64, f64)> {
        let gm = &self.config.gripper;
        let X_EO = X_BE.inverse() * o.X_BO;
        match &o.shape {
            ObjectShape::Points { points_O, radius } => {
                let open_back = 0.5 * gm.max_opening_m + gm.finger_thickness_m;
                let mut lo = f64::INFINITY;
                let mut hi = f64::NEG_INFINITY;
                for p in points_O {
                    let p_E = X_EO * p;
                    // The samples lie on the surface: across the pad they count where they
                    // are; their radius closes the surface only along the closing axis.
                    if p_E.x.abs() > gm.pad_half_width_m || p_E.z.abs() > gm.pad_half_length_m {
                        continue;
                    }
                    if p_E.y.abs() - radius > open_back {
                        continue; // past the open finger's back
                    }
                    if p_E.y.abs() - half_gap > 0.5 * gm.finger_thickness_m {
                        return None; // inside the finger, or where it came through
                    }
                    lo = lo.min((p_E.y - radius).max(-half_gap));
                    hi = hi.max((p_E.y + radius).min(half_gap));
                }
                (lo <= hi).then_some((lo, hi))
            }
            ObjectShape::Box { half_extents } => {
                // Linear programme max/min y over box ∩ slab, solved by enumerating the
                // vertices of the (bounded) intersection: every triple of the 10 planes.
                let R = X_EO.rotation.to_rotation_matrix().into_inner();
                let c = X_EO.translation.vector;
                let mut planes: Vec<(Vector3<f64>, f64)> = Vec::with_capacity(10);
                for k in 0..3 {
                    let n = R.column(k).into_owned();
                    let off = n.dot(&c);
                    planes.push((n, off + half_extents[k]));
                    planes.push((-n, -off + half_extents[k]));
                }
                planes.push((Vector3::x(), gm.pad_half_width_m));
                planes.push((-Vector3::x(), gm.pad_half_width_m));
                planes.push((Vector3::z(), gm.pad_half_length_m));
                planes.push((-Vector3::z(), gm.pad_half_length_m));
                let mut lo = f64::INFINITY;
                let mut hi = f64::NEG_INFINITY;
                for i in 0..10 {
                    for j in (i + 1)..10 {
                        for k in (j + 1)..10 {
                            let M = Matrix3::from_rows(&[
                                planes[i].0.transpose(),
                                planes[j].0.transpose(),
                                planes[k].0.transpose(),
                            ]);
                            let Some(inv) = M.try_inverse() else { continue };
                            let p = inv * Vector3::new(planes[i].1, planes[j].1, planes[k].1);
                            if planes.iter().all(|(n, d)| n.dot(&p) <= d + 1e-9) {
                                lo = lo.min(p.y);
                                hi = hi.max(p.y);
                            }
                        }
                    }
                }
                let half = half_gap + 1e-9;
                (lo <= hi && lo >= -half && hi <= half).then_some((lo, hi))
            }
        }
    }

    fn step_gripper(&mut self, arm: Arm, h: f64) {
        let i = idx(arm);
        let speed = self.config.gripper.speed_m_per_s;
        let g = self.grippers[i].clone();
        if g.target > g.opening {
            if let Some((o, _)) = g.held {
                self.grippers[i].held = None;
                self.drop_object(o);
            }
            let s = (g.opening + speed * h).min(g.target);
            let gr = &mut self.grippers[i];
            gr.opening = s;
            gr.moving = s < g.target;
            gr.missed = false;
            return;
        }
        if g.target >= g.opening || g.held.is_some() {
            self.grippers[i].moving = false;
            return;
        }
        let s_new = (g.opening - speed * h).max(g.target);
        let X_BE = self.gripper_pose(arm);
        let held_elsewhere: Vec<usize> = self
            .grippers
            .iter()
            .filter_map(|g| g.held.map(|(o, _)| o))
            .collect();
        let mut grip: Option<(usize, f64, f64)> = None;
        let mut pushes = Vec::new();
        for (k, o) in self.objects.iter().enumerate() {
            if held_elsewhere.contains(&k) {
                continue;
            }
            if let Some((lo, hi)) = self.jaw_extent(&X_BE, o, 0.5 * g.opening) {
                if s_new <= hi - lo {
                    if grip.is_none_or(|(_, l, hh)| hi - lo > hh - l) {
                        grip = Some((k, lo, hi));
                    }
                } else {
                    // The first finger to touch pushes the object along E's y.
                    let push = (-0.5 * s_new - lo).max(0.0) + (0.5 * s_new - hi).min(0.0);
                    if push != 0.0 {
                        pushes.push((k, push));
                    }
                }
            }
        }
        for (k, push) in pushes {
            let shift = Translation3::from(X_BE.rotation * Vector3::new(0.0, push, 0.0));
            self.objects[k].X_BO = shift * self.objects[k].X_BO;
        }
        let gr = &mut self.grippers[i];
        if let Some((k, lo, hi)) = grip {
            // Both fingers touch: centre the object between them.
            let shift =
                Translation3::from(X_BE.rotation * Vector3::new(0.0, -(lo + hi) * 0.5, 0.0));
            self.objects[k].X_BO = shift * self.objects[k].X_BO;
            gr.opening = hi - lo;
            gr.held = Some((k, X_BE.inverse() * self.objects[k].X_BO));
            gr.moving = false;
            gr.missed = false;
            return;
        }
        gr.opening = s_new;
        gr.moving = s_new > g.target;
        if !gr.moving {
            gr.missed = g.target <= 0.05 * self.config.gripper.max_opening_m;
        }
    }

    fn drop_object(&mut self, o: usize) {
        let dz = self.objects[o].lowest_z_B() - self.config.table_top_z;
        let obj = &mut self.objects[o];
        obj.X_BO = Translation3::new(0.0, 0.0, -dz) * obj.X_BO;
    }

    fn require_enabled(&self, what: &str) -> Result<(), RobotError> {
        if self.estop {
            return Err(RobotError::EStop);
        }
        if !self.enabled {
            return Err(RobotError::NotEnabled { what: what.into() });
        }
        Ok(())
    }

    fn render(&self, arm: Arm) -> Image {
        let (w, hgt, k) = self.config.camera;
        let a = &self.arms[idx(arm)];
        let X_BC = self
            .model
            .arm(arm)
            .frame_pose_unchecked(&a.q, a.camera_frame);
        let mut data = vec![0u8; (w * hgt * 3) as usize];
        let o_B = X_BC.translation.vector;
        let inv: Vec<(Isometry3<f64>, Vector3<f64>, [u8; 3])> = self
            .objects
            .iter()
            .filter_map(|o| match &o.shape {
                ObjectShape::Box { half_extents } => {
                    Some((o.X_BO.inverse(), *half_extents, o.color))
                }
                ObjectShape::Points { .. } => None,
            })
            .collect();
        for v in 0..hgt {
            for u in 0..w {
                let d_C = Vector3::new(
                    (u as f64 + 0.5 - k.cx) / k.fx,
                    (v as f64 + 0.5 - k.cy) / k.fy,
                    1.0,
                );
                let d_B = X_BC.rotation * d_C;
                let mut best = f64::INFINITY;
                let mut col = [40u8, 40, 40];
                if d_B.z < 0.0 {
                    let t = (self.config.table_top_z - o_B.z) / d_B.z;
                    if t > 0.0 {
                        best = t;
                        col = [150, 150, 150];
                    }
                }
                for (X_OB, h, c) in &inv {
                    let o = X_OB * Point3::from(o_B);
                    let d = X_OB.rotation * d_B;
                    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
                    for ax in 0..3 {
                        if d[ax].abs() < 1e-15 {
                            if o[ax].abs() > h[ax] {
                                t0 = f64::INFINITY;
                            }
                            continue;
                        }
                        let ta = (-h[ax] - o[ax]) / d[ax];
                        let tb = (h[ax] - o[ax]) / d[ax];
                        t0 = t0.max(ta.min(tb));
                        t1 = t1.min(ta.max(tb));
                    }
                    if t0 <= t1 && t0 < best {
                        best = t0;
                        col = *c;
                    }
                }
                let p = ((v * w + u) * 3) as usize;
                data[p..p + 3].copy_from_slice(&col);
            }
        }
        Image {
            width: w,
            height: hgt,
            encoding: ImageEncoding::Rgb8,
            data,
            intrinsics: k,
            X_BC,
            stamp_s: self.time,
        }
    }
}

impl Robot for SimBaxter {
    fn model(&self) -> &BaxterModel {
        &self.model
    }

    fn enable(&mut self) -> Result<(), RobotError> {
        if self.estop {
            return Err(RobotError::EStop);
        }
        self.enabled = true;
        Ok(())
    }

    fn disable(&mut self) -> Result<(), RobotError> {
        self.enabled = false;
        for a in &mut self.arms {
            a.cmd = None;
        }
        Ok(())
    }

    fn is_enabled(&mut self) -> Result<bool, RobotError> {
        Ok(self.enabled)
    }

    fn joint_state(&mut self, arm: Arm) -> Result<JointState, RobotError> {
        let a = &self.arms[idx(arm)];
        Ok(JointState {
            names: arm.joint_names().to_vec(),
            positions: DVector::from_column_slice(&a.q),
            velocities: DVector::from_column_slice(&a.qd),
            efforts: DVector::zeros(7),
            stamp_s: self.time,
        })
    }

    fn command_joint_positions(&mut self, arm: Arm, q: &[f64]) -> Result<(), RobotError> {
        self.require_enabled("commanding joint positions")?;
        check_command(&self.model, arm, q)?;
        let a = &mut self.arms[idx(arm)];
        a.cmd = Some(q.to_vec());
        a.cmd_time = self.time;
        Ok(())
    }

    fn wait(&mut self, duration_s: f64) -> Result<(), RobotError> {
        self.run(duration_s, true)
    }

    fn time_s(&self) -> f64 {
        self.time
    }

    fn stop(&mut self) -> Result<(), RobotError> {
        for a in &mut self.arms {
            a.cmd = None;
            a.qd.iter_mut().for_each(|v| *v = 0.0);
        }
        for g in &mut self.grippers {
            g.target = g.opening;
            g.moving = false;
        }
        Ok(())
    }

    fn gripper_calibrate(&mut self, arm: Arm) -> Result<(), RobotError> {
        self.require_enabled("calibrating the gripper")?;
        let g = &mut self.grippers[idx(arm)];
        g.calibrated = true;
        Ok(())
    }

    fn gripper_set_position(&mut self, arm: Arm, percent: f64) -> Result<(), RobotError> {
        self.require_enabled("commanding the gripper")?;
        if !(percent.is_finite() && (0.0..=100.0).contains(&percent)) {
            return Err(RobotError::InvalidCommand(format!(
                "gripper position must be in [0, 100] percent, got {percent}"
            )));
        }
        let max = self.config.gripper.max_opening_m;
        let g = &mut self.grippers[idx(arm)];
        if !g.calibrated {
            return Err(RobotError::GripperNotCalibrated { arm });
        }
        g.target = percent / 100.0 * max;
        g.moving =
            (g.target - g.opening).abs() > 1e-12 && !(g.held.is_some() && g.target < g.opening);
        Ok(())
    }

    fn gripper_state(&mut self, arm: Arm) -> Result<GripperState, RobotError> {
        let g = &self.grippers[idx(arm)];
        let gm = &self.config.gripper;
        Ok(GripperState {
            position_percent: 100.0 * g.opening / gm.max_opening_m,
            force_percent: if g.held.is_some() {
                gm.holding_force_percent
            } else {
                0.0
            },
            gripping: g.held.is_some(),
            missed: g.missed,
            moving: g.moving,
            calibrated: g.calibrated,
        })
    }

    fn camera_image(&mut self, arm: Arm) -> Result<Image, RobotError> {
        Ok(self.render(arm))
    }
}
