//! Grasp datasets at scale: for each object of a batch, the planner's grasps plus candidates
//! drawn across the whole score range, every metric of each, and optionally its success in
//! physics trials, as one row per grasp in one Parquet file per shard.
//!
//! A batch is a list of objects ([`objects_in_dir`], [`read_manifest`]) cut into shards
//! ([`Shard`]: object `k` belongs to shard `k mod N`, chosen by `I/N` or by the environment of
//! a Slurm array or a Kubernetes Indexed Job). [`run_shard`] labels one shard: each object
//! ([`label_object`]) with its own seed from the run's seed and the mesh's SHA-256, so the
//! rows are the same whatever the shard count, the shard order or the number of threads. Its
//! two files are written under temporary names and renamed, the manifest last, and a shard
//! already written under the same configuration is skipped, so a killed or repeated worker
//! resumes where the batch stopped.
//!
//! ```
//! use grasp_dataset::{BatchConfig, ObjectSpec, Shard, ShardOutcome, run_shard, shard_paths};
//! use mesh_sampling::shapes;
//!
//! // A 3 x 5 x 8 cm box as an OBJ file.
//! let dir = std::env::temp_dir().join(format!("grasp_dataset_doc_{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let raw = shapes::cuboid(nalgebra::Vector3::new(0.03, 0.05, 0.08))?;
//! std::fs::write(dir.join("box.obj"), raw.to_obj())?;
//!
//! let objects = vec![ObjectSpec { id: "box".into(), mesh: dir.join("box.obj"), scale: 1.0, mass_kg: 0.2 }];
//! let mut cfg = BatchConfig::new("doc 0.1");
//! cfg.label.candidates = 10;
//! let out = dir.join("out");
//! let written = run_shard(&objects, Shard::whole(), &cfg, &out, &|_, _| {})?;
//! let m = written.manifest();
//! assert_eq!((m.objects[0].status.as_str(), m.rows), ("ok", m.objects[0].rows));
//! assert!(shard_paths(&out, Shard::whole()).0.is_file());
//! // The same configuration again: the shard is already there.
//! assert!(matches!(run_shard(&objects, Shard::whole(), &cfg, &out, &|_, _| {})?, ShardOutcome::Skipped(_)));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Frames: every pose and point is in the object's frame O (the mesh file's, scaled); the
//! rows' `X_OG` is the grasp frame G in O (y the closing axis, z the approach), row-major.

mod error;
mod objects;
mod rows;
mod run;
mod shard;
mod table;

pub use error::DatasetError;
pub use objects::{ObjectSpec, objects_in_dir, parse_manifest, read_manifest};
pub use rows::{GraspRow, ObjectRows, ObjectStatus, SimLabel, label_object, object_seed};
pub use run::{BatchConfig, ManifestObject, ShardManifest, ShardOutcome, run_shard, shard_paths};
pub use shard::Shard;
pub use table::{ParquetSink, SIM_COLUMNS, record_batch, schema};

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
