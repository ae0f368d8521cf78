//! The benchmark targets: two contacts, k = 8, gamma = 0.1.
#![allow(missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use friction_cone::{Contact, ContactModel, Sphere, WrenchSpace};
use grasp_metrics::{
    ContactGrasp, Gravity, RobustParams, SampledParams, SpanCertificate, epsilon_l1, epsilon_linf,
    ferrari_canny_sampled, force_closure_line, force_closure_qp, force_closure_span,
    gravity_margin, gravity_resistance, robust_force_closure,
};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
    // A generic (non-symmetric) grasp of a 3 cm ball and the exactly antipodal one.
    let ball = Sphere::new(Point3::origin(), 0.03).unwrap();
    let on_ball = |d: Vector3<f64>| {
        let d = d.normalize();
        Contact::new(Point3::from(d * 0.03), -d).unwrap()
    };
    let space = WrenchSpace::new(Point3::origin(), 0.03).unwrap();
    let generic = ContactGrasp::new(
        &[
            on_ball(Vector3::new(1.0, 0.1, 0.05)),
            on_ball(Vector3::new(-1.0, 0.15, -0.1)),
        ],
        model,
        space,
    )
    .unwrap();
    let antipodal = ContactGrasp::new(
        &[on_ball(Vector3::x()), on_ball(-Vector3::x())],
        model,
        space,
    )
    .unwrap();
    let (pawn, pawn_grasp) = common::pawn_grasp(0.05, 0.5, 8, 0.1);

    c.bench_function("epsilon_l1/generic", |b| {
        b.iter(|| epsilon_l1(black_box(&generic)).unwrap())
    });
    c.bench_function("epsilon_l1/antipodal", |b| {
        b.iter(|| epsilon_l1(black_box(&antipodal)).unwrap())
    });
    c.bench_function("epsilon_l1/pawn", |b| {
        b.iter(|| epsilon_l1(black_box(&pawn_grasp)).unwrap())
    });
    c.bench_function("epsilon_linf/generic", |b| {
        b.iter(|| epsilon_linf(black_box(&generic)).unwrap())
    });
    c.bench_function("ferrari_canny_sampled/10_qps", |b| {
        let p = SampledParams::default();
        b.iter(|| ferrari_canny_sampled(black_box(&generic), &p).unwrap())
    });
    c.bench_function("robust_force_closure/sphere_n20", |b| {
        let p = RobustParams::default();
        b.iter(|| robust_force_closure(black_box(&antipodal), &ball, &p).unwrap())
    });
    c.bench_function("robust_force_closure/procedural_pawn_n20", |b| {
        let p = RobustParams::default();
        b.iter(|| robust_force_closure(black_box(&pawn_grasp), &pawn, &p).unwrap())
    });
    c.bench_function("force_closure/line", |b| {
        b.iter(|| force_closure_line(black_box(&generic)).unwrap())
    });
    c.bench_function("force_closure/span_qp", |b| {
        b.iter(|| force_closure_span(black_box(&generic), SpanCertificate::Qp).unwrap())
    });
    c.bench_function("force_closure/span_lp", |b| {
        b.iter(|| force_closure_span(black_box(&generic), SpanCertificate::Lp).unwrap())
    });
    c.bench_function("force_closure/course_qp", |b| {
        b.iter(|| force_closure_qp(black_box(&generic)).unwrap())
    });
    c.bench_function("gravity/resistance_qp", |b| {
        b.iter(|| gravity_resistance(black_box(&generic), &Gravity::default()).unwrap())
    });
    c.bench_function("gravity/margin_lp", |b| {
        b.iter(|| gravity_margin(black_box(&generic), &Gravity::default(), 30.0).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
