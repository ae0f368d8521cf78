//! The command line's names for the planner's choices, and planner errors in flag names.
//!
//! grasp-planner's configuration is plain types; these `clap` enums are their command-line
//! spelling (kebab case, also used in the JSON), mapped onto them in one place.

use grasp_metrics::{Gravity, Metric, RobustParams, SampledParams};
use grasp_planner::{COURSE_GRAVITY, CheckDepth, CollisionCheck, PlanError, PointSource, Sampler};

/// `--metric`: the metric that ranks the candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum MetricArg {
    /// Fraction of 20 contact perturbations (sigma 1.5 cm) still in force closure (course).
    RobustForceClosure,
    /// The course's sampled Ferrari-Canny: min over 10 random unit wrenches of 1/|alpha|.
    FerrariCanny,
    /// Exact Ferrari-Canny epsilon (L1 hull of the soft-finger generators).
    ExactEpsilon,
    /// The course's gravity resistance 1 / (1 + J), for the object's `--mass`.
    Gravity,
    /// Nguyen's two-contact line test: 1 or 0.
    ForceClosure,
    /// Minimum friction coefficient for the line test (lower is better).
    MinFriction,
}

impl MetricArg {
    /// Every planner metric, in the command line's order.
    pub const ALL: [MetricArg; 6] = [
        MetricArg::RobustForceClosure,
        MetricArg::FerrariCanny,
        MetricArg::ExactEpsilon,
        MetricArg::Gravity,
        MetricArg::ForceClosure,
        MetricArg::MinFriction,
    ];

    /// The command-line name (kebab case), also used in JSON.
    pub fn cli_name(self) -> &'static str {
        match self {
            MetricArg::RobustForceClosure => "robust-force-closure",
            MetricArg::FerrariCanny => "ferrari-canny",
            MetricArg::ExactEpsilon => "exact-epsilon",
            MetricArg::Gravity => "gravity",
            MetricArg::ForceClosure => "force-closure",
            MetricArg::MinFriction => "min-friction",
        }
    }

    /// The grasp-metrics metric with the course's parameters; `mass` (kg) is the gravity
    /// metric's load under [`COURSE_GRAVITY`]. The randomised metrics' seeds are the planner's
    /// to set.
    ///
    /// # Errors
    /// A message naming `--mass` when the gravity metric's mass is not positive and finite.
    pub fn metric(self, mass: f64) -> Result<Metric, String> {
        Ok(match self {
            MetricArg::RobustForceClosure => Metric::RobustForceClosure(RobustParams::default()),
            MetricArg::FerrariCanny => Metric::FerrariCannySampled(SampledParams::default()),
            MetricArg::ExactEpsilon => Metric::ExactEpsilon,
            MetricArg::Gravity => Metric::GravityResistance(
                Gravity::new(mass, COURSE_GRAVITY).map_err(|e| format!("--mass: {e}"))?,
            ),
            MetricArg::ForceClosure => Metric::ForceClosureLine,
            MetricArg::MinFriction => Metric::MinFriction,
        })
    }
}

/// `--sampler`: how candidate contact pairs are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SamplerArg {
    /// Random pairs of the N sample points (the course).
    Pairs,
    /// mesh-sampling's antipodal sampler (rays inside the friction cone).
    Antipodal,
}

impl SamplerArg {
    /// The planner's sampler.
    pub fn sampler(self) -> Sampler {
        match self {
            SamplerArg::Pairs => Sampler::Pairs,
            SamplerArg::Antipodal => Sampler::Antipodal,
        }
    }
}

/// `--points`: where the pair sampler's N points come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PointsArg {
    /// N distinct mesh vertices with vertex normals (the course).
    Vertices,
    /// N area-uniform surface points with face normals.
    Surface,
}

impl PointsArg {
    /// The planner's point source.
    pub fn source(self) -> PointSource {
        match self {
            PointsArg::Vertices => PointSource::Vertices,
            PointsArg::Surface => PointSource::Surface,
        }
    }
}

/// `--collision`: which collision check decides feasibility.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CollisionArg {
    /// The course's 5 segments cast back along the approach (no table).
    Segments,
    /// The swept check: closed pose, approach sweep, closing sweep and the table.
    Swept,
    /// The open gripper's approach sweep and the table; the jaws stop where they first touch.
    Approach,
}

impl CollisionArg {
    /// The planner's collision check.
    pub fn check(self) -> CollisionCheck {
        match self {
            CollisionArg::Segments => CollisionCheck::Segments,
            CollisionArg::Swept => CollisionCheck::Swept,
            CollisionArg::Approach => CollisionCheck::Approach,
        }
    }
}

/// `--check-depth`: how far down the ranking each round collision-checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CheckDepthArg {
    /// The course's rule: only the current top N; resample when they collide.
    Top,
    /// Keep checking the next best until N feasible grasps are found or the pool is exhausted.
    UntilTop,
}

impl CheckDepthArg {
    /// The planner's check depth.
    pub fn depth(self) -> CheckDepth {
        match self {
            CheckDepthArg::Top => CheckDepth::Top,
            CheckDepthArg::UntilTop => CheckDepth::UntilTop,
        }
    }
}

/// A planner error in the command line's words: configuration fields become their flags
/// (`max_rounds` is `--max-rounds`), so a user reads what to change.
pub fn plan_error_message(e: &PlanError) -> String {
    let flag = |field: &str| match field {
        // The physical profile's noise and ranking fields have flags of their own names.
        "noise.translation_m" => "--pose-sigma".to_string(),
        "noise.rotation_rad" => "--rotation-sigma".to_string(),
        "noise.log_mu" => "--mu-sigma".to_string(),
        "ranking.samples" => "--pfc-samples".to_string(),
        "ranking.min_probability" => "--min-pfc".to_string(),
        "hold.mass_kg" => "--mass".to_string(),
        "hold.mu" => "--mu".to_string(),
        _ => format!("--{}", field.replace('_', "-")),
    };
    match e {
        PlanError::Invalid {
            field,
            expected,
            got,
        } => format!("{} must be {expected}, got {got}", flag(field)),
        PlanError::Samples { samples, source } => format!("--samples {samples}: {source}"),
        PlanError::Orientations(source) => format!("--orientations: {source}"),
        PlanError::ContactModel(source) => {
            format!("contact model (--mu, --facets, --gamma): {source}")
        }
        PlanError::InvalidWidths {
            min_width,
            max_width,
        } => format!(
            "width bounds must be finite with 0 <= --min-width < --max-width, got [{min_width}, {max_width}] m"
        ),
        PlanError::Rest(source) => format!(
            "the physical profile plans for the object where it comes to rest, and found none ({source}); --profile course plans for it as modelled"
        ),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_metrics::GraspMetric;

    #[test]
    fn names_round_trip_through_clap_and_the_planner() {
        use clap::ValueEnum;
        for m in MetricArg::ALL {
            assert_eq!(MetricArg::from_str(m.cli_name(), false), Ok(m));
        }
        for s in SamplerArg::value_variants() {
            let name = s.sampler().name();
            assert_eq!(SamplerArg::from_str(name, false).as_ref(), Ok(s));
        }
        for p in PointsArg::value_variants() {
            assert_eq!(
                PointsArg::from_str(p.source().name(), false).as_ref(),
                Ok(p)
            );
        }
        for c in CollisionArg::value_variants() {
            assert_eq!(
                CollisionArg::from_str(c.check().name(), false).as_ref(),
                Ok(c)
            );
        }
        for d in CheckDepthArg::value_variants() {
            let name = d.depth().name();
            assert_eq!(CheckDepthArg::from_str(name, false).as_ref(), Ok(d));
        }
    }

    #[test]
    fn metrics_map_with_their_parameters() {
        assert_eq!(
            MetricArg::ExactEpsilon.metric(0.1),
            Ok(Metric::ExactEpsilon)
        );
        let Ok(Metric::GravityResistance(g)) = MetricArg::Gravity.metric(0.3) else {
            panic!("gravity maps to gravity resistance");
        };
        assert_eq!(g, Gravity::new(0.3, 9.81).unwrap());
        let err = MetricArg::Gravity.metric(-1.0).unwrap_err();
        assert!(err.starts_with("--mass"), "{err}");
        // Only the gravity metric reads the mass.
        assert_eq!(
            MetricArg::ForceClosure.metric(f64::NAN),
            Ok(Metric::ForceClosureLine)
        );
        let better = |m: MetricArg| m.metric(0.25).unwrap().higher_is_better();
        assert!(!better(MetricArg::MinFriction));
        assert!(MetricArg::ALL[..5].iter().all(|&m| better(m)));
    }

    #[test]
    fn planner_fields_become_flags() {
        let e = PlanError::Invalid {
            field: "max_rounds",
            expected: ">= 1",
            got: "0".into(),
        };
        assert_eq!(plan_error_message(&e), "--max-rounds must be >= 1, got 0");
        let e = PlanError::Invalid {
            field: "noise.rotation_rad",
            expected: "finite and >= 0",
            got: "NaN".into(),
        };
        assert_eq!(
            plan_error_message(&e),
            "--rotation-sigma must be finite and >= 0, got NaN"
        );
        let e = PlanError::InvalidWidths {
            min_width: 0.05,
            max_width: 0.01,
        };
        assert!(plan_error_message(&e).contains("--min-width < --max-width"));
        let e = PlanError::Rest(mesh_sampling::QueryError::NoRestingPose {
            reason: "the centre of mass [0.0, 0.0, 0.0] (m, frame O) is not inside the hull".into(),
        });
        let m = plan_error_message(&e);
        assert!(
            m.contains("comes to rest")
                && m.contains("not inside the hull")
                && m.contains("--profile course"),
            "{m}"
        );
    }
}
