//! The physical profile ([`PlanConfig::physical`]): antipodal candidates, pads centred on the
//! contacts, widths with clearance, ranked by the probability of force closure.

#![allow(non_snake_case)]

use grasp_planner::{
    CLOSING_MARGIN, HoldModel, NoProgress, OPENING_CLEARANCE, PAD_CENTRE_DEPTH, PlanConfig,
    PlanError, Ranking, close_jaws, hold, pfc, pfc_reaching, plan,
};
use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RepairOptions, shapes};

fn pawn() -> MeshSurface {
    MeshSurface::from_raw(shapes::pawn(0.06, 48).unwrap(), &RepairOptions::default()).unwrap()
}

fn quick() -> PlanConfig {
    PlanConfig {
        pairs: 120,
        ..PlanConfig::physical()
    }
}

#[test]
fn the_profile_follows_the_fingers() {
    let cfg = PlanConfig::physical();
    let baxter = ParallelGripper::baxter();
    let p = cfg.gripper.params();
    assert_eq!(p.contact_depth, PAD_CENTRE_DEPTH);
    assert_eq!(cfg.min_width, baxter.params().opening_min + CLOSING_MARGIN);
    assert_eq!(cfg.max_width, baxter.open_width() - 2.0 * OPENING_CLEARANCE);
    // Opening the jaws is the gripper's, not the profile's: it still opens fully.
    assert_eq!(cfg.gripper.open_width(), baxter.open_width());
    // The fingertips reach 1.5 cm past the contacts, or as little as the rounded tip's 3.5 mm
    // where the approach check backs them off from the table: from above a contact needs
    // 3.5 mm of height (level, half a finger's width: 5 mm), plus the 5 mm table clearance.
    assert!(
        (cfg.min_height - 0.0085).abs() < 1e-15,
        "{}",
        cfg.min_height
    );
    assert_eq!(grasp_planner::PAD_TIP_REACH, 0.0035);
    // Fingers whose stroke leaves nothing between the margins are refused, not clamped.
    let short = ParallelGripper::new(gripper_collision::GripperParams {
        stroke: 0.012,
        opening_max: baxter.params().opening_min + 0.012,
        ..*baxter.params()
    })
    .unwrap();
    assert!(matches!(
        PlanConfig::physical_with(short),
        Err(PlanError::Gripper { .. })
    ));
}

#[test]
fn physical_plans_rank_by_pfc_and_every_grasp_holds_nominally() {
    let mesh = pawn();
    let cfg = quick();
    let Ranking::Pfc(r) = cfg.ranking else {
        panic!("the physical profile ranks by pfc")
    };
    let result = plan(&mesh, &cfg, &NoProgress).unwrap();
    assert_eq!(result.grasps.len(), 5, "{:?}", result.counts);
    let hold_model = HoldModel::new(mesh.mass_properties().p_OC);
    let object =
        gripper_collision::ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles())
            .unwrap();
    let checks = grasp_planner::checks(&object, &cfg, mesh.lowest_z()).unwrap();
    for pair in result.grasps.windows(2) {
        assert!(pair[0].score >= pair[1].score);
    }
    for g in &result.grasps {
        // The score is the pfc of the returned pose with its approach checked, recomputed here
        // with the same seed; the jaws alone hold at least as often.
        let seed = grasp_planner::sub_seed(cfg.seed, 3);
        let again = pfc_reaching(
            &mesh,
            &g.X_OG,
            &cfg.gripper,
            &checks,
            &hold_model,
            &r.noise,
            r.samples,
            seed,
        )
        .unwrap();
        assert_eq!(again.probability(), g.score);
        let jaws = pfc(
            &mesh,
            &g.X_OG,
            &cfg.gripper,
            &hold_model,
            &r.noise,
            r.samples,
            seed,
        );
        assert!(jaws.unwrap().probability() >= g.score);
        // The best grasps of a 6 cm pawn hold without noise, and the jaws close where the
        // candidate's contacts are: the pads' centres on them, the width theirs.
        assert!(
            hold(&mesh, &g.X_OG, &cfg.gripper, &hold_model)
                .unwrap()
                .is_ok()
        );
        let (contacts, width) = close_jaws(&mesh, &g.X_OG, &cfg.gripper)
            .unwrap()
            .closed()
            .unwrap();
        assert!(
            (width - g.candidate.width).abs() < 1e-6,
            "{width} vs {}",
            g.candidate.width
        );
        let near = |p: &nalgebra::Point3<f64>| {
            g.candidate
                .contacts
                .iter()
                .map(|c| (c.p_OS - p).norm())
                .fold(f64::INFINITY, f64::min)
        };
        assert!(near(&contacts[0].p_OC) < 1e-6 && near(&contacts[1].p_OC) < 1e-6);
        assert!(g.candidate.width >= cfg.min_width && g.candidate.width <= cfg.max_width);
    }
    // A 6 cm pawn is small and round: 3 mm of pose error tilts the normals of its 1 cm head
    // by up to 17 degrees, so even its best grip keeps closure in about two of three
    // perturbations (0.68 when written).
    assert!(result.grasps[0].score >= 0.5, "{}", result.grasps[0].score);
    // Same seed, same plan.
    let again = plan(&mesh, &cfg, &NoProgress).unwrap();
    assert_eq!(again.grasps[0].X_OG, result.grasps[0].X_OG);
    assert_eq!(again.counts.scored, result.counts.scored);
    assert_eq!(again.grasps[4].score, result.grasps[4].score);
}

#[test]
fn a_box_the_fingers_fit_gets_grasps_that_survive_every_perturbation() {
    // 3 x 3 x 8 cm: flat faces 2.2 cm inside the open fingers, so neither 3 mm of position
    // error nor 2 degrees of tilt takes a pad off a face or the line out of the cones.
    let raw = shapes::cuboid(nalgebra::Vector3::new(0.03, 0.03, 0.08)).unwrap();
    let bar = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let result = plan(&bar, &quick(), &NoProgress).unwrap();
    assert_eq!(result.grasps.len(), 5);
    for g in &result.grasps {
        assert!(g.score >= 0.95, "{}", g.score);
        // Across the bar, the contact line at most atan(0.5) - 5 degrees off its normal.
        let tilt = 0.5f64.atan() - grasp_planner::ANTIPODAL_MARGIN;
        let w = g.candidate.width;
        assert!(w >= 0.03 - 1e-9 && w <= 0.03 / tilt.cos(), "{w}");
    }
}

#[test]
fn the_profile_refuses_bad_ranking_parameters() {
    let mesh = pawn();
    let mut cfg = quick();
    let Ranking::Pfc(mut r) = cfg.ranking else {
        unreachable!()
    };
    r.samples = 0;
    cfg.ranking = Ranking::Pfc(r);
    assert!(matches!(
        plan(&mesh, &cfg, &NoProgress),
        Err(PlanError::Invalid {
            field: "ranking.samples",
            ..
        })
    ));
    r.samples = 10;
    r.noise.translation_m = f64::NAN;
    cfg.ranking = Ranking::Pfc(r);
    assert!(matches!(
        plan(&mesh, &cfg, &NoProgress),
        Err(PlanError::Invalid {
            field: "noise.translation_m",
            ..
        })
    ));
    let wide_margin = PlanConfig {
        antipodal_margin_rad: 0.5f64.atan(),
        ..quick()
    };
    assert!(matches!(
        plan(&mesh, &wide_margin, &NoProgress),
        Err(PlanError::Invalid {
            field: "antipodal_margin_rad",
            ..
        })
    ));
}
