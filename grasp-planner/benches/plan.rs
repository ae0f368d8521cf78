//! The planner with the course's defaults and the swept check on a generated 6 cm pawn (the
//! course pawn's size): robust force closure, sampled Ferrari-Canny and the physical profile
//! (ranked by pfc), on one and two rayon threads. apps/benches/plan_pawn.rs runs the same on the course's own pawn mesh.
#![allow(missing_docs, non_snake_case)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_metrics::{Metric, SampledParams};
use grasp_planner::{
    HoldModel, NoProgress, PlanConfig, PointSource, PoseNoise, pfc, plan, robust_force_closure,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::Isometry3;

fn benches(c: &mut Criterion) {
    let raw = shapes::pawn(0.06, 48).expect("pawn");
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).expect("mesh");
    let mut g = c.benchmark_group("plan_generated_pawn");
    let metrics = [
        ("robust_force_closure", robust_force_closure()),
        // Stands for the physical profile: its config replaces the metric's below.
        ("physical_pfc", robust_force_closure()),
        (
            "ferrari_canny",
            Metric::FerrariCannySampled(SampledParams::default()),
        ),
    ];
    for (name, metric) in metrics {
        let cfg = if name == "physical_pfc" {
            PlanConfig::physical()
        } else {
            PlanConfig {
                points: PointSource::Surface,
                ..PlanConfig::course(metric)
            }
        };
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            let r = pool
                .install(|| plan(&mesh, &cfg, &NoProgress))
                .expect("plan");
            eprintln!(
                "{name} on {threads} thread(s): {} ({} grasps), {} rounds, {} scored, {} checked",
                r.stop.name(),
                r.grasps.len(),
                r.counts.rounds,
                r.counts.scored,
                r.counts.collision_checked
            );
            g.bench_function(format!("{name}_{threads}thread"), |b| {
                b.iter(|| pool.install(|| black_box(plan(&mesh, &cfg, &NoProgress).unwrap())))
            });
        }
    }
    g.finish();

    // The physical score's inner loop: close the jaws at 100 perturbed poses across the
    // pawn's head (jaw centre 5 cm up, closing along y) and check each hold.
    let model = HoldModel::new(mesh.mass_properties().p_OC);
    let X_OG = Isometry3::translation(0.0, 0.0, 0.05);
    let gripper = ParallelGripper::baxter();
    let noise = PoseNoise::default();
    let p = pfc(&mesh, &X_OG, &gripper, &model, &noise, 100, 0).expect("pfc");
    eprintln!("pfc across the head: {} of {} hold", p.successes, p.samples);
    c.bench_function("pfc_100_samples_generated_pawn", |b| {
        b.iter(|| black_box(pfc(&mesh, &X_OG, &gripper, &model, &noise, 100, 0).unwrap()))
    });
}

criterion_group!(plan_benches, benches);
criterion_main!(plan_benches);
