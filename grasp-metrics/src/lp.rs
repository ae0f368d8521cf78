//! Small linear programs through Clarabel (dense data, zero objective Hessian).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::error::MetricError;

/// `min q . x` s.t. `A x + s = b`, `s` in `cones` (row-major dense `a`, `nrows x nvars`).
/// Returns the primal solution.
pub(crate) fn solve_lp(
    q: &[f64],
    a: &[f64],
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> Result<Vec<f64>, MetricError> {
    let nvars = q.len();
    let nrows = b.len();
    let p = CscMatrix::new(nvars, nvars, vec![0; nvars + 1], Vec::new(), Vec::new());
    let a = dense_to_csc(a, nrows, nvars);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .max_iter(300)
        .build()
        .map_err(|e| MetricError::Numerical {
            reason: format!("Clarabel settings: {e}"),
        })?;
    let mut solver =
        DefaultSolver::new(&p, q, &a, b, cones, settings).map_err(|e| MetricError::Numerical {
            reason: format!("Clarabel setup: {e}"),
        })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        other => Err(MetricError::Numerical {
            reason: format!("Clarabel stopped with status {other:?}"),
        }),
    }
}

fn dense_to_csc(a: &[f64], nrows: usize, ncols: usize) -> CscMatrix<f64> {
    let mut colptr = Vec::with_capacity(ncols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..ncols {
        for r in 0..nrows {
            let v = a[r * ncols + j];
            if v != 0.0 {
                rowval.push(r);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(nrows, ncols, colptr, rowval, nzval)
}
