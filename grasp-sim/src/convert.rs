//! nalgebra <-> rapier (glam) conversions: rapier 0.36 and parry3d-f64 0.31 compute in glam,
//! the public API speaks nalgebra.

use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Matrix, Pose, Rotation, Vector};

pub(crate) fn vec_to_rapier(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn point_to_rapier(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

pub(crate) fn vec_from_rapier(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn iso_to_rapier(X: &Isometry3<f64>) -> Pose {
    let q = X.rotation.quaternion();
    Pose::from_parts(
        vec_to_rapier(&X.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

pub(crate) fn iso_from_rapier(X: &Pose) -> Isometry3<f64> {
    let q = X.rotation;
    Isometry3::from_parts(
        Translation3::from(vec_from_rapier(X.translation)),
        UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

pub(crate) fn mat_to_rapier(m: &Matrix3<f64>) -> Matrix {
    // glam matrices are column-major, built from columns.
    Matrix::from_cols(
        Vector::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
        Vector::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
        Vector::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_round_trip_and_act_alike() {
        let X = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
        let P = iso_to_rapier(&X);
        let p = Point3::new(0.01, 0.02, -0.03);
        let a = X * p;
        let b = P * point_to_rapier(&p);
        assert!((a.coords - vec_from_rapier(b)).norm() < 1e-15);
        let back = iso_from_rapier(&P);
        assert!((back.to_homogeneous() - X.to_homogeneous()).norm() < 1e-14);
        let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        let g = mat_to_rapier(&m);
        let v = Vector3::new(0.3, -1.0, 2.0);
        assert!((vec_from_rapier(g * vec_to_rapier(&v)) - m * v).norm() < 1e-12);
    }
}
