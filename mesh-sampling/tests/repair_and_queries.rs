//! Repair reports, typed errors, queries and samplers on generated meshes.

use friction_cone::Surface;
use mesh_sampling::{
    AntipodalSampling, CandidateFilter, CentreKind, Feature, LoadOptions, MeshError, MeshSurface,
    OppositeContact, PairSampling, QueryError, RawMesh, RepairOptions, SampleError, SampleSite,
    StopReason, read_obj, sample_antipodal, sample_pairs, sample_surface, sample_vertices, shapes,
};
use nalgebra::{Point3, Vector3};

fn build(raw: RawMesh) -> MeshSurface {
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

fn cube(side: f64) -> MeshSurface {
    build(shapes::cuboid(Vector3::new(side, side, side)).unwrap())
}

#[test]
fn unwelded_flipped_box_is_welded_and_flipped() {
    let raw = shapes::cuboid(Vector3::new(0.1, 0.2, 0.3))
        .unwrap()
        .unwelded()
        .flipped();
    assert_eq!(raw.positions.len(), 36);
    let m = build(raw);
    let r = m.report();
    assert_eq!(r.input_vertices, 36);
    assert_eq!(r.welded_vertices, 28);
    assert_eq!((r.vertices, r.triangles, r.edges), (8, 12, 18));
    assert!(r.flipped);
    assert_eq!(r.reoriented_triangles, 0);
    assert!(r.closed);
    assert_eq!(r.components, 1);
    assert!((r.signed_volume - 0.006).abs() < 1e-15);
    assert!((r.surface_area - 2.0 * (0.02 + 0.03 + 0.06)).abs() < 1e-15);
    assert!((r.bounding_box.extent() - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
    assert!((r.weld_tolerance - 1e-6 * r.bounding_box.diagonal()).abs() < 1e-18);
    let mp = m.mass_properties();
    assert_eq!(mp.kind, CentreKind::Solid);
    assert!(mp.p_OC.coords.norm() < 1e-15);
    // I_xx of a box = m (b^2 + c^2) / 12 with m = volume for unit density.
    let jxx = 0.006 * (0.2f64.powi(2) + 0.3f64.powi(2)) / 12.0;
    assert!((mp.inertia_per_density.unwrap()[(0, 0)] - jxx).abs() < 1e-15);
}

#[test]
fn opposite_duplicates_cancel_and_same_duplicates_collapse() {
    // A cube with a zero-volume fin (one triangle and its reverse) on an edge, as in the course
    // pawn, plus one face triangle repeated with the same winding.
    let mut raw = shapes::cuboid(Vector3::new(1.0, 1.0, 1.0)).unwrap();
    raw.positions.push(Point3::new(0.0, -1.0, -1.0));
    raw.triangles
        .extend([[0, 1, 8], [1, 0, 8], raw.triangles[3]]);
    let m = build(raw);
    let r = m.report();
    assert_eq!(r.duplicate_triangles, 3);
    assert_eq!(r.unreferenced_vertices, 1);
    assert_eq!(r.triangles, 12);
    assert_eq!(r.non_manifold_edges, 0);
    assert!(r.closed);
    assert_eq!(r.removed_triangles(), 3);
}

#[test]
fn inconsistent_winding_is_fixed_by_majority() {
    let mut raw = shapes::icosphere(1.0, 1).unwrap();
    for k in [0, 7, 33, 41] {
        raw.triangles[k].swap(1, 2);
    }
    let r = *build(raw).report();
    assert_eq!(r.reoriented_triangles, 4);
    assert!(!r.flipped);
    assert!(r.closed);
}

#[test]
fn orientation_can_be_left_alone_and_is_then_reported() {
    let mut raw = shapes::icosphere(1.0, 1).unwrap();
    raw.triangles[5].swap(1, 2);
    let m = MeshSurface::from_raw(raw, &RepairOptions::new().with_orient(false)).unwrap();
    let r = m.report();
    assert_eq!(r.inconsistent_edges, 3);
    assert!(!r.closed);
    assert_eq!(m.mass_properties().kind, CentreKind::SurfaceCentroid);
    assert!(matches!(
        m.contains_point(&Point3::origin()),
        Err(QueryError::OpenMesh {
            boundary_edges: 0,
            inconsistent_edges: 3
        })
    ));
}

#[test]
fn open_mesh_reports_boundary_and_refuses_containment() {
    let mut raw = shapes::cylinder(0.02, 0.05, 16).unwrap();
    // Remove the 16-triangle top cap: a cup.
    raw.triangles.truncate(raw.triangles.len() - 16);
    let m = build(raw);
    let r = m.report();
    assert_eq!(r.boundary_edges, 16);
    assert!(!r.closed);
    assert_eq!(r.unreferenced_vertices, 1);
    assert_eq!(m.mass_properties().kind, CentreKind::SurfaceCentroid);
    assert_eq!(m.mass_properties().volume, None);
    let err = m.contains_point(&Point3::origin()).unwrap_err();
    assert_eq!(
        err,
        QueryError::OpenMesh {
            boundary_edges: 16,
            inconsistent_edges: 0
        }
    );
    assert!(err.to_string().contains("closed mesh"));
    // The centroid of an open cup lies below the middle (the bottom has area, the top none).
    assert!(m.mass_properties().p_OC.z < 0.0);
}

#[test]
fn soup_counts_components() {
    let mut raw = RawMesh::default();
    for k in 0..10 {
        let z = k as f64;
        raw.append(RawMesh::new(
            vec![
                Point3::new(0.0, 0.0, z),
                Point3::new(1.0, 0.0, z),
                Point3::new(0.0, 1.0, z),
            ],
            vec![[0, 1, 2]],
        ));
    }
    let r = *build(raw).report();
    assert_eq!(r.components, 10);
    assert_eq!(r.boundary_edges, 30);
}

#[test]
fn typed_errors_for_bad_meshes() {
    let p = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(2.0, 0.0, 0.0),
    ];
    let o = RepairOptions::default();
    assert_eq!(
        MeshSurface::from_raw(RawMesh::new(p.clone(), vec![]), &o).unwrap_err(),
        MeshError::NoTriangles
    );
    assert!(matches!(
        MeshSurface::from_raw(RawMesh::new(p.clone(), vec![[0, 1, 2], [0, 0, 1]]), &o),
        Err(MeshError::AllDegenerate { triangles: 2, .. })
    ));
    assert_eq!(
        MeshSurface::from_raw(RawMesh::new(p.clone(), vec![[0, 1, 3]]), &o).unwrap_err(),
        MeshError::IndexOutOfRange {
            triangle: 0,
            index: 3,
            vertex_count: 3
        }
    );
    let mut bad = p.clone();
    bad[1].y = f64::NAN;
    assert!(matches!(
        MeshSurface::from_raw(RawMesh::new(bad, vec![[0, 1, 2]]), &o),
        Err(MeshError::NonFiniteVertex { vertex: 1, .. })
    ));
    for tol in [-1e-3, 0.2, f64::NAN] {
        assert!(matches!(
            MeshSurface::from_raw(
                RawMesh::new(p.clone(), vec![[0, 1, 2]]),
                &o.with_weld_tolerance(tol)
            ),
            Err(MeshError::InvalidTolerance { .. })
        ));
    }
}

#[test]
fn weld_tolerance_is_relative_to_the_box() {
    // Two unit triangles sharing an edge, one copy of the shared vertices moved by 1e-7 * size.
    for size in [1e-3, 1.0, 1e3] {
        let d = 1e-7 * size;
        let raw = RawMesh::new(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(size, 0.0, 0.0),
                Point3::new(0.0, size, 0.0),
                Point3::new(size + d, 0.0, 0.0),
                Point3::new(d, size, 0.0),
                Point3::new(size, size, 0.0),
            ],
            vec![[0, 1, 2], [3, 5, 4]],
        );
        let welded = build(raw.clone());
        assert_eq!(welded.report().welded_vertices, 2, "size {size}");
        let exact =
            MeshSurface::from_raw(raw, &RepairOptions::new().with_weld_tolerance(0.0)).unwrap();
        assert_eq!(exact.report().welded_vertices, 0);
    }
}

#[test]
fn obj_colours_survive_repair() {
    // The 4th vertex repeats the 1st (same colour) and is welded into it.
    let obj = b"v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 0 0 0 1 0 0\nv 1 1 0 1 1 1\nf 1 2 3\nf 2 5 4\n";
    let raw = read_obj(obj, &LoadOptions::new()).unwrap();
    let m = build(raw);
    assert_eq!(m.report().welded_vertices, 1);
    let c = m.vertex_colors().unwrap();
    assert_eq!(c.len(), 4);
    assert_eq!(c[0], [1.0, 0.0, 0.0]);
    assert_eq!(c[3], [1.0, 1.0, 1.0]);
}

#[test]
fn projection_features_and_normals_on_a_cube() {
    let m = cube(0.1);
    let face = m.project_point(&Point3::new(0.01, -0.2, 0.02)).unwrap();
    assert_eq!(face.feature, Feature::Face);
    assert!((face.n_out_O.y + 1.0).abs() < 1e-15);
    assert!((face.p_OS - Point3::new(0.01, -0.05, 0.02)).norm() < 1e-15);
    let edge = m.project_point(&Point3::new(0.2, 0.2, 0.01)).unwrap();
    assert!(matches!(edge.feature, Feature::Edge(_)));
    let s = 0.5f64.sqrt();
    assert!((edge.n_out_O.into_inner() - Vector3::new(s, s, 0.0)).norm() < 1e-12);
    let inside = m.project_point(&Point3::new(0.04, 0.0, 0.0)).unwrap();
    assert!((inside.signed_distance + 0.01).abs() < 1e-15);
    assert_eq!(inside.n_out_O.x, 1.0);
    assert!(
        m.contains_point(&Point3::new(0.049, 0.049, -0.049))
            .unwrap()
    );
    assert!(!m.contains_point(&Point3::new(0.051, 0.0, 0.0)).unwrap());
    assert!(matches!(
        m.project_point(&Point3::new(f64::NAN, 0.0, 0.0)),
        Err(QueryError::NonFinitePoint { .. })
    ));
    // The Surface trait answers the same.
    let sp = m.project(&Point3::new(0.01, -0.2, 0.02)).unwrap();
    assert_eq!(sp, face.surface_point());
    assert!(m.project(&Point3::new(0.0, f64::INFINITY, 0.0)).is_err());
    let rho = m.max_distance_from(&Point3::origin());
    assert!((rho - 0.05 * 3f64.sqrt()).abs() < 1e-15);
}

#[test]
fn ray_errors_are_typed() {
    let m = cube(0.1);
    let o = Point3::origin();
    assert!(matches!(
        m.cast_ray(&o, &Vector3::zeros(), 1.0),
        Err(QueryError::InvalidDirection { .. })
    ));
    assert!(matches!(
        m.cast_ray(&o, &Vector3::x(), -1.0),
        Err(QueryError::InvalidMaxDistance { .. })
    ));
    assert!(matches!(
        m.cast_ray(&Point3::new(f64::NAN, 0.0, 0.0), &Vector3::x(), 1.0),
        Err(QueryError::NonFinitePoint { .. })
    ));
    // Rays that miss.
    assert!(
        m.cast_ray(&Point3::new(0.0, 0.0, 1.0), &Vector3::z(), f64::INFINITY)
            .unwrap()
            .is_none()
    );
}

#[test]
fn parallel_ray_errors_are_typed() {
    let m = cube(0.1);
    let origins = [Point3::new(-1.0, 0.0, 0.0), Point3::new(-1.0, 0.01, 0.0)];
    let mut hits = [None; 2];
    assert!(matches!(
        m.cast_parallel_rays(&origins, &Vector3::x(), 1.0, &mut hits[..1]),
        Err(QueryError::LengthMismatch {
            origins: 2,
            hits: 1
        })
    ));
    assert!(matches!(
        m.cast_parallel_rays(&origins, &Vector3::new(f64::NAN, 0.0, 0.0), 1.0, &mut hits),
        Err(QueryError::InvalidDirection { .. })
    ));
    assert!(matches!(
        m.cast_parallel_rays(&origins, &Vector3::x(), f64::NAN, &mut hits),
        Err(QueryError::InvalidMaxDistance { .. })
    ));
    let bad = [origins[0], Point3::new(0.0, f64::INFINITY, 0.0)];
    assert_eq!(
        m.cast_parallel_rays(&bad, &Vector3::x(), 1.0, &mut hits),
        Err(QueryError::NonFinitePoint {
            p: [0.0, f64::INFINITY, 0.0]
        })
    );
    // Nothing to cast is no error; a bound short of the face leaves both rays without a hit.
    m.cast_parallel_rays(&[], &Vector3::x(), 1.0, &mut [])
        .unwrap();
    m.cast_parallel_rays(&origins, &Vector3::x(), 0.9, &mut hits)
        .unwrap();
    assert_eq!(hits, [None, None]);
    m.cast_parallel_rays(&origins, &Vector3::x(), 0.951, &mut hits)
        .unwrap();
    assert!(
        hits.iter()
            .all(|h| h.is_some_and(|h| (h.distance - 0.95).abs() < 1e-12 && h.entering))
    );
}

#[test]
fn vertex_samples_are_distinct_vertices_with_their_normals() {
    let m = build(shapes::icosphere(0.05, 2).unwrap());
    let s = sample_vertices(&m, 162, 3).unwrap();
    let mut ids: Vec<usize> = s
        .iter()
        .map(|x| match x.site {
            SampleSite::Vertex(v) => v,
            SampleSite::Triangle(_) => panic!("vertex samples come from vertices"),
        })
        .collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), 162);
    assert_eq!(
        sample_vertices(&m, 163, 3).unwrap_err(),
        SampleError::TooFewVertices {
            requested: 163,
            available: 162
        }
    );
    assert_ne!(
        sample_vertices(&m, 10, 3).unwrap(),
        sample_vertices(&m, 10, 4).unwrap()
    );
    assert_ne!(sample_surface(&m, 10, 3), sample_surface(&m, 10, 4));
    assert_eq!(sample_surface(&m, 10, 3), sample_surface(&m, 10, 3));
}

#[test]
fn pair_sampler_filters_and_reports_its_stop() {
    let m = build(shapes::pawn(0.15, 32).unwrap());
    let samples = sample_surface(&m, 1000, 1);
    let filter = CandidateFilter::new(0.01, 0.04);
    let out = sample_pairs(&m, &samples, &PairSampling::course(filter), 7).unwrap();
    assert_eq!(out.stop, StopReason::TargetReached);
    assert_eq!(out.grasps.len(), 500);
    assert_eq!(
        out.draws,
        500 + out.rejected.too_low + out.rejected.width + out.rejected.repeated
    );
    for g in &out.grasps {
        assert!((0.01..=0.04).contains(&g.width));
        assert!(g.contacts.iter().all(|c| c.p_OS.z >= 0.03));
        assert!((g.width - (g.contacts[1].p_OS - g.contacts[0].p_OS).norm()).abs() < 1e-15);
    }
    assert_eq!(
        out,
        sample_pairs(&m, &samples, &PairSampling::course(filter), 7).unwrap()
    );

    // A table above the whole object: nothing passes, the budget ends it.
    let high = PairSampling {
        max_draws: 2000,
        ..PairSampling::course(filter.with_table_z(1.0))
    };
    let none = sample_pairs(&m, &samples, &high, 7).unwrap();
    assert_eq!(none.stop, StopReason::BudgetExhausted);
    assert_eq!(none.draws, 2000);
    assert_eq!(none.rejected.too_low, 2000);
    assert!(none.grasps.is_empty());

    assert_eq!(
        sample_pairs(&m, &samples[..1], &PairSampling::course(filter), 7).unwrap_err(),
        SampleError::TooFewSamples { got: 1 }
    );
    assert!(matches!(
        sample_pairs(
            &m,
            &samples,
            &PairSampling::course(CandidateFilter::new(0.05, 0.01)),
            7
        ),
        Err(SampleError::InvalidParameter {
            name: "width_max",
            ..
        })
    ));
}

#[test]
fn antipodal_candidates_are_force_closure_on_a_box() {
    let m = build(shapes::cuboid(Vector3::new(0.03, 0.05, 0.2)).unwrap());
    let filter = CandidateFilter::new(0.0, 0.06)
        .with_table_z(-0.1)
        .with_min_height(0.02);
    let settings = AntipodalSampling::new(filter, 0.3, 200);
    let out = sample_antipodal(&m, &settings, 5).unwrap();
    assert_eq!(out.stop, StopReason::TargetReached);
    assert_eq!(out.grasps.len(), 200);
    let (mut across_x, mut across_y) = (0, 0);
    for g in &out.grasps {
        assert!(g.satisfies_line_test(0.3).unwrap());
        assert!(g.width <= 0.06);
        assert!(g.contacts.iter().all(|c| c.p_OS.z >= -0.08));
        // Opposite faces: the outward normals are opposite.
        let n0 = g.contacts[0].n_out_O;
        assert!((n0.into_inner() + g.contacts[1].n_out_O.into_inner()).norm() < 1e-12);
        if n0.x.abs() > 0.5 {
            across_x += 1;
            // Across the 3 cm: at most 0.03 / cos(atan(0.3)) long.
            assert!(g.width >= 0.03 - 1e-12 && g.width <= 0.03 * 1.09f64.sqrt() + 1e-12);
        } else {
            across_y += 1;
        }
        let cs = g.to_contacts().unwrap();
        assert!((cs[0].normal().into_inner() + n0.into_inner()).norm() < 1e-12);
    }
    // Both face pairs are sampled; the 5 cm one is within bounds too.
    assert!(across_x > 0 && across_y > 0);
    assert_eq!(out, sample_antipodal(&m, &settings, 5).unwrap());
    assert!(matches!(
        sample_antipodal(&m, &AntipodalSampling::new(filter, -0.1, 10), 5),
        Err(SampleError::InvalidParameter { name: "mu", .. })
    ));
    // Bounds nothing fits: the budget stops it, and says why.
    let tight = AntipodalSampling::new(
        CandidateFilter::new(0.0, 0.01).with_min_height(0.0),
        0.3,
        10,
    );
    let none = sample_antipodal(&m, &tight, 5).unwrap();
    assert_eq!(none.stop, StopReason::BudgetExhausted);
    assert_eq!(none.draws, 1000);
    assert!(none.rejected.missed > 900);
}

#[test]
fn last_exit_grasps_a_hollow_box_across_its_cavity() {
    // A 6 cm box with a 5 cm cavity: walls 5 mm thick.
    let mut raw = shapes::cuboid(Vector3::new(0.06, 0.06, 0.06)).unwrap();
    raw.append(
        shapes::cuboid(Vector3::new(0.05, 0.05, 0.05))
            .unwrap()
            .flipped(),
    );
    let m = build(raw);
    assert!(m.is_closed());
    assert!(!m.report().flipped);
    let v = m.mass_properties().volume.unwrap();
    assert!((v - (0.06f64.powi(3) - 0.05f64.powi(3))).abs() < 1e-15);
    assert!(!m.contains_point(&Point3::origin()).unwrap());
    assert!(m.contains_point(&Point3::new(0.0, 0.0, 0.0275)).unwrap());

    let filter = CandidateFilter::new(0.02, 0.07).with_min_height(0.0);
    let first = AntipodalSampling::new(filter, 0.3, 20);
    let solid = sample_antipodal(&m, &first, 1).unwrap();
    // The first hit is the far side of a 5 mm wall, except through the solid rim along the
    // box's edges: every first-hit grasp squeezes material, never the cavity.
    assert_eq!(solid.grasps.len(), 20);
    assert!(solid.rejected.width > 100);
    assert!(
        solid
            .grasps
            .iter()
            .all(|g| m.contains_point(&g.centre()).unwrap())
    );
    let across = sample_antipodal(&m, &first.with_opposite(OppositeContact::LastExit), 1).unwrap();
    assert_eq!(across.grasps.len(), 20);
    assert!(across.draws < solid.draws);
    assert!(
        across
            .grasps
            .iter()
            .any(|g| !m.contains_point(&g.centre()).unwrap())
    );
    for g in &across.grasps {
        assert!(
            g.width >= 0.06 - 1e-12 && g.width <= 0.06 * 1.09f64.sqrt() + 1e-12,
            "{}",
            g.width
        );
        assert!(g.satisfies_line_test(0.3).unwrap());
    }
}
