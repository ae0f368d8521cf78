//! How a candidate becomes a score: the contact model, the wrench space and one metric.

use friction_cone::{ContactModel, WrenchSpace};
use grasp_metrics::{ContactGrasp, GraspMetric, Metric, MetricError, RobustParams, SampledParams};
use mesh_sampling::{CandidateGrasp, MeshSurface};

use crate::{PlanError, RhoChoice};

/// The gravitational acceleration (m/s^2) the course uses for its gravity metric (9.81, not
/// the standard 9.80665: the course's scores are reproduced with it).
pub const COURSE_GRAVITY: f64 = 9.81;

/// `metric` with its random seed (if it has one) replaced by `seed`: randomised metrics share
/// one seed across all candidates of a run (common random numbers make the ranking compare
/// grasps, not noise), and that seed comes from the run's.
///
/// ```
/// use grasp_metrics::Metric;
/// use grasp_planner::{robust_force_closure, with_seed};
/// let Metric::RobustForceClosure(p) = with_seed(robust_force_closure(), 42) else { panic!() };
/// assert_eq!(p.seed, 42);
/// assert_eq!(with_seed(Metric::ExactEpsilon, 42), Metric::ExactEpsilon);
/// ```
pub fn with_seed(metric: Metric, seed: u64) -> Metric {
    match metric {
        Metric::RobustForceClosure(p) => Metric::RobustForceClosure(RobustParams { seed, ..p }),
        Metric::FerrariCannySampled(p) => Metric::FerrariCannySampled(SampledParams { seed, ..p }),
        other => other,
    }
}

/// Everything needed to turn candidates into scores.
#[derive(Debug, Clone)]
pub struct Scorer {
    model: ContactModel,
    space: WrenchSpace,
    metric: Metric,
}

impl Scorer {
    /// A scorer for `metric` (used as given, seed included) with the contact model and wrench
    /// space.
    pub fn new(metric: Metric, model: ContactModel, space: WrenchSpace) -> Self {
        Self {
            model,
            space,
            metric,
        }
    }

    /// The metric.
    pub fn metric(&self) -> &Metric {
        &self.metric
    }

    /// The metric's score of `candidate` on `surface`.
    ///
    /// # Errors
    /// The metric's own error, as text (coincident contacts, a failed projection, a NaN).
    pub fn score(
        &self,
        candidate: &CandidateGrasp,
        surface: &dyn friction_cone::Surface,
    ) -> Result<f64, String> {
        let grasp = self.grasp(candidate).map_err(|e| e.to_string())?;
        let s = self
            .metric
            .score(&grasp, Some(surface))
            .map_err(|e| e.to_string())?;
        if s.is_nan() {
            return Err(format!("{} returned NaN", self.metric.name()));
        }
        Ok(s)
    }

    /// The candidate as a grasp-metrics [`ContactGrasp`] (inward normals, this model and space).
    ///
    /// # Errors
    /// [`MetricError`] for non-finite or coincident contacts.
    pub fn grasp(&self, candidate: &CandidateGrasp) -> Result<ContactGrasp, MetricError> {
        let contacts = candidate
            .to_contacts()
            .map_err(|source| MetricError::Contact { index: 0, source })?;
        ContactGrasp::new(&contacts, self.model, self.space)
    }
}

/// Normalised scores: each score relative to the best one, so the best is 1. For higher-is-better
/// metrics `s / best` (all 0 when the best is not positive); for lower-is-better ones (the
/// minimum friction coefficient) `best / s` (0 for infinite, 1 where `s == best`).
///
/// ```
/// use grasp_planner::normalize;
/// assert_eq!(normalize(0.5, 1.0, true), 0.5);
/// assert_eq!(normalize(0.4, 0.2, false), 0.5);
/// assert_eq!(normalize(f64::INFINITY, 0.2, false), 0.0);
/// ```
pub fn normalize(score: f64, best: f64, higher_is_better: bool) -> f64 {
    if higher_is_better {
        if best > 0.0 && best.is_finite() {
            score / best
        } else {
            0.0
        }
    } else if score == best {
        1.0
    } else if score.is_finite() && score > 0.0 {
        best / score
    } else {
        0.0
    }
}

/// How [`normalize`] turns a score into a normalised one, in words (for reports).
///
/// ```
/// use grasp_planner::normalization_rule;
/// assert_eq!(normalization_rule(true), "score / best score among all scored candidates");
/// ```
pub fn normalization_rule(higher_is_better: bool) -> &'static str {
    if higher_is_better {
        "score / best score among all scored candidates"
    } else {
        "best score / score among all scored candidates (lower is better)"
    }
}

/// The wrench space of `mesh` for a rho choice: torques about the centre of mass `p_OM` of the
/// mesh's mass properties (frame O).
///
/// # Errors
/// [`PlanError::WrenchSpace`] when rho is not positive and finite.
pub fn wrench_space(mesh: &MeshSurface, rho: RhoChoice) -> Result<WrenchSpace, PlanError> {
    let p_OM = mesh.mass_properties().p_OC;
    let value = match rho {
        RhoChoice::Auto => friction_cone::Surface::max_distance_from(mesh, &p_OM),
        RhoChoice::Value(v) => v,
    };
    WrenchSpace::new(p_OM, value).map_err(PlanError::WrenchSpace)
}

/// The contact model: Coulomb `mu`, a `facets`-sided pyramid, torsion `gamma` (m).
///
/// # Errors
/// [`PlanError::ContactModel`] naming the bad parameter.
pub fn contact_model(mu: f64, facets: usize, gamma: f64) -> Result<ContactModel, PlanError> {
    ContactModel::new(mu, facets, gamma).map_err(PlanError::ContactModel)
}
