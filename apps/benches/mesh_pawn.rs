//! mesh-sampling on the real course pawn (12,240 triangles, 36,720 unwelded vertices): load +
//! repair, projection of points within 2 cm, ray casts, 1,000 surface samples.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions, sample_surface};
use nalgebra::{Point3, Vector3};

const PAWN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/fixtures/course/pawn.obj"
);

fn benches(c: &mut Criterion) {
    let load = || MeshSurface::load(PAWN, &LoadOptions::new(), &RepairOptions::default());
    let mesh = match load() {
        Ok(m) => m,
        Err(e) => {
            eprintln!("skipping mesh_pawn benches: {e}");
            return;
        }
    };
    let mut g = c.benchmark_group("course_pawn");
    g.bench_function("load_repair", |b| b.iter(|| load().unwrap()));

    // Points within 2 cm of the surface on both sides, and rays from 5 cm outside.
    let samples = sample_surface(&mesh, 1024, 11);
    let points: Vec<Point3<f64>> = samples
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let offset = 0.02 * ((k as f64 * 0.618_033_988_75).fract() * 2.0 - 1.0);
            s.p_OS + s.n_out_O.into_inner() * offset
        })
        .collect();
    let rays: Vec<(Point3<f64>, Vector3<f64>)> = samples
        .iter()
        .map(|s| {
            let o = s.p_OS + s.n_out_O.into_inner() * 0.05;
            (o, s.p_OS - o)
        })
        .collect();
    let mut k = 0;
    g.bench_function("project_within_2cm", |b| {
        b.iter(|| {
            k = (k + 1) % points.len();
            mesh.project_point(black_box(&points[k])).unwrap()
        })
    });
    let mut k = 0;
    g.bench_function("ray_cast", |b| {
        b.iter(|| {
            k = (k + 1) % rays.len();
            let (o, d) = &rays[k];
            mesh.cast_ray(black_box(o), black_box(d), f64::INFINITY)
                .unwrap()
        })
    });
    g.bench_function("surface_samples_1000", |b| {
        b.iter(|| sample_surface(black_box(&mesh), 1000, 5))
    });
    g.finish();
}

criterion_group!(mesh_pawn, benches);
criterion_main!(mesh_pawn);
