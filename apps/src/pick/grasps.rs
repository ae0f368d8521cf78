//! Grasps to execute: the planner's `X_OG` with the width the gripper should close to, and
//! the robot-aware planning `pick` uses by default ([`plan_for_pick`], [`ReachCheck`]).

use baxter_driver::{Robot, SimBaxter, SimConfig};
use nalgebra::{DVector, Isometry3, Unit, Vector3};
use serde::Deserialize;

use super::error::PickError;
use super::motion::MotionPlanner;
use super::pose::{MatrixJson, rigid_from_row_major};
use super::run::{ArmScene, PickSetup};
use super::sequence::SequenceParams;
use mesh_sampling::MeshSurface;

use crate::cli::choices::plan_error_message;
use crate::error::AppError;
use grasp_planner::{NoProgress, PlanConfig, PlanResult, Reach, RollFilter, plan, plan_with};

/// One grasp, in the object frame O.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspSpec {
    /// Pose of the grasp frame G in O.
    pub X_OG: Isometry3<f64>,
    /// Contact distance (m), which the closed gripper should report; `None` skips the width check.
    pub width: Option<f64>,
    /// The planner's score, if known.
    pub score: Option<f64>,
    /// The same contacts at the other collision-free roll angles (`X_OG` each), nearest roll
    /// first: tried in turn when the arm cannot execute `X_OG` (unreachable pre-grasp, the hand
    /// meeting the table), before the grasp is rejected.
    pub other_rolls: Vec<Isometry3<f64>>,
}

/// The grasps of a planning run, best first, each with its other collision-free rolls (the
/// planner's own check, so every alternative passed the same test as `X_OG`).
pub fn from_plan(result: &PlanResult, cfg: &PlanConfig) -> Vec<GraspSpec> {
    result
        .grasps
        .iter()
        .map(|g| GraspSpec {
            X_OG: g.X_OG,
            width: Some(g.candidate.width),
            score: Some(g.score),
            other_rolls: g
                .other_rolls(cfg.orientations)
                .into_iter()
                .map(|r| r.X_OG)
                .collect(),
        })
        .collect()
}

/// The pick's reach check: a collision-free roll is feasible for picking only when the arm's
/// whole sequence plans for it ([`MotionPlanner::plan_grasp`]: IK within the joint limits for
/// every waypoint, complete collision-free Cartesian segments, the arm clear of the table), the
/// same planning the executor runs. Rolls are tried by how well their approach (G's z in base)
/// matches [`ReachCheck::preferred_approach_B`], and rolls more than 90 degrees from it
/// (approaches pointing back at the robot, or up) are not tried at all.
#[derive(Debug, Clone)]
pub struct ReachCheck<'a> {
    /// The arm's motion planner (the executor's scene: table and the other arm).
    pub planner: &'a MotionPlanner<'a>,
    /// The overhead configuration every attempt starts from (rad).
    pub q_overhead: DVector<f64>,
    /// The object's pose in base.
    pub X_BO: Isometry3<f64>,
    /// The sequence to plan.
    pub sequence: SequenceParams,
}

impl ReachCheck<'_> {
    /// The approach the arm reaches best (base): from above, tilted outward (away from the
    /// robot's base, horizontally towards the object) by atan(0.5) ~ 27 degrees.
    pub fn preferred_approach_B(&self) -> Unit<Vector3<f64>> {
        let p = self.X_BO.translation.vector;
        let out = Vector3::new(p.x, p.y, 0.0);
        let out = if out.norm() > 1e-9 {
            out.normalize()
        } else {
            Vector3::x()
        };
        Unit::new_normalize(out * 0.5 - Vector3::z())
    }

    /// The approach direction (G's z, base) of the executed gripper pose for `X_OG`.
    pub fn approach_B(&self, X_OG: &Isometry3<f64>) -> Vector3<f64> {
        self.sequence.gripper_pose(&self.X_BO, X_OG).rotation * Vector3::z()
    }
}

impl RollFilter for ReachCheck<'_> {
    fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize> {
        let u = self.preferred_approach_B();
        let mut by_fit: Vec<(f64, usize)> = frames_O
            .iter()
            .enumerate()
            .map(|(i, X)| (self.approach_B(X).dot(&u), i))
            .filter(|(c, _)| *c > 0.0)
            .collect();
        by_fit.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        by_fit.into_iter().map(|(_, i)| i).collect()
    }

    fn accept(&self, X_OG: &Isometry3<f64>) -> bool {
        let X_BG = self.sequence.gripper_pose(&self.X_BO, X_OG);
        self.planner
            .plan_grasp(&self.q_overhead, &self.X_BO, &X_BG, &self.sequence)
            .is_ok()
    }
}

/// Grasps planned on the fly for `pick`.
#[derive(Debug, Clone)]
pub struct PickPlan {
    /// The planning run whose grasps are returned.
    pub result: PlanResult,
    /// Its grasps, best first, each with its other collision-free rolls.
    pub grasps: Vec<GraspSpec>,
    /// What the reach check did (`None` without it), for the report.
    pub reach_note: Option<String>,
}

/// Plans grasps for picking the object at `X_BO` with `setup`'s arm. With `reach_check`, the
/// planner's feasibility stage includes the arm ([`ReachCheck`] through
/// [`grasp_planner::plan_with`]), so the returned grasps are ones the arm can execute; when
/// none passes, the course's grasps are returned instead (the executor then says why each is
/// not executable, and the arm does not move). Without `reach_check` this is
/// [`grasp_planner::plan`]. `robot` supplies the other arm's configuration and the model; `None`
/// uses a fresh simulated Baxter (the `sim` backend's start state).
///
/// # Errors
/// [`AppError::BadInput`] for planner parameters the crates refuse or an unreachable overhead
/// pose, [`AppError::Failure`] when the robot cannot be read.
pub fn plan_for_pick(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    setup: &PickSetup,
    X_BO: &Isometry3<f64>,
    robot: Option<&mut dyn Robot>,
    reach_check: bool,
) -> Result<PickPlan, AppError> {
    let course = |note: Option<String>| -> Result<PickPlan, AppError> {
        let result =
            plan(mesh, cfg, &NoProgress).map_err(|e| AppError::BadInput(plan_error_message(&e)))?;
        let grasps = from_plan(&result, cfg);
        Ok(PickPlan {
            result,
            grasps,
            reach_note: note,
        })
    };
    if !reach_check {
        return course(None);
    }
    let mut sim = None;
    let robot: &mut dyn Robot = match robot {
        Some(r) => r,
        None => sim.insert(
            SimBaxter::new(SimConfig {
                table_top_z: setup.table_z,
                ..SimConfig::default()
            })
            .map_err(|e| AppError::Failure(format!("simulated robot: {e}")))?,
        ),
    };
    let scene = ArmScene::read(robot, setup).map_err(PickError::into_app)?;
    let planner = scene.planner(setup);
    let q_overhead = planner
        .overhead(setup.overhead_B)
        .map_err(|e| AppError::BadInput(e.to_string()))?;
    let filter = ReachCheck {
        planner: &planner,
        q_overhead,
        X_BO: *X_BO,
        sequence: setup.sequence,
    };
    let reach = Reach::new(&filter);
    let result = plan_with(mesh, cfg, &NoProgress, Some(&reach))
        .map_err(|e| AppError::BadInput(plan_error_message(&e)))?;
    let c = &result.counts;
    let note = format!(
        "reach check ({} arm): {} grasps checked, {} collide, {} unreachable, {} left unchecked",
        setup.arm.name(),
        c.reach_checked,
        c.collision_rejected,
        c.reach_rejected,
        c.reach_unchecked
    );
    if result.grasps.is_empty() {
        return course(Some(format!(
            "{note}; none reachable, so the course's grasps follow, each with why it is not executable"
        )));
    }
    let grasps = from_plan(&result, cfg);
    Ok(PickPlan {
        result,
        grasps,
        reach_note: Some(note),
    })
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct GraspEntry {
    X_OG: MatrixJson,
    width: Option<f64>,
    score: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum GraspsFile {
    /// The planner's output: `{"grasps": [...], ...}`.
    Plan { grasps: Vec<GraspEntry> },
    /// A bare list of grasps.
    List(Vec<GraspEntry>),
}

/// Parses grasps from the planner's JSON (`baxter-grasp plan --json`) or a bare list of
/// `{"X_OG": 4x4 or 16 numbers, "width": m, "score": s}`, in file order.
///
/// # Errors
/// A message naming the bad grasp and what was expected.
pub fn parse_grasps_json(text: &str) -> Result<Vec<GraspSpec>, String> {
    let file: GraspsFile = serde_json::from_str(text).map_err(|e| {
        format!("expected the planner's JSON ({{\"grasps\": [{{\"X_OG\": ..., \"width\": ...}}]}}) or a list of grasps: {e}")
    })?;
    let entries = match file {
        GraspsFile::Plan { grasps } | GraspsFile::List(grasps) => grasps,
    };
    if entries.is_empty() {
        return Err("contains no grasps; expected at least one".to_string());
    }
    entries
        .into_iter()
        .enumerate()
        .map(|(i, e)| {
            let m = e
                .X_OG
                .row_major()
                .map_err(|m| format!("grasp #{}: X_OG: {m}", i + 1))?;
            let X_OG =
                rigid_from_row_major(&m).map_err(|m| format!("grasp #{}: X_OG: {m}", i + 1))?;
            if let Some(w) = e.width
                && !(w.is_finite() && w >= 0.0)
            {
                return Err(format!(
                    "grasp #{}: width must be finite and >= 0 m, got {w}",
                    i + 1
                ));
            }
            Ok(GraspSpec {
                other_rolls: Vec::new(),
                X_OG,
                width: e.width,
                score: e.score,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::scene::table_obstacle;
    use super::*;
    use baxter_driver::collision::CollisionModel;
    use baxter_driver::{Arm, BaxterModel, NEUTRAL};
    use nalgebra::{Translation3, UnitQuaternion};

    /// A grasp frame 5 cm above O's origin whose approach (G's z) is O's z turned by
    /// `pitch` about O's y.
    fn frame(pitch: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.05),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch),
        )
    }

    #[test]
    fn the_reach_check_orders_by_approach_and_plans_the_sequence() {
        let model = BaxterModel::new().unwrap();
        let collision = CollisionModel::new(&model)
            .unwrap()
            .with_obstacle(table_obstacle(-0.2));
        let planner = MotionPlanner {
            arm: Arm::Left,
            chain: model.arm(Arm::Left),
            collision: &collision,
            q_other: NEUTRAL.to_vec(),
            options: Default::default(),
        };
        let q_overhead = planner
            .overhead(super::super::motion::default_overhead(Arm::Left))
            .unwrap();
        let check = ReachCheck {
            planner: &planner,
            q_overhead,
            X_BO: Isometry3::translation(0.7, 0.3, -0.2),
            sequence: SequenceParams::default(),
        };
        let u = check.preferred_approach_B();
        assert!(u.z < -0.85 && u.x > 0.35 && u.y > 0.15, "{u:?}");
        let pi = std::f64::consts::PI;
        // 0: up (away from the table), 1: down, 2: back at the robot (-x), 3: outward (+x).
        let frames = [frame(0.0), frame(pi), frame(-pi / 2.0), frame(pi / 2.0)];
        assert_eq!(check.order(&frames), vec![1, 3]);
        assert!((check.approach_B(&frames[2]) - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
        // From above plans; reaching back at the robot from beyond the object does not.
        assert!(check.accept(&frames[1]));
        assert!(!check.accept(&frames[2]));
    }

    #[test]
    fn reads_plan_output_and_bare_lists() {
        let plan = r#"{"params": {"seed": 0}, "grasps": [
            {"contacts": [[0,0,0],[0,0.02,0]], "width": 0.02, "score": 0.9,
             "X_OG": [[-1,0,0,0],[0,1,0,0.01],[0,0,-1,0.05],[0,0,0,1]]}]}"#;
        let g = parse_grasps_json(plan).unwrap();
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].width, Some(0.02));
        assert_eq!(g[0].score, Some(0.9));
        assert!((g[0].X_OG.translation.z - 0.05).abs() < 1e-15);
        let list = r#"[{"X_OG": [1,0,0,0, 0,1,0,0, 0,0,1,0.1, 0,0,0,1]}]"#;
        let g = parse_grasps_json(list).unwrap();
        assert_eq!(g[0].width, None);
    }

    #[test]
    fn bad_grasps_are_named() {
        let e = parse_grasps_json(r#"{"grasps": []}"#).unwrap_err();
        assert!(e.contains("no grasps"), "{e}");
        let e = parse_grasps_json(
            r#"[{"X_OG": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, {"X_OG": [1,2,3]}]"#,
        )
        .unwrap_err();
        assert!(e.starts_with("grasp #2: X_OG: expected 16 numbers"), "{e}");
        let e =
            parse_grasps_json(r#"[{"X_OG": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "width": -1}]"#)
                .unwrap_err();
        assert!(e.contains("width must be finite and >= 0"), "{e}");
    }
}
