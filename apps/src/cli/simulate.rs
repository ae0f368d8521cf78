//! `baxter-grasp simulate`: physics trials (grasp-sim) of the grasps `plan --json` wrote.

use std::path::PathBuf;

use grasp_sim::{
    AUTO_MAX_VOLUME_RATIO, ColliderChoice, ColliderKind, DecompositionParams, DecompositionReport,
    MassSource, ObjectModel, Protocol, SimError, SimGrasp, TrialSummary, simulate,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::Serialize;

use super::OutputArgs;
use crate::error::AppError;

/// `--collider`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColliderArg {
    /// The decomposition, unless it fills hollows (parts' volume over 1.1 times the mesh's),
    /// then the exact mesh.
    Auto,
    /// Convex decomposition (VHACD, resolution 64): fast, fills hollows.
    Decomposition,
    /// The exact triangle mesh: faithful, slower.
    Mesh,
}

impl ColliderArg {
    /// The grasp-sim collider it selects.
    pub fn choice(self) -> ColliderChoice {
        match self {
            Self::Auto => ColliderChoice::Auto,
            Self::Decomposition => ColliderChoice::Decomposition,
            Self::Mesh => ColliderChoice::Mesh,
        }
    }
}

/// Why the trials use the exact mesh although `--collider auto` asked for the decomposition
/// first (the collider `kind` used and the decomposition that decided); `None` when they use
/// what was asked for.
pub fn collider_note(
    kind: ColliderKind,
    decomposition: Option<&DecompositionReport>,
) -> Option<String> {
    let d = decomposition?;
    (kind == ColliderKind::Mesh).then(|| {
        format!(
            "the convex decomposition fills hollows (volume ratio {:.3} > {AUTO_MAX_VOLUME_RATIO}), so the trials use the exact mesh collider",
            d.volume_ratio
        )
    })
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
    #[arg(long, value_enum, default_value = "auto")]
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
    /// `as-modelled`, or `rest` when the plan was made for the object at rest and the trials
    /// start with it there.
    placement: &'static str,
    grasps: Vec<GraspResultJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    timing_ms: Option<f64>,
    warnings: Vec<String>,
}

fn bad(m: impl Into<String>) -> AppError {
    AppError::BadInput(m.into())
}

/// What a `plan --json` file says to simulate.
struct PlanFile {
    grasps: Vec<SimGrasp>,
    /// The gripper they were planned for (Baxter's narrow fingers when the file does not say).
    gripper: ParallelGripper,
    /// The orientation `R_TO` of the object on the table they were planned for (`None`: as
    /// modelled).
    rest: Option<UnitQuaternion<f64>>,
}

/// Reads the grasps of a `plan --json` file (see [`parse_grasps`]), their gripper and the
/// object's placement.
fn read_grasps(path: &PathBuf) -> Result<PlanFile, AppError> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("--grasps {name}: {e}")))?;
    let fail = |m: String| bad(format!("--grasps {name}: {m}"));
    let grasps = parse_grasps(&text).map_err(fail)?;
    let gripper = crate::pick::grasps::plan_gripper(&text).map_err(fail)?;
    let rest = crate::pick::grasps::plan_rest(&text).map_err(fail)?;
    Ok(PlanFile {
        grasps,
        gripper: gripper.unwrap_or_else(ParallelGripper::baxter),
        rest,
    })
}

/// The grasps of a `plan --json` file (or a bare list) as `pick --grasps` reads them, each of
/// which must give its contact distance `width`; the message names the bad grasp and field.
pub fn parse_grasps(text: &str) -> Result<Vec<SimGrasp>, String> {
    let grasps = crate::pick::grasps::parse_grasps_json(text)?;
    grasps
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let width = g
                .width
                .ok_or_else(|| format!("grasp #{}: width: expected a number (m)", i + 1))?;
            SimGrasp::new(g.X_OG, width).map_err(|e| format!("grasp #{}: {e}", i + 1))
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
    let PlanFile {
        mut grasps,
        gripper,
        rest,
    } = read_grasps(&args.grasps)?;
    // A plan made for the object at rest is tried on the object at rest: the trials start
    // with the mesh turned onto the face the plan found, the grasps turned with it, instead of
    // letting it tip into some pose the plan did not see.
    let mesh = match rest {
        Some(R_TO) => {
            let X_TO = Isometry3::from_parts(Translation3::identity(), R_TO);
            grasps = grasps
                .iter()
                .map(|g| SimGrasp::new(X_TO * g.X_OG(), g.width()))
                .collect::<Result<_, _>>()
                .map_err(|e| bad(format!("--grasps: {e}")))?;
            mesh.transformed(&X_TO)
        }
        None => mesh,
    };
    let choice = args.collider.choice();
    let mass_source = match args.mass_from {
        MassFrom::Auto => MassSource::Auto,
        MassFrom::Mesh => MassSource::Mesh,
        MassFrom::Hull => MassSource::ConvexHull,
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
    let mut warnings: Vec<String> = collider_note(object.kind(), object.decomposition())
        .into_iter()
        .collect();
    let hull = object.mass_source() == MassSource::ConvexHull;
    if hull {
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
        collider: object.kind().name(),
        decomposition_volume_ratio: object.decomposition().map(|d| d.volume_ratio),
        decomposition_parts: object.decomposition().map(|d| d.parts),
        trials: args.trials,
        mass: args.mass,
        dt: protocol.engine.dt,
        seed: args.seed,
        mass_from: object.mass_source().name(),
        placement: if rest.is_some() {
            "rest"
        } else {
            "as-modelled"
        },
        grasps: results,
        timing_ms: (!args.output.no_timing).then(|| t0.elapsed().as_secs_f64() * 1e3),
        warnings,
    };
    args.output.write_json(&out)
}
