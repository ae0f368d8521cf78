//! A batch end to end on generated meshes: rows independent of sharding and threads, the
//! files read back, resume, and per-object failures as statuses.

use std::path::{Path, PathBuf};

use arrow_array::{Array, FixedSizeListArray, Float64Array, RecordBatch, StringArray};
use grasp_dataset::{
    BatchConfig, DatasetError, ObjectSpec, Shard, ShardOutcome, run_shard, shard_paths,
};
use mesh_sampling::{LoadOptions, MeshSurface, RawMesh, RepairOptions, shapes};
use nalgebra::{Point3, Vector3};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grasp_dataset_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_obj(path: &Path, raw: &RawMesh) {
    std::fs::write(path, raw.to_obj()).unwrap();
}

/// Three small objects the narrow fingers hold, and their specs.
fn objects(dir: &Path) -> Vec<ObjectSpec> {
    let meshes = [
        (
            "box",
            shapes::cuboid(Vector3::new(0.03, 0.04, 0.06)).unwrap(),
        ),
        ("can", shapes::cylinder(0.015, 0.07, 32).unwrap()),
        ("pawn", shapes::pawn(0.05, 24).unwrap()),
    ];
    meshes
        .iter()
        .map(|(id, raw)| {
            let mesh = dir.join(format!("{id}.obj"));
            write_obj(&mesh, raw);
            ObjectSpec {
                id: (*id).into(),
                mesh,
                scale: 1.0,
                mass_kg: 0.2,
            }
        })
        .collect()
}

fn config() -> BatchConfig {
    let mut cfg = BatchConfig::new("test 0.1");
    cfg.label.candidates = 8;
    cfg.label.pfc_samples = 10;
    cfg.seed = 7;
    cfg
}

fn read(path: &Path) -> (Vec<RecordBatch>, Vec<(String, String)>) {
    let file = std::fs::File::open(path).unwrap();
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    let meta = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(|kv| (kv.key, kv.value.unwrap_or_default()))
        .collect();
    let batches = builder
        .build()
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    (batches, meta)
}

/// Every row of a shard's file, keyed by object then position, as comparable text.
fn rows_by_object(path: &Path) -> Vec<(String, String)> {
    let (batches, _) = read(path);
    let mut out = Vec::new();
    for b in &batches {
        let ids = b.column(0).as_any().downcast_ref::<StringArray>().unwrap();
        for r in 0..b.num_rows() {
            let cells: Vec<String> = (0..b.num_columns())
                .map(|c| format!("{:?}", b.column(c).slice(r, 1)))
                .collect();
            out.push((ids.value(r).to_string(), cells.join("|")));
        }
    }
    out
}

#[test]
fn rows_do_not_depend_on_the_shard_count_order_or_threads() {
    let dir = temp("shards");
    let specs = objects(&dir);
    let cfg = config();
    let whole = dir.join("whole");
    run_shard(&specs, Shard::whole(), &cfg, &whole, &|_, _| {}).unwrap();
    let mut one: Vec<_> = rows_by_object(&shard_paths(&whole, Shard::whole()).0);
    // Two shards, the second run first, on a single thread.
    let split = dir.join("split");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut two = Vec::new();
    for i in [1, 0] {
        let s = Shard::new(i, 2).unwrap();
        pool.install(|| run_shard(&specs, s, &cfg, &split, &|_, _| {}))
            .unwrap();
        two.extend(rows_by_object(&shard_paths(&split, s).0));
    }
    assert!(one.len() > 3 * 8, "{} rows", one.len());
    // Rows keep their order within an object; objects are compared in one order.
    one.sort_by(|a, b| a.0.cmp(&b.0));
    two.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(one, two);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_file_holds_the_configuration_and_rows_on_the_mesh() {
    let dir = temp("read");
    let specs = objects(&dir);
    let cfg = config();
    let out = dir.join("out");
    let m = run_shard(&specs, Shard::whole(), &cfg, &out, &|_, _| {}).unwrap();
    let m = m.manifest().clone();
    let (parquet, manifest) = shard_paths(&out, Shard::whole());
    let (batches, meta) = read(&parquet);
    let total: usize = batches.iter().map(RecordBatch::num_rows).sum();
    assert_eq!(total, m.rows);
    assert_eq!(m.objects.iter().map(|o| o.rows).sum::<usize>(), total);
    assert!(
        m.objects.iter().all(|o| o.status == "ok"),
        "{:?}",
        m.objects
    );
    let get = |k: &str| {
        meta.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    assert_eq!(get("baxter_grasp.config_sha256"), Some(cfg.sha256()));
    assert_eq!(get("baxter_grasp.seed").as_deref(), Some("7"));
    assert_eq!(get("baxter_grasp.program").as_deref(), Some("test 0.1"));
    assert!(
        get("baxter_grasp.config")
            .unwrap()
            .contains("candidates: 8")
    );
    let on_disk: grasp_dataset::ShardManifest =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    assert_eq!(on_disk, m);
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // Every contact is on its mesh surface (frame O) to 1e-6 m, every width their distance.
    for b in &batches {
        let schema = b.schema();
        let col = |name: &str| b.column(schema.index_of(name).unwrap()).clone();
        let ids = col("object_id");
        let ids = ids.as_any().downcast_ref::<StringArray>().unwrap();
        let contacts = col("contacts");
        let contacts = contacts
            .as_any()
            .downcast_ref::<FixedSizeListArray>()
            .unwrap();
        let widths = col("width");
        let widths = widths.as_any().downcast_ref::<Float64Array>().unwrap();
        let pfc = col("pfc");
        let pfc = pfc.as_any().downcast_ref::<Float64Array>().unwrap();
        assert_eq!(col("sim_rate").null_count(), b.num_rows());
        for r in 0..b.num_rows() {
            let spec = specs.iter().find(|s| s.id == ids.value(r)).unwrap();
            let mesh =
                MeshSurface::load(&spec.mesh, &LoadOptions::new(), &RepairOptions::default())
                    .unwrap();
            let v = contacts.value(r);
            let v = v.as_any().downcast_ref::<Float64Array>().unwrap();
            let p = |k: usize| Point3::new(v.value(3 * k), v.value(3 * k + 1), v.value(3 * k + 2));
            for k in 0..2 {
                let d = mesh.project_point(&p(k)).unwrap().signed_distance;
                assert!(
                    d.abs() < 1e-6,
                    "{} row {r}: contact {k} is {d} m off",
                    spec.id
                );
            }
            assert!(((p(1) - p(0)).norm() - widths.value(r)).abs() < 1e-9);
            assert!((0.0..=1.0).contains(&pfc.value(r)));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_written_shard_is_skipped_and_another_configuration_rewrites_it() {
    let dir = temp("resume");
    let specs = objects(&dir)[..1].to_vec();
    let mut cfg = config();
    let out = dir.join("out");
    // What a worker killed mid-write leaves: a hidden temporary file, removed by the next run.
    std::fs::create_dir_all(&out).unwrap();
    let stale = out.join(".shard-00000-of-00001.parquet.99999.tmp");
    std::fs::write(&stale, "partial").unwrap();
    let first = run_shard(&specs, Shard::whole(), &cfg, &out, &|_, _| {}).unwrap();
    assert!(matches!(first, ShardOutcome::Written(_)));
    assert!(!stale.exists());
    let again = run_shard(&specs, Shard::whole(), &cfg, &out, &|_, _| {}).unwrap();
    assert_eq!(again, ShardOutcome::Skipped(first.manifest().clone()));
    cfg.seed = 8;
    let other = run_shard(&specs, Shard::whole(), &cfg, &out, &|_, _| {}).unwrap();
    assert!(matches!(other, ShardOutcome::Written(_)));
    assert_ne!(
        other.manifest().config_sha256,
        first.manifest().config_sha256
    );
    // A manifest without its Parquet file is not a written shard.
    std::fs::remove_file(shard_paths(&out, Shard::whole()).0).unwrap();
    let redone = run_shard(&specs, Shard::whole(), &cfg, &out, &|_, _| {}).unwrap();
    assert!(matches!(redone, ShardOutcome::Written(_)));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn broken_objects_are_statuses_and_bad_settings_errors() {
    let dir = temp("broken");
    let mut specs = objects(&dir)[..1].to_vec();
    std::fs::write(dir.join("junk.obj"), "this is not a mesh\n").unwrap();
    for (id, mesh) in [
        ("junk", dir.join("junk.obj")),
        ("gone", dir.join("gone.obj")),
    ] {
        specs.push(ObjectSpec {
            id: id.into(),
            mesh,
            scale: 1.0,
            mass_kg: 0.2,
        });
    }
    let out = dir.join("out");
    let m = run_shard(&specs, Shard::whole(), &config(), &out, &|_, _| {}).unwrap();
    let o = &m.manifest().objects;
    assert_eq!(o[0].status, "ok");
    assert_eq!((o[1].status.as_str(), o[1].rows), ("error", 0));
    assert!(o[1].sha256.is_some() && o[1].reason.is_some());
    assert_eq!(
        (o[2].status.as_str(), o[2].sha256.as_deref()),
        ("error", None)
    );
    assert!(o[2].reason.as_deref().unwrap().contains("cannot read"));
    let mut bad = config();
    bad.plan.top = 0;
    let e = run_shard(&specs, Shard::whole(), &bad, &dir.join("bad"), &|_, _| {}).unwrap_err();
    assert!(
        matches!(e, DatasetError::Plan(_)) && e.is_bad_input(),
        "{e}"
    );
    bad = config();
    bad.simulate = Some(grasp_sim::Protocol {
        trials: 0,
        ..grasp_sim::Protocol::default()
    });
    let e = run_shard(&specs, Shard::whole(), &bad, &dir.join("bad"), &|_, _| {}).unwrap_err();
    assert!(e.to_string().starts_with("simulation protocol"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulated_rows_carry_their_trials() {
    let dir = temp("sim");
    let specs = objects(&dir)[..1].to_vec();
    let mut cfg = config();
    cfg.label.candidates = 2;
    cfg.simulate = Some(grasp_sim::Protocol {
        trials: 2,
        half_step_rerun: false,
        ..grasp_sim::Protocol::default()
    });
    let out = dir.join("out");
    run_shard(&specs, Shard::whole(), &cfg, &out, &|_, _| {}).unwrap();
    let rows = grasp_dataset::label_object(&specs[0], &cfg).rows;
    assert!(!rows.is_empty());
    for r in &rows {
        let s = r.sim.unwrap();
        assert_eq!(s.trials, 2);
        assert_eq!(s.successes + s.failures.iter().sum::<usize>(), s.valid);
    }
    let (batches, _) = read(&shard_paths(&out, Shard::whole()).0);
    let b = &batches[0];
    let trials = b.column(b.schema().index_of("sim_trials").unwrap());
    assert_eq!(trials.null_count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
