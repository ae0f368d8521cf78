//! `pick`: plan (or read) grasps on a mesh, find the object, choose the first grasp whose whole
//! sequence the arm can execute, and pick and place the object (simulated by default; on the
//! robot or `baxter-sim-node` over ROS1 with `--backend ros` in a build with feature `ros`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use baxter_driver::{Arm, Robot, SimBaxter, SimConfig};
use clap::ArgGroup;
use cube_vision::{Camera, ColorTarget, LocateConfig};
use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

use super::choices::MetricArg;
use super::json::rows4;
use super::plan::{Defaults, PlannerArgs, config, no_grasp_hint, stop_message};
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use crate::locate_cube::ColorArg;
use crate::pick::backend::{
    ArmArg, BackendKind, FaultySim, RosConnect, lowest_z_B, object_name, require_available,
    sim_object,
};
use crate::pick::error::{PickError, summarize};
use crate::pick::grasps::{parse_grasps_json, plan_for_pick};
use crate::pick::pose::{cube_pose, parse_pose_json};
use crate::pick::report::{ExecutionJson, PlacementJson, RejectedJson, rejected_json};
use crate::pick::run::{PickRun, PickSetup, pick_on};
use crate::pick::sequence::PlaceTarget;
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
    /// Metric that ranks planned grasps (without --grasps).
    #[arg(long, value_enum, default_value_t = MetricArg::RobustForceClosure)]
    pub metric: MetricArg,
    #[command(flatten)]
    pub planner: PlannerArgs,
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
    /// How far the gripper frame (the finger pads' centre) sits behind the planner's contact
    /// midpoint along the approach (m); the planner puts the fingertips at the contacts.
    #[arg(long, default_value_t = 0.015, allow_negative_numbers = true)]
    pub tool_offset: f64,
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
    /// Test hook: press the simulated e-stop at this virtual time (s).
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

fn read(path: &Path, what: &str) -> Result<String, AppError> {
    std::fs::read_to_string(path)
        .map_err(|e| AppError::BadInput(format!("cannot read {what} {}: {e}", path.display())))
}

/// The object's pose from `--object-pose`, or from a cube located in `--cube-image`.
///
/// # Errors
/// [`PickError::BadPose`] or [`PickError::CubeNotFound`].
pub fn object_pose(
    args: &Args,
    mesh: &MeshSurface,
) -> Result<(Isometry3<f64>, PoseSourceJson), AppError> {
    if let Some(p) = &args.object_pose {
        let text = read(p, "object pose")?;
        let X = parse_pose_json(&text).map_err(|reason| {
            PickError::BadPose {
                source_name: p.display().to_string(),
                reason,
            }
            .into_app()
        })?;
        return Ok((
            X,
            PoseSourceJson {
                kind: "file",
                path: p.display().to_string(),
                cube_center: None,
                cube_yaw_rad: None,
            },
        ));
    }
    let (Some(img), Some(cam)) = (&args.cube_image, &args.camera) else {
        return Err(PickError::NeedsRos { flag: "--tf-frame" }.into_app());
    };
    let text = read(cam, "camera file")?;
    let camera = crate::inputs::camera(&text)
        .map_err(|e| AppError::BadInput(format!("camera file {}: {e}", cam.display())))?;
    let image = image::open(img)
        .map_err(|e| AppError::BadInput(format!("cannot read image {}: {e}", img.display())))?
        .to_rgb8();
    let config = locate_config(args);
    let (X_BO, p, yaw) = locate_cube(&image, &camera, &config, mesh, &img.display().to_string())
        .map_err(PickError::into_app)?;
    Ok((
        X_BO,
        PoseSourceJson {
            kind: "cube_image",
            path: img.display().to_string(),
            cube_center: Some([p.x, p.y, p.z]),
            cube_yaw_rad: Some(yaw),
        },
    ))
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

#[cfg_attr(not(feature = "ros"), allow(dead_code))]
/// A robot's camera image as cube-vision's image and camera: the intrinsics it came with, no
/// distortion (Baxter's `camera_info` for rectified use), and `X_BC` as the camera's pose.
///
/// # Errors
/// [`PickError::BadParameter`] for an image whose size, encoding or intrinsics cube-vision
/// cannot use.
pub fn vision_input(img: &baxter_driver::Image) -> Result<(image::RgbImage, Camera), PickError> {
    use baxter_driver::robot::ImageEncoding;
    let bad = |m: String| PickError::BadParameter(format!("hand camera image: {m}"));
    let n = img.width as usize * img.height as usize;
    let bpp = img.encoding.bytes_per_pixel();
    if img.data.len() != n * bpp {
        return Err(bad(format!(
            "{}x{} with {} bytes, expected {}",
            img.width,
            img.height,
            img.data.len(),
            n * bpp
        )));
    }
    let rgb: Vec<u8> = match img.encoding {
        ImageEncoding::Rgb8 => img.data.clone(),
        ImageEncoding::Bgra8 => img
            .data
            .chunks_exact(4)
            .flat_map(|p| [p[2], p[1], p[0]])
            .collect(),
        ImageEncoding::Mono8 => img.data.iter().flat_map(|&v| [v, v, v]).collect(),
        other => return Err(bad(format!("encoding {other:?} is not supported"))),
    };
    let image = image::RgbImage::from_raw(img.width, img.height, rgb)
        .ok_or_else(|| bad("buffer does not match its size".into()))?;
    let k = &img.intrinsics;
    let camera = Camera::new(
        img.width,
        img.height,
        cube_vision::Intrinsics {
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
            skew: 0.0,
        },
        cube_vision::Distortion::default(),
        img.X_BC,
    )
    .map_err(|e| bad(e.to_string()))?;
    Ok((image, camera))
}

#[cfg_attr(not(feature = "ros"), allow(dead_code))]
/// Locates the cube in one image from `arm`'s hand camera on `robot`.
///
/// # Errors
/// [`PickError::Robot`] when no image arrives, [`PickError::CubeNotFound`] naming the topic.
pub fn cube_from_camera(
    robot: &mut dyn Robot,
    arm: Arm,
    config: &LocateConfig,
    mesh: &MeshSurface,
    topic: &str,
) -> Result<(Isometry3<f64>, PoseSourceJson), PickError> {
    let img = robot.camera_image(arm).map_err(|e| PickError::Robot {
        stage: format!("read an image from {topic}"),
        attempt: 0,
        source: e,
        stop: "nothing was moving".into(),
    })?;
    let (image, camera) = vision_input(&img)?;
    let (X_BO, p, yaw) = locate_cube(&image, &camera, config, mesh, topic)?;
    Ok((
        X_BO,
        PoseSourceJson {
            kind: "hand_camera",
            path: topic.to_string(),
            cube_center: Some([p.x, p.y, p.z]),
            cube_yaw_rad: Some(yaw),
        },
    ))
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

/// Locates the cube and returns the cube mesh's pose `X_BO`, the centre (m, base) and yaw (rad).
///
/// # Errors
/// [`PickError::CubeNotFound`] naming `image_name`, or `BadParameter` for refused input.
pub fn locate_cube(
    image: &image::RgbImage,
    camera: &Camera,
    config: &LocateConfig,
    mesh: &MeshSurface,
    image_name: &str,
) -> Result<(Isometry3<f64>, Point3<f64>, f64), PickError> {
    let est = cube_vision::locate(image, camera, config).map_err(|e| match e {
        cube_vision::LocateError::BadInput(m) => {
            PickError::BadParameter(format!("cube location: {m}"))
        }
        other => PickError::CubeNotFound {
            image: image_name.to_string(),
            reason: format!(
                "{other} (looked for a {:?} cube of {} m on the table at z = {} m)",
                config.color, config.cube_size, config.table_z
            ),
        },
    })?;
    let bb = &mesh.report().bounding_box;
    let centre = Point3::from((bb.min.coords + bb.max.coords) / 2.0);
    Ok((
        cube_pose(&est.p_WCube, est.yaw, &centre),
        est.p_WCube,
        est.yaw,
    ))
}

/// The setup from the flags.
fn setup(args: &Args, table_z: f64) -> Result<PickSetup, AppError> {
    let arm: Arm = args.arm.into();
    let mut s = PickSetup::new(arm, table_z);
    s.sequence.approach_m = args.approach;
    s.sequence.lift_m = args.lift;
    s.sequence.lower_m = args.lower;
    s.sequence.retreat_m = args.retreat;
    s.sequence.tool_offset_m = args.tool_offset;
    if let Some(d) = &args.place_offset {
        s.sequence.place = PlaceTarget::Offset(Vector3::new(d[0], d[1], d[2]));
    }
    if let Some(p) = &args.place_pose {
        let text = read(p, "place pose")?;
        let X = parse_pose_json(&text).map_err(|reason| {
            PickError::BadPose {
                source_name: p.display().to_string(),
                reason,
            }
            .into_app()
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
    s.sequence.validate().map_err(PickError::into_app)?;
    s.exec.validate().map_err(PickError::into_app)?;
    Ok(s)
}

/// A simulated Baxter with the table at `table_z` and the object, enabled; returns the robot
/// and the object's index.
///
/// # Errors
/// [`PickError::Sim`] when the simulation refuses the scene.
pub fn sim_with_object(
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    table_z: f64,
    seed: u64,
) -> Result<(FaultySim, usize), PickError> {
    let mut sim = SimBaxter::new(SimConfig {
        table_top_z: table_z,
        ..SimConfig::default()
    })?;
    let id = sim.add_object(sim_object(name, mesh, X_BO, 4000, seed))?;
    sim.enable().map_err(|e| PickError::Robot {
        stage: "enable".into(),
        attempt: 0,
        source: e,
        stop: "nothing was moving".into(),
    })?;
    Ok((FaultySim::new(sim), id))
}

/// Flags only one backend can honour, and the /tf timeout.
fn check_backend_flags(args: &Args) -> Result<(), AppError> {
    match args.backend {
        BackendKind::Sim => {
            if args.tf_frame.is_some() {
                return Err(PickError::NeedsRos { flag: "--tf-frame" }.into_app());
            }
            if args.cube_from_camera {
                return Err(PickError::NeedsRos {
                    flag: "--cube-from-camera",
                }
                .into_app());
            }
        }
        BackendKind::Ros => {
            for (flag, given) in [
                ("--each-grasp", args.each_grasp),
                ("--sim-estop-at", args.sim_estop_at.is_some()),
            ] {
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

/// What the execution stage produced, on either backend.
struct Outcome {
    run: PickRun,
    /// The object's pose after the pick, where known (sim; ROS with --tf-frame).
    final_X_BO: Option<Isometry3<f64>>,
    /// Why the final pose could not be read (ROS).
    final_error: Option<PickError>,
    each: Option<Vec<EachJson>>,
}

/// The object pose over ROS: from /tf, the hand camera, or the flags as in simulation.
#[cfg(feature = "ros")]
fn ros_object_pose(
    args: &Args,
    mesh: &MeshSurface,
    robot: &mut baxter_driver::ros::RosBaxter,
) -> Result<(Isometry3<f64>, PoseSourceJson), AppError> {
    if let Some(frame) = &args.tf_frame {
        let X_BO = crate::pick::backend::tf_pose(robot, frame, args.tf_timeout)
            .map_err(PickError::into_app)?;
        return Ok((
            X_BO,
            PoseSourceJson {
                kind: "tf",
                path: frame.clone(),
                cube_center: None,
                cube_yaw_rad: None,
            },
        ));
    }
    if args.cube_from_camera {
        let arm: Arm = args.arm.into();
        let topic = baxter_driver::ros::topics::camera_image(arm);
        return cube_from_camera(robot, arm, &locate_config(args), mesh, &topic)
            .map_err(PickError::into_app);
    }
    object_pose(args, mesh)
}

/// The pick on the robot over ROS; with --tf-frame the object's final pose is read from /tf.
#[cfg(feature = "ros")]
fn run_on_ros(
    robot: &mut baxter_driver::ros::RosBaxter,
    args: &Args,
    setup: &PickSetup,
    X_BO: &Isometry3<f64>,
    grasps: &[crate::pick::grasps::GraspSpec],
) -> Result<Outcome, AppError> {
    let run = pick_on(robot, setup, X_BO, grasps).map_err(PickError::into_app)?;
    let (mut final_X_BO, mut final_error) = (None, None);
    if let (Some(frame), Ok(_)) = (&args.tf_frame, &run.result) {
        match crate::pick::backend::tf_pose(robot, frame, args.tf_timeout) {
            Ok(X) => final_X_BO = Some(X),
            Err(e) => final_error = Some(e),
        }
    }
    Ok(Outcome {
        run,
        final_X_BO,
        final_error,
        each: None,
    })
}

/// The pick in simulation (and each grasp alone with --each-grasp).
fn run_on_sim(
    args: &Args,
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    setup: &PickSetup,
    grasps: &[crate::pick::grasps::GraspSpec],
) -> Result<Outcome, AppError> {
    let (table_z, seed) = (setup.table_z, args.model.seed);
    let mut each = None;
    if args.each_grasp {
        let mut v = Vec::new();
        for (k, g) in grasps.iter().enumerate() {
            let (mut robot, id) =
                sim_with_object(name, mesh, X_BO, table_z, seed).map_err(PickError::into_app)?;
            let r = pick_on(&mut robot, setup, &X_BO, std::slice::from_ref(g))
                .map_err(PickError::into_app)?;
            let fin = robot.sim.objects()[id].X_BO;
            let err = (fin.translation.vector - r.target_X_BO.translation.vector).norm();
            v.push(EachJson {
                index: k,
                placed: r.result.is_ok() && err <= args.place_tolerance,
                position_error_m: r.result.is_ok().then_some(err),
                rejected: r.log.rejected.first().map(|(_, why)| rejected_json(k, why)),
                error: r.result.as_ref().err().map(ToString::to_string),
            });
        }
        each = Some(v);
    }
    // The report's main run: the normal pick over all grasps.
    let (mut robot, id) =
        sim_with_object(name, mesh, X_BO, table_z, seed).map_err(PickError::into_app)?;
    if each.is_none() {
        robot.estop_at_s = args.sim_estop_at;
    }
    let run = pick_on(&mut robot, setup, &X_BO, grasps).map_err(PickError::into_app)?;
    Ok(Outcome {
        run,
        final_X_BO: Some(robot.sim.objects()[id].X_BO),
        final_error: None,
        each,
    })
}

/// Runs `pick`.
///
/// # Errors
/// Bad input (2), no executable grasp or failed attempts or no cube or no /tf frame (3),
/// driver failure, including a lost ROS connection (1).
pub fn run(args: Args) -> Result<(), AppError> {
    let t0 = Instant::now();
    require_available(args.backend).map_err(PickError::into_app)?;
    check_backend_flags(&args)?;
    let mesh = load_mesh(&args.model)?;
    let name = object_name(&args.model.mesh);
    #[cfg(feature = "ros")]
    let mut ros = match args.backend {
        BackendKind::Ros => Some(
            crate::pick::backend::connect_ros(&ros_connect(&args)).map_err(PickError::into_app)?,
        ),
        BackendKind::Sim => None,
    };
    #[cfg(feature = "ros")]
    let (X_BO, pose_source) = match ros.as_mut() {
        Some(robot) => ros_object_pose(&args, &mesh, robot)?,
        None => object_pose(&args, &mesh)?,
    };
    #[cfg(not(feature = "ros"))]
    let (X_BO, pose_source) = object_pose(&args, &mesh)?;
    let table_z = if args.cube_image.is_some() || args.cube_from_camera {
        args.table_z
    } else {
        lowest_z_B(&mesh, &X_BO)
    };
    let setup = setup(&args, table_z)?;
    let inputs_ms = t0.elapsed().as_secs_f64() * 1e3;

    let t = Instant::now();
    let (grasps, grasps_source, plan_message) = match &args.grasps {
        Some(p) => {
            let text = read(p, "grasps file")?;
            let g = parse_grasps_json(&text).map_err(|reason| {
                PickError::BadGrasps {
                    source_name: p.display().to_string(),
                    reason,
                }
                .into_app()
            })?;
            (g, "file", None)
        }
        None => {
            let (cfg, _) = config(&args.model, &args.planner, args.metric, Defaults::Physical)?;
            // Over ROS the reach check sees the real robot's other arm.
            #[cfg(feature = "ros")]
            let live: Option<&mut dyn baxter_driver::Robot> =
                ros.as_mut().map(|r| r as &mut dyn baxter_driver::Robot);
            #[cfg(not(feature = "ros"))]
            let live: Option<&mut dyn baxter_driver::Robot> = None;
            let planned = plan_for_pick(&mesh, &cfg, &setup, &X_BO, live, !args.no_reach_check)?;
            let result = planned.result;
            let mut msg = stop_message(&result, &cfg);
            if let Some(note) = &planned.reach_note {
                msg = format!("{msg}; {note}");
            }
            if result.grasps.is_empty() {
                let error = PickError::NoGrasps {
                    object: args.model.mesh.display().to_string(),
                    reason: format!("{msg}; {}", no_grasp_hint(&result, &cfg, &mesh)),
                };
                // The report still goes out: nothing was tried, and why.
                args.output.write_json(&PickJson {
                    backend: args.backend.name(),
                    arm: setup.arm.name(),
                    mesh: args.model.mesh.display().to_string(),
                    pose_source,
                    X_BO: rows4(&X_BO),
                    table_z,
                    grasps_source: "planned",
                    grasp_count: 0,
                    plan_message: Some(msg),
                    sequence: SequenceJson::of(&setup, &setup.sequence.target_X_BO(&X_BO)),
                    execution: ExecutionJson::default(),
                    placement: None,
                    each_grasp: None,
                    success: false,
                    error: Some(error.to_string()),
                    timing_ms: (!args.output.no_timing).then(|| PickTimingJson {
                        inputs: inputs_ms,
                        grasps: t.elapsed().as_secs_f64() * 1e3,
                        execute: 0.0,
                        total: t0.elapsed().as_secs_f64() * 1e3,
                    }),
                })?;
                return Err(error.into_app());
            }
            (planned.grasps, "planned", Some(msg))
        }
    };
    let grasps_ms = t.elapsed().as_secs_f64() * 1e3;

    let t = Instant::now();
    #[cfg(feature = "ros")]
    let on_ros = match ros.as_mut() {
        Some(robot) => Some(run_on_ros(robot, &args, &setup, &X_BO, &grasps)?),
        None => None,
    };
    #[cfg(not(feature = "ros"))]
    let on_ros: Option<Outcome> = None;
    let Outcome {
        run,
        final_X_BO,
        final_error,
        each,
    } = match on_ros {
        Some(o) => o,
        None => run_on_sim(&args, &name, &mesh, X_BO, &setup, &grasps)?,
    };
    let execute_ms = t.elapsed().as_secs_f64() * 1e3;

    let placement = final_X_BO
        .as_ref()
        .map(|fin| PlacementJson::of(fin, &run.target_X_BO, args.place_tolerance));
    let placed = placement.as_ref().is_none_or(|p| p.placed_within_tolerance);
    let success = run.result.is_ok() && final_error.is_none() && placed;
    let error = match (&run.result, &final_error, &placement) {
        (Err(e), _, _) => Some(e.to_string()),
        (Ok(_), Some(e), _) => Some(format!("after the place: {e}")),
        (Ok(_), None, Some(p)) if !p.placed_within_tolerance => Some(format!(
            "the object ended {:.1} mm from its target, more than the {:.1} mm tolerance",
            p.position_error_m * 1e3,
            args.place_tolerance * 1e3
        )),
        _ => None,
    };
    let json = PickJson {
        backend: args.backend.name(),
        arm: setup.arm.name(),
        mesh: args.model.mesh.display().to_string(),
        pose_source,
        X_BO: rows4(&X_BO),
        table_z,
        grasps_source,
        grasp_count: grasps.len(),
        plan_message,
        sequence: SequenceJson::of(&setup, &run.target_X_BO),
        execution: ExecutionJson::of(&run.log, &grasps),
        placement,
        each_grasp: each,
        success,
        error: error.clone(),
        timing_ms: (!args.output.no_timing).then(|| PickTimingJson {
            inputs: inputs_ms,
            grasps: grasps_ms,
            execute: execute_ms,
            total: t0.elapsed().as_secs_f64() * 1e3,
        }),
    };
    args.output.write_json(&json)?;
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
    match (run.result, final_error) {
        (Err(e), _) => Err(e.into_app()),
        (Ok(_), Some(e)) => Err(e.into_app()),
        (Ok(_), None) => match error {
            Some(m) => Err(AppError::NoFeasible(m)),
            None => Ok(()),
        },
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pick::motion::pointing_down;
    use baxter_driver::robot::{CameraIntrinsics, ImageEncoding};
    use baxter_driver::{IkGoal, Image, NEUTRAL, SimObject};
    use mesh_sampling::{RepairOptions, shapes};

    #[test]
    fn robot_images_become_vision_input_with_their_intrinsics_and_pose() {
        let X_BC = Isometry3::translation(0.6, 0.1, 0.3);
        let img = Image {
            width: 2,
            height: 1,
            encoding: ImageEncoding::Bgra8,
            data: vec![10, 20, 30, 255, 1, 2, 3, 255],
            intrinsics: CameraIntrinsics {
                fx: 400.0,
                fy: 401.0,
                cx: 1.0,
                cy: 0.5,
            },
            X_BC,
            stamp_s: 0.0,
        };
        let (rgb, cam) = vision_input(&img).unwrap();
        assert_eq!(rgb.get_pixel(0, 0).0, [30, 20, 10]);
        assert_eq!(rgb.get_pixel(1, 0).0, [3, 2, 1]);
        assert_eq!(cam.intrinsics().fy, 401.0);
        assert_eq!(*cam.X_WC(), X_BC);
        let short = Image {
            data: vec![0; 7],
            ..img
        };
        let e = vision_input(&short).unwrap_err();
        assert!(
            e.to_string().contains("2x1 with 7 bytes, expected 8"),
            "{e}"
        );
    }

    #[test]
    fn the_cube_is_located_in_the_simulated_hand_camera() {
        let table_z = -0.2;
        let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
        let p_BCube = Point3::new(0.62, 0.05, table_z + 0.025);
        sim.add_object(SimObject::cuboid(
            "cube",
            Vector3::repeat(0.05),
            Isometry3::new(p_BCube.coords, Vector3::z() * 0.3),
        ))
        .unwrap();
        let arm = Arm::Left;
        let model = sim.model().clone();
        let look = pointing_down(Vector3::new(0.57, 0.08, table_z + 0.42));
        let q = model
            .arm(arm)
            .ik(&IkGoal::Pose(look), &NEUTRAL, &Default::default())
            .unwrap()
            .q;
        sim.set_joint_positions(arm, q.as_slice()).unwrap();
        let raw = shapes::cuboid(Vector3::repeat(0.05)).unwrap();
        let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
        let config = LocateConfig {
            cube_size: 0.05,
            table_z,
            color: ColorTarget::Red,
            ..LocateConfig::default()
        };
        let (X_BO, source) = cube_from_camera(&mut sim, arm, &config, &mesh, "left hand").unwrap();
        assert_eq!(source.kind, "hand_camera");
        // The cube mesh is centred on O: O lands on the cube's centre.
        let err = (X_BO.translation.vector - p_BCube.coords).norm();
        assert!(
            err < 0.01,
            "located {:?}, expected {p_BCube}",
            X_BO.translation
        );
        let center = source.cube_center.unwrap();
        assert!((center[2] - p_BCube.z).abs() < 0.01, "{center:?}");
    }
}
