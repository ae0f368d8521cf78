//! `batch`: one shard of a grasp dataset (grasp-dataset): every object's planned grasps plus
//! candidates across the score range, every metric and optionally physics, as Parquet rows,
//! with a JSON manifest of every object's status. Shards come from `--shard I/N` or a Slurm
//! array's or a Kubernetes Indexed Job's environment.

use std::path::PathBuf;

use grasp_dataset::{
    BatchConfig, DatasetError, Shard, ShardOutcome, objects_in_dir, read_manifest, run_shard,
    shard_paths,
};
use grasp_sim::Protocol;
use serde::Serialize;

use super::choices::plan_error_message;
use super::plan::Fingers;
use super::simulate::ColliderArg;
use super::{DEFAULT_MASS, OutputArgs};
use crate::error::AppError;

/// Arguments of `batch`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("objects").required(true).args(["meshes", "manifest"])))]
pub struct Args {
    /// Every .obj and .stl file in this folder, in file-name order.
    #[arg(long)]
    pub meshes: Option<PathBuf>,
    /// The objects as JSON lines: `{"mesh": path, "id": name, "scale": s, "mass": kg}` (only
    /// `mesh` required; relative paths from the manifest's folder).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// Folder of the shard files (`shard-IIIII-of-NNNNN.parquet` and `.manifest.json`).
    #[arg(long)]
    pub out: PathBuf,
    /// This worker's shard `I/N` (0-based): the objects at positions k with k mod N = I.
    /// Default: `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT`, else `JOB_COMPLETION_INDEX`
    /// with `--shard-count`, else the whole batch (0/1).
    #[arg(long)]
    pub shard: Option<String>,
    /// The number of shards N when the environment gives only the index
    /// (`JOB_COMPLETION_INDEX` of a Kubernetes Indexed Job: its `completions`).
    #[arg(long)]
    pub shard_count: Option<usize>,
    /// Candidates per object drawn across the score range, beside the planned grasps.
    #[arg(long, default_value_t = 100)]
    pub candidates: usize,
    /// Physics trials (grasp-sim) of every row; 0: analytic labels only.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub simulate: usize,
    /// Object collider of `--simulate`.
    #[arg(long, value_enum, default_value = "auto")]
    pub collider: ColliderArg,
    /// Perturbed gripper poses per grasp for the probability of force closure.
    #[arg(long, default_value_t = 50)]
    pub pfc_samples: usize,
    /// Baxter's finger set (as `plan --fingers`).
    #[arg(long, value_enum, default_value_t = Fingers::Narrow)]
    pub fingers: Fingers,
    /// Unit scale of every mesh (a manifest line's `scale` wins).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub scale: f64,
    /// Mass of every object (kg; a manifest line's `mass` wins).
    #[arg(long, default_value_t = DEFAULT_MASS, allow_negative_numbers = true)]
    pub mass: f64,
    /// The run's seed: each object's seed comes from it and the mesh's SHA-256.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The `batch` output: the shard's manifest, and whether this run wrote it.
#[derive(Debug, Serialize)]
pub struct BatchJson {
    /// `written`, or `skipped` (its files existed for the same configuration).
    pub outcome: &'static str,
    /// The Parquet file.
    pub parquet: String,
    /// The shard's manifest (also written beside the Parquet file).
    pub manifest: grasp_dataset::ShardManifest,
}

fn dataset_error(e: DatasetError) -> AppError {
    match e {
        DatasetError::Plan(p) => AppError::BadInput(plan_error_message(&p)),
        e if e.is_bad_input() => AppError::BadInput(e.to_string()),
        e => AppError::Failure(e.to_string()),
    }
}

/// Runs `batch`.
///
/// # Errors
/// [`AppError::BadInput`] for bad flags, objects or shard variables; [`AppError::Failure`]
/// when a file cannot be written. Objects that cannot be labelled are statuses in the
/// manifest, not errors.
pub fn run(args: Args) -> Result<(), AppError> {
    let shard = match &args.shard {
        Some(s) => Shard::parse(s),
        None => Shard::from_env(|k| std::env::var(k).ok(), args.shard_count)
            .map(|s| s.unwrap_or_else(Shard::whole)),
    }
    .map_err(dataset_error)?;
    let objects = match (&args.meshes, &args.manifest) {
        (Some(dir), _) => objects_in_dir(dir, args.scale, args.mass),
        (None, Some(m)) => read_manifest(m, args.scale, args.mass),
        (None, None) => {
            return Err(AppError::BadInput(
                "give the objects: --meshes DIR or --manifest FILE".into(),
            ));
        }
    }
    .map_err(dataset_error)?;
    let mut cfg = BatchConfig::new(format!("baxter-grasp {}", env!("CARGO_PKG_VERSION")));
    let bad = |e: grasp_planner::PlanError| AppError::BadInput(plan_error_message(&e));
    cfg.plan = grasp_planner::PlanConfig::physical_with(args.fingers.gripper().map_err(bad)?)
        .map_err(bad)?;
    cfg.label.candidates = args.candidates;
    cfg.label.pfc_samples = args.pfc_samples;
    cfg.seed = args.seed;
    cfg.collider = args.collider.choice();
    cfg.simulate = (args.simulate > 0).then(|| Protocol {
        trials: args.simulate,
        half_step_rerun: false,
        ..Protocol::default()
    });
    let quiet = args.output.quiet;
    let progress = |done: usize, total: usize| {
        if !quiet {
            eprint!(
                "\rshard {}/{}: {done}/{total} objects",
                shard.index(),
                shard.count()
            );
        }
    };
    let outcome = run_shard(&objects, shard, &cfg, &args.out, &progress).map_err(dataset_error)?;
    if !quiet {
        eprintln!();
    }
    let (parquet, _) = shard_paths(&args.out, shard);
    let json = BatchJson {
        outcome: match outcome {
            ShardOutcome::Written(_) => "written",
            ShardOutcome::Skipped(_) => "skipped",
        },
        parquet: parquet.display().to_string(),
        manifest: outcome.manifest().clone(),
    };
    args.output.write_json(&json)?;
    let m = &json.manifest;
    let count = |s: &str| m.objects.iter().filter(|o| o.status == s).count();
    args.output.summary(&format!(
        "shard {}/{} {}: {} objects ({} ok, {} no feasible grasp, {} error), {} rows in {:.1} s -> {}\n",
        m.shard,
        m.shards,
        json.outcome,
        m.objects.len(),
        count("ok"),
        count("no_feasible"),
        count("error"),
        m.rows,
        m.elapsed_s,
        json.parquet
    ));
    Ok(())
}
