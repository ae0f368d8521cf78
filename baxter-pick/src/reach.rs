//! The robot-aware grasp choice: the planner's feasibility stage extended by the arm, so the
//! grasps returned are ones the arm can execute ([`plan_grasps`], [`ReachCheck`]).

use baxter_driver::{Robot, SimBaxter, SimConfig};
use grasp_planner::{
    NoProgress, Placement, PlanConfig, PlanResult, Reach, RollFilter, plan, plan_with,
};
use mesh_sampling::MeshSurface;
use nalgebra::{DVector, Isometry3, Unit, Vector3};

use crate::error::PickError;
use crate::grasps::{PickGrasp, from_plan};
use crate::motion::MotionPlanner;
use crate::pick::PickSetup;
use crate::scene::ArmScene;
use crate::sequence::SequenceParams;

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
        self.sequence.endpoint_pose(&self.X_BO, X_OG).rotation * Vector3::z()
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
        let X_BE = self.sequence.endpoint_pose(&self.X_BO, X_OG);
        self.planner
            .plan_grasp(&self.q_overhead, &self.X_BO, &X_BE, &self.sequence)
            .is_ok()
    }
}

/// Grasps planned for one pick.
#[derive(Debug, Clone)]
pub struct PickPlan {
    /// The planning run whose grasps are returned.
    pub result: PlanResult,
    /// Its grasps, best first, each with its other collision-free rolls.
    pub grasps: Vec<PickGrasp>,
    /// What the reach check did (`None` without it), for a report.
    pub reach_note: Option<String>,
}

/// Plans grasps for picking the object at `X_BO` with `setup`'s arm.
///
/// With `reach_check`, the planner's feasibility stage includes the arm ([`ReachCheck`]
/// through [`grasp_planner::plan_with`]), so the returned grasps are ones the arm can execute;
/// when none passes, the collision-free grasps of [`grasp_planner::plan`] are returned instead
/// (the executor then says why each is not executable, and the arm does not move). Without
/// `reach_check` this is [`grasp_planner::plan`]. `robot` supplies the other arm's
/// configuration and the model; `None` plans against a fresh simulated Baxter (the
/// simulation's start state) with its table at `setup.table_z`.
///
/// # Errors
/// [`PickError::Plan`] for planner parameters the planner refuses, [`PickError::BadParameter`]
/// for an unreachable overhead pose, [`PickError::Robot`] when the robot cannot be read,
/// [`PickError::Sim`] when the stand-in simulation cannot be built.
pub fn plan_grasps(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    setup: &PickSetup,
    X_BO: &Isometry3<f64>,
    robot: Option<&mut dyn Robot>,
    reach_check: bool,
) -> Result<PickPlan, PickError> {
    // The object lies at X_BO, a pose that is known: it is planned for as it lies, never for
    // where it might tip to ([`Placement::Rest`] is for a mesh whose pose is not known).
    let cfg = &PlanConfig {
        placement: Placement::AsModelled,
        ..cfg.clone()
    };
    let unchecked = |note: Option<String>| -> Result<PickPlan, PickError> {
        let result = plan(mesh, cfg, &NoProgress)?;
        let grasps = from_plan(mesh, &result, cfg);
        Ok(PickPlan {
            result,
            grasps,
            reach_note: note,
        })
    };
    if !reach_check {
        return unchecked(None);
    }
    let mut sim = None;
    let robot: &mut dyn Robot = match robot {
        Some(r) => r,
        None => sim.insert(SimBaxter::new(SimConfig {
            table_top_z: setup.table_z,
            ..SimConfig::default()
        })?),
    };
    let scene = ArmScene::read(robot, setup)?;
    let planner = scene.planner(setup);
    let q_overhead = planner.overhead(setup.overhead_B)?;
    let filter = ReachCheck {
        planner: &planner,
        q_overhead,
        X_BO: *X_BO,
        sequence: setup.sequence,
    };
    let reach = Reach::new(&filter);
    let result = plan_with(mesh, cfg, &NoProgress, Some(&reach))?;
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
        return unchecked(Some(format!(
            "{note}; none reachable, so the grasps planned without it follow, each with why it is not executable"
        )));
    }
    let grasps = from_plan(mesh, &result, cfg);
    Ok(PickPlan {
        result,
        grasps,
        reach_note: Some(note),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::table_obstacle;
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
            .overhead(crate::motion::default_overhead(Arm::Left))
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
}
