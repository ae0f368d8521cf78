//! Property tests: rows survive the Parquet file exactly, and shards partition any batch.

use std::sync::atomic::{AtomicUsize, Ordering};

use arrow_array::{
    Array, BooleanArray, FixedSizeListArray, Float64Array, StringArray, UInt32Array,
};
use grasp_dataset::{GraspRow, ParquetSink, Shard, SimLabel};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use proptest::prelude::*;

const METRICS: [&str; 3] = ["a", "b", "pfc"];

fn arb_row() -> impl Strategy<Value = GraspRow> {
    let f = -1.0e3..1.0e3f64;
    (
        "[a-z0-9]{1,8}",
        proptest::option::of(0usize..50),
        proptest::array::uniform16(f.clone()),
        proptest::array::uniform6(f.clone()),
        (f.clone(), f.clone()),
        proptest::collection::vec(proptest::option::of(f.clone()), 3),
        proptest::option::of((0usize..40, proptest::array::uniform4(0usize..10))),
    )
        .prop_map(|(id, rank, x, c, (width, roll), scores, sim)| GraspRow {
            object_id: id,
            mesh_sha256: "0".repeat(64),
            scale: 0.006,
            mass_kg: 0.25,
            planned_rank: rank,
            X_OG: x,
            contacts: c,
            normals: c.map(|v| v / 1e3),
            width,
            roll,
            scores,
            sim: sim.map(|(trials, failures)| SimLabel {
                trials,
                valid: trials,
                successes: trials / 2,
                rate: (trials > 0).then_some(0.5),
                failures,
            }),
        })
}

static FILE: AtomicUsize = AtomicUsize::new(0);

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn rows_read_back_exactly(rows in proptest::collection::vec(arb_row(), 0..40)) {
        let path = std::env::temp_dir().join(format!(
            "grasp_dataset_round_trip_{}_{}.parquet",
            std::process::id(),
            FILE.fetch_add(1, Ordering::Relaxed)
        ));
        let mut sink = ParquetSink::create(&path, METRICS.to_vec(), vec![("k".into(), "v".into())]).unwrap();
        // Two appends, so rows cross batch boundaries.
        let half = rows.len() / 2;
        sink.append(&rows[..half]).unwrap();
        sink.append(&rows[half..]).unwrap();
        sink.finish().unwrap();
        let reader = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&path).unwrap())
            .unwrap()
            .build()
            .unwrap();
        let mut back = Vec::new();
        for batch in reader {
            let b = batch.unwrap();
            let col = |n: &str| b.column_by_name(n).unwrap().clone();
            let f64s = |n: &str| col(n).as_any().downcast_ref::<Float64Array>().unwrap().clone();
            let u32s = |n: &str| col(n).as_any().downcast_ref::<UInt32Array>().unwrap().clone();
            let list = |n: &str, r: usize| -> Vec<f64> {
                let l = col(n);
                let l = l.as_any().downcast_ref::<FixedSizeListArray>().unwrap();
                let v = l.value(r);
                v.as_any().downcast_ref::<Float64Array>().unwrap().values().to_vec()
            };
            let ids = col("object_id");
            let ids = ids.as_any().downcast_ref::<StringArray>().unwrap();
            let planned = col("planned");
            let planned = planned.as_any().downcast_ref::<BooleanArray>().unwrap();
            let opt = |a: &Float64Array, r: usize| (!a.is_null(r)).then(|| a.value(r));
            let optu = |a: &UInt32Array, r: usize| (!a.is_null(r)).then(|| a.value(r) as usize);
            for r in 0..b.num_rows() {
                let trials = optu(&u32s("sim_trials"), r);
                back.push(GraspRow {
                    object_id: ids.value(r).to_string(),
                    mesh_sha256: col("mesh_sha256").as_any().downcast_ref::<StringArray>().unwrap().value(r).to_string(),
                    scale: f64s("scale").value(r),
                    mass_kg: f64s("mass").value(r),
                    planned_rank: optu(&u32s("rank"), r),
                    X_OG: list("X_OG", r).try_into().unwrap(),
                    contacts: list("contacts", r).try_into().unwrap(),
                    normals: list("normals", r).try_into().unwrap(),
                    width: f64s("width").value(r),
                    roll: f64s("roll").value(r),
                    scores: METRICS.iter().map(|m| opt(&f64s(m), r)).collect(),
                    sim: trials.map(|trials| SimLabel {
                        trials,
                        valid: optu(&u32s("sim_valid"), r).unwrap(),
                        successes: optu(&u32s("sim_successes"), r).unwrap(),
                        rate: opt(&f64s("sim_rate"), r),
                        failures: [
                            "sim_approach_collision",
                            "sim_no_grip",
                            "sim_drop_during_lift",
                            "sim_drop_during_shake",
                        ]
                        .map(|n| optu(&u32s(n), r).unwrap()),
                    }),
                });
                prop_assert_eq!(planned.value(r), back.last().unwrap().planned_rank.is_some());
            }
        }
        std::fs::remove_file(&path).unwrap();
        prop_assert_eq!(back, rows);
    }

    #[test]
    fn shards_partition_any_batch(n in 0usize..200, count in 1usize..17) {
        let mut owners = vec![0usize; n];
        for i in 0..count {
            let s = Shard::new(i, count).unwrap();
            for (k, o) in owners.iter_mut().enumerate() {
                *o += usize::from(s.holds(k));
            }
        }
        prop_assert!(owners.iter().all(|&o| o == 1));
        let text = format!("{}/{count}", count - 1);
        prop_assert_eq!(Shard::parse(&text).unwrap(), Shard::new(count - 1, count).unwrap());
    }
}
