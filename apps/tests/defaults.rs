//! The guard of the default path: every subcommand with only its required arguments on every
//! mesh in `../shared/fixtures` (the course objects, YCB, trimesh with `--scale 0.0254` for the
//! inch STL files, and all 100 of `random/` at `--scale 0.006`). Each run must exit 0, or 3
//! with a reason; never 2 (a default that refuses its own input) and never a crash or a hang.
//!
//! It runs the optimised binary only (`cargo test --release`, as `.ci/test` does): in a debug
//! build the physics trials alone would take most of an hour.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::{BIN, FIXTURES, camera_json, s, tmp};
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};

/// No single run may take longer: the slowest, `evaluate` with its defaults on the course
/// nozzle (75 candidates, 20 trials each on the exact mesh collider), takes about 60 s alone on
/// this project's 2-core machine and 130 s beside the other runs of this test.
const TIMEOUT: Duration = Duration::from_secs(420);

/// One fixture mesh and the `--scale` its units need.
struct Fixture {
    path: PathBuf,
    scale: Option<&'static str>,
}

fn fixtures() -> Vec<Fixture> {
    let mut out = Vec::new();
    let root = Path::new(FIXTURES);
    for dir in ["course", "ycb", "trimesh", "random"] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("{dir}: {e}"))
            .map(|e| e.unwrap().path())
            .filter(|p| {
                matches!(
                    p.extension().and_then(|e| e.to_str()),
                    Some("obj" | "stl" | "STL")
                )
            })
            .collect();
        paths.sort();
        for path in paths {
            // The fixtures README: the upper-case .STL CAD parts are in inches, random/ needs
            // 0.006 to be graspable; everything else is in metres or unitless.
            let scale = match (dir, path.extension().and_then(|e| e.to_str())) {
                ("random", _) => Some("0.006"),
                ("trimesh", Some("STL")) => Some("0.0254"),
                _ => None,
            };
            out.push(Fixture { path, scale });
        }
    }
    out
}

/// What one run did.
struct Outcome {
    code: Option<i32>,
    stderr: String,
    took: Duration,
}

/// Runs the binary with a deadline; a run past it is killed and reported with no exit code.
fn run_bounded(args: &[&str]) -> Outcome {
    let start = Instant::now();
    let mut child = Command::new(BIN)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start baxter-grasp");
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut text);
        text
    });
    let code = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Outcome {
        code,
        stderr: reader.join().unwrap(),
        took: start.elapsed(),
    }
}

/// The tally of one subcommand over the fixtures.
#[derive(Default)]
struct Tally {
    ok: usize,
    no_result: Vec<String>,
    slowest: Duration,
    total: Duration,
}

struct Report {
    tallies: Mutex<std::collections::BTreeMap<&'static str, Tally>>,
    failures: Mutex<Vec<String>>,
}

impl Report {
    /// Checks one run: exit 0 or 3 (with a reason on stderr), and the JSON it wrote parses.
    fn check(&self, command: &'static str, label: &str, outcome: &Outcome, json: &Path) {
        let mut failures = Vec::new();
        match outcome.code {
            Some(0) => {}
            Some(3) if outcome.stderr.contains("no feasible result: ") => {}
            Some(code) => failures.push(format!(
                "{command} {label}: exit {code}, expected 0 or 3 with a reason: {}",
                outcome.stderr.trim()
            )),
            None => failures.push(format!(
                "{command} {label}: killed after {:?} (limit {TIMEOUT:?})",
                outcome.took
            )),
        }
        match std::fs::read_to_string(json) {
            Ok(text) => {
                if let Err(e) = serde_json::from_str::<serde_json::Value>(&text) {
                    failures.push(format!("{command} {label}: the JSON does not parse: {e}"));
                }
            }
            // plan, simulate and the others write their JSON also when they find nothing.
            Err(e) if outcome.code.is_some() => {
                failures.push(format!("{command} {label}: no JSON written: {e}"));
            }
            Err(_) => {}
        }
        let mut tallies = self.tallies.lock().unwrap();
        let t = tallies.entry(command).or_default();
        match outcome.code {
            Some(0) => t.ok += 1,
            Some(3) => t
                .no_result
                .push(format!("{label}: {}", outcome.stderr.trim())),
            _ => {}
        }
        t.slowest = t.slowest.max(outcome.took);
        t.total += outcome.took;
        self.failures.lock().unwrap().extend(failures);
    }
}

/// `pick` needs the object's pose: the built-in demo's spot for the left arm, the mesh's lowest
/// point on a table 0.2 m below Baxter's base.
fn pose_file(fixture: &Fixture, dir: &Path) -> PathBuf {
    let scale = fixture.scale.map_or(1.0, |s| s.parse().unwrap());
    let mesh = MeshSurface::load(
        &fixture.path,
        &LoadOptions::new().with_scale(scale),
        &RepairOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", fixture.path.display()));
    let z = -0.2 - mesh.lowest_z();
    let path = dir.join("pose.json");
    std::fs::write(
        &path,
        format!(r#"{{"position": [0.70, 0.30, {z}], "quaternion_xyzw": [0, 0, 0, 1]}}"#),
    )
    .unwrap();
    path
}

fn every_command_on(fixture: &Fixture, index: usize, report: &Report) {
    let dir = tmp(&format!("fixture-{index}"));
    std::fs::create_dir_all(&dir).unwrap();
    let label = fixture
        .path
        .strip_prefix(FIXTURES)
        .unwrap_or(&fixture.path)
        .display()
        .to_string();
    let mesh = s(&fixture.path);
    let with_mesh = |command: &str, json: &Path| -> Vec<String> {
        let mut a = vec![command.to_string(), "--mesh".into(), mesh.into()];
        if let Some(scale) = fixture.scale {
            a.extend(["--scale".into(), scale.into()]);
        }
        a.extend(["--quiet".into(), "--json".into(), s(json).into()]);
        a
    };
    let go = |command: &'static str, extra: &[&str]| {
        let json = dir.join(format!("{command}.json"));
        let mut args = with_mesh(command, &json);
        args.extend(extra.iter().map(|x| x.to_string()));
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let outcome = run_bounded(&refs);
        report.check(command, &label, &outcome, &json);
        outcome
    };
    let planned = go("plan", &[]);
    let plan_json = dir.join("plan.json");
    if planned.code == Some(0) {
        // The plan's output is what `score` and `simulate` read; `simulate` gets its best grasp
        // only (a file of one grasp is as valid an input, and the physics trials of all five
        // would take most of this test's time).
        go("score", &["--grasps", s(&plan_json)]);
        let plan: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&plan_json).unwrap()).unwrap();
        let best = dir.join("best.json");
        std::fs::write(
            &best,
            serde_json::json!({ "grasps": [plan["grasps"][0]] }).to_string(),
        )
        .unwrap();
        go("simulate", &["--grasps", s(&best)]);
    }
    go("compare", &[]);
    // `evaluate` simulates 200 candidates 20 times each (about 20-60 s on a course object):
    // its defaults on the course objects, and on every other fixture the same run with few
    // candidates and trials, which exercises every stage on every mesh.
    if label.starts_with("course/") {
        go("evaluate", &[]);
    } else {
        go("evaluate", &["--candidates", "5", "--trials", "2"]);
    }
    let pose = pose_file(fixture, &dir);
    go("pick", &["--object-pose", s(&pose)]);
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs on the optimised binary: cargo test --release -p baxter-grasp --test defaults"
)]
fn every_subcommand_with_defaults_on_every_fixture() {
    let fixtures = fixtures();
    assert!(
        fixtures.len() >= 113,
        "expected the 113 fixture meshes of ../shared/fixtures, found {}",
        fixtures.len()
    );
    let report = Report {
        tallies: Mutex::default(),
        failures: Mutex::default(),
    };
    let start = Instant::now();

    // The two commands that take no mesh, once each.
    let dir = tmp("no-mesh");
    std::fs::create_dir_all(&dir).unwrap();
    let mut scene = cube_vision::render::random_scene(&cube_vision::render::ViewSpec::default(), 3);
    scene.solids.truncate(1);
    let image = dir.join("frame.png");
    cube_vision::render::render(&scene).save(&image).unwrap();
    let camera = dir.join("camera.json");
    std::fs::write(&camera, camera_json(&scene.camera)).unwrap();
    let json = dir.join("locate.json");
    let located = run_bounded(&[
        "locate-cube",
        "--image",
        s(&image),
        "--camera",
        s(&camera),
        "--quiet",
        "--json",
        s(&json),
    ]);
    report.check("locate-cube", "rendered scene", &located, &json);
    let json = dir.join("demo.json");
    let out = dir.join("demo");
    let demo = run_bounded(&["demo", "--out", s(&out), "--quiet", "--json", s(&json)]);
    report.check("demo", "built-in scene", &demo, &json);
    // `batch` takes folders: its defaults on the course and YCB folders, and on generated
    // objects (one shard of ten, so that the run stays short).
    for folder in ["course", "ycb"] {
        let json = dir.join(format!("batch-{folder}.json"));
        let meshes = Path::new(FIXTURES).join(folder);
        let out = dir.join(format!("batch-{folder}"));
        let run = run_bounded(&[
            "batch",
            "--meshes",
            s(&meshes),
            "--out",
            s(&out),
            "--quiet",
            "--json",
            s(&json),
        ]);
        report.check("batch", folder, &run, &json);
    }
    let generated = dir.join("generated");
    let json = dir.join("generate.json");
    let made = run_bounded(&[
        "generate-objects",
        "--out",
        s(&generated),
        "--quiet",
        "--json",
        s(&json),
    ]);
    report.check("generate-objects", "100 objects", &made, &json);
    let json = dir.join("batch-generated.json");
    let manifest = generated.join("manifest.jsonl");
    let run = run_bounded(&[
        "batch",
        "--manifest",
        s(&manifest),
        "--out",
        s(&dir.join("batch-generated")),
        "--shard",
        "0/10",
        "--quiet",
        "--json",
        s(&json),
    ]);
    report.check("batch", "generated objects, shard 0/10", &run, &json);

    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(f) = fixtures.get(i) else { break };
                    every_command_on(f, i, &report);
                }
            });
        }
    });

    let tallies = report.tallies.into_inner().unwrap();
    eprintln!(
        "{} fixtures, every subcommand with defaults, in {:.0} s on {threads} threads:",
        fixtures.len(),
        start.elapsed().as_secs_f64()
    );
    for (command, t) in &tallies {
        eprintln!(
            "  {command}: {} exit 0, {} exit 3, {:.0} s in all, slowest run {:.1} s",
            t.ok,
            t.no_result.len(),
            t.total.as_secs_f64(),
            t.slowest.as_secs_f64()
        );
        for reason in &t.no_result {
            eprintln!("    exit 3: {reason}");
        }
    }
    let failures = report.failures.into_inner().unwrap();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Every command ran: plan on every mesh, and the others at least once.
    assert_eq!(
        tallies["plan"].ok + tallies["plan"].no_result.len(),
        fixtures.len()
    );
    for command in [
        "score",
        "simulate",
        "compare",
        "evaluate",
        "pick",
        "locate-cube",
        "demo",
        "batch",
        "generate-objects",
    ] {
        let t = &tallies[command];
        assert!(t.ok > 0, "{command} never exited 0");
    }
    // On the course objects and YCB the defaults must find grasps, not just fail politely.
    assert!(
        tallies["plan"]
            .no_result
            .iter()
            .all(|r| !r.starts_with("course/") && !r.starts_with("ycb/"))
    );
}
