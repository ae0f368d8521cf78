//! The hot path of a batch: one object's labels (plan, 100 candidates, every metric and pfc)
//! and the rows' conversion to a record batch.

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_dataset::{BatchConfig, ObjectSpec, label_object, record_batch};
use mesh_sampling::shapes;

fn write_obj(path: &std::path::Path) {
    let raw = shapes::pawn(0.05, 24).expect("pawn");
    std::fs::write(path, raw.to_obj()).expect("write the pawn");
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("grasp_dataset_bench_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mesh = dir.join("pawn.obj");
    write_obj(&mesh);
    let spec = ObjectSpec {
        id: "pawn".into(),
        mesh,
        scale: 1.0,
        mass_kg: 0.25,
    };
    let cfg = BatchConfig::new("bench");
    let mut g = c.benchmark_group("label");
    g.sample_size(10);
    g.bench_function("generated_pawn_100_candidates", |b| {
        b.iter(|| label_object(&spec, &cfg))
    });
    let rows = label_object(&spec, &cfg).rows;
    let metrics = BatchConfig::metric_columns();
    g.bench_function("record_batch_of_its_rows", |b| {
        b.iter(|| record_batch(&rows, &metrics).expect("rows"))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
