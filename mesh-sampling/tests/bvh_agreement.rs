//! The crate's BVH against brute force and against parry3d-f64, on random shapes, random
//! rigid motions, random triangle soups and random query points.

use mesh_sampling::{Feature, MeshSurface, RawMesh, RepairOptions, shapes};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::Vector as GVec;
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Closest point on a segment.
fn on_segment(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> Point3<f64> {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    a + ab * t
}

/// Closest point on a triangle, computed differently from the crate (plane projection, then
/// the three edges).
fn on_triangle(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> Point3<f64> {
    let n = (b - a).cross(&(c - a)).normalize();
    let q = p - n * n.dot(&(p - a));
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|(u, v)| (*v - *u).cross(&(q - *u)).dot(&n) >= 0.0);
    if inside {
        return q;
    }
    [
        on_segment(p, a, b),
        on_segment(p, b, c),
        on_segment(p, c, a),
    ]
    .into_iter()
    .min_by(|x, y| (x - p).norm().total_cmp(&(y - p).norm()))
    .unwrap()
}

fn corners(mesh: &MeshSurface, t: usize) -> [Point3<f64>; 3] {
    mesh.triangles()[t].map(|i| mesh.vertices()[i as usize])
}

fn brute_distance(mesh: &MeshSurface, p: &Point3<f64>) -> f64 {
    (0..mesh.triangles().len())
        .map(|t| {
            let [a, b, c] = corners(mesh, t);
            (on_triangle(p, &a, &b, &c) - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Moeller-Trumbore over every triangle, both sides.
fn brute_ray(mesh: &MeshSurface, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
    let mut best: Option<f64> = None;
    for t in 0..mesh.triangles().len() {
        let [a, b, c] = corners(mesh, t);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(&e2);
        let det = e1.dot(&p);
        if det.abs() < 1e-300 {
            continue;
        }
        let s = o - a;
        let u = s.dot(&p) / det;
        let q = s.cross(&e1);
        let v = d.dot(&q) / det;
        let toi = e2.dot(&q) / det;
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && toi >= 0.0 && best.is_none_or(|b| toi < b) {
            best = Some(toi);
        }
    }
    best
}

fn parry(mesh: &MeshSurface) -> TriMesh {
    TriMesh::with_flags(
        mesh.vertices()
            .iter()
            .map(|p| GVec::new(p.x, p.y, p.z))
            .collect(),
        mesh.triangles().to_vec(),
        TriMeshFlags::empty(),
    )
    .unwrap()
}

fn motion(seed: u64) -> Isometry3<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let rot = UnitQuaternion::from_scaled_axis(axis * 3.0);
    let t = Vector3::new(
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.3..0.3),
    );
    Isometry3::from_parts(Translation3::from(t), rot)
}

/// A random closed shape with random proportions, or a random triangle soup, moved rigidly.
fn random_shape(kind: usize, seed: u64) -> MeshSurface {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut r = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let raw = match kind % 6 {
        0 => shapes::cuboid(Vector3::new(r(0.01, 0.2), r(0.01, 0.2), r(0.01, 0.2))).unwrap(),
        1 => shapes::icosphere(r(0.01, 0.1), r(0.0, 3.99) as u32).unwrap(),
        2 => shapes::torus(
            r(0.04, 0.08),
            r(0.005, 0.03),
            8 + r(0.0, 30.0) as usize,
            6 + r(0.0, 12.0) as usize,
        )
        .unwrap(),
        3 => shapes::pawn(r(0.05, 0.2), 6 + r(0.0, 60.0) as usize).unwrap(),
        4 => shapes::cylinder(r(0.005, 0.05), r(0.01, 0.2), 3 + r(0.0, 40.0) as usize).unwrap(),
        _ => {
            let n = 1 + r(0.0, 300.0) as usize;
            let mut positions = Vec::new();
            let mut triangles = Vec::new();
            for k in 0..n {
                let c = Point3::new(r(-0.1, 0.1), r(-0.1, 0.1), r(-0.1, 0.1));
                let size = r(0.001, 0.05);
                for _ in 0..3 {
                    positions
                        .push(c + Vector3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)) * size);
                }
                let b = 3 * k as u32;
                triangles.push([b, b + 1, b + 2]);
            }
            RawMesh::new(positions, triangles)
        }
    };
    let raw = raw.transformed(&motion(seed ^ 0x5eed));
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

fn query_points(mesh: &MeshSurface, n: usize, seed: u64) -> Vec<Point3<f64>> {
    let b = mesh.report().bounding_box;
    let pad = 0.5 * mesh.diagonal();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            Point3::new(
                rng.random_range(b.min.x - pad..b.max.x + pad),
                rng.random_range(b.min.y - pad..b.max.y + pad),
                rng.random_range(b.min.z - pad..b.max.z + pad),
            )
        })
        .collect()
}

/// Points near the surface, as robust force closure asks for them: vertices moved by up to a
/// tenth of the diagonal, where many triangles are almost equally near and the lower bounds
/// that skip them are tight.
fn near_points(mesh: &MeshSurface, n: usize, seed: u64) -> Vec<Point3<f64>> {
    let step = 0.1 * mesh.diagonal();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let v = mesh.vertices();
    (0..n)
        .map(|_| {
            let p = v[rng.random_range(0..v.len())];
            p + Vector3::new(
                rng.random_range(-step..step),
                rng.random_range(-step..step),
                rng.random_range(-step..step),
            )
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn projection_agrees_with_brute_force_and_parry(kind in 0usize..6, seed in any::<u64>()) {
        let mesh = random_shape(kind, seed);
        let reference = parry(&mesh);
        let scale = mesh.diagonal();
        let near = near_points(&mesh, 24, seed.wrapping_add(2));
        for q in query_points(&mesh, 24, seed.wrapping_add(1)).into_iter().chain(near) {
            let p = mesh.project_point(&q).unwrap();
            let brute = brute_distance(&mesh, &q);
            prop_assert!((p.distance() - brute).abs() <= 1e-12 * scale, "{} vs {}", p.distance(), brute);
            let parry = reference.project_local_point(GVec::new(q.x, q.y, q.z), false).point;
            let parry_d = (Point3::new(parry.x, parry.y, parry.z) - q).norm();
            prop_assert!((p.distance() - parry_d).abs() <= 1e-12 * scale);
            // The point lies on the reported triangle, at the reported distance.
            let [a, b, c] = corners(&mesh, p.triangle);
            prop_assert!((on_triangle(&p.p_OS, &a, &b, &c) - p.p_OS).norm() <= 1e-12 * scale);
            prop_assert!(((q - p.p_OS).norm() - p.distance()).abs() <= 1e-15 * scale);
            // The pseudo-normal rule: the face normal on a face, the feature's own normal else.
            let tri = mesh.triangles()[p.triangle];
            match p.feature {
                Feature::Face => prop_assert_eq!(p.n_out_O, mesh.face_normals()[p.triangle]),
                Feature::Vertex(v) => {
                    prop_assert!(tri.contains(&v));
                    prop_assert_eq!(p.n_out_O, mesh.vertex_normals()[v as usize]);
                    prop_assert!((mesh.vertices()[v as usize] - p.p_OS).norm() <= 1e-12 * scale);
                }
                Feature::Edge([u, v]) => {
                    prop_assert!(tri.contains(&u) && tri.contains(&v) && u != v);
                    let (pu, pv) = (mesh.vertices()[u as usize], mesh.vertices()[v as usize]);
                    prop_assert!((on_segment(&p.p_OS, &pu, &pv) - p.p_OS).norm() <= 1e-12 * scale);
                }
            }
        }
    }

    #[test]
    fn ray_casts_agree_with_brute_force_and_parry(kind in 0usize..6, seed in any::<u64>()) {
        let mesh = random_shape(kind, seed);
        let reference = parry(&mesh);
        let scale = mesh.diagonal();
        let targets = query_points(&mesh, 24, seed.wrapping_add(2));
        let origins = query_points(&mesh, 24, seed.wrapping_add(3));
        for (o, t) in origins.iter().zip(&targets) {
            let d = (t - o).normalize();
            let hit = mesh.cast_ray(o, &d, f64::INFINITY).unwrap().map(|h| h.distance);
            let brute = brute_ray(&mesh, o, &d);
            let ray = Ray::new(GVec::new(o.x, o.y, o.z), GVec::new(d.x, d.y, d.z));
            let parry = reference.cast_local_ray(&ray, f64::MAX, false);
            match (hit, brute, parry) {
                (Some(h), Some(b), Some(p)) => {
                    prop_assert!((h - b).abs() <= 1e-9 * scale, "{} vs {}", h, b);
                    prop_assert!((h - p).abs() <= 1e-9 * scale, "{} vs parry {}", h, p);
                }
                (None, None, None) => {}
                // A ray through an edge or vertex to rounding: all must then agree on the
                // distance whenever two of them hit.
                (h, b, p) => {
                    let hits: Vec<f64> = [h, b, p].into_iter().flatten().collect();
                    prop_assert!(hits.windows(2).all(|w| (w[0] - w[1]).abs() <= 1e-9 * scale));
                    // Only grazing rays may disagree about hitting at all.
                    let d_edge = hits[0];
                    let at = o + d * d_edge;
                    prop_assert!(brute_distance(&mesh, &at) <= 1e-9 * scale);
                }
            }
        }
    }
}

/// Unit vectors across `d`.
fn across(d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let e1 = d.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
    (e1, d.cross(&e1))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Packets are exact: every ray's hit is the single ray's, bit for bit, whether the rays
    /// form a pad's grid on a plane across the direction (as the planner casts them) or start
    /// anywhere, in one packet or several, bounded or not.
    #[test]
    fn parallel_rays_equal_single_rays(
        kind in 0usize..6,
        seed in any::<u64>(),
        across_n in 1usize..7,
        along_n in 1usize..10,
        scattered in 0usize..12,
        bounded in any::<bool>(),
    ) {
        let mesh = random_shape(kind, seed);
        let scale = mesh.diagonal();
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37);
        let target = query_points(&mesh, 1, seed.wrapping_add(4))[0];
        let from = query_points(&mesh, 1, seed.wrapping_add(5))[0];
        // Not normalised: the packet scales it as cast_ray does.
        let d = (target - from) * rng.random_range(0.1..10.0);
        let (e1, e2) = across(&d.normalize());
        // A grid about as large as the shape, centred on the line from `from` to `target`.
        let (w, l) = (rng.random_range(0.1..1.0) * scale, rng.random_range(0.1..1.5) * scale);
        let mut origins = Vec::new();
        for i in 0..across_n {
            for k in 0..along_n {
                let x = w * (i as f64 / (across_n.max(2) - 1) as f64 - 0.5);
                let z = l * (k as f64 / (along_n.max(2) - 1) as f64 - 0.5);
                origins.push(from + e1 * x + e2 * z);
            }
        }
        origins.extend(query_points(&mesh, scattered, seed.wrapping_add(6)));
        let max_distance = if bounded { rng.random_range(0.0..1.5) * scale } else { f64::INFINITY };
        let mut hits = vec![None; origins.len()];
        mesh.cast_parallel_rays(&origins, &d, max_distance, &mut hits).unwrap();
        for (o, hit) in origins.iter().zip(&hits) {
            prop_assert_eq!(*hit, mesh.cast_ray(o, &d, max_distance).unwrap(), "from {}", o);
        }
    }
}

#[test]
fn parallel_rays_through_edges_and_corners_pick_what_single_rays_pick() {
    // Rays on the lattice of a cube's edges, diagonals and corners meet two or more triangles
    // at the same distance, triangles the tree keeps in different leaves, which a packet and a
    // single ray visit in different orders. Both must choose the same one (with the
    // last-found-wins rule they did not). The same lattice on a sphere, for rays in general
    // position.
    let cube = shapes::cuboid(Vector3::repeat(0.04)).unwrap();
    for raw in [cube, shapes::icosphere(0.03, 2).unwrap()] {
        let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
        for d in [
            Vector3::x(),
            -Vector3::y(),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(1.0, 1.0, 1.0),
        ] {
            let (e1, e2) = across(&d.normalize());
            let mut origins = Vec::new();
            for i in -4..=4 {
                for k in -4..=4 {
                    let at = Point3::new(0.005 * i as f64, 0.005 * k as f64, 0.0);
                    origins.push(at - d * 0.2);
                    origins.push(at - d * 0.2 + e1 * 1e-3 + e2 * 2e-3);
                }
            }
            origins.push(Point3::origin());
            let mut hits = vec![None; origins.len()];
            mesh.cast_parallel_rays(&origins, &d, f64::INFINITY, &mut hits)
                .unwrap();
            let mut hit = 0;
            for (o, h) in origins.iter().zip(&hits) {
                assert_eq!(
                    *h,
                    mesh.cast_ray(o, &d, f64::INFINITY).unwrap(),
                    "from {o} along {d}"
                );
                hit += usize::from(h.is_some());
            }
            assert!(hit > 50, "{hit} of {} rays hit", origins.len());
            // From the centre the far wall is met from behind.
            assert!(!hits.last().unwrap().unwrap().entering);
        }
    }
}

#[test]
fn far_and_surface_points_project_correctly() {
    let mesh = random_shape(3, 7);
    let c = mesh.report().bounding_box.centre();
    for far in [1e3, 1e8, 1e15] {
        let q = c + Vector3::new(far, -far, 0.5 * far);
        let p = mesh.project_point(&q).unwrap();
        let brute = brute_distance(&mesh, &q);
        assert!((p.distance() - brute).abs() <= 1e-12 * brute, "{far}");
    }
    // Every vertex projects onto itself.
    for (i, v) in mesh.vertices().iter().enumerate().step_by(7) {
        let p = mesh.project_point(v).unwrap();
        assert!(p.distance() <= 1e-15, "vertex {i}");
    }
}
