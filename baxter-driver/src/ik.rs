//! Inverse kinematics: damped least squares (Levenberg–Marquardt) with joint limits and
//! random restarts.
//!
//! Each iteration solves `(J Jᵀ + λ I) y = e`, steps `Δq = Jᵀ y`, projects onto the joint
//! limits and keeps the step only if the error shrank (otherwise λ grows tenfold). The
//! damping is proportional to the squared error, after Sugihara (`λ = μ (0.05‖e‖² + 10⁻⁹)`),
//! so it vanishes at the solution and convergence there is quadratic. An attempt that
//! stalls (two steps that do not halve the squared error; six steps under 10 % for the
//! attempt from the seed) restarts from a uniformly random configuration (seeded: same
//! seed, same answer for the same iteration budget).

#![allow(non_snake_case)]

use std::time::{Duration, Instant};

use nalgebra::{DVector, Isometry3, Matrix6, Point3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chain::{Chain, FrameId, pose_error};
use crate::error::IkError;

/// What the IK should reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkGoal {
    /// Full 6-D pose of the frame in the chain's root frame, `X_RootFrame`.
    Pose(Isometry3<f64>),
    /// Position only of the frame's origin in the root frame (m); orientation is free.
    Position(Point3<f64>),
}

/// Parameters of an IK solve.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Success when the residual norm `‖[Δp (m); Δθ (rad)]‖₂` is at most this (default 1e-5).
    pub tolerance: f64,
    /// Wall-clock budget for the whole solve, restarts included (default 5 ms). The first
    /// attempt, from the seed, always runs to its end (at most `iterations_per_attempt`).
    pub time_budget: Duration,
    /// Deterministic cap on the total iterations (default 100,000; whichever budget ends first).
    pub max_iterations: usize,
    /// Iterations one attempt may take before a random restart (default 60).
    pub iterations_per_attempt: usize,
    /// Stop after this many distinct solutions and return the one closest to the seed
    /// (default 1: the first found).
    pub max_solutions: usize,
    /// Seed of the random restarts.
    pub seed: u64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            time_budget: Duration::from_millis(5),
            max_iterations: 100_000,
            iterations_per_attempt: 60,
            max_solutions: 1,
            seed: 0,
        }
    }
}

/// A configuration that reaches the goal within tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint vector (rad or m), within limits.
    pub q: DVector<f64>,
    /// Residual norm at `q` (m and rad stacked).
    pub residual: f64,
    /// Total iterations spent.
    pub iterations: usize,
    /// Random restarts used (0 = solved from the seed).
    pub restarts: usize,
}

/// Reusable IK solver for one chain and frame; holds its scratch buffers so repeated
/// solves (Cartesian paths, benchmarks) do not allocate in the loop.
#[derive(Debug, Clone)]
pub struct IkSolver<'a> {
    chain: &'a Chain,
    frame: FrameId,
    cols: Vec<Vector6<f64>>,
    q: Vec<f64>,
    q_try: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl<'a> IkSolver<'a> {
    /// A solver for the chain's tip.
    pub fn new(chain: &'a Chain) -> Self {
        Self::for_frame(chain, chain.tip_id())
    }

    /// A solver for any frame attached to the chain.
    pub fn for_frame(chain: &'a Chain, frame: FrameId) -> Self {
        let n = chain.dof();
        Self {
            chain,
            frame,
            cols: vec![Vector6::zeros(); n],
            q: vec![0.0; n],
            q_try: vec![0.0; n],
            lower: chain.lower_limits(),
            upper: chain.upper_limits(),
        }
    }

    /// The chain solved for.
    pub fn chain(&self) -> &Chain {
        self.chain
    }

    fn error(&self, goal: &IkGoal, X: &Isometry3<f64>) -> Vector6<f64> {
        match goal {
            IkGoal::Pose(X_t) => pose_error(X_t, X),
            IkGoal::Position(p) => {
                let d = p.coords - X.translation.vector;
                Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0)
            }
        }
    }

    fn eval(&self, goal: &IkGoal, q: &[f64]) -> Vector6<f64> {
        let X = self.chain.frame_pose_unchecked(q, self.frame);
        self.error(goal, &X)
    }

    /// Solves for `goal` starting from `seed_q` (within limits).
    ///
    /// Returns the solution closest to the seed (Euclidean in joint space) among the first
    /// [`IkOptions::max_solutions`] found, or [`IkError::Unreachable`] with the best residual
    /// when the time or iteration budget runs out first.
    pub fn solve(
        &mut self,
        goal: &IkGoal,
        seed_q: &[f64],
        opts: &IkOptions,
    ) -> Result<IkSolution, IkError> {
        let finite = match goal {
            IkGoal::Pose(X) => {
                X.translation.vector.iter().all(|v| v.is_finite())
                    && X.rotation.coords.iter().all(|v| v.is_finite())
            }
            IkGoal::Position(p) => p.coords.iter().all(|v| v.is_finite()),
        };
        if !finite {
            return Err(IkError::BadTarget);
        }
        if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
            return Err(IkError::BadOptions(format!(
                "tolerance must be finite and > 0, got {}",
                opts.tolerance
            )));
        }
        if opts.max_solutions == 0 || opts.iterations_per_attempt == 0 {
            return Err(IkError::BadOptions(format!(
                "max_solutions and iterations_per_attempt must be >= 1, got {} and {}",
                opts.max_solutions, opts.iterations_per_attempt
            )));
        }
        self.chain.check_limits(seed_q).map_err(IkError::BadSeed)?;
        let position_only = matches!(goal, IkGoal::Position(_));
        let start = Instant::now();
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        let n = self.chain.dof();
        let tol2 = opts.tolerance * opts.tolerance;

        self.q.copy_from_slice(seed_q);
        let mut best_residual = f64::INFINITY;
        let mut best: Option<(Vec<f64>, f64, f64)> = None; // (q, residual, distance to seed)
        let mut found = 0usize;
        let mut iterations = 0usize;
        let mut restarts = 0usize;
        'attempts: loop {
            let mut q = std::mem::take(&mut self.q);
            let mut q_try = std::mem::take(&mut self.q_try);
            let mut e = self.eval(goal, &q);
            let mut E = e.norm_squared();
            let mut mu = 1.0;
            let mut solved = E <= tol2;
            let mut stall = 0usize;
            let mut it = 0usize;
            while !solved && it < opts.iterations_per_attempt {
                // The attempt from the seed always runs to its end, so a solve that is
                // descheduled by the OS still gets its (usually decisive) first attempt.
                let out_of_time = restarts > 0 && start.elapsed() >= opts.time_budget;
                if iterations >= opts.max_iterations || out_of_time {
                    self.q = q;
                    self.q_try = q_try;
                    best_residual = best_residual.min(E.sqrt());
                    break 'attempts;
                }
                it += 1;
                iterations += 1;
                self.chain
                    .pose_and_jacobian_into(&q, self.frame, &mut self.cols);
                let mut A = Matrix6::zeros();
                for c in &self.cols {
                    let c = if position_only {
                        Vector6::new(c[0], c[1], c[2], 0.0, 0.0, 0.0)
                    } else {
                        *c
                    };
                    A.ger(1.0, &c, &c, 1.0);
                }
                let lambda = mu * (0.05 * E + 1e-9);
                for k in 0..6 {
                    A[(k, k)] += lambda;
                }
                let Some(chol) = A.cholesky() else {
                    mu *= 10.0;
                    continue;
                };
                let y = chol.solve(&e);
                for i in 0..n {
                    let c = &self.cols[i];
                    let dqi = if position_only {
                        c[0] * y[0] + c[1] * y[1] + c[2] * y[2]
                    } else {
                        c.dot(&y)
                    };
                    q_try[i] = (q[i] + dqi).clamp(self.lower[i], self.upper[i]);
                }
                let e_try = self.eval(goal, &q_try);
                let E_try = e_try.norm_squared();
                if E_try < E {
                    // Halving the squared error is slow for Gauss–Newton: two slow or
                    // rejected steps mean a local minimum or a limit trap, and a fresh
                    // random start is cheaper on average (measured on the protocol). The
                    // attempt from the seed is more patient (six steps under 10 %): its
                    // solution is the one near the seed, which Cartesian paths rely on.
                    let slow = if restarts == 0 { 0.9 } else { 0.5 };
                    if E_try > slow * E {
                        stall += 1;
                    } else {
                        stall = 0;
                    }
                    std::mem::swap(&mut q, &mut q_try);
                    e = e_try;
                    E = E_try;
                    mu = (mu * 0.5).max(1.0);
                    solved = E <= tol2;
                } else {
                    mu *= 10.0;
                    stall += 1;
                }
                if stall >= if restarts == 0 { 6 } else { 2 } || mu > 1e12 {
                    break;
                }
            }
            best_residual = best_residual.min(E.sqrt());
            if solved {
                let d2: f64 = q.iter().zip(seed_q).map(|(a, b)| (a - b) * (a - b)).sum();
                found += 1;
                if best.as_ref().is_none_or(|b| d2 < b.2) {
                    best = Some((q.clone(), E.sqrt(), d2));
                }
                if found >= opts.max_solutions {
                    self.q = q;
                    self.q_try = q_try;
                    break;
                }
            }
            restarts += 1;
            for (i, qi) in q.iter_mut().enumerate() {
                *qi = rng.random_range(self.lower[i]..=self.upper[i]);
            }
            self.q = q;
            self.q_try = q_try;
        }
        match best {
            Some((q, residual, _)) => Ok(IkSolution {
                q: DVector::from_vec(q),
                residual,
                iterations,
                restarts,
            }),
            None => Err(IkError::Unreachable { best_residual }),
        }
    }
}

impl Chain {
    /// Solves IK for the tip with a fresh [`IkSolver`] (see [`IkSolver::solve`]).
    pub fn ik(
        &self,
        goal: &IkGoal,
        seed_q: &[f64],
        opts: &IkOptions,
    ) -> Result<IkSolution, IkError> {
        IkSolver::new(self).solve(goal, seed_q, opts)
    }
}
