//! Executing the sequence on any [`Robot`], with verification, retries and a safe stop.
//!
//! For each grasp in order: plan its whole sequence (nothing moves for a grasp that cannot be
//! planned), move to the overhead pose, to the pre-grasp and along the approach, close, and
//! check that the gripper reports gripping, not missed, at a width within tolerance of the
//! grasp's. A failed check opens the gripper, backs off along the approach and tries the next
//! grasp (at most `max_attempts` executions). Any driver error stops the robot and ends the pick.

use baxter_driver::{Arm, GripperState, Robot, RobotError};
use nalgebra::{DVector, Isometry3, Point3};

use crate::error::{PickError, Rejection, summarize};
use crate::grasps::PickGrasp;
use crate::motion::{MotionPlanner, Segment};
use crate::pick::PickSetup;
use crate::sequence::SequenceParams;

/// How the gripper is checked after closing (the reported position becomes a width through
/// the mounted gripper's opening, [`crate::PickSetup::gripper`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerifyParams {
    /// Largest difference between the reported width and the grasp's width (m, default 0.01).
    pub width_tolerance_m: f64,
    /// Longest wait for the fingers to stop (s, default 3).
    pub gripper_timeout_s: f64,
}

impl Default for VerifyParams {
    fn default() -> Self {
        Self {
            width_tolerance_m: 0.01,
            gripper_timeout_s: 3.0,
        }
    }
}

/// Execution limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExecParams {
    /// Grasps executed at most (default 3).
    pub max_attempts: usize,
    /// Joint tolerance for reaching a segment's end (rad, default 1e-3).
    pub settle_tolerance_rad: f64,
    /// Longest wait to reach it after the trajectory ends (s, default 3).
    pub settle_timeout_s: f64,
    /// The gripper checks.
    pub verify: VerifyParams,
}

impl Default for ExecParams {
    fn default() -> Self {
        Self {
            max_attempts: 3,
            settle_tolerance_rad: 1e-3,
            settle_timeout_s: 3.0,
            verify: VerifyParams::default(),
        }
    }
}

impl ExecParams {
    /// Checks the limits.
    ///
    /// # Errors
    /// [`PickError::InvalidField`] naming the bad value by its path in
    /// [`crate::PickSetup`].
    pub fn validate(&self) -> Result<(), PickError> {
        if self.max_attempts == 0 {
            return Err(PickError::InvalidField {
                field: "exec.max_attempts",
                expected: ">= 1",
                value: 0.0,
            });
        }
        let v = &self.verify;
        for (name, x) in [
            ("exec.verify.width_tolerance_m", v.width_tolerance_m),
            ("exec.verify.gripper_timeout_s", v.gripper_timeout_s),
            ("exec.settle_tolerance_rad", self.settle_tolerance_rad),
            ("exec.settle_timeout_s", self.settle_timeout_s),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(PickError::InvalidField {
                    field: name,
                    expected: "finite and > 0",
                    value: x,
                });
            }
        }
        Ok(())
    }
}

/// A waypoint as reached (measured joints, FK pose, robot time).
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointRecord {
    /// Waypoint name (`overhead`, `pre_grasp`, `grasp`, `back_off`, `lift`, `over`, `place`, `retreat`).
    pub name: &'static str,
    /// 1-based attempt.
    pub attempt: usize,
    /// 0-based grasp index.
    pub grasp: usize,
    /// Measured joints s0 … w2 (rad).
    pub joints: Vec<f64>,
    /// Gripper pose from FK of the measured joints.
    pub X_BE: Isometry3<f64>,
    /// Robot clock (s).
    pub t_s: f64,
}

/// A gripper command and the state it ended in.
#[derive(Debug, Clone, PartialEq)]
pub struct GripperEvent {
    /// `calibrate`, `open` or `close`.
    pub action: &'static str,
    /// 1-based attempt (0 before the first).
    pub attempt: usize,
    /// Robot clock after the fingers stopped (s).
    pub t_s: f64,
    /// The reported state.
    pub state: GripperState,
    /// The opening (m) the percent stands for.
    pub width_m: f64,
}

/// Everything that happened, for the report (filled even when the pick fails).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExecutionLog {
    /// Waypoints in the order reached.
    pub waypoints: Vec<WaypointRecord>,
    /// Gripper events in order.
    pub gripper_events: Vec<GripperEvent>,
    /// Grasps not executed or abandoned, with the reason (0-based index).
    pub rejected: Vec<(usize, Rejection)>,
    /// Grasps executed.
    pub attempts: usize,
    /// The grasp that completed: index, whether its frame was turned, its `X_BE`.
    pub chosen: Option<(usize, bool, Isometry3<f64>)>,
    /// Gripper positions along every executed trajectory (m, base), for pictures.
    pub path_B: Vec<Point3<f64>>,
}

struct Exec<'r, 'p> {
    robot: &'r mut dyn Robot,
    planner: &'p MotionPlanner<'p>,
    params: ExecParams,
    /// The gripper's opening at 100 % (m).
    max_opening_m: f64,
    log: ExecutionLog,
    attempt: usize,
    grasp: usize,
}

impl Exec<'_, '_> {
    fn arm(&self) -> Arm {
        self.planner.arm
    }

    /// Turns a driver error into a stopped robot and a [`PickError::Robot`].
    fn fail(&mut self, stage: &str, e: RobotError) -> PickError {
        let stop = match self.robot.stop() {
            Ok(()) => "stop() ok".to_string(),
            Err(s) => format!("stop() also failed: {s}"),
        };
        PickError::Robot {
            stage: stage.to_string(),
            attempt: self.attempt,
            source: e,
            stop,
        }
    }

    fn q_now(&mut self, stage: &str) -> Result<DVector<f64>, PickError> {
        let arm = self.arm();
        match self.robot.joint_state(arm) {
            Ok(s) => Ok(s.positions),
            Err(e) => Err(self.fail(stage, e)),
        }
    }

    fn record(&mut self, name: &'static str) -> Result<(), PickError> {
        let q = self.q_now(name)?;
        let X_BE = self.planner.chain.fk_unchecked(q.as_slice());
        let t_s = self.robot.time_s();
        self.log.waypoints.push(WaypointRecord {
            name,
            attempt: self.attempt,
            grasp: self.grasp,
            joints: q.iter().copied().collect(),
            X_BE,
            t_s,
        });
        Ok(())
    }

    fn run(&mut self, seg: &Segment) -> Result<(), PickError> {
        let arm = self.arm();
        let p = self.params;
        if let Err(e) = self.robot.follow_trajectory(
            arm,
            &seg.trajectory,
            p.settle_tolerance_rad,
            p.settle_timeout_s,
        ) {
            return Err(self.fail(seg.name, e));
        }
        for pt in &seg.trajectory.points {
            let X = self.planner.chain.fk_unchecked(pt.positions.as_slice());
            self.log.path_B.push(Point3::from(X.translation.vector));
        }
        self.record(seg.name)
    }

    fn gripper(&mut self, action: &'static str) -> Result<GripperState, PickError> {
        let arm = self.arm();
        let v = self.params.verify;
        let r = match action {
            "calibrate" => self.robot.gripper_calibrate(arm),
            "open" => self.robot.gripper_open(arm),
            _ => self.robot.gripper_close(arm),
        };
        if let Err(e) = r {
            return Err(self.fail(action, e));
        }
        let state = match self.robot.wait_for_gripper(arm, v.gripper_timeout_s) {
            Ok(s) => s,
            Err(e) => return Err(self.fail(action, e)),
        };
        let t_s = self.robot.time_s();
        self.log.gripper_events.push(GripperEvent {
            action,
            attempt: self.attempt,
            t_s,
            state,
            width_m: state.position_percent / 100.0 * self.max_opening_m,
        });
        Ok(state)
    }

    fn verify(&self, state: &GripperState, expected: Option<f64>) -> Result<(), Rejection> {
        let v = self.params.verify;
        let width_m = state.position_percent / 100.0 * self.max_opening_m;
        if state.missed || !state.gripping {
            return Err(Rejection::Missed { width_m });
        }
        if let Some(w) = expected
            && (width_m - w).abs() > v.width_tolerance_m
        {
            return Err(Rejection::WidthMismatch {
                width_m,
                expected_m: w,
                tolerance_m: v.width_tolerance_m,
            });
        }
        Ok(())
    }
}

/// Picks the object at `X_BO` with the first executable grasp of `grasps` and places it where
/// `setup.sequence` says, within `setup.exec`'s limits and checks (the reported gripper
/// position becomes a width through `setup.gripper`). `q_overhead` is the overhead
/// configuration every attempt starts from.
///
/// Returns the 0-based index of the grasp that completed, and the log (also on failure).
///
/// # Errors
/// [`PickError::NoExecutableGrasp`] when no grasp could be planned (the arm did not move),
/// [`PickError::AttemptsExhausted`] when every executed attempt failed its check,
/// [`PickError::Robot`] when the driver failed (the robot was stopped).
pub fn execute_pick(
    robot: &mut dyn Robot,
    planner: &MotionPlanner<'_>,
    q_overhead: &DVector<f64>,
    X_BO: &Isometry3<f64>,
    grasps: &[PickGrasp],
    setup: &PickSetup,
) -> (Result<usize, PickError>, ExecutionLog) {
    let sequence = &setup.sequence;
    let mut ex = Exec {
        robot,
        planner,
        params: setup.exec,
        max_opening_m: setup.gripper.max_opening_m,
        log: ExecutionLog::default(),
        attempt: 0,
        grasp: 0,
    };
    let r = pick_loop(&mut ex, q_overhead, X_BO, grasps, sequence);
    (r, ex.log)
}

fn pick_loop(
    ex: &mut Exec<'_, '_>,
    q_overhead: &DVector<f64>,
    X_BO: &Isometry3<f64>,
    grasps: &[PickGrasp],
    sequence: &SequenceParams,
) -> Result<usize, PickError> {
    ex.params.validate()?;
    sequence.validate()?;
    let mut prepared = false;
    for (i, g) in grasps.iter().enumerate() {
        ex.grasp = i;
        if ex.log.attempts >= ex.params.max_attempts {
            ex.log.rejected.push((
                i,
                Rejection::AttemptLimit {
                    max_attempts: ex.params.max_attempts,
                },
            ));
            continue;
        }
        // The planned roll first, then the same contacts at the other collision-free rolls,
        // nearest first; the grasp is rejected with the planned roll's reason.
        let mut planned = None;
        let mut first_rejection = None;
        for X_OG in std::iter::once(&g.X_OG).chain(&g.other_rolls) {
            let X_BE = sequence.endpoint_pose(X_BO, X_OG);
            match ex.planner.plan_grasp(q_overhead, X_BO, &X_BE, sequence) {
                Ok(m) => {
                    planned = Some(m);
                    break;
                }
                Err(r) => {
                    first_rejection.get_or_insert(r);
                }
            }
        }
        let motion = match (planned, first_rejection) {
            (Some(m), _) => m,
            (None, Some(r)) => {
                ex.log.rejected.push((i, r));
                continue;
            }
            (None, None) => continue,
        };
        let q_now = ex.q_now("overhead")?;
        let to_overhead = if (&q_now - q_overhead).amax() > ex.params.settle_tolerance_rad {
            match ex.planner.joint_move(&q_now, q_overhead, "overhead") {
                Ok(s) => Some(s),
                Err(r) => {
                    ex.log.rejected.push((i, r));
                    continue;
                }
            }
        } else {
            None
        };
        if !prepared {
            let arm = ex.arm();
            let calibrated = match ex.robot.gripper_state(arm) {
                Ok(s) => s.calibrated,
                Err(e) => return Err(ex.fail("calibrate", e)),
            };
            if !calibrated {
                ex.gripper("calibrate")?;
            }
            ex.gripper("open")?;
            prepared = true;
        }
        ex.log.attempts += 1;
        ex.attempt = ex.log.attempts;
        match &to_overhead {
            Some(s) => ex.run(s)?,
            None => ex.record("overhead")?,
        }
        ex.run(&motion.segments[0])?; // pre_grasp
        ex.run(&motion.segments[1])?; // grasp
        let state = ex.gripper("close")?;
        if let Err(r) = ex.verify(&state, g.width) {
            ex.gripper("open")?;
            ex.run(&motion.back_off)?;
            ex.log.rejected.push((i, r));
            continue;
        }
        ex.run(&motion.segments[2])?; // lift
        let arm = ex.arm();
        let held = match ex.robot.gripper_state(arm) {
            Ok(s) => s.gripping,
            Err(e) => return Err(ex.fail("lift", e)),
        };
        if !held {
            ex.gripper("open")?;
            ex.log
                .rejected
                .push((i, Rejection::Dropped { segment: "lift" }));
            continue;
        }
        ex.run(&motion.segments[3])?; // over
        ex.run(&motion.segments[4])?; // place
        ex.gripper("open")?;
        ex.run(&motion.segments[5])?; // retreat
        ex.log.chosen = Some((i, motion.flipped, motion.X_BE));
        return Ok(i);
    }
    let summary = summarize(&ex.log.rejected);
    if ex.log.attempts == 0 {
        Err(PickError::NoExecutableGrasp {
            count: grasps.len(),
            summary,
        })
    } else {
        Err(PickError::AttemptsExhausted {
            attempts: ex.log.attempts,
            summary,
        })
    }
}
