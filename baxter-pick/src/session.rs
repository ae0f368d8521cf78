//! A whole pick after the object is located, on either kind of backend: the simulation (built
//! with the object in its scene, and each grasp tried alone on request) or a connected robot
//! (the object's pose read again after the place), with where the object ended.

use baxter_driver::{Robot, SimBaxter, SimConfig};
use mesh_sampling::MeshSurface;
use nalgebra::Isometry3;
use thiserror::Error;

use crate::error::{PickError, Rejection};
use crate::grasps::PickGrasp;
use crate::pick::{GraspSource, PickOutcome, PickSetup, pick, pick_on};
use crate::pose_source::ObjectPoseSource;
use crate::scene::sim_object;

/// Surface points the simulated object is made of ([`sim_object`]).
const SIM_OBJECT_SAMPLES: usize = 4000;

/// A simulated Baxter for `setup` (its table top at `setup.table_z`, m, base, and its gripper
/// `setup.gripper` on both arms) with the object `mesh` at `X_BO` ([`sim_object`], surface
/// points drawn with `seed`), enabled; returns the robot and the object's index.
///
/// # Errors
/// [`PickError::Sim`] when the simulation refuses the scene, [`PickError::Robot`] when it
/// cannot be enabled.
#[allow(non_snake_case)]
pub fn sim_with_object(
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    setup: &PickSetup,
    seed: u64,
) -> Result<(SimBaxter, usize), PickError> {
    let mut sim = SimBaxter::new(SimConfig {
        table_top_z: setup.table_z,
        gripper: setup.gripper,
        ..SimConfig::default()
    })?;
    let id = sim.add_object(sim_object(name, mesh, X_BO, SIM_OBJECT_SAMPLES, seed))?;
    sim.enable()
        .map_err(|e| PickError::before_motion("enable", e))?;
    Ok((sim, id))
}

/// A robot that is a [`SimBaxter`] underneath, so that its objects can be read after a pick
/// (the simulation itself, or a test double wrapping it).
pub trait Simulated: Robot {
    /// The simulation.
    fn sim(&self) -> &SimBaxter;
}

impl Simulated for SimBaxter {
    fn sim(&self) -> &SimBaxter {
        self
    }
}

/// What [`pick_and_relocate`] and [`pick_in_sim`] did.
#[derive(Debug, Clone)]
pub struct PickReport {
    /// Grasps, plan and execution.
    pub outcome: PickOutcome,
    /// The object's pose in base after the pick, where known: always in simulation; on a
    /// robot the relocated pose after a completed pick.
    pub final_X_BO: Option<Isometry3<f64>>,
    /// Why the object could not be located again after a completed pick (robot).
    pub final_error: Option<PickError>,
}

/// Where the object ended against its place target.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct Placement {
    /// Final object pose in base.
    pub final_X_BO: Isometry3<f64>,
    /// Target object pose in base.
    pub target_X_BO: Isometry3<f64>,
    /// Distance between the final and the target origins (m).
    pub position_error_m: f64,
    /// Rotation angle between the final and the target orientation (rad).
    pub angle_error_rad: f64,
    /// The tolerance on `position_error_m` (m).
    pub tolerance_m: f64,
    /// `position_error_m <= tolerance_m`.
    pub placed_within_tolerance: bool,
}

impl Placement {
    /// Compares the final pose with the target; the tolerance is on the origins' distance
    /// only (m).
    #[allow(non_snake_case)]
    pub fn of(final_X_BO: &Isometry3<f64>, target_X_BO: &Isometry3<f64>, tolerance_m: f64) -> Self {
        let d = (final_X_BO.translation.vector - target_X_BO.translation.vector).norm();
        Self {
            final_X_BO: *final_X_BO,
            target_X_BO: *target_X_BO,
            position_error_m: d,
            angle_error_rad: final_X_BO.rotation.angle_to(&target_X_BO.rotation),
            tolerance_m,
            placed_within_tolerance: d <= tolerance_m,
        }
    }
}

/// Why a pick did not succeed ([`PickReport::verdict`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PickFailure {
    /// Nothing was executed (no grasps).
    #[error("no grasp was executed")]
    NothingRan,
    /// The pick's execution failed.
    #[error("{0}")]
    Pick(PickError),
    /// The pick completed, but the object could not be located again.
    #[error("after the place: {0}")]
    Relocate(PickError),
    /// The pick completed, and the object ended outside the tolerance of its target.
    #[error(
        "the object ended {:.1} mm from its target, more than the {:.1} mm tolerance",
        .position_error_m * 1e3,
        .tolerance_m * 1e3
    )]
    OutsideTolerance {
        /// Distance to the target (m).
        position_error_m: f64,
        /// The tolerance (m).
        tolerance_m: f64,
    },
}

impl PickReport {
    /// Whether the pick's execution completed (a grasp held and the object was placed).
    pub fn completed(&self) -> bool {
        self.outcome.run.as_ref().is_some_and(|r| r.result.is_ok())
    }

    /// Where the object ended against the target, when a pick ran and the final pose is
    /// known; `tolerance_m` (m) on the distance.
    pub fn placement(&self, tolerance_m: f64) -> Option<Placement> {
        let run = self.outcome.run.as_ref()?;
        let fin = self.final_X_BO.as_ref()?;
        Some(Placement::of(fin, &run.target_X_BO, tolerance_m))
    }

    /// `Ok` when the pick completed, the object was located again where asked, and it ended
    /// within `tolerance_m` (m) of its target where its final pose is known.
    ///
    /// # Errors
    /// The first of these that fails, as a [`PickFailure`].
    pub fn verdict(&self, tolerance_m: f64) -> Result<(), PickFailure> {
        let run = self.outcome.run.as_ref().ok_or(PickFailure::NothingRan)?;
        if let Err(e) = &run.result {
            return Err(PickFailure::Pick(e.clone()));
        }
        if let Some(e) = &self.final_error {
            return Err(PickFailure::Relocate(e.clone()));
        }
        match self.placement(tolerance_m) {
            Some(p) if !p.placed_within_tolerance => Err(PickFailure::OutsideTolerance {
                position_error_m: p.position_error_m,
                tolerance_m,
            }),
            _ => Ok(()),
        }
    }
}

/// Picks on a connected robot ([`pick`]); after a completed pick `relocate`, when given,
/// reads the object's pose again (e.g. its `/tf` frame) to report where it ended.
///
/// # Errors
/// What [`pick`] returns for a pick that cannot run at all; a failed relocation is
/// [`PickReport::final_error`].
#[allow(non_snake_case)]
pub fn pick_and_relocate(
    robot: &mut dyn Robot,
    mesh: &MeshSurface,
    X_BO: &Isometry3<f64>,
    setup: &PickSetup,
    grasps: &GraspSource,
    relocate: Option<&mut dyn ObjectPoseSource>,
) -> Result<PickReport, PickError> {
    let outcome = pick(robot, mesh, X_BO, setup, grasps)?;
    let mut report = PickReport {
        outcome,
        final_X_BO: None,
        final_error: None,
    };
    if let (Some(source), true) = (relocate, report.completed()) {
        match source.locate(Some(robot), mesh) {
            Ok(l) => report.final_X_BO = Some(l.X_BO),
            Err(e) => report.final_error = Some(e),
        }
    }
    Ok(report)
}

/// Picks in simulation ([`pick`]): the object `id` of `robot`'s simulation is at `X_BO`; its
/// pose after the pick is read from the simulation.
///
/// # Errors
/// What [`pick`] returns for a pick that cannot run at all.
#[allow(non_snake_case)]
pub fn pick_in_sim<R: Simulated>(
    robot: &mut R,
    id: usize,
    mesh: &MeshSurface,
    X_BO: &Isometry3<f64>,
    setup: &PickSetup,
    grasps: &GraspSource,
) -> Result<PickReport, PickError> {
    let outcome = pick(robot, mesh, X_BO, setup, grasps)?;
    Ok(PickReport {
        outcome,
        final_X_BO: Some(robot.sim().objects()[id].X_BO),
        final_error: None,
    })
}

/// One grasp tried alone in a fresh simulation ([`each_grasp_alone`]).
#[derive(Debug, Clone)]
pub struct GraspTrial {
    /// 0-based index in the grasp list.
    pub index: usize,
    /// The pick's outcome (`Ok(0)`: the grasp completed).
    pub result: Result<usize, PickError>,
    /// Why the grasp was not executable or failed its check, if it was.
    pub rejection: Option<Rejection>,
    /// Distance between where the object ended and the place target (m).
    pub position_error_m: f64,
    /// The pick completed and the object ended within the tolerance of its target.
    pub placed: bool,
}

/// Tries each of `grasps` alone, each in a fresh simulation ([`sim_with_object`] with the
/// object `name`, `mesh` at `X_BO`, `seed`), and reports each: placed when the pick
/// completed and the object ended within `place_tolerance_m` (m) of its target.
///
/// # Errors
/// What [`sim_with_object`] and [`pick_on`] return for a pick that cannot run at all.
#[allow(non_snake_case)]
pub fn each_grasp_alone(
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    setup: &PickSetup,
    grasps: &[PickGrasp],
    seed: u64,
    place_tolerance_m: f64,
) -> Result<Vec<GraspTrial>, PickError> {
    let mut v = Vec::new();
    for (k, g) in grasps.iter().enumerate() {
        let (mut robot, id) = sim_with_object(name, mesh, X_BO, setup, seed)?;
        let r = pick_on(&mut robot, setup, &X_BO, std::slice::from_ref(g))?;
        let fin = robot.objects()[id].X_BO;
        let err = (fin.translation.vector - r.target_X_BO.translation.vector).norm();
        v.push(GraspTrial {
            index: k,
            placed: r.result.is_ok() && err <= place_tolerance_m,
            position_error_m: err,
            rejection: r.log.rejected.first().map(|(_, why)| why.clone()),
            result: r.result,
        });
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose_source::KnownPose;
    use baxter_driver::Arm;
    use mesh_sampling::{RepairOptions, shapes};
    use nalgebra::Vector3;

    /// A 4 cm box with O at its bottom centre, at (0.7, 0.3) on the table at -0.2 m, and a
    /// top grasp across its y faces.
    fn scene() -> (MeshSurface, Isometry3<f64>, PickGrasp) {
        let mesh = MeshSurface::from_raw(
            shapes::cuboid(Vector3::repeat(0.04))
                .unwrap()
                .transformed(&Isometry3::translation(0.0, 0.0, 0.02)),
            &RepairOptions::default(),
        )
        .unwrap();
        (
            mesh,
            Isometry3::translation(0.7, 0.3, -0.2),
            crate::pick::tests::top_grasp_of_4cm_box(),
        )
    }

    #[test]
    fn the_sim_holds_the_object_and_is_enabled() {
        let (mesh, X_BO, _) = scene();
        let setup = PickSetup::new(Arm::Left, -0.2);
        let (mut sim, id) = sim_with_object("box", &mesh, X_BO, &setup, 1).unwrap();
        assert_eq!(id, 0);
        assert!(sim.is_enabled().unwrap());
        assert_eq!(sim.objects()[0].name, "box");
        assert_eq!(sim.objects()[0].X_BO, X_BO);
        assert_eq!(sim.config().gripper, setup.gripper);
    }

    #[test]
    fn a_pick_with_the_planners_fingers_measures_with_them() {
        // Baxter's narrow fingers open to 5.17 cm: the 4 cm box closes them to about 80 %, which
        // is its width only through their own opening (the default 10 cm gripper reads 40 %).
        let (mesh, X_BO, g) = scene();
        let setup = PickSetup::new(Arm::Left, -0.2)
            .with_fingers(&gripper_collision::ParallelGripper::baxter());
        let (mut sim, id) = sim_with_object("box", &mesh, X_BO, &setup, 1).unwrap();
        assert_eq!(
            sim.config().gripper,
            crate::sim_gripper(&gripper_collision::ParallelGripper::baxter())
        );
        let grasps = GraspSource::Given(vec![g]);
        let r = pick_in_sim(&mut sim, id, &mesh, &X_BO, &setup, &grasps).unwrap();
        let run = r.outcome.run.as_ref().unwrap();
        assert!(r.completed(), "{:?}", run.log.rejected);
        let close = run
            .log
            .gripper_events
            .iter()
            .find(|e| e.action == "close")
            .unwrap();
        // The box's surface points (their radius on each side) between the pads.
        assert!((0.04..0.043).contains(&close.width_m), "{}", close.width_m);
        let percent = close.state.position_percent;
        assert!(
            (percent / 100.0 * 0.051_666_7 - close.width_m).abs() < 1e-6,
            "{percent}"
        );
        assert!(percent > 77.0, "{percent}");
        // A gripper that cannot open is refused before anything moves.
        let mut shut = setup.clone();
        shut.gripper.max_opening_m = 0.0;
        let e = pick_on(&mut sim, &shut, &X_BO, &[]).unwrap_err();
        assert!(e.to_string().contains("gripper.max_opening_m"), "{e}");
    }

    #[test]
    fn each_grasp_alone_places_the_good_one_and_names_the_miss() {
        let (mesh, X_BO, g) = scene();
        // 6 cm beside the box: closes on nothing.
        let miss = PickGrasp {
            X_OG: Isometry3::translation(0.0, 0.06, 0.0) * g.X_OG,
            ..g.clone()
        };
        let setup = PickSetup::new(Arm::Left, -0.2);
        let trials = each_grasp_alone("box", &mesh, X_BO, &setup, &[miss, g], 1, 0.01).unwrap();
        assert_eq!(trials.len(), 2);
        assert_eq!(trials[0].index, 0);
        assert!(!trials[0].placed && trials[0].result.is_err());
        assert!(
            matches!(trials[0].rejection, Some(Rejection::Missed { .. })),
            "{:?}",
            trials[0].rejection
        );
        assert!(trials[1].placed && trials[1].rejection.is_none());
        assert_eq!(trials[1].result, Ok(0));
        assert!(trials[1].position_error_m < 0.01);
        // A tolerance tighter than the pick's error: completed, but not placed.
        let good = scene().2;
        let tight = each_grasp_alone("box", &mesh, X_BO, &setup, &[good], 1, 1e-9).unwrap();
        assert!(tight[0].result.is_ok() && !tight[0].placed);
    }

    #[test]
    fn sim_and_relocated_picks_report_where_the_object_ended() {
        let (mesh, X_BO, g) = scene();
        let setup = PickSetup::new(Arm::Left, -0.2);
        let grasps = GraspSource::Given(vec![g]);
        let (mut sim, id) = sim_with_object("box", &mesh, X_BO, &setup, 1).unwrap();
        let r = pick_in_sim(&mut sim, id, &mesh, &X_BO, &setup, &grasps).unwrap();
        assert!(r.completed() && r.final_error.is_none());
        let fin = r.final_X_BO.unwrap();
        assert!((fin.translation.y - 0.45).abs() < 0.01, "{fin}");
        let p = r.placement(0.01).unwrap();
        let want = Vector3::new(0.7, 0.45, -0.2);
        assert!((p.target_X_BO.translation.vector - want).norm() < 1e-12);
        assert!(p.placed_within_tolerance && p.position_error_m < 0.01);
        assert_eq!(r.verdict(0.01), Ok(()));
        // A tolerance tighter than the pick's error fails with the distances in mm.
        let e = r.verdict(p.position_error_m / 2.0).unwrap_err();
        assert!(matches!(e, PickFailure::OutsideTolerance { .. }), "{e:?}");
        let mm = p.position_error_m * 1e3;
        assert_eq!(
            e.to_string(),
            format!(
                "the object ended {mm:.1} mm from its target, more than the {:.1} mm tolerance",
                mm / 2.0
            )
        );

        // Relocating with a known pose reports that pose; without a source nothing is read.
        let (mut sim, _) = sim_with_object("box", &mesh, X_BO, &setup, 1).unwrap();
        let there = Isometry3::translation(0.7, 0.45, -0.2);
        let mut again = KnownPose { X_BO: there };
        let r =
            pick_and_relocate(&mut sim, &mesh, &X_BO, &setup, &grasps, Some(&mut again)).unwrap();
        assert_eq!(r.final_X_BO, Some(there));
        let p = r.placement(0.01).unwrap();
        assert!(p.position_error_m < 1e-12 && p.angle_error_rad < 1e-12);
        // A relocation that fails is the verdict, after the place.
        let (mut sim, _) = sim_with_object("box", &mesh, X_BO, &setup, 1).unwrap();
        let mut tf = crate::TfFrame {
            frame: "box".into(),
            timeout_s: 0.1,
        };
        let r = pick_and_relocate(&mut sim, &mesh, &X_BO, &setup, &grasps, Some(&mut tf)).unwrap();
        assert!(r.completed() && r.final_X_BO.is_none());
        let e = r.verdict(0.01).unwrap_err();
        assert!(matches!(e, PickFailure::Relocate(_)), "{e:?}");
        assert!(e.to_string().starts_with("after the place: "), "{e}");
        let (mut sim, _) = sim_with_object("box", &mesh, X_BO, &setup, 1).unwrap();
        let r = pick_and_relocate(&mut sim, &mesh, &X_BO, &setup, &grasps, None).unwrap();
        assert!(r.completed() && r.final_X_BO.is_none());
    }
}
