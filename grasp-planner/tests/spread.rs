//! Candidates across the score range on a generated pawn.

use grasp_planner::{PlanConfig, PlanError, PointSource, robust_force_closure, spread_candidates};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};

#[test]
fn spread_candidates_cover_the_ranking_and_are_executable_and_seeded() {
    let mesh =
        MeshSurface::from_raw(shapes::pawn(0.06, 48).unwrap(), &RepairOptions::default()).unwrap();
    let cfg = PlanConfig {
        points: PointSource::Surface,
        pairs: 300,
        ..PlanConfig::course(robust_force_closure())
    };
    let spread = spread_candidates(&mesh, &cfg, 12).unwrap();
    assert!(spread.len() >= 8, "{} candidates", spread.len());
    // Best first, and reaching well down the ranking (the top grasps of a plan are all
    // within a few per cent of each other).
    for pair in spread.windows(2) {
        assert!(pair[0].score >= pair[1].score);
    }
    assert!(spread[0].normalized_score <= 1.0 && spread[0].normalized_score > 0.5);
    let last = spread.last().unwrap();
    assert!(last.normalized_score < 0.5, "{}", last.normalized_score);
    for g in &spread {
        assert!(
            g.rolls
                .iter()
                .any(|r| r.index == g.roll_index && r.X_OG == g.X_OG)
        );
        assert!(g.candidate.width >= cfg.min_width && g.candidate.width <= cfg.max_width);
    }
    let again = spread_candidates(&mesh, &cfg, 12).unwrap();
    assert_eq!(
        again.iter().map(|g| g.X_OG).collect::<Vec<_>>(),
        spread.iter().map(|g| g.X_OG).collect::<Vec<_>>()
    );
    assert!(matches!(
        spread_candidates(&mesh, &cfg, 0),
        Err(PlanError::Invalid {
            field: "candidates",
            ..
        })
    ));
}
