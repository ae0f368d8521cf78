//! Candidates across the score range on a generated pawn.

use grasp_planner::{
    CandidatePool, CollisionCheck, PlanConfig, PlanError, PointSource, robust_force_closure,
    spread_candidates, spread_pool,
};
use gripper_collision::{ContactPair, roll_angles};
use mesh_sampling::{MeshSurface, RepairOptions, shapes};
use nalgebra::Vector3;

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

/// A 2.4 cm square post 6 cm tall inside a square well of 8 mm walls 15 cm tall, 1 cm from
/// the post: the post is the only thing the narrow fingers span (the walls are 8 mm thick and
/// 6 cm across outside, past even the open fingers' 5.17 cm), and no finger fits beside it.
fn post_in_a_well() -> MeshSurface {
    let part =
        |size: Vector3<f64>, centre: Vector3<f64>| shapes::cuboid(size).unwrap().translated(centre);
    let mut raw = part(
        Vector3::new(0.024, 0.024, 0.06),
        Vector3::new(0.0, 0.0, 0.03),
    );
    let (inner, wall, h) = (0.022, 0.008, 0.15);
    for s in [-1.0, 1.0] {
        raw.append(part(
            Vector3::new(2.0 * (inner + wall), wall, h),
            Vector3::new(0.0, s * (inner + wall / 2.0), h / 2.0),
        ));
        raw.append(part(
            Vector3::new(wall, 2.0 * inner, h),
            Vector3::new(s * (inner + wall / 2.0), 0.0, h / 2.0),
        ));
    }
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

#[test]
fn the_refused_pool_holds_what_the_collision_check_refuses_posed_from_above() {
    let mesh = post_in_a_well();
    let cfg = PlanConfig {
        pairs: 200,
        max_rounds: 2,
        ..PlanConfig::physical()
    };
    assert!(
        spread_pool(&mesh, &cfg, 10, CandidatePool::Executable)
            .unwrap()
            .is_empty()
    );
    let refused = spread_pool(&mesh, &cfg, 10, CandidatePool::Refused).unwrap();
    assert_eq!(refused.len(), 10);
    for g in &refused {
        assert!(g.rolls.is_empty());
        // On the post, across its 2.4 cm.
        for c in &g.candidate.contacts {
            assert!(
                c.p_OS.x.abs() <= 0.0121 && c.p_OS.y.abs() <= 0.0121,
                "{:?}",
                c.p_OS
            );
            assert!(c.p_OS.z <= 0.0601);
        }
        assert!(
            (g.candidate.width - 0.024).abs() < 2e-3,
            "{}",
            g.candidate.width
        );
        // Posed at the roll of the 100 whose approach points most nearly down.
        let pair =
            ContactPair::new(g.candidate.contacts[0].p_OS, g.candidate.contacts[1].p_OS).unwrap();
        let down = |X: &nalgebra::Isometry3<f64>| (X.rotation * Vector3::z()).z;
        let lowest = roll_angles(cfg.orientations)
            .map(|t| down(&pair.frame_O(t, &Vector3::z_axis())))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(down(&g.X_OG), lowest);
        assert!(lowest < -0.9, "{lowest}");
        assert_eq!(
            g.X_OG,
            pair.frame_O(g.theta, &Vector3::z_axis()),
            "roll {}",
            g.roll_index
        );
    }
    for pair in refused.windows(2) {
        assert!(pair[0].score >= pair[1].score);
    }
    assert_eq!(CandidatePool::Refused.name(), "refused");
    assert_eq!(CandidatePool::Executable.name(), "executable");
    // The check it replaces in the physical profile refuses them too.
    let swept = PlanConfig {
        collision: CollisionCheck::Swept,
        ..cfg.clone()
    };
    assert!(
        spread_pool(&mesh, &swept, 10, CandidatePool::Executable)
            .unwrap()
            .is_empty()
    );
}
