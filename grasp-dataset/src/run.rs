//! One shard of a batch, end to end: its objects labelled in parallel chunks, the rows
//! streamed into a Parquet file, a JSON manifest of every object's status, both written under
//! temporary names and renamed (the manifest last), and a shard already written for the same
//! configuration skipped.

use std::path::{Path, PathBuf};
use std::time::Instant;

use grasp_planner::{LabelConfig, PFC_NAME, PlanConfig};
use grasp_sim::{ColliderChoice, Protocol};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::rows::hex;
use crate::{DatasetError, ObjectSpec, ParquetSink, Shard, label_object};

/// Everything that decides a batch's rows.
#[derive(Debug, Clone)]
pub struct BatchConfig {
    /// The planner (its seed is replaced per object, its pfc ranking's mass by the object's).
    pub plan: PlanConfig,
    /// The candidates and scores beside the planned grasps (its mass replaced per object).
    pub label: LabelConfig,
    /// Physics trials of every row (`None`: analytic labels only).
    pub simulate: Option<Protocol>,
    /// The trials' object collider.
    pub collider: ColliderChoice,
    /// The run's seed; each object's comes from it and the mesh's content.
    pub seed: u64,
    /// The program and version that writes the files (e.g. `baxter-grasp 0.1.0`).
    pub program: String,
}

impl BatchConfig {
    /// The physical planner's defaults (what `plan` runs), 100 candidates, no simulation, the
    /// automatic collider, seed 0.
    pub fn new(program: impl Into<String>) -> Self {
        Self {
            plan: PlanConfig::physical(),
            label: LabelConfig::default(),
            simulate: None,
            collider: ColliderChoice::Auto,
            seed: 0,
            program: program.into(),
        }
    }

    /// The whole configuration in words (every field, as Rust's `Debug` prints it): stored in
    /// each file's metadata and hashed by [`BatchConfig::sha256`].
    pub fn description(&self) -> String {
        format!("{self:#?}")
    }

    /// SHA-256 (hex) of [`BatchConfig::description`]: two shards with the same hash hold rows
    /// of the same configuration.
    pub fn sha256(&self) -> String {
        hex(&Sha256::digest(self.description().as_bytes()))
    }

    /// Checks the planner's configuration and the protocol once for the whole batch.
    ///
    /// # Errors
    /// [`DatasetError::Plan`] or [`DatasetError::Sim`] naming the bad field.
    pub fn validate(&self) -> Result<(), DatasetError> {
        self.plan.validate()?;
        self.label.noise.validate()?;
        if self.label.pfc_samples == 0 {
            return Err(DatasetError::Invalid {
                field: "pfc samples",
                expected: "at least 1",
                got: "0".into(),
            });
        }
        if let Some(p) = &self.simulate {
            p.validate()?;
        }
        Ok(())
    }

    /// The score columns of the rows: grasp-metrics' names, then `pfc`.
    pub fn metric_columns() -> Vec<&'static str> {
        let mut m = grasp_metrics::Metric::NAMES.to_vec();
        m.push(PFC_NAME);
        m
    }
}

/// One object's line in a shard manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestObject {
    /// The object's id.
    pub id: String,
    /// The mesh file as listed.
    pub mesh: String,
    /// SHA-256 of the mesh file (`null` when it could not be read).
    pub sha256: Option<String>,
    /// The mesh's unit scale.
    pub scale: f64,
    /// The object's mass (kg).
    pub mass: f64,
    /// `ok`, `no_feasible` or `error`.
    pub status: String,
    /// Why, for `no_feasible` and `error`.
    pub reason: Option<String>,
    /// Rows written for it.
    pub rows: usize,
}

/// A shard's manifest: which objects it labelled and how, under which configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// The shard's index.
    pub shard: usize,
    /// The number of shards.
    pub shards: usize,
    /// [`BatchConfig::sha256`] of the run.
    pub config_sha256: String,
    /// [`BatchConfig::program`].
    pub program: String,
    /// The run's seed.
    pub seed: u64,
    /// The Parquet file's name (in the same folder).
    pub parquet: String,
    /// Rows in the file.
    pub rows: usize,
    /// Every object of the shard, in order.
    pub objects: Vec<ManifestObject>,
    /// Wall time of the run that wrote it (s).
    pub elapsed_s: f64,
}

/// What [`run_shard`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum ShardOutcome {
    /// The shard was labelled and its files written.
    Written(ShardManifest),
    /// Its files already existed for the same configuration: nothing was done.
    Skipped(ShardManifest),
}

impl ShardOutcome {
    /// The shard's manifest.
    pub fn manifest(&self) -> &ShardManifest {
        match self {
            Self::Written(m) | Self::Skipped(m) => m,
        }
    }
}

/// The paths of `shard`'s Parquet file and manifest in `out`.
pub fn shard_paths(out: &Path, shard: Shard) -> (PathBuf, PathBuf) {
    let stem = shard.file_stem();
    (
        out.join(format!("{stem}.parquet")),
        out.join(format!("{stem}.manifest.json")),
    )
}

fn io<'a>(
    action: &'static str,
    path: &'a Path,
) -> impl FnOnce(std::io::Error) -> DatasetError + 'a {
    move |source| DatasetError::Io {
        action,
        path: path.to_path_buf(),
        source,
    }
}

/// The manifest of a shard already written under `config_sha256`, if any.
fn existing(parquet: &Path, manifest: &Path, config_sha256: &str) -> Option<ShardManifest> {
    if !parquet.is_file() {
        return None;
    }
    let m: ShardManifest = serde_json::from_str(&std::fs::read_to_string(manifest).ok()?).ok()?;
    (m.config_sha256 == config_sha256).then_some(m)
}

/// Removes what a killed earlier worker of `shard` left: its hidden temporary files (a shard
/// is retried only after its worker died, so none of them is still being written).
fn remove_stale_temporaries(out: &Path, shard: Shard) {
    let prefix = format!(".{}.", shard.file_stem());
    let Ok(entries) = std::fs::read_dir(out) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(&prefix) && name.ends_with(".tmp") {
            // Best effort: a file that cannot be removed is only litter, never read.
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Labels `shard`'s objects of `objects` under `cfg` into `out` (created if missing):
/// `shard-IIIII-of-NNNNN.parquet` and its `.manifest.json`. Objects are labelled a chunk at
/// a time in parallel (results in object order), each chunk's rows appended to the file
/// before the next starts; `progress(done, total)` is called after each chunk. The files are
/// written under hidden temporary names and renamed, the manifest last, so a killed worker
/// leaves no partial shard (the next run of the shard removes its temporaries); when both
/// exist for the same configuration the shard is skipped.
///
/// # Errors
/// [`DatasetError`] for a configuration refused up front, or files that cannot be written;
/// an object that cannot be labelled is a status in the manifest, not an error.
pub fn run_shard(
    objects: &[ObjectSpec],
    shard: Shard,
    cfg: &BatchConfig,
    out: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<ShardOutcome, DatasetError> {
    let t0 = Instant::now();
    cfg.validate()?;
    let config_sha256 = cfg.sha256();
    let (parquet, manifest) = shard_paths(out, shard);
    if let Some(m) = existing(&parquet, &manifest, &config_sha256) {
        return Ok(ShardOutcome::Skipped(m));
    }
    std::fs::create_dir_all(out).map_err(io("create", out))?;
    remove_stale_temporaries(out, shard);
    let tmp = |p: &Path| {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        // The process id keeps two workers given the same shard from sharing a temporary file.
        p.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
    };
    let (parquet_tmp, manifest_tmp) = (tmp(&parquet), tmp(&manifest));
    let mine: Vec<&ObjectSpec> = objects
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.holds(*k))
        .map(|(_, o)| o)
        .collect();
    let metadata = vec![
        ("baxter_grasp.config".to_string(), cfg.description()),
        (
            "baxter_grasp.config_sha256".to_string(),
            config_sha256.clone(),
        ),
        ("baxter_grasp.seed".to_string(), cfg.seed.to_string()),
        ("baxter_grasp.program".to_string(), cfg.program.clone()),
        (
            "baxter_grasp.shard".to_string(),
            format!("{}/{}", shard.index(), shard.count()),
        ),
    ];
    let mut sink = ParquetSink::create(&parquet_tmp, BatchConfig::metric_columns(), metadata)?;
    // A chunk keeps both cores busy on small objects while bounding the rows held in memory.
    let chunk = 2 * rayon::current_num_threads().max(1);
    let mut entries = Vec::with_capacity(mine.len());
    let mut rows = 0;
    for (c, part) in mine.chunks(chunk).enumerate() {
        let labelled: Vec<_> = part.par_iter().map(|o| label_object(o, cfg)).collect();
        for l in &labelled {
            sink.append(&l.rows)?;
            rows += l.rows.len();
            entries.push(ManifestObject {
                id: l.spec.id.clone(),
                mesh: l.spec.mesh.display().to_string(),
                sha256: l.mesh_sha256.clone(),
                scale: l.spec.scale,
                mass: l.spec.mass_kg,
                status: l.status.name().to_string(),
                reason: l.status.reason().map(str::to_string),
                rows: l.rows.len(),
            });
        }
        progress((c * chunk + part.len()).min(mine.len()), mine.len());
    }
    sink.finish()?;
    std::fs::rename(&parquet_tmp, &parquet).map_err(io("rename", &parquet_tmp))?;
    let m = ShardManifest {
        shard: shard.index(),
        shards: shard.count(),
        config_sha256,
        program: cfg.program.clone(),
        seed: cfg.seed,
        parquet: parquet
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        rows,
        objects: entries,
        elapsed_s: t0.elapsed().as_secs_f64(),
    };
    let text = serde_json::to_string_pretty(&m).map_err(|e| DatasetError::Invalid {
        field: "manifest",
        expected: "serialisable",
        got: e.to_string(),
    })? + "\n";
    std::fs::write(&manifest_tmp, text).map_err(io("write", &manifest_tmp))?;
    std::fs::rename(&manifest_tmp, &manifest).map_err(io("rename", &manifest_tmp))?;
    Ok(ShardOutcome::Written(m))
}
