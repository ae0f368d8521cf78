//! The Clarabel interior-point backend: the pyramid model as a QP and the exact circular cone
//! as a second-order-cone program.

use std::cell::RefCell;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use friction_cone::GraspMap;
use nalgebra::{Vector3, Vector6};

use crate::error::QpError;
use crate::outcome::{Certificate, Constraint, Infeasibility, Outcome, Solution};
use crate::problem::{ACTIVE_TOL, Problem, check_wrench};

/// Which friction set Clarabel enforces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionCone {
    /// The grasp map's k-facet pyramid (the same problem as the dedicated solver).
    #[default]
    Pyramid,
    /// The exact Coulomb cone `|f_t| <= mu f_n` as a second-order cone. Variables are
    /// `[f_t1, f_t2, f_n, tau]` per contact in its contact frame (`tau` only when
    /// `gamma > 0`) and the objective is their squared norm.
    Circular,
}

/// Solver accuracy: Clarabel's gap and feasibility tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Absolute and relative duality-gap tolerance.
    pub gap: f64,
    /// Primal and dual feasibility tolerance.
    pub feasibility: f64,
    /// Iteration limit.
    pub max_iter: u32,
}

impl Tolerance {
    /// Clarabel's defaults (1e-8).
    pub const DEFAULT: Self = Self {
        gap: 1e-8,
        feasibility: 1e-8,
        max_iter: 200,
    };
    /// Tight tolerances (1e-12) for cross-checking other solvers: interior-point iterates
    /// approach the bounds like the square root of the gap, so agreement on `alpha` to 1e-6
    /// needs a gap near 1e-12.
    pub const TIGHT: Self = Self {
        gap: 1e-12,
        feasibility: 1e-12,
        max_iter: 400,
    };
}

impl Default for Tolerance {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Solves a [`Problem`] (or its circular-cone version) with Clarabel.
///
/// Equalities are Clarabel zero cones, never pairs of inequalities (interior-point methods
/// stall on those), and the torsion variable is absent when `gamma = 0`. The Clarabel
/// instance (its equilibration and KKT symbolic factorisation) is built on the first solve
/// and reused for later wrenches, which only change the right-hand side; hence the solver is
/// not `Sync`: give each thread its own.
pub struct ClarabelSolver<'p> {
    problem: &'p Problem,
    cone: FrictionCone,
    tolerance: Tolerance,
    cache: RefCell<Option<DefaultSolver<f64>>>,
}

impl std::fmt::Debug for ClarabelSolver<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelSolver")
            .field("cone", &self.cone)
            .field("tolerance", &self.tolerance)
            .field("prepared", &self.cache.borrow().is_some())
            .finish_non_exhaustive()
    }
}

impl<'p> ClarabelSolver<'p> {
    /// A Clarabel solver for `problem` with the given friction set and default tolerances.
    pub fn new(problem: &'p Problem, cone: FrictionCone) -> Self {
        Self {
            problem,
            cone,
            tolerance: Tolerance::DEFAULT,
            cache: RefCell::new(None),
        }
    }

    /// The same solver with other tolerances.
    pub fn with_tolerance(mut self, tolerance: Tolerance) -> Self {
        self.tolerance = tolerance;
        self.cache = RefCell::new(None);
        self
    }

    /// Solves for the target wrench `w`.
    ///
    /// # Errors
    /// [`QpError::NonFiniteWrench`]; [`QpError::Numerical`] for Clarabel's iteration or time
    /// limits, numerical errors and lack of progress.
    pub fn solve(&self, w: &Vector6<f64>) -> Result<Outcome, QpError> {
        check_wrench(w)?;
        let mut cache = self.cache.borrow_mut();
        let solver = match cache.as_mut() {
            Some(solver) => {
                let mut b = vec![0.0; solver.solution.z.len()];
                b[..6].copy_from_slice(w.as_slice());
                solver.update_b(&b).map_err(|e| QpError::Numerical {
                    reason: format!("Clarabel update: {e}"),
                })?;
                solver
            }
            None => cache.insert(self.build(w)?),
        };
        solver.solve();
        let sol = &solver.solution;
        let reduced = matches!(
            sol.status,
            SolverStatus::AlmostSolved | SolverStatus::AlmostPrimalInfeasible
        );
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let mut solution = self.solution(&sol.x, &sol.s, w);
                solution.reduced_accuracy = reduced;
                Ok(Outcome::Solved(solution))
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                let mut y = Vector6::from_column_slice(&sol.z[..6]);
                let nrm = y.norm();
                if nrm > 0.0 {
                    y /= nrm;
                }
                Ok(Outcome::Infeasible(Infeasibility {
                    certificate: Certificate::Farkas {
                        y,
                        margin: y.dot(w),
                    },
                    reduced_accuracy: reduced,
                }))
            }
            other => Err(QpError::Numerical {
                reason: format!("Clarabel stopped with status {other:?}"),
            }),
        }
    }

    fn build(&self, w: &Vector6<f64>) -> Result<DefaultSolver<f64>, QpError> {
        let data = match self.cone {
            FrictionCone::Pyramid => pyramid_data(self.problem, w),
            FrictionCone::Circular => circular_data(self.problem.grasp(), w),
        };
        let settings = self.settings()?;
        let n = data.nvars;
        let p = CscMatrix::identity(n);
        let q = vec![0.0; n];
        // Every problem has at least one contact, so rows are never empty (`chunks_exact(0)`
        // would panic); clarabel's `From` keeps each column's entries in row order, nonzeros only.
        debug_assert!(n > 0 && data.a.len() == data.nrows * n);
        let a = CscMatrix::from(data.a.chunks_exact(n));
        DefaultSolver::new(&p, &q, &a, &data.b, &data.cones, settings).map_err(|e| {
            QpError::Numerical {
                reason: format!("Clarabel setup: {e}"),
            }
        })
    }

    fn settings(&self) -> Result<DefaultSettings<f64>, QpError> {
        let t = self.tolerance;
        DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(t.gap)
            .tol_gap_rel(t.gap)
            .tol_feas(t.feasibility)
            .tol_infeas_abs(t.feasibility)
            .tol_infeas_rel(t.feasibility)
            .tol_ktratio(t.gap.min(1e-6))
            .max_iter(t.max_iter)
            // Presolve would forbid updating b between solves, and has nothing to remove
            // here (every bound is finite).
            .presolve_enable(false)
            .build()
            .map_err(|e| QpError::Numerical {
                reason: format!("Clarabel settings: {e}"),
            })
    }

    fn solution(&self, x: &[f64], s: &[f64], w: &Vector6<f64>) -> Solution {
        match self.cone {
            FrictionCone::Pyramid => self.problem.finish(x, w, None),
            FrictionCone::Circular => circular_solution(self.problem.grasp(), x, s, w),
        }
    }
}

struct ConicData {
    /// Row-major constraint matrix `A` (`A x + s = b`, `s` in the cones).
    a: Vec<f64>,
    b: Vec<f64>,
    nrows: usize,
    nvars: usize,
    cones: Vec<SupportedConeT<f64>>,
}

fn pyramid_data(problem: &Problem, w: &Vector6<f64>) -> ConicData {
    let g = problem.grasp().matrix();
    let (c, _) = problem.constraints();
    let m = g.ncols();
    let nc = c.nrows();
    let nrows = 6 + nc;
    let mut a = vec![0.0; nrows * m];
    for r in 0..6 {
        for j in 0..m {
            a[r * m + j] = g[(r, j)];
        }
    }
    // C alpha >= 0 as s = -(-C) alpha in the nonnegative cone.
    for r in 0..nc {
        for j in 0..m {
            a[(6 + r) * m + j] = -c[(r, j)];
        }
    }
    let mut b = vec![0.0; nrows];
    b[..6].copy_from_slice(w.as_slice());
    ConicData {
        a,
        b,
        nrows,
        nvars: m,
        cones: vec![
            SupportedConeT::ZeroConeT(6),
            SupportedConeT::NonnegativeConeT(nc),
        ],
    }
}

fn circular_vars(grasp: &GraspMap) -> usize {
    3 + usize::from(grasp.model().has_torsion())
}

fn circular_data(grasp: &GraspMap, w: &Vector6<f64>) -> ConicData {
    let per = circular_vars(grasp);
    let torsion = grasp.model().has_torsion();
    let n = grasp.contacts().len();
    let nvars = per * n;
    let nrows = 6 + 3 * n + if torsion { 2 * n } else { 0 };
    let mut a = vec![0.0; nrows * nvars];
    let space = grasp.space();
    let mu = grasp.model().mu();
    let gamma = grasp.model().gamma();
    for (i, c) in grasp.contacts().iter().enumerate() {
        let frame = c.frame();
        let axes = [frame.t1(), frame.t2(), frame.normal()];
        for (k, axis) in axes.iter().enumerate() {
            let col = space.wrench(&axis.into_inner(), &c.position());
            for r in 0..6 {
                a[r * nvars + i * per + k] = col[r];
            }
        }
        if torsion {
            let col = space.torque_wrench(&c.normal(), 1.0);
            for r in 0..6 {
                a[r * nvars + i * per + 3] = col[r];
            }
        }
        // s = (mu f_n, f_t1, f_t2) in the second-order cone.
        let r0 = 6 + 3 * i;
        a[r0 * nvars + i * per + 2] = -mu;
        a[(r0 + 1) * nvars + i * per] = -1.0;
        a[(r0 + 2) * nvars + i * per + 1] = -1.0;
        if torsion {
            // gamma f_n - tau >= 0 and gamma f_n + tau >= 0.
            let r1 = 6 + 3 * n + 2 * i;
            a[r1 * nvars + i * per + 2] = -gamma;
            a[r1 * nvars + i * per + 3] = 1.0;
            a[(r1 + 1) * nvars + i * per + 2] = -gamma;
            a[(r1 + 1) * nvars + i * per + 3] = -1.0;
        }
    }
    let mut b = vec![0.0; nrows];
    b[..6].copy_from_slice(w.as_slice());
    let mut cones = vec![SupportedConeT::ZeroConeT(6)];
    cones.extend((0..n).map(|_| SupportedConeT::SecondOrderConeT(3)));
    if torsion {
        cones.push(SupportedConeT::NonnegativeConeT(2 * n));
    }
    ConicData {
        a,
        b,
        nrows,
        nvars,
        cones,
    }
}

fn circular_solution(grasp: &GraspMap, x: &[f64], s: &[f64], w: &Vector6<f64>) -> Solution {
    let per = circular_vars(grasp);
    let torsion = grasp.model().has_torsion();
    let n = grasp.contacts().len();
    let space = grasp.space();
    let (mu, gamma) = (grasp.model().mu(), grasp.model().gamma());
    let mut forces_O = Vec::with_capacity(n);
    let mut torsions = Vec::with_capacity(n);
    let mut normal_forces = Vec::with_capacity(n);
    let mut wrench = Vector6::zeros();
    let mut active = Vec::new();
    let mut max_violation = 0.0f64;
    let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, c) in grasp.contacts().iter().enumerate() {
        let f_C = Vector3::new(x[i * per], x[i * per + 1], x[i * per + 2]);
        let tau = if torsion { x[i * per + 3] } else { 0.0 };
        let f_O = c.frame().to_object(&f_C);
        wrench += space.wrench(&f_O, &c.position()) + space.torque_wrench(&c.normal(), tau);
        let margin = mu * f_C.z - f_C.xy().norm();
        max_violation = max_violation.max(-margin);
        if margin <= ACTIVE_TOL * (1.0 + xmax) * 10.0 {
            active.push(Constraint::ConeBoundary { contact: i });
        }
        if torsion {
            let up = gamma * f_C.z - tau;
            let lo = gamma * f_C.z + tau;
            max_violation = max_violation.max(-up).max(-lo);
            let r1 = 6 + 3 * n + 2 * i;
            if s[r1] <= ACTIVE_TOL * (1.0 + xmax) * 10.0 {
                active.push(Constraint::TorsionUpper { contact: i });
            }
            if s[r1 + 1] <= ACTIVE_TOL * (1.0 + xmax) * 10.0 {
                active.push(Constraint::TorsionLower { contact: i });
            }
        }
        forces_O.push(f_O);
        torsions.push(tau);
        normal_forces.push(f_C.z);
    }
    Solution {
        alpha: x.to_vec(),
        forces_O,
        torsions,
        normal_forces,
        objective: x.iter().map(|v| v * v).sum(),
        residual: (wrench - w).norm(),
        max_violation,
        active,
        reduced_accuracy: false,
    }
}
