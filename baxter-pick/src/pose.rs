//! Rigid poses from plain numbers, checked: a 4x4 homogeneous transform given row-major, or a
//! position and a unit quaternion, as pose and grasp files write them.

use nalgebra::{Isometry3, Matrix3, Matrix4, Quaternion, Rotation3, Translation3, UnitQuaternion};
use thiserror::Error;

/// Why numbers are not a rigid pose.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PoseError {
    /// Not 16 numbers.
    #[error("expected 16 numbers, got {0}")]
    Count(usize),
    /// An entry is NaN or infinite.
    #[error("entry {index} is {value}, expected a finite number")]
    NotFinite {
        /// 0-based row-major index.
        index: usize,
        /// The entry.
        value: f64,
    },
    /// The bottom row is not `0 0 0 1`.
    #[error("bottom row is {0:?}, expected [0, 0, 0, 1]")]
    BottomRow([f64; 4]),
    /// The upper-left 3x3 block is not a rotation.
    #[error(
        "rotation block is not a rotation (orthonormality error {error:.2e}, det {det:.6}); expected error <= 1e-6 and det +1"
    )]
    NotRotation {
        /// Largest entry of `|R^T R - I|`.
        error: f64,
        /// `det R`.
        det: f64,
    },
    /// The position is not 3 finite numbers.
    #[error("position must be 3 finite numbers (m), got {0:?}")]
    Position(Vec<f64>),
    /// The quaternion is not 4 finite numbers.
    #[error("quaternion_xyzw must be 4 finite numbers, got {0:?}")]
    Quaternion(Vec<f64>),
    /// The quaternion's norm is off 1 by more than 1e-3.
    #[error("quaternion_xyzw has norm {0:.6}, expected a unit quaternion (to 1e-3)")]
    QuaternionNorm(f64),
}

/// A rigid transform (e.g. `X_BO`, `X_OG`) from 16 row-major numbers of its homogeneous
/// matrix: finite, bottom row `0 0 0 1`, rotation block orthonormal to 1e-6 with determinant
/// +1 (then re-orthonormalised). The translation is in the numbers' unit (m in this crate).
///
/// # Errors
/// [`PoseError`] saying which condition fails.
pub fn rigid_from_row_major(m: &[f64]) -> Result<Isometry3<f64>, PoseError> {
    if m.len() != 16 {
        return Err(PoseError::Count(m.len()));
    }
    if let Some(i) = m.iter().position(|v| !v.is_finite()) {
        return Err(PoseError::NotFinite {
            index: i,
            value: m[i],
        });
    }
    let h = Matrix4::from_row_slice(m);
    let bottom = [h[(3, 0)], h[(3, 1)], h[(3, 2)], h[(3, 3)]];
    if bottom != [0.0, 0.0, 0.0, 1.0] {
        return Err(PoseError::BottomRow(bottom));
    }
    let r: Matrix3<f64> = h.fixed_view::<3, 3>(0, 0).into_owned();
    let err = (r.transpose() * r - Matrix3::identity()).abs().max();
    if err > 1e-6 || r.determinant() < 0.0 {
        return Err(PoseError::NotRotation {
            error: err,
            det: r.determinant(),
        });
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(h[(0, 3)], h[(1, 3)], h[(2, 3)]),
        rot,
    ))
}

/// A rigid transform from a position `[x, y, z]` (m) and a quaternion `[x, y, z, w]` of norm
/// 1 to 1e-3 (renormalised).
///
/// # Errors
/// [`PoseError::Position`], [`PoseError::Quaternion`] or [`PoseError::QuaternionNorm`].
pub fn pose_from_position_quaternion(
    position: &[f64],
    quaternion_xyzw: &[f64],
) -> Result<Isometry3<f64>, PoseError> {
    let (pos, q) = (position, quaternion_xyzw);
    if pos.len() != 3 || pos.iter().any(|v| !v.is_finite()) {
        return Err(PoseError::Position(pos.to_vec()));
    }
    if q.len() != 4 || q.iter().any(|v| !v.is_finite()) {
        return Err(PoseError::Quaternion(q.to_vec()));
    }
    let quat = Quaternion::new(q[3], q[0], q[1], q[2]);
    let n = quat.norm();
    if (n - 1.0).abs() > 1e-3 {
        return Err(PoseError::QuaternionNorm(n));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(pos[0], pos[1], pos[2]),
        UnitQuaternion::from_quaternion(quat),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn a_quarter_turn_about_z_with_a_translation() {
        let X = rigid_from_row_major(&[
            0.0, -1.0, 0.0, 0.7, 1.0, 0.0, 0.0, 0.3, 0.0, 0.0, 1.0, -0.2, 0.0, 0.0, 0.0, 1.0,
        ])
        .unwrap();
        assert!((X.translation.vector - Vector3::new(0.7, 0.3, -0.2)).norm() < 1e-15);
        // x of O maps to y of B: row-major, not column-major.
        assert!((X.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
        let s = 0.5f64.sqrt();
        let Y = pose_from_position_quaternion(&[0.7, 0.3, -0.2], &[0.0, 0.0, s, s]).unwrap();
        assert!(X.rotation.angle_to(&Y.rotation) < 1e-12);
        assert_eq!(Y.translation.vector, X.translation.vector);
    }

    #[test]
    fn non_rigid_numbers_are_refused_with_what_is_wrong() {
        let mut m = [
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        assert_eq!(rigid_from_row_major(&m[..4]), Err(PoseError::Count(4)));
        m[0] = -1.0; // a reflection
        let e = rigid_from_row_major(&m).unwrap_err();
        assert!(
            matches!(e, PoseError::NotRotation { det, .. } if det == -1.0),
            "{e}"
        );
        m[0] = 2.0;
        let e = rigid_from_row_major(&m).unwrap_err().to_string();
        assert!(
            e.contains("orthonormality error 3.00e0, det 2.000000"),
            "{e}"
        );
        m[0] = 1.0;
        m[14] = 1.0;
        assert_eq!(
            rigid_from_row_major(&m).unwrap_err().to_string(),
            "bottom row is [0.0, 0.0, 1.0, 1.0], expected [0, 0, 0, 1]"
        );
        m[5] = f64::NAN;
        assert!(matches!(
            rigid_from_row_major(&m),
            Err(PoseError::NotFinite { index: 5, .. })
        ));
        let e = pose_from_position_quaternion(&[0.0; 3], &[0.0, 0.0, 0.0, 2.0]).unwrap_err();
        assert_eq!(e, PoseError::QuaternionNorm(2.0));
        assert!(e.to_string().contains("norm 2.000000"), "{e}");
        assert!(matches!(
            pose_from_position_quaternion(&[0.0; 2], &[0.0, 0.0, 0.0, 1.0]),
            Err(PoseError::Position(_))
        ));
    }
}
