//! Force closure (a), (b), (c) and minimum friction: analytic cases, agreement, errors.

mod common;

use common::{sphere_antipodal, sphere_grasp};
use friction_cone::{Contact, ContactModel, WrenchSpace};
use grasp_metrics::{
    ContactGrasp, EpsilonStatus, MetricError, SpanCertificate, epsilon_l1, force_closure_line,
    force_closure_qp, force_closure_span, line_test_contacts, min_friction, min_friction_contacts,
};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

fn box_grasp(h: f64, off: [f64; 2], mu: f64, gamma: f64) -> ContactGrasp {
    // Opposite faces x = +-h of a box, the second contact shifted by `off` in (y, z).
    let contacts = [
        Contact::new(Point3::new(h, 0.0, 0.0), -Vector3::x()).unwrap(),
        Contact::new(Point3::new(-h, off[0], off[1]), Vector3::x()).unwrap(),
    ];
    ContactGrasp::new(
        &contacts,
        ContactModel::new(mu, 8, gamma).unwrap(),
        WrenchSpace::new(Point3::origin(), 0.05).unwrap(),
    )
    .unwrap()
}

#[test]
fn antipodal_sphere_is_in_closure_iff_mu_positive() {
    for mu in [0.0, 0.1, 0.5] {
        let g = sphere_antipodal(0.03, mu, 8, 0.1 * 0.03);
        let a = force_closure_line(&g).unwrap();
        assert_eq!(a.closure, mu > 0.0, "mu = {mu}");
        assert_eq!(a.angles, [0.0, 0.0]);
        assert!((a.margin - mu.atan()).abs() < 1e-15);
        assert_eq!(min_friction(&g).unwrap().mu_min, 0.0);
        let b = force_closure_span(&g, SpanCertificate::Lp).unwrap();
        let c = force_closure_qp(&g).unwrap();
        assert_eq!(b.closure, mu > 0.0, "(b), mu = {mu}");
        assert_eq!(c.closure, mu > 0.0, "(c), mu = {mu}");
        if mu == 0.0 {
            // Frictionless: no tangential force at all, so e.g. +-f_y fail.
            assert!(c.infeasible.contains(&(1, 1.0)) && c.infeasible.contains(&(1, -1.0)));
        }
    }
}

#[test]
fn offset_box_grasp_needs_the_closed_form_friction() {
    // Second contact 3 cm off-axis across a 4 cm box: the line leans atan(3/4) = 36.87 degrees.
    let g = box_grasp(0.02, [0.03, 0.0], 0.8, 0.01);
    let mf = min_friction(&g).unwrap();
    assert!((mf.mu_min - 0.75).abs() < 1e-12, "{}", mf.mu_min);
    assert!((mf.angles[0] - 0.75f64.atan()).abs() < 1e-12);
    assert!(force_closure_line(&g).unwrap().closure);
    let g = box_grasp(0.02, [0.03, 0.0], 0.7, 0.01);
    assert!(!force_closure_line(&g).unwrap().closure);
    // Exactly at mu_min the line is on the cone, not strictly inside.
    let a = Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap();
    let b = Contact::new(Point3::new(-0.02, 0.04, 0.0), Vector3::x()).unwrap();
    assert!((min_friction_contacts(&a, &b).unwrap().mu_min - 1.0).abs() < 1e-15);
    assert!(line_test_contacts(&a, &b, 1.0 + 1e-9).unwrap().closure);
    assert!(!line_test_contacts(&a, &b, 1.0 - 1e-9).unwrap().closure);
}

#[test]
fn normal_pointing_away_needs_infinite_friction() {
    let a = Contact::new(Point3::new(0.02, 0.0, 0.0), Vector3::x()).unwrap();
    let b = Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x()).unwrap();
    assert_eq!(min_friction_contacts(&a, &b).unwrap().mu_min, f64::INFINITY);
    assert!(!line_test_contacts(&a, &b, 100.0).unwrap().closure);
}

#[test]
fn point_contacts_are_degenerate_for_two_fingers() {
    // gamma = 0: no torque about the contact line, rank 5, whatever mu.
    let g = sphere_antipodal(0.03, 0.8, 8, 0.0);
    assert!(force_closure_line(&g).unwrap().closure);
    let b = force_closure_span(&g, SpanCertificate::Qp).unwrap();
    assert_eq!((b.closure, b.rank), (false, 5));
    assert!(!force_closure_qp(&g).unwrap().closure);
    assert_eq!(epsilon_l1(&g).unwrap().status, EpsilonStatus::Degenerate);
}

/// Contacts at x = +-2 cm whose inward normals lean by `a` in y (first) and z (second): skew
/// normal lines, so torsion can balance the torque of an internal force off the contact line.
fn skew_grasp(a: [f64; 4], mu: f64, gamma: f64) -> ContactGrasp {
    let contacts = [
        Contact::new(
            Point3::new(0.02, 0.0, 0.0),
            Vector3::new(-1.0, a[0], a[1]).normalize(),
        )
        .unwrap(),
        Contact::new(
            Point3::new(-0.02, 0.0, 0.0),
            Vector3::new(1.0, a[2], a[3]).normalize(),
        )
        .unwrap(),
    ];
    ContactGrasp::new(
        &contacts,
        ContactModel::new(mu, 8, gamma).unwrap(),
        WrenchSpace::new(Point3::origin(), 0.03).unwrap(),
    )
    .unwrap()
}

#[test]
fn large_torsion_makes_the_general_test_pass_where_the_line_test_fails() {
    // The line leans atan(0.55) = 28.8 deg from both normals, outside the 26.6 deg cone. An
    // internal force tilted off the line by s = a / 2 along (0, 1, -1) leans only
    // atan(0.3625) = 19.9 deg from both, but its torque about the centre needs torsion.
    for (gamma, line, span) in [(0.1 * 0.03, false, false), (2.0 * 0.03, false, true)] {
        let g = skew_grasp([0.55, 0.0, 0.0, 0.55], 0.5, gamma);
        assert_eq!(
            force_closure_line(&g).unwrap().closure,
            line,
            "gamma {gamma}"
        );
        assert_eq!(
            force_closure_span(&g, SpanCertificate::Lp).unwrap().closure,
            span,
            "gamma {gamma}"
        );
        assert_eq!(force_closure_qp(&g).unwrap().closure, span, "gamma {gamma}");
        assert_eq!(
            epsilon_l1(&g).unwrap().status == EpsilonStatus::ForceClosure,
            span
        );
    }
    // When the normals and the line are coplanar (every sphere grasp), torsion cannot help:
    // contacts 120 degrees apart lean 30 degrees from the chord.
    let d2 = Vector3::new(-0.5, 0.75f64.sqrt(), 0.0);
    for (mu, line) in [(0.5, false), (0.7, true)] {
        let g = sphere_grasp(0.03, Vector3::x(), d2, mu, 8, 2.0 * 0.03);
        assert_eq!(force_closure_line(&g).unwrap().closure, line);
        assert_eq!(
            force_closure_span(&g, SpanCertificate::Lp).unwrap().closure,
            line
        );
    }
}

#[test]
fn inscribed_pyramid_is_stricter_than_the_circular_line_test() {
    // k = 4 inscribed pyramid: the line lies between the pyramid and the circular cone when it
    // leans towards a pyramid facet's middle (45 degrees between edges).
    let mu: f64 = 0.5;
    // Tilt the chord by 0.9 atan(mu) (inside the cone) but outside the 4-pyramid, whose facet
    // reaches only mu cos(45 deg) in that direction.
    let lean = 0.9 * mu.atan();
    let a = Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap();
    // With n = -x the tangent rule gives t1 = z, t2 = n x t1 = y: facet middles at 45 degrees.
    let off = 0.04 * lean.tan() / 2f64.sqrt();
    let b = Contact::new(Point3::new(-0.02, off, off), Vector3::x()).unwrap();
    let g = ContactGrasp::new(
        &[a, b],
        ContactModel::new(mu, 4, 0.001).unwrap(),
        WrenchSpace::new(Point3::origin(), 0.03).unwrap(),
    )
    .unwrap();
    assert!(force_closure_line(&g).unwrap().closure);
    assert!(!force_closure_span(&g, SpanCertificate::Lp).unwrap().closure);
    assert!(!force_closure_span(&g, SpanCertificate::Qp).unwrap().closure);
}

#[test]
fn disagreement_counts_on_random_skew_grasps() {
    // Counted for the crate README: where (a) and (b) disagree on random grasps with skew normals.
    let mut rng = 12345u64;
    let mut next = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 1.4 - 0.7
    };
    let mut counts = Vec::new();
    for gamma_over_rho in [0.01, 0.1, 1.0] {
        let (mut a_not_b, mut b_not_a, mut both) = (0, 0, 0);
        for _ in 0..300 {
            let a = [next(), next(), next(), next()];
            let g = skew_grasp(a, 0.5, gamma_over_rho * 0.03);
            let line = force_closure_line(&g).unwrap().closure;
            let span = force_closure_span(&g, SpanCertificate::Qp).unwrap().closure;
            match (line, span) {
                (true, false) => a_not_b += 1,
                (false, true) => b_not_a += 1,
                (true, true) => both += 1,
                _ => {}
            }
        }
        eprintln!(
            "gamma/rho = {gamma_over_rho}: both {both}, line only {a_not_b}, span only {b_not_a}"
        );
        counts.push((both, a_not_b, b_not_a));
    }
    // Small torsion: the inscribed pyramid makes (b) the stricter test.
    assert!(counts[0].1 > 0 && counts[0].0 > 10);
    // Large torsion: (b) accepts grasps the line test rejects, more of them as gamma grows.
    assert!(counts[2].2 > counts[0].2 && counts[2].2 > 0, "{counts:?}");
}

#[test]
fn qp_and_lp_certificates_agree_and_lp_margin_dominates() {
    let d2 = Vector3::new(-1.0, 0.2, 0.1);
    let g = sphere_grasp(0.03, Vector3::x(), d2, 0.6, 8, 0.003);
    let lp = force_closure_span(&g, SpanCertificate::Lp).unwrap();
    let qp = force_closure_span(&g, SpanCertificate::Qp).unwrap();
    assert!(lp.closure && qp.closure);
    assert!(
        qp.margin > 0.0 && qp.margin <= lp.margin + 1e-9,
        "{qp:?} {lp:?}"
    );
    assert!(lp.margin <= 1.0);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
    let space = WrenchSpace::new(Point3::origin(), 0.03).unwrap();
    let p = Point3::new(0.01, 0.0, 0.0);
    let cases = [
        (Point3::new(f64::NAN, 0.0, 0.0), Vector3::x()),
        (p, Vector3::new(f64::NAN, 0.0, 0.0)),
        (p, Vector3::new(0.0, 0.0, 0.0)),
        (p, Vector3::new(1.1, 0.0, 0.0)),
    ];
    for bad in cases {
        let r = ContactGrasp::from_points(&[(Point3::origin(), Vector3::x()), bad], model, space);
        assert!(
            matches!(r, Err(MetricError::Contact { index: 1, .. })),
            "{bad:?}: {r:?}"
        );
    }
    let c = Contact::new(p, -Vector3::x()).unwrap();
    let c2 = Contact::new(p + Vector3::new(1e-10, 0.0, 0.0), Vector3::x()).unwrap();
    let e = ContactGrasp::new(&[c, c2], model, space).unwrap_err();
    assert!(matches!(
        e,
        MetricError::CoincidentContacts {
            first: 0,
            second: 1,
            ..
        }
    ));
    assert!(e.to_string().contains("coincide"));
    assert!(matches!(
        line_test_contacts(&c, &c2, 0.5),
        Err(MetricError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        line_test_contacts(&c, &c, -0.5),
        Err(MetricError::Model(_))
    ));
    assert!(matches!(
        ContactGrasp::new(&[], model, space),
        Err(MetricError::NoContacts)
    ));
    let one = ContactGrasp::new(&[c], model, space).unwrap();
    assert!(matches!(
        force_closure_line(&one),
        Err(MetricError::NeedsTwoContacts { got: 1 })
    ));
    assert!(matches!(
        min_friction(&one),
        Err(MetricError::NeedsTwoContacts { got: 1 })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn line_test_holds_iff_mu_exceeds_the_closed_form(
        y in -0.03f64..0.03, z in -0.03f64..0.03, ny in -0.5f64..0.5, mu in 0.0f64..1.5,
    ) {
        let a = Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap();
        let n = Vector3::new(1.0, ny, 0.0).normalize();
        let b = Contact::new(Point3::new(-0.02, y, z), n).unwrap();
        let mf = min_friction_contacts(&a, &b).unwrap();
        let t = line_test_contacts(&a, &b, mu).unwrap();
        prop_assume!((mu - mf.mu_min).abs() > 1e-12);
        prop_assert_eq!(t.closure, mu > mf.mu_min);
    }

    #[test]
    fn course_qp_agrees_with_the_general_test(
        dy in -0.8f64..0.8, dz in -0.8f64..0.8, mu in 0.1f64..1.0, g in 0.01f64..1.0,
    ) {
        let grasp = sphere_grasp(0.03, Vector3::x(), Vector3::new(-1.0, dy, dz), mu, 8, g * 0.03);
        let lp = force_closure_span(&grasp, SpanCertificate::Lp).unwrap();
        prop_assume!(lp.margin > 1e-4 || lp.margin == 0.0);
        prop_assert_eq!(force_closure_qp(&grasp).unwrap().closure, lp.closure);
        prop_assert_eq!(force_closure_span(&grasp, SpanCertificate::Qp).unwrap().closure, lp.closure);
    }
}
