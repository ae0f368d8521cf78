//! One pick on any robot: the collision scene, the grasp choice and the executor put together.

use std::time::Instant;

use baxter_driver::{Arm, GripperModel, Robot};
use grasp_planner::{PlanConfig, PlanResult};
use gripper_collision::ParallelGripper;
use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Vector3};

use crate::error::PickError;
use crate::execute::{ExecParams, ExecutionLog, execute_pick};
use crate::grasps::PickGrasp;
use crate::motion::{MotionOptions, default_overhead};
use crate::reach::{PickPlan, plan_grasps};
use crate::scene::ArmScene;
use crate::sequence::SequenceParams;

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
    /// The mounted gripper (default: baxter-driver's simulated one, 10 cm open, 2 cm wide
    /// pads): its opening at 100 % turns the reported position into the width checked after
    /// closing, and a simulation built for the pick ([`crate::sim_with_object`]) has it.
    pub gripper: GripperModel,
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
            gripper: GripperModel::default(),
        }
    }

    /// This set-up with the gripper that carries `fingers` (a planner's gripper, whose grasps
    /// the pick executes): it opens to their fully open gap, its pads are as wide as they are,
    /// and the endpoint E, the pads' centre half a pad length behind the fingertips, sits
    /// `pad_half_length_m - contact_depth` behind the grasp frame
    /// ([`SequenceParams::tool_offset_m`]): 0.015 m for fingertips at the contacts (the course),
    /// 0 for pads centred on them (the physical profile).
    ///
    /// ```
    /// use baxter_driver::Arm;
    /// use baxter_pick::PickSetup;
    /// use gripper_collision::ParallelGripper;
    /// let setup = PickSetup::new(Arm::Left, -0.2).with_fingers(&ParallelGripper::baxter());
    /// // Baxter's narrow fingers: closed at 1 cm, a 4.17 cm stroke, 1 cm wide.
    /// assert!((setup.gripper.max_opening_m - 0.051_666).abs() < 1e-6);
    /// assert_eq!(setup.gripper.pad_half_width_m, 0.005);
    /// assert_eq!(setup.sequence.tool_offset_m, 0.015);
    /// ```
    #[must_use]
    pub fn with_fingers(mut self, fingers: &ParallelGripper) -> Self {
        self.gripper = sim_gripper(fingers);
        self.sequence.tool_offset_m =
            self.gripper.pad_half_length_m - fingers.params().contact_depth;
        self
    }
}

/// The simulated gripper ([`GripperModel`]'s defaults otherwise) that carries `fingers`: it
/// opens to their fully open gap, and its pads are as wide and its fingers as thick as theirs.
/// A simulated robot given it reports positions that mean the widths a planner for `fingers`
/// expects ([`PickSetup::with_fingers`]).
///
/// ```
/// use baxter_pick::sim_gripper;
/// use gripper_collision::ParallelGripper;
/// let g = sim_gripper(&ParallelGripper::baxter());
/// assert!((g.max_opening_m - 0.051_666).abs() < 1e-6);
/// assert_eq!((g.pad_half_width_m, g.finger_thickness_m), (0.005, 0.0135));
/// ```
pub fn sim_gripper(fingers: &ParallelGripper) -> GripperModel {
    let p = fingers.params();
    GripperModel {
        max_opening_m: fingers.open_width(),
        pad_half_width_m: 0.5 * p.finger_width,
        finger_thickness_m: p.finger_thickness,
        ..GripperModel::default()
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

/// Picks the object at `X_BO` on `robot` with the first executable of `grasps`.
///
/// # Errors
/// [`PickError`] for a set-up that cannot run at all (bad parameters, an unreachable overhead
/// pose, a driver error before planning); the pick's own outcome is in [`PickRun::result`].
pub fn pick_on(
    robot: &mut dyn Robot,
    setup: &PickSetup,
    X_BO: &Isometry3<f64>,
    grasps: &[PickGrasp],
) -> Result<PickRun, PickError> {
    setup.sequence.validate()?;
    setup.exec.validate()?;
    let opening = setup.gripper.max_opening_m;
    if !(opening.is_finite() && opening > 0.0) {
        return Err(PickError::InvalidField {
            field: "gripper.max_opening_m",
            expected: "finite and > 0 (m)",
            value: opening,
        });
    }
    if !setup.table_z.is_finite() {
        return Err(PickError::InvalidField {
            field: "table_z",
            expected: "finite (m, base)",
            value: setup.table_z,
        });
    }
    let scene = ArmScene::read(robot, setup)?;
    let planner = scene.planner(setup);
    let q_overhead = planner.overhead(setup.overhead_B)?;
    let (result, log) = execute_pick(robot, &planner, &q_overhead, X_BO, grasps, setup);
    Ok(PickRun {
        result,
        log,
        target_X_BO: setup.sequence.target_X_BO(X_BO),
    })
}

/// Where a pick's grasps come from.
#[derive(Debug, Clone)]
pub enum GraspSource {
    /// These grasps, in this order, as they are (for example read from a planner's file).
    Given(Vec<PickGrasp>),
    /// Planned on the object for this pick ([`plan_grasps`]).
    Plan {
        /// The planner's configuration.
        config: Box<PlanConfig>,
        /// Whether the arm's whole sequence is part of feasibility ([`crate::ReachCheck`]);
        /// without it the grasps are the planner's collision-free ones.
        reach_check: bool,
    },
}

/// What [`pick`] did.
#[derive(Debug, Clone)]
pub struct PickOutcome {
    /// The planning run, for [`GraspSource::Plan`].
    pub plan: Option<PlanResult>,
    /// What the reach check did, for [`GraspSource::Plan`] with `reach_check`.
    pub reach_note: Option<String>,
    /// The grasps tried in order (planned or given).
    pub grasps: Vec<PickGrasp>,
    /// The execution; `None` when planning found no grasp, so nothing was tried.
    pub run: Option<PickRun>,
    /// Wall time spent choosing grasps (s).
    pub plan_time_s: f64,
    /// Wall time spent executing, robot time included (s).
    pub execute_time_s: f64,
}

/// Picks the object at `X_BO` (mesh `mesh` in frame O) on `robot`: chooses grasps from
/// `grasps` (planning them with the arm's reach check on this robot, or taking them as given)
/// and executes the first executable one with verification and retries ([`pick_on`]).
///
/// This is the whole pipeline after the object is located; `baxter-grasp pick` and `demo`
/// both run it.
///
/// # Errors
/// What [`plan_grasps`] and [`pick_on`] return for a pick that cannot run at all; the pick's
/// own outcome is in [`PickRun::result`].
///
/// # Example
/// ```
/// use baxter_driver::{Robot, SimBaxter, SimConfig, SimObject};
/// use baxter_pick::{GraspSource, PickGrasp, PickSetup, pick};
/// use mesh_sampling::{MeshSurface, RepairOptions, shapes};
/// use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
///
/// // A 4 cm box on the table in front of the left arm; O at its bottom centre.
/// let table_z = -0.2;
/// let X_BO = Isometry3::translation(0.7, 0.3, table_z);
/// let mut sim = SimBaxter::new(SimConfig { table_top_z: table_z, ..SimConfig::default() })?;
/// let size = Vector3::repeat(0.04);
/// sim.add_object(SimObject::cuboid("box", size, X_BO * Isometry3::translation(0.0, 0.0, 0.02)))?;
/// sim.enable()?;
/// let mesh = MeshSurface::from_raw(
///     shapes::cuboid(size)?.transformed(&Isometry3::translation(0.0, 0.0, 0.02)),
///     &RepairOptions::default(),
/// )?;
/// // A top grasp across the box's y faces: G's z (the approach) points down.
/// let X_OG = Isometry3::from_parts(
///     Translation3::new(0.0, 0.0, 0.02),
///     UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
/// );
/// let grasp = PickGrasp { X_OG, width: Some(0.04), score: None, other_rolls: vec![] };
/// let setup = PickSetup::new(baxter_driver::Arm::Left, table_z);
/// let outcome = pick(&mut sim, &mesh, &X_BO, &setup, &GraspSource::Given(vec![grasp]))?;
/// let run = outcome.run.expect("a grasp was given");
/// assert_eq!(run.result?, 0);
/// // The course's place target: 15 cm over in y.
/// let p_BO = sim.objects()[0].X_BO.translation.vector;
/// assert!((p_BO.y - 0.45).abs() < 0.01);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn pick(
    robot: &mut dyn Robot,
    mesh: &MeshSurface,
    X_BO: &Isometry3<f64>,
    setup: &PickSetup,
    grasps: &GraspSource,
) -> Result<PickOutcome, PickError> {
    let t = Instant::now();
    let (plan, reach_note, grasps) = match grasps {
        GraspSource::Given(g) => (None, None, g.clone()),
        GraspSource::Plan {
            config,
            reach_check,
        } => {
            let PickPlan {
                result,
                grasps,
                reach_note,
            } = plan_grasps(mesh, config, setup, X_BO, Some(&mut *robot), *reach_check)?;
            (Some(result), reach_note, grasps)
        }
    };
    let plan_time_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let run = if grasps.is_empty() {
        None
    } else {
        Some(pick_on(robot, setup, X_BO, &grasps)?)
    };
    Ok(PickOutcome {
        plan,
        reach_note,
        grasps,
        run,
        plan_time_s,
        execute_time_s: t.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::error::Rejection;
    use crate::testing::FaultySim;
    use baxter_driver::{SimBaxter, SimConfig, SimObject};
    use nalgebra::{Translation3, UnitQuaternion};

    /// A top grasp across the y faces of a 4 cm box whose frame O is at its bottom centre:
    /// G at the box's middle, approaching straight down.
    pub(crate) fn top_grasp_of_4cm_box() -> PickGrasp {
        PickGrasp {
            X_OG: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.02),
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
            ),
            width: Some(0.04),
            score: None,
            other_rolls: Vec::new(),
        }
    }

    /// A 4 cm box on the table at (0.7, 0.3) and a top grasp across its y faces.
    fn scene() -> (FaultySim, usize, Isometry3<f64>, PickGrasp) {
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
        (FaultySim::new(sim), id, X_BO, top_grasp_of_4cm_box())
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
        let alone = PickGrasp {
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
        let with_rolls = PickGrasp {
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
        let miss = PickGrasp {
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
