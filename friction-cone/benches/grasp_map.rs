//! Grasp-map construction for the canonical two-finger grasp.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use friction_cone::{Contact, ContactModel, GraspMap, WrenchSpace};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let contacts = [
        Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap(),
        Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x()).unwrap(),
    ];
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
    let space = WrenchSpace::new(Point3::origin(), 0.02).unwrap();
    c.bench_function("grasp_map_2_contacts_k8_torsion", |b| {
        b.iter(|| GraspMap::new(black_box(&contacts), model, space).unwrap())
    });
    let g = GraspMap::new(&contacts, model, space).unwrap();
    c.bench_function("wrench_generators_2_contacts_k8_torsion", |b| {
        b.iter(|| black_box(&g).wrench_generators())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
