//! A seeded, deterministic two-finger grasp planner.
//!
//! Sample N points on a mesh (vertices or area-uniform), draw candidate contact pairs (or
//! antipodal candidates) that pass the table-height and width filter, score them with one
//! [`grasp_metrics::Metric`], take the top k, check each over n roll angles with the gripper's
//! collision check, drop the infeasible ones and draw, score and re-rank another batch until k
//! feasible grasps exist or the round limit is hit. A [`RollFilter`] lets a robot take part in
//! feasibility ([`plan_with`] and [`Reach`]): a grasp then counts only if the robot can execute
//! one of its collision-free rolls.
//!
//! Around the planner: [`PlanResult::stop_message`] and [`PlanResult::no_grasp_reason`] say
//! why a run stopped or found nothing; [`project_pair`] and [`score_pair`] score given contact
//! pairs under many metrics ([`all_metrics`]); [`compare`] runs the course experiment (one plan
//! per metric, every grasp under every metric, agreement on a common pool).
//!
//! From the gripper's side: [`close_jaws`] finds where Baxter's jaws, closing at a pose `X_OG`,
//! touch the mesh, and [`press_pads`] what their flat pads press once closed; [`hold`] asks
//! whether that grip holds (friction cones through the pressed areas, and the weight and its
//! torque about the line between the pads against their friction); [`pfc`] is the probability
//! that it holds under gripper pose error and friction uncertainty ([`PoseNoise`]), each
//! perturbed pose closing the jaws anew. [`spread_candidates`] draws executable candidates
//! across a metric's whole score range, for judging metrics against physics.
//!
//! Frames: O is the object's mesh frame, T the table frame the planner plans in (z up, the
//! table at the mesh's lowest z; T = O as modelled, O turned onto its resting face with
//! [`Placement::Rest`]; grasps are returned in O either way), G the grasp
//! frame of [`gripper_collision::ContactPair::frame_O`] (z the approach, y the closing axis, origin
//! at the contacts' midpoint). Units are SI (m, rad, kg).
//!
//! ```
//! use grasp_planner::{NoProgress, PlanConfig, PointSource, plan, robust_force_closure};
//! use mesh_sampling::{MeshSurface, RepairOptions, shapes};
//!
//! // A 3.2 cm wide, 9 cm tall cylinder standing on the table (z = 0 in O).
//! let raw = shapes::cylinder(0.016, 0.09, 48)?;
//! let mesh = MeshSurface::from_raw(raw, &RepairOptions::default())?;
//! let cfg = PlanConfig {
//!     points: PointSource::Surface,
//!     pairs: 200,
//!     ..PlanConfig::course(robust_force_closure())
//! };
//! let result = plan(&mesh, &cfg, &NoProgress)?;
//! assert_eq!(result.grasps.len(), 5);
//! let best = &result.grasps[0];
//! // Contacts within the fingers' range, every returned roll collision-free.
//! assert!(best.candidate.width >= 0.01 && best.candidate.width <= 0.04);
//! assert!(best.rolls.iter().any(|r| r.index == best.roll_index));
//! // Same seed, same grasps.
//! let again = plan(&mesh, &cfg, &NoProgress)?;
//! assert_eq!(again.grasps[0].X_OG, best.X_OG);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod collision;
mod compare;
#[cfg(feature = "sim")]
mod compare_sim;
mod config;
mod error;
mod evaluate;
mod gripper;
mod jaws;
#[cfg(feature = "sim")]
mod judge;
mod label;
mod pfc;
mod plan;
mod progress;
mod reach;
mod report;
mod result;
mod sampling;
mod score;
mod seed;
mod spread;
#[cfg(feature = "sim")]
mod verify;

pub use collision::{check, checks, collision_free_rolls};
pub use compare::{
    Agreement, Comparison, MetricRun, agreement, compare, overlap_matrix, scorers, top_indices,
};
#[cfg(feature = "sim")]
pub use compare_sim::{ComparisonTrials, simulate_comparison};
pub use config::{
    ANTIPODAL_MARGIN, CLOSING_MARGIN, CheckDepth, CollisionCheck, OPENING_CLEARANCE,
    PAD_CENTRE_DEPTH, PAD_TIP_REACH, PfcRanking, Placement, PlanConfig, PointSource, Ranking,
    RhoChoice, Sampler, robust_force_closure,
};
pub use error::PlanError;
pub use evaluate::{MetricScore, PairScores, ProjectedPair, all_metrics, project_pair, score_pair};
pub use gripper::{
    BoundDefaults, Bounds, TABLE_CLEARANCE, gripper_for, gripper_with, min_height_for,
};
pub use jaws::{
    BLOCKING_DEPTH, JawClosure, JawContact, PAD_RAYS_ACROSS, PAD_RAYS_ALONG, PRESS_RAYS_ACROSS,
    PRESS_RAYS_ALONG, PadContact, PadGrip, close_jaws, press_pads,
};
#[cfg(feature = "sim")]
pub use judge::{JudgeConfig, JudgeError, JudgedCandidate, Judgement, MetricVerdict, judge};
pub use label::{LabelConfig, LabelledGrasp, Labels, PFC_NAME, label};
pub use pfc::{Hold, HoldFailure, HoldModel, Pfc, PoseNoise, hold, pfc, pfc_reaching};
pub use plan::{plan, plan_with};
pub use progress::{NoProgress, Progress};
pub use reach::{Reach, RollFilter};
pub use report::NoGraspReason;
pub use result::{PlanCounts, PlanResult, PlanStop, PlanTiming, PlannedGrasp, Roll};
pub use sampling::{ANTIPODAL_STREAMS, draw_round, sample_points};
pub use score::{
    COURSE_GRAVITY, Scorer, contact_model, normalization_rule, normalize, with_seed, wrench_space,
};
pub use seed::sub_seed;
pub use spread::{CandidatePool, spread_candidates, spread_pool};
#[cfg(feature = "sim")]
pub use verify::{VerifiedGrasp, VerifyConfig, plan_verified, verify};

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
