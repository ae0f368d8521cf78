//! `baxter-grasp simulate`: physics trials (grasp-sim) of the grasps `plan --json` wrote.

use std::path::PathBuf;

use grasp_sim::{
    ColliderChoice, DecompositionParams, MassSource, ObjectModel, Protocol, SimError, SimGrasp,
    TrialSummary, simulate,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::Value;

use super::OutputArgs;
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
    /// Trials per grasp (as `compare --simulate`).
    #[arg(long, default_value_t = 20)]
    pub trials: usize,
    /// Object collider.
    #[arg(long, value_enum, default_value = "decomposition")]
    pub collider: ColliderArg,
    /// Object mass (kg), as given to `plan`.
    #[arg(long, default_value_t = super::DEFAULT_MASS, allow_negative_numbers = true)]
    pub mass: f64,
    /// Where the mass centre and inertia come from: `mesh` (the solid the mesh bounds; needs a
    /// closed mesh), `hull` (a solid filling the convex hull of its vertices) or `auto` (the
    /// mesh when it is closed, else the hull, with a warning in the JSON).
    #[arg(long, value_enum, default_value_t = MassFrom::Auto)]
    pub mass_from: MassFrom,
    /// Skip the rerun at half the time step (the step-size check).
    #[arg(long)]
    pub no_half_step: bool,
    /// Seed of every random choice (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `--mass-from`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MassFrom {
    /// The mesh's solid when it is closed, else the convex hull's.
    Auto,
    /// The solid the mesh bounds (a closed mesh).
    Mesh,
    /// A solid filling the convex hull of the mesh's vertices (any mesh).
    Hull,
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
    /// `mesh` or `hull`.
    mass_from: &'static str,
    grasps: Vec<GraspResultJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    timing_ms: Option<f64>,
    warnings: Vec<String>,
}

fn bad(m: impl Into<String>) -> AppError {
    AppError::BadInput(m.into())
}

/// Reads the grasps of a `plan --json` file (see [`parse_grasps`]).
fn read_grasps(path: &PathBuf) -> Result<Vec<SimGrasp>, AppError> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("--grasps {name}: {e}")))?;
    parse_grasps(&text).map_err(|m| bad(format!("--grasps {name}: {m}")))
}

/// Parses `grasps[i].X_OG` (4x4, rows) and `grasps[i].width` from the text of a `plan --json`
/// file; the message names the bad grasp and field.
pub fn parse_grasps(text: &str) -> Result<Vec<SimGrasp>, String> {
    let root: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let list = root
        .get("grasps")
        .and_then(Value::as_array)
        .ok_or_else(|| {
            "expected an object with a `grasps` array (the output of `plan --json`)".to_string()
        })?;
    if list.is_empty() {
        return Err("the `grasps` array is empty".to_string());
    }
    list.iter()
        .enumerate()
        .map(|(i, g)| {
            let field = |what: &str| format!("grasps[{i}].{what}");
            let width = g
                .get("width")
                .and_then(Value::as_f64)
                .ok_or_else(|| format!("{}: expected a number (m)", field("width")))?;
            let rows = g
                .get("X_OG")
                .and_then(Value::as_array)
                .filter(|r| r.len() >= 3)
                .ok_or_else(|| format!("{}: expected a 4x4 array of rows", field("X_OG")))?;
            let mut m = [[0.0; 4]; 3];
            for (r, row) in rows.iter().take(3).enumerate() {
                let row = row
                    .as_array()
                    .filter(|row| row.len() == 4)
                    .ok_or_else(|| format!("{}: row {r} must have 4 numbers", field("X_OG")))?;
                for (c, v) in row.iter().enumerate() {
                    m[r][c] = v.as_f64().ok_or_else(|| {
                        format!("{}: entry ({r}, {c}) is not a number", field("X_OG"))
                    })?;
                }
            }
            let R = Matrix3::from_fn(|r, c| m[r][c]);
            if m.iter().flatten().any(|v| !v.is_finite()) {
                return Err(format!("{}: every entry must be finite", field("X_OG")));
            }
            // Planner frames are orthonormal to rounding; reject anything that is not a rotation.
            // Written so that a NaN (entries near f64::MAX overflow to one) is rejected too.
            let orthonormal = (R.transpose() * R - Matrix3::identity()).norm() <= 1e-6;
            if !(orthonormal && R.determinant() > 0.0) {
                return Err(format!(
                    "{}: the 3x3 block is not a rotation",
                    field("X_OG")
                ));
            }
            let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&R));
            let X_OG = Isometry3::from_parts(
                Translation3::from(Vector3::new(m[0][3], m[1][3], m[2][3])),
                rotation,
            );
            SimGrasp::new(X_OG, width).map_err(|e| format!("{}: {e}", field("X_OG")))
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
    let t0 = std::time::Instant::now();
    let mesh = MeshSurface::load(
        &args.mesh,
        &LoadOptions::new().with_scale(args.scale),
        &RepairOptions::default(),
    )
    .map_err(|e| bad(format!("--mesh {}: {e}", args.mesh.display())))?;
    let grasps = read_grasps(&args.grasps)?;
    let choice = args.collider.choice();
    let mass_from = match args.mass_from {
        MassFrom::Auto if !mesh.report().closed => MassFrom::Hull,
        MassFrom::Auto => MassFrom::Mesh,
        given => given,
    };
    let mass_source = match mass_from {
        MassFrom::Hull => MassSource::ConvexHull,
        _ => MassSource::Mesh,
    };
    let object = ObjectModel::from_mesh_with_mass(
        &mesh,
        choice,
        &DecompositionParams::default(),
        mass_source,
    )
    .map_err(|e| match e {
        SimError::OpenMesh { boundary_edges } => bad(format!(
            "--mesh {}: the mesh is open ({boundary_edges} boundary edges), so it bounds no solid to give mass, mass centre and inertia; pass --mass-from hull to take them from the convex hull of its vertices",
            args.mesh.display()
        )),
        e => bad(format!("--mesh {}: {e}", args.mesh.display())),
    })?;
    let mut warnings = Vec::new();
    if mass_from == MassFrom::Hull {
        warnings.push(format!(
            "mass centre and inertia from the convex hull of the mesh's vertices ({:.3e} m^3), not from the mesh{}",
            object.volume(),
            if mesh.report().closed {
                " (which is closed)"
            } else {
                ", which is open"
            }
        ));
    }
    let protocol = Protocol {
        trials: args.trials,
        object_mass: args.mass,
        half_step_rerun: !args.no_half_step,
        ..Protocol::default()
    };
    protocol.validate().map_err(|e| bad(e.to_string()))?;
    let gripper = ParallelGripper::baxter();
    let say = |line: String| args.output.summary(&format!("{line}\n"));
    if let Some(d) = object.decomposition() {
        say(format!(
            "decomposition: {} convex parts, volume ratio {:.3} (parts / mesh)",
            d.parts, d.volume_ratio
        ));
    }
    for w in &warnings {
        say(format!("warning: {w}"));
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
    let out = SimulateJson {
        mesh: args.mesh.display().to_string(),
        collider: args.collider.name(),
        decomposition_volume_ratio: object.decomposition().map(|d| d.volume_ratio),
        decomposition_parts: object.decomposition().map(|d| d.parts),
        trials: args.trials,
        mass: args.mass,
        dt: protocol.engine.dt,
        seed: args.seed,
        mass_from: if mass_from == MassFrom::Hull {
            "hull"
        } else {
            "mesh"
        },
        grasps: results,
        timing_ms: (!args.output.no_timing).then(|| t0.elapsed().as_secs_f64() * 1e3),
        warnings,
    };
    args.output.write_json(&out)
}
