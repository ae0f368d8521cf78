//! Helpers shared by the CLI test binaries: running `baxter-grasp`, scratch files, fixtures.
//! Each binary uses a subset, hence the `dead_code` allowance.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use mesh_sampling::RawMesh;

pub mod ros;

pub const BIN: &str = env!("CARGO_BIN_EXE_baxter-grasp");
pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/fixtures");

/// A file under `../shared/fixtures`.
pub fn fixture(rel: &str) -> PathBuf {
    Path::new(FIXTURES).join(rel)
}

/// What one run of the binary did.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    /// Asserts that the run exited with `code` and that its stderr says each of `says`.
    #[track_caller]
    pub fn assert_exit(&self, code: i32, says: &[&str]) {
        assert_eq!(self.code, code, "{}", self.stderr);
        for needle in says {
            assert!(
                self.stderr.contains(needle),
                "no {needle:?} in: {}",
                self.stderr
            );
        }
    }
}

/// The waypoints a successful `pick` ends with, in order.
pub const PICK_WAYPOINTS: [&str; 7] = [
    "overhead",
    "pre_grasp",
    "grasp",
    "lift",
    "over",
    "place",
    "retreat",
];

/// The waypoint names of a `pick --json` report.
pub fn waypoint_names(report: &serde_json::Value) -> Vec<&str> {
    report["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["name"].as_str().unwrap())
        .collect()
}

/// Runs `baxter-grasp` with `args`.
pub fn run(args: &[&str]) -> Run {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("run baxter-grasp");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A scratch path, in a directory of this test binary and process.
pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "baxter-grasp-{}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Writes a procedural mesh as OBJ (the CLI reads files).
pub fn write_obj(raw: &RawMesh, name: &str) -> PathBuf {
    let path = tmp(name);
    std::fs::write(&path, raw.to_obj()).unwrap();
    path
}

/// A path as a command-line argument (test paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A pose as `pick --object-pose` and `baxter-sim-node --object-pose` read it, in the
/// position + quaternion form.
pub fn pose_json(X: &nalgebra::Isometry3<f64>) -> String {
    let (t, q) = (X.translation.vector, X.rotation);
    serde_json::json!({
        "position": [t.x, t.y, t.z],
        "quaternion_xyzw": [q.i, q.j, q.k, q.w],
    })
    .to_string()
}

/// A camera as `locate-cube --camera` and `pick --camera` read it.
pub fn camera_json(cam: &cube_vision::Camera) -> String {
    serde_json::to_string(&cam.to_file_fields()).unwrap()
}
