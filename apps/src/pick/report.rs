//! The JSON report of a pick. Field names are the stable interface.

use nalgebra::Isometry3;
use serde::Serialize;

use crate::cli::json::rows4;
use baxter_pick::ExecutionLog;
use baxter_pick::PickGrasp;
use baxter_pick::Placement;
use baxter_pick::Rejection;

/// The grasp that completed.
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct ChosenJson {
    /// 0-based index in the grasp list.
    pub index: usize,
    /// Pose of G in O, 4x4 row-major (rows).
    pub X_OG: [[f64; 4]; 4],
    /// The executed endpoint pose `X_BE` in base (E: the pads' centre), 4x4 row-major (rows).
    pub X_BE: [[f64; 4]; 4],
    /// Contact distance (m), if known.
    pub width: Option<f64>,
    /// Planner score, if known.
    pub score: Option<f64>,
    /// Whether G was turned half a turn about its approach (fingers swapped) to be executable.
    pub flipped: bool,
}

/// A grasp not executed or abandoned.
#[derive(Debug, Clone, Serialize)]
pub struct RejectedJson {
    /// 0-based index in the grasp list.
    pub index: usize,
    /// Machine-readable reason (`unreachable`, `path_incomplete`, `collision`, `missed`, ...).
    pub kind: &'static str,
    /// The reason in words.
    pub reason: String,
    /// Whether it was executed (and failed its check) rather than rejected in planning.
    pub executed: bool,
}

/// A waypoint as reached.
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct WaypointJson {
    /// Name.
    pub name: &'static str,
    /// 1-based attempt.
    pub attempt: usize,
    /// 0-based grasp index.
    pub grasp: usize,
    /// Measured joints `[s0, s1, e0, e1, w0, w1, w2]` (rad).
    pub joints: Vec<f64>,
    /// The endpoint pose `X_BE` in base from FK, 4x4 row-major (rows).
    pub X_BE: [[f64; 4]; 4],
    /// Robot clock (s).
    pub t_s: f64,
}

/// A gripper event.
#[derive(Debug, Clone, Serialize)]
pub struct GripperEventJson {
    /// `calibrate`, `open` or `close`.
    pub action: &'static str,
    /// 1-based attempt (0 before the first).
    pub attempt: usize,
    /// Robot clock after the fingers stopped (s).
    pub t_s: f64,
    /// Opening, percent.
    pub position_percent: f64,
    /// Opening (m).
    pub width_m: f64,
    /// Holding an object.
    pub gripping: bool,
    /// The close ended without an object.
    pub missed: bool,
    /// Force, percent.
    pub force_percent: f64,
}

/// Where the object ended (simulation only).
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct PlacementJson {
    /// Final object pose in base, 4x4 row-major (rows).
    pub final_X_BO: [[f64; 4]; 4],
    /// Target object pose in base.
    pub target_X_BO: [[f64; 4]; 4],
    /// Distance between final and target origins (m).
    pub position_error_m: f64,
    /// Rotation between final and target (rad).
    pub angle_error_rad: f64,
    /// The tolerance (m).
    pub tolerance_m: f64,
    /// `position_error_m <= tolerance_m`.
    pub placed_within_tolerance: bool,
}

impl PlacementJson {
    /// Compares the final pose with the target.
    pub fn of(final_X_BO: &Isometry3<f64>, target_X_BO: &Isometry3<f64>, tolerance_m: f64) -> Self {
        Self::from(&Placement::of(final_X_BO, target_X_BO, tolerance_m))
    }
}

impl From<&Placement> for PlacementJson {
    fn from(p: &Placement) -> Self {
        Self {
            final_X_BO: rows4(&p.final_X_BO),
            target_X_BO: rows4(&p.target_X_BO),
            position_error_m: p.position_error_m,
            angle_error_rad: p.angle_error_rad,
            tolerance_m: p.tolerance_m,
            placed_within_tolerance: p.placed_within_tolerance,
        }
    }
}

/// The execution part of a report: chosen, rejected, waypoints, gripper events (all empty when
/// nothing was executed).
#[derive(Debug, Clone, Default, Serialize)]
pub struct ExecutionJson {
    /// The grasp that completed, or null.
    pub chosen_grasp: Option<ChosenJson>,
    /// Every grasp not executed or abandoned, with its reason.
    pub rejected_grasps: Vec<RejectedJson>,
    /// Grasps executed.
    pub attempts: usize,
    /// Waypoints in the order executed.
    pub waypoints: Vec<WaypointJson>,
    /// Gripper events in order.
    pub gripper_events: Vec<GripperEventJson>,
}

/// One rejected grasp as JSON.
pub fn rejected_json(index: usize, r: &Rejection) -> RejectedJson {
    RejectedJson {
        index,
        kind: r.kind(),
        reason: r.to_string(),
        executed: r.was_executed(),
    }
}

impl ExecutionJson {
    /// The log as JSON.
    pub fn of(log: &ExecutionLog, grasps: &[PickGrasp]) -> Self {
        Self {
            chosen_grasp: log.chosen.and_then(|(i, flipped, X_BE)| {
                let g = grasps.get(i)?;
                Some(ChosenJson {
                    index: i,
                    X_OG: rows4(&g.X_OG),
                    X_BE: rows4(&X_BE),
                    width: g.width,
                    score: g.score,
                    flipped,
                })
            }),
            rejected_grasps: log
                .rejected
                .iter()
                .map(|(i, r)| rejected_json(*i, r))
                .collect(),
            attempts: log.attempts,
            waypoints: log
                .waypoints
                .iter()
                .map(|w| WaypointJson {
                    name: w.name,
                    attempt: w.attempt,
                    grasp: w.grasp,
                    joints: w.joints.clone(),
                    X_BE: rows4(&w.X_BE),
                    t_s: w.t_s,
                })
                .collect(),
            gripper_events: log
                .gripper_events
                .iter()
                .map(|e| GripperEventJson {
                    action: e.action,
                    attempt: e.attempt,
                    t_s: e.t_s,
                    position_percent: e.state.position_percent,
                    width_m: e.width_m,
                    gripping: e.state.gripping,
                    missed: e.state.missed,
                    force_percent: e.state.force_percent,
                })
                .collect(),
        }
    }
}
