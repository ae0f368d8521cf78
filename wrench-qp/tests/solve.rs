//! Worked cases with known answers and the bad-input contract.

mod common;

use common::antipodal;
use friction_cone::{Contact, ContactModel, ModelError, WrenchSpace};
use nalgebra::{Point3, Vector3, Vector6};
use wrench_qp::{
    Certificate, ClarabelSolver, Constraint, FrictionCone, Outcome, Problem, QpError, Tolerance,
    Workspace,
};

fn e(i: usize) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    w[i] = 1.0;
    w
}

#[test]
fn force_closure_antipodal_grasp_resists_every_axis_wrench() {
    let p = antipodal(0.5, 0.1);
    assert_eq!(p.rank(), 6);
    for i in 0..6 {
        for s in [1.0, -1.0] {
            let w = e(i) * s;
            let sol = p.solve(&w).unwrap();
            let sol = sol.solution().unwrap_or_else(|| panic!("{w:?} infeasible"));
            assert!(sol.residual < 1e-12, "{}", sol.residual);
            assert!(sol.max_violation < 1e-12);
        }
    }
}

#[test]
fn gravity_needs_squeeze_of_weight_over_two_mu() {
    // Holding 0.25 kg with two fingers and mu = 0.5: each finger's friction carries half the
    // weight, so each normal force is at least (m g / 2) / mu. The inscribed pyramid's edge
    // 2 (th = 90 degrees) points exactly along +z here, so the bound is attained.
    let p = antipodal(0.5, 0.1);
    let mg = 9.81 * 0.25;
    let sol = p
        .solve(&Vector6::new(0.0, 0.0, mg, 0.0, 0.0, 0.0))
        .unwrap()
        .solution()
        .cloned()
        .unwrap();
    for fnorm in &sol.normal_forces {
        assert!(*fnorm >= mg / 2.0 / 0.5 - 1e-9, "{fnorm}");
    }
    let fz: f64 = sol.forces_O.iter().map(|f| f.z).sum();
    assert!((fz - mg).abs() < 1e-10);
    // Squeezes cancel: net x force is zero.
    let fx: f64 = sol.forces_O.iter().map(|f| f.x).sum();
    assert!(fx.abs() < 1e-10);
    // Clarabel finds the same minimum.
    let c = ClarabelSolver::new(&p, FrictionCone::Pyramid)
        .with_tolerance(Tolerance::TIGHT)
        .solve(&Vector6::new(0.0, 0.0, mg, 0.0, 0.0, 0.0))
        .unwrap();
    let c = c.solution().unwrap();
    assert!((c.objective - sol.objective).abs() < 1e-6 * sol.objective);
    for (a, b) in c.alpha.iter().zip(&sol.alpha) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
}

#[test]
fn without_torsion_a_torque_about_the_contact_axis_is_outside_the_range() {
    let p = antipodal(0.5, 0.0);
    assert_eq!(p.rank(), 5);
    match p.solve(&e(3)).unwrap() {
        Outcome::Infeasible(i) => match i.certificate {
            Certificate::OutsideRange { residual } => assert!((residual - 1.0).abs() < 1e-12),
            other => panic!("expected OutsideRange, got {other:?}"),
        },
        Outcome::Solved(s) => panic!("solved: {s:?}"),
    }
    // Clarabel proves it with a Farkas certificate pointing along the axis torque.
    match ClarabelSolver::new(&p, FrictionCone::Pyramid)
        .solve(&e(3))
        .unwrap()
    {
        Outcome::Infeasible(i) => match i.certificate {
            Certificate::Farkas { y, margin } => {
                assert!(margin < 0.0);
                assert!(y[3].abs() > 0.99, "{y:?}");
            }
            other => panic!("expected Farkas, got {other:?}"),
        },
        Outcome::Solved(s) => panic!("solved: {s:?}"),
    }
    // Torsion makes the same torque feasible, at the torsion limit pattern.
    assert!(antipodal(0.5, 0.1).solve(&e(3)).unwrap().is_feasible());
}

#[test]
fn pushing_the_fingers_apart_is_infeasible_with_a_farkas_certificate() {
    // The fingers at (+-2 cm, 0, 0) push inward; no combination pulls the object in +x...
    // but they can push it along +x (left finger pushes harder). What they cannot do is
    // produce a net force with zero normal force: a pure +z force with mu = 0.
    let p = antipodal(0.0, 0.0);
    let out = p.solve(&e(2)).unwrap();
    let inf = out
        .infeasibility()
        .expect("frictionless fingers cannot lift");
    assert!(matches!(inf.certificate, Certificate::OutsideRange { .. }));
    // A pull in x is in the range of G (the fingers act along x) but needs a negative
    // normal force from one finger.
    let contacts = [Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap()];
    let one = Problem::from_contacts(
        &contacts,
        ContactModel::new(0.3, 4, 0.0).unwrap(),
        WrenchSpace::unscaled(Point3::origin()).unwrap(),
    )
    .unwrap();
    let out = one.solve(&e(0)).unwrap();
    match out.infeasibility().unwrap().certificate {
        Certificate::Farkas { y, margin } => {
            assert!(margin < 0.0);
            // y separates: every generator has y . w >= 0.
            let gens = one.grasp().wrench_generators();
            for j in 0..gens.ncols() {
                let d: f64 = (0..6).map(|r| gens[(r, j)] * y[r]).sum();
                assert!(d >= -1e-9, "generator {j}: {d}");
            }
        }
        other => panic!("expected Farkas, got {other:?}"),
    }
}

#[test]
fn zero_wrench_gives_zero_forces_and_every_edge_active() {
    let p = antipodal(0.5, 0.1);
    let s = p.solve(&Vector6::zeros()).unwrap();
    let s = s.solution().unwrap();
    assert_eq!(s.objective, 0.0);
    assert_eq!(s.active.len(), p.constraints().1.len());
}

#[test]
fn active_set_names_the_constraints_at_their_bounds() {
    let p = antipodal(0.5, 0.1);
    let sol = p
        .solve(&Vector6::new(0.0, 0.0, 2.0, 0.0, 0.0, 0.0))
        .unwrap();
    let sol = sol.solution().unwrap();
    let (c, rows) = p.constraints();
    let a = nalgebra::DVector::from_column_slice(&sol.alpha);
    let slack = c * a;
    for (k, r) in rows.iter().enumerate() {
        let active = sol.active.contains(r);
        if slack[k] > 1e-6 {
            assert!(!active, "{r:?} has slack {}", slack[k]);
        }
    }
    assert!(
        sol.active
            .iter()
            .any(|c| matches!(c, Constraint::NonNegative { .. }))
    );
}

#[test]
fn circular_cone_lies_between_inscribed_and_circumscribed_pyramids() {
    // A sideways tangential load right at the cone's edge: feasible for the circular cone and
    // the circumscribed pyramid, infeasible for a coarse inscribed pyramid whose facet
    // cuts inside the cone there.
    let contact = [Contact::new(Point3::origin(), Vector3::z()).unwrap()];
    let mu = 0.5;
    let th = std::f64::consts::PI / 4.0; // between the k = 4 edges at 0 and 90 degrees
    let w = Vector6::new(
        mu * th.cos() * 0.999,
        mu * th.sin() * 0.999,
        1.0,
        0.0,
        0.0,
        0.0,
    );
    let space = WrenchSpace::unscaled(Point3::origin()).unwrap();
    let ins =
        Problem::from_contacts(&contact, ContactModel::new(mu, 4, 0.0).unwrap(), space).unwrap();
    let circ = ClarabelSolver::new(&ins, FrictionCone::Circular)
        .solve(&w)
        .unwrap();
    assert!(!ins.solve(&w).unwrap().is_feasible());
    let s = circ.solution().expect("inside the true cone");
    assert!((s.normal_forces[0] - 1.0).abs() < 1e-7);
    assert!(s.active.contains(&Constraint::ConeBoundary { contact: 0 }) || s.max_violation <= 0.0);
    let cir = Problem::from_contacts(
        &contact,
        ContactModel::new(mu, 4, 0.0)
            .unwrap()
            .with_fit(friction_cone::PyramidFit::Circumscribed),
        space,
    )
    .unwrap();
    assert!(cir.solve(&w).unwrap().is_feasible());
}

#[test]
fn workspace_reuse_gives_identical_results_across_problems() {
    let a = antipodal(0.5, 0.1);
    let b = antipodal(0.8, 0.0);
    let w = Vector6::new(0.1, -0.2, 1.0, 0.001, 0.002, 0.0);
    let mut ws = Workspace::new(&a);
    let r1 = a.solve_with(&w, &mut ws).unwrap();
    let r2 = b.solve_with(&w, &mut ws).unwrap();
    let r3 = a.solve_with(&w, &mut ws).unwrap();
    assert_eq!(r1, r3);
    assert_eq!(r2, b.solve(&w).unwrap());
}

#[test]
fn bad_input_is_a_typed_error() {
    let p = antipodal(0.5, 0.1);
    let nan = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        p.solve(&nan),
        Err(QpError::NonFiniteWrench { .. })
    ));
    assert!(matches!(
        ClarabelSolver::new(&p, FrictionCone::Pyramid).solve(&nan),
        Err(QpError::NonFiniteWrench { .. })
    ));
    assert!(matches!(
        p.wrench_of(&[1.0; 3]),
        Err(QpError::DimensionMismatch {
            expected: 18,
            got: 3,
            ..
        })
    ));
    assert!(matches!(
        p.max_violation(&[0.0; 19]),
        Err(QpError::DimensionMismatch { .. })
    ));
    let space = WrenchSpace::unscaled(Point3::origin()).unwrap();
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
    assert_eq!(
        Problem::from_contacts(&[], model, space).unwrap_err(),
        QpError::Model(ModelError::NoContacts)
    );
    // Model and contact errors convert and keep their message.
    let err: QpError = ContactModel::new(-0.1, 8, 0.1).unwrap_err().into();
    assert!(
        err.to_string().contains("mu must be finite and >= 0"),
        "{err}"
    );
    let err: QpError = ContactModel::new(0.5, 2, 0.1).unwrap_err().into();
    assert!(err.to_string().contains("k >= 3"), "{err}");
    let err: QpError = ContactModel::new(0.5, 8, -1.0).unwrap_err().into();
    assert!(err.to_string().contains("gamma"), "{err}");
    let err: QpError = Contact::new(Point3::origin(), Vector3::zeros())
        .unwrap_err()
        .into();
    assert!(err.to_string().contains("zero vector"), "{err}");
    let huge = [Contact::new(Point3::new(1e308, 1e308, 0.0), Vector3::z()).unwrap()];
    assert_eq!(
        Problem::from_contacts(&huge, model, space).unwrap_err(),
        QpError::NonFiniteGraspMap
    );
}

#[test]
fn wrench_of_and_max_violation_report_the_coefficients_effect() {
    let p = antipodal(0.5, 0.0);
    let mut alpha = vec![0.0; p.nvars()];
    alpha[0] = 2.0; // edge 0 of contact 0: n + mu t1 = (-1, ...) scaled by 2
    let w = p.wrench_of(&alpha).unwrap();
    assert!((w[0] + 2.0).abs() < 1e-15);
    assert_eq!(p.max_violation(&alpha).unwrap(), 0.0);
    alpha[3] = -0.25;
    assert_eq!(p.max_violation(&alpha).unwrap(), 0.25);
}

/// A proptest find: four-facet pyramids with torsion, where the least-distance problem has
/// more constraints than the null space has dimensions and NNLS must backtrack.
#[test]
fn regression_two_contacts_k4_torsion() {
    let contacts = [
        Contact::with_tangent(
            Point3::new(
                -0.000426826000792011,
                0.007737988434209423,
                0.028981741744710396,
            ),
            Vector3::new(
                0.08450948418903675,
                0.07965579482481763,
                -0.9932336590314131,
            ),
            Vector3::new(
                -0.05549704796928381,
                -0.9948759846075279,
                -0.08450948418903649,
            ),
        )
        .unwrap(),
        Contact::with_tangent(
            Point3::new(
                -0.024161580846866804,
                0.0047493625958088,
                0.017136556419358337,
            ),
            Vector3::new(
                0.8239392299164738,
                -0.3947398883820633,
                -0.40657664212884187,
            ),
            Vector3::new(
                -0.14399921336218605,
                0.5480769763050806,
                -0.8239392299164738,
            ),
        )
        .unwrap(),
    ];
    let w = Vector6::new(
        0.8995766038604024,
        -0.5610402918193773,
        0.0,
        0.6873400471231615,
        0.5424528716858474,
        0.2923057779946453,
    );
    let space = WrenchSpace::new(Point3::origin(), 0.03).unwrap();
    for fit in [
        friction_cone::PyramidFit::Inscribed,
        friction_cone::PyramidFit::Circumscribed,
    ] {
        let model = ContactModel::new(0.8968201905669216, 4, 0.019271097382101244)
            .unwrap()
            .with_fit(fit);
        let p = Problem::from_contacts(&contacts, model, space).unwrap();
        let d = p.solve(&w).unwrap();
        let c = ClarabelSolver::new(&p, FrictionCone::Pyramid)
            .with_tolerance(Tolerance::TIGHT)
            .solve(&w)
            .unwrap();
        assert_eq!(d.is_feasible(), c.is_feasible(), "{fit:?}: {d:?} vs {c:?}");
    }
}

#[test]
fn an_iteration_limit_within_clarabels_reduced_tolerances_is_flagged_not_hidden() {
    // Clarabel stops at its iteration limit with `AlmostSolved` when its looser "reduced"
    // tolerances hold: the answer is usable but not at the requested accuracy, and the
    // solution must say so. Some limit between 1 and 40 iterations lands there on this problem.
    let p = antipodal(0.5, 0.1);
    let w = Vector6::new(0.3, -0.2, 2.0, 0.01, 0.02, -0.01);
    let exact = p.solve(&w).unwrap().solution().cloned().unwrap();
    assert!(!exact.reduced_accuracy);
    let full = ClarabelSolver::new(&p, FrictionCone::Pyramid)
        .solve(&w)
        .unwrap()
        .solution()
        .cloned()
        .unwrap();
    assert!(!full.reduced_accuracy);
    let mut flagged = 0;
    for max_iter in 1..=40 {
        let limited = ClarabelSolver::new(&p, FrictionCone::Pyramid).with_tolerance(Tolerance {
            max_iter,
            ..Tolerance::DEFAULT
        });
        match limited.solve(&w) {
            Ok(Outcome::Solved(s)) if s.reduced_accuracy => {
                flagged += 1;
                // Reduced, yet near the exact minimum: not a wrong answer passed as right.
                assert!(
                    (s.objective - exact.objective).abs() < 1e-2 * exact.objective,
                    "{max_iter}: {} vs {}",
                    s.objective,
                    exact.objective
                );
            }
            Ok(Outcome::Solved(s)) => {
                assert!((s.objective - exact.objective).abs() < 1e-6 * exact.objective);
            }
            Ok(Outcome::Infeasible(i)) => panic!("{max_iter}: feasible wrench reported {i:?}"),
            Err(QpError::Numerical { reason }) => {
                assert!(reason.contains("MaxIterations"), "{max_iter}: {reason}");
            }
            Err(e) => panic!("{max_iter}: {e}"),
        }
    }
    assert!(flagged > 0, "no iteration limit gave AlmostSolved");
}
