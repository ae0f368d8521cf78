//! The pick's hot paths: planning one grasp's whole sequence (IK at six waypoints, Cartesian
//! segments, time parametrisation, collision checks), which the reach check runs per roll, and
//! the reach-checked grasp choice on a box.

use baxter_driver::{Arm, SimBaxter, SimConfig};
use baxter_pick::{ArmScene, PickSetup, plan_grasps};
use criterion::{Criterion, criterion_group, criterion_main};
use grasp_planner::{PlanConfig, Sampler, robust_force_closure};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn bench(c: &mut Criterion) {
    let table_z = -0.2;
    let setup = PickSetup::new(Arm::Left, table_z);
    let mut sim = SimBaxter::new(SimConfig {
        table_top_z: table_z,
        ..SimConfig::default()
    })
    .unwrap();
    let scene = ArmScene::read(&mut sim, &setup).unwrap();
    let planner = scene.planner(&setup);
    let q_overhead = planner.overhead(setup.overhead_B).unwrap();
    let X_BO = Isometry3::translation(0.7, 0.3, -0.17);
    let X_OG = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
    );
    let X_BE = setup.sequence.endpoint_pose(&X_BO, &X_OG);
    c.bench_function("plan_grasp_sequence", |b| {
        b.iter(|| {
            planner
                .plan_grasp(&q_overhead, &X_BO, &X_BE, &setup.sequence)
                .unwrap()
        })
    });

    let size = Vector3::new(0.03, 0.03, 0.06);
    let mesh =
        MeshSurface::from_raw(shapes::cuboid(size).unwrap(), &RepairOptions::default()).unwrap();
    let mut cfg = PlanConfig::course(robust_force_closure());
    cfg.sampler = Sampler::Antipodal;
    cfg.min_height = 0.01;
    c.bench_function("plan_grasps_reach_checked_box", |b| {
        b.iter(|| plan_grasps(&mesh, &cfg, &setup, &X_BO, Some(&mut sim), true).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
