//! mesh-sampling on the real meshes in `../shared/fixtures` (see its README for what is wrong
//! with each file).

use std::path::{Path, PathBuf};

use mesh_sampling::{
    AntipodalSampling, CandidateFilter, CentreKind, LoadOptions, MeshError, MeshFormat,
    MeshSurface, OppositeContact, PairSampling, QueryError, RepairOptions, StopReason,
    sample_antipodal, sample_pairs, sample_surface, sample_vertices,
};
use nalgebra::Point3;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/fixtures");

fn fixture(rel: &str) -> PathBuf {
    Path::new(FIXTURES).join(rel)
}

fn load(rel: &str) -> MeshSurface {
    MeshSurface::load(fixture(rel), &LoadOptions::new(), &RepairOptions::default())
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
fn every_fixture_loads_or_is_refused_with_a_typed_reason() {
    let mut all = Vec::new();
    files(Path::new(FIXTURES), &mut all);
    all.sort();
    let mut meshes = 0;
    for path in &all {
        let result = MeshSurface::load(path, &LoadOptions::new(), &RepairOptions::default());
        match MeshFormat::from_path(path) {
            Some(_) => {
                let mesh = result.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let r = mesh.report();
                assert!(
                    r.triangles > 0 && r.surface_area > 0.0,
                    "{}",
                    path.display()
                );
                meshes += 1;
            }
            None => assert!(
                matches!(result, Err(MeshError::UnsupportedFormat { .. })),
                "{}: {result:?}",
                path.display()
            ),
        }
    }
    // 3 course, 2 YCB, 8 trimesh meshes, 100 random objects.
    assert_eq!(meshes, 113);
}

#[test]
fn course_pawn_is_welded_cleaned_and_flipped_to_positive_volume() {
    let pawn = load("course/pawn.obj");
    let r = pawn.report();
    assert_eq!(r.input_vertices, 36_720);
    assert_eq!(r.input_triangles, 12_240);
    // 6,121 distinct positions; the two fins' tips are used by nothing else once they go.
    assert_eq!(r.welded_vertices, 36_720 - 6_121);
    assert_eq!(r.unreferenced_vertices, 2);
    assert_eq!(r.vertices, 6_119);
    assert_eq!(r.degenerate_triangles, 2);
    // Two zero-volume fins: a triangle and its reverse, twice.
    assert_eq!(r.duplicate_triangles, 4);
    assert_eq!(r.triangles, 12_234);
    assert!(r.flipped);
    assert!(r.signed_volume > 0.0);
    assert!(r.closed);
    assert_eq!(r.non_manifold_edges, 0);
    assert_eq!(r.components, 1);
    let e = r.bounding_box.extent();
    assert!((e.x - 0.123).abs() < 1e-3 && (e.y - 0.084).abs() < 1e-3 && (e.z - 0.150).abs() < 1e-3);
    assert_eq!(pawn.mass_properties().kind, CentreKind::Solid);
    assert!(pawn.vertex_colors().is_some());
    // The stored `vn` normals point outward; after the flip ours must agree with them.
    let c = pawn.mass_properties().p_OC;
    let outward = pawn
        .triangles()
        .iter()
        .zip(pawn.face_normals())
        .filter(|(t, n)| (pawn.vertices()[t[0] as usize] - c).dot(n) > 0.0)
        .count();
    assert!(outward as f64 > 0.8 * r.triangles as f64);
    assert!(pawn.contains_point(&c).unwrap());
}

#[test]
fn gearbox_is_reported_open() {
    let g = load("course/gearbox.obj");
    let r = g.report();
    assert!(!r.closed);
    assert_eq!(r.boundary_edges, 2_643);
    assert_eq!(g.mass_properties().kind, CentreKind::SurfaceCentroid);
    assert!(matches!(
        g.contains_point(&Point3::origin()),
        Err(QueryError::OpenMesh {
            boundary_edges: 2_643,
            ..
        })
    ));
}

#[test]
fn soup_has_100_components() {
    let s = load("trimesh/soup.stl");
    let r = s.report();
    assert_eq!(r.components, 100);
    assert_eq!(r.triangles, 100);
    assert_eq!(r.boundary_edges, 300);
    assert!(!r.closed);
}

#[test]
fn nozzle_without_its_mtl_is_closed_with_85_cm3() {
    let n = load("course/nozzle.obj");
    let r = n.report();
    assert!(r.closed);
    assert_eq!(r.triangles, 1_868);
    let v = n.mass_properties().volume.unwrap();
    assert!((v - 85e-6).abs() < 1e-6, "{v}");
}

#[test]
fn featuretype_in_inches_scales_to_metres() {
    let m = MeshSurface::load(
        fixture("trimesh/featuretype.STL"),
        &LoadOptions::new().with_scale(0.0254),
        &RepairOptions::default(),
    )
    .unwrap();
    let r = m.report();
    assert!(r.closed);
    assert_eq!(r.triangles, 3_476);
    let mut e: Vec<f64> = r.bounding_box.extent().iter().copied().collect();
    e.sort_by(f64::total_cmp);
    for (got, inches) in e.iter().zip([1.375, 2.5, 5.0]) {
        assert!((got - inches * 0.0254).abs() < 1e-4, "{got}");
    }
}

#[test]
fn ycb_objects_are_closed_after_repair() {
    for rel in ["ycb/004_sugar_box.obj", "ycb/006_mustard_bottle.obj"] {
        let m = load(rel);
        assert!(m.is_closed(), "{rel}: {:?}", m.report());
        assert!(m.report().signed_volume > 0.0);
    }
    assert_eq!(load("ycb/004_sugar_box.obj").report().triangles, 16_384);
}

#[test]
fn binary_stls_with_solid_headers_load() {
    for rel in ["trimesh/angle_block.STL", "trimesh/idler_riser.STL"] {
        let m = load(rel);
        assert!(m.report().triangles > 500, "{rel}");
    }
    assert_eq!(load("trimesh/teapot.stl").report().input_triangles, 894);
    assert!(!load("trimesh/teapot.stl").is_closed());
}

#[test]
fn course_samplers_run_on_the_pawn() {
    let pawn = load("course/pawn.obj");
    let filter = CandidateFilter::new(0.01, 0.04);
    let samples = sample_vertices(&pawn, 1000, 1).unwrap();
    let pairs = sample_pairs(&pawn, &samples, &PairSampling::course(filter), 2).unwrap();
    assert_eq!(pairs.stop, StopReason::TargetReached);
    assert_eq!(pairs.grasps.len(), 500);
    let anti = sample_antipodal(&pawn, &AntipodalSampling::new(filter, 0.5, 50), 3).unwrap();
    assert_eq!(anti.grasps.len(), 50);
    let table = pawn.lowest_z();
    for g in &anti.grasps {
        assert!(g.satisfies_line_test(0.5).unwrap());
        assert!(g.contacts.iter().all(|c| c.p_OS.z >= table + 0.03));
    }
}

/// How many candidates each sampler needs for 100 pairs that pass the line test (mu = 0.5),
/// averaged over seeds. Run with `cargo test -p baxter-grasp --release --test mesh_fixtures --
/// --ignored --nocapture`.
#[test]
#[ignore = "measurement: prints the sampler yield table"]
fn sampler_yield_for_100_force_closure_pairs() {
    let mu = 0.5;
    let seeds = 0..10u64;
    for rel in ["course/pawn.obj", "course/nozzle.obj"] {
        let mesh = load(rel);
        for (w_min, w_max) in [(0.01, 0.04), (0.03, 0.075)] {
            let filter = CandidateFilter::new(w_min, w_max);
            for source in ["vertices", "surface"] {
                let (mut cand, mut draws, mut ok) = (0usize, 0usize, 0usize);
                for seed in seeds.clone() {
                    // The nozzle has only 934 vertices: take them all.
                    let samples = if source == "vertices" {
                        sample_vertices(&mesh, mesh.vertices().len().min(1000), seed).unwrap()
                    } else {
                        sample_surface(&mesh, 1000, seed)
                    };
                    let big = PairSampling {
                        filter,
                        target: 200_000,
                        max_draws: 5_000_000,
                    };
                    let all = sample_pairs(&mesh, &samples, &big, seed + 100).unwrap();
                    let mut fc = 0;
                    let needed = all.grasps.iter().position(|g| {
                        fc += usize::from(g.satisfies_line_test(mu).unwrap());
                        fc == 100
                    });
                    if let Some(k) = needed {
                        let exact = PairSampling {
                            target: k + 1,
                            ..big
                        };
                        cand += k + 1;
                        draws += sample_pairs(&mesh, &samples, &exact, seed + 100)
                            .unwrap()
                            .draws;
                        ok += 1;
                    }
                }
                println!(
                    "{rel} w=[{w_min}, {w_max}] course pairs from <= 1000 {source}: {} candidates ({} pair draws) per 100 force-closure pairs, reached in {ok}/10 seeds",
                    cand / ok.max(1),
                    draws / ok.max(1)
                );
            }
            for opposite in [OppositeContact::FirstHit, OppositeContact::LastExit] {
                let (mut rays, mut ok) = (0usize, 0usize);
                for seed in seeds.clone() {
                    let s = AntipodalSampling {
                        max_draws: 1_000_000,
                        ..AntipodalSampling::new(filter, mu, 100).with_opposite(opposite)
                    };
                    let out = sample_antipodal(&mesh, &s, seed).unwrap();
                    if out.stop == StopReason::TargetReached {
                        rays += out.draws;
                        ok += 1;
                    }
                }
                println!(
                    "{rel} w=[{w_min}, {w_max}] antipodal {opposite:?}: 100 candidates (all force closure) from {} rays, reached in {ok}/10 seeds",
                    rays / ok.max(1)
                );
            }
        }
    }
}
