//! With the `serde` feature, stored values round-trip and invalid ones are rejected on load.
#![cfg(feature = "serde")]

use friction_cone::{CircularCone, Contact, ContactModel, PyramidFit, WrenchSpace};
use nalgebra::{Point3, Vector3};

#[test]
fn valid_values_round_trip() {
    let c = Contact::with_tangent(
        Point3::new(0.01, 0.02, 0.03),
        Vector3::new(0.0, 0.6, 0.8),
        Vector3::x(),
    )
    .unwrap();
    let back: Contact = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back.position(), c.position());
    assert!((back.normal().into_inner() - c.normal().into_inner()).norm() < 1e-15);
    assert!((back.frame().t1().into_inner() - c.frame().t1().into_inner()).norm() < 1e-15);

    let m = ContactModel::new(0.4, 6, 0.05)
        .unwrap()
        .with_fit(PyramidFit::Circumscribed)
        .with_normal_generator(true);
    let back: ContactModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back, m);
    let cone = m.circular();
    let back: CircularCone = serde_json::from_str(&serde_json::to_string(&cone).unwrap()).unwrap();
    assert_eq!(back, cone);
    let ws = WrenchSpace::new(Point3::new(0.0, 0.0, 0.01), 0.05).unwrap();
    let back: WrenchSpace = serde_json::from_str(&serde_json::to_string(&ws).unwrap()).unwrap();
    assert_eq!(back, ws);
}

#[test]
fn invalid_values_are_rejected_on_load() {
    let bad_normal = r#"{"p_OP":[0.0,0.0,0.0],"n_O":[2.0,0.0,0.0],"t1_O":[0.0,1.0,0.0]}"#;
    let err = serde_json::from_str::<Contact>(bad_normal).unwrap_err();
    assert!(err.to_string().contains("unit vector"), "{err}");
    let bad_tangent = r#"{"p_OP":[0.0,0.0,0.0],"n_O":[1.0,0.0,0.0],"t1_O":[1.0,0.0,0.0]}"#;
    assert!(serde_json::from_str::<Contact>(bad_tangent).is_err());

    let bad_mu = r#"{"mu":-0.3,"facets":8,"gamma":0.1,"fit":"Inscribed","normal_generator":false}"#;
    let err = serde_json::from_str::<ContactModel>(bad_mu).unwrap_err();
    assert!(err.to_string().contains("-0.3"), "{err}");
    let bad_k = r#"{"mu":0.3,"facets":2,"gamma":0.1,"fit":"Inscribed","normal_generator":false}"#;
    assert!(serde_json::from_str::<ContactModel>(bad_k).is_err());
    assert!(serde_json::from_str::<CircularCone>(r#"{"mu":0.5,"gamma":-1.0}"#).is_err());
    let bad_rho = r#"{"p_OC":[0.0,0.0,0.0],"rho":0.0}"#;
    assert!(serde_json::from_str::<WrenchSpace>(bad_rho).is_err());
}
