//! End-to-end tests of `baxter-grasp pick` on the simulated Baxter: procedural shapes and the
//! course pawn and nozzle, the cube located in a rendered image, and the fault cases
//! (unreachable object, a missed grasp, an e-stop mid-sequence, a cube not in view, ROS).

#![allow(non_snake_case)]

use std::path::{Path, PathBuf};

use cube_vision::camera::look_at;
use cube_vision::render::{self, Light, Noise, Scene, Solid, Table};
use mesh_sampling::{LoadOptions, MeshSurface, RawMesh, RepairOptions, shapes};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::Value;

mod common;
use common::{FIXTURES, PICK_WAYPOINTS, run, s, tmp, waypoint_names, write_obj};

const TABLE_Z: f64 = -0.2;

/// A pose file putting the mesh's bounding-box centre at (x, y) on the table, turned by `yaw`.
fn pose_file(
    mesh: &MeshSurface,
    x: f64,
    y: f64,
    yaw: f64,
    name: &str,
) -> (PathBuf, Isometry3<f64>) {
    let bb = &mesh.report().bounding_box;
    let c = (bb.min.coords + bb.max.coords) / 2.0;
    let X_BO = Isometry3::new(Vector3::new(x, y, TABLE_Z), Vector3::z() * yaw)
        * Isometry3::translation(-c.x, -c.y, -bb.min.z);
    let m = X_BO.to_homogeneous();
    let flat: Vec<f64> = (0..4)
        .flat_map(|r| (0..4).map(move |k| (r, k)))
        .map(|(r, k)| m[(r, k)])
        .collect();
    let path = tmp(name);
    std::fs::write(&path, serde_json::json!({ "X_BO": flat }).to_string()).unwrap();
    (path, X_BO)
}

/// The 32 mm x 90 mm test cylinder standing on the table at (x, 0.3): its OBJ, pose file and
/// `X_BO`, the files named after `name`.
fn cylinder_scene(x: f64, name: &str) -> (PathBuf, PathBuf, Isometry3<f64>) {
    let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
    let mesh = surface(raw.clone());
    let path = write_obj(&raw, &format!("{name}.obj"));
    let (pose, X_BO) = pose_file(&mesh, x, 0.3, 0.0, &format!("{name}_pose.json"));
    (path, pose, X_BO)
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn surface(raw: RawMesh) -> MeshSurface {
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

/// Runs `pick --each-grasp` and checks every planned grasp either placed the object within
/// 1 cm of its target or has a precise reason; returns how many placed.
fn each_grasp(mesh: &Path, pose: &Path, extra: &[&str], name: &str) -> usize {
    let out = tmp(&format!("{name}.json"));
    let mut args = vec![
        "pick",
        "--mesh",
        s(mesh),
        "--object-pose",
        s(pose),
        "--each-grasp",
        "--quiet",
        "--json",
        s(&out),
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert!(r.code == 0 || r.code == 3, "{name}: {}", r.stderr);
    let j = json(&out);
    let each = j["each_grasp"].as_array().unwrap();
    assert_eq!(each.len(), j["grasp_count"].as_u64().unwrap() as usize);
    assert_eq!(each.len(), 5, "{name}: the planner returns 5 grasps");
    let mut placed = 0;
    for e in each {
        if e["placed"].as_bool().unwrap() {
            assert!(e["position_error_m"].as_f64().unwrap() <= 0.01);
            placed += 1;
        } else {
            let reason = e["rejected"]["reason"].as_str().unwrap_or("");
            let kind = e["rejected"]["kind"].as_str().unwrap_or("");
            assert!(
                !reason.is_empty()
                    && [
                        "unreachable",
                        "path_incomplete",
                        "collision",
                        "missed",
                        "width_mismatch",
                        "dropped"
                    ]
                    .contains(&kind),
                "{name}: grasp {} failed without a precise reason: {e}",
                e["index"]
            );
        }
    }
    eprintln!(
        "{name}: {placed} of {} grasps placed within 1 cm",
        each.len()
    );
    placed
}

/// The issue asks for at least 4 of 5 grasps placed, and a precise reason for each that is not.
/// `pick` plans with the arm's reach check (the default), so the 5 grasps are ones whose whole
/// sequence the arm can execute; with the course planner (`--no-reach-check`) grasps pointing
/// back at the robot, or low side grasps where the wrist meets the table, placed 1 to 3 of 5.
#[test]
fn procedural_shapes_each_grasp_placed_or_explained() {
    let cylinder = surface(shapes::cylinder(0.016, 0.09, 48).unwrap());
    let path = write_obj(&shapes::cylinder(0.016, 0.09, 48).unwrap(), "cylinder.obj");
    let (pose, _) = pose_file(&cylinder, 0.7, 0.3, 0.0, "cylinder_pose.json");
    let n = each_grasp(&path, &pose, &[], "cylinder");
    assert!(n >= 4, "cylinder: {n} of 5 placed");

    let boxy = shapes::cuboid(Vector3::new(0.03, 0.035, 0.08)).unwrap();
    let mesh = surface(boxy.clone());
    let path = write_obj(&boxy, "box.obj");
    let (pose, _) = pose_file(&mesh, 0.68, 0.25, 0.0, "box_pose.json");
    let n = each_grasp(&path, &pose, &[], "box");
    assert!(n >= 4, "box: {n} of 5 placed");
}

/// The course pawn, nozzle and gearbox at (0.7, 0.3), each grasp picked alone with `extra`
/// flags: each object places at least 4 of 5 (scratch files named after the object and `tag`).
fn course_objects_place_4_of_5(extra: &[&str], tag: &str) {
    for (file, yaw) in [
        ("pawn.obj", std::f64::consts::FRAC_PI_2),
        ("nozzle.obj", 0.0),
        ("gearbox.obj", 0.0),
    ] {
        let path = Path::new(FIXTURES).join("course").join(file);
        let mesh =
            MeshSurface::load(&path, &LoadOptions::new(), &RepairOptions::default()).unwrap();
        let name = format!("{file}{tag}");
        let (pose, _) = pose_file(&mesh, 0.7, 0.3, yaw, &format!("{name}.pose.json"));
        let n = each_grasp(&path, &pose, extra, &name);
        assert!(n >= 4, "{name}: {n} of 5 placed");
    }
}

#[test]
fn course_objects_each_grasp_placed_or_explained() {
    course_objects_place_4_of_5(&["--profile", "course", "--points", "surface"], "_course");
}

/// The physical profile's pads are centred on the contacts and reach 1.5 cm past them, so the
/// gripper stops where they first touch: on the nozzle, whose body widens below its contacts,
/// that is up to 1 cm wider than the contacts, and verifying the contacts' distance rejected
/// every grasp. The simulated gripper is the planner's (Baxter's narrow fingers: 5.17 cm open,
/// 1 cm wide pads); with the simulation's own 10 cm gripper and 2 cm pads the pawn placed 0 of
/// 5 (the pads reached its widening foot) and the gearbox 3.
#[test]
fn physical_profile_places_the_course_objects_with_each_grasp() {
    // The physical profile is pick's default.
    course_objects_place_4_of_5(&[], "_physical");
}

/// The reach check is on by default, named in the plan message, and `--no-reach-check` gives
/// the course planner's grasps: on this cylinder the course's first feasible rolls include
/// approaches the left arm cannot execute, the reach-checked ones are all executable.
#[test]
fn reach_check_is_the_default_and_can_be_turned_off() {
    let (path, pose, _) = cylinder_scene(0.7, "cyl_reach");
    let placed = |extra: &[&str], name: &str| {
        let out = tmp(&format!("{name}.json"));
        let mut args = vec![
            "pick",
            "--mesh",
            s(&path),
            "--object-pose",
            s(&pose),
            "--profile",
            "course",
            "--points",
            "surface",
            "--each-grasp",
            "--quiet",
            "--json",
            s(&out),
        ];
        args.extend_from_slice(extra);
        let r = run(&args);
        assert!(r.code == 0 || r.code == 3, "{name}: {}", r.stderr);
        let j = json(&out);
        let each = j["each_grasp"].as_array().unwrap().clone();
        let planning_failures = each
            .iter()
            .filter(|e| {
                ["unreachable", "path_incomplete", "collision"]
                    .contains(&e["rejected"]["kind"].as_str().unwrap_or(""))
            })
            .count();
        let n = each
            .iter()
            .filter(|e| e["placed"].as_bool().unwrap())
            .count();
        (
            n,
            planning_failures,
            j["plan_message"].as_str().unwrap().to_string(),
        )
    };
    let (on, on_failures, on_msg) = placed(&[], "reach_on");
    let (off, off_failures, off_msg) = placed(&["--no-reach-check"], "reach_off");
    assert!(on_msg.contains("reach check (left arm)"), "{on_msg}");
    assert!(!off_msg.contains("reach check"), "{off_msg}");
    assert_eq!(on_failures, 0, "reach-checked grasps all plan");
    assert!(
        off_failures >= 2,
        "course grasps: {off_failures} not executable"
    );
    assert!(
        on >= 4 && on > off,
        "placed {on} with, {off} without the reach check"
    );
    // `plan` itself is unchanged: its grasps are the `--no-reach-check` ones.
    let plan_out = tmp("cyl_reach_plan.json");
    let r = run(&[
        "plan",
        "--mesh",
        s(&path),
        "--profile",
        "course",
        "--points",
        "surface",
        "--quiet",
        "--json",
        s(&plan_out),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(json(&plan_out)["message"].as_str().unwrap() == off_msg);
}

#[test]
fn chosen_grasp_waypoints_and_events_are_reported() {
    let (path, pose, X_BO) = cylinder_scene(0.7, "cyl2");
    let out = tmp("cyl2.json");
    let svg = tmp("cyl2.svg");
    let r = run(&[
        "pick",
        "--mesh",
        s(&path),
        "--object-pose",
        s(&pose),
        "--points",
        "surface",
        "--place-offset",
        "0",
        "0.12",
        "0",
        "--json",
        s(&out),
        "--svg",
        s(&svg),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("placed"), "{}", r.stdout);
    let j = json(&out);
    assert!(j["success"].as_bool().unwrap());
    let names = waypoint_names(&j);
    assert_eq!(&names[names.len() - 7..], PICK_WAYPOINTS);
    for w in j["waypoints"].as_array().unwrap() {
        assert_eq!(w["joints"].as_array().unwrap().len(), 7);
        assert_eq!(w["X_BE"].as_array().unwrap().len(), 4);
    }
    // The place waypoint is 12 cm over in y from the grasp waypoint.
    let wp = |n: &str| {
        let w = j["waypoints"]
            .as_array()
            .unwrap()
            .iter()
            .rev()
            .find(|w| w["name"] == n)
            .unwrap()
            .clone();
        Vector3::new(
            w["X_BE"][0][3].as_f64().unwrap(),
            w["X_BE"][1][3].as_f64().unwrap(),
            w["X_BE"][2][3].as_f64().unwrap(),
        )
    };
    let d = wp("place") - wp("grasp");
    assert!((d - Vector3::new(0.0, 0.12, 0.0)).norm() < 2e-3, "{d}");
    assert!((wp("lift") - wp("grasp")).z > 0.199);
    assert!((wp("retreat") - wp("place")).z > 0.319);
    let events: Vec<&str> = j["gripper_events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["action"].as_str().unwrap())
        .collect();
    assert_eq!(&events[events.len() - 2..], ["close", "open"]);
    let close = &j["gripper_events"][events.len() - 2];
    assert!(close["gripping"].as_bool().unwrap());
    let w = close["width_m"].as_f64().unwrap();
    assert!(
        (w - 0.032).abs() < 0.006,
        "closed at {w} m on a 32 mm cylinder"
    );
    let p = &j["placement"];
    assert!(p["position_error_m"].as_f64().unwrap() < 0.01);
    let target_y = p["target_X_BO"][1][3].as_f64().unwrap();
    assert!((target_y - (X_BO.translation.y + 0.12)).abs() < 1e-9);
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(pic.starts_with("<svg") && pic.contains("top view"));
}

#[test]
fn unreachable_object_is_a_typed_error_and_nothing_moves() {
    let (path, pose, _) = cylinder_scene(1.9, "cyl3");
    let out = tmp("far.json");
    let r = run(&[
        "pick",
        "--mesh",
        s(&path),
        "--object-pose",
        s(&pose),
        "--points",
        "surface",
        "--json",
        s(&out),
        "--quiet",
    ]);
    r.assert_exit(3, &["so the arm did not move"]);
    let j = json(&out);
    assert!(j["waypoints"].as_array().unwrap().is_empty());
    assert!(j["gripper_events"].as_array().unwrap().is_empty());
    // Nothing passes the reach check, so the grasps planned without it are reported with
    // their reasons.
    let msg = j["plan_message"].as_str().unwrap();
    assert!(msg.contains("none reachable"), "{msg}");
    let rejected = j["rejected_grasps"].as_array().unwrap();
    assert_eq!(rejected.len(), 5);
    assert!(
        rejected.iter().all(|r| r["kind"] == "unreachable"),
        "{rejected:?}"
    );
    assert!(!j["success"].as_bool().unwrap());
}

/// Plans grasps on a cylinder into a file, then puts a grasp 6 cm beside it first.
#[test]
fn a_missed_grasp_is_retried_with_the_next() {
    let (path, pose, _) = cylinder_scene(0.7, "cyl4");
    let plan = tmp("cyl4_plan.json");
    let r = run(&[
        "plan",
        "--mesh",
        s(&path),
        "--points",
        "surface",
        "--quiet",
        "--json",
        s(&plan),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut j = json(&plan);
    let mut miss = j["grasps"][0].clone();
    // Shift the grasp frame 6 cm along O's x: nothing between the fingers.
    let x = miss["X_OG"][0][3].as_f64().unwrap();
    miss["X_OG"][0][3] = serde_json::json!(x + 0.06);
    j["grasps"].as_array_mut().unwrap().insert(0, miss);
    let grasps = tmp("cyl4_grasps.json");
    std::fs::write(&grasps, j.to_string()).unwrap();
    let out = tmp("cyl4.json");
    let r = run(&[
        "pick",
        "--mesh",
        s(&path),
        "--object-pose",
        s(&pose),
        "--grasps",
        s(&grasps),
        "--json",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j = json(&out);
    assert_eq!(j["rejected_grasps"][0]["kind"], "missed");
    assert!(j["rejected_grasps"][0]["executed"].as_bool().unwrap());
    assert!(j["attempts"].as_u64().unwrap() >= 2);
    assert_ne!(j["chosen_grasp"]["index"], 0);
    let names = waypoint_names(&j);
    assert_eq!(&names[..4], ["overhead", "pre_grasp", "grasp", "back_off"]);
    let first_close = j["gripper_events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["action"] == "close")
        .unwrap();
    assert!(first_close["missed"].as_bool().unwrap());
    assert!(j["placement"]["placed_within_tolerance"].as_bool().unwrap());
}

/// The e-stop hook is a test double (feature `testing`, which `.ci/test` turns on).
#[cfg(feature = "testing")]
#[test]
fn estop_mid_sequence_stops_safely_with_an_error() {
    let (path, pose, _) = cylinder_scene(0.7, "cyl5");
    let out = tmp("cyl5.json");
    let r = run(&[
        "pick",
        "--mesh",
        s(&path),
        "--object-pose",
        s(&pose),
        "--points",
        "surface",
        "--sim-estop-at",
        "9.0",
        "--json",
        s(&out),
        "--quiet",
    ]);
    r.assert_exit(1, &["e-stopped", "the arm was stopped (stop() ok)"]);
    let j = json(&out);
    let w = j["waypoints"].as_array().unwrap();
    assert!(!w.is_empty() && w.len() < 7, "stopped mid-sequence: {w:?}");
    assert!(w.iter().all(|w| w["t_s"].as_f64().unwrap() <= 9.0));
    assert!(!j["success"].as_bool().unwrap());
}

/// A 1280x800 hand camera 0.45 m above the table looking at `target`, and its camera file.
fn camera_scene(target: Point3<f64>, cube_xy: [f64; 2], name: &str) -> (PathBuf, PathBuf) {
    let p_cam = Point3::new(target.x - 0.08, target.y + 0.02, TABLE_Z + 0.45);
    let X_WC = look_at(&p_cam, &target, &Vector3::new(0.0, -1.0, 0.0)).unwrap();
    let camera = render::hand_camera(X_WC);
    let scene = Scene {
        camera: camera.clone(),
        table: Table {
            z: TABLE_Z,
            rgb: [150.0, 150.0, 150.0],
            contrast: 0.25,
        },
        solids: vec![Solid::cube_on_table(
            cube_xy[0],
            cube_xy[1],
            0.3,
            0.05,
            TABLE_Z,
            [200, 30, 35],
        )],
        light: Light {
            towards_light_W: Vector3::new(0.3, 0.2, 0.93).normalize(),
            diffuse: 0.6,
            ambient: 0.4,
        },
        blur_sigma_px: 0.7,
        noise: Noise {
            sigma: 2.0,
            per_channel: false,
        },
        supersample: 2,
        seed: 3,
    };
    let img = tmp(&format!("{name}.png"));
    render::render(&scene).save(&img).unwrap();
    let k = camera.intrinsics();
    let d = camera.distortion();
    let m = X_WC.to_homogeneous();
    let flat: Vec<f64> = (0..4)
        .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
        .collect();
    let cam = tmp(&format!("{name}_camera.json"));
    std::fs::write(
        &cam,
        serde_json::json!({
            "width": camera.width(), "height": camera.height(),
            "K": [k.fx, k.skew, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
            "D": [d.k1, d.k2, d.p1, d.p2, d.k3],
            "X_WC": flat,
        })
        .to_string(),
    )
    .unwrap();
    (img, cam)
}

#[test]
fn cube_located_in_an_image_is_picked_and_a_cube_out_of_view_is_named() {
    let cube = write_obj(&shapes::cuboid(Vector3::repeat(0.05)).unwrap(), "cube.obj");
    // A 5 cm cube needs the wide fingers (the narrow ones open to 5.2 cm).
    let planner = ["--fingers", "wide"];
    let (img, cam) = camera_scene(Point3::new(0.66, 0.22, TABLE_Z), [0.66, 0.22], "cube_view");
    let out = tmp("cube.json");
    let mut args = vec![
        "pick",
        "--mesh",
        s(&cube),
        "--cube-image",
        s(&img),
        "--camera",
        s(&cam),
        "--cube-color",
        "red",
        "--json",
        s(&out),
        "--quiet",
    ];
    args.extend_from_slice(&planner);
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j = json(&out);
    let c = &j["pose_source"]["cube_center"];
    assert!((c[0].as_f64().unwrap() - 0.66).abs() < 0.005, "{c}");
    assert!((c[1].as_f64().unwrap() - 0.22).abs() < 0.005, "{c}");
    assert!(j["placement"]["placed_within_tolerance"].as_bool().unwrap());

    // The camera looks at an empty part of the table; the cube is 1 m away.
    let (img, cam) = camera_scene(Point3::new(0.66, 0.22, TABLE_Z), [1.66, -0.8], "empty_view");
    let mut args = vec![
        "pick",
        "--mesh",
        s(&cube),
        "--cube-image",
        s(&img),
        "--camera",
        s(&cam),
        "--quiet",
    ];
    args.extend_from_slice(&planner);
    let r = run(&args);
    r.assert_exit(3, &["no cube located in", "empty_view.png"]);
}

#[test]
fn ros_backend_and_bad_inputs_are_refused_with_reasons() {
    let (path, pose, _) = cylinder_scene(0.7, "cyl6");
    if cfg!(feature = "ros") {
        // A ROS build tries to connect: no master there is a typed error, nothing moved.
        let r = run(&[
            "pick",
            "--mesh",
            s(&path),
            "--object-pose",
            s(&pose),
            "--backend",
            "ros",
            "--master-uri",
            "http://127.0.0.1:9",
            "--ros-startup-timeout",
            "1",
        ]);
        assert_ne!(r.code, 0);
        assert!(
            r.stderr.contains("connect to http://127.0.0.1:9"),
            "{}",
            r.stderr
        );
    } else {
        let r = run(&[
            "pick",
            "--mesh",
            s(&path),
            "--object-pose",
            s(&pose),
            "--backend",
            "ros",
        ]);
        r.assert_exit(2, &["rebuild with --features ros"]);
    }
    let r = run(&["pick", "--mesh", s(&path), "--tf-frame", "pawn_tag"]);
    r.assert_exit(2, &["--tf-frame needs --backend ros"]);
    let bad = tmp("bad_pose.json");
    std::fs::write(&bad, r#"{"position": [0.7, 0.3]}"#).unwrap();
    let r = run(&["pick", "--mesh", s(&path), "--object-pose", s(&bad)]);
    r.assert_exit(2, &["bad_pose.json", "together"]);
    let r = run(&[
        "pick",
        "--mesh",
        s(&path),
        "--object-pose",
        s(&pose),
        "--lift",
        "-0.1",
    ]);
    r.assert_exit(2, &["--lift must be a finite distance"]);
    // No pose source at all is a usage error.
    let r = run(&["pick", "--mesh", s(&path)]);
    assert_eq!(r.code, 2);
}
