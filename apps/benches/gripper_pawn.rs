//! gripper-collision on the real course pawn (12,240 triangles): all 100 roll angles of one
//! antipodal grasp, with the course's segment check and the swept check.
//! Targets (issue 5, medians): segment check <= 0.5 ms, swept check <= 5 ms.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gripper_collision::{
    Checks, ContactPair, ObjectGeometry, ParallelGripper, check_rolls, count_colliding_rolls,
};
use mesh_sampling::{
    AntipodalSampling, CandidateFilter, LoadOptions, MeshSurface, RepairOptions, sample_antipodal,
};

const PAWN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/fixtures/course/pawn.obj"
);

fn benches(c: &mut Criterion) {
    let mesh = match MeshSurface::load(PAWN, &LoadOptions::new(), &RepairOptions::default()) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("skipping gripper_pawn benches: {e}");
            return;
        }
    };
    let object = ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles()).unwrap();
    let gripper = ParallelGripper::baxter();
    let settings = AntipodalSampling::new(CandidateFilter::new(0.01, 0.04), 0.5, 1);
    let candidates = sample_antipodal(&mesh, &settings, 7).unwrap();
    let pair = &candidates.grasps[0];
    let grasp = ContactPair::new(pair.contacts[0].p_OS, pair.contacts[1].p_OS).unwrap();
    let segments = Checks::segments(&object);
    let swept = Checks::swept(&object);
    eprintln!(
        "course pawn: {} triangles, width {:.4} m, feasible rolls: swept {}, segments {}",
        object.num_triangles(),
        pair.width,
        check_rolls(&grasp, &gripper, &swept).feasible_count(),
        check_rolls(&grasp, &gripper, &segments).feasible_count()
    );

    let mut g = c.benchmark_group("course_pawn_100_rolls");
    g.bench_function("segment_check_report", |b| {
        b.iter(|| check_rolls(black_box(&grasp), &gripper, &segments))
    });
    g.bench_function("swept_check_report", |b| {
        b.iter(|| check_rolls(black_box(&grasp), &gripper, &swept))
    });
    g.bench_function("swept_check_count", |b| {
        b.iter(|| count_colliding_rolls(black_box(&grasp), &gripper, &swept))
    });
    g.finish();
}

criterion_group!(gripper, benches);
criterion_main!(gripper);
