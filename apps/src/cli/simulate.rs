//! `baxter-grasp simulate`: physics trials (grasp-sim) of the grasps `plan --json` wrote.

use std::path::PathBuf;

use grasp_sim::{ColliderChoice, ObjectModel, Protocol, SimGrasp, TrialSummary, simulate};
use gripper_collision::ParallelGripper;
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::Value;

use crate::error::AppError;

/// `--collider`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColliderArg {
    /// Convex decomposition (VHACD, resolution 64): fast, fills hollows.
    Decomposition,
    /// The exact triangle mesh: faithful, slower.
    Mesh,
}

impl ColliderArg {
    /// The grasp-sim collider it selects.
    pub fn choice(self) -> ColliderChoice {
        match self {
            Self::Decomposition => ColliderChoice::Decomposition,
            Self::Mesh => ColliderChoice::Mesh,
        }
    }

    /// Its name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Decomposition => "decomposition",
            Self::Mesh => "mesh",
        }
    }
}

/// Flags of `simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The object mesh (.obj or .stl), in its frame O with z up, as given to `plan`.
    #[arg(long)]
    pub mesh: PathBuf,
    /// Unit scale applied to the file's coordinates (as given to `plan`).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub scale: f64,
    /// The JSON that `baxter-grasp plan --json` wrote (its `grasps[].X_OG` and `width`).
    #[arg(long)]
    pub grasps: PathBuf,
    /// Trials per grasp.
    #[arg(long, default_value_t = 50)]
    pub trials: usize,
    /// Object collider.
    #[arg(long, value_enum, default_value = "decomposition")]
    pub collider: ColliderArg,
    /// Object mass (kg).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub mass: f64,
    /// Skip the rerun at half the time step (the step-size check).
    #[arg(long)]
    pub no_half_step: bool,
    /// Seed of every random choice (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the results as JSON to this file, or to standard output with `-`.
    #[arg(long)]
    pub json: Option<String>,
}

#[derive(Debug, Serialize)]
struct FailuresJson {
    approach_collision: usize,
    no_grip: usize,
    drop_during_lift: usize,
    drop_during_shake: usize,
}

#[derive(Debug, Serialize)]
struct HalfStepJson {
    dt: f64,
    successes: usize,
    valid: usize,
    wilson_95: [f64; 2],
    agrees: bool,
}

#[derive(Debug, Serialize)]
struct GraspResultJson {
    index: usize,
    width: f64,
    successes: usize,
    trials: usize,
    invalid: usize,
    success_rate: Option<f64>,
    wilson_95: [f64; 2],
    failure_modes: FailuresJson,
    mean_slip: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    half_step: Option<HalfStepJson>,
}

#[derive(Debug, Serialize)]
struct SimulateJson {
    mesh: String,
    collider: &'static str,
    /// Sum of the convex parts' volumes over the mesh volume (decomposition only).
    #[serde(skip_serializing_if = "Option::is_none")]
    decomposition_volume_ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    decomposition_parts: Option<usize>,
    trials: usize,
    mass: f64,
    dt: f64,
    seed: u64,
    grasps: Vec<GraspResultJson>,
}

fn bad(m: impl Into<String>) -> AppError {
    AppError::BadInput(m.into())
}

/// Reads `grasps[i].X_OG` (4x4, rows) and `grasps[i].width` from a `plan --json` file.
fn read_grasps(path: &PathBuf) -> Result<Vec<SimGrasp>, AppError> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("--grasps {name}: {e}")))?;
    let root: Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("--grasps {name}: not JSON: {e}")))?;
    let list = root
        .get("grasps")
        .and_then(Value::as_array)
        .ok_or_else(|| bad(format!("--grasps {name}: expected an object with a `grasps` array (the output of `plan --json`)")))?;
    if list.is_empty() {
        return Err(bad(format!("--grasps {name}: the `grasps` array is empty")));
    }
    list.iter()
        .enumerate()
        .map(|(i, g)| {
            let field = |what: &str| format!("--grasps {name}: grasps[{i}].{what}");
            let width = g
                .get("width")
                .and_then(Value::as_f64)
                .ok_or_else(|| bad(format!("{}: expected a number (m)", field("width"))))?;
            let rows = g
                .get("X_OG")
                .and_then(Value::as_array)
                .filter(|r| r.len() >= 3)
                .ok_or_else(|| bad(format!("{}: expected a 4x4 array of rows", field("X_OG"))))?;
            let mut m = [[0.0; 4]; 3];
            for (r, row) in rows.iter().take(3).enumerate() {
                let row = row.as_array().filter(|row| row.len() == 4).ok_or_else(|| {
                    bad(format!("{}: row {r} must have 4 numbers", field("X_OG")))
                })?;
                for (c, v) in row.iter().enumerate() {
                    m[r][c] = v.as_f64().ok_or_else(|| {
                        bad(format!(
                            "{}: entry ({r}, {c}) is not a number",
                            field("X_OG")
                        ))
                    })?;
                }
            }
            let R = Matrix3::from_fn(|r, c| m[r][c]);
            // Planner frames are orthonormal to rounding; reject anything that is not a rotation.
            if (R.transpose() * R - Matrix3::identity()).norm() > 1e-6 || R.determinant() < 0.0 {
                return Err(bad(format!(
                    "{}: the 3x3 block is not a rotation",
                    field("X_OG")
                )));
            }
            let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&R));
            let X_OG = Isometry3::from_parts(
                Translation3::from(Vector3::new(m[0][3], m[1][3], m[2][3])),
                rotation,
            );
            SimGrasp::new(X_OG, width).map_err(|e| bad(format!("{}: {e}", field("X_OG"))))
        })
        .collect()
}

fn result_json(index: usize, grasp: &SimGrasp, s: &TrialSummary) -> GraspResultJson {
    GraspResultJson {
        index,
        width: grasp.width(),
        successes: s.successes,
        trials: s.trials,
        invalid: s.invalid,
        success_rate: s.success_rate(),
        wilson_95: [s.wilson_95.0, s.wilson_95.1],
        failure_modes: FailuresJson {
            approach_collision: s.failure_modes.approach_collision,
            no_grip: s.failure_modes.no_grip,
            drop_during_lift: s.failure_modes.drop_during_lift,
            drop_during_shake: s.failure_modes.drop_during_shake,
        },
        mean_slip: s.mean_slip,
        half_step: s.half_step.map(|h| HalfStepJson {
            dt: h.dt,
            successes: h.successes,
            valid: h.valid,
            wilson_95: [h.wilson_95.0, h.wilson_95.1],
            agrees: h.agrees,
        }),
    }
}

/// Runs `simulate`.
///
/// # Errors
/// [`AppError::BadInput`] for an unreadable mesh or grasps file or a bad number;
/// [`AppError::Failure`] when the JSON cannot be written.
pub fn run(args: Args) -> Result<(), AppError> {
    let mesh = MeshSurface::load(
        &args.mesh,
        &LoadOptions::new().with_scale(args.scale),
        &RepairOptions::default(),
    )
    .map_err(|e| bad(format!("--mesh {}: {e}", args.mesh.display())))?;
    let grasps = read_grasps(&args.grasps)?;
    let choice = args.collider.choice();
    let object = ObjectModel::from_mesh(&mesh, choice)
        .map_err(|e| bad(format!("--mesh {}: {e}", args.mesh.display())))?;
    let protocol = Protocol {
        trials: args.trials,
        object_mass: args.mass,
        half_step_rerun: !args.no_half_step,
        ..Protocol::default()
    };
    protocol.validate().map_err(|e| bad(e.to_string()))?;
    let gripper = ParallelGripper::baxter();
    let to_stdout = args.json.as_deref() == Some("-");
    let say = |line: String| {
        if to_stdout {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    };
    if let Some(d) = object.decomposition() {
        say(format!(
            "decomposition: {} convex parts, volume ratio {:.3} (parts / mesh)",
            d.parts, d.volume_ratio
        ));
    }
    let mut results = Vec::with_capacity(grasps.len());
    for (i, grasp) in grasps.iter().enumerate() {
        let s = simulate(grasp, &object, &gripper, &protocol, args.seed)
            .map_err(|e| bad(format!("grasp {i}: {e}")))?;
        let half = s.half_step.map_or(String::new(), |h| {
            format!(
                "; half step {} / {}{}",
                h.successes,
                h.valid,
                if h.agrees { "" } else { " (DISAGREES)" }
            )
        });
        say(format!(
            "grasp {i}: width {:.4} m, {} / {} held ({} invalid), Wilson 95% [{:.2}, {:.2}], failures: approach {}, no grip {}, lift {}, shake {}{half}",
            grasp.width(),
            s.successes,
            s.valid(),
            s.invalid,
            s.wilson_95.0,
            s.wilson_95.1,
            s.failure_modes.approach_collision,
            s.failure_modes.no_grip,
            s.failure_modes.drop_during_lift,
            s.failure_modes.drop_during_shake,
        ));
        results.push(result_json(i, grasp, &s));
    }
    let Some(dest) = &args.json else {
        return Ok(());
    };
    let out = SimulateJson {
        mesh: args.mesh.display().to_string(),
        collider: args.collider.name(),
        decomposition_volume_ratio: object.decomposition().map(|d| d.volume_ratio),
        decomposition_parts: object.decomposition().map(|d| d.parts),
        trials: args.trials,
        mass: args.mass,
        dt: protocol.engine.dt,
        seed: args.seed,
        grasps: results,
    };
    let mut text = serde_json::to_string_pretty(&out)
        .map_err(|e| AppError::Failure(format!("cannot serialise the result: {e}")))?;
    text.push('\n');
    if to_stdout {
        print!("{text}");
        Ok(())
    } else {
        std::fs::write(dest, text)
            .map_err(|e| AppError::Failure(format!("cannot write JSON to {dest}: {e}")))
    }
}
