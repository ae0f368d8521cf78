//! The course experiment: plan once per metric, score every planned grasp under every
//! metric, and measure how far the metrics agree on one common candidate pool.
//!
//! Agreement is reported as each metric's "goodness" of the pool (higher is better for every
//! metric, failures last; [`GraspMetric::goodness`]) and each metric's top set; a rank
//! correlation of the goodness vectors is the caller's choice (grasp-sim has Spearman's).

use grasp_metrics::{GraspMetric, Metric};
use mesh_sampling::{CandidateGrasp, MeshSurface};
use rayon::prelude::*;

use crate::{
    PlanConfig, PlanError, PlanResult, Progress, Scorer, contact_model, draw_round, plan,
    sample_points, sub_seed, with_seed, wrench_space,
};

/// One metric's planning run in a [`Comparison`].
#[derive(Debug, Clone)]
pub struct MetricRun {
    /// The run's configuration: the base one with this metric.
    pub config: PlanConfig,
    /// What the planner returned.
    pub result: PlanResult,
    /// Per returned grasp (best first), its score under every compared metric in the
    /// comparison's order; `None` where the metric failed or the score is infinite.
    pub scores: Vec<Vec<Option<f64>>>,
}

/// How far the metrics agree on the common pool: the candidates of the planner's first round.
#[derive(Debug, Clone, PartialEq)]
pub struct Agreement {
    /// The pool.
    pub pool: Vec<CandidateGrasp>,
    /// `goodness[i][c]`: metric i's goodness of pool candidate c (`-inf` for a failure).
    pub goodness: Vec<Vec<f64>>,
    /// `top[i]`: the pool indices of metric i's best `top` candidates, best first (ties by
    /// index).
    pub top: Vec<Vec<usize>>,
    /// `top_overlap[i][j]`: how many candidates `top[i]` and `top[j]` share.
    pub top_overlap: Vec<Vec<usize>>,
}

/// The whole experiment.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The scoring metrics, in the order given, seeded as the planner seeds its own.
    pub metrics: Vec<Metric>,
    /// One planning run per metric, in the same order.
    pub runs: Vec<MetricRun>,
    /// Agreement over the common pool.
    pub agreement: Agreement,
}

impl Comparison {
    /// Every planned grasp's contacts, run by run and best first, deduplicated: returns the
    /// positions (in that flattened order) of the first appearance of each distinct pair, and
    /// for every planned grasp the index of its pair among those (a grasp planned by several
    /// metrics appears once).
    pub fn distinct_grasps(&self) -> (Vec<usize>, Vec<usize>) {
        let all: Vec<&CandidateGrasp> = self
            .runs
            .iter()
            .flat_map(|r| r.result.grasps.iter().map(|g| &g.candidate))
            .collect();
        let mut first: Vec<usize> = Vec::new();
        let mut of_grasp = Vec::with_capacity(all.len());
        for (i, c) in all.iter().enumerate() {
            let same = first.iter().position(|&j| same_contacts(all[j], c));
            of_grasp.push(same.unwrap_or_else(|| {
                first.push(i);
                first.len() - 1
            }));
        }
        (first, of_grasp)
    }
}

fn same_contacts(a: &CandidateGrasp, b: &CandidateGrasp) -> bool {
    a.contacts
        .iter()
        .zip(&b.contacts)
        .all(|(x, y)| x.p_OS == y.p_OS)
}

/// One scorer per metric, seeded as the planner seeds its own for `cfg.seed` (so scores in a
/// comparison agree with `plan`'s), with `cfg`'s contact model and wrench space.
///
/// # Errors
/// [`PlanError::ContactModel`] or [`PlanError::WrenchSpace`] for a bad model or rho.
pub fn scorers(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    metrics: &[Metric],
) -> Result<Vec<Scorer>, PlanError> {
    let model = contact_model(cfg.mu, cfg.facets, cfg.gamma)?;
    let space = wrench_space(mesh, cfg.rho)?;
    Ok(metrics
        .iter()
        .map(|&m| Scorer::new(with_seed(m, sub_seed(cfg.seed, 2)), model, space))
        .collect())
}

/// The pool indices of the `k` largest goodness values, best first; ties by lower index.
pub fn top_indices(goodness: &[f64], k: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..goodness.len()).collect();
    idx.sort_by(|&a, &b| goodness[b].total_cmp(&goodness[a]).then(a.cmp(&b)));
    idx.truncate(k);
    idx
}

/// `m[i][j]`: how many elements `sets[i]` and `sets[j]` share.
pub fn overlap_matrix(sets: &[Vec<usize>]) -> Vec<Vec<usize>> {
    sets.iter()
        .map(|a| {
            sets.iter()
                .map(|b| a.iter().filter(|x| b.contains(x)).count())
                .collect()
        })
        .collect()
}

/// Agreement of `scorers` over the first round of candidates `cfg` draws on `mesh`, with top
/// sets of `cfg.top`.
///
/// # Errors
/// The sampler's [`PlanError`]s.
pub fn agreement(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    scorers: &[Scorer],
) -> Result<Agreement, PlanError> {
    let samples = sample_points(mesh, cfg)?;
    let pool = draw_round(mesh, cfg, &samples, 0)?.grasps;
    let goodness: Vec<Vec<f64>> = scorers
        .iter()
        .map(|s| {
            pool.par_iter()
                .map(|c| {
                    s.score(c, mesh)
                        .map_or(f64::NEG_INFINITY, |v| s.metric().goodness(v))
                })
                .collect()
        })
        .collect();
    let top: Vec<Vec<usize>> = goodness.iter().map(|g| top_indices(g, cfg.top)).collect();
    let top_overlap = overlap_matrix(&top);
    Ok(Agreement {
        pool,
        goodness,
        top,
        top_overlap,
    })
}

/// Runs the experiment: `base` with each of `metrics` in turn, each planned grasp scored
/// under all of them, and their [`agreement`] on `base`'s first round.
///
/// # Errors
/// The planner's [`PlanError`]s (bad configuration, contact model or rho).
pub fn compare(
    mesh: &MeshSurface,
    base: &PlanConfig,
    metrics: &[Metric],
    progress: &dyn Progress,
) -> Result<Comparison, PlanError> {
    let scorers = scorers(mesh, base, metrics)?;
    let mut runs = Vec::with_capacity(metrics.len());
    for &metric in metrics {
        let config = PlanConfig {
            metric,
            ..base.clone()
        };
        let result = plan(mesh, &config, progress)?;
        let scores = result
            .grasps
            .iter()
            .map(|g| {
                scorers
                    .iter()
                    .map(|s| s.score(&g.candidate, mesh).ok().filter(|v| v.is_finite()))
                    .collect()
            })
            .collect();
        runs.push(MetricRun {
            config,
            result,
            scores,
        });
    }
    let agreement = agreement(mesh, base, &scorers)?;
    Ok(Comparison {
        metrics: scorers.iter().map(|s| *s.metric()).collect(),
        runs,
        agreement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NoProgress, PointSource, robust_force_closure};
    use mesh_sampling::{RepairOptions, shapes};

    #[test]
    fn top_sets_break_ties_by_index_and_rank_failures_last() {
        let g = [0.1, 0.5, f64::NEG_INFINITY, 0.5, -0.2];
        assert_eq!(top_indices(&g, 3), vec![1, 3, 0]);
        assert_eq!(top_indices(&g, 10), vec![1, 3, 0, 4, 2]);
        assert!(top_indices(&[], 3).is_empty());
        let m = overlap_matrix(&[vec![0, 1], vec![1, 2], vec![3]]);
        assert_eq!(m, vec![vec![2, 1, 0], vec![1, 2, 0], vec![0, 0, 1]]);
    }

    #[test]
    fn the_experiment_scores_each_plan_under_every_metric() {
        let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
        let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
        let base = PlanConfig {
            points: PointSource::Surface,
            pairs: 120,
            orientations: 24,
            ..PlanConfig::course(robust_force_closure())
        };
        let metrics = [Metric::ForceClosureLine, Metric::MinFriction];
        let cmp = compare(&mesh, &base, &metrics, &NoProgress).unwrap();
        assert_eq!(cmp.metrics, metrics);
        assert_eq!(cmp.runs.len(), 2);
        let scorers = scorers(&mesh, &base, &metrics).unwrap();
        for (k, run) in cmp.runs.iter().enumerate() {
            assert_eq!(run.config.metric, metrics[k]);
            assert_eq!(run.scores.len(), run.result.grasps.len());
            for (g, scores) in run.result.grasps.iter().zip(&run.scores) {
                // The planning metric's own column is the planner's score.
                assert_eq!(scores[k], Some(g.score).filter(|v| v.is_finite()));
                let again = scorers[1 - k].score(&g.candidate, &mesh).ok();
                assert_eq!(scores[1 - k], again.filter(|v| v.is_finite()));
            }
        }
        let ag = &cmp.agreement;
        let samples = sample_points(&mesh, &base).unwrap();
        assert_eq!(
            ag.pool,
            draw_round(&mesh, &base, &samples, 0).unwrap().grasps
        );
        assert_eq!(ag.goodness.len(), 2);
        for (c, cand) in ag.pool.iter().enumerate() {
            // Minimum friction is lower-is-better: its goodness is the negated score.
            let mu = scorers[1].score(cand, &mesh).unwrap();
            let want = if mu.is_finite() {
                -mu
            } else {
                f64::NEG_INFINITY
            };
            assert_eq!(ag.goodness[1][c], want);
        }
        assert!(ag.top.iter().all(|t| t.len() == base.top));
        assert_eq!(ag.top_overlap[0][0], base.top);
        assert_eq!(ag.top_overlap[0][1], ag.top_overlap[1][0]);
        let (first, of_grasp) = cmp.distinct_grasps();
        let all: Vec<_> = cmp.runs.iter().flat_map(|r| &r.result.grasps).collect();
        assert_eq!(of_grasp.len(), all.len());
        assert!(first.windows(2).all(|w| w[0] < w[1]));
        for (i, &u) in of_grasp.iter().enumerate() {
            assert!(first[u] <= i);
            assert!(same_contacts(&all[first[u]].candidate, &all[i].candidate));
        }
    }
}
