//! Gravity resistance, sampled Ferrari-Canny, robust force closure and metrics by name.

mod common;

use common::{Revolved, pawn_grasp, sphere_antipodal, sphere_grasp};
use friction_cone::{Contact, ContactModel, Sphere, Surface, WrenchSpace};
use grasp_metrics::{
    ClosureTest, ContactGrasp, ConvexHull6, DEFAULT_F_MAX, GraspMetric, Gravity, Metric,
    MetricError, RobustParams, SampledParams, StopRule, WrenchSampling, Z_95, epsilon_l1,
    ferrari_canny_sampled, gravity_margin, gravity_resistance, min_friction, robust_force_closure,
    sample_unit_wrenches, wilson_interval,
};
use nalgebra::{Point3, Rotation3, Vector3};
use proptest::prelude::*;
use wrench_qp::{ClarabelSolver, FrictionCone, Problem};

const MG: f64 = 0.25 * 9.81;

#[test]
fn gravity_resistance_of_an_antipodal_grasp_is_known() {
    for mu in [0.3, 0.5, 1.0] {
        let g = sphere_antipodal(0.03, mu, 8, 0.003);
        let r = gravity_resistance(&g, &Gravity::default()).unwrap();
        // Each finger lifts mg/2 with the three upward edges of the inscribed 8-pyramid:
        // a_j = lambda cos(th_j) with lambda = mg / (4 mu), so J = (mg)^2 / (4 mu^2).
        let j = MG * MG / (4.0 * mu * mu);
        assert!(
            (r.cost.unwrap() - j).abs() < 1e-9 * j,
            "{:?} vs {j}",
            r.cost
        );
        assert!((r.quality - 1.0 / (1.0 + j)).abs() < 1e-12);
        assert_eq!(r.rho, 0.03);
        let n = MG / (4.0 * mu) * (1.0 + 2f64.sqrt());
        assert!(r.normal_forces.iter().all(|f| (f - n).abs() < 1e-9));
        let m = gravity_margin(&g, &Gravity::default(), DEFAULT_F_MAX).unwrap();
        // Edge 0 points straight up: each finger lifts mu f_max.
        let k = 2.0 * mu * DEFAULT_F_MAX / MG;
        assert!((m.factor - k).abs() < 1e-6 * k, "{} vs {k}", m.factor);
        assert!((m.max_load - 2.0 * mu * DEFAULT_F_MAX).abs() < 1e-5);
        assert!(m.normal_forces.iter().all(|f| *f <= DEFAULT_F_MAX + 1e-6));
    }
}

#[test]
fn gravity_direction_follows_the_object_orientation() {
    let g = sphere_antipodal(0.03, 0.5, 8, 0.003);
    // Turn the object so that world -z is O's -x: the contact axis is vertical, and the lower
    // finger simply pushes up: J = (mg)^2 / (2 + sqrt 2)... check against the QP directly.
    let R_WO = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
    let gravity = Gravity::default().with_orientation(&R_WO);
    assert!((gravity.down_O().into_inner() - Vector3::x()).norm() < 1e-15);
    assert!((gravity.wrench()[0] + MG).abs() < 1e-15);
    let r = gravity_resistance(&g, &gravity).unwrap();
    let direct = Problem::new(g.grasp_map().unwrap())
        .unwrap()
        .solve(&gravity.wrench())
        .unwrap();
    assert!((r.cost.unwrap() - direct.solution().unwrap().objective).abs() < 1e-15);
    // The upper finger (+x, pushing -x) cannot help lift: all load on the lower one (8 edges).
    assert!(
        (r.cost.unwrap() - MG * MG / 8.0).abs() < 1e-9,
        "{:?}",
        r.cost
    );
}

#[test]
fn infeasible_gravity_scores_zero() {
    let g = sphere_antipodal(0.03, 0.0, 8, 0.003);
    let r = gravity_resistance(&g, &Gravity::default()).unwrap();
    assert_eq!((r.quality, r.cost), (0.0, None));
    assert_eq!(
        gravity_margin(&g, &Gravity::default(), 30.0)
            .unwrap()
            .factor,
        0.0
    );
    assert!(matches!(
        Gravity::new(0.0, 9.81),
        Err(MetricError::InvalidMass { .. })
    ));
    assert!(matches!(
        Gravity::new(-1.0, 9.81),
        Err(MetricError::InvalidMass { .. })
    ));
    assert!(matches!(
        Gravity::new(0.25, f64::NAN),
        Err(MetricError::InvalidGravity { .. })
    ));
    let e = gravity_margin(&g, &Gravity::default(), 0.0).unwrap_err();
    assert!(matches!(e, MetricError::InvalidForceLimit { .. }));
    assert!(e.to_string().contains("> 0 N"));
    let heavy = Gravity::new(2.0, 9.81).unwrap();
    assert_eq!((heavy.mass(), heavy.g()), (2.0, 9.81));
}

#[test]
fn sampled_ferrari_canny_is_seeded_and_zero_when_a_wrench_is_infeasible() {
    let g = sphere_antipodal(0.03, 0.5, 8, 0.003);
    let p = SampledParams::default();
    let a = ferrari_canny_sampled(&g, &p).unwrap();
    assert_eq!(a, ferrari_canny_sampled(&g, &p).unwrap());
    assert!(a.quality > 0.0 && a.first_infeasible.is_none());
    let sphere = SampledParams {
        sampling: WrenchSampling::Sphere,
        ..p
    };
    let b = ferrari_canny_sampled(&g, &sphere).unwrap();
    assert_ne!(a.quality, b.quality);
    assert_ne!(
        sample_unit_wrenches(10, WrenchSampling::Cube, 0),
        sample_unit_wrenches(10, WrenchSampling::Sphere, 0)
    );
    // Point contacts: every random wrench has a twist about the contact axis.
    let point = sphere_antipodal(0.03, 0.5, 8, 0.0);
    let z = ferrari_canny_sampled(&point, &p).unwrap();
    assert_eq!((z.quality, z.first_infeasible), (0.0, Some(0)));
    assert!(matches!(
        ferrari_canny_sampled(&g, &SampledParams { samples: 0, ..p }),
        Err(MetricError::ZeroSamples)
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn sampled_ferrari_canny_never_exceeds_what_the_qp_allows(
        dy in -0.5f64..0.5, dz in -0.5f64..0.5, mu in 0.3f64..1.0, gamma in 0.05f64..0.3,
        seed in 0u64..100, sphere in any::<bool>(),
    ) {
        let g = sphere_grasp(0.03, Vector3::x(), Vector3::new(-1.0, dy, dz), mu, 8, gamma * 0.03);
        let sampling = if sphere { WrenchSampling::Sphere } else { WrenchSampling::Cube };
        let params = SampledParams { samples: 10, sampling, seed };
        let q = ferrari_canny_sampled(&g, &params).unwrap();
        let problem = Problem::new(g.grasp_map().unwrap()).unwrap();
        let clarabel = ClarabelSolver::new(&problem, FrictionCone::Pyramid);
        let gens = g.wrench_generators().unwrap();
        let edges = (2 * 8) as f64;
        for w in sample_unit_wrenches(10, sampling, seed) {
            // Every sample scaled by the quality is reachable with |alpha| <= 1 (independent solver)...
            if q.quality > 0.0 {
                let s = clarabel.solve(&(w * q.quality)).unwrap();
                prop_assert!(s.solution().unwrap().objective <= 1.0 + 1e-6);
            }
            // ...and no more than the wrench hull allows: 1/|alpha| <= sqrt(edges) h(w).
            prop_assert!(q.quality <= edges.sqrt() * ConvexHull6::support(&gens, &w) + 1e-12);
        }
    }
}

#[test]
fn wilson_interval_values() {
    let (lo, hi) = wilson_interval(10, 20, Z_95);
    assert!(
        (lo - 0.299_298).abs() < 1e-5 && (hi - 0.700_702).abs() < 1e-5,
        "{lo} {hi}"
    );
    let (lo, hi) = wilson_interval(0, 20, Z_95);
    assert!(lo == 0.0 && (hi - 0.161_125).abs() < 1e-5, "{hi}");
    assert_eq!(wilson_interval(0, 0, Z_95), (0.0, 1.0));
}

#[test]
fn wilson_matches_published_values() {
    // Moved from grasp-sim, whose success rates use this interval: Wilson (1927) / Newcombe
    // (1998) example: 0 of 10 -> (0, 0.2775).
    let wilson_95 = |s, n| wilson_interval(s, n, Z_95);
    let (lo, hi) = wilson_95(0, 10);
    assert_eq!(lo, 0.0);
    assert!((hi - 0.2775).abs() < 1e-4);
    let (lo, hi) = wilson_95(10, 10);
    assert!((lo - 0.7225).abs() < 1e-4 && hi == 1.0);
    assert_eq!(wilson_95(0, 0), (0.0, 1.0));
    // Symmetric: s of n mirrors n - s of n.
    let (a, b) = wilson_95(13, 40);
    let (c, d) = wilson_95(27, 40);
    assert!((a - (1.0 - d)).abs() < 1e-15 && (b - (1.0 - c)).abs() < 1e-15);
}

#[test]
fn wilson_interval_edge_cases() {
    // The extreme bounds are exact for every n (plain rounding leaves 5.6e-17 at 0 of 3 and
    // 1 - 1.1e-16 at 10 of 10).
    for n in 1..500 {
        assert_eq!(wilson_interval(0, n, Z_95).0, 0.0, "0 of {n}");
        assert_eq!(wilson_interval(n, n, Z_95).1, 1.0, "{n} of {n}");
    }
    // More successes than trials count as all trials.
    assert_eq!(wilson_interval(25, 20, Z_95), wilson_interval(20, 20, Z_95));
    assert_eq!(wilson_interval(1, 0, Z_95), (0.0, 1.0));
    // The quantile's sign does not matter; a quantile that is not finite says nothing.
    assert_eq!(wilson_interval(7, 20, -Z_95), wilson_interval(7, 20, Z_95));
    for z in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(wilson_interval(7, 20, z), (0.0, 1.0), "{z}");
    }
    // z = 0: the interval shrinks to the rate.
    assert_eq!(wilson_interval(5, 20, 0.0), (0.25, 0.25));
}

#[test]
fn robust_force_closure_on_a_sphere() {
    let ball = Sphere::new(Point3::origin(), 0.05).unwrap();
    let g = sphere_antipodal(0.05, 0.5, 8, 0.005);
    let p = RobustParams::default();
    let r = robust_force_closure(&g, &ball, &p).unwrap();
    assert_eq!(r, robust_force_closure(&g, &ball, &p).unwrap());
    assert_eq!(r.trials, 20);
    assert!((r.score - r.successes as f64 / 20.0).abs() < 1e-15);
    assert_eq!(r.interval, wilson_interval(r.successes, 20, Z_95));
    // On a sphere the chord between any two points leans (pi - phi) / 2 from both normals, so
    // with sigma = 1.5 cm on a 5 cm ball most perturbations keep closure at mu = 0.5.
    assert!(r.score >= 0.7, "{r:?}");
    // No perturbation: the antipodal grasp itself.
    let exact = robust_force_closure(&g, &ball, &RobustParams { sigma: 0.0, ..p }).unwrap();
    assert_eq!(exact.score, 1.0);
    // No friction: nothing holds.
    let slippery = sphere_antipodal(0.05, 0.0, 8, 0.005);
    assert_eq!(
        robust_force_closure(&slippery, &ball, &p).unwrap().score,
        0.0
    );
    // Other tests: span and epsilon agree with each other.
    let span = robust_force_closure(
        &g,
        &ball,
        &RobustParams {
            test: ClosureTest::Span,
            ..p
        },
    )
    .unwrap();
    let eps = robust_force_closure(
        &g,
        &ball,
        &RobustParams {
            test: ClosureTest::Epsilon,
            ..p
        },
    )
    .unwrap();
    let qp = robust_force_closure(
        &g,
        &ball,
        &RobustParams {
            test: ClosureTest::Qp,
            ..p
        },
    )
    .unwrap();
    assert_eq!(span.successes, eps.successes);
    assert_eq!(span.successes, qp.successes);
}

#[test]
fn early_stopping_keeps_the_decision() {
    let ball = Sphere::new(Point3::origin(), 0.05).unwrap();
    let g = sphere_antipodal(0.05, 0.5, 8, 0.005);
    let full = robust_force_closure(&g, &ball, &RobustParams::default()).unwrap();
    for threshold in [0.3, 0.5, 0.95] {
        let stop = StopRule::Decided { threshold };
        let r = robust_force_closure(
            &g,
            &ball,
            &RobustParams {
                stop,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            r.score >= threshold || r.stopped_early && r.successes as f64 / 20.0 >= threshold,
            full.score >= threshold,
            "threshold {threshold}: {r:?}"
        );
        if threshold <= 0.5 {
            assert!(r.stopped_early && r.trials < 20, "{r:?}");
        }
    }
    let stop = StopRule::Confident {
        threshold: 0.3,
        min_samples: 5,
    };
    let r = robust_force_closure(
        &g,
        &ball,
        &RobustParams {
            stop,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        r.stopped_early && r.trials >= 5 && r.interval.0 > 0.3,
        "{r:?}"
    );
    let bad = StopRule::Decided { threshold: 1.5 };
    assert!(matches!(
        robust_force_closure(
            &g,
            &ball,
            &RobustParams {
                stop: bad,
                ..Default::default()
            }
        ),
        Err(MetricError::InvalidThreshold { .. })
    ));
}

#[test]
fn robust_force_closure_on_the_procedural_pawn() {
    let (pawn, g) = pawn_grasp(0.05, 0.5, 8, 0.1 * 0.01);
    // The waist is a cone of half-angle atan(0.004 / 0.04): the grasp is nearly antipodal.
    assert!(min_friction(&g).unwrap().mu_min < 0.11);
    assert!((g.rho() - pawn.max_distance_from(&Point3::new(0.0, 0.0, 0.045))).abs() < 1e-15);
    let r = robust_force_closure(&g, &pawn, &RobustParams::default()).unwrap();
    assert!(r.score > 0.0 && r.score <= 1.0, "{r:?}");
    // A surface that refuses to project is a typed error.
    let mut far = Revolved::pawn();
    far.limit = 1e-4;
    let e = robust_force_closure(&g, &far, &RobustParams::default()).unwrap_err();
    assert!(
        matches!(e, MetricError::Projection { sample: 0, .. }),
        "{e}"
    );
}

#[test]
fn robust_bad_inputs() {
    let ball = Sphere::new(Point3::origin(), 0.05).unwrap();
    let g = sphere_antipodal(0.05, 0.5, 8, 0.005);
    let d = RobustParams::default();
    for (p, what) in [
        (RobustParams { samples: 0, ..d }, "samples"),
        (RobustParams { sigma: -0.01, ..d }, "sigma"),
        (
            RobustParams {
                sigma: f64::NAN,
                ..d
            },
            "sigma",
        ),
    ] {
        let e = robust_force_closure(&g, &ball, &p).unwrap_err();
        assert!(e.to_string().contains(what), "{e}");
    }
    let three: Vec<Contact> = (0..3)
        .map(|i| {
            let a = i as f64 * 2.0;
            let dir = Vector3::new(a.cos(), a.sin(), 0.0);
            Contact::new(Point3::from(dir * 0.05), -dir).unwrap()
        })
        .collect();
    let g3 = ContactGrasp::new(
        &three,
        ContactModel::new(0.5, 8, 0.0).unwrap(),
        WrenchSpace::new(Point3::origin(), 0.05).unwrap(),
    )
    .unwrap();
    assert!(matches!(
        robust_force_closure(&g3, &ball, &d),
        Err(MetricError::NeedsTwoContacts { got: 3 })
    ));
    // Three point contacts can be tested with the general test.
    let r = robust_force_closure(
        &g3,
        &ball,
        &RobustParams {
            test: ClosureTest::Span,
            ..d
        },
    )
    .unwrap();
    assert!(r.score > 0.5, "{r:?}");
}

#[test]
fn every_metric_by_name() {
    let ball = Sphere::new(Point3::origin(), 0.03).unwrap();
    let g = sphere_grasp(
        0.03,
        Vector3::x(),
        Vector3::new(-1.0, 0.1, 0.05),
        0.5,
        8,
        0.003,
    );
    let expected = [
        1.0,
        1.0,
        1.0,
        min_friction(&g).unwrap().mu_min,
        gravity_resistance(&g, &Gravity::default()).unwrap().quality,
        gravity_margin(&g, &Gravity::default(), 30.0)
            .unwrap()
            .factor,
        ferrari_canny_sampled(&g, &SampledParams::default())
            .unwrap()
            .quality,
        epsilon_l1(&g).unwrap().epsilon,
        grasp_metrics::epsilon_linf(&g).unwrap().epsilon,
        robust_force_closure(&g, &ball, &RobustParams::default())
            .unwrap()
            .score,
    ];
    assert_eq!(Metric::NAMES.len(), expected.len());
    for (name, want) in Metric::NAMES.iter().zip(expected) {
        let m: Metric = name.parse().unwrap();
        assert_eq!(m.name(), *name);
        assert_eq!(m.higher_is_better(), *name != "min_friction");
        let got = m.score(&g, Some(&ball)).unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{name}: {got} vs {want}"
        );
    }
    assert!(want_positive(&g));
    let robust = Metric::from_name("robust_force_closure").unwrap();
    assert!(matches!(
        robust.score(&g, None),
        Err(MetricError::MissingSurface { .. })
    ));
    let e = Metric::from_name("quality").unwrap_err();
    assert!(e.to_string().contains("epsilon_linf"), "{e}");
}

fn want_positive(g: &ContactGrasp) -> bool {
    epsilon_l1(g).unwrap().epsilon > 0.0 && min_friction(g).unwrap().mu_min > 0.0
}
