//! Candidates across the whole score range, for judging metrics: a planner's top grasps all
//! score alike, so they cannot show whether a metric orders grasps the way physics does.

use grasp_metrics::GraspMetric;
use std::collections::HashSet;

use gripper_collision::{ContactPair, ObjectGeometry, roll_angles};
use mesh_sampling::{CandidateGrasp, StopReason};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::collision::{check, checks, collision_free_rolls};
use crate::{
    PlanConfig, PlanError, PlannedGrasp, Roll, Scorer, contact_model, draw_round, normalize,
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
    spread_pool(mesh, cfg, n, CandidatePool::Executable)
}

/// Which candidates [`spread_pool`] draws from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CandidatePool {
    /// Candidates with a collision-free roll under the run's check ([`spread_candidates`]).
    Executable,
    /// Candidates the collision check refuses at every roll: what a planner that trusted its
    /// check would never try. Each is posed at its top-down roll (the roll whose approach
    /// points most nearly down, the first of equals), with no collision-free roll, so that
    /// physics can say whether the check was right to refuse them.
    Refused,
}

impl CandidatePool {
    /// The pool's name in reports: `executable` or `refused`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Executable => "executable",
            Self::Refused => "refused",
        }
    }
}

/// [`spread_candidates`] over either pool: `CandidatePool::Refused` draws the candidates the
/// collision check refuses at every roll the same way (rounds until `n` exist, evenly spaced
/// ranks, best first), each at its top-down roll with an empty `rolls`.
///
/// ```
/// use grasp_planner::{CandidatePool, PlanConfig, spread_pool};
/// use mesh_sampling::{MeshSurface, RepairOptions, shapes};
/// use nalgebra::Vector3;
///
/// // A 3 cm cube on the table between two tall 8 mm walls, 5 mm from its faces at +-y: the
/// // narrow fingers span only the cube, and no finger fits in a 5 mm gap.
/// let mut raw = shapes::cuboid(Vector3::repeat(0.03))?.translated(Vector3::new(0.0, 0.0, 0.015));
/// for s in [-1.0, 1.0] {
///     let wall = shapes::cuboid(Vector3::new(0.06, 0.008, 0.1))?;
///     raw.append(wall.translated(Vector3::new(0.0, s * 0.024, 0.05)));
/// }
/// let mesh = MeshSurface::from_raw(raw, &RepairOptions::default())?;
/// let cfg = PlanConfig { pairs: 100, ..PlanConfig::physical() };
/// let across = |g: &grasp_planner::PlannedGrasp| {
///     (g.candidate.contacts[1].p_OS - g.candidate.contacts[0].p_OS).normalize()
/// };
/// // Only grasps across x reach the cube; those across y (and low ones whose fingertips
/// // would meet the table) are refused at every roll.
/// let executable = spread_pool(&mesh, &cfg, 5, CandidatePool::Executable)?;
/// assert!(!executable.is_empty());
/// assert!(executable.iter().all(|g| !g.rolls.is_empty() && across(g).x.abs() > 0.9));
/// let refused = spread_pool(&mesh, &cfg, 5, CandidatePool::Refused)?;
/// assert!(refused.iter().all(|g| g.rolls.is_empty()));
/// assert!(refused.iter().any(|g| across(g).y.abs() > 0.9));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// As [`spread_candidates`].
pub fn spread_pool(
    mesh: &mesh_sampling::MeshSurface,
    cfg: &PlanConfig,
    n: usize,
    pool: CandidatePool,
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
        let mut grasps = spread_pool(&at.mesh_T, &at.cfg_T, n, pool)?;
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
    // (score, draw order, grasp) of every candidate in the pool.
    let mut pooled: Vec<(f64, usize, PlannedGrasp)> = Vec::new();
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
                let roll = check(&candidate, &cfg.gripper, &checks, cfg.orientations);
                let posed = match (pool, roll) {
                    (CandidatePool::Executable, Some(roll)) => Some((
                        roll,
                        collision_free_rolls(&candidate, &cfg.gripper, &checks),
                    )),
                    (CandidatePool::Refused, None) => {
                        top_down(&candidate, cfg.orientations).map(|roll| (roll, Vec::new()))
                    }
                    _ => None,
                };
                let grasp = posed.map(|(roll, rolls)| PlannedGrasp {
                    rolls,
                    candidate,
                    score,
                    normalized_score: 0.0,
                    roll_index: roll.index,
                    theta: roll.theta,
                    X_OG: roll.X_OG,
                    round,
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
                pooled.push((g.score, drawn_so_far, g));
            }
            drawn_so_far += 1;
        }
        if pooled.len() >= n || drawn.stop == StopReason::BudgetExhausted {
            break;
        }
    }
    pooled.sort_by(|a, b| {
        let by = if higher {
            b.0.total_cmp(&a.0)
        } else {
            a.0.total_cmp(&b.0)
        };
        by.then(a.1.cmp(&b.1))
    });
    let len = pooled.len();
    let take: Vec<usize> = if len <= n {
        (0..len).collect()
    } else {
        (0..n).map(|s| s * len / n).collect()
    };
    let best = best.unwrap_or(0.0);
    let mut grasps: Vec<Option<PlannedGrasp>> =
        pooled.into_iter().map(|(_, _, g)| Some(g)).collect();
    Ok(take
        .into_iter()
        .filter_map(|i| grasps[i].take())
        .map(|mut g| {
            g.normalized_score = normalize(g.score, best, higher);
            g
        })
        .collect())
}

/// The roll of `candidate` (of `n`) whose approach points most nearly down (+z of the placed
/// frame is up), the first of equals: the approach a robot would try first. `None` for
/// coincident contacts.
fn top_down(candidate: &CandidateGrasp, n: usize) -> Option<Roll> {
    let pair = ContactPair::new(candidate.contacts[0].p_OS, candidate.contacts[1].p_OS).ok()?;
    let up = Vector3::z_axis();
    let down = |roll: &Roll| (roll.X_OG.rotation * Vector3::z()).z;
    roll_angles(n)
        .enumerate()
        .map(|(index, theta)| Roll {
            index,
            theta,
            X_OG: pair.frame_O(theta, &up),
        })
        .min_by(|a, b| down(a).total_cmp(&down(b)))
}
