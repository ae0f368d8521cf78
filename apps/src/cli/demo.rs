//! `demo`: the whole system with no files and no robot. A pawn-like object and a red cube on a
//! table in front of the simulated Baxter; the cube is located in a rendered hand-camera image
//! (camera pose from the arm's FK and the hand-camera mount), grasps are planned for both, and
//! the left arm picks and places each. Prints a short report with per-stage timings and writes
//! pictures and the JSON report to an output folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use baxter_driver::Robot;
use baxter_pick::demo::{DemoError, DemoObject, DemoScene, PAWN_HEIGHT};
use baxter_pick::{ExecutionLog, PickError, PickSetup};
use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Point3};
use serde::Serialize;

use super::json::rows4;
use super::svg::plan_picture;
use crate::error::AppError;
use crate::pick::app_error;
use crate::pick::report::{ExecutionJson, PlacementJson};
use crate::pick::svg::PathPicture;

/// Arguments of `demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder for the pictures and the JSON report (created if missing).
    #[arg(long, default_value = "baxter-grasp-demo")]
    pub out: PathBuf,
    /// Seed of every random choice (same seed, same run).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// No report on standard output.
    #[arg(long)]
    pub quiet: bool,
    /// Also write the JSON report (the folder's `report.json`) to this file, or to standard
    /// output with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// Height of the built-in pawn (m).
    #[arg(long, default_value_t = PAWN_HEIGHT, allow_negative_numbers = true)]
    pub pawn_height: f64,
    /// Grasps planned per object.
    #[arg(long, default_value_t = 5)]
    pub top: usize,
    /// Grasps executed at most per object.
    #[arg(long, default_value_t = 5)]
    pub max_attempts: usize,
}

/// One stage's line in the report.
#[derive(Debug, Clone, Serialize)]
pub struct StageJson {
    /// Stage name.
    pub stage: &'static str,
    /// Wall time (ms).
    pub ms: f64,
    /// What it found or did.
    pub detail: String,
}

/// One object's pick in the report.
#[derive(Debug, Serialize)]
pub struct ObjectJson {
    /// Name.
    pub name: &'static str,
    /// Grasps planned.
    pub planned: usize,
    /// Pose used for planning the motion, 4x4 row-major.
    #[allow(non_snake_case)]
    pub X_BO: [[f64; 4]; 4],
    /// Chosen, rejected, waypoints, gripper events.
    #[serde(flatten)]
    pub execution: ExecutionJson,
    /// Where it ended.
    pub placement: PlacementJson,
    /// The pick's error, if any.
    pub error: Option<String>,
}

/// The demo's JSON report.
#[derive(Debug, Serialize)]
pub struct DemoJson {
    /// Stages in order.
    pub stages: Vec<StageJson>,
    /// The two picks.
    pub objects: Vec<ObjectJson>,
    /// Located cube centre (m, base) and its error against the truth (m).
    pub cube_located: [f64; 3],
    /// Location error (m).
    pub cube_location_error_m: f64,
    /// Whether both objects ended within 1 cm of their targets.
    pub success: bool,
    /// Files written.
    pub files: Vec<String>,
    /// Total wall time (ms).
    pub total_ms: f64,
}

/// The metric the demo ranks both objects by (the course's).
const DEMO_METRIC: &str = "robust-force-closure";

fn write(path: &Path, bytes: &[u8], files: &mut Vec<String>) -> Result<(), AppError> {
    std::fs::write(path, bytes)
        .map_err(|e| AppError::Failure(format!("cannot write {}: {e}", path.display())))?;
    files.push(path.display().to_string());
    Ok(())
}

/// baxter-pick's demo error as the CLI's: the pick's own class, else a failure.
fn demo_error(e: DemoError) -> AppError {
    match e {
        DemoError::Pick(e) => app_error(e),
        e => AppError::Failure(e.to_string()),
    }
}

/// Runs `demo`.
///
/// # Errors
/// [`AppError::NoFeasible`] when an object was not placed within 1 cm (pictures and report
/// are still written), [`AppError::Failure`] for output or simulation failures.
pub fn run(args: Args) -> Result<(), AppError> {
    let t_all = Instant::now();
    let mut stages: Vec<StageJson> = Vec::new();
    std::fs::create_dir_all(&args.out).map_err(|e| {
        AppError::Failure(format!(
            "cannot create output folder {}: {e}",
            args.out.display()
        ))
    })?;
    let mut files = Vec::new();
    let scene = DemoScene {
        pawn_height: args.pawn_height,
        seed: args.seed,
        top: args.top,
        max_attempts: args.max_attempts,
        ..DemoScene::default()
    };
    let demo = scene.run().map_err(demo_error)?;

    // The pawn and its pose as files, so that `plan`, `pick` and the others can be tried on
    // the demo's own object (the README's examples do).
    let pawn = &demo.pawn;
    write(
        &args.out.join("pawn.obj"),
        mesh_sampling::RawMesh::new(
            pawn.mesh.vertices().to_vec(),
            pawn.mesh.triangles().to_vec(),
        )
        .to_obj()
        .as_bytes(),
        &mut files,
    )?;
    write(
        &args.out.join("pawn_pose.json"),
        format!(
            "{}\n",
            serde_json::json!({ "X_BO": rows4(&pawn.X_BO_true) })
        )
        .as_bytes(),
        &mut files,
    )?;
    stages.push(StageJson {
        stage: "scene",
        ms: demo.timing.scene_s * 1e3,
        detail: format!(
            "pawn ({:.0} mm tall) at [{:.2}, {:.2}] m and a {:.0} mm red cube at [{:.2}, {:.2}] m on the table at z = {} m",
            scene.pawn_height * 1e3,
            scene.pawn_xy[0],
            scene.pawn_xy[1],
            scene.cube_edge * 1e3,
            scene.cube_xy[0],
            scene.cube_xy[1],
            scene.table_z
        ),
    });

    let png = args.out.join("hand_camera.png");
    demo.image
        .save(&png)
        .map_err(|e| AppError::Failure(format!("cannot write {}: {e}", png.display())))?;
    files.push(png.display().to_string());
    let camera_text = serde_json::to_string_pretty(&demo.camera.to_file_fields())
        .map_err(|e| AppError::Failure(format!("cannot serialise the camera: {e}")))?;
    write(
        &args.out.join("hand_camera.json"),
        format!("{camera_text}\n").as_bytes(),
        &mut files,
    )?;
    let X_BC = &demo.X_BC;
    stages.push(StageJson {
        stage: "camera",
        ms: demo.timing.camera_s * 1e3,
        detail: format!(
            "left hand camera at [{:.3}, {:.3}, {:.3}] m (FK + hand-camera mount), {}x{} image",
            X_BC.translation.x,
            X_BC.translation.y,
            X_BC.translation.z,
            demo.image.width(),
            demo.image.height()
        ),
    });
    let p_cube = demo.p_BCube;
    stages.push(StageJson {
        stage: "locate",
        ms: demo.timing.locate_s * 1e3,
        detail: format!(
            "cube at [{:.4}, {:.4}, {:.4}] m, yaw {:.1} deg ({:.1} mm from the truth)",
            p_cube.x,
            p_cube.y,
            p_cube.z,
            demo.cube_yaw.to_degrees(),
            demo.cube_location_error_m * 1e3
        ),
    });

    let chain = demo.robot.model().arm(demo.setup.arm);
    let mut picture = PathPicture {
        title: "demo: the left arm's path (pawn, then cube)".into(),
        table_z: scene.table_z,
        ..PathPicture::default()
    };
    for (o, colour) in [(&demo.pawn, "#9e9e9e"), (&demo.cube, "#ef9a9a")] {
        picture.objects.push((
            format!("{} before", o.name),
            placed(&o.mesh, &o.X_BO_true),
            colour,
        ));
    }
    let mut objects = Vec::new();
    let mut plans = Vec::new();
    for o in [&demo.pawn, &demo.cube] {
        let picked = report_object(o, &demo.setup)?;
        let (plan_stage, pick_stage) = if o.name == "pawn" {
            ("plan pawn", "pick pawn")
        } else {
            ("plan cube", "pick cube")
        };
        stages.push(StageJson {
            stage: plan_stage,
            ms: o.outcome.plan_time_s * 1e3,
            detail: picked.plan_detail,
        });
        stages.push(StageJson {
            stage: pick_stage,
            ms: o.outcome.execute_time_s * 1e3,
            detail: picked.pick_detail,
        });
        picture.add_log(o.name, chain, &picked.log);
        picture.objects.push((
            format!("{} after", o.name),
            placed(&o.mesh, &o.final_X_BO),
            "#43a047",
        ));
        objects.push(picked.json);
        plans.push(picked.plan);
    }

    // Pictures and report.
    let t = Instant::now();
    for (o, plan, file) in [
        (&demo.pawn, plans[0], "pawn_grasps.svg"),
        (&demo.cube, plans[1], "cube_grasps.svg"),
    ] {
        write(
            &args.out.join(file),
            plan_picture(&o.mesh, plan, &o.config, DEMO_METRIC).as_bytes(),
            &mut files,
        )?;
    }
    write(
        &args.out.join("arm_path.svg"),
        picture.render().as_bytes(),
        &mut files,
    )?;
    let report_path = args.out.join("report.json");
    files.push(report_path.display().to_string());
    stages.push(StageJson {
        stage: "pictures",
        ms: t.elapsed().as_secs_f64() * 1e3,
        detail: format!("written to {}", args.out.display()),
    });
    let success = objects
        .iter()
        .all(|o| o.error.is_none() && o.placement.placed_within_tolerance);
    let report = DemoJson {
        stages,
        cube_located: [p_cube.x, p_cube.y, p_cube.z],
        cube_location_error_m: demo.cube_location_error_m,
        success,
        files: files.clone(),
        objects,
        total_ms: t_all.elapsed().as_secs_f64() * 1e3,
    };
    let mut text = serde_json::to_string_pretty(&report)
        .map_err(|e| AppError::Failure(format!("cannot serialise the report: {e}")))?;
    text.push('\n');
    std::fs::write(&report_path, text)
        .map_err(|e| AppError::Failure(format!("cannot write {}: {e}", report_path.display())))?;
    let output = super::OutputArgs {
        json: args.json.clone(),
        quiet: args.quiet,
        no_timing: false,
    };
    output.write_json(&report)?;
    output.summary(&summary(&report, &args.out));
    if success {
        Ok(())
    } else {
        Err(AppError::NoFeasible(format!(
            "not every object was placed within 1 cm of its target; see {}",
            report_path.display()
        )))
    }
}

/// The mesh's vertices at `X_BO` (m, base).
#[allow(non_snake_case)]
fn placed(mesh: &MeshSurface, X_BO: &Isometry3<f64>) -> Vec<Point3<f64>> {
    mesh.vertices().iter().map(|p| X_BO * p).collect()
}

/// One object's pick, for the report.
struct Picked<'a> {
    plan: &'a grasp_planner::PlanResult,
    plan_detail: String,
    pick_detail: String,
    log: ExecutionLog,
    json: ObjectJson,
}

/// One object's stage lines and JSON, the placement checked against the truth.
fn report_object<'a>(o: &'a DemoObject, setup: &PickSetup) -> Result<Picked<'a>, AppError> {
    let outcome = &o.outcome;
    let plan = outcome
        .plan
        .as_ref()
        .ok_or_else(|| AppError::Failure("planned grasps carry their plan".into()))?;
    let mut plan_detail = plan.stop_message(&o.config);
    if let Some(note) = &outcome.reach_note {
        plan_detail = format!("{plan_detail}; {note}");
    }
    let grasps = &outcome.grasps;
    let target = setup.sequence.target_X_BO(&o.X_BO_true);
    let placement = PlacementJson::of(&o.final_X_BO, &target, 0.01);
    let (log, result) = match &outcome.run {
        Some(run) => (run.log.clone(), run.result.clone()),
        None => (
            ExecutionLog::default(),
            Err(PickError::NoGrasps {
                object: o.name.into(),
                reason: plan_detail.clone(),
            }),
        ),
    };
    let pick_detail = match &result {
        Ok(i) => format!(
            "grasp #{} of {} executed after {} attempt(s); placed {:.1} mm from the target ({:.1} s simulated)",
            i + 1,
            grasps.len(),
            log.attempts,
            placement.position_error_m * 1e3,
            o.sim_time_s
        ),
        Err(e) => format!("FAILED: {e}"),
    };
    let json = ObjectJson {
        name: o.name,
        planned: grasps.len(),
        X_BO: rows4(&o.located.X_BO),
        execution: ExecutionJson::of(&log, grasps),
        placement,
        error: result.as_ref().err().map(ToString::to_string),
    };
    Ok(Picked {
        plan,
        plan_detail,
        pick_detail,
        log,
        json,
    })
}

fn summary(r: &DemoJson, out: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "baxter-grasp demo: simulated Baxter, left arm, no files and no robot needed"
    );
    for st in &r.stages {
        let _ = writeln!(s, "  {:<10} {:>8.1} ms  {}", st.stage, st.ms, st.detail);
    }
    let _ = writeln!(
        s,
        "{} in {:.2} s; pictures and report.json in {}",
        if r.success {
            "both objects picked and placed within 1 cm"
        } else {
            "NOT every object was placed within 1 cm"
        },
        r.total_ms / 1e3,
        out.display()
    );
    s
}
