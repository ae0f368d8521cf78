//! The pyramid and circular cone models: parameters, edge geometry, rotation invariance.

mod common;

use std::f64::consts::{PI, TAU};

use common::{contact, isometry, model, rotation, split, unit_vector};
use friction_cone::{CircularCone, Contact, ContactModel, ModelError, PyramidFit};
use nalgebra::{Point3, Rotation3, Unit, Vector3};
use proptest::prelude::*;

fn edges(model: &ContactModel, c: &Contact) -> Vec<Vector3<f64>> {
    model.force_generators_O(c).collect()
}

// ---------------------------------------------------------------- parameters

#[test]
fn model_rejects_bad_parameters() {
    assert_eq!(
        ContactModel::new(-0.3, 8, 0.1),
        Err(ModelError::InvalidMu { mu: -0.3 })
    );
    assert!(matches!(
        ContactModel::new(f64::NAN, 8, 0.1),
        Err(ModelError::InvalidMu { mu }) if mu.is_nan()
    ));
    assert!(matches!(
        ContactModel::new(f64::INFINITY, 8, 0.1),
        Err(ModelError::InvalidMu { .. })
    ));
    for k in [0, 1, 2] {
        assert_eq!(
            ContactModel::new(0.5, k, 0.1),
            Err(ModelError::TooFewFacets { k })
        );
    }
    assert_eq!(
        ContactModel::new(0.5, 8, -0.01),
        Err(ModelError::InvalidGamma { gamma: -0.01 })
    );
    assert!(matches!(
        ContactModel::new(0.5, 8, f64::NAN),
        Err(ModelError::InvalidGamma { gamma }) if gamma.is_nan()
    ));
    assert!(ContactModel::new(0.5, 3, 0.0).is_ok());
    assert!(ContactModel::new(0.0, 8, 0.1).is_ok());
}

#[test]
fn model_error_messages_say_what_and_expected() {
    let msg = ContactModel::new(-0.3, 8, 0.1).unwrap_err().to_string();
    assert!(
        msg.contains("mu") && msg.contains(">= 0") && msg.contains("-0.3"),
        "{msg}"
    );
    let msg = ContactModel::new(0.5, 2, 0.1).unwrap_err().to_string();
    assert!(msg.contains("k >= 3") && msg.contains("k = 2"), "{msg}");
    let msg = ContactModel::new(0.5, 8, -1.0).unwrap_err().to_string();
    assert!(msg.contains("gamma") && msg.contains("-1"), "{msg}");
}

#[test]
fn model_accessors_and_counts() {
    let m = ContactModel::new(0.5, 8, 0.1).unwrap();
    assert_eq!((m.mu(), m.facets(), m.gamma()), (0.5, 8, 0.1));
    assert_eq!(m.fit(), PyramidFit::Inscribed);
    assert_eq!(PyramidFit::default(), PyramidFit::Inscribed);
    assert!(!m.has_normal_generator());
    assert!(m.has_torsion());
    assert_eq!(m.force_generators_per_contact(), 8);
    assert_eq!(m.columns_per_contact(), 9);
    assert_eq!(ContactModel::DEFAULT_FACETS, 8);

    let n = m.with_normal_generator(true);
    assert!(n.has_normal_generator());
    assert_eq!(n.force_generators_per_contact(), 9);
    assert_eq!(n.columns_per_contact(), 10);

    let hard = ContactModel::new(0.5, 5, 0.0).unwrap();
    assert!(!hard.has_torsion());
    assert_eq!(hard.columns_per_contact(), 5);
    assert_eq!(hard.with_normal_generator(true).columns_per_contact(), 6);
    // Switching the generator back off restores the model.
    assert_eq!(n.with_normal_generator(false), m);
}

#[test]
fn edge_mu_inscribed_and_circumscribed() {
    let m = ContactModel::new(0.5, 4, 0.0).unwrap();
    assert_eq!(m.edge_mu(), 0.5);
    let c = m.with_fit(PyramidFit::Circumscribed);
    assert_eq!(c.fit(), PyramidFit::Circumscribed);
    assert!((c.edge_mu() - 0.5 * 2f64.sqrt()).abs() < 1e-15);
    let tri = ContactModel::new(0.3, 3, 0.0)
        .unwrap()
        .with_fit(PyramidFit::Circumscribed);
    assert!((tri.edge_mu() - 0.6).abs() < 1e-15); // cos(pi/3) = 1/2
}

#[test]
fn edge_c_concrete_values() {
    let m = ContactModel::new(0.5, 4, 0.0).unwrap();
    let expect = [
        Vector3::new(0.5, 0.0, 1.0),
        Vector3::new(0.0, 0.5, 1.0),
        Vector3::new(-0.5, 0.0, 1.0),
        Vector3::new(0.0, -0.5, 1.0),
    ];
    for (j, e) in expect.iter().enumerate() {
        assert!((m.edge_C(j) - e).norm() < 1e-15, "edge {j}");
    }
    // k = 8: edge 1 at 45 degrees.
    let m8 = ContactModel::new(1.0, 8, 0.0).unwrap();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((m8.edge_C(1) - Vector3::new(h, h, 1.0)).norm() < 1e-15);
}

#[test]
fn generators_in_object_frame_for_known_contact() {
    // n = -x: Frisvad gives t1 = (0, 0, 1), t2 = (0, 1, 0).
    let c = Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap();
    let m = ContactModel::new(0.5, 4, 0.1)
        .unwrap()
        .with_normal_generator(true);
    let g = edges(&m, &c);
    assert_eq!(g.len(), 5);
    let expect = [
        Vector3::new(-1.0, 0.0, 0.5),
        Vector3::new(-1.0, 0.5, 0.0),
        Vector3::new(-1.0, 0.0, -0.5),
        Vector3::new(-1.0, -0.5, 0.0),
        Vector3::new(-1.0, 0.0, 0.0),
    ];
    for (j, (got, e)) in g.iter().zip(&expect).enumerate() {
        assert!((got - e).norm() < 1e-15, "generator {j}: {got:?} vs {e:?}");
    }
}

#[test]
fn zero_friction_edges_collapse_to_normal() {
    let c = Contact::new(Point3::origin(), Vector3::new(0.0, 0.6, 0.8)).unwrap();
    let m = ContactModel::new(0.0, 6, 0.0).unwrap();
    for e in edges(&m, &c) {
        assert!((e - c.normal().into_inner()).norm() < 1e-15);
    }
}

// ---------------------------------------------------------------- edge geometry

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn inscribed_edges_lie_on_the_cone(c in contact(), mu in 0.0..2.0f64, k in 3usize..=16) {
        let m = ContactModel::new(mu, k, 0.0).unwrap();
        let n = c.normal().into_inner();
        let e = edges(&m, &c);
        prop_assert_eq!(e.len(), k);
        for f in &e {
            let (fn_, ft) = split(f, &n);
            prop_assert!((fn_ - 1.0).abs() < 1e-14);
            prop_assert!((ft - mu).abs() < 1e-14, "|f_t| = {ft}, mu = {mu}");
            prop_assert!(m.circular().margin(&c.frame().to_contact(f)).abs() < 1e-14);
        }
        // Consecutive edges are 2 pi / k apart about n.
        for j in 0..k {
            if mu > 1e-3 {
                let (a, b) = (e[j] - n, e[(j + 1) % k] - n);
                let ang = a.cross(&b).dot(&n).atan2(a.dot(&b));
                prop_assert!((ang - TAU / k as f64).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn circumscribed_edges_outside_and_facets_tangent(
        c in contact(), mu in 0.01..2.0f64, k in 3usize..=16,
    ) {
        let m = ContactModel::new(mu, k, 0.0).unwrap().with_fit(PyramidFit::Circumscribed);
        let n = c.normal().into_inner();
        let e = edges(&m, &c);
        let half_angle_sin = mu / (1.0 + mu * mu).sqrt();
        for j in 0..k {
            let (fn_, ft) = split(&e[j], &n);
            prop_assert!((fn_ - 1.0).abs() < 1e-14);
            prop_assert!((ft - mu / (PI / k as f64).cos()).abs() < 1e-13);
            prop_assert!(ft > mu, "circumscribed edge must lie outside the cone");
            prop_assert!(m.circular().margin(&c.frame().to_contact(&e[j])) < 0.0);
            // Facet j spans edges j and j+1: its midpoint touches the cone ...
            let mid = (e[j] + e[(j + 1) % k]) / 2.0;
            let (mn, mt) = split(&mid, &n);
            prop_assert!((mn - 1.0).abs() < 1e-14);
            prop_assert!((mt - mu).abs() < 1e-13, "facet distance {mt} vs mu {mu}");
            // ... and the facet plane meets the axis at the cone's half-angle.
            let normal = e[j].cross(&e[(j + 1) % k]).normalize();
            prop_assert!((normal.dot(&n).abs() - half_angle_sin).abs() < 1e-12);
        }
    }

    #[test]
    fn circumscribed_pyramid_contains_the_cone_and_inscribed_does_not(
        c in contact(), mu in 0.05..2.0f64, k in 3usize..=12, th in 0.0..TAU,
    ) {
        let frame = c.frame();
        // A force on the true cone at azimuth th, in O.
        let f = frame.to_object(&Vector3::new(mu * th.cos(), mu * th.sin(), 1.0));
        let outer = ContactModel::new(mu, k, 0.0).unwrap().with_fit(PyramidFit::Circumscribed);
        let e = edges(&outer, &c);
        for j in 0..k {
            // f_j x f_{j+1} points to the pyramid's inside.
            let inward = e[j].cross(&e[(j + 1) % k]);
            prop_assert!(inward.dot(&f) >= -1e-12);
        }
        // The inscribed pyramid misses the cone point half-way between two edges.
        let inner = ContactModel::new(mu, k, 0.0).unwrap();
        let e = edges(&inner, &c);
        let gap = frame.to_object(&Vector3::new(mu * (PI / k as f64).cos(), mu * (PI / k as f64).sin(), 1.0));
        let inward = e[0].cross(&e[1]);
        prop_assert!(inward.dot(&gap) < 0.0);
    }

    #[test]
    fn nonnegative_combinations_of_inscribed_edges_stay_in_cone(
        c in contact(),
        mu in 0.0..2.0f64,
        k in 3usize..=12,
        coeffs in prop::collection::vec(prop_oneof![Just(0.0), 0.0..10.0f64], 12),
    ) {
        let m = ContactModel::new(mu, k, 0.0).unwrap();
        let n = c.normal().into_inner();
        let f: Vector3<f64> = edges(&m, &c).iter().zip(&coeffs).map(|(e, a)| e * *a).sum();
        let (fn_, ft) = split(&f, &n);
        let total: f64 = coeffs[..k].iter().sum();
        // Unit normal component per edge: the coefficient sum is the normal force.
        prop_assert!((fn_ - total).abs() < 1e-12 * (1.0 + total));
        prop_assert!(ft <= mu * fn_ + 1e-12 * (1.0 + total), "|f_t| = {ft} > mu f_n = {}", mu * fn_);
        prop_assert!(m.circular().contains(&c.frame().to_contact(&f), 0.0, 1e-12 * (1.0 + total)));
    }

    // ------------------------------------------------------------ rotation invariance

    #[test]
    fn transformed_contact_edges_rotate_exactly(c in contact(), m in model(), X in isometry()) {
        let moved = c.transformed(&X);
        let (a, b) = (edges(&m, &c), edges(&m, &moved));
        prop_assert_eq!(a.len(), b.len());
        for (ea, eb) in a.iter().zip(&b) {
            prop_assert!((X.rotation * ea - eb).norm() < 1e-13);
        }
    }

    #[test]
    fn default_rule_rotated_contact_has_same_cone(
        p in common::point(), n in unit_vector(), R in rotation(), mu in 0.05..1.5f64, k in 3usize..=12,
    ) {
        let m = ContactModel::new(mu, k, 0.0).unwrap();
        let c = Contact::new(p, n.into_inner()).unwrap();
        let r = Contact::new(R * p, (R * n).into_inner()).unwrap();
        let nr = r.normal().into_inner();
        let (a, b) = (edges(&m, &c), edges(&m, &r));
        for e in &b {
            let (fn_, ft) = split(e, &nr);
            prop_assert!((fn_ - 1.0).abs() < 1e-13);
            prop_assert!((ft - mu).abs() < 1e-13);
        }
        // The new edge set is the rotated one turned about the new normal by one angle psi.
        let (u, v) = (R * c.frame().t1().into_inner(), r.frame().t1().into_inner());
        let psi = u.cross(&v).dot(&nr).atan2(u.dot(&v));
        let spin = Rotation3::from_axis_angle(&Unit::new_unchecked(nr), psi);
        for (ea, eb) in a.iter().zip(&b) {
            prop_assert!((spin * (R * ea) - eb).norm() < 1e-12);
        }
    }

    // ------------------------------------------------------------ circular cone

    #[test]
    fn margin_agrees_with_soc_map(
        mu in 0.0..2.0f64, gamma in 0.0..0.2f64,
        f in (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64),
    ) {
        let cone = CircularCone::new(mu, gamma).unwrap();
        let f_C = Vector3::new(f.0, f.1, f.2);
        let s = cone.soc_map() * f_C;
        prop_assert!((s[0] - mu * f.2).abs() < 1e-15);
        prop_assert_eq!((s[1], s[2]), (f.0, f.1));
        prop_assert!((cone.margin(&f_C) - (s[0] - s.rows(1, 2).norm())).abs() < 1e-14);
        let inside = f.2 >= 0.0 && cone.margin(&f_C) >= 0.0;
        prop_assert_eq!(cone.contains(&f_C, 0.0, 0.0), inside);
    }
}

#[test]
fn circular_cone_parameters_and_errors() {
    let c = CircularCone::new(0.5, 0.1).unwrap();
    assert_eq!((c.mu(), c.gamma()), (0.5, 0.1));
    assert_eq!(
        CircularCone::new(-1.0, 0.1),
        Err(ModelError::InvalidMu { mu: -1.0 })
    );
    assert!(matches!(
        CircularCone::new(f64::NAN, 0.1),
        Err(ModelError::InvalidMu { .. })
    ));
    assert_eq!(
        CircularCone::new(0.5, -0.1),
        Err(ModelError::InvalidGamma { gamma: -0.1 })
    );
    assert!(matches!(
        CircularCone::new(0.5, f64::INFINITY),
        Err(ModelError::InvalidGamma { .. })
    ));
    let m = ContactModel::new(0.7, 6, 0.05)
        .unwrap()
        .with_fit(PyramidFit::Circumscribed);
    // The true cone keeps the true mu, not the circumscribed edge mu.
    assert_eq!(m.circular(), CircularCone::new(0.7, 0.05).unwrap());
}

#[test]
fn circular_cone_soc_map_margin_contains_values() {
    let c = CircularCone::new(0.5, 0.1).unwrap();
    let s = c.soc_map() * Vector3::new(0.3, 0.4, 2.0);
    assert_eq!(s, Vector3::new(1.0, 0.3, 0.4));
    assert!((c.margin(&Vector3::new(0.3, 0.4, 2.0)) - 0.5).abs() < 1e-15);
    assert!((c.margin(&Vector3::new(0.6, 0.8, 1.0)) + 0.5).abs() < 1e-15);

    let f = Vector3::new(0.3, 0.4, 2.0);
    assert!(c.contains(&f, 0.2, 0.0)); // |tau| = gamma f_n exactly
    assert!(c.contains(&f, -0.2, 0.0));
    assert!(!c.contains(&f, 0.2001, 0.0));
    assert!(c.contains(&f, 0.2001, 1e-3)); // tolerance is slack
    // On the friction boundary.
    assert!(c.contains(&Vector3::new(0.6, 0.8, 2.0), 0.0, 0.0));
    assert!(!c.contains(&Vector3::new(0.6, 0.8, 1.99), 0.0, 0.0));
    // Pulling is never allowed, even with mu = 0 and no tangential force.
    assert!(!c.contains(&Vector3::new(0.0, 0.0, -1e-3), 0.0, 0.0));
    assert!(c.contains(&Vector3::new(0.0, 0.0, -1e-3), 0.0, 1e-2));
    let frictionless = CircularCone::new(0.0, 0.0).unwrap();
    assert!(frictionless.contains(&Vector3::new(0.0, 0.0, 3.0), 0.0, 0.0));
    assert!(!frictionless.contains(&Vector3::new(1e-6, 0.0, 3.0), 0.0, 0.0));
    assert!(!frictionless.contains(&Vector3::new(0.0, 0.0, 3.0), 1e-6, 0.0));
    assert!(!c.contains(&Vector3::new(f64::NAN, 0.0, 1.0), 0.0, 1.0));
}
