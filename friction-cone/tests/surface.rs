//! The `Surface` trait through its analytic `Sphere`, and `SurfacePoint::to_contact`.

mod common;

use common::point;
use friction_cone::{Contact, ContactError, Sphere, Surface, SurfaceError, SurfacePoint};
use nalgebra::{Point3, Unit, Vector3};
use proptest::prelude::*;

#[test]
fn sphere_rejects_bad_parameters() {
    for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(Sphere::new(Point3::origin(), r).is_none(), "radius {r}");
    }
    assert!(Sphere::new(Point3::new(f64::NAN, 0.0, 0.0), 1.0).is_none());
    let s = Sphere::new(Point3::new(1.0, 2.0, 3.0), 0.5).unwrap();
    assert_eq!(s.centre(), Point3::new(1.0, 2.0, 3.0));
    assert_eq!(s.radius(), 0.5);
}

#[test]
fn sphere_projection_values() {
    let s = Sphere::new(Point3::new(1.0, 0.0, 0.0), 2.0).unwrap();
    // From outside and from inside, the closest point is along the ray from the centre.
    for q in [Point3::new(1.6, 0.8, 0.0), Point3::new(4.0, 4.0, 0.0)] {
        let sp = s.project(&q).unwrap();
        assert!((sp.n_out_O.into_inner() - Vector3::new(0.6, 0.8, 0.0)).norm() < 1e-15);
        assert!((sp.p_OS - Point3::new(2.2, 1.6, 0.0)).norm() < 1e-15);
    }
    // The centre is equidistant from everything: +z by convention.
    let sp = s.project(&s.centre()).unwrap();
    assert_eq!(sp.n_out_O.into_inner(), Vector3::z());
    assert_eq!(sp.p_OS, Point3::new(1.0, 0.0, 2.0));
    assert!(matches!(
        s.project(&Point3::new(0.0, f64::NAN, 0.0)),
        Err(SurfaceError::NonFiniteQuery { .. })
    ));
    assert!((s.max_distance_from(&Point3::origin()) - 3.0).abs() < 1e-15);
    assert!((s.max_distance_from(&s.centre()) - 2.0).abs() < 1e-15);
}

#[test]
fn surface_error_messages() {
    let e = SurfaceError::TooFar {
        distance: 0.3,
        limit: 0.1,
    };
    assert!(e.to_string().contains("0.3") && e.to_string().contains("0.1"));
    assert!(SurfaceError::Empty.to_string().contains("empty"));
    let e = SurfaceError::NonFiniteQuery {
        p: [f64::NAN, 0.0, 0.0],
    };
    assert!(e.to_string().contains("finite"));
}

#[test]
fn to_contact_flips_normal() {
    let sp = SurfacePoint {
        p_OS: Point3::new(0.0, 0.0, 0.05),
        n_out_O: Vector3::z_axis(),
    };
    let c = sp.to_contact().unwrap();
    assert_eq!(c.position(), sp.p_OS);
    assert_eq!(c.normal().into_inner(), -Vector3::z());
    // -z is the tangent rule's special case.
    assert_eq!(c.frame().t1().into_inner(), Vector3::new(0.0, -1.0, 0.0));
    let bad = SurfacePoint {
        p_OS: Point3::new(f64::INFINITY, 0.0, 0.0),
        n_out_O: Vector3::z_axis(),
    };
    assert!(matches!(
        bad.to_contact(),
        Err(ContactError::NonFinitePoint { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn sphere_projection_is_on_surface_and_closest(
        c in point(), r in 0.01..1.0f64, q in (-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64),
    ) {
        let s = Sphere::new(c, r).unwrap();
        let q = Point3::new(q.0, q.1, q.2);
        prop_assume!((q - c).norm() > 1e-6);
        let sp = s.project(&q).unwrap();
        prop_assert!(((sp.p_OS - c).norm() - r).abs() < 1e-14);
        prop_assert!((sp.n_out_O.norm() - 1.0).abs() < 1e-15);
        prop_assert!((sp.n_out_O.into_inner() - (sp.p_OS - c) / r).norm() < 1e-12);
        prop_assert!(((q - sp.p_OS).norm() - ((q - c).norm() - r).abs()).abs() < 1e-12);
        // Projecting a surface point returns it.
        let again = s.project(&sp.p_OS).unwrap();
        prop_assert!((again.p_OS - sp.p_OS).norm() < 1e-14);
        // The contact pushes into the sphere, towards its centre.
        let contact: Contact = sp.to_contact().unwrap();
        prop_assert!((contact.normal().into_inner() + sp.n_out_O.into_inner()).norm() < 1e-15);
        // max_distance_from is attained at the antipode of the direction to the query.
        let far = c - Unit::new_normalize(q - c).into_inner() * r;
        prop_assert!((s.max_distance_from(&q) - (q - far).norm()).abs() < 1e-12);
    }
}
