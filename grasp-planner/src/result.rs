//! What a planning run returns: the grasps, why it stopped, counts and timings.

use mesh_sampling::{CandidateGrasp, Rejections, RestingPose};
use nalgebra::Isometry3;

/// Why planning stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStop {
    /// `top` feasible grasps were found.
    FoundTop,
    /// The round limit was hit first.
    RoundLimit,
    /// The sampler could not produce new candidates (draw budget exhausted).
    CandidatesExhausted,
}

impl PlanStop {
    /// A stable snake-case name (for reports).
    pub fn name(self) -> &'static str {
        match self {
            PlanStop::FoundTop => "found_top",
            PlanStop::RoundLimit => "round_limit",
            PlanStop::CandidatesExhausted => "candidates_exhausted",
        }
    }
}

/// One roll of a grasp about its closing axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roll {
    /// Roll index i of `n` = [`crate::PlanConfig::orientations`]: `theta = 2 pi i / n`.
    pub index: usize,
    /// The roll angle (rad).
    pub theta: f64,
    /// Pose of the grasp frame G in the object frame O at this roll.
    pub X_OG: Isometry3<f64>,
}

/// A returned grasp: its contacts, score and the roll the planner chose, with every other
/// collision-free roll so that a robot that cannot execute the chosen one can try the next.
#[derive(Debug, Clone)]
pub struct PlannedGrasp {
    /// The contacts (frame O, outward normals) and width.
    pub candidate: CandidateGrasp,
    /// Raw metric score.
    pub score: f64,
    /// Score relative to the best scored candidate (1 = best; see [`crate::normalize`]).
    pub normalized_score: f64,
    /// The chosen roll's index i (theta = 2 pi i / n).
    pub roll_index: usize,
    /// The chosen roll's angle (rad).
    pub theta: f64,
    /// Pose of the grasp frame G in O at the chosen roll.
    pub X_OG: Isometry3<f64>,
    /// Every collision-free roll of the grasp under the run's check (the chosen one
    /// included), in roll-index order.
    pub rolls: Vec<Roll>,
    /// Round (0-based) in which the candidate was drawn.
    pub round: usize,
}

impl PlannedGrasp {
    /// The same grasp after the object moves by `X_AO`: contacts, normals and every roll's
    /// pose re-expressed in frame A (scores, widths and roll indices kept).
    pub fn transformed(&self, X_AO: &Isometry3<f64>) -> Self {
        Self {
            candidate: self.candidate.transformed(X_AO),
            X_OG: X_AO * self.X_OG,
            rolls: self
                .rolls
                .iter()
                .map(|r| Roll {
                    X_OG: X_AO * r.X_OG,
                    ..*r
                })
                .collect(),
            ..self.clone()
        }
    }

    /// The collision-free rolls other than the chosen one, nearest roll first (ties by index).
    pub fn other_rolls(&self, orientations: usize) -> Vec<Roll> {
        let n = orientations.max(1);
        let mut others: Vec<Roll> = self
            .rolls
            .iter()
            .copied()
            .filter(|r| r.index != self.roll_index)
            .collect();
        others.sort_by_key(|r| {
            let d = r.index.abs_diff(self.roll_index) % n;
            (d.min(n - d), r.index)
        });
        others
    }
}

/// What happened, in numbers.
#[derive(Debug, Clone, Default)]
pub struct PlanCounts {
    /// Sample points drawn (pair sampler; 0 for antipodal).
    pub sampled: usize,
    /// Pair or ray draws made by the candidate sampler.
    pub draws: usize,
    /// Draws rejected by the height/width filter (and, antipodal, misses and cone test).
    pub filtered: usize,
    /// The rejections by reason.
    pub rejected: Rejections,
    /// Candidates dropped because an earlier round already had them.
    pub duplicates: usize,
    /// Candidates scored.
    pub scored: usize,
    /// Candidates whose metric failed (dropped).
    pub score_errors: usize,
    /// Grasps collision-checked.
    pub collision_checked: usize,
    /// Grasps with no feasible roll.
    pub collision_rejected: usize,
    /// Collision-free grasps given to the robot's reach check ([`crate::plan_with`] with a
    /// [`crate::Reach`]; 0 without).
    pub reach_checked: usize,
    /// Reach-checked grasps with collision-free rolls none of which the robot can execute.
    pub reach_rejected: usize,
    /// Grasps left unchecked (and so not returned) once the reach check's budget was used up.
    pub reach_unchecked: usize,
    /// Collision-free grasps of a pfc-ranked run whose probability of force closure is below
    /// [`crate::PfcRanking::min_probability`] (not returned).
    pub unlikely: usize,
    /// Rounds run.
    pub rounds: usize,
}

/// Wall time per stage (ms).
#[derive(Debug, Clone, Copy, Default)]
pub struct PlanTiming {
    /// Point samples and candidate pairs.
    pub sample: f64,
    /// Metric scoring (the first round's also builds the collision geometry on one thread).
    pub score: f64,
    /// Collision checks.
    pub collision: f64,
    /// The whole planning run.
    pub planning: f64,
}

/// The planner's result.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// Feasible grasps, best first (at most `top`).
    pub grasps: Vec<PlannedGrasp>,
    /// Why it stopped.
    pub stop: PlanStop,
    /// Counts.
    pub counts: PlanCounts,
    /// Timings.
    pub timing: PlanTiming,
    /// The rho used (m).
    pub rho: f64,
    /// The table height used: z in the table frame T of the mesh's lowest point (m); T is O
    /// under [`crate::Placement::AsModelled`].
    pub table_z: f64,
    /// How the object lies on the table under [`crate::Placement::Rest`] (`None` as modelled).
    /// The grasps are in O all the same; `X_TO` turns them into the table frame.
    pub rest: Option<RestingPose>,
    /// Pose of O in the table frame T the planner planned in (a rotation: [`RestingPose::R_TO`]
    /// at rest, the identity as modelled).
    pub X_TO: Isometry3<f64>,
    /// Things the user should know (vertices used once, the first metric error, ...).
    pub warnings: Vec<String>,
}
