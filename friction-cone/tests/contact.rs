//! Contact validation, the tangent rule and rigid motions of contacts.

mod common;

use common::{assert_right_handed, isometry, point, unit_vector};
use friction_cone::{Contact, ContactError, ContactFrame, UNIT_NORMAL_TOLERANCE};
use nalgebra::{Matrix3, Point3, Unit, Vector3};
use proptest::prelude::*;

fn frame(n: Vector3<f64>) -> ContactFrame {
    ContactFrame::from_normal(Unit::new_normalize(n))
}

/// A unit normal at azimuth `phi` with `n_z = -1 + eps` (the tangential part fills the rest).
fn near_south(eps: f64, phi: f64) -> Vector3<f64> {
    let z = -1.0 + eps;
    let s = (1.0 - z * z).sqrt();
    Vector3::new(s * phi.cos(), s * phi.sin(), z)
}

// ---------------------------------------------------------------- validation

#[test]
fn rejects_non_finite_normals() {
    let p = Point3::origin();
    for n in [
        Vector3::new(f64::NAN, 0.0, 1.0),
        Vector3::new(0.0, f64::INFINITY, 0.0),
        Vector3::new(0.0, 0.0, f64::NEG_INFINITY),
    ] {
        match Contact::new(p, n) {
            Err(ContactError::NonFiniteNormal { n: got }) => {
                assert!(got.iter().any(|v| !v.is_finite()))
            }
            other => panic!("expected NonFiniteNormal, got {other:?}"),
        }
    }
}

#[test]
fn rejects_zero_normal() {
    assert_eq!(
        Contact::new(Point3::origin(), Vector3::zeros()),
        Err(ContactError::ZeroNormal)
    );
}

#[test]
fn rejects_non_unit_normal_and_says_its_length() {
    let err = Contact::new(Point3::origin(), Vector3::new(0.0, 1.01, 0.0)).unwrap_err();
    match err {
        ContactError::NonUnitNormal { norm } => assert!((norm - 1.01).abs() < 1e-15),
        other => panic!("expected NonUnitNormal, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("1.01"), "{msg}");
    assert!(msg.contains("unit"), "{msg}");
    // Just outside the tolerance on both sides.
    for len in [
        1.0 + 2.0 * UNIT_NORMAL_TOLERANCE,
        1.0 - 2.0 * UNIT_NORMAL_TOLERANCE,
    ] {
        assert!(matches!(
            Contact::new(Point3::origin(), Vector3::new(len, 0.0, 0.0)),
            Err(ContactError::NonUnitNormal { .. })
        ));
    }
    assert!(
        Contact::new(Point3::origin(), Vector3::new(0.5, 0.0, 0.0)).is_err(),
        "half-length normal must be rejected, not renormalised"
    );
}

#[test]
fn accepts_nearly_unit_normal_and_renormalises() {
    for len in [1.0 + 1e-7, 1.0 - 1e-7] {
        let raw = Vector3::new(0.6, 0.0, 0.8) * len;
        let c = Contact::new(Point3::origin(), raw).unwrap();
        assert!((c.normal().norm() - 1.0).abs() < 1e-15);
        assert!((c.normal().into_inner() - Vector3::new(0.6, 0.0, 0.8)).norm() < 1e-15);
        let f = c.frame();
        assert_right_handed(
            &f.t1().into_inner(),
            &f.t2().into_inner(),
            &f.normal().into_inner(),
            1e-15,
        );
    }
}

#[test]
fn rejects_non_finite_point() {
    let err = Contact::new(Point3::new(0.0, f64::NAN, 0.0), Vector3::z()).unwrap_err();
    assert!(matches!(err, ContactError::NonFinitePoint { p } if p[1].is_nan()));
    assert!(err.to_string().contains("finite"));
    assert!(matches!(
        Contact::new(Point3::new(f64::INFINITY, 0.0, 0.0), Vector3::z()),
        Err(ContactError::NonFinitePoint { .. })
    ));
}

#[test]
fn from_outward_flips_the_normal() {
    let p = Point3::new(0.01, 0.02, 0.03);
    let c = Contact::from_outward(p, Vector3::new(0.0, 0.0, 1.0)).unwrap();
    assert_eq!(c.normal().into_inner(), Vector3::new(0.0, 0.0, -1.0));
    assert_eq!(c.position(), p);
    assert_eq!(c, Contact::new(p, -Vector3::z()).unwrap());
    assert_eq!(
        Contact::from_outward(p, Vector3::new(0.0, 2.0, 0.0)),
        Err(ContactError::NonUnitNormal { norm: 2.0 })
    );
}

#[test]
fn with_tangent_projects_and_normalises() {
    let c = Contact::with_tangent(
        Point3::origin(),
        Vector3::z(),
        Vector3::new(3.0, 4.0, 7.0), // z part removed, then normalised
    )
    .unwrap();
    let f = c.frame();
    assert!((f.t1().into_inner() - Vector3::new(0.6, 0.8, 0.0)).norm() < 1e-15);
    assert!((f.t2().into_inner() - Vector3::new(-0.8, 0.6, 0.0)).norm() < 1e-15);
    assert_eq!(f.normal().into_inner(), Vector3::z());
}

#[test]
fn with_tangent_rejects_degenerate_tangents() {
    let p = Point3::origin();
    let n = Vector3::new(0.0, 1.0, 0.0);
    for t in [
        Vector3::new(0.0, 2.0, 0.0),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::zeros(),
        Vector3::new(f64::NAN, 0.0, 1.0),
        Vector3::new(f64::INFINITY, 0.0, 0.0),
        Vector3::new(1e-12, 1.0, 0.0),
    ] {
        assert!(
            matches!(
                Contact::with_tangent(p, n, t),
                Err(ContactError::DegenerateTangent { .. })
            ),
            "tangent {t:?} should be rejected"
        );
    }
    // The normal is still checked first.
    assert_eq!(
        Contact::with_tangent(p, Vector3::zeros(), Vector3::x()),
        Err(ContactError::ZeroNormal)
    );
    assert!(matches!(
        Contact::with_tangent(Point3::new(f64::NAN, 0.0, 0.0), n, Vector3::x()),
        Err(ContactError::NonFinitePoint { .. })
    ));
}

// ---------------------------------------------------------------- the tangent rule

#[test]
fn tangent_rule_is_identity_at_plus_z() {
    let f = frame(Vector3::z());
    assert_eq!(f.rotation().into_inner(), Matrix3::identity());
    assert_eq!(f.t1().into_inner(), Vector3::x());
    assert_eq!(f.t2().into_inner(), Vector3::y());
}

#[test]
fn tangent_rule_concrete_values() {
    // Frisvad: t1 = (1 - nx^2 a, -nx ny a, -nx), t2 = (-nx ny a, 1 - ny^2 a, -ny), a = 1/(1+nz).
    let cases = [
        (
            Vector3::new(0.6, 0.0, 0.8),
            Vector3::new(0.8, 0.0, -0.6),
            Vector3::new(0.0, 1.0, 0.0),
        ),
        (
            Vector3::new(0.0, 0.6, 0.8),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 0.8, -0.6),
        ),
        (
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(0.0, 1.0, 0.0),
        ),
        (
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, 1.0, 0.0),
        ),
    ];
    for (n, t1, t2) in cases {
        let f = frame(n);
        assert!(
            (f.t1().into_inner() - t1).norm() < 1e-15,
            "t1 for n = {n:?}"
        );
        assert!(
            (f.t2().into_inner() - t2).norm() < 1e-15,
            "t2 for n = {n:?}"
        );
        assert_eq!(f.normal().into_inner(), n);
    }
}

#[test]
fn tangent_rule_at_exact_south_pole() {
    let f = frame(-Vector3::z());
    assert_eq!(f.t1().into_inner(), Vector3::new(0.0, -1.0, 0.0));
    assert_eq!(f.t2().into_inner(), Vector3::new(-1.0, 0.0, 0.0));
    assert_right_handed(
        &f.t1().into_inner(),
        &f.t2().into_inner(),
        &f.normal().into_inner(),
        0.0 + 1e-16,
    );
    assert!((f.rotation().matrix().determinant() - 1.0).abs() < 1e-15);
}

#[test]
fn tangent_rule_is_orthonormal_near_south_pole() {
    for eps in [1e-13, 1e-12, 2e-12, 1e-10, 1e-8, 1e-6] {
        for k in 0..16 {
            let phi = std::f64::consts::TAU * k as f64 / 16.0 + 0.1;
            let n = near_south(eps, phi);
            // Also through Contact::new, which renormalises.
            let c = Contact::new(Point3::origin(), n).unwrap();
            for f in [frame(n), c.frame()] {
                assert_right_handed(
                    &f.t1().into_inner(),
                    &f.t2().into_inner(),
                    &f.normal().into_inner(),
                    2e-15,
                );
                let r = f.rotation().into_inner();
                assert!((r.transpose() * r - Matrix3::identity()).norm() < 2e-15);
                assert!((r.determinant() - 1.0).abs() < 2e-15);
            }
        }
    }
}

#[test]
fn south_pole_fallback_matches_the_limit_along_its_meridian() {
    // Approaching -z along azimuth pi/4 Frisvad's t1 tends to (0, -1, 0), the fallback, so the
    // rule is continuous across the 1e-12 switch there.
    let phi = std::f64::consts::FRAC_PI_4;
    let inside = frame(near_south(5e-13, phi)).t1();
    let outside = frame(near_south(4e-12, phi)).t1();
    assert!((inside.into_inner() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-5);
    assert!((outside.into_inner() - inside.into_inner()).norm() < 1e-5);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn tangent_rule_orthonormal_right_handed(n in unit_vector()) {
        let f = ContactFrame::from_normal(n);
        assert_right_handed(&f.t1().into_inner(), &f.t2().into_inner(), &n.into_inner(), 1e-14);
        prop_assert_eq!(f.normal(), n);
        prop_assert!((f.rotation().matrix().determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn tangent_rule_matches_frisvad_formula(n in unit_vector()) {
        prop_assume!(n.z > -1.0 + 1e-3);
        let a = 1.0 / (1.0 + n.z);
        let b = -n.x * n.y * a;
        let t1 = Vector3::new(1.0 - n.x * n.x * a, b, -n.x);
        let t2 = Vector3::new(b, 1.0 - n.y * n.y * a, -n.y);
        let f = ContactFrame::from_normal(n);
        prop_assert!((f.t1().into_inner() - t1).norm() < 1e-12);
        prop_assert!((f.t2().into_inner() - t2).norm() < 1e-12);
    }

    #[test]
    fn tangent_rule_is_continuous_away_from_south_pole(
        n in unit_vector(),
        d in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
    ) {
        prop_assume!(n.z > -0.9);
        let h = 1e-7;
        let m = Unit::new_normalize(n.into_inner() + Vector3::new(d.0, d.1, d.2) * h);
        let (f, g) = (ContactFrame::from_normal(n), ContactFrame::from_normal(m));
        // |dt1/dn| <= ~2 (1 - z) / (1 + z) < 40 for z > -0.9.
        prop_assert!((f.t1().into_inner() - g.t1().into_inner()).norm() < 100.0 * h);
        prop_assert!((f.t2().into_inner() - g.t2().into_inner()).norm() < 100.0 * h);
    }

    #[test]
    fn frame_round_trips_vectors(n in unit_vector(), v in (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64)) {
        let f = ContactFrame::from_normal(n);
        let v_O = Vector3::new(v.0, v.1, v.2);
        let v_C = f.to_contact(&v_O);
        prop_assert!((f.to_object(&v_C) - v_O).norm() < 1e-14);
        prop_assert!((v_C.z - v_O.dot(&n)).abs() < 1e-14);
        prop_assert!((v_C.x - v_O.dot(&f.t1())).abs() < 1e-14);
        prop_assert!((f.to_object(&Vector3::z()) - n.into_inner()).norm() < 1e-15);
        prop_assert_eq!(f.rotation().matrix().column(0).into_owned(), f.t1().into_inner());
    }

    #[test]
    fn transformed_carries_point_normal_and_tangent(
        p in point(), n in unit_vector(), X in isometry(),
    ) {
        let c = Contact::new(p, n.into_inner()).unwrap();
        let moved = c.transformed(&X);
        prop_assert!((moved.position() - X * p).norm() < 1e-15);
        prop_assert!((moved.normal().into_inner() - X.rotation * n.into_inner()).norm() < 1e-15);
        let (f, g) = (c.frame(), moved.frame());
        prop_assert!((g.t1().into_inner() - X.rotation * f.t1().into_inner()).norm() < 1e-14);
        prop_assert!((g.t2().into_inner() - X.rotation * f.t2().into_inner()).norm() < 1e-14);
        let r = g.rotation().into_inner() - X.rotation.to_rotation_matrix().into_inner() * f.rotation().into_inner();
        prop_assert!(r.norm() < 1e-14);
    }

    #[test]
    fn with_tangent_of_default_tangent_is_same_contact(p in point(), n in unit_vector()) {
        let c = Contact::new(p, n.into_inner()).unwrap();
        let d = Contact::with_tangent(p, n.into_inner(), c.frame().t1().into_inner()).unwrap();
        prop_assert!((c.frame().rotation().into_inner() - d.frame().rotation().into_inner()).norm() < 1e-15);
    }
}
