//! Benchmarks for the targets: FK ≤ 1 µs, IK (TRAC-IK protocol poses, 5 ms budget,
//! 1e-5 tolerance, mid-range seed), a 10-waypoint Cartesian path ≤ 5 ms.

#![allow(missing_docs, non_snake_case)]

use std::f64::consts::PI;
use std::hint::black_box;

use baxter_driver::cartesian::{CartesianOptions, compute_cartesian_path};
use baxter_driver::collision::CollisionModel;
use baxter_driver::ik::{IkGoal, IkOptions, IkSolver};
use baxter_driver::trajectory::{TimingOptions, time_parametrize};
use baxter_driver::{Arm, BaxterModel, NEUTRAL};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn kinematics(c: &mut Criterion) {
    let model = BaxterModel::new().unwrap();
    let chain = model.arm(Arm::Left);
    let q = [0.3, -0.4, 0.2, 1.1, -0.3, 0.8, 0.5];
    c.bench_function("fk_left_gripper", |b| {
        b.iter(|| chain.fk(black_box(&q)).unwrap())
    });
    c.bench_function("jacobian_left_gripper", |b| {
        b.iter(|| chain.jacobian(black_box(&q)).unwrap())
    });

    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let goals: Vec<IkGoal> = (0..1000)
        .map(|_| {
            let q: Vec<f64> = chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect();
            IkGoal::Pose(chain.fk(&q).unwrap())
        })
        .collect();
    let mid = chain.mid_range();
    let mut solver = IkSolver::new(chain);
    let opts = IkOptions::default();
    let mut k = 0;
    c.bench_function("ik_trac_protocol_pose", |b| {
        b.iter(|| {
            k = (k + 1) % goals.len();
            let _ = black_box(solver.solve(&goals[k], &mid, &opts));
        })
    });

    let down = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI);
    let start = Isometry3::from_parts(Translation3::new(0.65, 0.3, 0.0), down);
    let q0 = chain.ik(&IkGoal::Pose(start), &NEUTRAL, &opts).unwrap().q;
    // Ten waypoints around a 10 cm square and down: 1 m of path, ~100 IK steps.
    let corners = [
        (0.1, 0.0, 0.0),
        (0.1, 0.1, 0.0),
        (0.0, 0.1, 0.0),
        (0.0, 0.0, 0.0),
        (0.0, 0.0, -0.1),
    ];
    let waypoints: Vec<Isometry3<f64>> = (0..10)
        .map(|i| {
            let (x, y, z) = corners[i % 5];
            let z = z - 0.01 * (i / 5) as f64;
            Isometry3::from_parts(Translation3::new(0.65 + x, 0.3 + y, z), down)
        })
        .collect();
    c.bench_function("cartesian_path_10_waypoints", |b| {
        b.iter(|| {
            let p = compute_cartesian_path(
                chain,
                q0.as_slice(),
                black_box(&waypoints),
                &CartesianOptions::default(),
            )
            .unwrap();
            assert_eq!(p.fraction, 1.0, "{:?}", p.stop);
            p
        })
    });
    let path = compute_cartesian_path(
        chain,
        q0.as_slice(),
        &waypoints,
        &CartesianOptions::default(),
    )
    .unwrap();
    c.bench_function("time_parametrize_cartesian_path", |b| {
        b.iter(|| {
            time_parametrize(
                chain,
                black_box(&path.joint_path),
                &TimingOptions::default(),
            )
            .unwrap()
        })
    });
    let checker = CollisionModel::new(&model).unwrap();
    c.bench_function("collision_check_state", |b| {
        b.iter(|| checker.check_state(black_box(&q), &NEUTRAL))
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
