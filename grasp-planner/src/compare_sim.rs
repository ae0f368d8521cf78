//! The course experiment judged by physics (feature `sim`): every distinct grasp a
//! [`Comparison`] planned is simulated once, and each metric's scores of those grasps are
//! correlated with their success rates.

use grasp_sim::{
    ColliderChoice, ColliderKind, DecompositionReport, ObjectModel, Protocol, RankCorrelation,
    SimGrasp, TrialSummary, simulate, spearman,
};
use mesh_sampling::MeshSurface;

use crate::judge::rankable_goodness;
use crate::{Comparison, JudgeError, PlanConfig, sub_seed};

/// What [`simulate_comparison`] found.
#[derive(Debug, Clone)]
pub struct ComparisonTrials {
    /// The collider the trials used, and the decomposition report when one was computed.
    pub collider: (ColliderKind, Option<DecompositionReport>),
    /// One summary per distinct planned grasp, in [`Comparison::distinct_grasps`] order.
    pub distinct: Vec<TrialSummary>,
    /// For every planned grasp (run by run, best first), the index of its summary in
    /// `distinct`: a grasp planned by several metrics ran once.
    pub of_grasp: Vec<usize>,
    /// Per compared metric (the comparison's order): Spearman's rank correlation of its
    /// goodness (a failed or infinite score ranks last) with the success rates over the
    /// distinct grasps with a valid trial, or why it is undefined; and how many grasps those
    /// are.
    pub correlations: Vec<(Result<RankCorrelation, String>, usize)>,
}

/// Simulates every distinct grasp of `cmp` on `mesh` (as modelled, frame O) with `cfg`'s
/// gripper, `protocol`'s trials (the u-th distinct grasp seeded `sub_seed(cfg.seed, 1000 + u)`)
/// and the `collider` chosen for it, and correlates each metric's scores with the rates.
///
/// # Errors
/// [`JudgeError::Sim`] for a protocol, collider or grasp grasp-sim refuses.
pub fn simulate_comparison(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    cmp: &Comparison,
    collider: ColliderChoice,
    protocol: &Protocol,
) -> Result<ComparisonTrials, JudgeError> {
    protocol.validate()?;
    let object = ObjectModel::from_mesh(mesh, collider)?;
    let planned: Vec<_> = cmp.runs.iter().flat_map(|r| &r.result.grasps).collect();
    let scores: Vec<&Vec<Option<f64>>> = cmp.runs.iter().flat_map(|r| &r.scores).collect();
    let (first, of_grasp) = cmp.distinct_grasps();
    let distinct = first
        .iter()
        .enumerate()
        .map(|(u, &i)| {
            let g = planned[i];
            let grasp = SimGrasp::new(g.X_OG, g.candidate.width)?;
            simulate(
                &grasp,
                &object,
                &cfg.gripper,
                protocol,
                sub_seed(cfg.seed, 1000 + u as u64),
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let correlations = cmp
        .metrics
        .iter()
        .enumerate()
        .map(|(k, metric)| {
            let (goodness, rates): (Vec<f64>, Vec<f64>) = first
                .iter()
                .zip(&distinct)
                .filter_map(|(&i, s)| {
                    Some((
                        rankable_goodness(Some(metric), scores[i][k]),
                        s.success_rate()?,
                    ))
                })
                .unzip();
            let n = goodness.len();
            (spearman(&goodness, &rates).map_err(|e| e.to_string()), n)
        })
        .collect();
    Ok(ComparisonTrials {
        collider: (object.kind(), object.decomposition().cloned()),
        distinct,
        of_grasp,
        correlations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NoProgress, compare};
    use grasp_metrics::Metric;

    #[test]
    fn each_distinct_grasp_runs_once_and_every_metric_is_correlated() {
        let mesh = MeshSurface::from_raw(
            mesh_sampling::shapes::cuboid(nalgebra::Vector3::new(0.03, 0.03, 0.06)).unwrap(),
            &mesh_sampling::RepairOptions::default(),
        )
        .unwrap();
        let mut cfg = PlanConfig::course(Metric::ForceClosureLine);
        cfg.top = 3;
        let metrics = [Metric::ForceClosureLine, Metric::MinFriction];
        let cmp = compare(&mesh, &cfg, &metrics, &NoProgress).unwrap();
        let protocol = Protocol {
            trials: 2,
            half_step_rerun: false,
            ..Protocol::default()
        };
        let t = simulate_comparison(&mesh, &cfg, &cmp, ColliderChoice::Auto, &protocol).unwrap();
        let planned: usize = cmp.runs.iter().map(|r| r.result.grasps.len()).sum();
        assert!(planned > 0);
        assert_eq!(t.of_grasp.len(), planned);
        assert_eq!(t.distinct.len(), cmp.distinct_grasps().0.len());
        assert!(t.distinct.len() <= planned);
        assert!(t.distinct.iter().all(|s| s.trials == 2));
        assert_eq!(t.correlations.len(), metrics.len());
        for (_, n) in &t.correlations {
            assert!(*n <= t.distinct.len());
        }
        // A grasp planned twice is one trial set: the rows that share an index share a pair.
        let (first, _) = cmp.distinct_grasps();
        assert!(t.of_grasp.iter().all(|&u| u < first.len()));
        let bad = Protocol {
            trials: 0,
            ..protocol
        };
        assert!(matches!(
            simulate_comparison(&mesh, &cfg, &cmp, ColliderChoice::Auto, &bad),
            Err(JudgeError::Sim(_))
        ));
    }
}
