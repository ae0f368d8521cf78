//! `baxter-grasp demo`: no files, no robot; both objects picked and placed, the report printed
//! and the pictures written.

use std::process::Command;
use std::time::Instant;

const BIN: &str = env!("CARGO_BIN_EXE_baxter-grasp");

#[test]
fn demo_picks_both_objects_and_writes_its_pictures() {
    let out = std::env::temp_dir().join(format!("baxter-grasp-demo-test-{}", std::process::id()));
    let t = Instant::now();
    let r = Command::new(BIN)
        .args(["demo", "--out", out.to_str().unwrap()])
        .output()
        .expect("run baxter-grasp demo");
    let secs = t.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&r.stdout);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(0), "{stdout}\n{stderr}");
    // The release target is 20 s; the test profile gets headroom.
    assert!(secs < 60.0, "demo took {secs:.1} s");
    for stage in [
        "scene",
        "camera",
        "locate",
        "plan pawn",
        "plan cube",
        "pick pawn",
        "pick cube",
    ] {
        assert!(stdout.contains(stage), "missing stage {stage}: {stdout}");
    }
    assert!(
        stdout.contains("both objects picked and placed within 1 cm"),
        "{stdout}"
    );
    assert!(stdout.contains(out.to_str().unwrap()), "{stdout}");
    for f in [
        "hand_camera.png",
        "pawn_grasps.svg",
        "cube_grasps.svg",
        "arm_path.svg",
        "report.json",
    ] {
        let p = out.join(f);
        assert!(
            std::fs::metadata(&p)
                .map(|m| m.len() > 100)
                .unwrap_or(false),
            "{}",
            p.display()
        );
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["success"], true);
    assert!(report["cube_location_error_m"].as_f64().unwrap() < 0.005);
    let objects = report["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 2);
    for o in objects {
        assert!(o["planned"].as_u64().unwrap() >= 1);
        assert!(
            o["placement"]["position_error_m"].as_f64().unwrap() <= 0.01,
            "{o}"
        );
        assert_eq!(
            o["waypoints"].as_array().unwrap().last().unwrap()["name"],
            "retreat"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
