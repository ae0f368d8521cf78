//! Lawson-Hanson nonnegative least squares on a Gram matrix (Bro and de Jong's "fast NNLS"),
//! sized for the few dozen variables of a grasp and allocation-free after the first call.

/// At the NNLS optimum of a least-distance problem the squared residual equals
/// `1 - h . u`; at or below this the problem is declared infeasible. Near-infeasible problems
/// above it have solutions with `|z| ~ |h| / sqrt(residual)`, i.e. forces about 10^6 times the
/// wrench's scale at this threshold.
pub(crate) const INFEASIBLE_RESIDUAL: f64 = 1e-12;

/// Buffers for [`Nnls::solve`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Nnls {
    passive: Vec<bool>,
    excluded: Vec<bool>,
    idx: Vec<usize>,
    s: Vec<f64>,
    w: Vec<f64>,
    chol: Vec<f64>,
    rhs: Vec<f64>,
}

impl Nnls {
    pub(crate) fn resize(&mut self, n: usize) {
        self.passive.resize(n, false);
        self.excluded.resize(n, false);
        self.idx.reserve(n);
        self.s.resize(n, 0.0);
        self.w.resize(n, 0.0);
        self.chol.resize(n * n, 0.0);
        self.rhs.resize(n, 0.0);
    }

    /// Minimises `|A x - b|` over `x >= 0` given `ata = A^T A` (row-major, n x n) and
    /// `atb = A^T b`; writes the solution into `x` (which must start at zero).
    ///
    /// The passive set's Cholesky factor is extended by one row when a variable enters
    /// (O(p^2)) and rebuilt only when variables leave, which is rare for grasp problems.
    pub(crate) fn solve(&mut self, n: usize, ata: &[f64], atb: &[f64], x: &mut [f64]) {
        self.resize(n);
        self.passive[..n].fill(false);
        self.excluded[..n].fill(false);
        self.idx.clear();
        let amax = ata.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = 1e-14 * amax.max(1.0) * n as f64;
        let max_iter = 3 * n + 10;
        let mut iter = 0;
        self.gradient(n, ata, atb, x);
        'outer: while iter < max_iter {
            // The most promising inactive variable (steepest descent of the residual).
            let mut t = None;
            let mut best = tol;
            for j in 0..n {
                if !self.passive[j] && !self.excluded[j] && self.w[j] > best {
                    best = self.w[j];
                    t = Some(j);
                }
            }
            let Some(t) = t else { break };
            if !self.append(n, ata, t) {
                // The new column is (numerically) dependent on the passive ones: it cannot
                // improve the fit; keep it out until the passive set changes.
                self.excluded[t] = true;
                continue;
            }
            loop {
                iter += 1;
                self.substitute(atb);
                if self.idx.iter().all(|&j| self.s[j] > 0.0) {
                    for &j in &self.idx {
                        x[j] = self.s[j];
                    }
                    break;
                }
                // Step from x towards s until the first passive variable hits zero.
                let mut step = 1.0f64;
                for &j in &self.idx {
                    if self.s[j] <= 0.0 {
                        let d = x[j] - self.s[j];
                        if d > 0.0 {
                            step = step.min(x[j] / d);
                        }
                    }
                }
                for &j in &self.idx {
                    x[j] += step * (self.s[j] - x[j]);
                    if x[j] <= 0.0 || (self.s[j] <= 0.0 && x[j] <= 1e-15 * (1.0 + self.s[j].abs()))
                    {
                        x[j] = 0.0;
                        self.passive[j] = false;
                    }
                }
                let passive = &self.passive;
                self.idx.retain(|&j| passive[j]);
                if !self.refactor(n, ata) || iter >= max_iter {
                    break 'outer;
                }
            }
            self.excluded[..n].fill(false);
            self.gradient(n, ata, atb, x);
        }
    }

    /// `w = A^T b - A^T A x` for the variables outside the passive set (only those are read).
    fn gradient(&mut self, n: usize, ata: &[f64], atb: &[f64], x: &[f64]) {
        for j in 0..n {
            if self.passive[j] {
                continue;
            }
            let row = &ata[j * n..(j + 1) * n];
            let mut acc = atb[j];
            for &i in &self.idx {
                acc -= row[i] * x[i];
            }
            self.w[j] = acc;
        }
    }

    /// Adds variable `t` to the passive set, extending the Cholesky factor `L` (row-major,
    /// stride n) by one row; false (and nothing changed) if the pivot is not positive.
    fn append(&mut self, n: usize, ata: &[f64], t: usize) -> bool {
        let p = self.idx.len();
        let l = &mut self.chol;
        let mut d = ata[t * n + t];
        for a in 0..p {
            let mut v = ata[t * n + self.idx[a]];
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
        self.idx.push(t);
        self.passive[t] = true;
        true
    }

    /// Rebuilds the factor for the current passive set; false if it is not positive definite.
    fn refactor(&mut self, n: usize, ata: &[f64]) -> bool {
        let order = std::mem::take(&mut self.idx);
        let mut ok = true;
        for &j in &order {
            self.passive[j] = false;
        }
        for &j in &order {
            ok &= self.append(n, ata, j);
        }
        ok
    }

    /// Solves `L L^T s_P = atb_P` for the passive variables.
    fn substitute(&mut self, atb: &[f64]) {
        let n = self.passive.len();
        let p = self.idx.len();
        let l = &self.chol;
        for a in 0..p {
            let mut v = atb[self.idx[a]];
            for k in 0..a {
                v -= l[a * n + k] * self.rhs[k];
            }
            self.rhs[a] = v / l[a * n + a];
        }
        for a in (0..p).rev() {
            let mut v = self.rhs[a];
            for k in a + 1..p {
                v -= l[k * n + a] * self.rhs[k];
            }
            self.rhs[a] = v / l[a * n + a];
        }
        for (a, &j) in self.idx.iter().enumerate() {
            self.s[j] = self.rhs[a];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_a_hand_solved_problem() {
        // A = I, b = (1, -2, 3): x = (1, 0, 3).
        let ata = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let atb = [1.0, -2.0, 3.0];
        let mut x = [0.0; 3];
        Nnls::default().solve(3, &ata, &atb, &mut x);
        assert_eq!(x, [1.0, 0.0, 3.0]);
    }

    #[test]
    fn coupled_columns_need_a_backtrack() {
        // A = [[1, 2], [1, 1]], b = (1, 3): unconstrained LS x = (5, -2); NNLS x = (2, 0).
        let ata = [2.0, 3.0, 3.0, 5.0];
        let atb = [4.0, 5.0];
        let mut x = [0.0; 2];
        Nnls::default().solve(2, &ata, &atb, &mut x);
        assert!((x[0] - 2.0).abs() < 1e-12 && x[1] == 0.0, "{x:?}");
    }
}
