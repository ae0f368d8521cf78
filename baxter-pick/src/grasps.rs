//! Grasps to execute: the planner's `X_OG` with the width the gripper should close to.

use grasp_planner::{PlanConfig, PlanResult};
use nalgebra::Isometry3;

/// One grasp, in the object frame O.
#[derive(Debug, Clone, PartialEq)]
pub struct PickGrasp {
    /// Pose of the grasp frame G in O.
    pub X_OG: Isometry3<f64>,
    /// Contact distance (m), which the closed gripper should report; `None` skips the width check.
    pub width: Option<f64>,
    /// The planner's score, if known.
    pub score: Option<f64>,
    /// The same contacts at the other collision-free roll angles (`X_OG` each), nearest roll
    /// first: tried in turn when the arm cannot execute `X_OG` (unreachable pre-grasp, the hand
    /// meeting the table), before the grasp is rejected.
    pub other_rolls: Vec<Isometry3<f64>>,
}

/// The grasps of a planning run, best first, each with its other collision-free rolls (the
/// planner's own check, so every alternative passed the same test as `X_OG`).
pub fn from_plan(result: &PlanResult, cfg: &PlanConfig) -> Vec<PickGrasp> {
    result
        .grasps
        .iter()
        .map(|g| PickGrasp {
            X_OG: g.X_OG,
            width: Some(g.candidate.width),
            score: Some(g.score),
            other_rolls: g
                .other_rolls(cfg.orientations)
                .into_iter()
                .map(|r| r.X_OG)
                .collect(),
        })
        .collect()
}
