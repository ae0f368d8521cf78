//! Candidates across the whole score range, for judging metrics: a planner's top grasps all
//! score alike, so they cannot show whether a metric orders grasps the way physics does.

use grasp_metrics::GraspMetric;
use std::collections::HashSet;

use gripper_collision::ObjectGeometry;
use mesh_sampling::{CandidateGrasp, StopReason};
use rayon::prelude::*;

use crate::collision::{check, checks, collision_free_rolls};
use crate::{
    PlanConfig, PlanError, PlannedGrasp, Scorer, contact_model, draw_round, normalize,
    sample_points, sub_seed, with_seed, wrench_space,
};

/// Up to `n` executable candidates spread evenly over the ranking of `cfg.metric`: rounds of
/// candidates are drawn as [`crate::plan`] draws them (the configured sampler and filter,
/// `cfg.pairs` per round, duplicates dropped), scored, and each checked for a collision-free
/// roll under the run's check, until `n` executable ones exist or `cfg.max_rounds` rounds
/// are drawn; the executable candidates are ranked best first (ties by draw order) and `n` of
/// them taken at evenly spaced ranks, the best always included (all of them when there are
/// at most `n`). Returned best first, each with its first collision-free roll and all of
/// them, as [`crate::plan`] returns grasps; `normalized_score` is relative to the best scored
/// candidate drawn.
///
/// # Errors
/// [`PlanError`] for a configuration [`crate::plan`] refuses, and `n == 0`.
pub fn spread_candidates(
    mesh: &mesh_sampling::MeshSurface,
    cfg: &PlanConfig,
    n: usize,
) -> Result<Vec<PlannedGrasp>, PlanError> {
    crate::plan::validate(cfg)?;
    if n == 0 {
        return Err(PlanError::Invalid {
            field: "candidates",
            expected: "at least 1",
            got: "0".into(),
        });
    }
    if cfg.placement == crate::Placement::Rest {
        let at = crate::plan::AtRest::new(mesh, cfg)?;
        let mut grasps = spread_candidates(&at.mesh_T, &at.cfg_T, n)?;
        for g in &mut grasps {
            at.to_O(g);
        }
        return Ok(grasps);
    }
    let model = contact_model(cfg.mu, cfg.facets, cfg.gamma)?;
    let space = wrench_space(mesh, cfg.rho)?;
    let scorer = Scorer::new(with_seed(cfg.metric, sub_seed(cfg.seed, 2)), model, space);
    let higher = cfg.metric.higher_is_better();
    let samples = sample_points(mesh, cfg)?;
    let object = ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles())
        .map_err(PlanError::CollisionGeometry)?;
    let checks = checks(&object, cfg, mesh.lowest_z())?;
    let mut seen = HashSet::new();
    let mut best: Option<f64> = None;
    // (score, draw order, grasp) of every executable candidate.
    let mut executable: Vec<(f64, usize, PlannedGrasp)> = Vec::new();
    let mut drawn_so_far = 0usize;
    for round in 0..cfg.max_rounds {
        let drawn = draw_round(mesh, cfg, &samples, round)?;
        let fresh: Vec<CandidateGrasp> = drawn
            .grasps
            .into_iter()
            .filter(|c| seen.insert(crate::plan::key(c)))
            .collect();
        let checked: Vec<(Option<f64>, Option<PlannedGrasp>)> = fresh
            .into_par_iter()
            .map(|candidate| {
                let Ok(score) = scorer.score(&candidate, mesh) else {
                    return (None, None);
                };
                let grasp =
                    check(&candidate, &cfg.gripper, &checks, cfg.orientations).map(|roll| {
                        PlannedGrasp {
                            rolls: collision_free_rolls(&candidate, &cfg.gripper, &checks),
                            candidate,
                            score,
                            normalized_score: 0.0,
                            roll_index: roll.index,
                            theta: roll.theta,
                            X_OG: roll.X_OG,
                            round,
                        }
                    });
                (Some(score), grasp)
            })
            .collect();
        for (score, grasp) in checked {
            if let Some(s) = score
                && best.is_none_or(|b| (higher && s > b) || (!higher && s < b))
            {
                best = Some(s);
            }
            if let Some(g) = grasp {
                executable.push((g.score, drawn_so_far, g));
            }
            drawn_so_far += 1;
        }
        if executable.len() >= n || drawn.stop == StopReason::BudgetExhausted {
            break;
        }
    }
    executable.sort_by(|a, b| {
        let by = if higher {
            b.0.total_cmp(&a.0)
        } else {
            a.0.total_cmp(&b.0)
        };
        by.then(a.1.cmp(&b.1))
    });
    let len = executable.len();
    let take: Vec<usize> = if len <= n {
        (0..len).collect()
    } else {
        (0..n).map(|s| s * len / n).collect()
    };
    let best = best.unwrap_or(0.0);
    let mut grasps: Vec<Option<PlannedGrasp>> =
        executable.into_iter().map(|(_, _, g)| Some(g)).collect();
    Ok(take
        .into_iter()
        .filter_map(|i| grasps[i].take())
        .map(|mut g| {
            g.normalized_score = normalize(g.score, best, higher);
            g
        })
        .collect())
}
