//! Fixed-seed inputs and verbatim copies of the workspace's hand-rolled kernels, shared by the
//! benches in `benches/kernels.rs`. Nothing here is used by the main workspace.

use faer::Mat;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded generator: every bench draws its inputs from `rng(seed)` so nalgebra and faer see
/// bit-identical data.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// An `r x c` matrix with entries uniform in [-1, 1] (a random 6 x m grasp map this way is
/// well conditioned: `cond(G) ~ 3` for m = 16).
pub fn random(r: usize, c: usize, seed: u64) -> DMatrix<f64> {
    let mut g = rng(seed);
    DMatrix::from_fn(r, c, |_, _| g.random_range(-1.0..1.0))
}

/// A symmetric positive definite `n x n` matrix `B B^T / n + I` (condition number below ~5).
pub fn spd(n: usize, seed: u64) -> DMatrix<f64> {
    let b = random(n, n, seed);
    &b * b.transpose() / n as f64 + DMatrix::identity(n, n)
}

/// The same matrix as a faer `Mat`.
pub fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// Row-major copy, the layout `wrench-qp`'s NNLS keeps its Gram matrix in.
pub fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
    a.transpose().as_slice().to_vec()
}

/// Copy of `wrench-qp/src/nnls.rs` `Nnls::append` + `Nnls::substitute` with every variable
/// passive (the full refactor of `Nnls::refactor` followed by one solve): Cholesky of the
/// row-major `n x n` Gram matrix `ata` into `l` (row stride n), then `L L^T s = atb`.
/// Returns false if a pivot is not positive.
pub fn nnls_cholesky_solve(
    n: usize,
    ata: &[f64],
    atb: &[f64],
    l: &mut [f64],
    rhs: &mut [f64],
) -> bool {
    for p in 0..n {
        let t = p;
        let mut d = ata[t * n + t];
        for a in 0..p {
            let mut v = ata[t * n + a];
            for k in 0..a {
                v -= l[p * n + k] * l[a * n + k];
            }
            let v = v / l[a * n + a];
            l[p * n + a] = v;
            d -= v * v;
        }
        if d <= 1e-13 * ata[t * n + t].max(f64::MIN_POSITIVE) {
            return false;
        }
        l[p * n + p] = d.sqrt();
    }
    for a in 0..n {
        let mut v = atb[a];
        for k in 0..a {
            v -= l[a * n + k] * rhs[k];
        }
        rhs[a] = v / l[a * n + a];
    }
    for a in (0..n).rev() {
        let mut v = rhs[a];
        for k in a + 1..n {
            v -= l[k * n + a] * rhs[k];
        }
        rhs[a] = v / l[a * n + a];
    }
    true
}

const D: usize = 6;

/// Copy of `grasp-metrics/src/hull.rs` `hyperplane`: the unit normal and offset of the
/// hyperplane through six points of 6-D (null vector of the 5 x 6 difference matrix by
/// Gaussian elimination with full pivoting), oriented so `interior` is beneath.
pub fn hull_hyperplane(pts: &[[f64; D]; D], interior: &[f64; D]) -> Option<([f64; D], f64)> {
    let p0 = &pts[0];
    let mut a = [[0.0; D]; D - 1];
    for (row, p) in a.iter_mut().zip(&pts[1..]) {
        for (c, x) in row.iter_mut().enumerate() {
            *x = p[c] - p0[c];
        }
    }
    let mut perm: [usize; D] = std::array::from_fn(|i| i);
    for r in 0..D - 1 {
        let (mut bi, mut bj, mut bv) = (r, r, 0.0f64);
        for (i, row) in a.iter().enumerate().skip(r) {
            for (j, x) in row.iter().enumerate().skip(r) {
                if x.abs() > bv {
                    (bi, bj, bv) = (i, j, x.abs());
                }
            }
        }
        if bv == 0.0 {
            return None;
        }
        a.swap(r, bi);
        for row in a.iter_mut() {
            row.swap(r, bj);
        }
        perm.swap(r, bj);
        let pivot_row = a[r];
        for row in a.iter_mut().skip(r + 1) {
            let f = row[r] / pivot_row[r];
            for c in r..D {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    let mut x = [0.0; D];
    x[D - 1] = 1.0;
    for r in (0..D - 1).rev() {
        let s: f64 = (r + 1..D).map(|c| a[r][c] * x[c]).sum();
        x[r] = -s / a[r][r];
    }
    let mut n = [0.0; D];
    for (c, &pc) in perm.iter().enumerate() {
        n[pc] = x[c];
    }
    orient(n, pts, interior)
}

/// The normalisation and orientation tail of `hull_hyperplane`, shared by the library variants
/// in the bench so that only the null-vector computation differs.
pub fn orient(
    mut n: [f64; D],
    pts: &[[f64; D]; D],
    interior: &[f64; D],
) -> Option<([f64; D], f64)> {
    let dot = |a: &[f64; D], b: &[f64; D]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
    let norm = n.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    n.iter_mut().for_each(|c| *c /= norm);
    let mut b = pts.iter().map(|p| dot(&n, p)).sum::<f64>() / D as f64;
    let side = dot(&n, interior) - b;
    if side > 0.0 {
        n.iter_mut().for_each(|c| *c = -*c);
        b = -b;
    }
    if side.abs() <= 1e-13 {
        return None;
    }
    Some((n, b))
}

/// Six random points of 6-D in general position and an interior point (their centroid, pushed
/// off the hyperplane).
pub fn hull_points(seed: u64) -> ([[f64; D]; D], [f64; D]) {
    let mut g = rng(seed);
    let pts: [[f64; D]; D] =
        std::array::from_fn(|_| std::array::from_fn(|_| g.random_range(-1.0..1.0)));
    let interior = std::array::from_fn(|c| pts.iter().map(|p| p[c]).sum::<f64>() / 6.0 + 0.1);
    (pts, interior)
}
