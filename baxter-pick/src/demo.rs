//! The demo: the whole system with no files and no robot. A pawn and a red cube on a table in
//! front of the simulated Baxter; the cube is located in a rendered hand-camera image (the
//! camera's pose from the arm's FK and the hand-camera mount), grasps are planned for both, and
//! the left arm picks and places each with [`crate::pick`].
//!
//! [`DemoScene`] describes the scene (SI units, positions in Baxter's `base` B);
//! [`DemoScene::run`] runs it and returns a [`DemoRun`] with every stage's result and wall
//! time, for a caller to report and draw.

use std::time::Instant;

use baxter_driver::{
    Arm, IkError, IkGoal, KinematicsError, NEUTRAL, ObjectShape, Robot, RobotError, SimBaxter,
    SimConfig, SimObject,
};
use cube_vision::render::{self, Light, Noise, Scene, Solid, Table};
use cube_vision::{Camera, ColorTarget, LocateConfig};
use grasp_planner::{PlanConfig, PlanError, gripper_with};
use image::RgbImage;
use mesh_sampling::{MeshError, MeshSurface, RawMesh, RepairOptions, ShapeError, shapes};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use thiserror::Error;

use crate::error::PickError;
use crate::motion::pointing_down;
use crate::pick::{GraspSource, PickOutcome, PickSetup, pick};
use crate::pose_source::{CubeInImage, KnownPose, LocatedObject, ObjectPoseSource, PoseOrigin};
use crate::scene::sim_object;

/// Table top height of the demo (m, base z).
pub const TABLE_Z: f64 = -0.2;
/// Height of the demo's pawn (m), the course pawn's.
pub const PAWN_HEIGHT: f64 = 0.15;
/// Edge of the demo's cube (m).
pub const CUBE_EDGE: f64 = 0.05;
/// Where the pawn's base centre stands on the table (x, y in m, base).
pub const PAWN_XY: [f64; 2] = [0.70, 0.30];
/// Where the cube's centre is over the table (x, y in m, base).
pub const CUBE_XY: [f64; 2] = [0.62, 0.02];
/// The cube's yaw about base z (rad).
pub const CUBE_YAW: f64 = 0.35;
/// The cube's colour (sRGB), in the simulation and in the rendered image.
pub const CUBE_RGB: [u8; 3] = [200, 30, 35];

/// Why the demo could not run to its end (a pick that ran but failed is in [`DemoObject`]).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DemoError {
    /// A built-in shape could not be generated (e.g. a pawn height <= 0).
    #[error("built-in shape: {0}")]
    Shape(#[from] ShapeError),
    /// A generated shape did not make a surface.
    #[error("built-in shape: {0}")]
    Mesh(#[from] MeshError),
    /// No IK for the pose the hand camera looks from.
    #[error("camera pose: {0}")]
    CameraPose(IkError),
    /// The hand camera's pose could not be computed from the arm's joints.
    #[error("hand camera FK: {0}")]
    CameraFk(KinematicsError),
    /// The gripper for the cube's finger range was refused.
    #[error("{0}")]
    Gripper(PlanError),
    /// The cube's pose source located something that is not a cube.
    #[error("the cube source reported no cube")]
    NoCube,
    /// The simulation, the robot, locating or a pick could not run.
    #[error(transparent)]
    Pick(#[from] PickError),
}

/// The demo's scene and settings. Positions are in Baxter's `base` frame B (m); the pawn's
/// frame O is at its base centre, the cube's at its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoScene {
    /// Table top height (m, base z).
    pub table_z: f64,
    /// Pawn height (m).
    pub pawn_height: f64,
    /// Cube edge (m).
    pub cube_edge: f64,
    /// Pawn base centre on the table (x, y in m, base).
    pub pawn_xy: [f64; 2],
    /// Cube centre over the table (x, y in m, base).
    pub cube_xy: [f64; 2],
    /// Cube yaw about base z (rad).
    pub cube_yaw: f64,
    /// Seed of every random choice (surface sampling, planning, image noise).
    pub seed: u64,
    /// Grasps planned per object.
    pub top: usize,
    /// Grasps executed at most per object.
    pub max_attempts: usize,
}

impl Default for DemoScene {
    /// The module's constants, seed 0, 5 grasps planned and at most 5 executed per object.
    fn default() -> Self {
        Self {
            table_z: TABLE_Z,
            pawn_height: PAWN_HEIGHT,
            cube_edge: CUBE_EDGE,
            pawn_xy: PAWN_XY,
            cube_xy: CUBE_XY,
            cube_yaw: CUBE_YAW,
            seed: 0,
            top: 5,
            max_attempts: 5,
        }
    }
}

/// One object's plan and pick.
#[derive(Debug)]
pub struct DemoObject {
    /// `pawn` or `cube`.
    pub name: &'static str,
    /// The mesh (m, frame O).
    pub mesh: MeshSurface,
    /// The planner's configuration.
    pub config: PlanConfig,
    /// Where the object really was (`X_BO` in the simulation before the pick).
    pub X_BO_true: Isometry3<f64>,
    /// Where it was located: the pose the pick planned with.
    pub located: LocatedObject,
    /// The object's index among the simulation's objects.
    pub id: usize,
    /// Grasps, plan and execution.
    pub outcome: PickOutcome,
    /// Where the object should have ended: the place target of `X_BO_true`.
    pub target_X_BO: Isometry3<f64>,
    /// Where it ended, read from the simulation right after its pick.
    pub final_X_BO: Isometry3<f64>,
    /// Simulated time the pick took (s).
    pub sim_time_s: f64,
}

/// Wall time of the stages before the picks (s); each pick's own is in its
/// [`PickOutcome`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoTiming {
    /// Meshes and the simulation.
    pub scene_s: f64,
    /// Moving the arm to the camera pose and rendering.
    pub camera_s: f64,
    /// Locating the cube in the image.
    pub locate_s: f64,
}

/// What [`DemoScene::run`] did.
#[derive(Debug)]
pub struct DemoRun {
    /// The simulation after both picks.
    pub robot: SimBaxter,
    /// The picks' set-up (left arm, the course's sequence).
    pub setup: PickSetup,
    /// The hand camera's pose in base when the image was taken (`X_BC`).
    pub X_BC: Isometry3<f64>,
    /// The hand camera (its `X_WC` is `X_BC`).
    pub camera: Camera,
    /// The rendered hand-camera image.
    pub image: RgbImage,
    /// The located cube centre (m, base).
    pub p_BCube: Point3<f64>,
    /// The located cube yaw (rad).
    pub cube_yaw: f64,
    /// Distance between the located and the true cube centre (m).
    pub cube_location_error_m: f64,
    /// The pawn's pick (first).
    pub pawn: DemoObject,
    /// The cube's pick (second).
    pub cube: DemoObject,
    /// Wall times of the stages before the picks.
    pub timing: DemoTiming,
}

impl DemoObject {
    /// Distance between where the object ended and its place target (m).
    pub fn position_error_m(&self) -> f64 {
        (self.final_X_BO.translation.vector - self.target_X_BO.translation.vector).norm()
    }
}

fn surface(raw: Result<RawMesh, ShapeError>) -> Result<MeshSurface, DemoError> {
    Ok(MeshSurface::from_raw(raw?, &RepairOptions::default())?)
}

/// A driver error while setting the demo up (nothing planned was moving).
fn set_up_error(stage: &str, e: RobotError) -> PickError {
    PickError::Robot {
        stage: stage.into(),
        attempt: 0,
        source: e,
        stop: "demo set-up".into(),
    }
}

impl DemoScene {
    /// The pawn (64 segments around, O at its base centre, z up).
    ///
    /// # Errors
    /// [`DemoError::Shape`] for a height that is not > 0.
    pub fn pawn_mesh(&self) -> Result<MeshSurface, DemoError> {
        surface(shapes::pawn(self.pawn_height, 64))
    }

    /// The cube (8 vertices, O at its centre).
    ///
    /// # Errors
    /// [`DemoError::Shape`] for an edge that is not > 0.
    pub fn cube_mesh(&self) -> Result<MeshSurface, DemoError> {
        surface(shapes::cuboid(Vector3::repeat(self.cube_edge)))
    }

    /// The pawn's pose `X_BO`: standing on the table, unrotated.
    pub fn X_BO_pawn(&self) -> Isometry3<f64> {
        Isometry3::translation(self.pawn_xy[0], self.pawn_xy[1], self.table_z)
    }

    /// The cube's true pose `X_BO`: on the table, turned by the yaw about base z.
    pub fn X_BO_cube(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(
                self.cube_xy[0],
                self.cube_xy[1],
                self.table_z + self.cube_edge / 2.0,
            ),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.cube_yaw),
        )
    }

    /// Where the hand camera looks from: the gripper pointing down 0.42 m above the table, a
    /// little behind (-x) and left (+y) of the cube so that it is in view.
    pub fn look_pose(&self) -> Isometry3<f64> {
        pointing_down(Vector3::new(
            self.cube_xy[0] - 0.05,
            self.cube_xy[1] + 0.03,
            self.table_z + 0.42,
        ))
    }

    /// The rendered scene the hand camera at `X_BC` sees: the grey table and the cube, lit
    /// from above, with blur and noise like a real camera's.
    #[allow(non_snake_case)]
    pub fn camera_scene(&self, X_BC: Isometry3<f64>) -> Scene {
        Scene {
            camera: render::hand_camera(X_BC),
            table: Table {
                z: self.table_z,
                rgb: [150.0, 150.0, 150.0],
                contrast: 0.25,
            },
            solids: vec![Solid::cube_on_table(
                self.cube_xy[0],
                self.cube_xy[1],
                self.cube_yaw,
                self.cube_edge,
                self.table_z,
                CUBE_RGB,
            )],
            light: Light {
                towards_light_W: Vector3::new(0.3, 0.2, 0.93).normalize(),
                diffuse: 0.6,
                ambient: 0.4,
            },
            blur_sigma_px: 0.7,
            noise: Noise {
                sigma: 2.0,
                per_channel: false,
            },
            supersample: 3,
            seed: self.seed,
        }
    }

    /// cube-vision's settings for the red cube on this table.
    pub fn locate_config(&self) -> LocateConfig {
        LocateConfig {
            cube_size: self.cube_edge,
            table_z: self.table_z,
            color: ColorTarget::Red,
            ..LocateConfig::default()
        }
    }

    /// The planner configuration for the pawn: the physical profile ([`PlanConfig::physical`],
    /// Baxter's narrow fingers), with this seed and count.
    pub fn pawn_plan_config(&self) -> PlanConfig {
        let mut cfg = PlanConfig::physical();
        cfg.seed = self.seed;
        cfg.top = self.top;
        cfg
    }

    /// The planner configuration for the cube: the physical profile with the later course
    /// years' wide fingers (contacts 0.03-0.075 m apart, [`PlanConfig::physical_with`]),
    /// because a 5 cm cube is wider than the narrow fingers open.
    ///
    /// # Errors
    /// [`DemoError::Gripper`] if grasp-planner refuses that finger range.
    pub fn cube_plan_config(&self) -> Result<PlanConfig, DemoError> {
        let (fingers, _) = gripper_with(0.03, 0.075, 0.03, 0.075).map_err(DemoError::Gripper)?;
        let mut cfg = PlanConfig::physical_with(fingers).map_err(DemoError::Gripper)?;
        cfg.seed = self.seed;
        cfg.top = self.top;
        Ok(cfg)
    }

    /// The simulated Baxter with the table, the pawn (surface points, [`sim_object`]) and the
    /// cube (a box), not yet enabled; returns it and the pawn's and the cube's indices.
    ///
    /// # Errors
    /// [`PickError::Sim`] when the simulation refuses the scene.
    pub fn sim(&self, pawn: &MeshSurface) -> Result<(SimBaxter, usize, usize), PickError> {
        let mut sim = SimBaxter::new(SimConfig {
            table_top_z: self.table_z,
            ..SimConfig::default()
        })?;
        let pawn_id =
            sim.add_object(sim_object("pawn", pawn, self.X_BO_pawn(), 4000, self.seed))?;
        let cube_id = sim.add_object(SimObject {
            name: "cube".into(),
            X_BO: self.X_BO_cube(),
            shape: ObjectShape::Box {
                half_extents: Vector3::repeat(self.cube_edge / 2.0),
            },
            color: CUBE_RGB,
        })?;
        Ok((sim, pawn_id, cube_id))
    }

    /// Runs the demo: builds the scene, moves the left arm to [`Self::look_pose`] and renders
    /// its hand camera's image, locates the cube in it (the pawn's pose is known), then plans
    /// and picks the pawn and then the cube with [`crate::pick`] (the reach check on).
    ///
    /// # Errors
    /// [`DemoError`] when a stage cannot run at all; a pick that ran and failed is reported in
    /// its [`DemoObject::outcome`].
    #[allow(non_snake_case)]
    pub fn run(&self) -> Result<DemoRun, DemoError> {
        let t = Instant::now();
        let pawn = self.pawn_mesh()?;
        let cube = self.cube_mesh()?;
        let (X_BO_pawn, X_BO_cube_true) = (self.X_BO_pawn(), self.X_BO_cube());
        let (mut robot, pawn_id, cube_id) = self.sim(&pawn)?;
        robot.enable().map_err(|e| set_up_error("enable", e))?;
        let scene_s = t.elapsed().as_secs_f64();

        let t = Instant::now();
        let arm = Arm::Left;
        let mut setup = PickSetup::new(arm, self.table_z);
        setup.exec.max_attempts = self.max_attempts;
        let model = robot.model().clone();
        let chain = model.arm(arm);
        let q_look = chain
            .ik(&IkGoal::Pose(self.look_pose()), &NEUTRAL, &setup.motion.ik)
            .map_err(DemoError::CameraPose)?
            .q;
        robot
            .move_to_joint_positions(arm, q_look.as_slice(), 1e-4, 10.0)
            .map_err(|e| set_up_error("move to the camera pose", e))?;
        let q = robot
            .joint_state(arm)
            .map_err(|e| set_up_error("read joints", e))?
            .positions;
        let X_BC = chain
            .link_pose(q.as_slice(), &arm.camera_link())
            .map_err(DemoError::CameraFk)?;
        let scene = self.camera_scene(X_BC);
        let image = render::render(&scene);
        let camera_s = t.elapsed().as_secs_f64();

        let t = Instant::now();
        let cube_located = CubeInImage {
            image: image.clone(),
            camera: scene.camera.clone(),
            config: self.locate_config(),
            image_name: "the rendered hand-camera image".into(),
        }
        .locate(None, &cube)?;
        let PoseOrigin::Cube { p_BCube, yaw } = cube_located.origin else {
            return Err(DemoError::NoCube);
        };
        let cube_location_error_m = (p_BCube.coords - X_BO_cube_true.translation.vector).norm();
        let locate_s = t.elapsed().as_secs_f64();
        let pawn_located = KnownPose { X_BO: X_BO_pawn }.locate(None, &pawn)?;

        let pawn_cfg = self.pawn_plan_config();
        let cube_cfg = self.cube_plan_config()?;
        let pawn = pick_object(
            &mut robot,
            &setup,
            DemoObjectInput {
                name: "pawn",
                mesh: pawn,
                config: pawn_cfg,
                located: pawn_located,
                X_BO_true: X_BO_pawn,
                id: pawn_id,
            },
        )?;
        let cube = pick_object(
            &mut robot,
            &setup,
            DemoObjectInput {
                name: "cube",
                mesh: cube,
                config: cube_cfg,
                located: cube_located,
                X_BO_true: X_BO_cube_true,
                id: cube_id,
            },
        )?;
        Ok(DemoRun {
            robot,
            setup,
            X_BC,
            camera: scene.camera,
            image,
            p_BCube,
            cube_yaw: yaw,
            cube_location_error_m,
            pawn,
            cube,
            timing: DemoTiming {
                scene_s,
                camera_s,
                locate_s,
            },
        })
    }
}

/// What [`pick_object`] picks.
#[allow(non_snake_case)]
struct DemoObjectInput {
    name: &'static str,
    mesh: MeshSurface,
    config: PlanConfig,
    located: LocatedObject,
    X_BO_true: Isometry3<f64>,
    id: usize,
}

/// Plans and picks one object with [`crate::pick`] (the reach check on, as the CLI's
/// default) and reads where it ended.
fn pick_object(
    robot: &mut SimBaxter,
    setup: &PickSetup,
    o: DemoObjectInput,
) -> Result<DemoObject, DemoError> {
    let t_sim = robot.time_s();
    let source = GraspSource::Plan {
        config: Box::new(o.config.clone()),
        reach_check: true,
    };
    let outcome = pick(robot, &o.mesh, &o.located.X_BO, setup, &source)?;
    let target_X_BO = setup.sequence.target_X_BO(&o.X_BO_true);
    let final_X_BO = robot.objects()[o.id].X_BO;
    Ok(DemoObject {
        name: o.name,
        mesh: o.mesh,
        config: o.config,
        X_BO_true: o.X_BO_true,
        located: o.located,
        id: o.id,
        outcome,
        target_X_BO,
        final_X_BO,
        sim_time_s: robot.time_s() - t_sim,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_planner::{Ranking, Sampler};

    #[test]
    fn the_scene_stands_on_the_table() {
        let s = DemoScene::default();
        let pawn = s.pawn_mesh().unwrap();
        let cube = s.cube_mesh().unwrap();
        assert_eq!(cube.vertices().len(), 8);
        // The pawn's O is its base centre, the cube's its centre: both rest on the table.
        assert!((crate::lowest_z_B(&pawn, &s.X_BO_pawn()) - TABLE_Z).abs() < 1e-9);
        assert!((crate::lowest_z_B(&cube, &s.X_BO_cube()) - TABLE_Z).abs() < 1e-9);
        let top = pawn
            .vertices()
            .iter()
            .map(|p| (s.X_BO_pawn() * p).z)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((top - (TABLE_Z + PAWN_HEIGHT)).abs() < 1e-3, "{top}");
        let X = s.X_BO_cube();
        assert!((X.translation.vector - Vector3::new(0.62, 0.02, -0.175)).norm() < 1e-12);
        assert!((X.rotation.angle() - 0.35).abs() < 1e-12);
        // The camera looks from 0.42 m above the table, straight down.
        let look = s.look_pose();
        assert!((look.translation.z - 0.22).abs() < 1e-12);
        assert!((look.rotation * Vector3::z() + Vector3::z()).norm() < 1e-9);
        let (sim, pawn_id, cube_id) = s.sim(&pawn).unwrap();
        assert_eq!((pawn_id, cube_id), (0, 1));
        assert_eq!(sim.objects()[1].X_BO, X);
    }

    #[test]
    fn the_cube_plans_with_the_wide_finger_range() {
        let s = DemoScene {
            seed: 7,
            top: 3,
            ..DemoScene::default()
        };
        let c = s.cube_plan_config().unwrap();
        // The wide fingers open to 7.5 cm; the physical profile keeps 2 mm above their 3 cm
        // closed gap and 6 mm per side below the open gap.
        assert!((c.min_width - 0.032).abs() < 1e-12, "{}", c.min_width);
        assert!((c.max_width - 0.063).abs() < 1e-12, "{}", c.max_width);
        assert_eq!((c.seed, c.top), (7, 3));
        assert!(matches!(c.sampler, Sampler::Antipodal));
        assert!(matches!(c.ranking, Ranking::Pfc(_)));
        let p = s.pawn_plan_config();
        assert_eq!((p.seed, p.top), (7, 3));
        assert!(matches!(p.ranking, Ranking::Pfc(_)));
        // Baxter's narrow fingers: closed at 1 cm, open at 5.17 cm.
        assert!((p.max_width - 0.039_666).abs() < 1e-6, "{}", p.max_width);
        let bad = DemoScene {
            pawn_height: 0.0,
            ..DemoScene::default()
        };
        let e = bad.run().unwrap_err();
        assert!(matches!(e, DemoError::Shape(_)), "{e:?}");
        assert!(e.to_string().starts_with("built-in shape: "), "{e}");
    }

    #[test]
    fn the_demo_locates_the_cube_and_places_both_objects() {
        let run = DemoScene::default().run().unwrap();
        assert!(
            run.cube_location_error_m < 0.005,
            "{}",
            run.cube_location_error_m
        );
        assert!((run.cube_yaw.rem_euclid(std::f64::consts::FRAC_PI_2) - 0.35).abs() < 0.05);
        // The image came from the left hand camera above the cube's area.
        assert_eq!(run.camera.X_WC(), &run.X_BC);
        assert!(run.X_BC.translation.z > TABLE_Z + 0.3, "{}", run.X_BC);
        assert_eq!(
            (run.image.width(), run.image.height()),
            (run.camera.width(), run.camera.height())
        );
        for o in [&run.pawn, &run.cube] {
            let r = o.outcome.run.as_ref().expect("grasps were planned");
            assert!(r.result.is_ok(), "{}: {:?}", o.name, r.result);
            assert!(o.position_error_m() < 0.01, "{}", o.name);
            // The course's place target: 15 cm over in y from where it really was.
            let d = o.target_X_BO.translation.vector - o.X_BO_true.translation.vector;
            assert!((d - Vector3::new(0.0, 0.15, 0.0)).norm() < 1e-12);
            assert!(o.sim_time_s > 1.0);
            assert_eq!(run.robot.objects()[o.id].name, o.name);
        }
    }
}
