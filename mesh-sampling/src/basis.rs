//! Frames completed from a single direction.

use nalgebra::{Unit, Vector3};

/// Two unit vectors completing `d` to a right-handed frame (e1, e2, d), chosen from `d` alone:
/// e1 is perpendicular to `d` and to the axis `d` is least aligned with (the first of equals).
pub(crate) fn basis(d: &Unit<Vector3<f64>>) -> (Unit<Vector3<f64>>, Unit<Vector3<f64>>) {
    let a = d.iamin();
    let mut other = Vector3::zeros();
    other[a] = 1.0;
    let e1 = Unit::new_normalize(other.cross(d));
    let e2 = Unit::new_normalize(d.cross(&e1));
    (e1, e2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completes_a_right_handed_orthonormal_frame() {
        for d in [
            Vector3::x(),
            -Vector3::z(),
            Vector3::new(0.3, -0.8, 0.2),
            Vector3::new(1.0, 1.0, 1.0),
        ] {
            let d = Unit::new_normalize(d);
            let (e1, e2) = basis(&d);
            assert!(e1.dot(&d).abs() < 1e-15 && e2.dot(&d).abs() < 1e-15);
            assert!(e1.dot(&e2).abs() < 1e-15);
            assert!((e1.cross(&e2) - d.into_inner()).norm() < 1e-15);
        }
    }
}
