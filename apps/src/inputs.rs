//! The JSON files the command line reads, parsed from their text exactly as the subcommands
//! parse them. Each function returns a message naming the bad field and what was expected;
//! none panics, whatever the text (the fuzz targets in `fuzz/` hold them to that).

use cube_vision::{Camera, CameraFile};
use nalgebra::Isometry3;

/// The grasps of a `plan --json` file as `simulate --grasps` reads them (`X_OG` and `width`
/// of each entry of `grasps`).
///
/// # Errors
/// A message naming the malformed grasp and field.
pub fn simulate_grasps(text: &str) -> Result<Vec<grasp_sim::SimGrasp>, String> {
    crate::cli::simulate::parse_grasps(text)
}

/// The grasps of `pick --grasps`: the planner's JSON or a bare list of
/// `{"X_OG": 4x4 or 16 numbers, "width": m, "score": s}`, in file order.
///
/// # Errors
/// A message naming the malformed grasp and field.
pub fn pick_grasps(text: &str) -> Result<Vec<baxter_pick::PickGrasp>, String> {
    crate::pick::grasps::parse_grasps_json(text)
}

/// The contact pairs of `score --grasps` (`{"grasps": [{"contacts": [[x, y, z], [x, y, z]]}]}`,
/// m, object frame O).
///
/// # Errors
/// A message saying what shape was expected.
pub fn score_grasps(text: &str) -> Result<Vec<[[f64; 3]; 2]>, String> {
    crate::cli::score::parse_grasps(text)
}

/// A camera file (`--camera`): `{"width", "height", "K": [9], "D": [5], "X_WC": [16]}`.
///
/// # Errors
/// A message naming what is missing or invalid.
pub fn camera(text: &str) -> Result<Camera, String> {
    let file: CameraFile = serde_json::from_str(text).map_err(|e| {
        format!("not a camera file (expected JSON with width, height, K[9], D[5], X_WC[16]): {e}")
    })?;
    Camera::from_file_fields(&file).map_err(|e| e.to_string())
}

/// An object or place pose file (`--object-pose`, `--place-pose`): `{"X_BO": [16 numbers]}`
/// or `{"position": [3], "quaternion_xyzw": [4]}`; the pose of O in Baxter's base frame B.
///
/// # Errors
/// A message naming the malformed field and what was expected.
pub fn object_pose(text: &str) -> Result<Isometry3<f64>, String> {
    crate::pick::pose::parse_pose_json(text)
}

/// An object's name from its mesh file: the file stem (`pawn.obj` is `pawn`), else `object`.
/// `pick` reports the object by it and `baxter-sim-node` publishes its `/tf` frame under it.
pub fn object_name(mesh_path: &std::path::Path) -> String {
    mesh_path
        .file_stem()
        .map_or("object".to_string(), |s| s.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_are_named_by_their_file_stem() {
        assert_eq!(object_name(std::path::Path::new("/tmp/pawn.obj")), "pawn");
        assert_eq!(object_name(std::path::Path::new("a/b.tar.stl")), "b.tar");
        assert_eq!(object_name(std::path::Path::new("")), "object");
    }
}
