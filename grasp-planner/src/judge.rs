//! Metrics judged by physics (feature `sim`): candidates across the score range, each scored
//! by every metric and simulated with grasp-sim, and per metric how well its scores predict
//! what holds.

use grasp_metrics::{GraspMetric, Metric};
use grasp_sim::{
    ColliderChoice, DecompositionParams, DecompositionReport, MassSource, ObjectModel, Protocol,
    RankCorrelation, SimError, SimGrasp, TrialSummary, average_precision, simulate, spearman,
    top_k_mean,
};
use mesh_sampling::MeshSurface;

use crate::Placement;
use crate::label::{grasp_scores, score_names};
use crate::pfc::{HoldModel, PoseNoise};
use crate::{
    CandidatePool, PlanConfig, PlanError, PlannedGrasp, all_metrics, scorers, spread_pool, sub_seed,
};

/// A score's goodness under `metric` (higher is better; the score itself without a metric,
/// as for pfc) for rank correlations: a failed or infinite score ranks below every real one
/// but stays finite for the rank arithmetic.
pub(crate) fn rankable_goodness(metric: Option<&Metric>, score: Option<f64>) -> f64 {
    let g = match (score, metric) {
        (Some(s), Some(m)) => m.goodness(s),
        (Some(s), None) => s,
        (None, _) => f64::NEG_INFINITY,
    };
    if g.is_finite() { g } else { f64::MIN }
}

/// How [`judge`] draws, scores and simulates.
#[derive(Debug, Clone, PartialEq)]
pub struct JudgeConfig {
    /// Candidates drawn across the ranking ([`spread_pool`]). Default 200.
    pub candidates: usize,
    /// Which candidates: the executable ones (default; the metrics are judged on what a
    /// planner could return) or those the collision check refuses (whether it was right to).
    pub pool: CandidatePool,
    /// Object mass (kg), for the gravity metric, the hold model and the trials. Default 0.25.
    pub mass_kg: f64,
    /// The object's collider in the trials. Default [`ColliderChoice::Auto`].
    pub collider: ColliderChoice,
    /// Where the trials' mass centre and inertia come from. Default [`MassSource::Auto`] (the
    /// convex hull's solid for an open mesh).
    pub mass_source: MassSource,
    /// The trials' protocol (its `trials` per candidate, default 20; `object_mass` is replaced
    /// by `mass_kg`). Default grasp-sim's, without the half-step rerun.
    pub protocol: Protocol,
    /// Perturbed poses per candidate for [`crate::pfc`]. Default 100.
    pub pfc_samples: usize,
    /// Gripper pose and friction noise of [`crate::pfc`]. Default [`PoseNoise::default`].
    pub noise: PoseNoise,
    /// A candidate is good when its simulated success rate is at least this (the average
    /// precision's label). Default 0.8.
    pub good_rate: f64,
    /// How many of each metric's best candidates [`MetricVerdict::top_k_success`] averages.
    /// Default 5.
    pub top_k: usize,
}

impl Default for JudgeConfig {
    fn default() -> Self {
        Self {
            candidates: 200,
            pool: CandidatePool::Executable,
            mass_kg: 0.25,
            collider: ColliderChoice::Auto,
            mass_source: MassSource::Auto,
            protocol: Protocol {
                half_step_rerun: false,
                ..Protocol::default()
            },
            pfc_samples: 100,
            noise: PoseNoise::default(),
            good_rate: 0.8,
            top_k: 5,
        }
    }
}

/// Why [`judge`] could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JudgeError {
    /// The planner's configuration or a score was refused.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// grasp-sim refused the object, the protocol or a grasp.
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
}

/// One candidate: its scores and what the simulation made of it.
#[derive(Debug, Clone)]
pub struct JudgedCandidate {
    /// The grasp (contacts, roll, `X_OG`); its `score` is the ranking metric's.
    pub grasp: PlannedGrasp,
    /// Raw score per metric, in [`Judgement::metrics`] order (`None` where the metric
    /// failed on this grasp).
    pub scores: Vec<Option<f64>>,
    /// Goodness per metric, higher better for every metric ([`GraspMetric::goodness`]; the
    /// probability itself for [`crate::PFC_NAME`]), a failed score `f64::MIN` so that it ranks last
    /// and the rank arithmetic stays finite.
    pub goodness: Vec<f64>,
    /// The trials.
    pub simulated: TrialSummary,
}

/// How well one metric's scores predict the simulated success rates.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricVerdict {
    /// Spearman's rank correlation of the metric's goodness (higher is better for every
    /// metric; a failed score ranks last) with the success rates, or why it is undefined.
    pub spearman: Result<RankCorrelation, String>,
    /// Mean success rate of the metric's best [`JudgeConfig::top_k`] candidates (`None`
    /// without candidates).
    pub top_k_success: Option<f64>,
    /// Average precision of the metric for "good" candidates ([`JudgeConfig::good_rate`]),
    /// `None` when no candidate is good.
    pub average_precision: Option<f64>,
}

/// Everything [`judge`] found.
#[derive(Debug, Clone)]
pub struct Judgement {
    /// The metrics' names: every grasp-metrics metric ([`Metric::NAMES`]), then [`crate::PFC_NAME`].
    pub metrics: Vec<&'static str>,
    /// The candidates whose trials had a valid outcome, best first under the ranking metric.
    pub candidates: Vec<JudgedCandidate>,
    /// One verdict per metric, in [`Judgement::metrics`] order.
    pub verdicts: Vec<MetricVerdict>,
    /// The collider the trials used, and the decomposition report when one was computed
    /// (see [`ObjectModel::decomposition`]).
    pub collider: (grasp_sim::ColliderKind, Option<DecompositionReport>),
    /// Where the trials' mass centre and inertia came from ([`ObjectModel::mass_source`]).
    pub mass_source: MassSource,
    /// How the object lay on the table under [`Placement::Rest`] (`None` as modelled); the
    /// candidates are in O either way and the trials ran on the object in that pose.
    pub rest: Option<mesh_sampling::RestingPose>,
    /// Pose of O in the table frame T of the trials (the identity as modelled).
    pub X_TO: nalgebra::Isometry3<f64>,
}

/// Draws `jc.candidates` candidates of `jc.pool` across `cfg.metric`'s ranking, scores each
/// under every grasp-metrics metric (seeded as the planner seeds them) and by
/// [`crate::pfc`] at its pose, simulates each (`jc.protocol.trials` trials, seeded per
/// candidate from `cfg.seed`), and judges every metric against the success rates.
///
/// # Errors
/// [`JudgeError::Plan`] for a configuration the planner refuses or a bad [`JudgeConfig`]
/// field, [`JudgeError::Sim`] for an object or protocol grasp-sim refuses.
pub fn judge(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    jc: &JudgeConfig,
) -> Result<Judgement, JudgeError> {
    match cfg.placement {
        Placement::AsModelled => judge_placed(mesh, cfg, jc),
        Placement::Rest => {
            // Candidates, scores and trials all on the object lying at rest (the trials start
            // from the resting pose instead of tipping into it), reported in O.
            let at = crate::plan::AtRest::new(mesh, cfg)?;
            let mut j = judge_placed(&at.mesh_T, &at.cfg_T, jc)?;
            for c in &mut j.candidates {
                at.to_O(&mut c.grasp);
            }
            j.rest = Some(at.rest);
            j.X_TO = at.X_TO;
            Ok(j)
        }
    }
}

/// [`judge`] on a mesh already in the frame it lies in on the table.
fn judge_placed(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    jc: &JudgeConfig,
) -> Result<Judgement, JudgeError> {
    for (field, ok) in [
        ("judge.pfc_samples", jc.pfc_samples > 0),
        ("judge.top_k", jc.top_k > 0),
        ("judge.good_rate", jc.good_rate.is_finite()),
    ] {
        if !ok {
            return Err(PlanError::Invalid {
                field,
                expected: "at least 1 (a finite rate for good_rate)",
                got: format!("{jc:?}"),
            }
            .into());
        }
    }
    let protocol = Protocol {
        object_mass: jc.mass_kg,
        ..jc.protocol
    };
    protocol.validate()?;
    let metrics: Vec<Metric> =
        all_metrics(jc.mass_kg, cfg.seed).map_err(|e| PlanError::Metric {
            metric: "all",
            message: e.to_string(),
        })?;
    let scorers = scorers(mesh, cfg, &metrics)?;
    let object = ObjectModel::from_mesh_with_mass(
        mesh,
        jc.collider,
        &DecompositionParams::default(),
        jc.mass_source,
    )?;
    // The trials' own mass centre (the hull's for an open mesh), so both judge one object.
    let hold_model = HoldModel {
        mu: cfg.mu,
        mass_kg: jc.mass_kg,
        ..HoldModel::new(object.p_OC())
    };
    let mut candidates = Vec::new();
    for (i, grasp) in spread_pool(mesh, cfg, jc.candidates, jc.pool)?
        .into_iter()
        .enumerate()
    {
        let scores = grasp_scores(
            mesh,
            &grasp,
            &scorers,
            &cfg.gripper,
            &hold_model,
            &jc.noise,
            jc.pfc_samples,
            cfg.seed,
        )?;
        let sim_grasp = SimGrasp::new(grasp.X_OG, grasp.candidate.width)?;
        let simulated = simulate(
            &sim_grasp,
            &object,
            &cfg.gripper,
            &protocol,
            sub_seed(cfg.seed, 1000 + i as u64),
        )?;
        if simulated.success_rate().is_some() {
            let goodness = scores
                .iter()
                .enumerate()
                .map(|(k, &s)| rankable_goodness(metrics.get(k), s))
                .collect();
            candidates.push(JudgedCandidate {
                grasp,
                scores,
                goodness,
                simulated,
            });
        }
    }
    let rates: Vec<f64> = candidates
        .iter()
        .filter_map(|c| c.simulated.success_rate())
        .collect();
    let names = score_names(&metrics);
    let verdicts = (0..names.len())
        .map(|k| -> Result<MetricVerdict, JudgeError> {
            let g: Vec<f64> = candidates.iter().map(|c| c.goodness[k]).collect();
            Ok(MetricVerdict {
                spearman: spearman(&g, &rates).map_err(|e| e.to_string()),
                top_k_success: if g.is_empty() {
                    None
                } else {
                    Some(top_k_mean(&g, &rates, jc.top_k)?)
                },
                average_precision: average_precision(&g, &rates, jc.good_rate)?,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Judgement {
        metrics: names,
        candidates,
        verdicts,
        collider: (object.kind(), object.decomposition().cloned()),
        mass_source: object.mass_source(),
        rest: None,
        X_TO: nalgebra::Isometry3::identity(),
    })
}
