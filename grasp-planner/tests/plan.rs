//! The planner on generated meshes: the reach hook, the table clearance, determinism.

use grasp_planner::*;
use mesh_sampling::MeshSurface;
use mesh_sampling::{RepairOptions, shapes};
use nalgebra::Isometry3;
use nalgebra::Vector3;

fn cylinder() -> MeshSurface {
    let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

fn cfg() -> PlanConfig {
    PlanConfig {
        points: PointSource::Surface,
        ..PlanConfig::course(robust_force_closure())
    }
}

fn approach_O(X_OG: &Isometry3<f64>) -> Vector3<f64> {
    X_OG.rotation * Vector3::z()
}

/// Accepts grasp frames approaching within ~26 degrees of straight down (O's -z); offers
/// only the rolls approaching from above, steepest first.
struct FromAbove;

impl RollFilter for FromAbove {
    fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize> {
        let mut v: Vec<usize> = (0..frames_O.len())
            .filter(|&i| approach_O(&frames_O[i]).z < -0.5)
            .collect();
        v.sort_by(|&a, &b| {
            approach_O(&frames_O[a])
                .z
                .total_cmp(&approach_O(&frames_O[b]).z)
        });
        v
    }
    fn accept(&self, X_OG: &Isometry3<f64>) -> bool {
        approach_O(X_OG).z < -0.9
    }
}

struct Nothing;

impl RollFilter for Nothing {
    fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize> {
        (0..frames_O.len()).collect()
    }
    fn accept(&self, _: &Isometry3<f64>) -> bool {
        false
    }
}

#[test]
fn without_a_filter_plan_with_is_the_course_plan() {
    let mesh = cylinder();
    let a = plan(&mesh, &cfg(), &NoProgress).unwrap();
    let b = plan_with(&mesh, &cfg(), &NoProgress, None).unwrap();
    assert_eq!(a.grasps.len(), 5);
    let frames = |r: &PlanResult| r.grasps.iter().map(|g| g.X_OG).collect::<Vec<_>>();
    assert_eq!(frames(&a), frames(&b));
    assert_eq!(b.counts.reach_checked, 0);
    assert_eq!(b.counts.reach_rejected + b.counts.reach_unchecked, 0);
}

#[test]
fn a_reach_filter_decides_feasibility_and_the_roll() {
    let mesh = cylinder();
    let course = plan(&mesh, &cfg(), &NoProgress).unwrap();
    // The course's first feasible rolls are not all from above.
    assert!(course.grasps.iter().any(|g| approach_O(&g.X_OG).z > -0.9));
    let filter = FromAbove;
    let r = plan_with(&mesh, &cfg(), &NoProgress, Some(&Reach::new(&filter))).unwrap();
    assert_eq!(r.grasps.len(), 5);
    for g in &r.grasps {
        assert!(approach_O(&g.X_OG).z < -0.9, "{}", g.X_OG);
        let n = cfg().orientations as f64;
        assert!((g.theta - std::f64::consts::TAU * g.roll_index as f64 / n).abs() < 1e-12);
    }
    assert!(r.counts.reach_checked >= 5);
    // Same seed, same grasps.
    let again = plan_with(&mesh, &cfg(), &NoProgress, Some(&Reach::new(&filter))).unwrap();
    let frames = |r: &PlanResult| r.grasps.iter().map(|g| g.X_OG).collect::<Vec<_>>();
    assert_eq!(frames(&r), frames(&again));
}

#[test]
fn the_reach_budget_is_a_hard_limit_and_bad_options_are_refused() {
    let mesh = cylinder();
    let filter = Nothing;
    let reach = Reach {
        max_grasps: 3,
        ..Reach::new(&filter)
    };
    let r = plan_with(&mesh, &cfg(), &NoProgress, Some(&reach)).unwrap();
    assert!(r.grasps.is_empty());
    assert_eq!(r.counts.reach_checked, 3);
    assert_eq!(r.counts.reach_rejected, 3);
    assert!(r.counts.reach_unchecked > 0);
    assert!(r.warnings.iter().any(|w| w.contains("budget of 3 grasps")));
    let bad = Reach {
        max_rolls: 0,
        ..Reach::new(&filter)
    };
    let e = plan_with(&mesh, &cfg(), &NoProgress, Some(&bad)).unwrap_err();
    assert!(
        matches!(e, PlanError::Invalid { field: "reach", .. }),
        "{e}"
    );
    assert!(e.to_string().contains("max_rolls >= 1"), "{e}");
}

#[test]
fn the_table_clearance_rejects_grasps_that_skim_the_table() {
    // With no height filter and no clearance, some grasp comes lowest; a clearance 5 mm
    // above it must keep every finger, and so every contact on a finger's pad (less its
    // 1 mm depth), that far above the table.
    let mesh = cylinder();
    let table = mesh.lowest_z();
    let lowest = |r: &PlanResult| {
        r.grasps
            .iter()
            .flat_map(|g| g.candidate.contacts.iter().map(|c| c.p_OS.z))
            .fold(f64::INFINITY, f64::min)
    };
    let low = PlanConfig {
        min_height: 0.0,
        ..cfg()
    };
    let skim = plan(&mesh, &low, &NoProgress).unwrap();
    assert!(!skim.grasps.is_empty());
    let clearance = lowest(&skim) - table + 0.005;
    let cleared = plan(
        &mesh,
        &PlanConfig {
            table_clearance: clearance,
            ..low.clone()
        },
        &NoProgress,
    )
    .unwrap();
    assert!(!cleared.grasps.is_empty());
    assert!(
        lowest(&cleared) >= table + clearance - 0.001 - 1e-9,
        "lowest contact {} with the table at {table} and clearance {clearance}",
        lowest(&cleared)
    );
    let bad = PlanConfig {
        table_clearance: f64::NAN,
        ..cfg()
    };
    let e = plan(&mesh, &bad, &NoProgress).unwrap_err();
    assert_eq!(e.field(), Some("table_clearance"));
    assert!(
        e.to_string().contains("table_clearance must be finite"),
        "{e}"
    );
}

#[test]
fn a_reach_checked_grasp_is_the_frame_its_collision_check_passed() {
    // A 1.6 cm tall block: from above, the physical profile's pads (centred 1.5 cm behind the
    // fingertips) would put the fingertips into the table, so the approach check backs the
    // gripper off along its approach; the frame the robot is given must be that one.
    let raw = shapes::cuboid(Vector3::new(0.06, 0.025, 0.016)).unwrap();
    let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
    let cfg = PlanConfig {
        placement: Placement::AsModelled,
        ..PlanConfig::physical()
    };
    // From above, where the table is in the fingers' way.
    let r = plan_with(&mesh, &cfg, &NoProgress, Some(&Reach::new(&FromAbove))).unwrap();
    assert!(!r.grasps.is_empty(), "{:?}", r.counts);
    let mut backed_off = 0;
    for g in &r.grasps {
        let free = g
            .rolls
            .iter()
            .find(|roll| roll.index == g.roll_index)
            .expect("the chosen roll is one of the grasp's collision-free rolls");
        assert!(
            (free.X_OG.to_homogeneous() - g.X_OG.to_homogeneous()).norm() < 1e-12,
            "reach-checked {} vs collision-checked {}",
            g.X_OG,
            free.X_OG
        );
        let midpoint =
            nalgebra::center(&g.candidate.contacts[0].p_OS, &g.candidate.contacts[1].p_OS);
        if (g.X_OG.translation.vector - midpoint.coords).norm() > 1e-6 {
            backed_off += 1;
        }
    }
    assert!(backed_off > 0, "no grasp was backed off from the table");
}
