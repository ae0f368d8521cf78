//! Two-contact grasps and their grasp frames G in the object frame O.

use std::f64::consts::TAU;

use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};

use crate::error::GripperCollisionError;

/// Below this `sin` of the angle between the closing axis and the up direction, the closing
/// axis counts as vertical and the roll reference falls back (see [`ContactPair::frame_O`]).
pub const VERTICAL_AXIS_TOLERANCE: f64 = 1e-6;

/// The roll angles theta_i = 2 pi i / n, i = 0..n (rad).
///
/// ```
/// let thetas: Vec<f64> = gripper_collision::roll_angles(4).collect();
/// assert_eq!(thetas, vec![0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI, 3.0 * std::f64::consts::FRAC_PI_2]);
/// ```
pub fn roll_angles(n: usize) -> impl ExactSizeIterator<Item = f64> + Clone {
    (0..n).map(move |i| TAU * i as f64 / n as f64)
}

/// A pair of finger contacts for the gripper's geometry checks; see
/// `grasp_metrics::ContactGrasp` for the grasp the metrics score.
///
/// Contact 1 and contact 2 (m, frame O). The closing axis points from contact 1 to contact 2;
/// finger 1 presses on contact 1.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactPair {
    p_OC1: Point3<f64>,
    p_OC2: Point3<f64>,
}

impl ContactPair {
    /// A grasp from its two contacts (m, frame O).
    ///
    /// # Errors
    /// [`GripperCollisionError::NonFiniteContact`] for a NaN or infinite coordinate,
    /// [`GripperCollisionError::CoincidentContacts`] when the contacts are closer than 1e-9 m.
    pub fn new(p_OC1: Point3<f64>, p_OC2: Point3<f64>) -> Result<Self, GripperCollisionError> {
        for (index, p) in [(1, &p_OC1), (2, &p_OC2)] {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(GripperCollisionError::NonFiniteContact {
                    index,
                    p: [p.x, p.y, p.z],
                });
            }
        }
        let distance = (p_OC2 - p_OC1).norm();
        if distance.is_nan() || distance < 1e-9 {
            return Err(GripperCollisionError::CoincidentContacts { distance });
        }
        Ok(Self { p_OC1, p_OC2 })
    }

    /// Contact 1 (m, frame O).
    pub fn p_OC1(&self) -> Point3<f64> {
        self.p_OC1
    }

    /// Contact 2 (m, frame O).
    pub fn p_OC2(&self) -> Point3<f64> {
        self.p_OC2
    }

    /// Distance between the contacts (m): the finger gap at the grasp.
    pub fn width(&self) -> f64 {
        (self.p_OC2 - self.p_OC1).norm()
    }

    /// Midpoint of the contacts (m, frame O): the origin of G.
    pub fn midpoint_O(&self) -> Point3<f64> {
        nalgebra::center(&self.p_OC1, &self.p_OC2)
    }

    /// Unit closing axis from contact 1 to contact 2 (frame O): the y axis of G.
    pub fn closing_axis_O(&self) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.p_OC2 - self.p_OC1)
    }

    /// The grasp moved rigidly by `X_AO` (contacts re-expressed in frame A).
    pub fn transformed(&self, X_AO: &Isometry3<f64>) -> Self {
        Self {
            p_OC1: X_AO * self.p_OC1,
            p_OC2: X_AO * self.p_OC2,
        }
    }

    /// The approach direction (frame O) at roll 0: `-up` projected perpendicular to the
    /// closing axis, so theta = 0 comes from above.
    ///
    /// Fallback when the closing axis is vertical (`|up x y| < VERTICAL_AXIS_TOLERANCE`, no
    /// "above" exists perpendicular to it): the reference is the first of O's axes x, y, z
    /// whose component along the closing axis is smallest in magnitude, projected
    /// perpendicular to the axis. Every roll angle still gives an approach perpendicular to
    /// the closing axis; only which one is called theta = 0 changes. This branch depends on
    /// O's axes, so it is the one case that is not invariant under rigid motions.
    pub fn reference_approach_O(&self, up_O: &Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
        let y = self.closing_axis_O();
        let down = -up_O.into_inner();
        let projected = down - y.into_inner() * y.dot(&down);
        if projected.norm() >= VERTICAL_AXIS_TOLERANCE {
            return Unit::new_normalize(projected);
        }
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        let mut best = axes[0];
        for a in &axes[1..] {
            if a.dot(&y).abs() < best.dot(&y).abs() {
                best = *a;
            }
        }
        Unit::new_normalize(best - y.into_inner() * y.dot(&best))
    }

    /// The grasp frame `X_OG` at roll angle `theta` (rad) about the closing axis.
    ///
    /// Origin at the contact midpoint; y along the closing axis (contact 1 to contact 2);
    /// z the approach direction (palm to fingertips), at theta = 0 equal to
    /// [`Self::reference_approach_O`]; x = y x z. A positive theta turns z towards x, i.e.
    /// `z(theta) = cos(theta) z0 + sin(theta) x0` (right-handed rotation about y).
    ///
    /// ```
    /// use gripper_collision::ContactPair;
    /// use nalgebra::{Point3, Unit, Vector3};
    /// let g = ContactPair::new(Point3::new(0.0, -0.015, 0.02), Point3::new(0.0, 0.015, 0.02))?;
    /// let X_OG = g.frame_O(0.0, &Vector3::z_axis());
    /// // theta = 0: approach straight down, x = y x z = -x_O.
    /// assert!((X_OG.rotation * Vector3::z() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
    /// assert!((X_OG.rotation * Vector3::x() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
    /// assert!((X_OG.translation.vector - Vector3::new(0.0, 0.0, 0.02)).norm() < 1e-12);
    /// # Ok::<(), gripper_collision::GripperCollisionError>(())
    /// ```
    pub fn frame_O(&self, theta: f64, up_O: &Unit<Vector3<f64>>) -> Isometry3<f64> {
        let y = self.closing_axis_O().into_inner();
        let z0 = self.reference_approach_O(up_O).into_inner();
        let x0 = y.cross(&z0);
        let (s, c) = theta.sin_cos();
        let z = z0 * c + x0 * s;
        let x = y.cross(&z);
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Matrix3::from_columns(&[x, y, z]),
        ));
        Isometry3::from_parts(Translation3::from(self.midpoint_O().coords), rotation)
    }
}

/// Checks an up direction (frame O) and normalises it.
pub(crate) fn unit_up(up_O: Vector3<f64>) -> Result<Unit<Vector3<f64>>, GripperCollisionError> {
    if !up_O.iter().all(|c| c.is_finite()) || up_O.norm() < 1e-12 {
        return Err(GripperCollisionError::InvalidUp {
            v: [up_O.x, up_O.y, up_O.z],
        });
    }
    Ok(Unit::new_normalize(up_O))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertical_closing_axis_uses_the_documented_fallback() {
        let g = ContactPair::new(Point3::new(0.1, 0.2, 0.0), Point3::new(0.1, 0.2, 0.03)).unwrap();
        let z0 = g.reference_approach_O(&Vector3::z_axis());
        // Axis = +z: x_O has the smallest |component| (ties go to x), so z0 = +x_O.
        assert!((z0.into_inner() - Vector3::x()).norm() < 1e-12);
        let X = g.frame_O(0.3, &Vector3::z_axis());
        let r = X.rotation.to_rotation_matrix();
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        assert!((r * Vector3::y() - Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn bad_contacts_are_typed_errors() {
        let p = Point3::new(0.0, 0.0, 0.0);
        assert!(matches!(
            ContactPair::new(p, Point3::new(f64::NAN, 0.0, 0.0)),
            Err(GripperCollisionError::NonFiniteContact { index: 2, .. })
        ));
        assert!(matches!(
            ContactPair::new(p, p),
            Err(GripperCollisionError::CoincidentContacts { .. })
        ));
        assert!(unit_up(Vector3::zeros()).is_err());
        assert!(unit_up(Vector3::new(0.0, f64::INFINITY, 0.0)).is_err());
    }
}
