//! Metrics judged by physics trials on a generated box (feature `sim`).
#![cfg(feature = "sim")]

use grasp_planner::{
    JudgeConfig, JudgeError, PFC_NAME, PlanConfig, PlanError, PointSource, judge,
    robust_force_closure,
};
use grasp_sim::Protocol;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::Vector3;

#[test]
fn judge_scores_simulates_and_ranks_every_metric() {
    // A 3.5 x 3.5 x 6 cm box standing on the table (z = 0 at its bottom).
    let mut raw = shapes::cuboid(Vector3::new(0.035, 0.035, 0.06)).unwrap();
    for p in raw.positions.iter_mut() {
        p.z += 0.03;
    }
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let cfg = PlanConfig {
        points: PointSource::Surface,
        pairs: 200,
        ..PlanConfig::course(robust_force_closure())
    };
    let jc = JudgeConfig {
        candidates: 6,
        pfc_samples: 40,
        protocol: Protocol {
            trials: 3,
            half_step_rerun: false,
            ..Protocol::default()
        },
        ..JudgeConfig::default()
    };
    let j = judge(&mesh, &cfg, &jc).unwrap();
    let n = grasp_metrics::Metric::NAMES.len() + 1;
    assert_eq!(j.metrics.len(), n);
    assert_eq!(j.metrics.last(), Some(&PFC_NAME));
    assert!(!j.candidates.is_empty() && j.candidates.len() <= 6);
    assert_eq!(j.verdicts.len(), n);
    let rates: Vec<f64> = j
        .candidates
        .iter()
        .map(|c| c.simulated.success_rate().unwrap())
        .collect();
    for c in &j.candidates {
        assert_eq!(c.scores.len(), n);
        assert_eq!(c.simulated.trials, 3);
        let p = c.scores[n - 1].unwrap();
        assert!((0.0..=1.0).contains(&p), "{p}");
    }
    // The verdict's top-k mean is the mean rate of the metric's best candidates.
    let k = n - 1;
    let mut order: Vec<usize> = (0..j.candidates.len()).collect();
    order.sort_by(|&a, &b| {
        let (x, y) = (j.candidates[a].scores[k], j.candidates[b].scores[k]);
        y.unwrap().total_cmp(&x.unwrap()).then(a.cmp(&b))
    });
    let top: Vec<f64> = order.iter().take(jc.top_k).map(|&i| rates[i]).collect();
    let mean = top.iter().sum::<f64>() / top.len() as f64;
    assert!((j.verdicts[k].top_k_success.unwrap() - mean).abs() < 1e-12);
    // A box is convex: its decomposition is faithful, so Auto keeps it.
    assert_eq!(j.collider.0, grasp_sim::ColliderKind::Decomposition);
    // Seeded: the same run again gives the same outcomes.
    let again = judge(&mesh, &cfg, &jc).unwrap();
    let again_rates: Vec<f64> = again
        .candidates
        .iter()
        .map(|c| c.simulated.success_rate().unwrap())
        .collect();
    assert_eq!(again_rates, rates);
    let bad = JudgeConfig {
        pfc_samples: 0,
        ..jc
    };
    assert!(matches!(
        judge(&mesh, &cfg, &bad),
        Err(JudgeError::Plan(PlanError::Invalid {
            field: "judge.pfc_samples",
            ..
        }))
    ));
}
