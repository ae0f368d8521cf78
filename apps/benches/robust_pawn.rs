//! Robust force closure (issue 4: N = 20 perturbations, sigma = 1.5 cm, line test) on grasps
//! of the real course pawn: about 40 mesh projections per grasp. Target: <= 40 us per grasp.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use friction_cone::{ContactModel, Surface, WrenchSpace};
use grasp_metrics::{ContactGrasp, RobustParams, robust_force_closure};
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
            eprintln!("skipping robust_pawn benches: {e}");
            return;
        }
    };
    // The course's parameters: mu = 0.5, gamma = 0.1, finger widths 1-4 cm; k = 8 facets.
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
    let p_OC = mesh.mass_properties().p_OC;
    let space = WrenchSpace::new(p_OC, mesh.max_distance_from(&p_OC)).unwrap();
    let settings = AntipodalSampling::new(CandidateFilter::new(0.01, 0.04), 0.5, 64);
    let grasps: Vec<ContactGrasp> = sample_antipodal(&mesh, &settings, 3)
        .unwrap()
        .grasps
        .iter()
        .map(|g| {
            let contacts = g.contacts.map(|s| s.to_contact().unwrap());
            ContactGrasp::new(&contacts, model, space).unwrap()
        })
        .collect();
    let params = RobustParams::default();
    let mut k = 0;
    c.bench_function("course_pawn/robust_force_closure_n20", |b| {
        b.iter(|| {
            k = (k + 1) % grasps.len();
            robust_force_closure(black_box(&grasps[k]), &mesh, &params).unwrap()
        })
    });
}

criterion_group!(robust_pawn, benches);
criterion_main!(robust_pawn);
