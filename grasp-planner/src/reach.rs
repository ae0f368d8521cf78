//! The robot's hook into feasibility: a roll filter and the budget it is given.

use gripper_collision::{Checks, ContactPair, ParallelGripper, check_roll, first_feasible};
use mesh_sampling::CandidateGrasp;
use nalgebra::Isometry3;

use crate::Roll;

/// A robot's test of grasp frames, for planning grasps that a particular robot can execute
/// (baxter-pick implements it with the arm's motion planner).
pub trait RollFilter: Sync {
    /// The roll indices `i` worth trying, best first, given the grasp frame `X_OG` of every
    /// roll theta_i = 2 pi i / n (index = position in `frames_O`). Rolls left out are never
    /// the returned roll (for example approaches pointing back at the robot).
    fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize>;
    /// Whether the robot can execute the (collision-free) grasp frame `X_OG`.
    fn accept(&self, X_OG: &Isometry3<f64>) -> bool;
}

/// The robot-aware feasibility stage of [`crate::plan_with`]: a grasp is feasible when one of its
/// collision-free rolls passes `filter`. Rolls are tried in the filter's order, skipping rolls
/// within `min_separation_rad` of one already tried (neighbours fail alike), at most
/// `max_rolls` per grasp; at most `max_grasps` collision-free grasps of a run are given to the
/// filter (best first, a deterministic budget), later ones are left unchecked and not returned.
#[derive(Clone, Copy)]
pub struct Reach<'f> {
    /// The robot's test.
    pub filter: &'f dyn RollFilter,
    /// Rolls given to [`RollFilter::accept`] per grasp (default 4).
    pub max_rolls: usize,
    /// Smallest roll difference between two tried rolls (rad, default pi/12).
    pub min_separation_rad: f64,
    /// Collision-free grasps reach-checked per run at most (default 48).
    pub max_grasps: usize,
}

impl<'f> Reach<'f> {
    /// The defaults for `filter`: 4 rolls per grasp 15 degrees apart, 48 grasps per run.
    pub fn new(filter: &'f dyn RollFilter) -> Self {
        Self {
            filter,
            max_rolls: 4,
            min_separation_rad: std::f64::consts::PI / 12.0,
            max_grasps: 48,
        }
    }
}

impl std::fmt::Debug for Reach<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reach")
            .field("max_rolls", &self.max_rolls)
            .field("min_separation_rad", &self.min_separation_rad)
            .field("max_grasps", &self.max_grasps)
            .finish_non_exhaustive()
    }
}

/// The outcome of one grasp's feasibility stage.
pub(crate) enum Checked {
    /// Feasible at this roll.
    Feasible(Roll),
    /// No collision-free roll.
    Collides,
    /// Collision-free rolls, but the robot cannot execute any tried.
    Unreachable,
    /// Not checked: the reach check's budget was used up.
    Unchecked,
}

/// The collision half of the reach-aware check of one candidate (see [`Reach`]): the
/// collision-free rolls worth trying, in the filter's order, at most `max_rolls`, each at
/// least `min_separation_rad` from the ones before (neighbouring rolls reach alike). `Err`
/// when there are none: `Collides`, or `Unreachable` when the only collision-free rolls are
/// ones the filter leaves out.
pub(crate) fn reach_candidates(
    candidate: &CandidateGrasp,
    gripper: &ParallelGripper,
    checks: &Checks<'_>,
    n: usize,
    reach: &Reach<'_>,
) -> Result<Vec<Roll>, Checked> {
    let Ok(grasp) = ContactPair::new(candidate.contacts[0].p_OS, candidate.contacts[1].p_OS) else {
        return Err(Checked::Collides);
    };
    if !gripper.accepts_width(grasp.width()) {
        return Err(Checked::Collides);
    }
    let up = checks.up_O();
    let step = std::f64::consts::TAU / n as f64;
    let frames: Vec<Isometry3<f64>> = (0..n)
        .map(|i| grasp.frame_O(step * i as f64, &up))
        .collect();
    let mut chosen: Vec<Roll> = Vec::new();
    for i in reach.filter.order(&frames) {
        if i >= n
            || chosen.iter().any(|r| {
                let d = i.abs_diff(r.index);
                (d.min(n - d) as f64) * step < reach.min_separation_rad
            })
        {
            continue;
        }
        let theta = step * i as f64;
        let report = check_roll(&grasp, gripper, checks, theta);
        if report.is_feasible() {
            // The frame the check passed: backed off from the table where the checks say so,
            // which `frames[i]` (the roll's frame at the contacts) is not.
            chosen.push(Roll {
                index: i,
                theta,
                X_OG: report.X_OG,
            });
            if chosen.len() >= reach.max_rolls {
                break;
            }
        }
    }
    if !chosen.is_empty() {
        Ok(chosen)
    } else if first_feasible(&grasp, gripper, checks).is_some() {
        Err(Checked::Unreachable)
    } else {
        Err(Checked::Collides)
    }
}
