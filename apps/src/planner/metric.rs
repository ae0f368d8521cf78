//! The metrics the planner can rank by, and how a candidate becomes a scorable grasp.

use friction_cone::{ContactModel, WrenchSpace};
use grasp_metrics::{
    Grasp, GraspMetric, Gravity, Metric, MetricError, RobustParams, SampledParams,
};
use mesh_sampling::CandidateGrasp;

/// Standard gravity (m/s^2) for the gravity-resistance metric.
pub const G: f64 = 9.81;

/// A metric the planner ranks candidates by (the CLI's `--metric`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum MetricKind {
    /// Fraction of 20 contact perturbations (sigma 1.5 cm) still in force closure (course).
    RobustForceClosure,
    /// The course's sampled Ferrari-Canny: min over 10 random unit wrenches of 1/|alpha|.
    FerrariCanny,
    /// Exact Ferrari-Canny epsilon (L1 hull of the soft-finger generators).
    ExactEpsilon,
    /// The course's gravity resistance 1 / (1 + J).
    Gravity,
    /// Nguyen's two-contact line test: 1 or 0.
    ForceClosure,
    /// Minimum friction coefficient for the line test (lower is better).
    MinFriction,
}

impl MetricKind {
    /// Every planner metric, in the CLI's order.
    pub const ALL: [MetricKind; 6] = [
        MetricKind::RobustForceClosure,
        MetricKind::FerrariCanny,
        MetricKind::ExactEpsilon,
        MetricKind::Gravity,
        MetricKind::ForceClosure,
        MetricKind::MinFriction,
    ];

    /// The CLI name (kebab case), also used in JSON.
    pub fn cli_name(self) -> &'static str {
        match self {
            MetricKind::RobustForceClosure => "robust-force-closure",
            MetricKind::FerrariCanny => "ferrari-canny",
            MetricKind::ExactEpsilon => "exact-epsilon",
            MetricKind::Gravity => "gravity",
            MetricKind::ForceClosure => "force-closure",
            MetricKind::MinFriction => "min-friction",
        }
    }

    /// Whether a larger score is better (false only for the minimum friction coefficient).
    pub fn higher_is_better(self) -> bool {
        self != MetricKind::MinFriction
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
    /// A scorer for `kind` with the contact model, wrench space, object mass (kg) and seed of
    /// the randomised metrics (the same seed for every candidate: common random numbers make
    /// the ranking compare grasps, not noise).
    ///
    /// # Errors
    /// The metric's parameter errors (for example a mass <= 0).
    pub fn new(
        kind: MetricKind,
        model: ContactModel,
        space: WrenchSpace,
        mass: f64,
        seed: u64,
    ) -> Result<Self, MetricError> {
        Ok(Self {
            model,
            space,
            metric: metric_for(kind, mass, seed)?,
        })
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

    /// The candidate as a grasp-metrics [`Grasp`] (inward normals, this model and space).
    ///
    /// # Errors
    /// [`MetricError`] for non-finite or coincident contacts.
    pub fn grasp(&self, candidate: &CandidateGrasp) -> Result<Grasp, MetricError> {
        let contacts = candidate
            .to_contacts()
            .map_err(|source| MetricError::Contact { index: 0, source })?;
        Grasp::new(&contacts, self.model, self.space)
    }
}

/// The grasp-metrics metric behind `kind`, with the planner's mass and seed.
///
/// # Errors
/// [`MetricError::InvalidMass`] for a bad mass.
pub fn metric_for(kind: MetricKind, mass: f64, seed: u64) -> Result<Metric, MetricError> {
    Ok(match kind {
        MetricKind::RobustForceClosure => Metric::RobustForceClosure(RobustParams {
            seed,
            ..RobustParams::default()
        }),
        MetricKind::FerrariCanny => Metric::FerrariCannySampled(SampledParams {
            seed,
            ..SampledParams::default()
        }),
        MetricKind::ExactEpsilon => Metric::Epsilon,
        MetricKind::Gravity => Metric::GravityResistance(Gravity::new(mass, G)?),
        MetricKind::ForceClosure => Metric::ForceClosureLine,
        MetricKind::MinFriction => Metric::MinFriction,
    })
}
