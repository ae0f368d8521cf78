//! Shared grasp generators for the integration tests.
#![allow(dead_code)]

use friction_cone::{Contact, ContactModel, WrenchSpace};
use nalgebra::{Point3, Unit, Vector3, Vector6};
use proptest::prelude::*;
use wrench_qp::Problem;

/// The canonical force-closure grasp: contacts at (+-0.02, 0, 0), inward normals.
pub fn antipodal(mu: f64, gamma: f64) -> Problem {
    let contacts = [
        Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap(),
        Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x()).unwrap(),
    ];
    Problem::from_contacts(
        &contacts,
        ContactModel::new(mu, 8, gamma).unwrap(),
        WrenchSpace::unscaled(Point3::origin()).unwrap(),
    )
    .unwrap()
}

/// Uniform unit vectors.
pub fn unit_vec() -> impl Strategy<Value = Vector3<f64>> {
    (0.0..std::f64::consts::TAU, -1.0f64..1.0).prop_map(|(phi, z)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// A contact on a sphere of radius 3 cm whose inward normal is tilted up to ~40 degrees off
/// the radial direction, so random grasps are sometimes in force closure and sometimes not.
pub fn contact() -> impl Strategy<Value = Contact> {
    (unit_vec(), unit_vec(), 0.0f64..0.7).prop_map(|(d, t, tilt)| {
        let p = Point3::from(d * 0.03);
        let n = Unit::new_normalize(-d + (t - d * d.dot(&t)) * tilt);
        Contact::new(p, n.into_inner()).unwrap()
    })
}

/// Random 2-4 contact grasps with random friction, facets and torsion.
pub fn grasp() -> impl Strategy<Value = (Vec<Contact>, ContactModel)> {
    (
        prop::collection::vec(contact(), 2..=4),
        0.1f64..1.0,
        3usize..=8,
        prop_oneof![Just(0.0), 0.001f64..0.02],
    )
        .prop_map(|(c, mu, k, gamma)| (c, ContactModel::new(mu, k, gamma).unwrap()))
}

/// Wrenches in the unit cube.
pub fn wrench() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-1.0f64..1.0).prop_map(Vector6::from)
}

/// Torques about the origin divided by `rho`.
pub fn space(rho: f64) -> WrenchSpace {
    WrenchSpace::new(Point3::origin(), rho).unwrap()
}
