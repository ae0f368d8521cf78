//! Checks a dataset folder written by `run_shard` / `baxter-grasp batch`: every shard's rows
//! read back, their count against the manifest, and every contact on its mesh's surface (the
//! mesh the manifest names, at its scale) to 1e-6 m.
//!
//! `cargo run --release -p grasp-dataset --example check_dataset -- DATASET_DIR`

use std::collections::HashMap;

use arrow_array::{Array, FixedSizeListArray, Float64Array, StringArray};
use grasp_dataset::ShardManifest;
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};
use nalgebra::Point3;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: check_dataset DATASET_DIR")?;
    let mut manifests: Vec<_> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".manifest.json"))
        .collect();
    manifests.sort();
    let (mut rows, mut contacts, mut worst) = (0usize, 0usize, 0.0f64);
    for path in &manifests {
        let m: ShardManifest = serde_json::from_str(&std::fs::read_to_string(path)?)?;
        let meshes: HashMap<&str, MeshSurface> = m
            .objects
            .iter()
            .filter(|o| o.status != "error")
            .map(|o| {
                let options = LoadOptions::new().with_scale(o.scale);
                let mesh = MeshSurface::load(&o.mesh, &options, &RepairOptions::default());
                mesh.map(|mesh| (o.id.as_str(), mesh))
            })
            .collect::<Result<_, _>>()?;
        let file = std::fs::File::open(path.with_file_name(&m.parquet))?;
        let mut shard_rows = 0;
        for batch in ParquetRecordBatchReaderBuilder::try_new(file)?.build()? {
            let batch = batch?;
            let col = |name: &str| batch.column_by_name(name).cloned().ok_or("missing column");
            let ids = col("object_id")?;
            let ids = ids
                .as_any()
                .downcast_ref::<StringArray>()
                .ok_or("object_id")?;
            let c = col("contacts")?;
            let c = c
                .as_any()
                .downcast_ref::<FixedSizeListArray>()
                .ok_or("contacts")?;
            for r in 0..batch.num_rows() {
                let mesh = &meshes[ids.value(r)];
                let v = c.value(r);
                let v = v
                    .as_any()
                    .downcast_ref::<Float64Array>()
                    .ok_or("contact values")?;
                for k in 0..2 {
                    let p = Point3::new(v.value(3 * k), v.value(3 * k + 1), v.value(3 * k + 2));
                    let d = mesh.project_point(&p)?.signed_distance.abs();
                    worst = worst.max(d);
                    contacts += 1;
                }
            }
            shard_rows += batch.num_rows();
        }
        if shard_rows != m.rows {
            return Err(format!(
                "{}: {shard_rows} rows, the manifest says {}",
                m.parquet, m.rows
            )
            .into());
        }
        rows += shard_rows;
    }
    println!(
        "{} shards, {rows} rows, {contacts} contacts, farthest {worst:.2e} m from its mesh",
        manifests.len()
    );
    if worst > 1e-6 {
        return Err(format!("a contact is {worst:.2e} m off its mesh (limit 1e-6 m)").into());
    }
    Ok(())
}
