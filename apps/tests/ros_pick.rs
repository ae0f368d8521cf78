//! `baxter-grasp pick --backend ros` against `baxter-sim-node` over a real ROS master: the
//! object's pose from `/tf`, the whole sequence executed over Baxter's topics, the object
//! gripped and carried by the stand-in, and its final pose read back from `/tf`.
//!
//! Runs only when `ROS_MASTER_URI` names a reachable master (`.ci/ros.sh` starts one);
//! otherwise each test prints a note and passes, unless `BAXTER_ROS_REQUIRED=1`, which makes
//! a missing master a failure. Run one at a time (`--test-threads=1`): Baxter's topic names
//! are global on the master.

#![allow(non_snake_case)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Vector3};
use serde_json::Value;

mod common;
use common::ros::{
    BUSY_TIMEOUT_ARGS, CommandListener, Node, listen_to_left_joint_commands, master, unique,
};
use common::{BIN, PICK_WAYPOINTS, pose_json, s, tmp, waypoint_names, write_obj};

const TABLE_Z: f64 = -0.2;

/// A 32 mm x 90 mm cylinder standing on the table at (x, y): its OBJ, its pose file, `X_BO`.
fn cylinder_scene(x: f64, y: f64, name: &str) -> (PathBuf, PathBuf, Isometry3<f64>) {
    let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
    let mesh = MeshSurface::from_raw(raw.clone(), &RepairOptions::default()).unwrap();
    let obj = write_obj(&raw, &format!("{name}.obj"));
    let bb = &mesh.report().bounding_box;
    let c = (bb.min.coords + bb.max.coords) / 2.0;
    let X_BO =
        Isometry3::translation(x, y, TABLE_Z) * Isometry3::translation(-c.x, -c.y, -bb.min.z);
    let pose = tmp(&format!("{name}_pose.json"));
    std::fs::write(&pose, pose_json(&X_BO)).unwrap();
    (obj, pose, X_BO)
}

/// `baxter-sim-node` serving the scene.
fn spawn_sim(uri: &str, name: &str, obj: &Path, pose: &Path) -> Node {
    Node(
        Command::new(env!("CARGO_BIN_EXE_baxter-sim-node"))
            .args([
                "--master-uri",
                uri,
                "--name",
                &unique(name),
                "--object-mesh",
                s(obj),
                "--object-pose",
                s(pose),
            ])
            .stdout(Stdio::null())
            .spawn()
            .expect("baxter-sim-node starts"),
    )
}

/// `pick --backend ros` arguments for `obj` against the master at `uri`, with the timeouts a
/// busy 2-core machine needs ([`BUSY_TIMEOUT_ARGS`]).
fn pick_args(uri: &str, obj: &Path, frame: &str, out: &Path) -> Vec<String> {
    [
        "pick",
        "--mesh",
        s(obj),
        "--backend",
        "ros",
        "--master-uri",
        uri,
        "--tf-frame",
        frame,
        "--points",
        "surface",
    ]
    .iter()
    .chain(&BUSY_TIMEOUT_ARGS)
    .chain(&["--quiet", "--json", s(out)])
    .map(|a| a.to_string())
    .collect()
}

/// A subscriber of our own counting the left arm's joint commands.
struct Listener {
    count: Arc<AtomicUsize>,
    _listener: CommandListener,
}

fn commands_seen(l: &Listener) -> usize {
    l.count.load(Ordering::Relaxed)
}

fn listen(uri: &str) -> Listener {
    let count = Arc::new(AtomicUsize::new(0));
    let c = count.clone();
    let listener = listen_to_left_joint_commands(uri, "/baxter_test_pick_listener", move |_| {
        c.fetch_add(1, Ordering::Relaxed);
    });
    Listener {
        count,
        _listener: listener,
    }
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn ros_pick_from_tf_against_the_stand_in_places_within_1_cm() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let t0 = Instant::now();
    let (obj, pose, X_BO) = cylinder_scene(0.7, 0.3, "ros_cyl");
    let _sim = spawn_sim(&uri, "/baxter_sim_pick", &obj, &pose);
    let out = tmp("ros_cyl.json");
    let r = Command::new(BIN)
        .args(pick_args(&uri, &obj, "ros_cyl", &out))
        .output()
        .expect("run baxter-grasp");
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(0), "{stderr}");
    let j = json(&out);
    eprintln!(
        "pick over ROS took {:.1} s (execution {:.1} s)",
        t0.elapsed().as_secs_f64(),
        j["timing_ms"]["execute"].as_f64().unwrap() / 1e3
    );
    assert_eq!(j["backend"], "ros");
    assert_eq!(j["pose_source"]["kind"], "tf");
    assert_eq!(j["pose_source"]["path"], "ros_cyl");
    // X_BO came from /tf: the pose file's, to float precision.
    for k in 0..3 {
        let got = j["X_BO"][k][3].as_f64().unwrap();
        assert!(
            (got - X_BO.translation.vector[k]).abs() < 1e-9,
            "{}",
            j["X_BO"]
        );
    }
    assert!((j["table_z"].as_f64().unwrap() - TABLE_Z).abs() < 1e-9);

    let names = waypoint_names(&j);
    assert!(names.len() >= 7, "{names:?}");
    assert_eq!(&names[names.len() - 7..], PICK_WAYPOINTS);
    let wp = |n: &str| {
        let w = j["waypoints"]
            .as_array()
            .unwrap()
            .iter()
            .rev()
            .find(|w| w["name"] == n)
            .unwrap();
        assert_eq!(w["joints"].as_array().unwrap().len(), 7);
        Vector3::new(
            w["X_BE"][0][3].as_f64().unwrap(),
            w["X_BE"][1][3].as_f64().unwrap(),
            w["X_BE"][2][3].as_f64().unwrap(),
        )
    };
    // Measured over ROS: the arm really went 15 cm over in y and 32 cm up at the end.
    let d = wp("place") - wp("grasp");
    assert!((d - Vector3::new(0.0, 0.15, 0.0)).norm() < 5e-3, "{d}");
    assert!((wp("retreat") - wp("place")).z > 0.31);
    let times: Vec<f64> = j["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["t_s"].as_f64().unwrap())
        .collect();
    assert!(times.windows(2).all(|t| t[1] > t[0]), "{times:?}");

    let events: Vec<&str> = j["gripper_events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["action"].as_str().unwrap())
        .collect();
    assert_eq!(events.first(), Some(&"calibrate"));
    assert_eq!(&events[events.len() - 2..], ["close", "open"]);
    let close = &j["gripper_events"][events.len() - 2];
    assert!(close["gripping"].as_bool().unwrap() && !close["missed"].as_bool().unwrap());
    let w = close["width_m"].as_f64().unwrap();
    assert!(
        (w - 0.032).abs() < 0.006,
        "closed at {w} m on a 32 mm cylinder"
    );

    // The final pose was read back from /tf: the stand-in carried the object 15 cm over.
    let p = &j["placement"];
    assert!(p["placed_within_tolerance"].as_bool().unwrap(), "{p}");
    assert!(p["position_error_m"].as_f64().unwrap() <= 0.01, "{p}");
    let final_y = p["final_X_BO"][1][3].as_f64().unwrap();
    assert!((final_y - (X_BO.translation.y + 0.15)).abs() < 0.01, "{p}");
    assert!(j["success"].as_bool().unwrap());
    assert!(j["error"].is_null());
}

#[test]
fn ros_missing_frame_and_lost_stand_in_are_typed_errors() {
    let Some((uri, _serial)) = master() else {
        return;
    };
    let (obj, pose, _) = cylinder_scene(0.7, 0.3, "ros_cyl_lost");
    let mut sim = spawn_sim(&uri, "/baxter_sim_lost", &obj, &pose);

    // A frame nobody publishes: exit 3 naming it (and the frames that do arrive).
    let out = tmp("ros_ghost.json");
    let mut args = pick_args(&uri, &obj, "ghost_tag", &out);
    args.extend(["--tf-timeout", "3"].map(String::from));
    let t0 = Instant::now();
    let r = Command::new(BIN).args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("object frame `ghost_tag` not available on /tf"),
        "{stderr}"
    );
    assert!(
        stderr.contains("frames known: [base, ros_cyl_lost]"),
        "the frames that arrived: {stderr}"
    );
    eprintln!(
        "missing frame reported after {:.1} s",
        t0.elapsed().as_secs_f64()
    );

    // The stand-in dies mid-sequence: a typed robot error, the arm stopped, no panic.
    let listener = listen(&uri);
    let out = tmp("ros_lost.json");
    let mut pick = Command::new(BIN)
        .args(pick_args(&uri, &obj, "ros_cyl_lost", &out))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Kill it once the arm is moving: half a second of joint commands streamed at 100 Hz.
    let t0 = Instant::now();
    while commands_seen(&listener) < 50 {
        if let Some(status) = pick.try_wait().unwrap() {
            let mut stderr = String::new();
            if let Some(mut e) = pick.stderr.take() {
                e.read_to_string(&mut stderr).unwrap();
            }
            panic!("the pick ended ({status}) before the arm moved: {stderr}");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(40),
            "no joint commands within 40 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    sim.0.kill().unwrap();
    let _ = sim.0.wait();
    let killed = Instant::now();
    let r = pick.wait_with_output().unwrap();
    let after = killed.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("robot error during"), "{stderr}");
    assert!(stderr.contains("connection"), "{stderr}");
    assert!(after < 10.0, "the pick took {after:.1} s to give up");
    let j = json(&out);
    assert!(!j["success"].as_bool().unwrap());
    assert!(j["placement"].is_null());
}
