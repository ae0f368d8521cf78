//! TRAC-IK's benchmark protocol, so anyone can rerun the published comparison.
//!
//! Poses are FK of joint vectors drawn uniformly within the limits (so every pose is
//! reachable); each is solved from the mid-range seed with a full-pose tolerance and a
//! time budget. TRAC-IK reports 99.62 % success at 0.43 ms mean for Baxter's arm
//! (KDL: 61.07 %, 2.21 ms) with 1e-5 tolerance and a 5 ms budget.

use std::time::{Duration, Instant};

use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chain::Chain;
use crate::ik::{IkGoal, IkOptions, IkSolver};

/// Outcome of [`run_ik_protocol`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkProtocolReport {
    /// Poses tried.
    pub poses: usize,
    /// Poses solved within tolerance and budget.
    pub successes: usize,
    /// Mean wall-clock time per solve over all poses, failures included (s).
    pub mean_time_s: f64,
    /// Median wall-clock time per solve (s).
    pub median_time_s: f64,
    /// Slowest solve (s).
    pub max_time_s: f64,
    /// Mean iterations per solve.
    pub mean_iterations: f64,
}

impl IkProtocolReport {
    /// Success rate in [0, 1].
    pub fn success_rate(&self) -> f64 {
        if self.poses == 0 {
            0.0
        } else {
            self.successes as f64 / self.poses as f64
        }
    }
}

/// `n` joint vectors drawn uniformly within `chain`'s limits with `seed` (ChaCha8):
/// the protocol's pose generator, for cross-checks and sweeps.
pub fn sample_configurations(chain: &Chain, n: usize, seed: u64) -> Vec<DVector<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            DVector::from_iterator(
                chain.dof(),
                chain
                    .joints()
                    .iter()
                    .map(|j| rng.random_range(j.lower..=j.upper)),
            )
        })
        .collect()
}

/// Runs the protocol on `chain`'s tip: `poses` random reachable poses drawn with `seed`,
/// seeded from [`Chain::mid_range`], full-pose goals with `opts` (tolerance, budget).
pub fn run_ik_protocol(
    chain: &Chain,
    poses: usize,
    seed: u64,
    opts: &IkOptions,
) -> IkProtocolReport {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let lower = chain.lower_limits();
    let upper = chain.upper_limits();
    let mid = chain.mid_range();
    let mut solver = IkSolver::new(chain);
    let mut times = Vec::with_capacity(poses);
    let mut successes = 0;
    let mut iterations = 0usize;
    let mut q = vec![0.0; chain.dof()];
    for k in 0..poses {
        for (i, qi) in q.iter_mut().enumerate() {
            *qi = rng.random_range(lower[i]..=upper[i]);
        }
        let goal = IkGoal::Pose(chain.fk_unchecked(&q));
        let o = IkOptions {
            seed: seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            ..opts.clone()
        };
        let t0 = Instant::now();
        let r = solver.solve(&goal, &mid, &o);
        times.push(t0.elapsed());
        if let Ok(s) = r {
            successes += 1;
            iterations += s.iterations;
        }
    }
    let total: Duration = times.iter().sum();
    let max = times.iter().max().copied().unwrap_or_default();
    times.sort();
    let median = times.get(times.len() / 2).copied().unwrap_or_default();
    IkProtocolReport {
        poses,
        successes,
        mean_time_s: if poses == 0 {
            0.0
        } else {
            total.as_secs_f64() / poses as f64
        },
        median_time_s: median.as_secs_f64(),
        max_time_s: max.as_secs_f64(),
        mean_iterations: if successes == 0 {
            0.0
        } else {
            iterations as f64 / successes as f64
        },
    }
}
