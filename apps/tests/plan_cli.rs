//! End-to-end tests of `baxter-grasp plan`, `score` and `compare` on procedural shapes and
//! on the real meshes in `../shared/fixtures`.
//!
//! Every returned grasp is re-checked here with the library crates themselves: contacts on the
//! surface, width within bounds, both contacts 0.03 m above the table, the swept collision
//! check passing at the reported roll angle, and scores sorted.

use std::path::{Path, PathBuf};

use gripper_collision::{
    Checks, ContactPair, Method, ObjectGeometry, ParallelGripper, TablePlane, check_roll,
};
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Matrix4, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

mod common;
use common::{Run, fixture, run, tmp, write_obj};

fn plan_json(mesh: &Path, extra: &[&str]) -> (Run, Value) {
    let mesh = mesh.to_str().unwrap();
    let mut args = vec!["plan", "--mesh", mesh, "--json", "-", "--quiet"];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert!(
        r.code == 0 || r.code == 3,
        "plan {mesh} {extra:?} exited {}: {}",
        r.code,
        r.stderr
    );
    let v: Value = serde_json::from_str(&r.stdout)
        .unwrap_or_else(|e| panic!("plan {mesh}: bad JSON ({e}): {}", r.stdout));
    (r, v)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn p3(v: &Value) -> Point3<f64> {
    Point3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

/// Checks every invariant of a `plan` result against the mesh it came from; returns the number
/// of grasps.
fn check_plan(mesh_path: &Path, scale: f64, json: &Value) -> usize {
    let mesh = MeshSurface::load(
        mesh_path,
        &LoadOptions::new().with_scale(scale),
        &RepairOptions::default(),
    )
    .unwrap();
    // A plan for the object at rest (the physical profile) planned in the table frame T of
    // that pose and returned its grasps in O: every check below is made in T.
    let X_TO = match json["rest"]["R_TO_xyzw"].as_array() {
        Some(q) => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_quaternion(Quaternion::new(
                f(&q[3]),
                f(&q[0]),
                f(&q[1]),
                f(&q[2]),
            )),
        ),
        None => Isometry3::identity(),
    };
    let mesh = mesh.transformed(&X_TO);
    let params = &json["params"];
    let (w_min, w_max) = (f(&params["min_width"]), f(&params["max_width"]));
    let n = params["orientations"].as_u64().unwrap() as usize;
    let table = mesh.lowest_z();
    assert!((f(&params["table_z"]) - table).abs() < 1e-12);
    assert!(f(&params["rho"]) > 0.0);
    let higher = params["metric"] != "min-friction";
    let object = ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles()).unwrap();
    let gp = &params["gripper"];
    let mut gparams = *ParallelGripper::baxter().params();
    gparams.opening_min = f(&gp["opening_min"]);
    gparams.opening_max = f(&gp["opening_max"]);
    gparams.stroke = f(&gp["stroke"]);
    gparams.contact_depth = f(&gp["contact_depth"]);
    let gripper = ParallelGripper::new(gparams).unwrap();
    let min_height = f(&params["min_height"]);
    let clearance = f(&params["table_clearance"]);
    let checks = Checks::swept(&object)
        .with_table(TablePlane::Height(table + clearance))
        .unwrap()
        .with_orientations(n)
        .unwrap();
    let grasps = json["grasps"].as_array().unwrap();
    let mut last: Option<f64> = None;
    for (i, g) in grasps.iter().enumerate() {
        let c = [X_TO * p3(&g["contacts"][0]), X_TO * p3(&g["contacts"][1])];
        for (k, p) in c.iter().enumerate() {
            let d = mesh.project_point(p).unwrap().distance();
            assert!(d <= 1e-6, "grasp {i} contact {k} is {d} m off the surface");
            assert!(
                p.z >= table + min_height - 1e-12,
                "grasp {i} contact {k} at z {} is below table {table} + {min_height}",
                p.z
            );
            let n_out: Vector3<f64> = X_TO * p3(&g["normals"][k]).coords;
            assert!((n_out.norm() - 1.0).abs() < 1e-9);
            // Outward: a step along the normal leaves the solid.
            if mesh.is_closed() {
                let out = p + n_out * 1e-4;
                let sd = mesh.project_point(&out).unwrap().signed_distance;
                assert!(sd > 0.0, "grasp {i} normal {k} points inward ({sd})");
            }
        }
        let width = f(&g["width"]);
        assert!((width - (c[1] - c[0]).norm()).abs() < 1e-12);
        assert!(
            (w_min..=w_max).contains(&width),
            "grasp {i} width {width} outside [{w_min}, {w_max}]"
        );
        let roll = g["roll_index"].as_u64().unwrap() as usize;
        assert!(roll < n);
        let theta = std::f64::consts::TAU * roll as f64 / n as f64;
        assert!((f(&g["roll_angle"]) - theta).abs() < 1e-12);
        let grasp = ContactPair::new(c[0], c[1]).unwrap();
        // The plan's own check: swept, the approach alone (the physical profile's), or the
        // course's segments (no table).
        let report = if params["collision"] == "swept" {
            check_roll(&grasp, &gripper, &checks, theta)
        } else if params["collision"] == "approach" {
            // Fingers that reach past the contacts stop short of them over the table, down to
            // the fingertip's own reach.
            let backoff = (gparams.contact_depth - grasp_planner::PAD_TIP_REACH).max(0.0);
            let approach = checks
                .with_method(Method::Approach)
                .with_table_backoff(backoff)
                .unwrap();
            check_roll(&grasp, &gripper, &approach, theta)
        } else {
            let seg = Checks::segments(&object).with_orientations(n).unwrap();
            check_roll(&grasp, &gripper, &seg, theta)
        };
        assert!(
            report.is_feasible(),
            "grasp {i} collides at roll {roll}: {:?}",
            report.collisions
        );
        let X = X_TO.to_homogeneous() * Matrix4::from_fn(|r, col| f(&g["X_OG"][r][col]));
        assert!((X - report.X_OG.to_homogeneous()).norm() < 1e-12);
        let s = f(&g["score"]);
        let ns = f(&g["normalized_score"]);
        assert!((0.0..=1.0 + 1e-12).contains(&ns), "normalised {ns}");
        if let Some(prev) = last {
            if higher {
                assert!(s <= prev, "scores not sorted: {prev} then {s}");
            } else {
                assert!(s >= prev, "scores not sorted: {prev} then {s}");
            }
        }
        last = Some(s);
    }
    let c = &json["counts"];
    assert_eq!(c["feasible"].as_u64().unwrap() as usize, grasps.len());
    assert!(c["scored"].as_u64().unwrap() >= grasps.len() as u64);
    grasps.len()
}

#[test]
fn plan_pawn_fixture_with_the_course_profile() {
    let pawn = fixture("course/pawn.obj");
    let (r, json) = plan_json(&pawn, &["--profile", "course"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let n = check_plan(&pawn, 1.0, &json);
    // The swept check rejects ~95% of the pawn's candidate pairs; checking down the ranking
    // finds all 5 in the first round.
    assert_eq!(n, 5);
    assert_eq!(json["stop"], "found_top");
    assert_eq!(json["counts"]["rounds"], 1);
    let c = &json["counts"];
    assert!(c["collision_rejected"].as_u64().unwrap() > 20, "{c}");
    // Batches of 8 may check a few feasible grasps past the fifth, never fewer than 5.
    let passed =
        c["collision_checked"].as_u64().unwrap() - c["collision_rejected"].as_u64().unwrap();
    assert!((5..5 + 8).contains(&passed), "{c}");

    // The course's literal rule checks only the current top 5 per round and runs out of rounds.
    let (r, course) = plan_json(&pawn, &["--profile", "course", "--check-depth", "top"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let m = check_plan(&pawn, 1.0, &course);
    let c = &course["counts"];
    assert!(m < 5, "{c}");
    assert_eq!(course["stop"], "round_limit");
    assert_eq!(course["params"]["check_depth"], "top");
    assert!(c["collision_checked"].as_u64().unwrap() <= 5 * c["rounds"].as_u64().unwrap());
    // Its best grasp was drawn in round 1 like until-top's, so both agree on it.
    assert_eq!(
        course["grasps"][0]["contacts"],
        json["grasps"][0]["contacts"]
    );
    let p = &json["params"];
    assert_eq!(p["metric"], "robust-force-closure");
    assert_eq!(p["samples"], 1000);
    assert_eq!(p["pairs"], 500);
    assert_eq!(p["orientations"], 100);
    assert_eq!(p["collision"], "swept");
    assert_eq!(p["min_width"], 0.01);
    assert_eq!(p["max_width"], 0.04);
    assert_eq!(p["gripper"]["model"], "baxter-electric-narrow");
    assert_eq!(p["check_depth"], "until-top");
    assert_eq!(json["counts"]["sampled"], 1000);
    assert!(json["mesh_report"]["flipped"].as_bool().unwrap());
    assert!(f(&json["grasps"][0]["score"]) > 0.0);
    for stage in ["load", "sample", "score", "collision", "planning", "total"] {
        assert!(f(&json["timing_ms"][stage]) >= 0.0);
    }
}

#[test]
fn plan_procedural_shapes_with_every_sampler_and_metric() {
    let pawn = write_obj(&shapes::pawn(0.15, 32).unwrap(), "pawn.obj");
    let cyl = write_obj(&shapes::cylinder(0.015, 0.12, 32).unwrap(), "cylinder.obj");
    let bar = write_obj(
        &shapes::cuboid(Vector3::new(0.03, 0.025, 0.12)).unwrap(),
        "bar.obj",
    );
    let cases: [(&PathBuf, &[&str]); 7] = [
        (&pawn, &["--samples", "300", "--pairs", "150"]),
        (
            &pawn,
            &[
                "--points",
                "surface",
                "--samples",
                "400",
                "--pairs",
                "100",
                "--metric",
                "ferrari-canny",
            ],
        ),
        (
            &cyl,
            &[
                "--sampler",
                "antipodal",
                "--pairs",
                "100",
                "--metric",
                "exact-epsilon",
            ],
        ),
        (
            &cyl,
            &[
                "--points",
                "surface",
                "--samples",
                "300",
                "--pairs",
                "100",
                "--metric",
                "gravity",
            ],
        ),
        (
            &bar,
            &[
                "--points",
                "surface",
                "--samples",
                "300",
                "--pairs",
                "100",
                "--metric",
                "force-closure",
            ],
        ),
        (
            &bar,
            &[
                "--sampler",
                "antipodal",
                "--pairs",
                "60",
                "--metric",
                "min-friction",
                "--top",
                "3",
            ],
        ),
        (
            &pawn,
            &[
                "--samples",
                "300",
                "--pairs",
                "100",
                "--collision",
                "segments",
                "--orientations",
                "36",
            ],
        ),
    ];
    for (mesh, extra) in cases {
        // The course profile's samplers, point sources and metrics.
        let extra = [&["--profile", "course"], extra].concat();
        let (r, json) = plan_json(mesh, &extra);
        assert_eq!(r.code, 0, "{extra:?}: {}", r.stderr);
        let n = check_plan(mesh, 1.0, &json);
        assert!(n >= 1, "{extra:?}");
        if extra.contains(&"antipodal") {
            assert_eq!(json["counts"]["sampled"], 0);
        }
    }
}

#[test]
fn same_seed_gives_byte_identical_json_and_another_seed_does_not() {
    let pawn = write_obj(&shapes::pawn(0.15, 32).unwrap(), "pawn-seed.obj");
    let m = pawn.to_str().unwrap();
    let args = |seed: &'static str| {
        vec![
            "plan",
            "--mesh",
            m,
            "--samples",
            "300",
            "--pairs",
            "100",
            "--seed",
            seed,
            "--json",
            "-",
            "--quiet",
            "--no-timing",
        ]
    };
    let a = run(&args("7"));
    let b = run(&args("7"));
    let c = run(&args("8"));
    assert_eq!(a.code, 0, "{}", a.stderr);
    assert!(!a.stdout.contains("timing_ms"));
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    // With timing the rest is still identical.
    let strip = |s: &str| {
        let mut v: Value = serde_json::from_str(s).unwrap();
        v.as_object_mut().unwrap().remove("timing_ms");
        v
    };
    let mut with = args("7");
    with.pop();
    let d = run(&with);
    assert_eq!(strip(&d.stdout), strip(&a.stdout));
}

#[test]
fn bad_files_and_flags_exit_2_naming_the_problem() {
    let pawn = fixture("course/pawn.obj");
    let p = pawn.to_str().unwrap();
    let txt = tmp("mesh.txt");
    std::fs::write(&txt, "hello").unwrap();
    let garbage = tmp("garbage.obj");
    std::fs::write(&garbage, "v 0 0 0\nv 1 0 0\nf 1 2 x\n").unwrap();
    let cases: [(&[&str], &str); 17] = [
        (&["plan", "--mesh", "/nonexistent/pawn.obj"], "not found"),
        (
            &["plan", "--mesh", txt.to_str().unwrap()],
            "unsupported mesh format",
        ),
        (
            &["plan", "--mesh", garbage.to_str().unwrap()],
            "garbage.obj",
        ),
        (&["plan", "--mesh", p, "--mu", "-0.3"], "mu"),
        (&["plan", "--mesh", p, "--metric", "best"], "--metric"),
        (
            &[
                "plan",
                "--mesh",
                p,
                "--min-width",
                "0.05",
                "--max-width",
                "0.02",
            ],
            "--min-width",
        ),
        // The pair sampler's point count (the course profile's).
        (
            &["plan", "--mesh", p, "--profile", "course", "--samples", "1"],
            "--samples",
        ),
        (
            &["plan", "--mesh", p, "--table-clearance", "-0.01"],
            "--table-clearance",
        ),
        (&["plan", "--mesh", p, "--rho", "-1"], "--rho"),
        (&["plan", "--mesh", p, "--scale", "0"], "scale"),
        (&["plan", "--mesh", p, "--facets", "2"], "facets"),
        (&["plan", "--mesh", p, "--top", "0"], "--top"),
        (&["plan", "--mesh", p, "--mass", "0"], "--mass"),
        (&["plan"], "--mesh"),
        (
            &["score", "--mesh", p, "--grasps", "/nonexistent.json"],
            "--grasps",
        ),
        (
            &["score", "--mesh", p, "--grasps", txt.to_str().unwrap()],
            "expected",
        ),
        (&["compare", "--mesh", "/nonexistent/pawn.obj"], "not found"),
    ];
    for (args, needle) in cases {
        let r = run(args);
        assert_eq!(r.code, 2, "{args:?}: exit {} stderr {}", r.code, r.stderr);
        assert!(
            r.stderr.to_lowercase().contains(&needle.to_lowercase()),
            "{args:?}: message does not name {needle:?}: {}",
            r.stderr
        );
    }
}

#[test]
fn every_fixture_mesh_is_planned_or_refused_with_a_reason() {
    let files = [
        ("course/pawn.obj", 1.0),
        ("course/nozzle.obj", 1.0),
        ("course/gearbox.obj", 1.0),
        ("ycb/004_sugar_box.obj", 1.0),
        ("ycb/006_mustard_bottle.obj", 1.0),
        ("trimesh/fuze.obj", 1.0),
        ("trimesh/rabbit.obj", 1.0),
        ("trimesh/featuretype.STL", 0.0254),
        ("trimesh/angle_block.STL", 0.0254),
        ("trimesh/idler_riser.STL", 0.0254),
        ("trimesh/busted.STL", 1.0),
        ("trimesh/soup.stl", 1.0),
        ("trimesh/teapot.stl", 1.0),
    ];
    let mut planned = 0;
    for (rel, scale) in files {
        let path = fixture(rel);
        let s = scale.to_string();
        let r = run(&[
            "plan",
            "--mesh",
            path.to_str().unwrap(),
            "--scale",
            &s,
            "--points",
            "surface",
            "--samples",
            "300",
            "--pairs",
            "60",
            "--max-rounds",
            "2",
            "--json",
            "-",
            "--quiet",
        ]);
        assert_ne!(r.code, 101, "{rel} panicked: {}", r.stderr);
        match r.code {
            0 => {
                let json: Value = serde_json::from_str(&r.stdout).unwrap();
                assert!(check_plan(&path, scale, &json) >= 1, "{rel}");
                planned += 1;
            }
            2 | 3 => assert!(
                r.stderr.contains("error:"),
                "{rel}: no reason: {}",
                r.stderr
            ),
            c => panic!("{rel}: exit {c}: {}", r.stderr),
        }
    }
    // Seven fit the 1-4 cm gripper with these small budgets; the rest are refused with reasons.
    assert!(planned >= 7, "only {planned} fixtures planned");
}

#[test]
fn score_reads_plan_output_and_emits_wrenches() {
    let pawn = write_obj(&shapes::pawn(0.15, 32).unwrap(), "pawn-score.obj");
    let m = pawn.to_str().unwrap();
    let planned = tmp("planned.json");
    let r = run(&[
        "plan",
        "--mesh",
        m,
        "--samples",
        "300",
        "--pairs",
        "100",
        "--json",
        planned.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&planned).unwrap()).unwrap();
    let r = run(&[
        "score",
        "--mesh",
        m,
        "--grasps",
        planned.to_str().unwrap(),
        "--emit-wrenches",
        "--json",
        "-",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let scored: Value = serde_json::from_str(&r.stdout).unwrap();
    let grasps = scored["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), plan["grasps"].as_array().unwrap().len());
    assert_eq!(scored["params"]["rho"], plan["params"]["rho"]);
    for (g, p) in grasps.iter().zip(plan["grasps"].as_array().unwrap()) {
        for k in 0..2 {
            assert!(f(&g["projection_distance"][k]) < 1e-9);
            assert!((p3(&g["contacts"][k]) - p3(&p["contacts"][k])).norm() < 1e-9);
        }
        for name in [
            "force_closure",
            "force_closure_span",
            "force_closure_qp",
            "min_friction",
            "gravity_resistance",
            "gravity_margin",
            "ferrari_canny",
            "epsilon",
            "epsilon_linf",
            "robust_force_closure",
        ] {
            assert!(g["scores"].get(name).is_some(), "missing {name}");
        }
        // mu 0.5, 8 facets, gamma 0.1: 2 contacts x 8 edges x 2 torsion signs.
        let rows = g["wrench_generators"].as_array().unwrap();
        assert_eq!(rows.len(), 6);
        assert!(rows.iter().all(|r| r.as_array().unwrap().len() == 32));
        assert_eq!(g["rho"], plan["params"]["rho"]);
        // The force line test is a 0/1 indicator.
        let fc = f(&g["scores"]["force_closure"]);
        assert!(fc == 0.0 || fc == 1.0);
    }
    // Points off the surface are projected, and the distance is reported.
    let off = tmp("off.json");
    std::fs::write(
        &off,
        r#"{"grasps":[{"contacts":[[0.2,0.0,0.1],[-0.2,0.0,0.1]]}]}"#,
    )
    .unwrap();
    let r = run(&[
        "score",
        "--mesh",
        m,
        "--grasps",
        off.to_str().unwrap(),
        "--json",
        "-",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(f(&v["grasps"][0]["projection_distance"][0]) > 0.1);
    assert!(v["grasps"][0].get("wrench_generators").is_none());
    let one = tmp("one.json");
    std::fs::write(&one, r#"{"grasps":[{"contacts":[[0.2,0.0,0.1]]}]}"#).unwrap();
    let r = run(&["score", "--mesh", m, "--grasps", one.to_str().unwrap()]);
    r.assert_exit(2, &["expected 2"]);
}

#[test]
fn compare_table_and_rank_correlations() {
    let pawn = write_obj(&shapes::pawn(0.15, 32).unwrap(), "pawn-compare.obj");
    let r = run(&[
        "compare",
        "--mesh",
        pawn.to_str().unwrap(),
        "--samples",
        "300",
        "--pairs",
        "80",
        "--top",
        "3",
        "--json",
        "-",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    let table = v["table"].as_array().unwrap();
    assert!(!table.is_empty());
    for row in table {
        assert_eq!(row["object"], "pawn-compare");
        let t = row["trial"].as_u64().unwrap();
        assert!((1..=3).contains(&t));
        // The selecting metric's own column repeats the score.
        let m = row["metric"].as_str().unwrap();
        let own = &row["scores"][m];
        if !own.is_null() {
            assert!((f(own) - f(&row["score"])).abs() < 1e-12, "{m}");
        }
    }
    let a = &v["agreement"];
    assert_eq!(a["metrics"].as_array().unwrap().len(), 6);
    let rho = a["spearman"].as_array().unwrap();
    for (i, row) in rho.iter().enumerate() {
        let d = &row[i];
        assert!(d.is_null() || (f(d) - 1.0).abs() < 1e-12);
        for (j, x) in row.as_array().unwrap().iter().enumerate() {
            assert_eq!(x, &rho[j][i]);
            if !x.is_null() {
                assert!((-1.0..=1.0 + 1e-12).contains(&f(x)));
            }
        }
    }
    // Force closure (line test) and minimum friction agree in direction: every line-test
    // grasp needs mu_min < 0.5, every other one more.
    let idx = |n: &str| {
        a["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .position(|x| x == n)
            .unwrap()
    };
    let fc_mu = f(&rho[idx("force-closure")][idx("min-friction")]);
    assert!(fc_mu > 0.0, "{fc_mu}");
    // The human summary is a table like the course's.
    assert!(r.stderr.contains("object") && r.stderr.contains("trial"));
}

#[test]
fn svg_picture_is_written() {
    let pawn = write_obj(&shapes::pawn(0.15, 24).unwrap(), "pawn-svg.obj");
    let svg = tmp("plan.svg");
    let png = tmp("plan.png");
    let r = run(&[
        "plan",
        "--mesh",
        pawn.to_str().unwrap(),
        "--samples",
        "200",
        "--pairs",
        "80",
        "--top",
        "2",
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg"));
    assert!(s.trim_end().ends_with("</svg>"));
    // Mesh triangles, two gripper fingers and a palm per view, two contacts per view.
    assert!(s.matches("<polygon").count() > 100);
    assert_eq!(s.matches("<circle").count(), 2 * 2 * 2);
    assert!(s.contains("side") && s.contains("top view"));
    // The PNG is the same picture: the SVG's size, the contacts' red drawn, mostly background.
    let img = image::open(&png).unwrap().to_rgba8();
    let w: u32 = s
        .split("width=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let h: u32 = s
        .split("height=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(img.dimensions(), (w, h));
    let red = img
        .pixels()
        .filter(|p| p.0 == [0xd3, 0x2f, 0x2f, 0xff])
        .count();
    assert!(red > 8 * 20, "only {red} contact pixels");
    let white = img
        .pixels()
        .filter(|p| p.0 == [0xff, 0xff, 0xff, 0xff])
        .count();
    assert!(white > (w * h / 3) as usize && white < (w * h) as usize);
}

#[test]
fn human_summary_goes_to_stdout_without_json() {
    let pawn = write_obj(&shapes::pawn(0.15, 24).unwrap(), "pawn-summary.obj");
    let r = run(&[
        "plan",
        "--mesh",
        pawn.to_str().unwrap(),
        "--samples",
        "200",
        "--pairs",
        "80",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("feasible grasps"), "{}", r.stdout);
    assert!(r.stdout.contains("#1 score"));
    let q = run(&[
        "plan",
        "--mesh",
        pawn.to_str().unwrap(),
        "--samples",
        "200",
        "--pairs",
        "80",
        "--quiet",
    ]);
    assert_eq!(q.code, 0);
    assert!(q.stdout.is_empty() && q.stderr.is_empty());
}

#[test]
fn compare_simulate_correlates_every_metric_with_physics_trials() {
    let nozzle = fixture("course/nozzle.obj");
    let r = run(&[
        "compare",
        "--mesh",
        nozzle.to_str().unwrap(),
        "--points",
        "surface",
        "--top",
        "4",
        "--simulate",
        "--trials",
        "4",
        "--json",
        "-",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    let table = v["table"].as_array().unwrap();
    let sim = &v["simulation"];
    assert_eq!(sim["trials"], 4);
    // The nozzle's decomposition fills its hollows (volume ratio 1.7): the default collider
    // is then the exact mesh, and the report says why.
    assert_eq!(sim["collider"], "mesh");
    let note = sim["collider_note"].as_str().unwrap();
    assert!(
        note.contains("volume ratio 1.") && note.contains("> 1.1"),
        "{note}"
    );
    assert_eq!(f(&sim["mass"]), 0.25);
    // Rows of the same contacts share one simulation; distinct grasps are counted once.
    let mut distinct: Vec<(&Value, &Value)> = Vec::new();
    for row in table {
        let s = &row["simulated"];
        let (k, valid) = (
            s["successes"].as_u64().unwrap(),
            s["valid"].as_u64().unwrap(),
        );
        assert!(k <= valid && valid <= 4, "{s}");
        if valid > 0 {
            assert!((f(&s["rate"]) - k as f64 / valid as f64).abs() < 1e-12);
            let (lo, hi) = (f(&s["wilson_95"][0]), f(&s["wilson_95"][1]));
            assert!(lo <= f(&s["rate"]) && f(&s["rate"]) <= hi);
        }
        match distinct.iter().find(|(c, _)| *c == &row["contacts"]) {
            Some((_, first)) => assert_eq!(*first, s),
            None => distinct.push((&row["contacts"], s)),
        }
    }
    assert_eq!(sim["grasps"].as_u64().unwrap() as usize, distinct.len());
    let corr = sim["correlations"].as_object().unwrap();
    assert_eq!(corr.len(), 6);
    for (m, c) in corr {
        assert!(c["n"].as_u64().unwrap() as usize <= distinct.len(), "{m}");
        if c["rho"].is_null() {
            assert!(c["reason"].as_str().unwrap().len() > 10, "{m}: {c}");
        } else {
            let (rho, lo, hi) = (f(&c["rho"]), f(&c["ci_95"][0]), f(&c["ci_95"][1]));
            assert!(
                (-1.0..=1.0).contains(&rho) && lo <= rho && rho <= hi,
                "{m}: {c}"
            );
        }
    }
}

#[test]
fn fewer_vertices_than_samples_uses_each_vertex_once_and_warns() {
    // A 32-sided procedural pawn has far fewer than the default 1000 vertices.
    let raw = shapes::pawn(0.15, 32).unwrap();
    let vertices = MeshSurface::from_raw(raw.clone(), &RepairOptions::default())
        .unwrap()
        .vertices()
        .len();
    assert!(vertices < 1000, "{vertices}");
    let pawn = write_obj(&raw, "pawn-few-vertices.obj");
    // The course profile's pair sampler draws its points from the vertices.
    let (r, json) = plan_json(&pawn, &["--profile", "course"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(json["counts"]["sampled"], vertices);
    assert_eq!(json["params"]["samples"], 1000);
    let warning = format!(
        "samples: asked for 1000 vertices but the mesh has only {vertices}; all {vertices} were used once"
    );
    assert!(
        json["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w == &warning),
        "{}",
        json["warnings"]
    );
    assert!(check_plan(&pawn, 1.0, &json) >= 1);
}

#[test]
fn the_height_filter_comes_from_the_fingers_and_the_course_keeps_3_cm() {
    // A 4 x 2.5 x 2.4 cm block: no point on it is 3 cm above the table.
    let block = write_obj(
        &shapes::cuboid(Vector3::new(0.04, 0.025, 0.024)).unwrap(),
        "low-block.obj",
    );
    // The physical profile (the default): the pads' tips reach 3.5 mm past the contacts, so
    // a contact needs that above the 5 mm clearance.
    let (r, json) = plan_json(&block, &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!((f(&json["params"]["min_height"]) - 0.0085).abs() < 1e-12);
    assert!(check_plan(&block, 1.0, &json) >= 1);
    let (r, json) = plan_json(&block, &["--profile", "course", "--points", "surface"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // Fingertips at the contacts (contact depth 0): the height needed is the 5 mm clearance.
    assert_eq!(f(&json["params"]["min_height"]), 0.005);
    assert_eq!(f(&json["params"]["table_clearance"]), 0.005);
    assert!(check_plan(&block, 1.0, &json) >= 1);
    // The course's 3 cm: nothing qualifies, and the reason names the flag.
    let (r, json) = plan_json(
        &block,
        &[
            "--profile",
            "course",
            "--points",
            "surface",
            "--min-height",
            "0.03",
        ],
    );
    r.assert_exit(3, &["--min-height 0.03 m", "lower --min-height"]);
    assert_eq!(json["grasps"].as_array().unwrap().len(), 0);
}

#[test]
fn the_wide_fingers_hold_a_5_cm_cube_across_its_faces() {
    let cube = write_obj(
        &shapes::cuboid(Vector3::new(0.05, 0.05, 0.05)).unwrap(),
        "cube-5cm.obj",
    );
    // With the physical profile (the default) the narrow fingers do not hold it: no two
    // faces are within their reach, and the reason says which fingers would.
    let (r, json) = plan_json(&cube, &[]);
    r.assert_exit(
        3,
        &[
            "0.050 x 0.050 x 0.050 m",
            "--fingers wide holds 0.03-0.075 m",
        ],
    );
    assert_eq!(json["grasps"].as_array().unwrap().len(), 0);
    // The wide fingers (3 cm closed, 7.5 cm open) hold it across two faces: widths from 2 mm
    // above the closed gap to 6 mm per side inside the open one.
    let (r, json) = plan_json(&cube, &["--fingers", "wide"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!((f(&json["params"]["min_width"]) - 0.032).abs() < 1e-12);
    assert!((f(&json["params"]["max_width"]) - 0.063).abs() < 1e-12);
    for g in json["grasps"].as_array().unwrap() {
        // On opposite faces: antiparallel normals, at least the 5 cm between them.
        let (n0, n1) = (p3(&g["normals"][0]).coords, p3(&g["normals"][1]).coords);
        assert!((n0 + n1).norm() < 1e-9, "{g}");
        assert!(f(&g["width"]) >= 0.05 - 1e-9, "{g}");
    }
    assert!(check_plan(&cube, 1.0, &json) >= 1);
    // The course's narrow fingers (0.01-0.04 m) can only pinch it across an edge.
    let (r, json) = plan_json(&cube, &["--profile", "course", "--points", "surface"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(json["params"]["fingers"], "narrow");
    let across_edges = |json: &Value| {
        json["grasps"]
            .as_array()
            .unwrap()
            .iter()
            .all(|g| f(&g["width"]) < 0.05 - 1e-6)
    };
    assert!(across_edges(&json));
    let (r, json) = plan_json(
        &cube,
        &[
            "--profile",
            "course",
            "--points",
            "surface",
            "--fingers",
            "wide",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(json["params"]["fingers"], "wide");
    assert_eq!(f(&json["params"]["min_width"]), 0.03);
    assert_eq!(f(&json["params"]["max_width"]), 0.075);
    assert_eq!(f(&json["params"]["gripper"]["opening_min"]), 0.03);
    // check_plan holds each width to the wide fingers' [0.03, 0.075] m.
    assert!(check_plan(&cube, 1.0, &json) >= 1);
}

#[test]
fn the_physical_profile_centres_the_pads_and_ranks_by_pfc() {
    let gearbox = fixture("course/gearbox.obj");
    // The physical profile is plan's default.
    let (r, json) = plan_json(&gearbox, &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let p = &json["params"];
    assert_eq!(
        (&p["profile"], &p["metric"]),
        (&"physical".into(), &"pfc".into())
    );
    assert_eq!(p["sampler"], "antipodal");
    // The open gripper's approach is its collision check (the jaws stop at the first touch).
    assert_eq!(p["collision"], "approach");
    // The pads' centre on the contacts; widths 2 mm above the 1 cm closed gap up to 6 mm per
    // side inside the 5.17 cm open fingers.
    assert_eq!(f(&p["gripper"]["contact_depth"]), 0.015);
    assert!((f(&p["min_width"]) - 0.012).abs() < 1e-12);
    assert!((f(&p["max_width"]) - (0.01 + 2.0 * 0.020_833 - 0.012)).abs() < 1e-12);
    // check_plan re-checks every grasp with the profile's gripper (fingertips 1.5 cm past).
    assert_eq!(check_plan(&gearbox, 1.0, &json), 5);
    for g in json["grasps"].as_array().unwrap() {
        // A probability over the 50 perturbed poses.
        let s = f(&g["score"]);
        assert!((0.0..=1.0).contains(&s) && (s * 50.0 - (s * 50.0).round()).abs() < 1e-9);
    }
    // A metric given with the profile ranks its candidates instead of the pfc.
    let (r, json) = plan_json(
        &gearbox,
        &["--profile", "physical", "--metric", "ferrari-canny"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(json["params"]["metric"], "ferrari-canny");
    assert!(check_plan(&gearbox, 1.0, &json) >= 1);
    // Bad noise is refused by name.
    let r = run(&[
        "plan",
        "--mesh",
        gearbox.to_str().unwrap(),
        "--profile",
        "physical",
        "--pose-sigma",
        "-0.001",
        "--quiet",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("--pose-sigma must be finite and >= 0"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_mesh_in_the_wrong_units_is_told_to_pass_scale() {
    // A "pawn" of 15 m: a file in millimetres read as metres.
    let huge = write_obj(&shapes::pawn(15.0, 32).unwrap(), "pawn-15m.obj");
    let (r, _) = plan_json(&huge, &[]);
    r.assert_exit(
        3,
        &["is the file in metres? --scale 0.001 reads millimetres"],
    );
}

#[test]
fn verify_sim_reranks_the_best_grasps_by_their_trials() {
    // A 3 x 3 x 8 cm bar standing on its end.
    let mesh = write_obj(
        &shapes::cuboid(Vector3::new(0.03, 0.03, 0.08)).unwrap(),
        "verify_bar.obj",
    );
    let (r, v) = plan_json(
        &mesh,
        &[
            "--profile",
            "physical",
            "--verify-sim",
            "4",
            "--verify-pool",
            "8",
            "--verify-budget",
            "120",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(v["params"]["verify_sim"], 4);
    let grasps = v["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 5);
    let lower: Vec<f64> = grasps
        .iter()
        .map(|g| f(&g["simulated"]["wilson_95"][0]))
        .collect();
    assert!(lower.windows(2).all(|w| w[0] >= w[1]), "{lower:?}");
    let mut ranks: Vec<u64> = grasps
        .iter()
        .map(|g| {
            assert_eq!(g["simulated"]["trials"], 4);
            g["simulated"]["planned_rank"].as_u64().unwrap()
        })
        .collect();
    ranks.sort_unstable();
    ranks.dedup();
    assert_eq!(ranks.len(), 5, "five different grasps of the pool of 8");
    assert!(ranks.iter().all(|&k| k < 8));
    // Without the flag the grasps carry no trials.
    let (_, plain) = plan_json(&mesh, &["--profile", "physical"]);
    assert!(plain["grasps"][0].get("simulated").is_none());
    assert_eq!(plain["params"]["verify_sim"], 0);
    // A budget of 0 tries nothing: every grasp says so, in the planner's order.
    let (_, none) = plan_json(
        &mesh,
        &[
            "--profile",
            "physical",
            "--verify-sim",
            "4",
            "--verify-budget",
            "0",
        ],
    );
    let none = none["grasps"].as_array().unwrap();
    assert_eq!(none.len(), 5);
    assert!(none.iter().all(|g| g["simulated"].is_null()), "{none:?}");
    for budget in ["NaN", "-1"] {
        let bad = run(&[
            "plan",
            "--mesh",
            mesh.to_str().unwrap(),
            "--verify-sim",
            "4",
            "--verify-budget",
            budget,
        ]);
        bad.assert_exit(2, &["--verify-budget finite and >= 0"]);
    }
}
