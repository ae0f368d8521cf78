//! A small dataset from generated objects: eight random unions of convex pieces, labelled in
//! two shards, each shard's Parquet file read back.
//!
//! `cargo run --release -p grasp-dataset --example generated_batch`

use grasp_dataset::{BatchConfig, ObjectSpec, Shard, run_shard, shard_paths};
use mesh_sampling::shapes;
use parquet::file::reader::{FileReader, SerializedFileReader};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("generated_batch_{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let mut objects = Vec::new();
    for i in 0..8 {
        let mesh = dir.join(format!("{i:05}.obj"));
        std::fs::write(&mesh, shapes::random_object(i).to_obj())?;
        objects.push(ObjectSpec {
            id: format!("{i:05}"),
            mesh,
            scale: 1.0,
            mass_kg: 0.1,
        });
    }
    let mut cfg = BatchConfig::new("generated_batch example");
    cfg.label.candidates = 20;
    let out = dir.join("dataset");
    for i in 0..2 {
        let shard = Shard::new(i, 2)?;
        let written = run_shard(&objects, shard, &cfg, &out, &|_, _| {})?;
        let m = written.manifest();
        let (parquet, _) = shard_paths(&out, shard);
        let rows = SerializedFileReader::new(std::fs::File::open(&parquet)?)?
            .metadata()
            .file_metadata()
            .num_rows();
        println!("{} ({rows} rows, {:.1} s):", parquet.display(), m.elapsed_s);
        for o in &m.objects {
            println!(
                "  {} {:>11} {:>4} rows {}",
                o.id,
                o.status,
                o.rows,
                o.reason.as_deref().unwrap_or("")
            );
        }
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
