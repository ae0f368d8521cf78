//! Invariants of repair, queries and sampling, on generated meshes.

use mesh_sampling::{
    MeshSurface, RawMesh, RepairOptions, SampleSite, sample_surface, shapes, weld_vertices,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn build(raw: RawMesh) -> MeshSurface {
    MeshSurface::from_raw(raw, &RepairOptions::default()).expect("valid test mesh")
}

/// The closed test shapes, indexed so proptest can pick one.
fn shape(k: usize) -> MeshSurface {
    match k % 5 {
        0 => build(shapes::cuboid(Vector3::new(0.06, 0.04, 0.1)).unwrap()),
        1 => build(shapes::icosphere(0.05, 2).unwrap()),
        2 => build(shapes::torus(0.05, 0.015, 24, 12).unwrap()),
        3 => build(shapes::pawn(0.15, 24).unwrap()),
        _ => build(shapes::cylinder(0.03, 0.08, 20).unwrap()),
    }
}

/// Inside by ray parity: an independent check of the pseudo-normal containment.
fn inside_by_parity(mesh: &MeshSurface, q: &Point3<f64>, d: &Vector3<f64>) -> bool {
    let mut origin = *q;
    let mut crossings = 0;
    while let Some(hit) = mesh.cast_ray(&origin, d, f64::INFINITY).unwrap() {
        crossings += 1;
        origin = hit.p_OH + d.normalize() * 1e-9;
        assert!(crossings < 1000);
    }
    crossings % 2 == 1
}

fn isometry(axis: [f64; 3], angle: f64, t: [f64; 3]) -> Isometry3<f64> {
    let axis = Vector3::from(axis);
    let rot = if axis.norm() > 1e-3 {
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle)
    } else {
        UnitQuaternion::identity()
    };
    Isometry3::from_parts(Translation3::from(Vector3::from(t)), rot)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn projecting_a_surface_point_returns_it(k in 0usize..5, seed in any::<u64>()) {
        let mesh = shape(k);
        for s in sample_surface(&mesh, 16, seed) {
            let p = mesh.project_point(&s.p_OS).unwrap();
            prop_assert!((p.p_OS - s.p_OS).norm() < 1e-12, "{:?} vs {:?}", p.p_OS, s.p_OS);
            prop_assert!(p.distance() < 1e-12);
        }
    }

    #[test]
    fn normal_side_agrees_with_containment(k in 0usize..5, seed in any::<u64>()) {
        let mesh = shape(k);
        let bb = mesh.report().bounding_box;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dir = Vector3::new(0.3712, -0.5523, 0.7469); // generic: avoids edges of the test shapes
        for _ in 0..16 {
            let q = Point3::from(bb.min.coords + bb.extent().component_mul(&Vector3::new(
                rng.random_range(-0.2..1.2),
                rng.random_range(-0.2..1.2),
                rng.random_range(-0.2..1.2),
            )));
            let p = mesh.project_point(&q).unwrap();
            if p.distance() < 1e-6 {
                continue;
            }
            let inside = mesh.contains_point(&q).unwrap();
            // The outward normal at the closest point faces the query exactly when it is outside.
            prop_assert_eq!((q - p.p_OS).dot(&p.n_out_O) > 0.0, !inside);
            prop_assert_eq!(inside, inside_by_parity(&mesh, &q, &dir), "q = {:?}", q);
        }
    }

    #[test]
    fn rigid_motions_commute_with_projection_and_rays(
        k in 0usize..5,
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -3.1f64..3.1,
        t in prop::array::uniform3(-0.5f64..0.5),
        seed in any::<u64>(),
    ) {
        let mesh = shape(k);
        let x = isometry(axis, angle, t);
        let moved = mesh.transformed(&x);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = mesh.report().bounding_box.centre();
        for _ in 0..8 {
            let q = c + Vector3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
            let a = mesh.project_point(&q).unwrap();
            let b = moved.project_point(&(x * q)).unwrap();
            prop_assert!((x * a.p_OS - b.p_OS).norm() < 1e-9);
            prop_assert!((x.rotation * a.n_out_O.into_inner() - b.n_out_O.into_inner()).norm() < 1e-6);
            prop_assert!((a.signed_distance - b.signed_distance).abs() < 1e-9);

            let d = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let ha = mesh.cast_ray(&q, &d, f64::INFINITY).unwrap();
            let hb = moved.cast_ray(&(x * q), &(x.rotation * d), f64::INFINITY).unwrap();
            prop_assert_eq!(ha.is_some(), hb.is_some());
            if let (Some(ha), Some(hb)) = (ha, hb) {
                prop_assert!((x * ha.p_OH - hb.p_OH).norm() < 1e-9);
                prop_assert!((ha.distance - hb.distance).abs() < 1e-9);
                prop_assert!((x.rotation * ha.n_out_O.into_inner() - hb.n_out_O.into_inner()).norm() < 1e-6);
            }
        }
        let (ma, mb) = (mesh.mass_properties(), moved.mass_properties());
        prop_assert!((ma.volume.unwrap() - mb.volume.unwrap()).abs() < 1e-12);
        prop_assert!((x * ma.p_OC - mb.p_OC).norm() < 1e-9);
        prop_assert!((moved.report().signed_volume - mesh.report().signed_volume).abs() < 1e-12);
    }

    #[test]
    fn surface_samples_are_uniform_by_area(seed in any::<u64>()) {
        // A box with three different face sizes: counts per face against area shares.
        let mesh = build(shapes::cuboid(Vector3::new(0.1, 0.2, 0.3)).unwrap());
        let n = 6000;
        let mut counts = [0usize; 6];
        for s in sample_surface(&mesh, n, seed) {
            let SampleSite::Triangle(t) = s.site else { panic!("surface samples come from triangles") };
            counts[t / 2] += 1; // triangles 2f and 2f+1 make face f
        }
        let areas = [0.06, 0.06, 0.03, 0.03, 0.02, 0.02];
        let total: f64 = areas.iter().sum();
        let chi2: f64 = counts.iter().zip(areas).map(|(&c, a)| {
            let e = n as f64 * a / total;
            (c as f64 - e).powi(2) / e
        }).sum();
        // 5 degrees of freedom: P(chi2 > 30) = 1.5e-5.
        prop_assert!(chi2 < 30.0, "chi2 = {}, counts {:?}", chi2, counts);
    }

    #[test]
    fn welding_is_idempotent(
        pts in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 1..200),
        copies in prop::collection::vec((0usize..200, prop::array::uniform3(-1.0f64..1.0)), 0..100),
        tol in 0.0f64..0.2,
    ) {
        let mut all: Vec<Point3<f64>> = pts.iter().map(|p| Point3::from(*p)).collect();
        // Near-copies, some within the tolerance and some not.
        for (i, jitter) in copies {
            let base = all[i % pts.len()];
            all.push(base + Vector3::from(jitter) * tol);
        }
        let (once, map) = weld_vertices(&all, tol);
        prop_assert_eq!(map.len(), all.len());
        for (p, &m) in all.iter().zip(&map) {
            prop_assert!((once[m as usize] - p).norm() <= tol);
        }
        let (twice, map2) = weld_vertices(&once, tol);
        prop_assert_eq!(&twice, &once);
        prop_assert_eq!(map2, (0..once.len() as u32).collect::<Vec<_>>());
    }

    #[test]
    fn repair_of_a_flipped_duplicated_unwelded_mesh_restores_the_volume(
        k in 0usize..5,
        seed in any::<u64>(),
        flip_share in 0.0f64..1.0,
    ) {
        let original = shape(k);
        let v0 = original.mass_properties().volume.unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut triangles = Vec::new();
        for t in original.triangles() {
            let mut t = *t;
            if rng.random::<f64>() < flip_share {
                t.swap(1, 2);
            }
            triangles.push(t);
            if rng.random::<f64>() < 0.1 {
                triangles.push([t[1], t[2], t[0]]); // same winding, rotated
            }
        }
        // Shuffle the triangle order.
        for i in (1..triangles.len()).rev() {
            let j = rng.random_range(0..=i);
            triangles.swap(i, j);
        }
        let raw = RawMesh::new(original.vertices().to_vec(), triangles).unwelded();
        let repaired = build(raw);
        let r = repaired.report();
        prop_assert!(r.closed);
        prop_assert_eq!(r.components, 1);
        prop_assert_eq!(r.triangles, original.triangles().len());
        prop_assert_eq!(r.vertices, original.vertices().len());
        let v = repaired.mass_properties().volume.unwrap();
        prop_assert!((v - v0).abs() < 1e-12 * v0.max(1.0), "{} vs {}", v, v0);
    }

    #[test]
    fn a_translation_moves_the_centre_of_mass_and_keeps_area_and_volume(
        x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0,
    ) {
        let base = shapes::torus(0.05, 0.02, 16, 8).unwrap();
        let offset = nalgebra::Vector3::new(x, y, z);
        let a = build(base.clone());
        let b = build(base.translated(offset));
        let (ma, mb) = (a.mass_properties(), b.mass_properties());
        prop_assert!((mb.p_OC - ma.p_OC - offset).norm() < 1e-9);
        prop_assert!((mb.area / ma.area - 1.0).abs() < 1e-9);
        prop_assert!((mb.volume.unwrap() / ma.volume.unwrap() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn scale_multiplies_area_and_volume(scale in 0.001f64..100.0) {
        let base = shapes::torus(0.05, 0.02, 16, 8).unwrap();
        let a = build(base.clone());
        let b = build(base.scaled(scale));
        let (ma, mb) = (a.mass_properties(), b.mass_properties());
        prop_assert!((mb.area / ma.area / scale.powi(2) - 1.0).abs() < 1e-9);
        prop_assert!((mb.volume.unwrap() / ma.volume.unwrap() / scale.powi(3) - 1.0).abs() < 1e-9);
    }
}
