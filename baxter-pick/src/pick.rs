//! One pick on any robot: the collision scene, the planner and the executor put together.

use baxter_driver::collision::CollisionModel;
use baxter_driver::{Arm, BaxterModel, Robot};
use nalgebra::{Isometry3, Vector3};

use super::backend::table_obstacle;
use super::error::PickError;
use super::execute::{ExecParams, ExecutionLog, execute_pick};
use super::grasps::GraspSpec;
use super::motion::{MotionOptions, MotionPlanner, default_overhead};
use super::sequence::SequenceParams;

/// Everything a pick needs besides the robot, the object pose and the grasps.
#[derive(Debug, Clone, PartialEq)]
pub struct PickSetup {
    /// The arm.
    pub arm: Arm,
    /// Waypoint distances and the place target.
    pub sequence: SequenceParams,
    /// Attempts and checks.
    pub exec: ExecParams,
    /// Solver options.
    pub motion: MotionOptions,
    /// Table top height (m, base), an obstacle for the arm.
    pub table_z: f64,
    /// Overhead gripper position (m, base), pointing down.
    pub overhead_B: Vector3<f64>,
}

impl PickSetup {
    /// The course's sequence and defaults for `arm` with the table at `table_z`.
    pub fn new(arm: Arm, table_z: f64) -> Self {
        Self {
            arm,
            sequence: SequenceParams::default(),
            exec: ExecParams::default(),
            motion: MotionOptions::default(),
            table_z,
            overhead_B: default_overhead(arm),
        }
    }
}

/// What a pick did.
#[derive(Debug, Clone)]
pub struct PickRun {
    /// The completed grasp's index, or why the pick failed.
    pub result: Result<usize, PickError>,
    /// Waypoints, gripper events, rejections.
    pub log: ExecutionLog,
    /// Where the object should end up.
    pub target_X_BO: Isometry3<f64>,
}

/// What the executor plans in, read from the robot once: its model, the self-collision model
/// with the table, and the other arm's configuration. The reach check in
/// [`super::grasps::plan_for_pick`] plans in the same scene, so it accepts exactly what the
/// executor can execute.
pub struct ArmScene {
    model: BaxterModel,
    collision: CollisionModel,
    q_other: Vec<f64>,
}

impl ArmScene {
    /// Reads `robot` for `setup`'s arm and table.
    ///
    /// # Errors
    /// [`PickError::BadParameter`] when the collision model cannot be built,
    /// [`PickError::Robot`] when the other arm cannot be read (nothing was moving).
    pub fn read(robot: &mut dyn Robot, setup: &PickSetup) -> Result<Self, PickError> {
        let model = robot.model().clone();
        let collision = CollisionModel::new(&model)
            .map_err(|e| PickError::BadParameter(format!("collision model: {e}")))?
            .with_obstacle(table_obstacle(setup.table_z));
        let q_other: Vec<f64> = robot
            .joint_state(setup.arm.other())
            .map_err(|e| PickError::Robot {
                stage: "read the other arm".into(),
                attempt: 0,
                source: e,
                stop: "nothing was moving".into(),
            })?
            .positions
            .iter()
            .copied()
            .collect();
        Ok(Self {
            model,
            collision,
            q_other,
        })
    }

    /// The motion planner of `setup`'s arm in this scene.
    pub fn planner(&self, setup: &PickSetup) -> MotionPlanner<'_> {
        MotionPlanner {
            arm: setup.arm,
            chain: self.model.arm(setup.arm),
            collision: &self.collision,
            q_other: self.q_other.clone(),
            options: setup.motion.clone(),
        }
    }
}

/// Picks the object at `X_BO` on `robot` with the first executable of `grasps`.
///
/// # Errors
/// [`PickError`] for a set-up that cannot run at all (bad parameters, an unreachable overhead
/// pose, a driver error before planning); the pick's own outcome is in [`PickRun::result`].
pub fn pick_on(
    robot: &mut dyn Robot,
    setup: &PickSetup,
    X_BO: &Isometry3<f64>,
    grasps: &[GraspSpec],
) -> Result<PickRun, PickError> {
    setup.sequence.validate()?;
    setup.exec.validate()?;
    if !setup.table_z.is_finite() {
        return Err(PickError::BadParameter(format!(
            "table height must be finite, got {}",
            setup.table_z
        )));
    }
    let scene = ArmScene::read(robot, setup)?;
    let planner = scene.planner(setup);
    let q_overhead = planner.overhead(setup.overhead_B)?;
    let (result, log) = execute_pick(
        robot,
        &planner,
        &q_overhead,
        X_BO,
        grasps,
        &setup.sequence,
        &setup.exec,
    );
    Ok(PickRun {
        result,
        log,
        target_X_BO: setup.sequence.target_X_BO(X_BO),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pick::backend::FaultySim;
    use crate::pick::error::Rejection;
    use baxter_driver::{SimBaxter, SimConfig, SimObject};
    use nalgebra::{Translation3, UnitQuaternion};

    /// A 4 cm box on the table at (0.7, 0.3) and a top grasp across its y faces.
    fn scene() -> (FaultySim, usize, Isometry3<f64>, GraspSpec) {
        let table_z = -0.2;
        let mut sim = SimBaxter::new(SimConfig {
            table_top_z: table_z,
            ..SimConfig::default()
        })
        .unwrap();
        let X_BO = Isometry3::translation(0.7, 0.3, table_z);
        // O at the box's bottom centre; the box spans z 0..0.04 in O.
        let id = sim
            .add_object(SimObject::cuboid(
                "box",
                Vector3::new(0.04, 0.04, 0.04),
                X_BO * Isometry3::translation(0.0, 0.0, 0.02),
            ))
            .unwrap();
        sim.enable().unwrap();
        let X_OG = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.02),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
        );
        let g = GraspSpec {
            X_OG,
            width: Some(0.04),
            score: None,
            other_rolls: Vec::new(),
        };
        (FaultySim::new(sim), id, X_BO, g)
    }

    #[test]
    fn picks_and_places_a_box_15_cm_over() {
        let (mut robot, id, X_BO, g) = scene();
        let setup = PickSetup::new(Arm::Left, -0.2);
        let run = pick_on(&mut robot, &setup, &X_BO, &[g]).unwrap();
        assert_eq!(run.result.clone().unwrap(), 0);
        let names: Vec<&str> = run.log.waypoints.iter().map(|w| w.name).collect();
        assert_eq!(
            names,
            [
                "overhead",
                "pre_grasp",
                "grasp",
                "lift",
                "over",
                "place",
                "retreat"
            ]
        );
        let actions: Vec<&str> = run.log.gripper_events.iter().map(|e| e.action).collect();
        assert_eq!(actions, ["calibrate", "open", "close", "open"]);
        let close = &run.log.gripper_events[2];
        assert!(close.state.gripping && (close.width_m - 0.04).abs() < 1e-3);
        let final_pos = robot.sim.objects()[id].X_BO.translation.vector;
        let want = Vector3::new(0.7, 0.45, -0.18);
        assert!((final_pos - want).norm() < 0.01, "{final_pos}");
        // Time increases along the waypoints.
        assert!(run.log.waypoints.windows(2).all(|w| w[1].t_s > w[0].t_s));
    }

    #[test]
    fn an_unexecutable_roll_falls_back_to_the_grasps_other_rolls() {
        let (mut robot, id, X_BO, g) = scene();
        // The same contacts approached from below the table: no IK for the pre-grasp. The
        // planner's other collision-free roll (the top approach) is tried before rejecting.
        let from_below = Isometry3::from_parts(
            g.X_OG.translation,
            g.X_OG.rotation
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
        );
        let alone = GraspSpec {
            X_OG: from_below,
            ..g.clone()
        };
        let setup = PickSetup::new(Arm::Left, -0.2);
        let run = pick_on(&mut robot, &setup, &X_BO, std::slice::from_ref(&alone)).unwrap();
        assert!(
            run.result.is_err(),
            "a grasp from below the table must not plan"
        );
        let (mut robot, id2, X_BO, _) = scene();
        let with_rolls = GraspSpec {
            other_rolls: vec![g.X_OG],
            ..alone
        };
        let run = pick_on(&mut robot, &setup, &X_BO, &[with_rolls]).unwrap();
        assert_eq!(run.result.clone().unwrap(), 0);
        assert!(run.log.rejected.is_empty());
        assert_eq!(id, id2);
        assert!(robot.sim.objects()[id].X_BO.translation.y > 0.44);
    }

    #[test]
    fn a_miss_retries_the_next_grasp() {
        let (mut robot, id, X_BO, g) = scene();
        // 6 cm beside the box: closes on nothing.
        let miss = GraspSpec {
            X_OG: Isometry3::translation(0.0, 0.06, 0.0) * g.X_OG,
            ..g.clone()
        };
        let setup = PickSetup::new(Arm::Left, -0.2);
        let run = pick_on(&mut robot, &setup, &X_BO, &[miss, g]).unwrap();
        assert_eq!(run.result.clone().unwrap(), 1);
        assert_eq!(run.log.attempts, 2);
        assert!(matches!(run.log.rejected[0], (0, Rejection::Missed { .. })));
        assert!(run.log.waypoints.iter().any(|w| w.name == "back_off"));
        assert!(robot.sim.objects()[id].X_BO.translation.y > 0.44);
    }

    #[test]
    fn estop_mid_sequence_stops_and_reports_the_stage() {
        let (mut robot, _, X_BO, g) = scene();
        robot.estop_at_s = Some(4.0);
        let setup = PickSetup::new(Arm::Left, -0.2);
        let run = pick_on(&mut robot, &setup, &X_BO, &[g]).unwrap();
        let e = run.result.unwrap_err();
        assert!(
            matches!(
                &e,
                PickError::Robot {
                    source: baxter_driver::RobotError::EStop,
                    attempt: 1,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(
            e.to_string().contains("the arm was stopped (stop() ok)"),
            "{e}"
        );
        assert!(robot.sim.is_estopped());
        let t = robot.time_s();
        assert!((t - 4.0).abs() < 0.05, "{t}");
    }

    #[test]
    fn an_unreachable_object_moves_nothing() {
        let (mut robot, _, _, g) = scene();
        let far = Isometry3::translation(1.8, 0.3, -0.2);
        let setup = PickSetup::new(Arm::Left, -0.2);
        let q0 = robot.joint_state(Arm::Left).unwrap().positions;
        let run = pick_on(&mut robot, &setup, &far, &[g]).unwrap();
        assert!(matches!(
            run.result,
            Err(PickError::NoExecutableGrasp { count: 1, .. })
        ));
        assert!(run.log.waypoints.is_empty() && run.log.gripper_events.is_empty());
        assert_eq!(robot.joint_state(Arm::Left).unwrap().positions, q0);
        assert_eq!(robot.time_s(), 0.0);
    }
}
