//! `locate-cube`: find a coloured cube on the table in one camera image and report its pose in
//! the world frame W.
//!
//! The camera file is JSON: `{"width": 1280, "height": 800, "K": [9 numbers, row-major],
//! "D": [k1, k2, p1, p2, k3], "X_WC": [16 numbers, row-major pose of the camera in W]}`.

use crate::error::AppError;
use cube_vision::{
    Camera, ColorTarget, CubeEstimate, LocateConfig, LocateDebug, LocateError, Method,
};
use std::path::PathBuf;
use std::time::Instant;

/// Cube colour names accepted by `--color`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorArg {
    /// Hue around 0 (wraps).
    Red,
    /// Hue 40..85 (OpenCV scale).
    Green,
    /// Hue 95..130.
    Blue,
    /// Hue 20..35.
    Yellow,
    /// The one saturated blob in view.
    Auto,
}

/// Pipelines accepted by `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The course's baseline (saturation loop, Canny, 4 Shi-Tomasi corners).
    Course,
    /// Contour, top-face identification and known-size fit (accurate).
    Contour,
}

/// Arguments of `locate-cube`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The camera image (PNG).
    #[arg(long)]
    image: PathBuf,
    /// The camera description (JSON with width, height, K, D, X_WC).
    #[arg(long)]
    camera: PathBuf,
    /// Cube edge length, metres.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    cube_size: f64,
    /// Height of the table plane in the world frame, metres.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    table_z: f64,
    /// Cube colour.
    #[arg(long, value_enum, default_value_t = ColorArg::Auto)]
    color: ColorArg,
    /// Localisation pipeline.
    #[arg(long, value_enum, default_value_t = MethodArg::Contour)]
    method: MethodArg,
    /// Write a picture of the mask, edges, corners and reprojected cube to this PNG.
    #[arg(long)]
    debug_png: Option<PathBuf>,
    #[command(flatten)]
    output: crate::cli::OutputArgs,
}

fn load_camera(path: &PathBuf) -> Result<Camera, AppError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        AppError::BadInput(format!("cannot read camera file {}: {e}", path.display()))
    })?;
    crate::inputs::camera(&text)
        .map_err(|e| AppError::BadInput(format!("camera file {}: {e}", path.display())))
}

fn result_json(
    result: &Result<CubeEstimate, LocateError>,
    method: Method,
    timing_ms: Option<f64>,
) -> serde_json::Value {
    let mut json = match result {
        Ok(e) => serde_json::json!({
            "found": true,
            "position_W": [e.p_WCube.x, e.p_WCube.y, e.p_WCube.z],
            "yaw_rad": e.yaw,
            "corners_px": e.corners_px.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
            "residual_px": e.residual_px,
            "edge_length_m": e.edge_length_m,
            "method": method.name(),
        }),
        Err(err) => serde_json::json!({
            "found": false,
            "error": err.to_string(),
            "method": method.name(),
        }),
    };
    if let Some(ms) = timing_ms {
        json["timing_ms"] = serde_json::json!(ms);
    }
    json
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), AppError> {
    let camera = load_camera(&args.camera)?;
    let image = image::open(&args.image)
        .map_err(|e| {
            AppError::BadInput(format!("cannot read image {}: {e}", args.image.display()))
        })?
        .to_rgb8();
    let config = LocateConfig {
        cube_size: args.cube_size,
        table_z: args.table_z,
        color: match args.color {
            ColorArg::Red => ColorTarget::Red,
            ColorArg::Green => ColorTarget::Green,
            ColorArg::Blue => ColorTarget::Blue,
            ColorArg::Yellow => ColorTarget::Yellow,
            ColorArg::Auto => ColorTarget::Auto,
        },
        method: match args.method {
            MethodArg::Course => Method::Course,
            MethodArg::Contour => Method::Contour,
        },
        ..LocateConfig::default()
    };
    let mut debug = LocateDebug::default();
    let start = Instant::now();
    let result = cube_vision::locate_with_debug(
        &image,
        &camera,
        &config,
        args.debug_png.as_ref().map(|_| &mut debug),
    );
    let timing_ms = start.elapsed().as_secs_f64() * 1e3;
    if let Some(path) = &args.debug_png {
        let pic =
            cube_vision::overlay::overlay(&image, &camera, &config, &debug, result.as_ref().ok());
        pic.save(path)
            .map_err(|e| AppError::Failure(format!("cannot write {}: {e}", path.display())))?;
    }
    let timing = (!args.output.no_timing).then_some(timing_ms);
    args.output
        .write_json(&result_json(&result, config.method, timing))?;
    match result {
        Ok(e) => {
            args.output.summary(&format!(
                    "cube at p_W = [{:.4}, {:.4}, {:.4}] m, yaw {:.2} deg, residual {:.2} px, edge {:.1} mm ({}, {:.1} ms)\n",
                    e.p_WCube.x,
                    e.p_WCube.y,
                    e.p_WCube.z,
                    e.yaw.to_degrees(),
                    e.residual_px,
                    e.edge_length_m * 1e3,
                    config.method.name(),
                    timing_ms
                ));
            Ok(())
        }
        Err(LocateError::BadInput(m)) => Err(AppError::BadInput(m)),
        Err(e) => Err(AppError::NoFeasible(format!("no cube located: {e}"))),
    }
}
