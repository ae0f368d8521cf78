//! Hot paths on a generated pawn of the course pawn's size (about 12,000 triangles):
//! load + repair of its unwelded OBJ text, projection of points within 2 cm, ray casts,
//! 1,000 area-uniform surface samples, and the resting pose of the pawn put down tilted.
//! `apps/benches/mesh_pawn.rs` runs the same on the real course pawn.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions, read_obj, sample_surface, shapes};
use nalgebra::{Point3, Vector3};

fn obj_text(raw: &mesh_sampling::RawMesh) -> String {
    let mut s = String::new();
    for t in &raw.triangles {
        for &i in t {
            let p = raw.positions[i as usize];
            let _ = writeln!(s, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z);
        }
    }
    for k in 0..raw.triangles.len() {
        let _ = writeln!(s, "f {} {} {}", 3 * k + 1, 3 * k + 2, 3 * k + 3);
    }
    s
}

/// Query points within 2 cm of the surface, both sides.
fn near_points(mesh: &MeshSurface, n: usize) -> Vec<Point3<f64>> {
    sample_surface(mesh, n, 11)
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let offset = 0.02 * ((k as f64 * 0.618_033_988_75).fract() * 2.0 - 1.0);
            s.p_OS + s.n_out_O.into_inner() * offset
        })
        .collect()
}

/// Rays from 5 cm outside the surface aimed at surface points.
fn rays(mesh: &MeshSurface, n: usize) -> Vec<(Point3<f64>, Vector3<f64>)> {
    sample_surface(mesh, n, 12)
        .iter()
        .map(|s| {
            let origin = s.p_OS + s.n_out_O.into_inner() * 0.05;
            (origin, s.p_OS - origin)
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let raw = shapes::pawn(0.15, 300).expect("valid pawn");
    let text = obj_text(&raw);
    let mut g = c.benchmark_group("generated_pawn");
    g.bench_function("load_repair_12k_triangles", |b| {
        b.iter(|| {
            let raw = read_obj(black_box(text.as_bytes()), &LoadOptions::new()).unwrap();
            MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
        })
    });
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let points = near_points(&mesh, 1024);
    let mut k = 0;
    g.bench_function("project_within_2cm", |b| {
        b.iter(|| {
            k = (k + 1) % points.len();
            mesh.project_point(black_box(&points[k])).unwrap()
        })
    });
    let rays = rays(&mesh, 1024);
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
    // Put down 60 degrees off its base, the pawn topples: the walk over the hull's faces.
    let p_OC = mesh.mass_properties().p_OC;
    let tilt = 60f64.to_radians();
    let down_O = Vector3::new(tilt.sin(), 0.0, -tilt.cos());
    let rest = mesh.resting_pose(&p_OC, &down_O).unwrap();
    eprintln!(
        "resting_pose from 60 degrees: {} pivots, margin {:.4} m",
        rest.pivots, rest.margin
    );
    g.bench_function("resting_pose_from_60_degrees", |b| {
        b.iter(|| {
            mesh.resting_pose(black_box(&p_OC), black_box(&down_O))
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(queries, benches);
criterion_main!(queries);
