//! Ferrari-Canny as the course computed it: a few random unit wrenches, one QP each.

use nalgebra::Vector6;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use wrench_qp::{Outcome, Workspace};

use crate::error::MetricError;
use crate::grasp::ContactGrasp;

/// How random unit wrenches are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WrenchSampling {
    /// The course's: uniform in the cube `[-1, 1]^6`, then normalised (biased towards the
    /// cube's diagonals).
    #[default]
    Cube,
    /// Uniform on the unit sphere S^5 (normalised standard Gaussians).
    Sphere,
}

/// Parameters of the sampled Ferrari-Canny metric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledParams {
    /// Number of random unit wrenches (course: 10).
    pub samples: usize,
    /// How they are drawn.
    pub sampling: WrenchSampling,
    /// Seed of the ChaCha8 generator.
    pub seed: u64,
}

impl Default for SampledParams {
    fn default() -> Self {
        Self {
            samples: 10,
            sampling: WrenchSampling::Cube,
            seed: 0,
        }
    }
}

/// The sampled Ferrari-Canny score.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledFerrariCanny {
    /// `min_s 1 / |alpha_s|`, 0 if any sample is infeasible.
    pub quality: f64,
    /// The sample that set the quality (the first infeasible one if any).
    pub worst_wrench: Vector6<f64>,
    /// Index of the first infeasible sample, if any (later samples are not solved).
    pub first_infeasible: Option<usize>,
    /// The `rho` of the wrench space (m).
    pub rho: f64,
}

/// `n` unit wrenches drawn with `sampling` from a ChaCha8 generator seeded with `seed`.
///
/// ```
/// use grasp_metrics::{WrenchSampling, sample_unit_wrenches};
/// let a = sample_unit_wrenches(10, WrenchSampling::Sphere, 7);
/// assert_eq!(a, sample_unit_wrenches(10, WrenchSampling::Sphere, 7));
/// assert!(a.iter().all(|w| (w.norm() - 1.0).abs() < 1e-15));
/// ```
pub fn sample_unit_wrenches(n: usize, sampling: WrenchSampling, seed: u64) -> Vec<Vector6<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let w: Vector6<f64> = match sampling {
            WrenchSampling::Cube => Vector6::from_fn(|_, _| rng.random_range(-1.0..=1.0)),
            WrenchSampling::Sphere => Vector6::from_fn(|_, _| rng.sample(StandardNormal)),
        };
        let norm = w.norm();
        // Zero has probability 0, but would have no direction.
        if norm > 1e-12 {
            out.push(w / norm);
        }
    }
    out
}

/// Ferrari-Canny as the course did: `N` random unit wrenches (default 10, cube sampling), one
/// wrench-qp solve each; quality `min_s 1 / |alpha_s|`, 0 if any sample is infeasible.
///
/// # Errors
/// [`MetricError::ZeroSamples`] for `N = 0`; [`MetricError::Qp`] if the solver fails.
pub fn ferrari_canny_sampled(
    grasp: &ContactGrasp,
    params: &SampledParams,
) -> Result<SampledFerrariCanny, MetricError> {
    if params.samples == 0 {
        return Err(MetricError::ZeroSamples);
    }
    let problem = grasp.problem()?;
    let mut ws = Workspace::new(&problem);
    let wrenches = sample_unit_wrenches(params.samples, params.sampling, params.seed);
    let mut quality = f64::INFINITY;
    let mut worst = wrenches[0];
    for (s, w) in wrenches.iter().enumerate() {
        match problem.solve_with(w, &mut ws)? {
            Outcome::Solved(sol) => {
                let q = 1.0 / sol.objective.sqrt();
                if q < quality {
                    quality = q;
                    worst = *w;
                }
            }
            Outcome::Infeasible(_) => {
                return Ok(SampledFerrariCanny {
                    quality: 0.0,
                    worst_wrench: *w,
                    first_infeasible: Some(s),
                    rho: grasp.rho(),
                });
            }
        }
    }
    Ok(SampledFerrariCanny {
        quality,
        worst_wrench: worst,
        first_infeasible: None,
        rho: grasp.rho(),
    })
}
