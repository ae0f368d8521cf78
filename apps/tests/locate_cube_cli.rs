//! The `locate-cube` subcommand end to end: images rendered by cube-vision's renderer, so the
//! true cube pose is known.

#![allow(non_snake_case)]

mod common;

use common::camera_json;
use cube_vision::render::{self, ViewSpec};
use std::path::PathBuf;
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_baxter-grasp")
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("locate_cube_cli_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene_files(
    name: &str,
    seed: u64,
    with_cube: bool,
) -> (PathBuf, PathBuf, PathBuf, nalgebra::Point3<f64>) {
    let dir = tmp_dir(name);
    let mut scene = render::random_scene(&ViewSpec::default(), seed);
    let truth = scene.solids[0].p_WCentre;
    if !with_cube {
        scene.solids.clear();
    }
    let img = dir.join("frame.png");
    render::render(&scene).save(&img).unwrap();
    let cam = dir.join("camera.json");
    std::fs::write(&cam, camera_json(&scene.camera)).unwrap();
    (dir, img, cam, truth)
}

#[test]
fn locates_the_cube_and_writes_json_and_debug_png() {
    let (dir, img, cam, truth) = scene_files("ok", 3, true);
    let dbg = dir.join("debug.png");
    let out = Command::new(bin())
        .args(["locate-cube", "--image"])
        .arg(&img)
        .arg("--camera")
        .arg(&cam)
        .args(["--color", "red", "--json", "-", "--debug-png"])
        .arg(&dbg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["found"], true);
    assert_eq!(v["method"], "contour");
    let p: Vec<f64> = v["position_W"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        ((p[0] - truth.x).powi(2) + (p[1] - truth.y).powi(2)).sqrt() < 2e-3,
        "{p:?} vs {truth:?}"
    );
    assert!((p[2] - 0.025).abs() < 1e-9);
    assert_eq!(v["corners_px"].as_array().unwrap().len(), 4);
    assert!(v["residual_px"].as_f64().unwrap() < 1.0);
    assert!(v["timing_ms"].as_f64().unwrap() > 0.0);
    assert!(v["yaw_rad"].as_f64().unwrap().abs() <= std::f64::consts::FRAC_PI_4);
    let pic = image::open(&dbg).unwrap();
    assert_eq!((pic.width(), pic.height()), (1280, 800));

    // The course baseline runs too and says so; its JSON goes to a file.
    let json_path = dir.join("out.json");
    let out = Command::new(bin())
        .args(["locate-cube", "--method", "course", "--image"])
        .arg(&img)
        .arg("--camera")
        .arg(&cam)
        .arg("--json")
        .arg(&json_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(v["method"], "course");
    assert_eq!(v["found"], true);
    assert!(String::from_utf8_lossy(&out.stdout).contains("cube at p_W"));

    // --quiet and --no-timing as in every subcommand: no summary, a JSON without timing.
    let out = Command::new(bin())
        .args(["locate-cube", "--quiet", "--no-timing", "--image"])
        .arg(&img)
        .arg("--camera")
        .arg(&cam)
        .arg("--json")
        .arg(&json_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty() && out.stderr.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(v["found"], true);
    assert!(v.get("timing_ms").is_none(), "{v}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn no_cube_exits_3_with_found_false() {
    let (dir, img, cam, _) = scene_files("none", 4, false);
    let out = Command::new(bin())
        .args(["locate-cube", "--color", "red", "--json", "-", "--image"])
        .arg(&img)
        .arg("--camera")
        .arg(&cam)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["found"], false);
    assert!(v["error"].as_str().unwrap().contains("no cube blob"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_inputs_exit_2() {
    let (dir, img, cam, _) = scene_files("bad", 5, true);
    let run = |args: &[&std::ffi::OsStr]| {
        Command::new(bin())
            .arg("locate-cube")
            .args(args)
            .output()
            .unwrap()
    };
    // Missing image file.
    let missing = dir.join("nope.png");
    let out = run(&[
        "--image".as_ref(),
        missing.as_os_str(),
        "--camera".as_ref(),
        cam.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read image"));
    // Camera JSON with a short D.
    let bad_cam = dir.join("bad_camera.json");
    std::fs::write(&bad_cam, r#"{"width":1280,"height":800,"K":[400,0,640,0,400,400,0,0,1],"D":[0,0],"X_WC":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}"#).unwrap();
    let out = run(&[
        "--image".as_ref(),
        img.as_os_str(),
        "--camera".as_ref(),
        bad_cam.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("D has 2 numbers, expected 5"));
    // Negative cube size.
    let out = run(&[
        "--image".as_ref(),
        img.as_os_str(),
        "--camera".as_ref(),
        cam.as_os_str(),
        "--cube-size".as_ref(),
        "-0.05".as_ref(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Unknown colour is a clap error.
    let out = run(&[
        "--image".as_ref(),
        img.as_os_str(),
        "--camera".as_ref(),
        cam.as_os_str(),
        "--color".as_ref(),
        "purple".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(dir).ok();
}
