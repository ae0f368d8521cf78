//! `pick`: plan (or read) grasps on a mesh, find the object, choose the first grasp whose whole
//! sequence the arm can execute, and pick and place the object (simulated by default; on the
//! robot or `baxter-sim-node` over ROS1 with `--backend ros` in a build with feature `ros`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use baxter_driver::{Arm, Robot};
use baxter_pick::{
    CubeInImage, GraspSource, GraspTrial, HandCamera, KnownPose, ObjectPoseSource, PickError,
    PickFailure, PickReport, PickRun, PickSetup, PlaceTarget, PoseOrigin, TfFrame,
    each_grasp_alone, pick_and_relocate, pick_in_sim, sim_with_object, summarize,
};
use clap::ArgGroup;
use cube_vision::{ColorTarget, LocateConfig};
use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Vector3};
use serde::Serialize;

use super::choices::MetricArg;
use super::json::rows4;
use super::plan::{PfcArgs, PlannerArgs, ProfileArg, config, no_grasp_hint};
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use crate::inputs::object_name;
use crate::locate_cube::ColorArg;
use crate::pick::app_error;
use crate::pick::backend::{ArmArg, BackendKind, RosConnect, require_available};
use crate::pick::grasps::{parse_grasps_json, plan_gripper};
use crate::pick::pose::parse_pose_json;
use crate::pick::report::{ExecutionJson, PlacementJson, RejectedJson, rejected_json};
use crate::pick::svg::PathPicture;

/// Arguments of `pick`.
#[derive(Debug, clap::Args)]
#[command(group(ArgGroup::new("pose_source").required(true).args(["object_pose", "cube_image", "tf_frame", "cube_from_camera"])))]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The object's pose in base: `{"X_BO": [16, row-major]}` or
    /// `{"position": [x, y, z], "quaternion_xyzw": [x, y, z, w]}`.
    #[arg(long)]
    pub object_pose: Option<PathBuf>,
    /// Locate the object (a cube; --mesh is its mesh) in this camera image (PNG).
    #[arg(long, requires = "camera")]
    pub cube_image: Option<PathBuf>,
    /// The camera of --cube-image: JSON with width, height, `K[9]`, `D[5]` and `X_WC[16]`, the camera's
    /// pose in base (for the hand camera: the arm's FK times the hand-camera mount).
    #[arg(long, requires = "cube_image")]
    pub camera: Option<PathBuf>,
    /// Cube edge length for --cube-image (m).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub cube_size: f64,
    /// Cube colour for --cube-image.
    #[arg(long, value_enum, default_value_t = ColorArg::Auto)]
    pub cube_color: ColorArg,
    /// Table top height in base (m) for --cube-image; with --object-pose the table is at the
    /// object's lowest point.
    #[arg(long, default_value_t = -0.2, allow_negative_numbers = true)]
    pub table_z: f64,
    /// The object's pose from this /tf frame, chained to `base` (ROS backend only); after the
    /// place the frame is read again to report where the object ended.
    #[arg(long)]
    pub tf_frame: Option<String>,
    /// Locate the cube (--mesh is its mesh) in one image from the arm's hand camera topic, the
    /// camera's pose from FK and the hand-camera mount (ROS backend only).
    #[arg(long)]
    pub cube_from_camera: bool,
    /// Longest wait for a /tf frame (s).
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub tf_timeout: f64,
    /// The ROS master for --backend ros (default: $ROS_MASTER_URI, else http://127.0.0.1:11311).
    #[arg(long)]
    pub master_uri: Option<String>,
    /// Longest wait for the master and the robot's first states (s, --backend ros).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub ros_startup_timeout: f64,
    /// Refuse to move on joint states older than this (s, --backend ros; the robot's default
    /// is 0.1).
    #[arg(long, allow_negative_numbers = true)]
    pub ros_max_state_age: Option<f64>,
    /// States or a master silent this long are a lost connection (s, --backend ros; default 1).
    #[arg(long, allow_negative_numbers = true)]
    pub ros_connection_timeout: Option<f64>,
    /// Grasps to execute, in order: `baxter-grasp plan --json` output. Without it the grasps
    /// are planned here with the planner flags below.
    #[arg(long)]
    pub grasps: Option<PathBuf>,
    /// Metric that ranks planned grasps (without --grasps). Default: the profile's (`course`:
    /// robust force closure, `physical`: the probability of force closure).
    #[arg(long, value_enum)]
    pub metric: Option<MetricArg>,
    #[command(flatten)]
    pub planner: PlannerArgs,
    #[command(flatten)]
    pub pfc: PfcArgs,
    /// The arm that picks.
    #[arg(long, value_enum, default_value_t = ArmArg::Left)]
    pub arm: ArmArg,
    /// The robot: the simulated Baxter or the robot over ROS.
    #[arg(long, value_enum, default_value_t = BackendKind::Sim)]
    pub backend: BackendKind,
    /// Move the object by this offset in base (m); default 0 0.15 0 (15 cm over in y).
    #[arg(long, num_args = 3, value_names = ["DX", "DY", "DZ"], allow_negative_numbers = true)]
    pub place_offset: Option<Vec<f64>>,
    /// Put the object at this pose instead (same JSON forms as --object-pose).
    #[arg(long, conflicts_with = "place_offset")]
    pub place_pose: Option<PathBuf>,
    /// Pre-grasp distance behind the grasp along its approach (m).
    #[arg(long, default_value_t = 0.20, allow_negative_numbers = true)]
    pub approach: f64,
    /// Lift after closing (m, base z).
    #[arg(long, default_value_t = 0.20, allow_negative_numbers = true)]
    pub lift: f64,
    /// Height above the place pose the object is lowered from (m).
    #[arg(long, default_value_t = 0.20, allow_negative_numbers = true)]
    pub lower: f64,
    /// Retreat after opening (m, base z).
    #[arg(long, default_value_t = 0.32, allow_negative_numbers = true)]
    pub retreat: f64,
    /// How far the gripper's endpoint E (the finger pads' centre) sits behind the planner's contact
    /// midpoint along the approach (m). Default: the pads' centre depth (0.015) less the
    /// planner gripper's contact depth: 0.015 for the course profile (fingertips at the
    /// contacts), 0 for the physical one (pads centred on them), and for a `--grasps` file
    /// whatever its `params.gripper` says (0.015 when it says nothing).
    #[arg(long, allow_negative_numbers = true)]
    pub tool_offset: Option<f64>,
    /// Grasps executed at most before giving up.
    #[arg(long, default_value_t = 3)]
    pub max_attempts: usize,
    /// Largest difference between the closed gripper's width and the grasp's (m).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub width_tolerance: f64,
    /// Placement tolerance for the simulated check (m).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub place_tolerance: f64,
    /// Try every grasp on its own in a fresh simulation and report each outcome (sim only).
    #[arg(long)]
    pub each_grasp: bool,
    /// Plan grasps as the course does (feasible = collision-free) instead of keeping only
    /// grasps whose whole sequence the arm can execute (the default reach check: the arm's
    /// IK, Cartesian segments and collision checks are part of the planner's feasibility
    /// stage). Grasps from --grasps are always taken as they are.
    #[arg(long)]
    pub no_reach_check: bool,
    /// Draw the arm's path to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Test hook (feature `testing`): press the simulated e-stop at this virtual time (s).
    #[cfg(feature = "testing")]
    #[arg(long, hide = true, allow_negative_numbers = true)]
    pub sim_estop_at: Option<f64>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Where the object pose came from.
#[derive(Debug, Clone, Serialize)]
pub struct PoseSourceJson {
    /// `file`, `cube_image`, `tf` or `hand_camera`.
    pub kind: &'static str,
    /// The file, the /tf frame, or the camera topic.
    pub path: String,
    /// Located cube centre (m, base), for `cube_image` and `hand_camera`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cube_center: Option<[f64; 3]>,
    /// Located cube yaw (rad), for `cube_image` and `hand_camera`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cube_yaw_rad: Option<f64>,
}

/// One grasp tried alone (`--each-grasp`).
#[derive(Debug, Clone, Serialize)]
pub struct EachJson {
    /// 0-based grasp index.
    pub index: usize,
    /// Whether the object ended within the tolerance of the target.
    pub placed: bool,
    /// Final distance to the target (m), when the pick ran to the end.
    pub position_error_m: Option<f64>,
    /// Why it was not executable or failed.
    pub rejected: Option<RejectedJson>,
    /// The pick's error, if any.
    pub error: Option<String>,
}

/// The whole `pick` output.
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
pub struct PickJson {
    /// `sim` or `ros`.
    pub backend: &'static str,
    /// `left` or `right`.
    pub arm: &'static str,
    /// The mesh file.
    pub mesh: String,
    /// Pose source.
    pub pose_source: PoseSourceJson,
    /// Object pose in base, 4x4 row-major (rows).
    pub X_BO: [[f64; 4]; 4],
    /// Table top (m, base).
    pub table_z: f64,
    /// `file` or `planned`.
    pub grasps_source: &'static str,
    /// Number of grasps available.
    pub grasp_count: usize,
    /// The planner's stop message (planned grasps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan_message: Option<String>,
    /// The sequence's distances (m).
    pub sequence: SequenceJson,
    /// Chosen, rejected, waypoints, gripper events.
    #[serde(flatten)]
    pub execution: ExecutionJson,
    /// Final object pose vs target: the simulation's, or over ROS the --tf-frame read after
    /// the place (null over ROS without --tf-frame, or when the pick failed).
    pub placement: Option<PlacementJson>,
    /// Per-grasp outcomes (`--each-grasp`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub each_grasp: Option<Vec<EachJson>>,
    /// Whether the pick completed and, where the final pose is known, placed within tolerance.
    pub success: bool,
    /// The error, if any.
    pub error: Option<String>,
    /// Wall time per stage (ms).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing_ms: Option<PickTimingJson>,
}

/// The sequence parameters.
#[derive(Debug, Clone, Serialize)]
pub struct SequenceJson {
    /// m.
    pub approach: f64,
    /// m.
    pub lift: f64,
    /// m.
    pub lower: f64,
    /// m.
    pub retreat: f64,
    /// Gripper frame behind the grasp frame along the approach (m).
    pub tool_offset: f64,
    /// Place offset (m, base), when the target is an offset.
    pub place_offset: Option<[f64; 3]>,
    /// Target pose, 4x4 row-major.
    #[allow(non_snake_case)]
    pub target_X_BO: [[f64; 4]; 4],
}

impl SequenceJson {
    /// The set-up's sequence with its place target.
    #[allow(non_snake_case)]
    fn of(setup: &PickSetup, target_X_BO: &Isometry3<f64>) -> Self {
        Self {
            approach: setup.sequence.approach_m,
            lift: setup.sequence.lift_m,
            lower: setup.sequence.lower_m,
            retreat: setup.sequence.retreat_m,
            tool_offset: setup.sequence.tool_offset_m,
            place_offset: match setup.sequence.place {
                PlaceTarget::Offset(d) => Some([d.x, d.y, d.z]),
                PlaceTarget::Pose(_) => None,
            },
            target_X_BO: rows4(target_X_BO),
        }
    }
}

/// Wall time per stage (ms).
#[derive(Debug, Clone, Serialize)]
pub struct PickTimingJson {
    /// Mesh and pose.
    pub inputs: f64,
    /// Grasp planning or reading.
    pub grasps: f64,
    /// Motion planning and (simulated) execution.
    pub execute: f64,
    /// Everything.
    pub total: f64,
}

/// A file's text, or bad input naming it.
fn read(path: &Path, what: &str) -> Result<String, AppError> {
    std::fs::read_to_string(path)
        .map_err(|e| AppError::BadInput(format!("cannot read {what} {}: {e}", path.display())))
}

/// The pose source the flags name, and its kind and path for the report.
fn pose_source(args: &Args) -> Result<(Box<dyn ObjectPoseSource>, &'static str, String), AppError> {
    if let Some(p) = &args.object_pose {
        let text = read(p, "object pose")?;
        let X_BO = parse_pose_json(&text).map_err(|reason| {
            AppError::BadInput(format!("object pose {}: {reason}", p.display()))
        })?;
        return Ok((
            Box::new(KnownPose { X_BO }),
            "file",
            p.display().to_string(),
        ));
    }
    if let (Some(img), Some(cam)) = (&args.cube_image, &args.camera) {
        let text = read(cam, "camera file")?;
        let camera = crate::inputs::camera(&text)
            .map_err(|e| AppError::BadInput(format!("camera file {}: {e}", cam.display())))?;
        let image = image::open(img)
            .map_err(|e| AppError::BadInput(format!("cannot read image {}: {e}", img.display())))?
            .to_rgb8();
        let name = img.display().to_string();
        let source = CubeInImage {
            image,
            camera,
            config: locate_config(args),
            image_name: name.clone(),
        };
        return Ok((Box::new(source), "cube_image", name));
    }
    if let Some(frame) = &args.tf_frame {
        let source = TfFrame {
            frame: frame.clone(),
            timeout_s: args.tf_timeout,
        };
        return Ok((Box::new(source), "tf", frame.clone()));
    }
    // The argument group leaves --cube-from-camera; its name is the ROS topic.
    let arm: Arm = args.arm.into();
    let topic = baxter_driver::topics::camera_image(arm);
    let source = HandCamera {
        arm,
        config: locate_config(args),
        camera_name: topic.clone(),
    };
    Ok((Box::new(source), "hand_camera", topic))
}

/// The cube-vision settings of the --cube-* flags.
fn locate_config(args: &Args) -> LocateConfig {
    LocateConfig {
        cube_size: args.cube_size,
        table_z: args.table_z,
        color: color_target(args.cube_color),
        ..LocateConfig::default()
    }
}

/// The CLI colour as cube-vision's.
pub fn color_target(c: ColorArg) -> ColorTarget {
    match c {
        ColorArg::Red => ColorTarget::Red,
        ColorArg::Green => ColorTarget::Green,
        ColorArg::Blue => ColorTarget::Blue,
        ColorArg::Yellow => ColorTarget::Yellow,
        ColorArg::Auto => ColorTarget::Auto,
    }
}

/// The set-up from the flags.
fn setup(args: &Args, table_z: f64) -> Result<PickSetup, AppError> {
    let arm: Arm = args.arm.into();
    let mut s = PickSetup::new(arm, table_z);
    s.sequence.approach_m = args.approach;
    s.sequence.lift_m = args.lift;
    s.sequence.lower_m = args.lower;
    s.sequence.retreat_m = args.retreat;
    if let Some(d) = &args.place_offset {
        s.sequence.place = PlaceTarget::Offset(Vector3::new(d[0], d[1], d[2]));
    }
    if let Some(p) = &args.place_pose {
        let text = read(p, "place pose")?;
        let X = parse_pose_json(&text).map_err(|reason| {
            AppError::BadInput(format!("object pose {}: {reason}", p.display()))
        })?;
        s.sequence.place = PlaceTarget::Pose(X);
    }
    s.exec.max_attempts = args.max_attempts;
    s.exec.verify.width_tolerance_m = args.width_tolerance;
    if !(args.place_tolerance.is_finite() && args.place_tolerance > 0.0) {
        return Err(AppError::BadInput(format!(
            "--place-tolerance must be finite and > 0 m, got {}",
            args.place_tolerance
        )));
    }
    s.sequence.validate().map_err(app_error)?;
    s.exec.validate().map_err(app_error)?;
    Ok(s)
}

/// `flag` needs the ROS backend: bad input saying what to use with the simulation.
fn needs_ros(flag: &str) -> AppError {
    AppError::BadInput(format!(
        "{flag} needs --backend ros; with --backend sim give --object-pose or --cube-image"
    ))
}

/// Flags only one backend can honour, and the /tf timeout.
fn check_backend_flags(args: &Args) -> Result<(), AppError> {
    match args.backend {
        BackendKind::Sim => {
            if args.tf_frame.is_some() {
                return Err(needs_ros("--tf-frame"));
            }
            if args.cube_from_camera {
                return Err(needs_ros("--cube-from-camera"));
            }
        }
        BackendKind::Ros => {
            #[cfg(feature = "testing")]
            let estop = args.sim_estop_at.is_some();
            #[cfg(not(feature = "testing"))]
            let estop = false;
            for (flag, given) in [("--each-grasp", args.each_grasp), ("--sim-estop-at", estop)] {
                if given {
                    return Err(AppError::BadInput(format!(
                        "{flag} needs --backend sim (it runs fresh simulations), got --backend ros"
                    )));
                }
            }
        }
    }
    if !(args.tf_timeout.is_finite() && args.tf_timeout > 0.0) {
        return Err(AppError::BadInput(format!(
            "--tf-timeout must be finite and > 0 s, got {}",
            args.tf_timeout
        )));
    }
    Ok(())
}

#[cfg_attr(not(feature = "ros"), allow(dead_code))]
/// The `--master-uri` and `--ros-*` flags.
pub fn ros_connect(args: &Args) -> RosConnect {
    RosConnect {
        master_uri: args.master_uri.clone(),
        startup_timeout_s: args.ros_startup_timeout,
        max_state_age_s: args.ros_max_state_age,
        connection_timeout_s: args.ros_connection_timeout,
    }
}

impl From<&GraspTrial> for EachJson {
    fn from(t: &GraspTrial) -> Self {
        Self {
            index: t.index,
            placed: t.placed,
            position_error_m: t.result.is_ok().then_some(t.position_error_m),
            rejected: t.rejection.as_ref().map(|why| rejected_json(t.index, why)),
            error: t.result.as_ref().err().map(ToString::to_string),
        }
    }
}

/// The pick in simulation, with the object in the simulation's scene (and each grasp alone in
/// a fresh simulation with --each-grasp).
fn run_on_sim(
    args: &Args,
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    setup: &PickSetup,
    grasps: &GraspSource,
) -> Result<(PickReport, Option<Vec<EachJson>>), AppError> {
    let seed = args.model.seed;
    let (sim, id) = sim_with_object(name, mesh, X_BO, setup, seed).map_err(app_error)?;
    #[cfg(feature = "testing")]
    let mut robot = {
        let mut r = baxter_pick::testing::FaultySim::new(sim);
        r.estop_at_s = if args.each_grasp {
            None
        } else {
            args.sim_estop_at
        };
        r
    };
    #[cfg(not(feature = "testing"))]
    let mut robot = sim;
    let report = pick_in_sim(&mut robot, id, mesh, &X_BO, setup, grasps).map_err(app_error)?;
    let each = match (args.each_grasp, &report.outcome.run) {
        (true, Some(_)) => {
            let grasps = &report.outcome.grasps;
            let trials =
                each_grasp_alone(name, mesh, X_BO, setup, grasps, seed, args.place_tolerance)
                    .map_err(app_error)?;
            Some(trials.iter().map(EachJson::from).collect())
        }
        _ => None,
    };
    Ok((report, each))
}

/// Runs `pick`.
///
/// # Errors
/// Bad input (2), no executable grasp or failed attempts or no cube or no /tf frame (3),
/// driver failure, including a lost ROS connection (1).
pub fn run(args: Args) -> Result<(), AppError> {
    let t0 = Instant::now();
    require_available(args.backend)?;
    check_backend_flags(&args)?;
    let mesh = load_mesh(&args.model)?;
    let name = object_name(&args.model.mesh);
    #[cfg(feature = "ros")]
    let mut ros = match args.backend {
        BackendKind::Ros => {
            Some(crate::pick::backend::connect_ros(&ros_connect(&args)).map_err(app_error)?)
        }
        BackendKind::Sim => None,
    };
    // The one place the backend is chosen: everything below takes `&mut dyn Robot`.
    #[cfg(feature = "ros")]
    let mut live: Option<&mut dyn Robot> = ros.as_mut().map(|r| r as &mut dyn Robot);
    #[cfg(not(feature = "ros"))]
    let mut live: Option<&mut dyn Robot> = None;

    let (mut source, kind, path) = pose_source(&args)?;
    let robot: Option<&mut dyn Robot> = match &mut live {
        Some(r) => Some(&mut **r),
        None => None,
    };
    let located = source.locate(robot, &mesh).map_err(app_error)?;
    let (X_BO, table_z) = (located.X_BO, located.table_z);
    let (cube_center, cube_yaw_rad) = match located.origin {
        PoseOrigin::Cube { p_BCube, yaw } => (Some([p_BCube.x, p_BCube.y, p_BCube.z]), Some(yaw)),
        _ => (None, None),
    };
    let pose_source = PoseSourceJson {
        kind,
        path,
        cube_center,
        cube_yaw_rad,
    };
    let mut setup = setup(&args, table_z)?;
    let inputs_ms = t0.elapsed().as_secs_f64() * 1e3;

    let (grasps, grasps_source) = match &args.grasps {
        Some(p) => {
            let text = read(p, "grasps file")?;
            let bad = |reason| AppError::BadInput(format!("grasps {}: {reason}", p.display()));
            let g = parse_grasps_json(&text).map_err(bad)?;
            let fingers = plan_gripper(&text).map_err(bad)?;
            if let Some(f) = &fingers {
                setup = setup.with_fingers(f);
            }
            (GraspSource::Given(g), "file")
        }
        None => {
            let (cfg, _) = config(
                &args.model,
                &args.planner,
                Some(&args.pfc),
                args.metric,
                grasp_planner::BoundDefaults::Physical,
                ProfileArg::Physical,
            )?;
            setup = setup.with_fingers(&cfg.gripper);
            let source = GraspSource::Plan {
                config: Box::new(cfg),
                reach_check: !args.no_reach_check,
            };
            (source, "planned")
        }
    };
    if let Some(t) = args.tool_offset {
        setup.sequence.tool_offset_m = t;
    }
    let plan_cfg = match &grasps {
        GraspSource::Plan { config, .. } => Some(config.as_ref()),
        GraspSource::Given(_) => None,
    };

    // Over ROS the reach check sees the real robot's other arm; --tf-frame reads the object
    // again after the place.
    let (report, each) = match live {
        Some(robot) => {
            let mut again = args.tf_frame.as_ref().map(|frame| TfFrame {
                frame: frame.clone(),
                timeout_s: args.tf_timeout,
            });
            let again = again.as_mut().map(|s| s as &mut dyn ObjectPoseSource);
            let report = pick_and_relocate(robot, &mesh, &X_BO, &setup, &grasps, again)
                .map_err(app_error)?;
            (report, None)
        }
        None => run_on_sim(&args, &name, &mesh, X_BO, &setup, &grasps)?,
    };
    let outcome = &report.outcome;
    let plan_message = match (&outcome.plan, plan_cfg) {
        (Some(result), Some(cfg)) => {
            let msg = result.stop_message(cfg);
            Some(match &outcome.reach_note {
                Some(note) => format!("{msg}; {note}"),
                None => msg,
            })
        }
        _ => None,
    };
    // Planning found nothing, so nothing was tried: the report still goes out, with why.
    let no_grasps = match (&outcome.run, &outcome.plan, plan_cfg) {
        (Some(_), _, _) => None,
        (None, Some(result), Some(cfg)) => Some(PickError::NoGrasps {
            object: args.model.mesh.display().to_string(),
            reason: format!(
                "{}; {}",
                plan_message.clone().unwrap_or_default(),
                no_grasp_hint(result, cfg, &mesh)
            ),
        }),
        (None, _, _) => {
            return Err(AppError::Failure(
                "baxter-pick returned no run for given grasps".into(),
            ));
        }
    };
    let placement = report.placement(args.place_tolerance);
    let verdict = report.verdict(args.place_tolerance);
    let error = match (&no_grasps, &verdict) {
        (Some(e), _) => Some(e.to_string()),
        (None, Err(f)) => Some(f.to_string()),
        (None, Ok(())) => None,
    };
    let PickReport {
        outcome,
        final_X_BO,
        ..
    } = report;
    let run = outcome.run.as_ref();
    let target_X_BO = run.map_or_else(|| setup.sequence.target_X_BO(&X_BO), |r| r.target_X_BO);
    let json = PickJson {
        backend: args.backend.name(),
        arm: setup.arm.name(),
        mesh: args.model.mesh.display().to_string(),
        pose_source,
        X_BO: rows4(&X_BO),
        table_z,
        grasps_source,
        grasp_count: outcome.grasps.len(),
        plan_message,
        sequence: SequenceJson::of(&setup, &target_X_BO),
        execution: run.map_or_else(ExecutionJson::default, |r| {
            ExecutionJson::of(&r.log, &outcome.grasps)
        }),
        placement: placement.as_ref().map(PlacementJson::from),
        each_grasp: each,
        // Completed, the final pose (where known) read and within tolerance.
        success: error.is_none(),
        error: error.clone(),
        timing_ms: (!args.output.no_timing).then(|| PickTimingJson {
            inputs: inputs_ms,
            grasps: outcome.plan_time_s * 1e3,
            execute: outcome.execute_time_s * 1e3,
            total: t0.elapsed().as_secs_f64() * 1e3,
        }),
    };
    args.output.write_json(&json)?;
    if let Some(e) = no_grasps {
        return Err(app_error(e));
    }
    let Some(run) = outcome.run else {
        return Err(AppError::Failure("a pick with grasps has a run".into()));
    };
    if let Some(path) = &args.svg {
        let model = baxter_driver::BaxterModel::new()
            .map_err(|e| AppError::Failure(format!("robot model: {e}")))?;
        let mut pic = PathPicture {
            title: format!("pick {} with the {} arm", name, setup.arm.name()),
            table_z,
            ..PathPicture::default()
        };
        pic.objects.push((
            "before".into(),
            mesh.vertices().iter().map(|p| X_BO * p).collect(),
            "#9e9e9e",
        ));
        if let Some(fin) = &final_X_BO {
            pic.objects.push((
                "after".into(),
                mesh.vertices().iter().map(|p| fin * p).collect(),
                "#43a047",
            ));
        }
        pic.add_log(&name, model.arm(setup.arm), &run.log);
        std::fs::write(path, pic.render()).map_err(|e| {
            AppError::Failure(format!("cannot write SVG to {}: {e}", path.display()))
        })?;
    }
    args.output.summary(&summary(&json, &run));
    match verdict {
        Ok(()) => Ok(()),
        Err(PickFailure::Pick(e) | PickFailure::Relocate(e)) => Err(app_error(e)),
        Err(f) => Err(AppError::NoFeasible(f.to_string())),
    }
}

fn summary(j: &PickJson, run: &PickRun) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} grasps ({}), {} arm, {} backend",
        j.mesh, j.grasp_count, j.grasps_source, j.arm, j.backend
    );
    for r in &j.execution.rejected_grasps {
        let _ = writeln!(s, "  grasp #{} rejected: {}", r.index + 1, r.reason);
    }
    if let Some(c) = &j.execution.chosen_grasp {
        let _ = writeln!(
            s,
            "  executed grasp #{}{} after {} attempt(s), {} waypoints",
            c.index + 1,
            if c.flipped { " (fingers swapped)" } else { "" },
            j.execution.attempts,
            j.execution.waypoints.len()
        );
    }
    if let Some(p) = &j.placement
        && run.result.is_ok()
    {
        let _ = writeln!(
            s,
            "  object placed {:.1} mm from its target ({})",
            p.position_error_m * 1e3,
            if p.placed_within_tolerance {
                "within tolerance"
            } else {
                "OUTSIDE tolerance"
            }
        );
    }
    if let Some(each) = &j.each_grasp {
        let placed = each.iter().filter(|e| e.placed).count();
        let _ = writeln!(s, "  each grasp alone: {placed} of {} placed", each.len());
    }
    if run.result.is_err() {
        let _ = writeln!(s, "  rejections: {}", summarize(&run.log.rejected));
    }
    s
}
