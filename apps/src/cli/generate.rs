//! `generate-objects`: seeded random test objects (mesh-sampling's `random_object`: unions of
//! overlapping convex pieces, 2-7 cm, like pybullet's random objects) as OBJ files and a
//! `batch --manifest` file, for scale runs without data files.

use std::path::PathBuf;

use serde::Serialize;

use super::OutputArgs;
use crate::error::AppError;

/// Arguments of `generate-objects`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Objects to write.
    #[arg(long, default_value_t = 100)]
    pub count: usize,
    /// Folder of the OBJ files and `manifest.jsonl` (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Object i is `random_object(seed + i)`: the same seed, the same objects.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// What was written.
#[derive(Debug, Serialize)]
pub struct GeneratedJson {
    /// The manifest (`batch --manifest`), one object per line.
    pub manifest: String,
    /// The OBJ files, in order.
    pub meshes: Vec<String>,
}

/// Runs `generate-objects`.
///
/// # Errors
/// [`AppError::BadInput`] for `--count 0`, [`AppError::Failure`] when a file cannot be written.
pub fn run(args: Args) -> Result<(), AppError> {
    if args.count == 0 {
        return Err(AppError::BadInput(
            "--count must be at least 1, got 0".into(),
        ));
    }
    let fail = |p: &std::path::Path, e: std::io::Error| {
        AppError::Failure(format!("cannot write {}: {e}", p.display()))
    };
    std::fs::create_dir_all(&args.out).map_err(|e| fail(&args.out, e))?;
    let mut manifest = String::new();
    let mut meshes = Vec::with_capacity(args.count);
    for i in 0..args.count {
        let name = format!("{i:05}.obj");
        let path = args.out.join(&name);
        let raw = mesh_sampling::shapes::random_object(args.seed.wrapping_add(i as u64));
        std::fs::write(&path, raw.to_obj()).map_err(|e| fail(&path, e))?;
        manifest += &format!("{}\n", serde_json::json!({ "mesh": name }));
        meshes.push(path.display().to_string());
    }
    let path = args.out.join("manifest.jsonl");
    std::fs::write(&path, manifest).map_err(|e| fail(&path, e))?;
    let json = GeneratedJson {
        manifest: path.display().to_string(),
        meshes,
    };
    args.output.write_json(&json)?;
    args.output.summary(&format!(
        "{} objects (seeds {}-{}) and {} written\n",
        args.count,
        args.seed,
        args.seed.wrapping_add(args.count as u64 - 1),
        json.manifest
    ));
    Ok(())
}
