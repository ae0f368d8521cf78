//! Hot paths on a generated pawn of the course pawn's size (about 12,000 triangles):
//! load + repair of its unwelded OBJ text, projection of points within 2 cm, ray casts (one,
//! and a gripper pad's 27 one by one and as a packet, also on a ball smaller than the pad),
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

/// `n` pads' grids of 3 x 9 parallel rays (1.6 cm across, 7.85 cm along), each centred 5 cm
/// out from a surface point along its normal and cast back along the normal.
fn pad_grids(mesh: &MeshSurface, n: usize) -> Vec<([Point3<f64>; 27], Vector3<f64>)> {
    sample_surface(mesh, n, 13)
        .iter()
        .map(|s| {
            let d = -s.n_out_O.into_inner();
            let e1 = d.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
            let e2 = d.cross(&e1);
            let centre = s.p_OS - d * 0.05;
            let mut origins = [Point3::origin(); 27];
            for (r, o) in origins.iter_mut().enumerate() {
                let (i, k) = ((r % 3) as f64, (r / 3) as f64);
                *o = centre + e1 * (0.008 * (i - 1.0)) + e2 * (0.0098 * (k - 4.0));
            }
            (origins, d)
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
    // A 3 cm ball of 320 triangles, smaller than a pad, as the dataset's objects are.
    let small = MeshSurface::from_raw(
        shapes::icosphere(0.015, 2).unwrap(),
        &RepairOptions::default(),
    )
    .unwrap();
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
    // A Baxter pad's 3 x 9 closing rays (1.6 x 7.85 cm), 5 cm out from a surface point along
    // its normal, aimed back at the surface: one by one, and as one packet.
    for (name, target) in [("pawn", &mesh), ("small_sphere", &small)] {
        let pads = pad_grids(target, 64);
        let mut k = 0;
        g.bench_function(format!("pad_27_rays_one_by_one/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % pads.len();
                let (origins, d) = &pads[k];
                origins
                    .iter()
                    .map(|o| target.cast_ray(black_box(o), d, f64::INFINITY).unwrap())
                    .filter(Option::is_some)
                    .count()
            })
        });
        let mut k = 0;
        let mut hits = [None; 27];
        g.bench_function(format!("pad_27_rays_packet/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % pads.len();
                let (origins, d) = &pads[k];
                target
                    .cast_parallel_rays(black_box(origins), d, f64::INFINITY, &mut hits)
                    .unwrap();
                hits.iter().filter(|h| h.is_some()).count()
            })
        });
    }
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
