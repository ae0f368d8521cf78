//! nalgebra vs faer on the dense kernels of the workspace, at their real shapes (README.md maps
//! each group to the project function it mirrors). Every variant of a group gets the same
//! fixed-seed input, and its result is checked against the nalgebra one before timing.
//!
//! Variant names: `nalgebra_fixed` (SMatrix, stack, as the project where it uses them),
//! `nalgebra_dyn` (DMatrix, allocates), `hand_rolled` (a verbatim copy of the project's own
//! loop), `faer` (the high-level `Mat` API: `llt`, `qr`, `svd`, ... — allocates its result and
//! scratch), `faer_inplace` (faer's low-level `*_in_place` functions on preallocated `Mat`s and
//! a preallocated `MemBuffer`: no allocation in the timed loop). faer runs with `Par::Seq`
//! unless the name says `par2`.

use std::hint::black_box;

use std::sync::OnceLock;
use std::time::Duration;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{BenchmarkGroup, BenchmarkId, Criterion};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Accum, Col, Mat, Par, Side};
use linalg_bench::{
    hull_hyperplane, hull_points, nnls_cholesky_solve, orient, random, row_major, spd, to_faer,
};
use nalgebra::{DMatrix, DVector, Matrix4, Matrix5, Matrix6, SMatrix, Vector4, Vector5, Vector6};

fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: length");
    let scale = 1.0 + a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol * scale, "{what}: {x} vs {y}");
    }
}

fn faer_vec(m: &Mat<f64>) -> Vec<f64> {
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect()
}

// ---------------------------------------------------------------------------------------------
// baxter-driver/src/ik.rs IkSolver::solve: one damped-least-squares step for the 7-DOF arm.
// A = J J^T + lambda I (6 x 6), Cholesky, y = A^-1 e, dq = J^T y.

fn ik_dls<M: Measurement>(c: &mut Criterion<M>) {
    let j = random(6, 7, 1);
    let e = Vector6::from_iterator(random(6, 1, 2).iter().copied());
    let lambda = 1e-3;
    let cols: Vec<Vector6<f64>> = (0..7)
        .map(|k| j.fixed_view::<6, 1>(0, k).into_owned())
        .collect();

    let nalgebra_step = |cols: &[Vector6<f64>], e: &Vector6<f64>, dq: &mut [f64; 7]| {
        let mut a = Matrix6::zeros();
        for c in cols {
            a.ger(1.0, c, c, 1.0);
        }
        for k in 0..6 {
            a[(k, k)] += lambda;
        }
        let chol = a.cholesky().expect("SPD");
        let y = chol.solve(e);
        for (d, c) in dq.iter_mut().zip(cols) {
            *d = c.dot(&y);
        }
    };
    let mut reference = [0.0; 7];
    nalgebra_step(&cols, &e, &mut reference);

    let jf = to_faer(&j);
    let ef = Col::from_fn(6, |i| e[i]);
    let faer_step = |jf: &Mat<f64>, ef: &Col<f64>| -> Col<f64> {
        let mut a = jf * jf.transpose();
        for k in 0..6 {
            a[(k, k)] += lambda;
        }
        let y = a.llt(Side::Lower).expect("SPD").solve(ef);
        jf.transpose() * &y
    };
    let got = faer_step(&jf, &ef);
    close(
        &reference,
        &(0..7).map(|i| got[i]).collect::<Vec<_>>(),
        1e-12,
        "ik faer",
    );

    // In place: A, y and dq preallocated, one MemBuffer for the factorisation scratch.
    let mut a = Mat::<f64>::zeros(6, 6);
    let mut y = Mat::<f64>::zeros(6, 1);
    let mut dq = Mat::<f64>::zeros(7, 1);
    let mut mem = MemBuffer::new(
        faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
            6,
            Par::Seq,
            Default::default(),
        ),
    );
    let faer_inplace = |jf: &Mat<f64>,
                        ef: &Col<f64>,
                        a: &mut Mat<f64>,
                        y: &mut Mat<f64>,
                        dq: &mut Mat<f64>,
                        mem: &mut MemBuffer| {
        faer::linalg::matmul::matmul(
            a.as_mut(),
            Accum::Replace,
            jf,
            jf.transpose(),
            1.0,
            Par::Seq,
        );
        for k in 0..6 {
            a[(k, k)] += lambda;
        }
        faer::linalg::cholesky::llt::factor::cholesky_in_place(
            a.as_mut(),
            Default::default(),
            Par::Seq,
            MemStack::new(mem),
            Default::default(),
        )
        .expect("SPD");
        y.col_mut(0).copy_from(ef);
        faer::linalg::cholesky::llt::solve::solve_in_place(
            a.as_ref(),
            y.as_mut(),
            Par::Seq,
            MemStack::new(&mut MemBuffer::new(faer::dyn_stack::StackReq::EMPTY)),
        );
        faer::linalg::matmul::matmul(
            dq.as_mut(),
            Accum::Replace,
            jf.transpose(),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
    };
    faer_inplace(&jf, &ef, &mut a, &mut y, &mut dq, &mut mem);
    close(&reference, &faer_vec(&dq), 1e-12, "ik faer_inplace");

    let mut g = group(c, "ik_dls_6x7");
    g.bench_function("nalgebra_fixed", |b| {
        let mut dq = [0.0; 7];
        b.iter(|| {
            nalgebra_step(black_box(&cols), black_box(&e), &mut dq);
            black_box(dq)
        })
    });
    g.bench_function("faer", |b| {
        b.iter(|| faer_step(black_box(&jf), black_box(&ef)))
    });
    g.bench_function("faer_inplace", |b| {
        b.iter(|| {
            faer_inplace(
                black_box(&jf),
                black_box(&ef),
                &mut a,
                &mut y,
                &mut dq,
                &mut mem,
            );
            black_box(dq[(0, 0)])
        })
    });
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// wrench-qp/src/problem.rs pseudo_inverse, fast path: G G^T (6 x 6) from the m columns,
// Cholesky, explicit inverse, rows of G^+ = (G G^T)^-1 g_j. m = 16 (2 contacts x k = 8 facets,
// point contacts) or 18 (soft finger: + one torsion column per contact).

fn pinv_normal<M: Measurement>(c: &mut Criterion<M>) {
    let mut g = group(c, "pinv_normal_6xm");
    for m in [16usize, 18] {
        let gm = random(6, m, 10 + m as u64);
        let cols: Vec<Vector6<f64>> = (0..m)
            .map(|k| gm.fixed_view::<6, 1>(0, k).into_owned())
            .collect();
        let nalgebra_fixed = |cols: &[Vector6<f64>]| -> Vec<Vector6<f64>> {
            let ggt: Matrix6<f64> = cols.iter().map(|c| c * c.transpose()).sum();
            let chol = ggt.cholesky().expect("SPD");
            let inv = chol.inverse();
            cols.iter().map(|c| inv * c).collect()
        };
        let reference: Vec<f64> = nalgebra_fixed(&cols)
            .iter()
            .flat_map(|v| v.iter().copied())
            .collect();

        let gf = to_faer(&gm);
        // G^+ as a 6 x m matrix whose column j is row j of G^+ (same numbers as the project).
        let faer_hl = |gf: &Mat<f64>| -> Mat<f64> {
            let ggt = gf * gf.transpose();
            let inv = ggt.llt(Side::Lower).expect("SPD").inverse();
            &inv * gf
        };
        close(&reference, &faer_vec(&faer_hl(&gf)), 1e-12, "pinv faer");

        let mut ggt = Mat::<f64>::zeros(6, 6);
        let mut inv = Mat::<f64>::zeros(6, 6);
        let mut out = Mat::<f64>::zeros(6, m);
        let req = faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
            6,
            Par::Seq,
            Default::default(),
        )
        .or(faer::linalg::cholesky::llt::inverse::inverse_scratch::<f64>(6, Par::Seq));
        let mut mem = MemBuffer::new(req);
        let faer_inplace = |gf: &Mat<f64>,
                            ggt: &mut Mat<f64>,
                            inv: &mut Mat<f64>,
                            out: &mut Mat<f64>,
                            mem: &mut MemBuffer| {
            faer::linalg::matmul::matmul(
                ggt.as_mut(),
                Accum::Replace,
                gf,
                gf.transpose(),
                1.0,
                Par::Seq,
            );
            faer::linalg::cholesky::llt::factor::cholesky_in_place(
                ggt.as_mut(),
                Default::default(),
                Par::Seq,
                MemStack::new(mem),
                Default::default(),
            )
            .expect("SPD");
            faer::linalg::cholesky::llt::inverse::inverse(
                inv.as_mut(),
                ggt.as_ref(),
                Par::Seq,
                MemStack::new(mem),
            );
            // inverse() fills the lower triangle only.
            for jj in 0..6 {
                for ii in 0..jj {
                    inv[(ii, jj)] = inv[(jj, ii)];
                }
            }
            faer::linalg::matmul::matmul(
                out.as_mut(),
                Accum::Replace,
                inv.as_ref(),
                gf,
                1.0,
                Par::Seq,
            );
        };
        faer_inplace(&gf, &mut ggt, &mut inv, &mut out, &mut mem);
        close(&reference, &faer_vec(&out), 1e-12, "pinv faer_inplace");

        g.bench_with_input(BenchmarkId::new("nalgebra_fixed", m), &cols, |b, cols| {
            b.iter(|| nalgebra_fixed(black_box(cols)))
        });
        g.bench_with_input(BenchmarkId::new("faer", m), &gf, |b, gf| {
            b.iter(|| faer_hl(black_box(gf)))
        });
        g.bench_with_input(BenchmarkId::new("faer_inplace", m), &gf, |b, gf| {
            b.iter(|| {
                faer_inplace(black_box(gf), &mut ggt, &mut inv, &mut out, &mut mem);
                black_box(out[(0, 0)])
            })
        });
    }
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// wrench-qp/src/problem.rs pseudo_inverse, QR fallback: QR of G^T (m x 6, DMatrix),
// G^+ = Q R^-T. nalgebra as the project does it (qr, r(), q(), try_inverse, product); faer with
// its Householder QR, thin Q and a triangular solve R X^T = Q^T.

fn pinv_qr<M: Measurement>(c: &mut Criterion<M>) {
    let mut g = group(c, "pinv_qr_mx6");
    for m in [16usize, 18] {
        let gm = random(6, m, 10 + m as u64);
        let nalgebra_dyn = |gm: &DMatrix<f64>| -> DMatrix<f64> {
            let qr = gm.transpose().qr();
            let r = qr.r();
            let r_inv = r.try_inverse().expect("full rank");
            qr.q() * r_inv.transpose()
        };
        let reference = nalgebra_dyn(&gm);
        let gt = to_faer(&gm.transpose());
        let faer_hl = |gt: &Mat<f64>| -> Mat<f64> {
            let qr = gt.qr();
            let q = qr.compute_thin_Q();
            let mut xt = q.transpose().to_owned();
            faer::linalg::triangular_solve::solve_upper_triangular_in_place(
                qr.thin_R(),
                xt.as_mut(),
                Par::Seq,
            );
            xt.transpose().to_owned()
        };
        let got = faer_hl(&gt);
        // Householder sign conventions differ, but G^+ is unique.
        close(reference.as_slice(), &faer_vec(&got), 1e-12, "pinv_qr faer");
        g.bench_with_input(BenchmarkId::new("nalgebra_dyn", m), &gm, |b, gm| {
            b.iter(|| nalgebra_dyn(black_box(gm)))
        });
        g.bench_with_input(BenchmarkId::new("faer", m), &gt, |b, gt| {
            b.iter(|| faer_hl(black_box(gt)))
        });
    }
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// wrench-qp/src/problem.rs pseudo_inverse, SVD fallback (rank-deficient grasps; Problem::polish
// runs the same SVD solve on a (6 + active) x m matrix): full SVD with U and V of G (6 x m),
// pseudo-inverse.

fn pinv_svd<M: Measurement>(c: &mut Criterion<M>) {
    let mut g = group(c, "pinv_svd_6xm");
    for m in [16usize, 18] {
        let gm = random(6, m, 10 + m as u64);
        let nalgebra_dyn = |gm: &DMatrix<f64>| -> DMatrix<f64> {
            let svd = gm.clone().svd(true, true);
            let tol = 1e-11 * svd.singular_values.max() * m as f64;
            svd.pseudo_inverse(tol).expect("U and V")
        };
        let reference = nalgebra_dyn(&gm);
        let gf = to_faer(&gm);
        let faer_hl =
            |gf: &Mat<f64>| -> Mat<f64> { gf.thin_svd().expect("converges").pseudoinverse() };
        close(
            reference.as_slice(),
            &faer_vec(&faer_hl(&gf)),
            1e-12,
            "pinv_svd faer",
        );
        g.bench_with_input(BenchmarkId::new("nalgebra_dyn", m), &gm, |b, gm| {
            b.iter(|| nalgebra_dyn(black_box(gm)))
        });
        g.bench_with_input(BenchmarkId::new("faer", m), &gf, |b, gf| {
            b.iter(|| faer_hl(black_box(gf)))
        });
    }
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// grasp-metrics/src/closure.rs rank6: singular values (no vectors) of the 6 x m' wrench
// generators. m' = 16 (gamma = 0: one generator per edge) or 32 (soft finger: +-gamma per edge).

fn rank6<M: Measurement>(c: &mut Criterion<M>) {
    let mut g = group(c, "rank6_svals_6xm");
    for m in [16usize, 32] {
        let gens: Vec<Vector6<f64>> = {
            let gm = random(6, m, 20 + m as u64);
            (0..m)
                .map(|k| gm.fixed_view::<6, 1>(0, k).into_owned())
                .collect()
        };
        let nalgebra_dyn = |gens: &[Vector6<f64>]| -> DVector<f64> {
            DMatrix::from_fn(6, gens.len(), |r, c| gens[c][r])
                .svd(false, false)
                .singular_values
        };
        let mut reference: Vec<f64> = nalgebra_dyn(&gens).iter().copied().collect();
        reference.sort_by(|a, b| b.total_cmp(a));
        // faer: the project holds the generators as Vector6s too, so the copy into a Mat is
        // timed, like nalgebra's DMatrix::from_fn.
        let faer_hl = |gens: &[Vector6<f64>]| -> Vec<f64> {
            Mat::from_fn(6, gens.len(), |r, c| gens[c][r])
                .singular_values()
                .expect("converges")
        };
        close(&reference, &faer_hl(&gens), 1e-12, "rank6 faer");
        g.bench_with_input(BenchmarkId::new("nalgebra_dyn", m), &gens, |b, gens| {
            b.iter(|| nalgebra_dyn(black_box(gens)))
        });
        g.bench_with_input(BenchmarkId::new("faer", m), &gens, |b, gens| {
            b.iter(|| faer_hl(black_box(gens)))
        });
    }
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// wrench-qp/src/nnls.rs Nnls::refactor + Nnls::substitute: Cholesky factor and solve of the
// nc x nc least-distance Gram matrix (row-major Vec in the project). nc = 16 (point contacts,
// k = 8) or 20 (soft finger: 2 x (8 + 2) rows). The project grows the factor one row per NNLS
// iteration (append, O(p^2)); this is the full refactor, its worst case.

fn nnls_cholesky<const N: usize, M: Measurement>(g: &mut BenchmarkGroup<'_, M>) {
    let a = spd(N, 30 + N as u64);
    let bvec = random(N, 1, 31 + N as u64);
    let ata = row_major(&a);
    let atb: Vec<f64> = bvec.iter().copied().collect();
    let reference: Vec<f64> = a
        .clone()
        .cholesky()
        .expect("SPD")
        .solve(&bvec)
        .iter()
        .copied()
        .collect();

    let mut l = vec![0.0; N * N];
    let mut rhs = vec![0.0; N];
    assert!(nnls_cholesky_solve(N, &ata, &atb, &mut l, &mut rhs));
    close(&reference, &rhs, 1e-12, "nnls hand_rolled");

    let afix: SMatrix<f64, N, N> = SMatrix::from_fn(|i, j| a[(i, j)]);
    let bfix: SMatrix<f64, N, 1> = SMatrix::from_fn(|i, _| bvec[i]);
    close(
        &reference,
        afix.cholesky().expect("SPD").solve(&bfix).as_slice(),
        1e-12,
        "nnls fixed",
    );

    let af = to_faer(&a);
    let bf = Col::from_fn(N, |i| bvec[i]);
    let faer_hl = |af: &Mat<f64>, bf: &Col<f64>| af.llt(Side::Lower).expect("SPD").solve(bf);
    let got = faer_hl(&af, &bf);
    close(
        &reference,
        &(0..N).map(|i| got[i]).collect::<Vec<_>>(),
        1e-12,
        "nnls faer",
    );

    let mut work = Mat::<f64>::zeros(N, N);
    let mut x = Mat::<f64>::zeros(N, 1);
    let mut mem = MemBuffer::new(
        faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
            N,
            Par::Seq,
            Default::default(),
        ),
    );
    let faer_inplace = |af: &Mat<f64>,
                        bf: &Col<f64>,
                        work: &mut Mat<f64>,
                        x: &mut Mat<f64>,
                        mem: &mut MemBuffer| {
        work.copy_from(af);
        faer::linalg::cholesky::llt::factor::cholesky_in_place(
            work.as_mut(),
            Default::default(),
            Par::Seq,
            MemStack::new(mem),
            Default::default(),
        )
        .expect("SPD");
        x.col_mut(0).copy_from(bf);
        faer::linalg::cholesky::llt::solve::solve_in_place(
            work.as_ref(),
            x.as_mut(),
            Par::Seq,
            MemStack::new(mem),
        );
    };
    faer_inplace(&af, &bf, &mut work, &mut x, &mut mem);
    close(&reference, &faer_vec(&x), 1e-12, "nnls faer_inplace");

    g.bench_function(BenchmarkId::new("hand_rolled", N), |b| {
        b.iter(|| {
            nnls_cholesky_solve(N, black_box(&ata), black_box(&atb), &mut l, &mut rhs);
            black_box(rhs[0])
        })
    });
    g.bench_function(BenchmarkId::new("nalgebra_fixed", N), |b| {
        b.iter(|| {
            black_box(afix)
                .cholesky()
                .expect("SPD")
                .solve(black_box(&bfix))
        })
    });
    g.bench_function(BenchmarkId::new("nalgebra_dyn", N), |b| {
        b.iter(|| {
            black_box(&a)
                .clone()
                .cholesky()
                .expect("SPD")
                .solve(black_box(&bvec))
        })
    });
    g.bench_function(BenchmarkId::new("faer", N), |b| {
        b.iter(|| faer_hl(black_box(&af), black_box(&bf)))
    });
    g.bench_function(BenchmarkId::new("faer_inplace", N), |b| {
        b.iter(|| {
            faer_inplace(black_box(&af), black_box(&bf), &mut work, &mut x, &mut mem);
            black_box(x[(0, 0)])
        })
    });
}

fn nnls<M: Measurement>(c: &mut Criterion<M>) {
    let mut g = group(c, "nnls_cholesky_solve");
    nnls_cholesky::<16, M>(&mut g);
    nnls_cholesky::<20, M>(&mut g);
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// grasp-metrics/src/hull.rs hyperplane: the facet plane through six 6-D points = null vector of
// the 5 x 6 difference matrix. The project eliminates with full pivoting on [[f64; 6]; 5]; the
// library variants solve A[:, :5] x = -A[:, 5] (x_6 = 1) with full-pivot LU. Normalisation and
// orientation (lib.rs `orient`) are the same code in every variant.

fn hull<M: Measurement>(c: &mut Criterion<M>) {
    let (pts, interior) = hull_points(40);
    let reference = hull_hyperplane(&pts, &interior).expect("general position");
    let diff =
        |pts: &[[f64; 6]; 6]| SMatrix::<f64, 5, 6>::from_fn(|r, c| pts[r + 1][c] - pts[0][c]);

    let nalgebra_fixed = |pts: &[[f64; 6]; 6]| {
        let a = diff(pts);
        let m: Matrix5<f64> = a.fixed_columns::<5>(0).into_owned();
        let rhs: Vector5<f64> = -a.column(5);
        let x = m.full_piv_lu().solve(&rhs)?;
        orient(
            std::array::from_fn(|c| if c < 5 { x[c] } else { 1.0 }),
            pts,
            &interior,
        )
    };
    let got = nalgebra_fixed(&pts).expect("solvable");
    close(&reference.0, &got.0, 1e-12, "hull fixed");

    let faer_hl = |pts: &[[f64; 6]; 6]| {
        let m = Mat::from_fn(5, 5, |r, c| pts[r + 1][c] - pts[0][c]);
        let rhs = Col::from_fn(5, |r| -(pts[r + 1][5] - pts[0][5]));
        let x = m.full_piv_lu().solve(&rhs);
        orient(
            std::array::from_fn(|c| if c < 5 { x[c] } else { 1.0 }),
            pts,
            &interior,
        )
    };
    close(
        &reference.0,
        &faer_hl(&pts).expect("solvable").0,
        1e-12,
        "hull faer",
    );

    let mut work = Mat::<f64>::zeros(5, 5);
    let mut x = Mat::<f64>::zeros(5, 1);
    let (mut rp, mut rpi, mut cp, mut cpi) = ([0usize; 5], [0usize; 5], [0usize; 5], [0usize; 5]);
    let req = faer::linalg::lu::full_pivoting::factor::lu_in_place_scratch::<usize, f64>(
        5,
        5,
        Par::Seq,
        Default::default(),
    )
    .or(
        faer::linalg::lu::full_pivoting::solve::solve_in_place_scratch::<usize, f64>(
            5,
            1,
            Par::Seq,
        ),
    );
    let mut mem = MemBuffer::new(req);
    let mut faer_inplace =
        |pts: &[[f64; 6]; 6], work: &mut Mat<f64>, x: &mut Mat<f64>, mem: &mut MemBuffer| {
            for r in 0..5 {
                for c in 0..5 {
                    work[(r, c)] = pts[r + 1][c] - pts[0][c];
                }
                x[(r, 0)] = -(pts[r + 1][5] - pts[0][5]);
            }
            let (_, row_perm, col_perm) = faer::linalg::lu::full_pivoting::factor::lu_in_place(
                work.as_mut(),
                &mut rp,
                &mut rpi,
                &mut cp,
                &mut cpi,
                Par::Seq,
                MemStack::new(mem),
                Default::default(),
            );
            faer::linalg::lu::full_pivoting::solve::solve_in_place(
                work.as_ref(),
                work.as_ref(),
                row_perm,
                col_perm,
                x.as_mut(),
                Par::Seq,
                MemStack::new(mem),
            );
            orient(
                std::array::from_fn(|c| if c < 5 { x[(c, 0)] } else { 1.0 }),
                pts,
                &interior,
            )
        };
    close(
        &reference.0,
        &faer_inplace(&pts, &mut work, &mut x, &mut mem)
            .expect("solvable")
            .0,
        1e-12,
        "hull faer_inplace",
    );

    let mut g = group(c, "hull_hyperplane_5x6");
    g.bench_function("hand_rolled", |b| {
        b.iter(|| hull_hyperplane(black_box(&pts), black_box(&interior)))
    });
    g.bench_function("nalgebra_fixed", |b| {
        b.iter(|| nalgebra_fixed(black_box(&pts)))
    });
    g.bench_function("faer", |b| b.iter(|| faer_hl(black_box(&pts))));
    g.bench_function("faer_inplace", |b| {
        b.iter(|| faer_inplace(black_box(&pts), &mut work, &mut x, &mut mem))
    });
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// cube-vision/src/fit.rs SilhouetteFit::run: the Levenberg-Marquardt step, (J^T W J + lambda diag) delta
// = -J^T r with 4 parameters (3 when the edge length is fixed: the 4th row is identity), solved
// by partial-pivot LU of a Matrix4.

fn cube_lm<M: Measurement>(c: &mut Criterion<M>) {
    let jac = random(40, 4, 50);
    let r = random(40, 1, 51);
    let jtj: Matrix4<f64> = Matrix4::from_iterator((jac.transpose() * &jac).iter().copied());
    let jtr: Vector4<f64> = Vector4::from_iterator((jac.transpose() * &r).iter().copied());
    let lambda = 1e-3;
    let nalgebra_fixed = |jtj: &Matrix4<f64>, jtr: &Vector4<f64>| {
        let mut h = *jtj;
        for a in 0..4 {
            h[(a, a)] *= 1.0 + lambda;
        }
        h.lu().solve(&(-jtr))
    };
    let reference = nalgebra_fixed(&jtj, &jtr).expect("regular");

    let jtjf = Mat::from_fn(4, 4, |i, j| jtj[(i, j)]);
    let jtrf = Col::from_fn(4, |i| -jtr[i]);
    let faer_hl = |jtjf: &Mat<f64>, jtrf: &Col<f64>| {
        let mut h = jtjf.clone();
        for a in 0..4 {
            h[(a, a)] *= 1.0 + lambda;
        }
        h.partial_piv_lu().solve(jtrf)
    };
    let got = faer_hl(&jtjf, &jtrf);
    close(
        reference.as_slice(),
        &(0..4).map(|i| got[i]).collect::<Vec<_>>(),
        1e-12,
        "lm faer",
    );

    let mut work = Mat::<f64>::zeros(4, 4);
    let mut x = Mat::<f64>::zeros(4, 1);
    let (mut p, mut pi) = ([0usize; 4], [0usize; 4]);
    let req = faer::linalg::lu::partial_pivoting::factor::lu_in_place_scratch::<usize, f64>(
        4,
        4,
        Par::Seq,
        Default::default(),
    )
    .or(
        faer::linalg::lu::partial_pivoting::solve::solve_in_place_scratch::<usize, f64>(
            4,
            1,
            Par::Seq,
        ),
    );
    let mut mem = MemBuffer::new(req);
    let mut faer_inplace = |jtjf: &Mat<f64>,
                            jtrf: &Col<f64>,
                            work: &mut Mat<f64>,
                            x: &mut Mat<f64>,
                            mem: &mut MemBuffer| {
        work.copy_from(jtjf);
        for a in 0..4 {
            work[(a, a)] *= 1.0 + lambda;
        }
        x.col_mut(0).copy_from(jtrf);
        let (_, perm) = faer::linalg::lu::partial_pivoting::factor::lu_in_place(
            work.as_mut(),
            &mut p,
            &mut pi,
            Par::Seq,
            MemStack::new(mem),
            Default::default(),
        );
        faer::linalg::lu::partial_pivoting::solve::solve_in_place(
            work.as_ref(),
            work.as_ref(),
            perm,
            x.as_mut(),
            Par::Seq,
            MemStack::new(mem),
        );
    };
    faer_inplace(&jtjf, &jtrf, &mut work, &mut x, &mut mem);
    close(
        reference.as_slice(),
        &faer_vec(&x),
        1e-12,
        "lm faer_inplace",
    );

    let mut g = group(c, "cube_lm_4x4");
    g.bench_function("nalgebra_fixed", |b| {
        b.iter(|| nalgebra_fixed(black_box(&jtj), black_box(&jtr)))
    });
    g.bench_function("faer", |b| {
        b.iter(|| faer_hl(black_box(&jtjf), black_box(&jtrf)))
    });
    g.bench_function("faer_inplace", |b| {
        b.iter(|| {
            faer_inplace(
                black_box(&jtjf),
                black_box(&jtrf),
                &mut work,
                &mut x,
                &mut mem,
            );
            black_box(x[(0, 0)])
        })
    });
    g.finish();
}

// ---------------------------------------------------------------------------------------------
// Crossover: n x n Cholesky factor + solve and n x n x n product, nalgebra DMatrix vs faer Mat,
// both allocating their results (the DMatrix habit of the project). faer par2 = Par::rayon(2).

fn crossover<M: Measurement>(c: &mut Criterion<M>) {
    let sizes = [6usize, 16, 32, 64, 128, 256];
    let mut g = group(c, "crossover_cholesky_solve");
    for &n in &sizes {
        let a = spd(n, 60 + n as u64);
        let b = random(n, 1, 61 + n as u64);
        let (af, bf) = (to_faer(&a), Col::from_fn(n, |i| b[i]));
        let x = a.clone().cholesky().expect("SPD").solve(&b);
        let xf = af.llt(Side::Lower).expect("SPD").solve(&bf);
        close(
            x.as_slice(),
            &(0..n).map(|i| xf[i]).collect::<Vec<_>>(),
            1e-10,
            "crossover chol",
        );
        g.bench_function(BenchmarkId::new("nalgebra_dyn", n), |bch| {
            bch.iter(|| {
                black_box(&a)
                    .clone()
                    .cholesky()
                    .expect("SPD")
                    .solve(black_box(&b))
            })
        });
        g.bench_function(BenchmarkId::new("faer", n), |bch| {
            bch.iter(|| {
                black_box(&af)
                    .llt(Side::Lower)
                    .expect("SPD")
                    .solve(black_box(&bf))
            })
        });
        if n == 256 && !cpu_clock() {
            faer::set_global_parallelism(Par::rayon(2));
            g.bench_function(BenchmarkId::new("faer_par2", n), |bch| {
                bch.iter(|| {
                    black_box(&af)
                        .llt(Side::Lower)
                        .expect("SPD")
                        .solve(black_box(&bf))
                })
            });
            faer::set_global_parallelism(Par::Seq);
        }
    }
    g.finish();

    let mut g = group(c, "crossover_matmul");
    for &n in &sizes {
        let a = random(n, n, 70 + n as u64);
        let b = random(n, n, 71 + n as u64);
        let (af, bf) = (to_faer(&a), to_faer(&b));
        close(
            (&a * &b).as_slice(),
            &faer_vec(&(&af * &bf)),
            1e-12,
            "crossover matmul",
        );
        g.bench_function(BenchmarkId::new("nalgebra_dyn", n), |bch| {
            bch.iter(|| black_box(&a) * black_box(&b))
        });
        g.bench_function(BenchmarkId::new("faer", n), |bch| {
            bch.iter(|| black_box(&af) * black_box(&bf))
        });
        if n == 256 && !cpu_clock() {
            let mut out = Mat::<f64>::zeros(n, n);
            g.bench_function(BenchmarkId::new("faer_par2", n), |bch| {
                bch.iter(|| {
                    faer::linalg::matmul::matmul(
                        out.as_mut(),
                        Accum::Replace,
                        black_box(&af),
                        black_box(&bf),
                        1.0,
                        Par::rayon(2),
                    );
                    black_box(out[(0, 0)])
                })
            });
        }
    }
    g.finish();
}

/// `LINALG_BENCH_CLOCK=cpu`: time with this thread's CPU clock instead of the wall clock, so
/// that other processes on a shared machine do not inflate the figures (time the thread spends
/// descheduled is not counted). Its groups get the suffix `@cpu`; the `par2` variants, whose work
/// runs on other threads, are skipped.
fn cpu_clock() -> bool {
    static CPU: OnceLock<bool> = OnceLock::new();
    *CPU.get_or_init(|| std::env::var("LINALG_BENCH_CLOCK").is_ok_and(|v| v == "cpu"))
}

fn group<'a, M: Measurement>(c: &'a mut Criterion<M>, name: &str) -> BenchmarkGroup<'a, M> {
    let suffix = if cpu_clock() { "@cpu" } else { "" };
    c.benchmark_group(format!("{name}{suffix}"))
}

/// Elapsed CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`).
struct ThreadCpuTime(WallTime);

fn thread_cpu_now() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant the kernel knows.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

impl Measurement for ThreadCpuTime {
    type Intermediate = Duration;
    type Value = Duration;
    fn start(&self) -> Duration {
        thread_cpu_now()
    }
    fn end(&self, start: Duration) -> Duration {
        thread_cpu_now() - start
    }
    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }
    fn zero(&self) -> Duration {
        Duration::ZERO
    }
    fn to_f64(&self, v: &Duration) -> f64 {
        v.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        self.0.formatter()
    }
}

fn run<M: Measurement>(mut c: Criterion<M>) {
    ik_dls(&mut c);
    pinv_normal(&mut c);
    pinv_qr(&mut c);
    pinv_svd(&mut c);
    rank6(&mut c);
    nnls(&mut c);
    hull(&mut c);
    cube_lm(&mut c);
    crossover(&mut c);
    c.final_summary();
}

fn main() {
    // nalgebra is single-threaded: compare with faer's sequential code paths by default.
    faer::set_global_parallelism(Par::Seq);
    let c = Criterion::default().configure_from_args();
    if cpu_clock() {
        run(c.with_measurement(ThreadCpuTime(WallTime)));
    } else {
        run(c);
    }
}
