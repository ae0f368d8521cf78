//! End-to-end tests of `baxter-grasp simulate` on a generated box and hand-written grasps in
//! the `plan --json` format.

use std::path::{Path, PathBuf};
use std::process::Command;

use mesh_sampling::shapes;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde_json::{Value, json};

const BIN: &str = env!("CARGO_BIN_EXE_baxter-grasp");

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("simulate_cli_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 3.5 x 3.5 x 6 cm box as an OBJ file, centred at O's origin.
fn write_box(dir: &Path) -> PathBuf {
    let raw = shapes::cuboid(Vector3::new(0.035, 0.035, 0.06)).unwrap();
    write_raw(dir, "box.obj", &raw)
}

fn write_raw(dir: &Path, name: &str, raw: &mesh_sampling::RawMesh) -> PathBuf {
    let mut text = String::new();
    for p in &raw.positions {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &raw.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A grasp at the box centre from above, pitched by `pitch` (rad) about G's x, as `plan` writes it.
fn grasp_json(pitch: f64) -> Value {
    let X_OG = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0)
            * UnitQuaternion::from_euler_angles(pitch, 0.0, 0.0),
    );
    let m = X_OG.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| m[(r, c)]).collect())
        .collect();
    json!({ "width": 0.035 / pitch.cos(), "X_OG": rows, "score": 1.0 })
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("run baxter-grasp");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn simulate_reports_success_rates_per_grasp() {
    let dir = scratch("rates");
    let mesh = write_box(&dir);
    let grasps = dir.join("grasps.json");
    let plan = json!({ "grasps": [grasp_json(0.0), grasp_json(40f64.to_radians())] });
    std::fs::write(&grasps, plan.to_string()).unwrap();
    let out = dir.join("sim.json");
    let (code, stdout, stderr) = run(&[
        "simulate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--grasps",
        grasps.to_str().unwrap(),
        "--trials",
        "4",
        "--seed",
        "3",
        "--no-timing",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("grasp 0: width 0.0350 m, 4 / 4 held"),
        "{stdout}"
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["collider"], "decomposition");
    let ratio = v["decomposition_volume_ratio"].as_f64().unwrap();
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "a box decomposes into itself: {ratio}"
    );
    let g = &v["grasps"];
    assert_eq!(g[0]["successes"], 4);
    assert_eq!(g[0]["half_step"]["successes"], 4);
    assert_eq!(g[0]["half_step"]["agrees"], true);
    assert_eq!(g[0]["wilson_95"][1], 1.0);
    assert_eq!(g[1]["successes"], 0);
    assert_eq!(g[1]["failure_modes"]["approach_collision"], 4);
    // Same seed, same output.
    let again = dir.join("again.json");
    let (code, ..) = run(&[
        "simulate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--grasps",
        grasps.to_str().unwrap(),
        "--trials",
        "4",
        "--seed",
        "3",
        "--no-timing",
        "--json",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
}

#[test]
fn simulate_refuses_bad_grasp_files_and_widths() {
    let dir = scratch("bad");
    let mesh = write_box(&dir);
    let grasps = dir.join("grasps.json");
    std::fs::write(&grasps, r#"{"candidates": []}"#).unwrap();
    let args = |g: &Path| {
        vec![
            "simulate".to_string(),
            "--mesh".into(),
            mesh.to_str().unwrap().into(),
            "--grasps".into(),
            g.to_str().unwrap().into(),
            "--trials".into(),
            "2".into(),
            "--no-half-step".into(),
        ]
    };
    let a = args(&grasps);
    let (code, _, stderr) = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 2);
    assert!(stderr.contains("`grasps` array"), "{stderr}");
    let mut wide = grasp_json(0.0);
    wide["width"] = json!(0.08);
    std::fs::write(&grasps, json!({ "grasps": [wide] }).to_string()).unwrap();
    let (code, _, stderr) = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 2);
    assert!(stderr.contains("grasp width must be within"), "{stderr}");
}

#[test]
fn an_open_mesh_takes_its_mass_from_the_hull_by_default_and_says_so() {
    let dir = scratch("open");
    // The box without its top face: no solid of its own.
    let mut raw = shapes::cuboid(Vector3::new(0.035, 0.035, 0.06)).unwrap();
    let top = |t: &[u32; 3], p: &[nalgebra::Point3<f64>]| {
        t.iter().all(|&i| (p[i as usize].z - 0.03).abs() < 1e-12)
    };
    let positions = raw.positions.clone();
    raw.triangles.retain(|t| !top(t, &positions));
    let mesh = write_raw(&dir, "open-box.obj", &raw);
    let grasps = dir.join("grasps.json");
    std::fs::write(&grasps, json!({ "grasps": [grasp_json(0.0)] }).to_string()).unwrap();
    let base = [
        "simulate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--grasps",
        grasps.to_str().unwrap(),
        "--trials",
        "2",
        "--no-half-step",
    ];
    let (code, stdout, stderr) = run(&[&base[..], &["--json", "-"]].concat());
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["mass_from"], "hull");
    assert_eq!(v["mass"], 0.25);
    let w = v["warnings"][0].as_str().unwrap();
    assert!(
        w.contains("convex hull") && w.contains("which is open"),
        "{w}"
    );
    // The hull of the open box is the whole box: 3.5 x 3.5 x 6 cm.
    assert!(w.contains("7.350e-5 m^3"), "{w}");
    // Asked to use the mesh's own solid: exit 2, saying what is missing and the way out.
    let (code, _, stderr) = run(&[&base[..], &["--mass-from", "mesh"]].concat());
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("the mesh is open (4 boundary edges)")
            && stderr.contains("pass --mass-from hull"),
        "{stderr}"
    );
}

#[test]
fn evaluate_judges_every_metric_against_simulated_success() {
    let dir = scratch("evaluate");
    // The box standing on its base, so that the table is under it as in `plan`.
    let mut raw = shapes::cuboid(Vector3::new(0.035, 0.035, 0.06)).unwrap();
    for p in raw.positions.iter_mut() {
        p.z += 0.03;
    }
    let mesh = write_raw(&dir, "standing_box.obj", &raw);
    let png = dir.join("evaluate.png");
    let (code, stdout, stderr) = run(&[
        "evaluate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--points",
        "surface",
        "--candidates",
        "6",
        "--trials",
        "3",
        "--pfc-samples",
        "30",
        "--no-timing",
        "--json",
        "-",
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["collider"], "decomposition");
    assert_eq!(v["pool"], "executable");
    let candidates = v["candidates"].as_array().unwrap();
    assert!(!candidates.is_empty() && candidates.len() <= 6);
    let verdicts = v["verdicts"].as_object().unwrap();
    assert_eq!(verdicts.len(), grasp_metrics::Metric::NAMES.len() + 1);
    for c in candidates {
        let p = c["scores"]["pfc"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p), "{p}");
        let s = &c["simulated"];
        assert_eq!(s["valid"], 3);
        let rate = s["success_rate"].as_f64().unwrap();
        assert_eq!(rate, s["successes"].as_f64().unwrap() / 3.0);
    }
    // The top-5 mean of the probability of force closure is the mean rate of its 5 best.
    let mut by_pfc: Vec<&Value> = candidates.iter().collect();
    by_pfc.sort_by(|a, b| {
        let (x, y) = (a["scores"]["pfc"].as_f64(), b["scores"]["pfc"].as_f64());
        y.unwrap().total_cmp(&x.unwrap())
    });
    let top: Vec<f64> = by_pfc
        .iter()
        .take(5)
        .map(|c| c["simulated"]["success_rate"].as_f64().unwrap())
        .collect();
    let mean = top.iter().sum::<f64>() / top.len() as f64;
    let reported = verdicts["pfc"]["top5_mean_success"].as_f64().unwrap();
    assert!((reported - mean).abs() < 1e-12, "{reported} vs {mean}");
    assert!(
        stderr.contains("pfc"),
        "the summary goes to stderr: {stderr}"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let (code, _, stderr) = run(&[
        "evaluate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--candidates",
        "0",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("candidates must be at least 1"), "{stderr}");
}

/// Without an executable candidate, `evaluate` judges the refused ones, so that the exit 3
/// says whether the collision check was right: here a 2.4 cm post in a well of 8 mm walls
/// 15 cm tall, 1 cm from it. The narrow fingers span only the post and fit beside it nowhere;
/// in physics the gripper meets the walls on the way down.
#[test]
fn evaluate_judges_what_the_collision_check_refused_when_nothing_is_executable() {
    let dir = scratch("evaluate_well");
    let part =
        |size: Vector3<f64>, centre: Vector3<f64>| shapes::cuboid(size).unwrap().translated(centre);
    let mut raw = part(
        Vector3::new(0.024, 0.024, 0.06),
        Vector3::new(0.0, 0.0, 0.03),
    );
    let (inner, wall, h) = (0.022, 0.008, 0.15);
    for s in [-1.0, 1.0] {
        raw.append(part(
            Vector3::new(2.0 * (inner + wall), wall, h),
            Vector3::new(0.0, s * (inner + wall / 2.0), h / 2.0),
        ));
        raw.append(part(
            Vector3::new(wall, 2.0 * inner, h),
            Vector3::new(s * (inner + wall / 2.0), 0.0, h / 2.0),
        ));
    }
    let mesh = write_raw(&dir, "post_in_a_well.obj", &raw);
    let args = |pool: Option<&'static str>| {
        let mut a = vec![
            "evaluate".to_string(),
            "--mesh".into(),
            mesh.to_str().unwrap().into(),
            "--profile".into(),
            "physical".into(),
            "--candidates".into(),
            "3".into(),
            "--trials".into(),
            "2".into(),
            "--pfc-samples".into(),
            "10".into(),
            "--json".into(),
            "-".into(),
        ];
        if let Some(p) = pool {
            a.extend(["--pool".to_string(), p.into()]);
        }
        a
    };
    fn strs(a: &[String]) -> Vec<&str> {
        a.iter().map(String::as_str).collect()
    }
    let (code, stdout, stderr) = run(&strs(&args(None)));
    assert_eq!(code, 3, "{stderr}");
    assert!(
        stderr.contains("no executable candidate")
            && stderr.contains("of 3 candidates the collision check refused")
            && stderr.contains("0 hold in >= 80 % of trials (0 of 6 trials held)"),
        "{stderr}"
    );
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["pool"], "refused");
    let candidates = v["candidates"].as_array().unwrap();
    assert_eq!(candidates.len(), 3);
    for c in candidates {
        assert_eq!(c["simulated"]["successes"], 0);
        // On the post, approached from above.
        assert!(f64::abs(c["width"].as_f64().unwrap() - 0.024) < 2e-3);
        assert!(c["X_OG"][2][2].as_f64().unwrap() < -0.9, "{}", c["X_OG"]);
    }
    // Asked for, the refused pool is judged and the run succeeds; the default pool is named.
    let (code, stdout, stderr) = run(&strs(&args(Some("refused"))));
    assert_eq!(code, 0, "{stderr}");
    let asked: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(asked["pool"], "refused");
    assert_eq!(asked["candidates"], v["candidates"]);
    assert!(stderr.contains("3 refused candidates"), "{stderr}");
}

#[test]
fn a_plan_for_the_object_at_rest_is_simulated_at_rest() {
    let dir = scratch("rest");
    // A 3 x 3 x 8 cm bar modelled leaning 40 degrees, past its balance angle of 20.6 degrees:
    // the physical profile plans for it lying on its side, and says so.
    let raw = shapes::cuboid(Vector3::new(0.03, 0.03, 0.08)).unwrap();
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 40f64.to_radians());
    let leaning = mesh_sampling::RawMesh::new(
        raw.positions.iter().map(|p| tilt * p).collect(),
        raw.triangles.clone(),
    );
    let mesh = write_raw(&dir, "leaning_bar.obj", &leaning);
    let plan = dir.join("plan.json");
    let (code, _, stderr) = run(&[
        "plan",
        "--mesh",
        mesh.to_str().unwrap(),
        "--profile",
        "physical",
        "--quiet",
        "--json",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert_eq!(p["params"]["placement"], "rest");
    assert_eq!(p["rest"]["pivots"], 1);
    // Lying on a 3 x 8 cm side: the centre 1.5 cm up and 1.5 cm inside the support's edges.
    assert!(
        (p["rest"]["height"].as_f64().unwrap() - 0.015).abs() < 1e-9,
        "{}",
        p["rest"]
    );
    assert!(
        (p["rest"]["margin"].as_f64().unwrap() - 0.015).abs() < 1e-9,
        "{}",
        p["rest"]
    );
    // The resting down direction is the bar's side, turned 40 degrees off O's -z.
    let d = &p["rest"]["down_O"];
    let down = Vector3::new(
        d[0].as_f64().unwrap(),
        d[1].as_f64().unwrap(),
        d[2].as_f64().unwrap(),
    );
    assert!(
        (down.angle(&-Vector3::z()).to_degrees() - 50.0).abs() < 1e-6,
        "{down}"
    );

    let (code, stdout, stderr) = run(&[
        "simulate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--grasps",
        plan.to_str().unwrap(),
        "--trials",
        "4",
        "--no-half-step",
        "--json",
        "-",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["placement"], "rest");
    // The trials start with the bar on its side, the grasps turned with it: they hold.
    let grasps = v["grasps"].as_array().unwrap();
    let held: u64 = grasps
        .iter()
        .map(|g| g["successes"].as_u64().unwrap())
        .sum();
    let tried: u64 = grasps.iter().map(|g| g["trials"].as_u64().unwrap()).sum();
    assert!(held * 10 >= tried * 8, "{held} of {tried} held: {stdout}");

    // A bad resting record is refused with its field named.
    let mut bad = p.clone();
    bad["rest"]["R_TO_xyzw"] = json!([0.0, 0.0, 0.0, 2.0]);
    let bad_plan = dir.join("bad_plan.json");
    std::fs::write(&bad_plan, bad.to_string()).unwrap();
    let (code, _, stderr) = run(&[
        "simulate",
        "--mesh",
        mesh.to_str().unwrap(),
        "--grasps",
        bad_plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("rest.R_TO_xyzw: expected a unit quaternion"),
        "{stderr}"
    );
}
