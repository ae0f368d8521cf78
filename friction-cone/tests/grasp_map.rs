//! Wrench spaces, the grasp map's layout, its rigid-motion law and the torsion equivalence.

mod common;

use common::{contact, isometry, model, point, wrench_rotation};
use friction_cone::{Column, Contact, ContactModel, GraspMap, ModelError, WrenchSpace};
use nalgebra::{DMatrix, DVector, Point3, Vector3, Vector6};
use proptest::prelude::*;

fn antipodal() -> [Contact; 2] {
    [
        Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x()).unwrap(),
        Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x()).unwrap(),
    ]
}

fn grasp() -> impl Strategy<Value = (Vec<Contact>, ContactModel, WrenchSpace)> {
    (
        prop::collection::vec(contact(), 1..=4),
        model(),
        point(),
        0.01..1.0f64,
    )
        .prop_map(|(c, m, p, rho)| (c, m, WrenchSpace::new(p, rho).unwrap()))
}

// ---------------------------------------------------------------- wrench space

#[test]
fn wrench_space_rejects_bad_parameters() {
    for rho in [0.0, -0.1, f64::NEG_INFINITY, f64::INFINITY] {
        assert_eq!(
            WrenchSpace::new(Point3::origin(), rho),
            Err(ModelError::InvalidRho { rho })
        );
    }
    assert!(matches!(
        WrenchSpace::new(Point3::origin(), f64::NAN),
        Err(ModelError::InvalidRho { rho }) if rho.is_nan()
    ));
    let msg = WrenchSpace::new(Point3::origin(), -0.1)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("rho") && msg.contains("> 0") && msg.contains("-0.1"),
        "{msg}"
    );
    for c in [
        Point3::new(f64::NAN, 0.0, 0.0),
        Point3::new(0.0, 0.0, f64::INFINITY),
    ] {
        assert!(matches!(
            WrenchSpace::new(c, 0.1),
            Err(ModelError::NonFiniteCentre { .. })
        ));
        assert!(matches!(
            WrenchSpace::unscaled(c),
            Err(ModelError::NonFiniteCentre { .. })
        ));
    }
}

#[test]
fn wrench_values() {
    let ws = WrenchSpace::new(Point3::new(0.0, 0.05, 0.0), 0.5).unwrap();
    assert_eq!(ws.centre(), Point3::new(0.0, 0.05, 0.0));
    assert_eq!(ws.rho(), 0.5);
    let w = ws.wrench(&Vector3::new(1.0, 2.0, 3.0), &Point3::new(0.1, 0.0, 0.0));
    // r = (0.1, -0.05, 0); r x f = (-0.15, -0.3, 0.25); divided by rho = 0.5.
    let expect = Vector6::new(1.0, 2.0, 3.0, -0.3, -0.6, 0.5);
    assert!((w - expect).norm() < 1e-15, "{w:?}");
    let t = ws.torque_wrench(&Vector3::z(), 2.0);
    assert_eq!(t, Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 4.0));

    let u = WrenchSpace::unscaled(Point3::origin()).unwrap();
    assert_eq!(u.rho(), 1.0);
    let w = u.wrench(&Vector3::z(), &Point3::new(0.05, 0.0, 0.0));
    assert!((w - Vector6::new(0.0, 0.0, 1.0, 0.0, -0.05, 0.0)).norm() < 1e-17);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn torque_scales_as_one_over_rho(
        c in point(), p in point(), rho in 0.001..10.0f64,
        f in (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64), tau in -1.0..1.0f64,
    ) {
        let f = Vector3::new(f.0, f.1, f.2);
        let (s, u) = (WrenchSpace::new(c, rho).unwrap(), WrenchSpace::unscaled(c).unwrap());
        let (ws, wu) = (s.wrench(&f, &p), u.wrench(&f, &p));
        prop_assert_eq!(ws.rows(0, 3), wu.rows(0, 3));
        prop_assert!((ws.rows(3, 3) * rho - wu.rows(3, 3)).norm() < 1e-14);
        prop_assert!((wu.rows(3, 3) - (p - c).cross(&f)).norm() < 1e-15);
        let tw = s.torque_wrench(&Vector3::x(), tau);
        prop_assert!((tw[3] * rho - tau).abs() < 1e-15);
    }
}

// ---------------------------------------------------------------- layout

#[test]
fn no_contacts_is_an_error() {
    let m = ContactModel::new(0.5, 8, 0.1).unwrap();
    let ws = WrenchSpace::unscaled(Point3::origin()).unwrap();
    assert_eq!(GraspMap::new(&[], m, ws), Err(ModelError::NoContacts));
    assert!(
        ModelError::NoContacts
            .to_string()
            .contains("at least one contact")
    );
}

#[test]
fn column_layout_for_every_model_variant() {
    let ws = WrenchSpace::new(Point3::new(0.0, 0.0, 0.01), 0.02).unwrap();
    for (gamma, normal, per) in [
        (0.0, false, 8),
        (0.1, false, 9),
        (0.0, true, 9),
        (0.1, true, 10),
    ] {
        let m = ContactModel::new(0.5, 8, gamma)
            .unwrap()
            .with_normal_generator(normal);
        let g = GraspMap::new(&antipodal(), m, ws).unwrap();
        assert_eq!(g.ncols(), 2 * per);
        assert_eq!(g.matrix().shape(), (6, 2 * per));
        assert_eq!(g.contacts(), &antipodal());
        assert_eq!(g.model(), &m);
        assert_eq!(g.space(), &ws);
        for i in 0..2 {
            for j in 0..8 {
                assert_eq!(g.column_index(i, Column::Edge(j)), Some(i * per + j));
            }
            assert_eq!(g.column_index(i, Column::Edge(8)), None);
            assert_eq!(
                g.column_index(i, Column::Normal),
                normal.then_some(i * per + 8)
            );
            assert_eq!(
                g.column_index(i, Column::Torsion),
                (gamma > 0.0).then_some(i * per + per - 1)
            );
        }
        assert_eq!(g.column_index(2, Column::Edge(0)), None);
        // Round trip over every column.
        for col in 0..g.ncols() {
            let (i, kind) = g.column_kind(col).unwrap();
            assert_eq!(i, col / per);
            assert_eq!(g.column_index(i, kind), Some(col));
        }
        assert_eq!(g.column_kind(g.ncols()), None);
        assert_eq!(g.column_kind(per), Some((1, Column::Edge(0))));
        assert_eq!(
            g.column_kind(per - 1).unwrap().1,
            if gamma > 0.0 {
                Column::Torsion
            } else if normal {
                Column::Normal
            } else {
                Column::Edge(7)
            }
        );
    }
}

#[test]
fn antipodal_columns_have_expected_values() {
    let m = ContactModel::new(0.5, 4, 0.1)
        .unwrap()
        .with_normal_generator(true);
    let ws = WrenchSpace::new(Point3::origin(), 0.02).unwrap();
    let g = GraspMap::new(&antipodal(), m, ws).unwrap();
    let col = |i, c| {
        g.matrix()
            .column(g.column_index(i, c).unwrap())
            .into_owned()
    };
    // Contact 0 at x = +0.02, n = -x, t1 = +z: edge 0 = (-1, 0, 0.5).
    // Torque (0.02, 0, 0) x (-1, 0, 0.5) = (0, -0.01, 0), / 0.02 = (0, -0.5, 0).
    assert!(
        (col(0, Column::Edge(0)) - Vector6::new(-1.0, 0.0, 0.5, 0.0, -0.5, 0.0)).norm() < 1e-15
    );
    // Edge 1 = (-1, 0.5, 0): torque (0, 0, 0.01) / 0.02.
    assert!((col(0, Column::Edge(1)) - Vector6::new(-1.0, 0.5, 0.0, 0.0, 0.0, 0.5)).norm() < 1e-15);
    assert!((col(0, Column::Normal) - Vector6::new(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-15);
    // Torsion column [0; n / rho].
    assert!(
        (col(0, Column::Torsion) - Vector6::new(0.0, 0.0, 0.0, -50.0, 0.0, 0.0)).norm() < 1e-12
    );
    assert!((col(1, Column::Torsion) - Vector6::new(0.0, 0.0, 0.0, 50.0, 0.0, 0.0)).norm() < 1e-12);
    assert!((col(1, Column::Normal) - Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-15);
}

#[test]
fn normal_force_torsion_and_contact_force() {
    let m = ContactModel::new(0.5, 8, 0.1)
        .unwrap()
        .with_normal_generator(true);
    let ws = WrenchSpace::new(Point3::origin(), 0.02).unwrap();
    let g = GraspMap::new(&antipodal(), m, ws).unwrap();
    let mut alpha = vec![0.0; g.ncols()];
    alpha[g.column_index(0, Column::Edge(0)).unwrap()] = 1.0;
    alpha[g.column_index(0, Column::Edge(4)).unwrap()] = 1.0; // opposite edge: tangents cancel
    alpha[g.column_index(0, Column::Normal).unwrap()] = 0.5;
    alpha[g.column_index(0, Column::Torsion).unwrap()] = -0.2; // not a force
    alpha[g.column_index(1, Column::Edge(2)).unwrap()] = 3.0;
    alpha[g.column_index(1, Column::Torsion).unwrap()] = 0.25;
    assert_eq!(g.normal_force(&alpha, 0), 2.5);
    assert_eq!(g.normal_force(&alpha, 1), 3.0);
    assert_eq!(g.torsion(&alpha, 0), -0.2);
    assert_eq!(g.torsion(&alpha, 1), 0.25);
    assert!((g.contact_force_O(&alpha, 0) - Vector3::new(-2.5, 0.0, 0.0)).norm() < 1e-15);
    // Contact 1: n = +x, Frisvad t1 = (0, 0, -1), t2 = (0, 1, 0); edge 2 leans along t2.
    assert!((g.contact_force_O(&alpha, 1) - Vector3::new(3.0, 1.5, 0.0)).norm() < 1e-14);

    let hard = GraspMap::new(&antipodal(), ContactModel::new(0.5, 8, 0.0).unwrap(), ws).unwrap();
    let alpha = vec![1.0; hard.ncols()];
    assert_eq!(hard.torsion(&alpha, 0), 0.0);
    assert_eq!(hard.normal_force(&alpha, 1), 8.0);
    assert!((hard.contact_force_O(&alpha, 1) - Vector3::new(8.0, 0.0, 0.0)).norm() < 1e-14);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn columns_are_wrenches_of_generators((contacts, m, ws) in grasp()) {
        let g = GraspMap::new(&contacts, m, ws).unwrap();
        prop_assert_eq!(g.ncols(), contacts.len() * m.columns_per_contact());
        for (i, c) in contacts.iter().enumerate() {
            for (j, f) in m.force_generators_O(c).enumerate() {
                let col = g.matrix().column(i * m.columns_per_contact() + j);
                prop_assert!((col - ws.wrench(&f, &c.position())).norm() < 1e-15);
            }
            if let Some(t) = g.column_index(i, Column::Torsion) {
                let expect = ws.torque_wrench(&c.normal(), 1.0);
                prop_assert!((g.matrix().column(t) - expect).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn per_contact_quantities_add_up_to_g_alpha(
        (contacts, m, ws) in grasp(),
        coeffs in prop::collection::vec(0.0..5.0f64, 56),
        taus in prop::collection::vec(-1.0..1.0f64, 4),
    ) {
        let g = GraspMap::new(&contacts, m, ws).unwrap();
        let mut alpha: Vec<f64> = coeffs[..g.ncols()].to_vec();
        for (i, s) in taus.iter().enumerate().take(contacts.len()) {
            if let Some(t) = g.column_index(i, Column::Torsion) {
                alpha[t] = s * m.gamma();
            }
        }
        let w = g.matrix() * DVector::from_column_slice(&alpha);
        let mut f = Vector3::zeros();
        let mut tau = Vector3::zeros();
        for (i, c) in contacts.iter().enumerate() {
            let fi = g.contact_force_O(&alpha, i);
            let n = c.normal().into_inner();
            prop_assert!((fi.dot(&n) - g.normal_force(&alpha, i)).abs() < 1e-12);
            f += fi;
            tau += ((c.position() - ws.centre()).cross(&fi) + n * g.torsion(&alpha, i)) / ws.rho();
        }
        prop_assert!((w.rows(0, 3) - f).norm() < 1e-12);
        prop_assert!((w.rows(3, 3) - tau).norm() < 1e-10);
    }

    // ------------------------------------------------------------ rigid motion

    #[test]
    fn grasp_map_rotates_with_the_object((contacts, m, ws) in grasp(), X in isometry()) {
        let g = GraspMap::new(&contacts, m, ws).unwrap();
        let moved: Vec<Contact> = contacts.iter().map(|c| c.transformed(&X)).collect();
        let ws2 = WrenchSpace::new(X * ws.centre(), ws.rho()).unwrap();
        let g2 = GraspMap::new(&moved, m, ws2).unwrap();
        let R = wrench_rotation(&X.rotation.to_rotation_matrix());
        let diff = g2.matrix() - R * g.matrix();
        prop_assert!(diff.amax() < 1e-12, "max |G' - R G| = {}", diff.amax());
        // So "G alpha = W" and "G' alpha = R W" have the same solutions.
        let alpha = DVector::from_element(g.ncols(), 0.3);
        let w = g.matrix() * &alpha;
        prop_assert!((g2.matrix() * &alpha - R * w).amax() < 1e-12);
        let wgen = g2.wrench_generators() - R * g.wrench_generators();
        prop_assert!(wgen.amax() < 1e-12);
    }

    // ------------------------------------------------------------ torsion equivalence

    #[test]
    fn torsion_box_maps_into_wrench_generator_cone(
        (contacts, m, ws) in grasp(),
        gamma in 0.001..0.2f64,
        coeffs in prop::collection::vec(prop_oneof![Just(0.0), 0.0..5.0f64], 52),
        s in prop::collection::vec(prop_oneof![Just(-1.0), Just(1.0), -1.0..=1.0f64], 4),
    ) {
        let m = ContactModel::new(m.mu(), m.facets(), gamma).unwrap()
            .with_fit(m.fit()).with_normal_generator(m.has_normal_generator());
        let g = GraspMap::new(&contacts, m, ws).unwrap();
        let per = m.columns_per_contact();
        let nf = m.force_generators_per_contact();
        let mut alpha = vec![0.0; g.ncols()];
        let mut beta = vec![0.0; contacts.len() * nf * 2];
        for i in 0..contacts.len() {
            alpha[i * per..i * per + nf].copy_from_slice(&coeffs[i * nf..(i + 1) * nf]);
            let fn_ = g.normal_force(&alpha, i);
            let tau = s[i] * gamma * fn_; // any |tau| <= gamma f_n
            alpha[g.column_index(i, Column::Torsion).unwrap()] = tau;
            // Split each generator's coefficient between its +/- torsion copies.
            let r = if fn_ > 0.0 { tau / (gamma * fn_) } else { 0.0 };
            for j in 0..nf {
                let a = alpha[i * per + j];
                beta[(i * nf + j) * 2] = a * (1.0 + r) / 2.0;
                beta[(i * nf + j) * 2 + 1] = a * (1.0 - r) / 2.0;
            }
        }
        prop_assert!(beta.iter().all(|b| *b >= 0.0));
        let w = g.matrix() * DVector::from_column_slice(&alpha);
        let wgen = g.wrench_generators();
        prop_assert_eq!(wgen.ncols(), beta.len());
        let wb = &wgen * DVector::from_column_slice(&beta);
        prop_assert!((w - wb).amax() < 1e-12 * (1.0 + 1.0 / ws.rho()) * 10.0);
    }

    #[test]
    fn wrench_generator_cone_maps_into_torsion_box(
        (contacts, m, ws) in grasp(),
        gamma in 0.001..0.2f64,
        b in prop::collection::vec(prop_oneof![Just(0.0), 0.0..5.0f64], 104),
    ) {
        let m = ContactModel::new(m.mu(), m.facets(), gamma).unwrap()
            .with_fit(m.fit()).with_normal_generator(m.has_normal_generator());
        let g = GraspMap::new(&contacts, m, ws).unwrap();
        let wgen = g.wrench_generators();
        let per = m.columns_per_contact();
        let nf = m.force_generators_per_contact();
        let beta = &b[..wgen.ncols()];
        let mut alpha = vec![0.0; g.ncols()];
        for i in 0..contacts.len() {
            let mut tau = 0.0;
            for j in 0..nf {
                let (bp, bm) = (beta[(i * nf + j) * 2], beta[(i * nf + j) * 2 + 1]);
                alpha[i * per + j] = bp + bm;
                tau += gamma * (bp - bm);
            }
            alpha[g.column_index(i, Column::Torsion).unwrap()] = tau;
            prop_assert!(tau.abs() <= gamma * g.normal_force(&alpha, i) + 1e-15);
        }
        let w = g.matrix() * DVector::from_column_slice(&alpha);
        let wb = &wgen * DVector::from_column_slice(beta);
        prop_assert!((w - wb).amax() < 1e-12 * (1.0 + 1.0 / ws.rho()) * 10.0);
    }

    #[test]
    fn without_torsion_wrench_generators_are_g((contacts, m, ws) in grasp()) {
        let m = ContactModel::new(m.mu(), m.facets(), 0.0).unwrap()
            .with_fit(m.fit()).with_normal_generator(m.has_normal_generator());
        let g = GraspMap::new(&contacts, m, ws).unwrap();
        let wgen: DMatrix<f64> = g.wrench_generators();
        prop_assert_eq!(&wgen, g.matrix());
    }
}

#[test]
fn wrench_generators_concrete_antipodal() {
    let m = ContactModel::new(0.5, 4, 0.1).unwrap();
    let ws = WrenchSpace::new(Point3::origin(), 0.02).unwrap();
    let g = GraspMap::new(&antipodal(), m, ws).unwrap();
    let wgen = g.wrench_generators();
    assert_eq!(wgen.shape(), (6, 16));
    // Contact 0 edge 0 = (-1, 0, 0.5); torque (0, -0.5, 0) plus +-0.1 * (-x) / 0.02 = -+5 about x.
    let plus = Vector6::new(-1.0, 0.0, 0.5, -5.0, -0.5, 0.0);
    let minus = Vector6::new(-1.0, 0.0, 0.5, 5.0, -0.5, 0.0);
    assert!((wgen.column(0) - plus).norm() < 1e-14);
    assert!((wgen.column(1) - minus).norm() < 1e-14);
}

fn hard_antipodal_map() -> GraspMap {
    let ws = WrenchSpace::unscaled(Point3::origin()).unwrap();
    GraspMap::new(&antipodal(), ContactModel::new(0.5, 8, 0.1).unwrap(), ws).unwrap()
}

#[test]
#[should_panic(expected = "one coefficient per grasp-map column")]
fn contact_force_rejects_short_alpha() {
    // Used to sum only the generators that had coefficients, silently.
    let g = hard_antipodal_map();
    g.contact_force_O(&[1.0; 12], 1);
}

#[test]
#[should_panic(expected = "out of range")]
fn torsion_rejects_missing_contact() {
    // Used to return 0 N m for a contact that does not exist.
    let g = hard_antipodal_map();
    g.torsion(&[0.0; 18], 2);
}

#[test]
#[should_panic(expected = "one coefficient per grasp-map column")]
fn normal_force_rejects_long_alpha() {
    let g = hard_antipodal_map();
    g.normal_force(&[0.0; 27], 2);
}
