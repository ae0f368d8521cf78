//! `demo`: the whole system with no files and no robot. A pawn-like object and a red cube on a
//! table in front of the simulated Baxter; the cube is located in a rendered hand-camera image
//! (camera pose from the arm's FK and the hand-camera mount), grasps are planned for both, and
//! the left arm picks and places each. Prints a short report with per-stage timings and writes
//! pictures and the JSON report to an output folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use baxter_driver::{Arm, ObjectShape, Robot, SimBaxter, SimConfig, SimObject};
use baxter_pick::{
    CubeInImage, ExecutionLog, GraspSource, KnownPose, LocatedObject, ObjectPoseSource, PickError,
    PickSetup, PoseOrigin, pick, pointing_down, sim_object,
};
use cube_vision::render::{self, Light, Noise, Scene, Solid, Table};
use cube_vision::{ColorTarget, LocateConfig};
use grasp_planner::{PlanConfig, Sampler, gripper_for, robust_force_closure};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

use super::json::rows4;
use super::plan::stop_message;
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

/// Table top height (m, base).
const TABLE_Z: f64 = -0.2;
/// Pawn height (m), the course pawn's.
const PAWN_HEIGHT: f64 = 0.15;
/// Cube edge (m).
const CUBE: f64 = 0.05;
/// Where the pawn's base centre stands (m, base).
const PAWN_XY: [f64; 2] = [0.70, 0.30];
/// Where the cube's centre is (m, base).
const CUBE_XY: [f64; 2] = [0.62, 0.02];
/// Cube yaw (rad).
const CUBE_YAW: f64 = 0.35;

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

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn mesh(
    raw: Result<mesh_sampling::RawMesh, mesh_sampling::ShapeError>,
) -> Result<MeshSurface, AppError> {
    let raw = raw.map_err(|e| AppError::Failure(format!("built-in shape: {e}")))?;
    MeshSurface::from_raw(raw, &RepairOptions::default())
        .map_err(|e| AppError::Failure(format!("built-in shape: {e}")))
}

/// The metric the demo ranks both objects by (the course's).
const DEMO_METRIC: &str = "robust-force-closure";

/// The planner configuration for the cube: the antipodal sampler on its 8-vertex mesh, and the
/// later course years' finger range (0.03-0.075 m) because a 5 cm cube is wider than Baxter's
/// default 0.04 m.
pub fn cube_plan_config(seed: u64) -> Result<PlanConfig, AppError> {
    let mut cfg = PlanConfig::course(robust_force_closure());
    let (gripper, _) = gripper_for(0.03, 0.075).map_err(|e| AppError::Failure(e.to_string()))?;
    cfg.gripper = gripper;
    cfg.min_width = 0.03;
    cfg.max_width = 0.075;
    cfg.sampler = Sampler::Antipodal;
    cfg.pairs = 200;
    cfg.seed = seed;
    Ok(cfg)
}

/// A mesh as OBJ text (metres, frame O; 1-based indices).
fn obj_text(mesh: &MeshSurface) -> String {
    let mut s = String::new();
    for p in mesh.vertices() {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    for t in mesh.triangles() {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

fn write(path: &Path, bytes: &[u8], files: &mut Vec<String>) -> Result<(), AppError> {
    std::fs::write(path, bytes)
        .map_err(|e| AppError::Failure(format!("cannot write {}: {e}", path.display())))?;
    files.push(path.display().to_string());
    Ok(())
}

fn robot_err(stage: &str, e: baxter_driver::RobotError) -> AppError {
    app_error(PickError::Robot {
        stage: stage.into(),
        attempt: 0,
        source: e,
        stop: "demo set-up".into(),
    })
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

    // Scene.
    let t = Instant::now();
    let pawn = mesh(shapes::pawn(args.pawn_height, 64))?;
    let cube = mesh(shapes::cuboid(Vector3::repeat(CUBE)))?;
    let X_BO_pawn = Isometry3::translation(PAWN_XY[0], PAWN_XY[1], TABLE_Z);
    let X_BO_cube_true = Isometry3::from_parts(
        nalgebra::Translation3::new(CUBE_XY[0], CUBE_XY[1], TABLE_Z + CUBE / 2.0),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), CUBE_YAW),
    );
    let mut sim = SimBaxter::new(SimConfig {
        table_top_z: TABLE_Z,
        ..SimConfig::default()
    })
    .map_err(|e| app_error(PickError::Sim(e)))?;
    let pawn_id = sim
        .add_object(sim_object("pawn", &pawn, X_BO_pawn, 4000, args.seed))
        .map_err(|e| app_error(PickError::Sim(e)))?;
    let cube_id = sim
        .add_object(SimObject {
            name: "cube".into(),
            X_BO: X_BO_cube_true,
            shape: ObjectShape::Box {
                half_extents: Vector3::repeat(CUBE / 2.0),
            },
            color: [200, 30, 35],
        })
        .map_err(|e| app_error(PickError::Sim(e)))?;
    // The pawn and its pose as files, so that `plan`, `pick` and the others can be tried on
    // the demo's own object (the README's examples do).
    write(
        &args.out.join("pawn.obj"),
        obj_text(&pawn).as_bytes(),
        &mut files,
    )?;
    write(
        &args.out.join("pawn_pose.json"),
        format!("{}\n", serde_json::json!({ "X_BO": rows4(&X_BO_pawn) })).as_bytes(),
        &mut files,
    )?;
    let mut robot = sim;
    robot.enable().map_err(|e| robot_err("enable", e))?;
    stages.push(StageJson {
        stage: "scene",
        ms: ms(t),
        detail: format!(
            "pawn ({:.0} mm tall) at [{:.2}, {:.2}] m and a {:.0} mm red cube at [{:.2}, {:.2}] m on the table at z = {TABLE_Z} m",
            args.pawn_height * 1e3, PAWN_XY[0], PAWN_XY[1], CUBE * 1e3, CUBE_XY[0], CUBE_XY[1]
        ),
    });

    // Hand camera: move the left arm above the cube's area and render what its camera sees.
    let t = Instant::now();
    let arm = Arm::Left;
    let model = robot.model().clone();
    let chain = model.arm(arm);
    let look = pointing_down(Vector3::new(
        CUBE_XY[0] - 0.05,
        CUBE_XY[1] + 0.03,
        TABLE_Z + 0.42,
    ));
    let mut setup = PickSetup::new(arm, TABLE_Z);
    setup.exec.max_attempts = args.max_attempts;
    let q_look = chain
        .ik(
            &baxter_driver::IkGoal::Pose(look),
            &baxter_driver::NEUTRAL,
            &setup.motion.ik,
        )
        .map_err(|e| AppError::Failure(format!("camera pose: {e}")))?
        .q;
    robot
        .move_to_joint_positions(arm, q_look.as_slice(), 1e-4, 10.0)
        .map_err(|e| robot_err("move to the camera pose", e))?;
    let q = robot
        .joint_state(arm)
        .map_err(|e| robot_err("read joints", e))?
        .positions;
    let X_BC = chain
        .link_pose(q.as_slice(), &arm.camera_link())
        .map_err(|e| AppError::Failure(format!("hand camera FK: {e}")))?;
    let scene = Scene {
        camera: render::hand_camera(X_BC),
        table: Table {
            z: TABLE_Z,
            rgb: [150.0, 150.0, 150.0],
            contrast: 0.25,
        },
        solids: vec![Solid::cube_on_table(
            CUBE_XY[0],
            CUBE_XY[1],
            CUBE_YAW,
            CUBE,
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
        supersample: 3,
        seed: args.seed,
    };
    let image = render::render(&scene);
    let png = args.out.join("hand_camera.png");
    image
        .save(&png)
        .map_err(|e| AppError::Failure(format!("cannot write {}: {e}", png.display())))?;
    files.push(png.display().to_string());
    let camera_text = serde_json::to_string_pretty(&scene.camera.to_file_fields())
        .map_err(|e| AppError::Failure(format!("cannot serialise the camera: {e}")))?;
    write(
        &args.out.join("hand_camera.json"),
        format!("{camera_text}\n").as_bytes(),
        &mut files,
    )?;
    stages.push(StageJson {
        stage: "camera",
        ms: ms(t),
        detail: format!(
            "left hand camera at [{:.3}, {:.3}, {:.3}] m (FK + hand-camera mount), {}x{} image",
            X_BC.translation.x,
            X_BC.translation.y,
            X_BC.translation.z,
            image.width(),
            image.height()
        ),
    });

    // Locate the cube; the pawn's pose is known.
    let t = Instant::now();
    let config = LocateConfig {
        cube_size: CUBE,
        table_z: TABLE_Z,
        color: ColorTarget::Red,
        ..LocateConfig::default()
    };
    let cube_located = CubeInImage {
        image,
        camera: scene.camera.clone(),
        config,
        image_name: "the rendered hand-camera image".into(),
    }
    .locate(None, &cube)
    .map_err(app_error)?;
    let PoseOrigin::Cube {
        p_BCube: p_cube,
        yaw,
    } = cube_located.origin
    else {
        return Err(AppError::Failure("the cube source reported no cube".into()));
    };
    let loc_err = (p_cube.coords - X_BO_cube_true.translation.vector).norm();
    stages.push(StageJson {
        stage: "locate",
        ms: ms(t),
        detail: format!(
            "cube at [{:.4}, {:.4}, {:.4}] m, yaw {:.1} deg ({:.1} mm from the truth)",
            p_cube.x,
            p_cube.y,
            p_cube.z,
            yaw.to_degrees(),
            loc_err * 1e3
        ),
    });
    let pawn_located = KnownPose { X_BO: X_BO_pawn }
        .locate(None, &pawn)
        .map_err(app_error)?;

    // Plan and pick both with the left arm, through the pick's own entry point.
    let mut pawn_cfg = PlanConfig::course(robust_force_closure());
    pawn_cfg.seed = args.seed;
    pawn_cfg.top = args.top;
    let mut cube_cfg = cube_plan_config(args.seed)?;
    cube_cfg.top = args.top;
    let mut objects = Vec::new();
    let mut picture = PathPicture {
        title: "demo: the left arm's path (pawn, then cube)".into(),
        table_z: TABLE_Z,
        ..PathPicture::default()
    };
    let before: Vec<(String, Vec<Point3<f64>>, &'static str)> = vec![
        (
            "pawn before".into(),
            pawn.vertices().iter().map(|p| X_BO_pawn * p).collect(),
            "#9e9e9e",
        ),
        (
            "cube before".into(),
            cube.vertices().iter().map(|p| X_BO_cube_true * p).collect(),
            "#ef9a9a",
        ),
    ];
    picture.objects.extend(before);
    let targets = [
        ("pawn", &pawn, &pawn_cfg, &pawn_located, X_BO_pawn, pawn_id),
        (
            "cube",
            &cube,
            &cube_cfg,
            &cube_located,
            X_BO_cube_true,
            cube_id,
        ),
    ];
    let mut plans = Vec::new();
    for (name, m, cfg, located, X_BO_true, id) in targets {
        let picked = pick_object(&mut robot, &setup, name, m, cfg, located, &X_BO_true, id)?;
        stages.push(StageJson {
            stage: if name == "pawn" {
                "plan pawn"
            } else {
                "plan cube"
            },
            ms: picked.plan_ms,
            detail: picked.plan_detail,
        });
        stages.push(StageJson {
            stage: if name == "pawn" {
                "pick pawn"
            } else {
                "pick cube"
            },
            ms: picked.pick_ms,
            detail: picked.pick_detail,
        });
        picture.add_log(name, chain, &picked.log);
        picture.objects.push((
            format!("{name} after"),
            m.vertices()
                .iter()
                .map(|p| robot.objects()[id].X_BO * p)
                .collect(),
            "#43a047",
        ));
        objects.push(picked.json);
        plans.push(picked.plan);
    }
    let [pawn_plan, cube_plan]: [grasp_planner::PlanResult; 2] = plans
        .try_into()
        .map_err(|_| AppError::Failure("the demo plans two objects".into()))?;

    // Pictures and report.
    let t = Instant::now();
    write(
        &args.out.join("pawn_grasps.svg"),
        plan_picture(&pawn, &pawn_plan, &pawn_cfg, DEMO_METRIC).as_bytes(),
        &mut files,
    )?;
    write(
        &args.out.join("cube_grasps.svg"),
        plan_picture(&cube, &cube_plan, &cube_cfg, DEMO_METRIC).as_bytes(),
        &mut files,
    )?;
    write(
        &args.out.join("arm_path.svg"),
        picture.render().as_bytes(),
        &mut files,
    )?;
    let report_path = args.out.join("report.json");
    files.push(report_path.display().to_string());
    stages.push(StageJson {
        stage: "pictures",
        ms: ms(t),
        detail: format!("written to {}", args.out.display()),
    });
    let success = objects
        .iter()
        .all(|o| o.error.is_none() && o.placement.placed_within_tolerance);
    let report = DemoJson {
        stages,
        cube_located: [p_cube.x, p_cube.y, p_cube.z],
        cube_location_error_m: loc_err,
        success,
        files: files.clone(),
        objects,
        total_ms: ms(t_all),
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

/// One object's plan and pick, for the report.
struct Picked {
    plan: grasp_planner::PlanResult,
    plan_ms: f64,
    plan_detail: String,
    pick_ms: f64,
    pick_detail: String,
    log: ExecutionLog,
    json: ObjectJson,
}

/// Plans and picks one object with [`baxter_pick::pick`] (the reach check on, as `pick`'s
/// default) and checks where it ended against the truth.
#[allow(clippy::too_many_arguments)]
fn pick_object(
    robot: &mut SimBaxter,
    setup: &PickSetup,
    name: &'static str,
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    located: &LocatedObject,
    X_BO_true: &Isometry3<f64>,
    id: usize,
) -> Result<Picked, AppError> {
    let t_sim = robot.time_s();
    let source = GraspSource::Plan {
        config: Box::new(cfg.clone()),
        reach_check: true,
    };
    let outcome = pick(robot, mesh, &located.X_BO, setup, &source).map_err(app_error)?;
    let plan = outcome
        .plan
        .ok_or_else(|| AppError::Failure("planned grasps carry their plan".into()))?;
    let mut plan_detail = stop_message(&plan, cfg);
    if let Some(note) = &outcome.reach_note {
        plan_detail = format!("{plan_detail}; {note}");
    }
    let grasps = outcome.grasps;
    let target = setup.sequence.target_X_BO(X_BO_true);
    let fin = robot.objects()[id].X_BO;
    let placement = PlacementJson::of(&fin, &target, 0.01);
    let (log, result) = match outcome.run {
        Some(run) => (run.log, run.result),
        None => (
            ExecutionLog::default(),
            Err(PickError::NoGrasps {
                object: name.into(),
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
            robot.time_s() - t_sim
        ),
        Err(e) => format!("FAILED: {e}"),
    };
    let json = ObjectJson {
        name,
        planned: grasps.len(),
        X_BO: rows4(&located.X_BO),
        execution: ExecutionJson::of(&log, &grasps),
        placement,
        error: result.as_ref().err().map(ToString::to_string),
    };
    Ok(Picked {
        plan,
        plan_ms: outcome.plan_time_s * 1e3,
        plan_detail,
        pick_ms: outcome.execute_time_s * 1e3,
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
