//! nalgebra <-> glam at the parry3d boundary; glam never leaves this crate.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Rot3, Vector};

pub(crate) fn vec_to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn point_to_glam(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

pub(crate) fn point_from_glam(v: Vector) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

pub(crate) fn pose_to_glam(X: &Isometry3<f64>) -> Pose {
    let q = X.rotation.quaternion();
    Pose::from_parts(
        vec_to_glam(&X.translation.vector),
        Rot3::from_xyzw(q.i, q.j, q.k, q.w),
    )
}
