//! Property tests: the two backends agree, solutions are feasible and minimal, scaling and
//! rigid motions behave.

mod common;

use common::{grasp, space, wrench};
use friction_cone::PyramidFit;
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;
use wrench_qp::{ClarabelSolver, FrictionCone, Outcome, Problem, Tolerance};

/// 96 cases per property; `PROPTEST_CASES` overrides it for a longer hunt.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(96);
    ProptestConfig::with_cases(cases)
}

/// Whether the dedicated answer is far enough from the feasibility boundary for an
/// interior-point method to be sure of the same answer.
fn decisive(o: &Outcome) -> bool {
    match o {
        Outcome::Solved(s) => s.objective.sqrt() < 1e3,
        Outcome::Infeasible(i) => match i.certificate {
            wrench_qp::Certificate::OutsideRange { residual } => residual > 1e-6,
            wrench_qp::Certificate::Farkas { margin, .. } => margin < -1e-4,
        },
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn backends_agree_on_feasibility_and_alpha(
        (contacts, model) in grasp(),
        w in wrench(),
    ) {
        let p = Problem::from_contacts(&contacts, model, space(0.03)).unwrap();
        let d = p.solve(&w).unwrap();
        prop_assume!(decisive(&d));
        let c = ClarabelSolver::new(&p, FrictionCone::Pyramid)
            .with_tolerance(Tolerance::TIGHT)
            .solve(&w);
        // An interior-point stall is reported as an error (tested elsewhere), not compared.
        prop_assume!(c.is_ok());
        let c = c.unwrap();
        prop_assert_eq!(d.is_feasible(), c.is_feasible(), "dedicated {:?} clarabel {:?}", d, c);
        if let (Some(a), Some(b)) = (d.solution(), c.solution()) {
            // Clarabel can stop at reduced accuracy (AlmostSolved) on ill-conditioned grasps,
            // a few 1e-6 above the optimum. Its alpha is still a feasible point, and the
            // minimiser a of |alpha|^2 over a convex set satisfies |b|^2 >= |a|^2 + |b - a|^2
            // for every feasible b: so a is never worse than b, and |b - a| is bounded by
            // b's own excess, plus the 1e-6 agreement asked of two optimal answers.
            let scale = 1.0 + a.alpha.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let sq = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
            let (na, nb) = (sq(&a.alpha), sq(&b.alpha));
            // Both answers meet their constraints only to ~1e-9 relative, which moves |alpha|^2
            // by as much.
            prop_assert!(na <= nb * (1.0 + 1e-8) + 1e-12, "dedicated |a|^2 {} > clarabel {}", na, nb);
            let dist = a.alpha.iter().zip(&b.alpha).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
            let bound = (nb - na).max(0.0).sqrt() + 1e-6 * scale;
            prop_assert!(dist <= bound, "|a - b| {} > {} (|a|^2 {}, |b|^2 {})", dist, bound, na, nb);
        }
    }

    #[test]
    fn solutions_satisfy_the_constraints_to_1e_9(
        (contacts, model) in grasp(),
        w in wrench(),
    ) {
        let p = Problem::from_contacts(&contacts, model, space(0.03)).unwrap();
        if let Outcome::Solved(s) = p.solve(&w).unwrap() {
            let scale = 1.0 + s.alpha.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            prop_assert!(s.max_violation <= 1e-9 * scale, "violation {}", s.max_violation);
            prop_assert!(s.residual <= 1e-9 * scale, "residual {}", s.residual);
            // Torsion within gamma times normal force, per contact.
            for (t, f) in s.torsions.iter().zip(&s.normal_forces) {
                prop_assert!(t.abs() <= model.gamma() * f + 1e-9 * scale);
            }
        }
    }

    #[test]
    fn farkas_certificates_separate(
        (contacts, model) in grasp(),
        w in wrench(),
    ) {
        let p = Problem::from_contacts(&contacts, model, space(0.03)).unwrap();
        if let Outcome::Infeasible(i) = p.solve(&w).unwrap()
            && let wrench_qp::Certificate::Farkas { y, margin } = i.certificate
        {
            prop_assert!(margin < 0.0);
            prop_assert!((y.dot(&w) - margin).abs() < 1e-12);
            let g = p.grasp().wrench_generators();
            for j in 0..g.ncols() {
                let d: f64 = (0..6).map(|r| g[(r, j)] * y[r]).sum();
                prop_assert!(d >= -1e-7, "generator {} has y.w = {}", j, d);
            }
        }
    }

    #[test]
    fn scaling_the_wrench_scales_alpha(
        (contacts, model) in grasp(),
        w in wrench(),
        s in 0.01f64..100.0,
    ) {
        let p = Problem::from_contacts(&contacts, model, space(0.03)).unwrap();
        let a = p.solve(&w).unwrap();
        let b = p.solve(&(w * s)).unwrap();
        prop_assert_eq!(a.is_feasible(), b.is_feasible());
        if let (Some(a), Some(b)) = (a.solution(), b.solution()) {
            let scale = 1.0 + a.alpha.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (x, y) in a.alpha.iter().zip(&b.alpha) {
                prop_assert!((x * s - y).abs() <= 1e-8 * scale * s, "{} * {} vs {}", x, s, y);
            }
        }
    }

    #[test]
    fn rigid_motion_of_object_and_wrench_preserves_the_answer(
        (contacts, model) in grasp(),
        w in wrench(),
        axis in common::unit_vec(),
        angle in -3.0f64..3.0,
        t in prop::array::uniform3(-0.5f64..0.5),
    ) {
        let x = Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_scaled_axis(axis * angle),
        );
        let p = Problem::from_contacts(&contacts, model, space(0.03)).unwrap();
        let moved: Vec<_> = contacts.iter().map(|c| c.transformed(&x)).collect();
        let ws = friction_cone::WrenchSpace::new(x * nalgebra::Point3::origin(), 0.03).unwrap();
        let q = Problem::from_contacts(&moved, model, ws).unwrap();
        let r: Matrix3<f64> = x.rotation.to_rotation_matrix().into_inner();
        let f = r * Vector3::new(w[0], w[1], w[2]);
        let m = r * Vector3::new(w[3], w[4], w[5]);
        let w2 = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let a = p.solve(&w).unwrap();
        prop_assume!(decisive(&a));
        let b = q.solve(&w2).unwrap();
        prop_assert_eq!(a.is_feasible(), b.is_feasible());
        if let (Some(a), Some(b)) = (a.solution(), b.solution()) {
            prop_assert!((a.objective - b.objective).abs() <= 1e-7 * (1.0 + a.objective));
            for (fa, fb) in a.forces_O.iter().zip(&b.forces_O) {
                prop_assert!((r * fa - fb).norm() <= 1e-6 * (1.0 + fa.norm()));
            }
        }
    }

    #[test]
    fn circular_cone_is_bracketed_by_the_pyramids(
        (contacts, model) in grasp(),
        w in wrench(),
    ) {
        // inscribed pyramid  ⊂  circular cone  ⊂  circumscribed pyramid
        let ins = Problem::from_contacts(&contacts, model, space(0.03)).unwrap();
        let out = Problem::from_contacts(
            &contacts,
            model.with_fit(PyramidFit::Circumscribed),
            space(0.03),
        )
        .unwrap();
        let a = ins.solve(&w).unwrap();
        let c = out.solve(&w).unwrap();
        prop_assume!(decisive(&a) && decisive(&c));
        let circ = ClarabelSolver::new(&ins, FrictionCone::Circular)
            .with_tolerance(Tolerance::TIGHT)
            .solve(&w);
        prop_assume!(circ.is_ok());
        let circ = circ.unwrap();
        if a.is_feasible() {
            prop_assert!(circ.is_feasible(), "inscribed feasible but circular not");
        }
        if circ.is_feasible() {
            prop_assert!(c.is_feasible(), "circular feasible but circumscribed not");
        }
    }
}
