//! The canonical two-finger grasp: two contacts, k = 8, one torsion each, holding 0.25 kg.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use friction_cone::{Contact, ContactModel, WrenchSpace};
use nalgebra::{Point3, Vector3, Vector6};
use std::hint::black_box;
use wrench_qp::{ClarabelSolver, FrictionCone, Problem, Workspace};

fn bench(c: &mut Criterion) {
    let contacts = [
        Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap(),
        Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x()).unwrap(),
    ];
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
    let space = WrenchSpace::unscaled(Point3::origin()).unwrap();
    let w = Vector6::new(0.0, 0.0, 9.81 * 0.25, 0.0, 0.0, 0.0);
    let problem = Problem::from_contacts(&contacts, model, space).unwrap();
    let mut ws = Workspace::new(&problem);

    c.bench_function("dedicated/solve_prepared", |b| {
        b.iter(|| problem.solve_with(black_box(&w), &mut ws).unwrap())
    });
    c.bench_function("dedicated/setup_and_solve", |b| {
        b.iter(|| {
            Problem::from_contacts(black_box(&contacts), model, space)
                .unwrap()
                .solve(black_box(&w))
                .unwrap()
        })
    });
    c.bench_function("clarabel/pyramid_solve", |b| {
        let s = ClarabelSolver::new(&problem, FrictionCone::Pyramid);
        b.iter(|| s.solve(black_box(&w)).unwrap())
    });
    c.bench_function("clarabel/circular_solve", |b| {
        let s = ClarabelSolver::new(&problem, FrictionCone::Circular);
        b.iter(|| s.solve(black_box(&w)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
