//! Robust force closure: the fraction of perturbed grasps that stay in force closure.

use friction_cone::{Contact, Surface};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::closure::{SpanCertificate, force_closure_qp, force_closure_span, line_test_contacts};
use crate::epsilon::{EpsilonStatus, epsilon_l1};
use crate::error::MetricError;
use crate::grasp::ContactGrasp;

/// The two-sided 95% normal quantile (the standard normal's 97.5% quantile), for
/// [`wilson_interval`] and other 95% intervals.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// Which force closure test decides each perturbed grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClosureTest {
    /// (a) Nguyen's line test (two contacts only); the course's choice.
    #[default]
    Line,
    /// (b) positive span of the generators (QP certificate).
    Span,
    /// (c) the course QP for `+-e_i`.
    Qp,
    /// Exact epsilon > 0 (equivalent to (b), through the hull).
    Epsilon,
}

/// When to stop drawing perturbations before `samples`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum StopRule {
    /// Always draw every sample.
    #[default]
    Never,
    /// Stop as soon as whether `score >= threshold` after all samples is already decided by the
    /// samples so far (exact curtailment: the same decision as the full run, fewer samples).
    Decided {
        /// Score threshold in `[0, 1]`.
        threshold: f64,
    },
    /// Stop once the Wilson 95% interval lies entirely above or below `threshold`, after at
    /// least `min_samples`. Faster but approximate (repeated looks inflate the error rate).
    Confident {
        /// Score threshold in `[0, 1]`.
        threshold: f64,
        /// Samples to draw before the first look.
        min_samples: usize,
    },
}

/// Parameters of robust force closure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustParams {
    /// Number of perturbations (course: 20).
    pub samples: usize,
    /// Standard deviation (m) of the isotropic Gaussian moving each contact (course: 1.5 cm).
    pub sigma: f64,
    /// The force closure test.
    pub test: ClosureTest,
    /// Seed of the ChaCha8 generator.
    pub seed: u64,
    /// Optional early stopping.
    pub stop: StopRule,
}

impl Default for RobustParams {
    fn default() -> Self {
        Self {
            samples: 20,
            sigma: 0.015,
            test: ClosureTest::Line,
            seed: 0,
            stop: StopRule::Never,
        }
    }
}

/// The robust force closure score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustForceClosure {
    /// `successes / trials`.
    pub score: f64,
    /// Perturbed grasps still in force closure.
    pub successes: usize,
    /// Perturbed grasps evaluated (`< samples` only after early stopping).
    pub trials: usize,
    /// Wilson 95% interval for the true probability.
    pub interval: (f64, f64),
    /// Whether the stop rule ended the run early.
    pub stopped_early: bool,
    /// The `rho` (m) of the wrench space (used by the Span/Qp/Epsilon tests).
    pub rho: f64,
}

/// The Wilson score interval for `successes` out of `trials` Bernoulli trials at normal
/// quantile `z` (use [`Z_95`] for 95%): `(low, high)` within [0, 1]. Unlike the normal
/// approximation it is not degenerate at 0 or `trials` successes.
///
/// Edge cases: `(0, 1)` for no trials; the low bound is exactly 0 at no successes and the
/// high bound exactly 1 at all successes; `successes` above `trials` count as `trials`; the
/// sign of `z` does not matter, and a `z` that is not finite gives `(0, 1)`.
///
/// ```
/// use grasp_metrics::{Z_95, wilson_interval};
/// let (lo, hi) = wilson_interval(20, 20, Z_95);
/// assert!((lo - 0.8389).abs() < 1e-4 && hi == 1.0);
/// let (lo, hi) = wilson_interval(45, 50, Z_95);
/// assert!((lo - 0.7864).abs() < 1e-4 && (hi - 0.9565).abs() < 1e-4);
/// ```
pub fn wilson_interval(successes: usize, trials: usize, z: f64) -> (f64, f64) {
    if trials == 0 || !z.is_finite() {
        return (0.0, 1.0);
    }
    let successes = successes.min(trials);
    let z = z.abs();
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    // This operation order is the one grasp-sim's success-rate intervals have always used,
    // so their published values stay the same to the last bit.
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // The bounds at 0 and all successes are exactly 0 and 1; rounding would leave ~1e-17.
    let lo = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if successes == trials {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

/// Robust force closure as the course did: `N` perturbations (default 20), each contact moved
/// by an isotropic Gaussian (default sigma = 1.5 cm), projected back onto `surface` with the
/// normal recomputed there; the score is the fraction still in force closure under `test`.
/// The model and wrench space (including `rho`) stay those of `grasp`.
///
/// A perturbed grasp whose contacts project onto the same point counts as a failure.
///
/// # Errors
/// [`MetricError::ZeroSamples`], [`MetricError::InvalidSigma`], [`MetricError::InvalidThreshold`],
/// [`MetricError::NeedsTwoContacts`] (line test), [`MetricError::Projection`] when the surface
/// cannot project a perturbed point, and solver errors.
pub fn robust_force_closure(
    grasp: &ContactGrasp,
    surface: &dyn Surface,
    params: &RobustParams,
) -> Result<RobustForceClosure, MetricError> {
    if params.samples == 0 {
        return Err(MetricError::ZeroSamples);
    }
    if !(params.sigma.is_finite() && params.sigma >= 0.0) {
        return Err(MetricError::InvalidSigma {
            sigma: params.sigma,
        });
    }
    match params.stop {
        StopRule::Decided { threshold } | StopRule::Confident { threshold, .. }
            if !(0.0..=1.0).contains(&threshold) =>
        {
            return Err(MetricError::InvalidThreshold { threshold });
        }
        _ => {}
    }
    let n = grasp.contacts().len();
    if params.test == ClosureTest::Line && n != 2 {
        return Err(MetricError::NeedsTwoContacts { got: n });
    }
    let mu = grasp.model().mu();
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut moved: Vec<Contact> = Vec::with_capacity(n);
    let (mut successes, mut trials) = (0usize, 0usize);
    let mut stopped_early = false;
    for sample in 0..params.samples {
        moved.clear();
        for (contact, c) in grasp.contacts().iter().enumerate() {
            let d = Vector3::new(
                rng.sample::<f64, _>(StandardNormal),
                rng.sample::<f64, _>(StandardNormal),
                rng.sample::<f64, _>(StandardNormal),
            ) * params.sigma;
            let sp =
                surface
                    .project(&(c.position() + d))
                    .map_err(|source| MetricError::Projection {
                        sample,
                        contact,
                        source,
                    })?;
            let moved_contact = sp.to_contact().map_err(|source| MetricError::Contact {
                index: contact,
                source,
            })?;
            moved.push(moved_contact);
        }
        let ok = match params.test {
            ClosureTest::Line => match line_test_contacts(&moved[0], &moved[1], mu) {
                Ok(t) => t.closure,
                Err(MetricError::CoincidentContacts { .. }) => false,
                Err(e) => return Err(e),
            },
            test => match grasp.with_contacts(&moved) {
                Ok(g) => match test {
                    ClosureTest::Span => force_closure_span(&g, SpanCertificate::Qp)?.closure,
                    ClosureTest::Qp => force_closure_qp(&g)?.closure,
                    _ => epsilon_l1(&g)?.status == EpsilonStatus::ForceClosure,
                },
                Err(MetricError::CoincidentContacts { .. }) => false,
                Err(e) => return Err(e),
            },
        };
        trials += 1;
        successes += usize::from(ok);
        let decided = match params.stop {
            StopRule::Never => false,
            StopRule::Decided { threshold } => {
                // The smallest final success count with score >= threshold (exact, no ceil of
                // a rounded product).
                let total = params.samples;
                let need = (0..=total)
                    .find(|&s| s as f64 / total as f64 >= threshold)
                    .unwrap_or(total + 1);
                let remaining = params.samples - trials;
                successes >= need || successes + remaining < need
            }
            StopRule::Confident {
                threshold,
                min_samples,
            } => {
                let (lo, hi) = wilson_interval(successes, trials, Z_95);
                trials >= min_samples && (lo > threshold || hi < threshold)
            }
        };
        if decided && trials < params.samples {
            stopped_early = true;
            break;
        }
    }
    Ok(RobustForceClosure {
        score: successes as f64 / trials as f64,
        successes,
        trials,
        interval: wilson_interval(successes, trials, Z_95),
        stopped_early,
        rho: grasp.rho(),
    })
}
