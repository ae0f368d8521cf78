//! Exact epsilon and the 6-D hull: analytic point sets, coplanar inputs, invariances, bounds.

mod common;

use common::{sphere_antipodal, sphere_grasp};
use friction_cone::{Contact, ContactModel, WrenchSpace};
use grasp_metrics::{
    ContactGrasp, ConvexHull6, EpsilonStatus, MetricError, SpanCertificate, WrenchSampling,
    epsilon_l1, epsilon_linf, epsilon_linf_with, epsilon_of_points, force_closure_span,
    sample_unit_wrenches,
};
use nalgebra::{Isometry3, Matrix6, Point3, Translation3, UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;

fn cross_polytope() -> Vec<Vector6<f64>> {
    (0..12)
        .map(|k| {
            let mut v = Vector6::zeros();
            v[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
            v
        })
        .collect()
}

/// A deterministic orthogonal 6 x 6 matrix (QR of a fixed matrix).
fn rotation6() -> Matrix6<f64> {
    let m = Matrix6::from_fn(|i, j| {
        ((i * 7 + j * 3) as f64 * 0.37).sin() + if i == j { 2.0 } else { 0.0 }
    });
    m.qr().q()
}

#[test]
fn cross_polytope_with_boundary_and_interior_points() {
    let mut pts = cross_polytope();
    // Facet centroids (on facets), edge midpoints (on many facets), interior points: all coplanar
    // or inside, none may become a vertex or change a facet.
    for s in 0..64u32 {
        pts.push(Vector6::from_fn(|i, _| {
            if s >> i & 1 == 1 {
                1.0 / 6.0
            } else {
                -1.0 / 6.0
            }
        }));
    }
    pts.push((pts[0] + pts[2]) / 2.0);
    pts.push((pts[5] + pts[11]) / 2.0);
    pts.push(Vector6::new(0.1, -0.05, 0.02, 0.0, 0.01, 0.03));
    let rot = rotation6();
    let rotated: Vec<Vector6<f64>> = pts.iter().map(|p| rot * p).collect();
    for set in [&pts, &rotated] {
        let hull = ConvexHull6::new(set).unwrap();
        assert_eq!(hull.vertices(), (0..12).collect::<Vec<_>>().as_slice());
        let r = 1.0 / 6f64.sqrt();
        assert!(
            hull.facets().iter().all(|f| (f.offset - r).abs() < 1e-13),
            "offsets"
        );
        // The triangulated facets tile the 64 true facets exactly once each.
        assert_eq!(hull.facets().len(), 64);
        let e = epsilon_of_points(set, 1.0).unwrap();
        assert_eq!(e.status, EpsilonStatus::ForceClosure);
        assert!((e.epsilon - r).abs() < 1e-14);
    }
}

#[test]
fn regular_simplex_inradius_is_a_sixth_of_the_circumradius() {
    // The regular 6-simplex: 7 unit vectors with pairwise dot -1/6, built in R^7 and rotated into
    // the hyperplane sum = 0 (an orthonormal basis of it via QR).
    let basis = nalgebra::DMatrix::from_fn(7, 6, |i, j| {
        if i == j {
            1.0
        } else if i == 6 {
            -1.0
        } else {
            0.0
        }
    });
    let q = basis.qr().q();
    let pts: Vec<Vector6<f64>> = (0..7)
        .map(|i| {
            let mut e = nalgebra::DVector::from_element(7, -1.0 / 7.0);
            e[i] += 1.0;
            let v = q.transpose() * e;
            Vector6::from_iterator(v.iter().copied()) / (6.0f64 / 7.0).sqrt()
        })
        .collect();
    let e = epsilon_of_points(&pts, 1.0).unwrap();
    assert_eq!(e.facets, 7);
    assert!((e.epsilon - 1.0 / 6.0).abs() < 1e-14, "{}", e.epsilon);
    // Shifted off-centre, the origin leaves the hull.
    let shifted: Vec<Vector6<f64>> = pts.iter().map(|p| p + Vector6::repeat(0.5)).collect();
    let e = epsilon_of_points(&shifted, 1.0).unwrap();
    assert_eq!(e.status, EpsilonStatus::NotForceClosure);
    assert!(e.signed_distance < 0.0 && e.epsilon == 0.0);
}

#[test]
fn degenerate_and_bad_point_sets() {
    // Five of the six axes: affine dimension 5, rank 5.
    let flat: Vec<Vector6<f64>> = cross_polytope().into_iter().take(10).collect();
    let hull = ConvexHull6::new(&flat).unwrap();
    assert_eq!((hull.affine_dimension(), hull.facets().len()), (5, 0));
    assert_eq!(
        epsilon_of_points(&flat, 1.0).unwrap().status,
        EpsilonStatus::Degenerate
    );
    assert_eq!(ConvexHull6::new(&flat[..3]).unwrap().facets().len(), 0);
    let mut bad = cross_polytope();
    bad[3][2] = f64::NAN;
    assert!(matches!(
        ConvexHull6::new(&bad),
        Err(MetricError::NonFinitePoint { index: 3, .. })
    ));
    // Rank 6 but all on the hyperplane x_0 = 1: not degenerate, simply not in closure.
    let shifted: Vec<Vector6<f64>> = cross_polytope()
        .into_iter()
        .map(|mut p| {
            p[0] = 1.0;
            p
        })
        .collect();
    let e = epsilon_of_points(&shifted, 1.0).unwrap();
    assert_eq!((e.status, e.rank), (EpsilonStatus::NotForceClosure, 6));
}

#[test]
fn antipodal_sphere_epsilon_and_worst_direction() {
    let g = sphere_antipodal(0.03, 0.5, 8, 0.1 * 0.03);
    let e = epsilon_l1(&g).unwrap();
    assert_eq!(e.status, EpsilonStatus::ForceClosure);
    assert_eq!((e.points, e.rank, e.rho), (32, 6, 0.03));
    // Cross-checked against qhull in the golden data (sphere r = 0.03 is not there; the bound
    // below is the torsion limit): a twist about x needs torsion, at most gamma / rho per 1 N.
    let twist = Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    assert!(e.epsilon <= 0.1 + 1e-12);
    assert!(e.epsilon <= ConvexHull6::support(&g.wrench_generators().unwrap(), &twist) + 1e-15);
    let n = e.worst_direction.unwrap();
    assert!((n.norm() - 1.0).abs() < 1e-12);
    // The worst direction's support value is epsilon itself.
    let h = ConvexHull6::support(&g.wrench_generators().unwrap(), &n);
    assert!((h - e.epsilon).abs() < 1e-12);
}

#[test]
fn l_infinity_hull_is_the_minkowski_sum() {
    let g = sphere_antipodal(0.03, 0.5, 8, 0.003);
    // Literal sum: every contact at exactly 1 N, so no net force along the contact line.
    let literal = epsilon_linf_with(&g, false).unwrap();
    assert_eq!(
        (literal.points, literal.status),
        (256, EpsilonStatus::Degenerate)
    );
    let einf = epsilon_linf(&g).unwrap();
    assert_eq!(einf.points, 289);
    assert_eq!(einf.status, EpsilonStatus::ForceClosure);
    // The support function of a Minkowski sum is the sum of the per-contact supports; along the
    // worst direction it equals epsilon_inf (a supporting facet), elsewhere it is larger.
    let gens = g.wrench_generators().unwrap();
    let (a, b) = gens.split_at(16);
    let h = |u: &Vector6<f64>| {
        ConvexHull6::support(a, u).max(0.0) + ConvexHull6::support(b, u).max(0.0)
    };
    assert!((h(&einf.worst_direction.unwrap()) - einf.epsilon).abs() < 1e-12);
    for u in sample_unit_wrenches(500, WrenchSampling::Sphere, 3) {
        assert!(einf.epsilon <= h(&u) + 1e-12);
    }
    // The L-inf hull contains the L1 hull (each W_i plus the others' zero).
    let e1 = epsilon_l1(&g).unwrap();
    assert!(
        einf.epsilon > e1.epsilon,
        "{} vs {}",
        einf.epsilon,
        e1.epsilon
    );
    // Too many contacts for the Minkowski sum: 16^5 points.
    let contacts: Vec<Contact> = (0..5)
        .map(|i| {
            let a = i as f64 * 1.2;
            let d = Vector3::new(a.cos(), a.sin(), 0.0);
            Contact::new(Point3::from(d * 0.03), -d).unwrap()
        })
        .collect();
    let model = ContactModel::new(0.5, 8, 0.003).unwrap();
    let many = ContactGrasp::new(
        &contacts,
        model,
        WrenchSpace::new(Point3::origin(), 0.03).unwrap(),
    )
    .unwrap();
    assert!(matches!(
        epsilon_linf(&many),
        Err(MetricError::TooManyPoints {
            points: 1419857,
            ..
        })
    ));
}

fn random_grasp(d2: [f64; 3], mu: f64, gamma: f64, r: f64) -> ContactGrasp {
    sphere_grasp(
        r,
        Vector3::new(0.3, 1.0, -0.2),
        -Vector3::new(0.3, 1.0, -0.2) + Vector3::from(d2),
        mu,
        8,
        gamma * r,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn epsilon_is_invariant_under_rigid_motion(
        d2 in prop::array::uniform3(-0.5f64..0.5), mu in 0.2f64..1.0, gamma in 0.02f64..0.3,
        axis in prop::array::uniform3(-1.0f64..1.0), angle in 0.0f64..3.0,
        t in prop::array::uniform3(-0.5f64..0.5),
    ) {
        let g = random_grasp(d2, mu, gamma, 0.04);
        let X = Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_scaled_axis(Vector3::from(axis).normalize() * angle),
        );
        let a = epsilon_l1(&g).unwrap();
        let b = epsilon_l1(&g.transformed(&X).unwrap()).unwrap();
        prop_assert_eq!(a.status, b.status);
        let scale = 1.0 + mu;
        prop_assert!((a.signed_distance - b.signed_distance).abs() <= 1e-9 * a.signed_distance.abs().max(1e-3 * scale),
            "{} vs {}", a.signed_distance, b.signed_distance);
    }

    #[test]
    fn scaling_object_and_rho_leaves_epsilon_unchanged(
        d2 in prop::array::uniform3(-0.5f64..0.5), mu in 0.2f64..1.0, gamma in 0.02f64..0.3,
        s in 0.1f64..10.0,
    ) {
        // gamma is a length (m): it scales with the object too.
        let a = epsilon_l1(&random_grasp(d2, mu, gamma, 0.04)).unwrap();
        let b = epsilon_l1(&random_grasp(d2, mu, gamma, 0.04 * s)).unwrap();
        prop_assert_eq!(a.status, b.status);
        prop_assert!((a.signed_distance - b.signed_distance).abs() <= 1e-9 * a.signed_distance.abs().max(1e-3),
            "{} vs {}", a.signed_distance, b.signed_distance);
    }

    #[test]
    fn epsilon_is_below_the_sampled_support_minimum(
        d2 in prop::array::uniform3(-0.5f64..0.5), mu in 0.2f64..1.0, gamma in 0.02f64..0.3,
        seed in 0u64..1000,
    ) {
        let g = random_grasp(d2, mu, gamma, 0.04);
        let gens = g.wrench_generators().unwrap();
        let e = epsilon_l1(&g).unwrap();
        let hmin = sample_unit_wrenches(200, WrenchSampling::Sphere, seed)
            .iter()
            .map(|u| ConvexHull6::support(&gens, u))
            .fold(f64::INFINITY, f64::min);
        if hmin < 0.0 {
            // A direction with h(u) < 0 separates the origin from the hull.
            prop_assert_eq!(e.epsilon, 0.0);
        } else {
            prop_assert!(e.epsilon <= hmin + 1e-12, "{} > {}", e.epsilon, hmin);
        }
        // And every hull facet is a supporting hyperplane: h(normal) = offset.
        let hull = ConvexHull6::new(&gens).unwrap();
        for f in hull.facets() {
            prop_assert!((ConvexHull6::support(&gens, &f.normal) - f.offset).abs() < 1e-11);
        }
    }

    #[test]
    fn two_contact_linf_equals_the_hull_of_the_minkowski_sum(
        d2 in prop::array::uniform3(-1.0f64..1.0), mu in 0.1f64..1.0, gamma in 0.0f64..0.3,
        k in 3usize..10, with_origin in any::<bool>(),
    ) {
        // epsilon_linf takes two contacts through their Cayley polytope in R^7; the reference is
        // the 6-D hull of every sum of one point per contact.
        let d = Vector3::new(0.3, 1.0, -0.2);
        let g = sphere_grasp(0.04, d, -d + Vector3::from(d2), mu, k, gamma * 0.04);
        let gens = g.wrench_generators().unwrap();
        let (a, b) = gens.split_at(gens.len() / 2);
        let with = |set: &[Vector6<f64>]| {
            let mut v = set.to_vec();
            if with_origin {
                v.push(Vector6::zeros());
            }
            v
        };
        let (a, b) = (with(a), with(b));
        let sums: Vec<Vector6<f64>> = a.iter().flat_map(|p| b.iter().map(move |q| p + q)).collect();
        let reference = epsilon_of_points(&sums, g.rho()).unwrap();
        let e = epsilon_linf_with(&g, with_origin).unwrap();
        prop_assert_eq!((e.points, e.rank), (reference.points, reference.rank));
        if reference.signed_distance == f64::NEG_INFINITY {
            prop_assert_eq!(e.signed_distance, f64::NEG_INFINITY);
            prop_assert_eq!(e.status, EpsilonStatus::Degenerate);
        } else {
            let tol = 1e-9 * reference.signed_distance.abs().max(1.0);
            prop_assert!((e.signed_distance - reference.signed_distance).abs() <= tol,
                "{} vs {}", e.signed_distance, reference.signed_distance);
            prop_assume!(reference.signed_distance.abs() > 1e-8);
            prop_assert_eq!(e.status, reference.status);
            prop_assert_eq!(e.epsilon > 0.0, reference.epsilon > 0.0);
            // The worst direction supports the sum at the nearest facet's offset.
            let u = e.worst_direction.unwrap();
            prop_assert!((u.norm() - 1.0).abs() < 1e-12);
            let h = ConvexHull6::support(&a, &u) + ConvexHull6::support(&b, &u);
            prop_assert!((h - e.signed_distance).abs() <= tol, "{} vs {}", h, e.signed_distance);
        }
    }

    #[test]
    fn general_test_holds_iff_epsilon_positive(
        d2 in prop::array::uniform3(-1.0f64..1.0), mu in 0.1f64..1.0, gamma in 0.0f64..0.5,
    ) {
        let g = random_grasp(d2, mu, gamma, 0.04);
        let e = epsilon_l1(&g).unwrap();
        let b = force_closure_span(&g, SpanCertificate::Qp).unwrap();
        // Within solver tolerance of the boundary either answer is right.
        prop_assume!(e.signed_distance.abs() > 1e-7 || e.status == EpsilonStatus::Degenerate);
        prop_assert_eq!(b.closure, e.status == EpsilonStatus::ForceClosure, "eps {:?}", e);
        prop_assert_eq!(b.closure, e.epsilon > 0.0);
    }
}
