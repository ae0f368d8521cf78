//! The contact-force problem for one grasp, prepared once and solved for many wrenches.

use friction_cone::{Contact, ContactModel, GraspMap, WrenchSpace};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

use crate::clarabel_backend::{ClarabelSolver, FrictionCone, Tolerance};
use crate::error::QpError;
use crate::nnls::{self, Nnls};
use crate::outcome::{Certificate, Constraint, Infeasibility, Outcome, Solution};

/// Slack (relative to the problem's scale) below which an inequality counts as active.
pub(crate) const ACTIVE_TOL: f64 = 1e-9;

/// `min |alpha|^2` s.t. `alpha_e >= 0` for every force generator, `|tau_i| <= gamma f_n,i`, and
/// `G alpha = W`, for one grasp (pyramid friction model).
///
/// Building a `Problem` factors the grasp once (pseudo-inverse, null-space projector and the
/// constraint Gram matrix), so each [`Problem::solve`] for a new wrench is a small
/// nonnegative least-squares problem. The dedicated method is the least-distance
/// formulation of Lawson and Hanson: with `alpha = alpha0 + Z z`, `alpha0 = G^+ W` and `Z` a
/// null-space basis of `G`, the objective is `|alpha0|^2 + |z|^2` and the cone constraints
/// become `C Z z >= -C alpha0`; that least-distance problem is solved exactly by NNLS on its
/// dual, which also yields a Farkas certificate when it is infeasible.
#[derive(Debug, Clone)]
pub struct Problem {
    grasp: GraspMap,
    /// Inequality rows: `C alpha >= 0`.
    c: DMatrix<f64>,
    rows: Vec<Constraint>,
    /// `G^+` (m x 6, row-major).
    g_pinv: Vec<f64>,
    /// `I - G G^+`: the projector onto wrenches no coefficients can reach.
    range_perp: Matrix6<f64>,
    /// `C G^+` (nc x 6, row-major).
    c_gpinv: Vec<f64>,
    /// `(I - G^+ G) C^T` (m x nc, row-major).
    null_ct: Vec<f64>,
    /// `C (I - G^+ G) C^T` (nc x nc, row-major), the Gram matrix of the least-distance problem.
    gram: Vec<f64>,
    nc: usize,
    rank: usize,
    /// Largest absolute entry of `G`, for backward-error tolerances.
    g_norm: f64,
    /// Every contact's force generators in O, contact-major (so results need no trigonometry).
    generators: Vec<Vector3<f64>>,
}

impl Problem {
    /// Prepares the problem for an existing grasp map.
    ///
    /// # Errors
    /// [`QpError::NonFiniteGraspMap`] if `G` has a non-finite entry.
    pub fn new(grasp: GraspMap) -> Result<Self, QpError> {
        let g = grasp.matrix();
        if !g.iter().all(|v| v.is_finite()) {
            return Err(QpError::NonFiniteGraspMap);
        }
        let (c, rows) = constraint_rows(&grasp);
        let nc = c.nrows();
        let m = g.ncols();
        let cols: Vec<Vector6<f64>> = (0..m)
            .map(|j| g.fixed_view::<6, 1>(0, j).into_owned())
            .collect();
        // Rows of G^+ (one 6-vector per variable), the rank, and I - G G^+.
        let (pinv_rows, rank, range_perp) = pseudo_inverse(g, &cols)?;
        // With Z Z^T = I - G^+ G: (I - G^+ G) C^T = C^T - G^+ (G C^T), and the Gram matrix
        // C Z Z^T C^T = C C^T - (C G^+)(G C^T). C has at most k + 1 nonzeros a row, so every
        // product runs over its sparse rows with fixed-size 6-vectors; general dense products of
        // these tiny matrices spend more time packing than multiplying.
        let c_rm = row_major(&c);
        let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(nc * 4);
        for (r, row) in c_rm.chunks_exact(m).enumerate() {
            entries.extend(
                row.iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(j, v)| (r, j, *v)),
            );
        }
        let mut gct = vec![Vector6::zeros(); nc]; // columns of G C^T
        let mut cgp = vec![Vector6::zeros(); nc]; // rows of C G^+
        for &(r, j, v) in &entries {
            gct[r] += cols[j] * v;
            cgp[r] += pinv_rows[j] * v;
        }
        let mut null_ct = vec![0.0; m * nc]; // C^T - G^+ (G C^T), m x nc row-major
        for (j, out) in null_ct.chunks_exact_mut(nc).enumerate() {
            for (r, o) in out.iter_mut().enumerate() {
                *o = c_rm[r * m + j] - pinv_rows[j].dot(&gct[r]);
            }
        }
        let mut gram = vec![0.0; nc * nc]; // C C^T - (C G^+)(G C^T)
        for &(r, j, v) in &entries {
            for s2 in 0..nc {
                gram[r * nc + s2] += v * c_rm[s2 * m + j];
            }
        }
        for r in 0..nc {
            for s2 in 0..nc {
                gram[r * nc + s2] -= cgp[r].dot(&gct[s2]);
            }
        }
        let g_pinv: Vec<f64> = pinv_rows.iter().flat_map(|v| v.iter().copied()).collect();
        let c_gpinv: Vec<f64> = cgp.iter().flat_map(|v| v.iter().copied()).collect();
        let precomputed = [&g_pinv, &c_gpinv, &null_ct, &gram];
        if precomputed.iter().any(|m| !m.iter().all(|v| v.is_finite())) {
            return Err(QpError::NonFiniteGraspMap);
        }
        // The force rows of G's generator columns are the generators themselves (no need to
        // recompute the pyramid's trigonometry).
        let per = grasp.model().columns_per_contact();
        let nf = grasp.model().force_generators_per_contact();
        let generators = (0..grasp.contacts().len())
            .flat_map(|i| (0..nf).map(move |j| i * per + j))
            .map(|col| Vector3::new(cols[col][0], cols[col][1], cols[col][2]))
            .collect();
        Ok(Self {
            c,
            rows,
            g_pinv,
            range_perp,
            c_gpinv,
            null_ct,
            gram,
            nc,
            rank,
            g_norm: g.amax(),
            generators,
            grasp,
        })
    }

    /// Builds the grasp map and prepares the problem in one step.
    ///
    /// # Errors
    /// [`QpError::Model`] for an empty contact set (every other model error is caught when the
    /// [`ContactModel`] and [`WrenchSpace`] are built).
    ///
    /// ```
    /// use friction_cone::{Contact, ContactModel, WrenchSpace};
    /// use nalgebra::{Point3, Vector3, Vector6};
    /// use wrench_qp::Problem;
    ///
    /// let contacts = [
    ///     Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?,
    ///     Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x())?,
    /// ];
    /// let model = ContactModel::new(0.5, 8, 0.1)?;
    /// let problem = Problem::from_contacts(&contacts, model, WrenchSpace::unscaled(Point3::origin())?)?;
    /// // Hold 0.25 kg against gravity: the fingers must supply +z force.
    /// let w = Vector6::new(0.0, 0.0, 9.81 * 0.25, 0.0, 0.0, 0.0);
    /// let sol = problem.solve(&w)?.solution().cloned().expect("feasible");
    /// let lift: f64 = sol.forces_O.iter().map(|f| f.z).sum();
    /// assert!((lift - 9.81 * 0.25).abs() < 1e-9);
    /// // Friction needs squeeze: each finger presses at least f_z / mu.
    /// assert!(sol.normal_forces.iter().all(|&fn_| fn_ >= 0.5 * 9.81 * 0.25 / 0.5 - 1e-9));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_contacts(
        contacts: &[Contact],
        model: ContactModel,
        space: WrenchSpace,
    ) -> Result<Self, QpError> {
        Self::new(GraspMap::new(contacts, model, space)?)
    }

    /// The grasp map this problem was built from.
    pub fn grasp(&self) -> &GraspMap {
        &self.grasp
    }

    /// Number of decision variables `m`.
    pub fn nvars(&self) -> usize {
        self.grasp.ncols()
    }

    /// Rank of `G` (6 when the contacts can, in principle, produce any wrench).
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The inequality rows `C` (`C alpha >= 0`) and what each stands for.
    pub fn constraints(&self) -> (&DMatrix<f64>, &[Constraint]) {
        (&self.c, &self.rows)
    }

    /// The net wrench `G alpha` of coefficients `alpha`.
    ///
    /// # Errors
    /// [`QpError::DimensionMismatch`] if `alpha.len() != m`.
    pub fn wrench_of(&self, alpha: &[f64]) -> Result<Vector6<f64>, QpError> {
        self.check_len(alpha)?;
        let g = self.grasp.matrix();
        Ok(Vector6::from_fn(|r, _| {
            alpha.iter().enumerate().map(|(j, a)| g[(r, j)] * a).sum()
        }))
    }

    /// The most negative slack of `C alpha >= 0` (0 if every inequality holds).
    ///
    /// # Errors
    /// [`QpError::DimensionMismatch`] if `alpha.len() != m`.
    pub fn max_violation(&self, alpha: &[f64]) -> Result<f64, QpError> {
        self.check_len(alpha)?;
        let a = DVector::from_column_slice(alpha);
        Ok((&self.c * a).iter().fold(0.0f64, |acc, &s| acc.max(-s)))
    }

    fn check_len(&self, alpha: &[f64]) -> Result<(), QpError> {
        if alpha.len() != self.nvars() {
            return Err(QpError::DimensionMismatch {
                what: "alpha",
                expected: self.nvars(),
                got: alpha.len(),
            });
        }
        Ok(())
    }

    /// Solves for the target wrench `w` with the dedicated least-distance solver.
    ///
    /// # Errors
    /// [`QpError::NonFiniteWrench`] for a non-finite `w`; [`QpError::Numerical`] if the
    /// a-posteriori check of the result fails.
    pub fn solve(&self, w: &Vector6<f64>) -> Result<Outcome, QpError> {
        let mut ws = Workspace::new(self);
        self.solve_with(w, &mut ws)
    }

    /// As [`Problem::solve`], reusing `ws` so that repeated solves allocate only the result.
    ///
    /// # Errors
    /// As [`Problem::solve`].
    pub fn solve_with(&self, w: &Vector6<f64>, ws: &mut Workspace) -> Result<Outcome, QpError> {
        check_wrench(w)?;
        let wnorm = w.norm();
        let outside = self.range_perp * w;
        let out_norm = outside.norm();
        if out_norm > 1e-9 * wnorm {
            return Ok(Outcome::Infeasible(Infeasibility {
                certificate: Certificate::OutsideRange { residual: out_norm },
                reduced_accuracy: false,
            }));
        }
        let nc = self.nc;
        ws.resize(nc, self.nvars());
        // alpha0 = G^+ W; h = -C alpha0 (the least-distance problem's right-hand side).
        mat_vec6(&self.g_pinv, w, &mut ws.alpha);
        mat_vec6(&self.c_gpinv, w, &mut ws.h);
        let mut hmax = 0.0f64;
        for v in ws.h.iter_mut() {
            *v = -*v;
            hmax = hmax.max(*v);
        }
        ws.u.iter_mut().for_each(|u| *u = 0.0);
        let mut passive_any = false;
        if hmax > 0.0 {
            // alpha0 violates some inequality: solve the least-distance problem on h / |h|
            // (scale-free, so the infeasibility threshold means the same for every |W|).
            let hs = ws.h.iter().map(|v| v * v).sum::<f64>().sqrt();
            for v in ws.h.iter_mut() {
                *v /= hs;
            }
            for (i, (row, gram_row)) in ws
                .ete
                .chunks_exact_mut(nc)
                .zip(self.gram.chunks_exact(nc))
                .enumerate()
            {
                let hi = ws.h[i];
                for ((e, g), hj) in row.iter_mut().zip(gram_row).zip(&ws.h) {
                    *e = g + hi * hj;
                }
            }
            ws.nnls.solve(nc, &ws.ete, &ws.h, &mut ws.u);
            let hu: f64 = ws.h.iter().zip(&ws.u).map(|(a, b)| a * b).sum();
            let denom = 1.0 - hu;
            if denom <= nnls::INFEASIBLE_RESIDUAL {
                return Ok(Outcome::Infeasible(self.farkas(&ws.u, w)));
            }
            let scale = hs / denom;
            for (a, row) in ws.alpha.iter_mut().zip(self.null_ct.chunks_exact(nc)) {
                let acc: f64 = row.iter().zip(&ws.u).map(|(n, u)| n * u).sum();
                *a += scale * acc;
            }
            passive_any = true;
        }
        // One step of iterative refinement on G alpha = W: the null-space correction above
        // can be large next to alpha0 on near-infeasible grasps, and this removes the
        // rounding it leaves in the equality at the cost of two 6 x m products.
        let g = self.grasp.matrix();
        let mut r = *w;
        for (j, a) in ws.alpha.iter().enumerate() {
            for i in 0..6 {
                r[i] -= g[(i, j)] * a;
            }
        }
        let mut corr = [0.0; 6];
        corr.copy_from_slice(r.as_slice());
        for (a, row) in ws.alpha.iter_mut().zip(self.g_pinv.chunks_exact(6)) {
            *a += row.iter().zip(&corr).map(|(p, c)| p * c).sum::<f64>();
        }
        let mut sol = self.finish(&ws.alpha, w, passive_any.then_some(&ws.u[..]));
        if passive_any
            && sol.alpha.iter().fold(0.0f64, |m, v| m.max(v.abs())) > 10.0 * (wnorm + 1e-300)
        {
            // Forces much larger than the wrench mean a nearly infeasible, ill-conditioned
            // grasp, where the NNLS normal equations lose digits. Re-solve the KKT system
            // on the identified active set with an SVD, and keep it if it is feasible.
            if let Some(polished) = self.polish(w, &ws.u) {
                sol = polished;
            }
        }
        let scale = 1.0 + sol.alpha.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // Backward-error scale: rounding in G alpha is relative to |G| |alpha|, not to |W|.
        if sol.max_violation > 1e-8 * scale || sol.residual > 1e-8 * (wnorm + self.g_norm * scale) {
            // Nearly infeasible grasps make the least-distance problem ill-conditioned (the
            // NNLS normal equations square its condition number). Those rare cases go to the
            // interior-point backend instead of returning a result that fails the check.
            return self.fallback(w, &sol);
        }
        Ok(Outcome::Solved(sol))
    }

    /// The minimum-norm solution of `G alpha = W` with the active rows (`u > 0`) as equalities.
    fn polish(&self, w: &Vector6<f64>, u: &[f64]) -> Option<Solution> {
        let m = self.nvars();
        let active: Vec<usize> = (0..self.nc).filter(|&k| u[k] > 0.0).collect();
        let mut a = DMatrix::zeros(6 + active.len(), m);
        a.rows_mut(0, 6).copy_from(self.grasp.matrix());
        for (i, &k) in active.iter().enumerate() {
            a.row_mut(6 + i).copy_from(&self.c.row(k));
        }
        let mut b = DVector::zeros(6 + active.len());
        b.rows_mut(0, 6).copy_from(w);
        let svd = a.svd(true, true);
        let tol = 1e-12 * svd.singular_values.max() * (m as f64);
        let x = svd.solve(&b, tol).ok()?;
        let sol = self.finish(x.as_slice(), w, Some(u));
        let scale = 1.0 + sol.alpha.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        (sol.max_violation <= 1e-12 * scale && sol.residual <= 1e-12 * scale * (1.0 + self.g_norm))
            .then_some(sol)
    }

    fn fallback(&self, w: &Vector6<f64>, rejected: &Solution) -> Result<Outcome, QpError> {
        let mut last = None;
        for tol in [Tolerance::TIGHT, Tolerance::DEFAULT] {
            match ClarabelSolver::new(self, FrictionCone::Pyramid)
                .with_tolerance(tol)
                .solve(w)
            {
                Ok(o) => return Ok(o),
                Err(e) => last = Some(e),
            }
        }
        Err(QpError::Numerical {
            reason: format!(
                "dedicated solution failed its a-posteriori check (constraint violation {:e}, \
                 residual {:e}) and Clarabel could not solve it either: {}",
                rejected.max_violation,
                rejected.residual,
                last.map_or_else(String::new, |e| e.to_string())
            ),
        })
    }

    /// Whether `w` is feasible (dedicated solver).
    ///
    /// # Errors
    /// As [`Problem::solve`].
    pub fn is_feasible(&self, w: &Vector6<f64>) -> Result<bool, QpError> {
        Ok(self.solve(w)?.is_feasible())
    }

    fn farkas(&self, u: &[f64], w: &Vector6<f64>) -> Infeasibility {
        // y = (C G^+)^T u separates: y . G alpha = u . C alpha >= 0 on the cone, y . W < 0.
        let mut y = Vector6::zeros();
        for (row, uk) in self.c_gpinv.chunks_exact(6).zip(u) {
            for r in 0..6 {
                y[r] += row[r] * uk;
            }
        }
        let n = y.norm();
        if n > 0.0 {
            y /= n;
        }
        Infeasibility {
            certificate: Certificate::Farkas {
                y,
                margin: y.dot(w),
            },
            reduced_accuracy: false,
        }
    }

    /// Assembles a [`Solution`] from pyramid-model coefficients; `multipliers` (the NNLS dual)
    /// marks active rows when available, otherwise slacks below tolerance do.
    pub(crate) fn finish(
        &self,
        alpha: &[f64],
        w: &Vector6<f64>,
        multipliers: Option<&[f64]>,
    ) -> Solution {
        let g = &self.grasp;
        let n = g.contacts().len();
        let per = g.model().columns_per_contact();
        let nf = g.model().force_generators_per_contact();
        let forces_O: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                self.generators[i * nf..(i + 1) * nf]
                    .iter()
                    .zip(&alpha[i * per..])
                    .map(|(f, a)| f * *a)
                    .sum()
            })
            .collect();
        let torsions: Vec<f64> = (0..n).map(|i| g.torsion(alpha, i)).collect();
        let normal_forces: Vec<f64> = (0..n).map(|i| g.normal_force(alpha, i)).collect();
        let a = DVector::from_column_slice(alpha);
        let wrench = g.matrix() * &a;
        let slack = &self.c * &a;
        let amax = alpha.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let active = self
            .rows
            .iter()
            .enumerate()
            .filter(|&(k, _)| match multipliers {
                Some(u) => u[k] > 0.0 || slack[k] <= ACTIVE_TOL * (1.0 + amax),
                None => slack[k] <= ACTIVE_TOL * (1.0 + amax),
            })
            .map(|(_, r)| *r)
            .collect();
        Solution {
            objective: alpha.iter().map(|v| v * v).sum(),
            residual: (0..6)
                .map(|r| (wrench[r] - w[r]).powi(2))
                .sum::<f64>()
                .sqrt(),
            max_violation: slack.iter().fold(0.0f64, |m, &s| m.max(-s)),
            alpha: alpha.to_vec(),
            forces_O,
            torsions,
            normal_forces,
            active,
            reduced_accuracy: false,
        }
    }
}

/// Reusable buffers for [`Problem::solve_with`].
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    alpha: Vec<f64>,
    h: Vec<f64>,
    u: Vec<f64>,
    ete: Vec<f64>,
    nnls: Nnls,
}

impl Workspace {
    /// Buffers sized for `problem`.
    pub fn new(problem: &Problem) -> Self {
        let mut ws = Self::default();
        ws.resize(problem.rows.len(), problem.nvars());
        ws
    }

    fn resize(&mut self, nc: usize, m: usize) {
        self.alpha.resize(m, 0.0);
        self.h.resize(nc, 0.0);
        self.u.resize(nc, 0.0);
        self.ete.resize(nc * nc, 0.0);
        self.nnls.resize(nc);
    }
}

pub(crate) fn check_wrench(w: &Vector6<f64>) -> Result<(), QpError> {
    if w.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(QpError::NonFiniteWrench { w: (*w).into() })
    }
}

fn mat_vec6(a: &[f64], w: &Vector6<f64>, out: &mut [f64]) {
    for (o, row) in out.iter_mut().zip(a.chunks_exact(6)) {
        *o = row.iter().zip(w.iter()).map(|(x, y)| x * y).sum();
    }
}

fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
    a.transpose().as_slice().to_vec()
}

/// Rows of `G^+` (one 6-vector per variable), the rank of `G`, and `I - G G^+`.
type PseudoInverse = (Vec<Vector6<f64>>, usize, Matrix6<f64>);

/// Rows of `G^+`, the rank of `G` and `I - G G^+`, by the cheapest method that is accurate
/// for this `G`: the 6 x 6 normal matrix `G G^T` when `G` is well conditioned (the usual
/// case), a QR factorisation of `G^T` when it is moderately conditioned, and the SVD otherwise
/// (rank-deficient grasps).
fn pseudo_inverse(g: &DMatrix<f64>, cols: &[Vector6<f64>]) -> Result<PseudoInverse, QpError> {
    let m = cols.len();
    let rows_of = |p: &DMatrix<f64>| -> Vec<Vector6<f64>> {
        (0..m)
            .map(|j| p.fixed_view::<1, 6>(j, 0).transpose())
            .collect()
    };
    if m >= 6 {
        let ggt: Matrix6<f64> = cols.iter().map(|c| c * c.transpose()).sum();
        let dmax = ggt.diagonal().max();
        if let Some(chol) = ggt.cholesky() {
            let l = chol.l_dirty();
            let dmin = (0..6)
                .map(|i| l[(i, i)] * l[(i, i)])
                .fold(f64::INFINITY, f64::min);
            // Normal equations square the condition number: pivots above 1e-6 of the largest
            // keep cond(G) below ~1e3, so G^+ is accurate to ~1e-10 relative, and the solve's
            // refinement step removes what is left from G alpha = W. G has full row rank
            // here, so nothing lies outside its range.
            if dmin > 1e-6 * dmax {
                let inv = chol.inverse();
                return Ok((cols.iter().map(|c| inv * c).collect(), 6, Matrix6::zeros()));
            }
        }
        let qr = g.transpose().qr();
        let r = qr.r();
        let diag: Vec<f64> = (0..6).map(|i| r[(i, i)].abs()).collect();
        let dmax = diag.iter().copied().fold(0.0, f64::max);
        let dmin = diag.iter().copied().fold(f64::INFINITY, f64::min);
        // Without pivoting |R_ii| only brackets the singular values, so demand a wide margin
        // and let the SVD decide anything close to rank-deficient.
        if dmin > 1e-6 * dmax {
            // G = R^T Q^T, so G^+ = Q R^-T.
            if let Some(r_inv) = r.try_inverse() {
                return Ok((rows_of(&(qr.q() * r_inv.transpose())), 6, Matrix6::zeros()));
            }
        }
    }
    let svd = g.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let tol = 1e-11 * smax.max(f64::MIN_POSITIVE) * (m.max(6) as f64);
    let rank = svd.singular_values.iter().filter(|&&s| s > tol).count();
    let pinv = svd.pseudo_inverse(tol).map_err(|e| QpError::Numerical {
        reason: e.to_string(),
    })?;
    let gg: DMatrix<f64> = g * &pinv;
    let range_perp = Matrix6::identity() - Matrix6::from_iterator(gg.iter().copied());
    Ok((rows_of(&pinv), rank, range_perp))
}

/// The inequality rows `C alpha >= 0` in the grasp map's column layout.
fn constraint_rows(grasp: &GraspMap) -> (DMatrix<f64>, Vec<Constraint>) {
    let model = grasp.model();
    let per = model.columns_per_contact();
    let nf = model.force_generators_per_contact();
    let n = grasp.contacts().len();
    let torsion = model.has_torsion();
    let nc = n * (nf + if torsion { 2 } else { 0 });
    let mut c = DMatrix::zeros(nc, grasp.ncols());
    let mut rows = Vec::with_capacity(nc);
    let mut r = 0;
    for i in 0..n {
        let base = i * per;
        for g in 0..nf {
            c[(r, base + g)] = 1.0;
            rows.push(Constraint::NonNegative {
                contact: i,
                generator: g,
            });
            r += 1;
        }
        if torsion {
            for (sign, kind) in [
                (-1.0, Constraint::TorsionUpper { contact: i }),
                (1.0, Constraint::TorsionLower { contact: i }),
            ] {
                for g in 0..nf {
                    c[(r, base + g)] = model.gamma();
                }
                c[(r, base + nf)] = sign;
                rows.push(kind);
                r += 1;
            }
        }
    }
    (c, rows)
}
