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
    // `chunks_exact(0)` would panic, and a ragged `a` would make clarabel's `From` panic.
    if nvars == 0 || nrows == 0 || a.len() != nrows * nvars {
        return Err(MetricError::Numerical {
            reason: format!(
                "LP data of {} entries for {nrows} rows and {nvars} variables",
                a.len()
            ),
        });
    }
    let p = CscMatrix::new(nvars, nvars, vec![0; nvars + 1], Vec::new(), Vec::new());
    let a = CscMatrix::from(a.chunks_exact(nvars));
    // Not wrench-qp's settings: a plain LP keeps Clarabel's default infeasibility tolerances,
    // k/t ratio and presolve.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_rows_become_the_same_sparse_columns() {
        // Clarabel's `From` replaced a local converter: pin column order, row order within a
        // column and dropped zeros (including -0.0).
        let a = [1.0, 0.0, 3.0, 2.0, -0.0, 0.0, 0.0, 4.0, 5.0];
        let csc = CscMatrix::from(a.chunks_exact(3));
        assert_eq!((csc.m, csc.n), (3, 3));
        assert_eq!(csc.colptr, vec![0, 2, 3, 5]);
        assert_eq!(csc.rowval, vec![0, 1, 2, 0, 2]);
        assert_eq!(csc.nzval, vec![1.0, 2.0, 4.0, 3.0, 5.0]);
    }

    #[test]
    fn solves_a_small_lp_and_rejects_misshapen_data() {
        // max x1 + x2 s.t. x1 + 2 x2 <= 4, 3 x1 + x2 <= 6, x >= 0: optimum (1.6, 1.2).
        let q = [-1.0, -1.0];
        let a = [1.0, 2.0, 3.0, 1.0, -1.0, 0.0, 0.0, -1.0];
        let b = [4.0, 6.0, 0.0, 0.0];
        let cones = [SupportedConeT::NonnegativeConeT(4)];
        let x = solve_lp(&q, &a, &b, &cones).unwrap();
        assert!(
            (x[0] - 1.6).abs() < 1e-8 && (x[1] - 1.2).abs() < 1e-8,
            "{x:?}"
        );
        for (q, a, b) in [
            (&q[..], &a[..7], &b[..]),
            (&[][..], &[][..], &b[..]),
            (&q[..], &[][..], &[][..]),
        ] {
            assert!(matches!(
                solve_lp(q, a, b, &cones),
                Err(MetricError::Numerical { .. })
            ));
        }
    }
}
