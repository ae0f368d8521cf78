//! Shared proptest strategies and small geometric checks for the integration tests.
#![allow(dead_code)]

use friction_cone::{Contact, ContactModel, PyramidFit};
use nalgebra::{Isometry3, Matrix6, Point3, Rotation3, Unit, Vector3};
use proptest::prelude::*;

/// Uniformly distributed unit vectors (z uniform in [-1, 1], azimuth uniform).
pub fn unit_vector() -> impl Strategy<Value = Unit<Vector3<f64>>> {
    (-1.0..=1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi): (f64, f64)| {
        let s = (1.0 - z * z).max(0.0).sqrt();
        Unit::new_normalize(Vector3::new(s * phi.cos(), s * phi.sin(), z))
    })
}

/// Points within 10 cm of the origin (m, frame O).
pub fn point() -> impl Strategy<Value = Point3<f64>> {
    (-0.1..0.1f64, -0.1..0.1f64, -0.1..0.1f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

/// A valid contact from a random point and normal (default tangent rule).
pub fn contact() -> impl Strategy<Value = Contact> {
    (point(), unit_vector()).prop_map(|(p, n)| Contact::new(p, n.into_inner()).unwrap())
}

/// Arbitrary rotations (scaled axis up to ~5.2 rad).
pub fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64)
        .prop_map(|(x, y, z)| Rotation3::new(Vector3::new(x, y, z)))
}

/// Arbitrary rigid motions with translations up to 1 m per axis.
pub fn isometry() -> impl Strategy<Value = Isometry3<f64>> {
    (rotation(), -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(r, x, y, z)| {
        Isometry3::from_parts(
            Vector3::new(x, y, z).into(),
            nalgebra::UnitQuaternion::from_rotation_matrix(&r),
        )
    })
}

/// Any valid model: both fits, with and without the normal generator and torsion.
pub fn model() -> impl Strategy<Value = ContactModel> {
    (
        0.0..1.5f64,
        3usize..=12,
        prop_oneof![Just(0.0), 0.001..0.2f64],
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(mu, k, gamma, normal, circ)| {
            let fit = if circ {
                PyramidFit::Circumscribed
            } else {
                PyramidFit::Inscribed
            };
            ContactModel::new(mu, k, gamma)
                .unwrap()
                .with_fit(fit)
                .with_normal_generator(normal)
        })
}

/// `blockdiag(R, R)`: how a rotation acts on a wrench `[f; tau]`.
pub fn wrench_rotation(r: &Rotation3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r.matrix());
    m
}

/// Normal and tangential magnitude of `f` with respect to the unit normal `n`.
pub fn split(f: &Vector3<f64>, n: &Vector3<f64>) -> (f64, f64) {
    let fn_ = f.dot(n);
    (fn_, (f - n * fn_).norm())
}

/// Asserts an orthonormal right-handed frame `(t1, t2, n)` to `tol`.
pub fn assert_right_handed(t1: &Vector3<f64>, t2: &Vector3<f64>, n: &Vector3<f64>, tol: f64) {
    assert!((t1.norm() - 1.0).abs() < tol, "|t1| = {}", t1.norm());
    assert!((t2.norm() - 1.0).abs() < tol, "|t2| = {}", t2.norm());
    assert!(t1.dot(n).abs() < tol, "t1.n = {}", t1.dot(n));
    assert!(t2.dot(n).abs() < tol, "t2.n = {}", t2.dot(n));
    assert!(t1.dot(t2).abs() < tol, "t1.t2 = {}", t1.dot(t2));
    assert!((t1.cross(t2) - n).norm() < tol, "t1 x t2 != n");
}
