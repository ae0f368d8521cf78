//! Exact epsilon against qhull (scipy.spatial.ConvexHull) golden data from
//! `scripts/grasp_metrics_golden.py`: 233 grasps on procedural shapes, inputs and answers
//! committed in `tests/data/epsilon_golden.txt`.

use friction_cone::{Contact, ContactModel, WrenchSpace};
use grasp_metrics::{ContactGrasp, EpsilonStatus, epsilon_l1};
use nalgebra::{Point3, Vector3, Vector6};

struct Row {
    shape: String,
    grasp: ContactGrasp,
    eps: f64,
    vertices: usize,
    normal: Vector6<f64>,
    unique: bool,
}

fn rows() -> Vec<Row> {
    let text = include_str!("data/epsilon_golden.txt");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|line| {
            let f: Vec<&str> = line.split_whitespace().collect();
            let num = |i: usize| -> f64 { f[i].parse().unwrap() };
            let (mu, k, gamma, rho) = (num(1), f[2].parse().unwrap(), num(3), num(4));
            let c = Point3::new(num(5), num(6), num(7));
            let n: usize = f[8].parse().unwrap();
            let contacts: Vec<Contact> = (0..n)
                .map(|i| {
                    let b = 9 + 6 * i;
                    Contact::new(
                        Point3::new(num(b), num(b + 1), num(b + 2)),
                        Vector3::new(num(b + 3), num(b + 4), num(b + 5)),
                    )
                    .unwrap()
                })
                .collect();
            let b = 9 + 6 * n;
            let model = ContactModel::new(mu, k, gamma).unwrap();
            let grasp =
                ContactGrasp::new(&contacts, model, WrenchSpace::new(c, rho).unwrap()).unwrap();
            Row {
                shape: f[0].to_owned(),
                grasp,
                eps: num(b),
                vertices: f[b + 1].parse().unwrap(),
                normal: Vector6::from_fn(|i, _| num(b + 3 + i)),
                unique: f[b + 9] == "1",
            }
        })
        .collect()
}

#[test]
fn exact_epsilon_matches_qhull_to_1e9_relative() {
    let rows = rows();
    assert!(rows.len() >= 200, "{} golden grasps", rows.len());
    let (mut closure, mut outside, mut normals) = (0, 0, 0);
    for (i, r) in rows.iter().enumerate() {
        let e = epsilon_l1(&r.grasp).unwrap();
        let scale = r
            .grasp
            .wrench_generators()
            .unwrap()
            .iter()
            .fold(0.0f64, |m, g| m.max(g.norm()));
        // qhull's min offset is ours (signed): both sides of zero, 1e-9 relative (absolute
        // 1e-12 of the point scale at the boundary).
        let tol = 1e-9 * r.eps.abs().max(1e-3 * scale);
        assert!(
            (e.signed_distance - r.eps).abs() <= tol,
            "grasp {i} ({}): ours {} vs qhull {} (diff {:e})",
            r.shape,
            e.signed_distance,
            r.eps,
            e.signed_distance - r.eps
        );
        if r.eps > 1e-9 * scale {
            closure += 1;
            assert_eq!(e.status, EpsilonStatus::ForceClosure, "grasp {i}");
            assert!((e.epsilon - r.eps).abs() <= 1e-9 * r.eps, "grasp {i}");
            if r.unique {
                normals += 1;
                let n = e.worst_direction.unwrap();
                assert!(
                    (n - r.normal).norm() < 1e-7,
                    "grasp {i}: normal {n} vs {}",
                    r.normal
                );
            }
        } else if r.eps < -1e-9 * scale {
            outside += 1;
            assert_eq!(e.status, EpsilonStatus::NotForceClosure, "grasp {i}");
            assert_eq!(e.epsilon, 0.0);
        }
        // The same vertices as qhull (boundary points that are not extreme are not vertices).
        assert!(!e.joggled, "grasp {i} needed the joggled rebuild");
        {
            assert_eq!(e.vertices, r.vertices, "grasp {i}: vertex count");
        }
    }
    assert!(
        closure >= 100 && outside >= 50,
        "{closure} in closure, {outside} outside"
    );
    assert!(normals >= 50, "{normals} unique worst directions compared");
}
