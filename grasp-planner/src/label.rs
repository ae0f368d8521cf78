//! Dataset labels for one object: the planner's grasps plus candidates drawn across the whole
//! score range, each scored under every grasp-metrics metric and by [`crate::pfc`]. A
//! learning dataset needs the bad grasps as much as the good ones, so the candidates are
//! [`spread_pool`]'s, not only the top.

use grasp_metrics::{GraspMetric, Metric};
use mesh_sampling::MeshSurface;
use nalgebra::Isometry3;
use rayon::prelude::*;

use crate::pfc::{HoldModel, PoseNoise, pfc};
use crate::plan::AtRest;
use crate::{
    CandidatePool, NoProgress, Placement, PlanConfig, PlanError, PlanResult, PlannedGrasp,
    all_metrics, plan, scorers, spread_pool, sub_seed,
};

/// The name the probability of force closure ([`crate::pfc`]) is reported under, beside
/// grasp-metrics' [`Metric::NAMES`], by [`label`] and `judge`.
pub const PFC_NAME: &str = "pfc";

/// The score columns of `metrics` then [`PFC_NAME`]: the order of [`grasp_scores`].
pub(crate) fn score_names(metrics: &[Metric]) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = metrics.iter().map(|m| m.name()).collect();
    names.push(PFC_NAME);
    names
}

/// A grasp's score under each of `scorers` (`None` where one failed), then its probability of
/// force closure at `g.X_OG` (`samples` poses seeded `sub_seed(seed, 3)`): one row of
/// [`label`]'s and `judge`'s scores.
#[allow(clippy::too_many_arguments)]
pub(crate) fn grasp_scores(
    mesh: &MeshSurface,
    g: &PlannedGrasp,
    scorers: &[crate::Scorer],
    gripper: &gripper_collision::ParallelGripper,
    hold: &HoldModel,
    noise: &PoseNoise,
    samples: usize,
    seed: u64,
) -> Result<Vec<Option<f64>>, PlanError> {
    let mut scores: Vec<Option<f64>> = scorers
        .iter()
        .map(|s| s.score(&g.candidate, mesh).ok())
        .collect();
    let p = pfc(
        mesh,
        &g.X_OG,
        gripper,
        hold,
        noise,
        samples,
        sub_seed(seed, 3),
    )?;
    scores.push(Some(p.probability()));
    Ok(scores)
}

/// How [`label`] draws and scores.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelConfig {
    /// Candidates drawn across the ranking of the configuration's metric, beside the planned
    /// grasps (0: the planned grasps only).
    pub candidates: usize,
    /// Perturbed gripper poses per grasp for the probability of force closure.
    pub pfc_samples: usize,
    /// The pose and friction noise of the probability of force closure.
    pub noise: PoseNoise,
    /// The object's mass (kg), for the gravity metrics and the hold model.
    pub mass_kg: f64,
}

impl Default for LabelConfig {
    /// 100 candidates, 50 pfc samples (the physical planner's), the default noise, 0.25 kg.
    fn default() -> Self {
        Self {
            candidates: 100,
            pfc_samples: 50,
            noise: PoseNoise::default(),
            mass_kg: 0.25,
        }
    }
}

/// One labelled grasp.
#[derive(Debug, Clone)]
pub struct LabelledGrasp {
    /// Its rank (0-based) among the planner's returned grasps; `None` for a drawn candidate.
    pub planned_rank: Option<usize>,
    /// The grasp, in the object's frame O (at its first collision-free roll).
    pub grasp: PlannedGrasp,
    /// Its score under each metric in [`Labels::metrics`] order; `None` where the metric
    /// failed on it.
    pub scores: Vec<Option<f64>>,
}

/// What [`label`] found for one object.
#[derive(Debug, Clone)]
pub struct Labels {
    /// The score columns: [`Metric::NAMES`], then [`PFC_NAME`].
    pub metrics: Vec<&'static str>,
    /// The planned grasps (best first), then the candidates (best first under the
    /// configuration's metric).
    pub grasps: Vec<LabelledGrasp>,
    /// The planner's run (its grasps are the planned rows; its stop says why there are none).
    pub plan: PlanResult,
    /// Pose of O in the table frame T the grasps were scored in: the resting pose under
    /// [`Placement::Rest`], the identity as modelled. Physics trials of the grasps belong on
    /// the mesh turned by it, with the grasps turned with it.
    pub X_TO: Isometry3<f64>,
}

/// Plans on `mesh` with `cfg`, draws `lc.candidates` more executable candidates across the
/// ranking of `cfg.metric` (seeded from `cfg.seed`), and scores every grasp under every
/// metric (seeded as the planner seeds them, for `lc.mass_kg`) and by the probability of force
/// closure. Everything is scored with the object where the configuration plans it (at rest
/// or as modelled), and returned in O. Deterministic for a configuration, whatever the
/// number of threads.
///
/// # Errors
/// [`PlanError`] for a configuration the planner refuses, a mass the gravity metrics refuse,
/// or no pfc samples.
pub fn label(mesh: &MeshSurface, cfg: &PlanConfig, lc: &LabelConfig) -> Result<Labels, PlanError> {
    if lc.pfc_samples == 0 {
        return Err(PlanError::Invalid {
            field: "label.pfc_samples",
            expected: "at least 1",
            got: "0".into(),
        });
    }
    lc.noise.validate()?;
    let result = plan(mesh, cfg, &NoProgress)?;
    // Score where the planner planned: in the table frame T of a resting object (the gravity
    // metrics and the pads' hold depend on which way is down).
    let rest = match cfg.placement {
        Placement::Rest => Some(AtRest::new(mesh, cfg)?),
        Placement::AsModelled => None,
    };
    let (mesh_T, cfg_T, X_TO) = match &rest {
        Some(at) => (&at.mesh_T, &at.cfg_T, at.X_TO),
        None => (mesh, cfg, Isometry3::identity()),
    };
    let mut grasps: Vec<(Option<usize>, PlannedGrasp)> = result
        .grasps
        .iter()
        .enumerate()
        .map(|(i, g)| (Some(i), g.transformed(&X_TO)))
        .collect();
    if lc.candidates > 0 {
        let drawn = spread_pool(mesh_T, cfg_T, lc.candidates, CandidatePool::Executable)?;
        grasps.extend(drawn.into_iter().map(|g| (None, g)));
    }
    let metrics: Vec<Metric> =
        all_metrics(lc.mass_kg, cfg.seed).map_err(|e| PlanError::Metric {
            metric: "all",
            message: e.to_string(),
        })?;
    let scorers = scorers(mesh_T, cfg_T, &metrics)?;
    let hold = HoldModel {
        mu: cfg.mu,
        mass_kg: lc.mass_kg,
        ..HoldModel::new(mesh_T.mass_properties().p_OC)
    };
    let X_OT = X_TO.inverse();
    let labelled = grasps
        .into_par_iter()
        .map(|(planned_rank, g)| {
            let scores = grasp_scores(
                mesh_T,
                &g,
                &scorers,
                &cfg.gripper,
                &hold,
                &lc.noise,
                lc.pfc_samples,
                cfg.seed,
            )?;
            Ok(LabelledGrasp {
                planned_rank,
                grasp: g.transformed(&X_OT),
                scores,
            })
        })
        .collect::<Result<Vec<_>, PlanError>>()?;
    Ok(Labels {
        metrics: score_names(&metrics),
        grasps: labelled,
        plan: result,
        X_TO,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_sampling::{RepairOptions, shapes};
    use nalgebra::Vector3;

    fn block() -> MeshSurface {
        let raw = shapes::cuboid(Vector3::new(0.03, 0.05, 0.08)).unwrap();
        MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
    }

    #[test]
    fn planned_rows_come_first_then_candidates_each_with_every_metric() {
        let mesh = block();
        let cfg = PlanConfig::physical();
        let lc = LabelConfig {
            candidates: 12,
            pfc_samples: 20,
            ..LabelConfig::default()
        };
        let l = label(&mesh, &cfg, &lc).unwrap();
        assert_eq!(l.metrics.len(), Metric::NAMES.len() + 1);
        assert_eq!(*l.metrics.last().unwrap(), PFC_NAME);
        let planned = l.plan.grasps.len();
        assert!(planned > 0);
        for (i, g) in l.grasps.iter().enumerate() {
            assert_eq!(g.planned_rank, (i < planned).then_some(i));
            assert_eq!(g.scores.len(), l.metrics.len());
            let p = g.scores.last().unwrap().unwrap();
            assert!((0.0..=1.0).contains(&p), "{p}");
        }
        assert!(l.grasps.len() > planned && l.grasps.len() <= planned + 12);
        // The planned rows are the planner's grasps, back in O.
        for (row, g) in l.grasps.iter().zip(&l.plan.grasps) {
            assert!((row.grasp.X_OG.translation.vector - g.X_OG.translation.vector).norm() < 1e-12);
            assert_eq!(row.grasp.candidate.width, g.candidate.width);
        }
        // The candidates' contacts are on the mesh in O.
        for g in &l.grasps {
            for c in &g.grasp.candidate.contacts {
                let q = mesh.project_point(&c.p_OS).unwrap();
                assert!(q.signed_distance.abs() < 1e-9, "{}", q.signed_distance);
            }
        }
        // Same configuration, same labels.
        let again = label(&mesh, &cfg, &lc).unwrap();
        assert_eq!(again.grasps.len(), l.grasps.len());
        for (a, b) in again.grasps.iter().zip(&l.grasps) {
            assert_eq!(a.scores, b.scores);
            assert_eq!(a.grasp.X_OG, b.grasp.X_OG);
        }
    }

    #[test]
    fn no_pfc_samples_is_refused_by_name() {
        let lc = LabelConfig {
            pfc_samples: 0,
            ..LabelConfig::default()
        };
        let e = label(&block(), &PlanConfig::physical(), &lc).unwrap_err();
        assert!(e.to_string().contains("label.pfc_samples"), "{e}");
    }
}
