//! Every metric by name, so a planner can take any of them from its configuration.

use std::str::FromStr;

use friction_cone::Surface;

use crate::closure::{
    SpanCertificate, force_closure_line, force_closure_qp, force_closure_span, min_friction,
};
use crate::epsilon::{epsilon_l1, epsilon_linf};
use crate::error::MetricError;
use crate::grasp::ContactGrasp;
use crate::gravity::{DEFAULT_F_MAX, Gravity, gravity_margin, gravity_resistance};
use crate::robust::{RobustParams, robust_force_closure};
use crate::sampled::{SampledParams, ferrari_canny_sampled};

/// A grasp quality metric: anything that scores a grasp, optionally using the object's surface.
pub trait GraspMetric {
    /// The metric's name (one of [`Metric::NAMES`] for the built-in ones).
    fn name(&self) -> &'static str;

    /// Whether a larger score is a better grasp (false only for minimum friction).
    fn higher_is_better(&self) -> bool {
        true
    }

    /// `score` as "goodness", where higher is better for every metric: the score itself, or
    /// its negation for a lower-is-better metric; `-inf` for a non-finite score (a failed or
    /// infinite score ranks last).
    ///
    /// ```
    /// use grasp_metrics::{GraspMetric, Metric};
    /// assert_eq!(Metric::MinFriction.goodness(0.3), -0.3);
    /// assert_eq!(Metric::MinFriction.goodness(f64::INFINITY), f64::NEG_INFINITY);
    /// assert_eq!(Metric::ExactEpsilon.goodness(0.2), 0.2);
    /// ```
    fn goodness(&self, score: f64) -> f64 {
        if !score.is_finite() {
            f64::NEG_INFINITY
        } else if self.higher_is_better() {
            score
        } else {
            -score
        }
    }

    /// Scores `grasp`; `surface` is needed by metrics that perturb contacts.
    ///
    /// # Errors
    /// The metric's own errors, and [`MetricError::MissingSurface`] when it needs a surface.
    fn score(
        &self,
        grasp: &ContactGrasp,
        surface: Option<&dyn Surface>,
    ) -> Result<f64, MetricError>;
}

/// The built-in metrics, each with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Metric {
    /// (a) line test: 1 or 0.
    ForceClosureLine,
    /// (b) positive span: 1 or 0.
    ForceClosureSpan(SpanCertificate),
    /// (c) course QP for `+-e_i`: 1 or 0.
    ForceClosureQp,
    /// Minimum friction coefficient for the line test (lower is better; `inf` if none works).
    MinFriction,
    /// Course gravity resistance `1 / (1 + J)`.
    GravityResistance(Gravity),
    /// Gravity margin factor `k` with a per-contact normal force limit (N).
    GravityMargin {
        /// The load.
        gravity: Gravity,
        /// Per-contact normal force limit (N).
        f_max: f64,
    },
    /// Course Ferrari-Canny (random unit wrenches, one QP each).
    FerrariCannySampled(SampledParams),
    /// Exact Ferrari-Canny epsilon, L1 hull (the CLI's `exact-epsilon`).
    ExactEpsilon,
    /// Exact epsilon, L-infinity hull.
    EpsilonLinf,
    /// Robust force closure (needs a surface).
    RobustForceClosure(RobustParams),
}

impl Metric {
    /// Every accepted name, in the order of the variants.
    pub const NAMES: &'static [&'static str] = &[
        "force_closure",
        "force_closure_span",
        "force_closure_qp",
        "min_friction",
        "gravity_resistance",
        "gravity_margin",
        "ferrari_canny",
        "epsilon",
        "epsilon_linf",
        "robust_force_closure",
    ];

    /// The metric called `name` (one of [`Metric::NAMES`]) with its default parameters (the
    /// course's: 0.25 kg, N = 10 cube samples, N = 20 perturbations of 1.5 cm with the line
    /// test, f_max = 30 N, seed 0).
    ///
    /// # Errors
    /// [`MetricError::UnknownMetric`].
    ///
    /// ```
    /// use grasp_metrics::{GraspMetric, Metric};
    /// let m = Metric::from_name("epsilon")?;
    /// assert_eq!(m.name(), "epsilon");
    /// assert!(Metric::from_name("epsilon_l2").is_err());
    /// # Ok::<(), grasp_metrics::MetricError>(())
    /// ```
    pub fn from_name(name: &str) -> Result<Self, MetricError> {
        Ok(match name {
            "force_closure" => Self::ForceClosureLine,
            "force_closure_span" => Self::ForceClosureSpan(SpanCertificate::Qp),
            "force_closure_qp" => Self::ForceClosureQp,
            "min_friction" => Self::MinFriction,
            "gravity_resistance" => Self::GravityResistance(Gravity::default()),
            "gravity_margin" => Self::GravityMargin {
                gravity: Gravity::default(),
                f_max: DEFAULT_F_MAX,
            },
            "ferrari_canny" => Self::FerrariCannySampled(SampledParams::default()),
            "epsilon" => Self::ExactEpsilon,
            "epsilon_linf" => Self::EpsilonLinf,
            "robust_force_closure" => Self::RobustForceClosure(RobustParams::default()),
            _ => {
                return Err(MetricError::UnknownMetric {
                    name: name.to_owned(),
                    expected: Self::NAMES.join(", "),
                });
            }
        })
    }
}

impl FromStr for Metric {
    type Err = MetricError;

    fn from_str(s: &str) -> Result<Self, MetricError> {
        Self::from_name(s)
    }
}

fn indicator(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

impl GraspMetric for Metric {
    fn name(&self) -> &'static str {
        let i = match self {
            Self::ForceClosureLine => 0,
            Self::ForceClosureSpan(_) => 1,
            Self::ForceClosureQp => 2,
            Self::MinFriction => 3,
            Self::GravityResistance(_) => 4,
            Self::GravityMargin { .. } => 5,
            Self::FerrariCannySampled(_) => 6,
            Self::ExactEpsilon => 7,
            Self::EpsilonLinf => 8,
            Self::RobustForceClosure(_) => 9,
        };
        Self::NAMES[i]
    }

    fn higher_is_better(&self) -> bool {
        !matches!(self, Self::MinFriction)
    }

    fn score(
        &self,
        grasp: &ContactGrasp,
        surface: Option<&dyn Surface>,
    ) -> Result<f64, MetricError> {
        Ok(match self {
            Self::ForceClosureLine => indicator(force_closure_line(grasp)?.closure),
            Self::ForceClosureSpan(c) => indicator(force_closure_span(grasp, *c)?.closure),
            Self::ForceClosureQp => indicator(force_closure_qp(grasp)?.closure),
            Self::MinFriction => min_friction(grasp)?.mu_min,
            Self::GravityResistance(g) => gravity_resistance(grasp, g)?.quality,
            Self::GravityMargin { gravity, f_max } => {
                gravity_margin(grasp, gravity, *f_max)?.factor
            }
            Self::FerrariCannySampled(p) => ferrari_canny_sampled(grasp, p)?.quality,
            Self::ExactEpsilon => epsilon_l1(grasp)?.epsilon,
            Self::EpsilonLinf => epsilon_linf(grasp)?.epsilon,
            Self::RobustForceClosure(p) => {
                let surface = surface.ok_or(MetricError::MissingSurface {
                    metric: "robust_force_closure",
                })?;
                robust_force_closure(grasp, surface, p)?.score
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goodness_is_higher_for_better_grasps_under_every_metric() {
        for name in Metric::NAMES {
            let m = Metric::from_name(name).unwrap();
            let (worse, better) = if m.higher_is_better() {
                (0.2, 0.7)
            } else {
                (0.7, 0.2)
            };
            assert!(m.goodness(better) > m.goodness(worse), "{name}");
            assert_eq!(m.goodness(f64::NAN), f64::NEG_INFINITY, "{name}");
            assert_eq!(m.goodness(f64::INFINITY), f64::NEG_INFINITY, "{name}");
        }
        assert_eq!(Metric::MinFriction.goodness(0.25), -0.25);
        assert_eq!(Metric::ExactEpsilon.goodness(0.25), 0.25);
    }
}
