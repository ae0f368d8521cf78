//! CPU-time (not wall-clock) cost of the benchmarked metrics, for a machine shared with other
//! builds where criterion's wall-clock medians are inflated by the load. Linux only (reads
//! `/proc/thread-self/schedstat`); run with
//! `cargo test -p grasp-metrics --release --test cpu_time -- --ignored --nocapture`.

mod common;

use friction_cone::{Contact, ContactModel, Sphere, WrenchSpace};
use grasp_metrics::{
    ContactGrasp, RobustParams, SampledParams, epsilon_l1, ferrari_canny_sampled,
    robust_force_closure,
};
use nalgebra::{Point3, Vector3};

/// Nanoseconds this thread has spent on a CPU.
fn cpu_ns() -> Option<u128> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn per_call_us(n: u32, mut f: impl FnMut()) -> Option<f64> {
    let t0 = cpu_ns()?;
    for _ in 0..n {
        f();
    }
    Some((cpu_ns()? - t0) as f64 / f64::from(n) / 1e3)
}

#[test]
#[ignore = "timing; run manually, ideally with --release"]
fn cpu_time_per_grasp() {
    let model = ContactModel::new(0.5, 8, 0.1).unwrap();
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
    let (pawn, pawn_grasp) = common::pawn_grasp(0.05, 0.5, 8, 0.1);
    let Some(eps) = per_call_us(500, || {
        epsilon_l1(&generic).unwrap();
    }) else {
        eprintln!("no /proc/thread-self/schedstat: skipped");
        return;
    };
    let fc = per_call_us(2000, || {
        ferrari_canny_sampled(&generic, &SampledParams::default()).unwrap();
    })
    .unwrap();
    let robust_ball = per_call_us(2000, || {
        robust_force_closure(&generic, &ball, &RobustParams::default()).unwrap();
    })
    .unwrap();
    let robust_pawn = per_call_us(2000, || {
        robust_force_closure(&pawn_grasp, &pawn, &RobustParams::default()).unwrap();
    })
    .unwrap();
    eprintln!(
        "CPU us per grasp: epsilon_l1 {eps:.1}, ferrari_canny (10 QPs) {fc:.1}, \
         robust N=20 sphere {robust_ball:.1}, procedural pawn {robust_pawn:.1}"
    );
    // Budgets at about twice the values measured on the shared 2-core machine (test profile),
    // so that a regression, not noise, fails: epsilon ~370 us (issue target 200 us, not met),
    // Ferrari-Canny ~40 us (target 40), robust ~6 / ~10 us (target 40).
    assert!(eps < 800.0 && fc < 80.0 && robust_ball < 40.0 && robust_pawn < 40.0);
}
