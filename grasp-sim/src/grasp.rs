//! The grasp to simulate: a grasp frame G in the object frame O and the contact distance.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::error::SimError;

/// A two-finger grasp in the object frame O, in gripper-collision's convention: `X_OG` has its
/// origin at the contact midpoint, y the closing axis from contact 1 to contact 2, z the
/// approach direction from palm to fingertips; `width` is the contact distance (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimGrasp {
    X_OG: Isometry3<f64>,
    width: f64,
}

impl SimGrasp {
    /// A grasp from its frame and contact distance (m).
    ///
    /// # Errors
    /// [`SimError::NonFiniteGrasp`] for NaN or infinite entries, [`SimError::InvalidParameter`]
    /// for a width that is not positive.
    pub fn new(X_OG: Isometry3<f64>, width: f64) -> Result<Self, SimError> {
        let finite = X_OG.translation.vector.iter().all(|c| c.is_finite())
            && X_OG.rotation.coords.iter().all(|c| c.is_finite());
        if !finite {
            return Err(SimError::NonFiniteGrasp { what: "X_OG" });
        }
        if !width.is_finite() {
            return Err(SimError::NonFiniteGrasp { what: "width" });
        }
        if width <= 0.0 {
            return Err(SimError::InvalidParameter {
                name: "width",
                value: width,
                expected: "positive (m)",
            });
        }
        Ok(Self { X_OG, width })
    }

    /// A grasp from its two contacts (m, frame O) and an approach direction `approach_O`
    /// (palm to fingertips); the approach is made perpendicular to the closing axis.
    ///
    /// # Errors
    /// [`SimError::NonFiniteGrasp`] for NaN input; [`SimError::InvalidParameter`] for
    /// coincident contacts or an approach parallel to the closing axis.
    pub fn from_contacts(
        p_OC1: Point3<f64>,
        p_OC2: Point3<f64>,
        approach_O: Vector3<f64>,
    ) -> Result<Self, SimError> {
        let all = p_OC1.iter().chain(p_OC2.iter()).chain(approach_O.iter());
        if !all.clone().all(|c| c.is_finite()) {
            return Err(SimError::NonFiniteGrasp { what: "contacts" });
        }
        let width = (p_OC2 - p_OC1).norm();
        if width < 1e-9 {
            return Err(SimError::InvalidParameter {
                name: "width",
                value: width,
                expected: "contacts at least 1e-9 m apart",
            });
        }
        let y = (p_OC2 - p_OC1) / width;
        let frame = frame_from_axes(&y, &approach_O).ok_or(SimError::InvalidParameter {
            name: "approach_O",
            value: approach_O.norm(),
            expected: "a direction not parallel to the closing axis",
        })?;
        Self::new(
            Isometry3::from_parts(
                Translation3::from(nalgebra::center(&p_OC1, &p_OC2).coords),
                frame,
            ),
            width,
        )
    }

    /// Pose of the grasp frame G in O.
    pub fn X_OG(&self) -> &Isometry3<f64> {
        &self.X_OG
    }

    /// Contact distance (m).
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Contact 1 (m, frame O): `X_OG * (0, -width/2, 0)`.
    pub fn p_OC1(&self) -> Point3<f64> {
        self.X_OG * Point3::new(0.0, -self.width / 2.0, 0.0)
    }

    /// Contact 2 (m, frame O): `X_OG * (0, width/2, 0)`.
    pub fn p_OC2(&self) -> Point3<f64> {
        self.X_OG * Point3::new(0.0, self.width / 2.0, 0.0)
    }

    /// The same grasp expressed in frame A, given `X_AO`.
    pub fn transformed(&self, X_AO: &Isometry3<f64>) -> Self {
        Self {
            X_OG: X_AO * self.X_OG,
            width: self.width,
        }
    }

    /// The grasp with its contacts moved by a Gaussian of `sigma` (m) per axis in the plane
    /// perpendicular to the closing axis (the contacts' tangent plane for an antipodal
    /// grasp): both by the same offset (the gripper's position error), or each by its own
    /// with `independent`, which also tilts the closing axis by about `sigma * sqrt(2) /
    /// width` rad. The approach keeps its direction, made perpendicular to the closing axis.
    pub(crate) fn perturbed(&self, sigma: f64, independent: bool, rng: &mut impl Rng) -> Self {
        if sigma == 0.0 {
            return *self;
        }
        // sigma is validated finite and non-negative.
        let normal = Normal::new(0.0, sigma).expect("sigma is finite and non-negative");
        // Only the part perpendicular to the closing axis moves where a finger lands: along
        // the axis, a closing finger meets the surface wherever it is.
        let y = self.X_OG.rotation * Vector3::y();
        let mut draw = || {
            let d = Vector3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
            d - y * y.dot(&d)
        };
        let d1 = draw();
        let d2 = if independent { draw() } else { d1 };
        let c1 = self.p_OC1() + d1;
        let c2 = self.p_OC2() + d2;
        let approach = self.X_OG.rotation * Vector3::z();
        let d = c2 - c1;
        let width = d.norm();
        match frame_from_axes(&(d / width), &approach) {
            Some(rotation) if width > 1e-9 => Self {
                X_OG: Isometry3::from_parts(
                    Translation3::from(nalgebra::center(&c1, &c2).coords),
                    rotation,
                ),
                width,
            },
            _ => *self,
        }
    }
}

/// The rotation with y = `y` (unit) and z = `approach` made perpendicular to y.
fn frame_from_axes(y: &Vector3<f64>, approach: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let z = approach - y * y.dot(approach);
    let n = z.norm();
    if n.is_nan() || n <= 1e-9 * approach.norm().max(1e-300) {
        return None;
    }
    let z = z / n;
    let x = y.cross(&z);
    Some(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, *y, z])),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn contacts_round_trip_through_the_frame() {
        let g = SimGrasp::from_contacts(
            Point3::new(0.0, -0.02, 0.03),
            Point3::new(0.0, 0.02, 0.03),
            Vector3::new(0.1, 0.0, -1.0),
        )
        .unwrap();
        assert!((g.width() - 0.04).abs() < 1e-15);
        assert!((g.p_OC1() - Point3::new(0.0, -0.02, 0.03)).norm() < 1e-15);
        let z = g.X_OG().rotation * Vector3::z();
        assert!((z - Vector3::new(0.1, 0.0, -1.0).normalize()).norm() < 1e-12);
        assert!(SimGrasp::from_contacts(Point3::origin(), Point3::origin(), Vector3::z()).is_err());
        assert!(matches!(
            SimGrasp::new(Isometry3::identity(), f64::NAN),
            Err(SimError::NonFiniteGrasp { what: "width" })
        ));
    }

    #[test]
    fn perturbation_keeps_a_proper_frame_and_moves_by_sigma() {
        let g = SimGrasp::new(Isometry3::translation(0.0, 0.0, 0.02), 0.03).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut spread = 0.0;
        for _ in 0..400 {
            let p = g.perturbed(0.005, true, &mut rng);
            let r = p.X_OG().rotation.to_rotation_matrix();
            assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
            assert!((p.p_OC2() - p.p_OC1()).norm() - p.width() < 1e-12);
            spread += (p.X_OG().translation.vector - g.X_OG().translation.vector).norm_squared();
        }
        // The midpoint of two contacts each moved by N(0, sigma^2) along 2 axes: variance
        // 2 sigma^2 / 2.
        let rms = (spread / 400.0).sqrt();
        assert!((rms - 0.005).abs() < 0.0006, "{rms}");
        assert_eq!(g.perturbed(0.0, true, &mut rng), g);
        // Shared offsets translate the frame without turning it.
        let p = g.perturbed(0.005, false, &mut rng);
        assert!(p.X_OG().rotation.angle_to(&g.X_OG().rotation) < 1e-12);
        assert!((p.width() - g.width()).abs() < 1e-15);
        assert!(
            p.X_OG().translation.vector.y.abs() < 1e-15,
            "no offset along the closing axis"
        );
    }
}
