//! The two targets: one trial on the pawn with the decomposition collider at 480 Hz
//! (<= 40 ms median) and 50 trials on 2 cores (<= 1.2 s). The pawn is the generated 10 cm
//! pawn, grasped across its head from above.

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_sim::{ColliderChoice, ObjectModel, Protocol, SimGrasp, run_trial, settle, simulate};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;

fn pawn_and_grasp() -> (ObjectModel, SimGrasp) {
    let pawn =
        MeshSurface::from_raw(shapes::pawn(0.1, 48).unwrap(), &RepairOptions::default()).unwrap();
    let z = 0.81 / 0.98 * 0.1;
    let hit = |y: f64| {
        pawn.cast_ray(&Point3::new(0.0, y, z), &Vector3::new(0.0, -y, 0.0), 1.0)
            .unwrap()
            .unwrap()
            .p_OH
    };
    let grasp = SimGrasp::from_contacts(hit(-0.2), hit(0.2), -Vector3::z()).unwrap();
    let model = ObjectModel::from_mesh(&pawn, ColliderChoice::Decomposition).unwrap();
    (model, grasp)
}

fn bench(c: &mut Criterion) {
    let (model, grasp) = pawn_and_grasp();
    let gripper = ParallelGripper::baxter();
    let protocol = Protocol::default();
    let X_WO = settle(&model, &protocol).unwrap();
    let mut group = c.benchmark_group("grasp-sim");
    group.sample_size(20);
    let mut i = 0;
    group.bench_function("one trial, pawn, decomposition, 480 Hz", |b| {
        b.iter(|| {
            i += 1;
            black_box(run_trial(&grasp, &model, &gripper, &protocol, &X_WO, 1, i % 50).unwrap())
        })
    });
    group.sample_size(10);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    group.bench_function("50 trials, pawn, decomposition, 2 threads", |b| {
        b.iter(|| {
            pool.install(|| black_box(simulate(&grasp, &model, &gripper, &protocol, 1).unwrap()))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
