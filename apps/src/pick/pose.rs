//! The object's pose `X_BO` in `base`: from a JSON file, or from a cube located by cube-vision.
//!
//! JSON forms accepted:
//! - `{"X_BO": [16 numbers, row-major]}` (or 4 rows of 4), a rigid homogeneous transform;
//! - `{"position": [x, y, z], "quaternion_xyzw": [x, y, z, w]}` (m; a unit quaternion to 1e-3,
//!   renormalised).

use nalgebra::Isometry3;
use serde::Deserialize;

/// A 4x4 matrix written flat (16 numbers, row-major) or as 4 rows of 4.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum MatrixJson {
    /// 16 numbers, row-major.
    Flat(Vec<f64>),
    /// 4 rows of 4 numbers.
    Rows(Vec<Vec<f64>>),
}

impl MatrixJson {
    /// The 16 numbers, row-major.
    ///
    /// # Errors
    /// A message when the shape is not 16 numbers or 4 rows of 4.
    pub fn row_major(&self) -> Result<Vec<f64>, String> {
        match self {
            MatrixJson::Flat(v) if v.len() == 16 => Ok(v.clone()),
            MatrixJson::Flat(v) => Err(format!("expected 16 numbers, got {}", v.len())),
            MatrixJson::Rows(r) if r.len() == 4 && r.iter().all(|row| row.len() == 4) => {
                Ok(r.iter().flatten().copied().collect())
            }
            MatrixJson::Rows(r) => Err(format!(
                "expected 4 rows of 4 numbers, got {} rows of {:?}",
                r.len(),
                r.iter().map(Vec::len).collect::<Vec<_>>()
            )),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct PoseJson {
    X_BO: Option<MatrixJson>,
    position: Option<Vec<f64>>,
    quaternion_xyzw: Option<Vec<f64>>,
}

/// Parses an object pose file's text (see the module doc for the forms).
///
/// # Errors
/// A message naming the malformed field and what was expected.
pub fn parse_pose_json(text: &str) -> Result<Isometry3<f64>, String> {
    let p: PoseJson = serde_json::from_str(text).map_err(|e| {
        format!(
            "not a pose (expected {{\"X_BO\": [16 numbers]}} or {{\"position\": [3], \"quaternion_xyzw\": [4]}}): {e}"
        )
    })?;
    match (p.X_BO, p.position, p.quaternion_xyzw) {
        (Some(m), None, None) => {
            baxter_pick::rigid_from_row_major(&m.row_major().map_err(|e| format!("X_BO: {e}"))?)
                .map_err(|e| format!("X_BO: {e}"))
        }
        (None, Some(pos), Some(q)) => {
            baxter_pick::pose_from_position_quaternion(&pos, &q).map_err(|e| e.to_string())
        }
        _ => Err("give either X_BO alone, or position and quaternion_xyzw together".to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn flat_and_nested_matrices_agree() {
        let flat = r#"{"X_BO": [0,-1,0,0.7, 1,0,0,0.3, 0,0,1,-0.2, 0,0,0,1]}"#;
        let rows = r#"{"X_BO": [[0,-1,0,0.7],[1,0,0,0.3],[0,0,1,-0.2],[0,0,0,1]]}"#;
        let a = parse_pose_json(flat).unwrap();
        let b = parse_pose_json(rows).unwrap();
        assert!((a.translation.vector - Vector3::new(0.7, 0.3, -0.2)).norm() < 1e-15);
        assert!((a.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
        // x of O maps to y of B.
        assert!((a.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn position_quaternion_form() {
        let s = 0.5f64.sqrt();
        let text =
            format!(r#"{{"position": [0.6, 0.2, -0.2], "quaternion_xyzw": [0, 0, {s}, {s}]}}"#);
        let X = parse_pose_json(&text).unwrap();
        assert!((X.rotation * Vector3::x() - Vector3::y()).norm() < 1e-9);
        assert_eq!(X.translation.vector, Vector3::new(0.6, 0.2, -0.2));
    }

    #[test]
    fn malformed_poses_are_refused_with_reasons() {
        let e = parse_pose_json(r#"{"X_BO": [1,0,0,0]}"#).unwrap_err();
        assert!(e.contains("expected 16 numbers, got 4"), "{e}");
        let e = parse_pose_json(r#"{"X_BO": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}"#).unwrap_err();
        assert!(e.contains("not a rotation"), "{e}");
        let e =
            parse_pose_json(r#"{"position": [0,0,0], "quaternion_xyzw": [0,0,0,2]}"#).unwrap_err();
        assert!(e.contains("norm 2.000000"), "{e}");
        let e = parse_pose_json(r#"{"position": [0,0,0]}"#).unwrap_err();
        assert!(e.contains("together"), "{e}");
        let e = parse_pose_json(r#"{"X_BO": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]}"#).unwrap_err();
        assert!(e.contains("bottom row"), "{e}");
        assert!(
            parse_pose_json("[1, 2]")
                .unwrap_err()
                .contains("not a pose")
        );
    }
}
