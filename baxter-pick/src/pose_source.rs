//! Where the object is: [`ObjectPoseSource`] and the sources a pick can use.
//!
//! A source answers with the object's pose `X_BO` in Baxter's `base` frame B and the height of
//! the table under it. Sources that read the robot (its hand camera, its transform tree) are
//! handed the robot; the others ignore it, so a simulation can be built around the pose they
//! give.

use baxter_driver::{Arm, Robot, RobotError};
use cube_vision::{Camera, LocateConfig};
use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Point3};

use crate::error::PickError;
use crate::scene::lowest_z_B;
use crate::vision::{locate_cube, vision_input};

/// The object located for a pick.
#[derive(Debug, Clone, PartialEq)]
pub struct LocatedObject {
    /// The object's pose in base.
    pub X_BO: Isometry3<f64>,
    /// The table top's height (m, base z): where a cube was looked for, else the object's
    /// lowest point (it rests on the table).
    pub table_z: f64,
    /// How the pose was found.
    pub origin: PoseOrigin,
}

/// How a [`LocatedObject`]'s pose was found.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PoseOrigin {
    /// Given by the caller ([`KnownPose`]).
    Given,
    /// A cube located in a camera image ([`CubeInImage`], [`HandCamera`]).
    Cube {
        /// The cube's centre (m, base).
        p_BCube: Point3<f64>,
        /// Its yaw about base z (rad).
        yaw: f64,
    },
    /// Read from the robot's transform tree ([`TfFrame`]).
    Frame {
        /// The frame read.
        frame: String,
    },
}

/// Something that says where the object is.
pub trait ObjectPoseSource {
    /// Locates the object whose mesh (frame O) is `mesh`; `robot` is the robot to read, where
    /// the source needs one.
    ///
    /// # Errors
    /// [`PickError::NeedsRobot`] for a source that reads the robot when `robot` is `None`, and
    /// each source's own failures (no cube in the image, a frame that does not arrive).
    fn locate(
        &mut self,
        robot: Option<&mut dyn Robot>,
        mesh: &MeshSurface,
    ) -> Result<LocatedObject, PickError>;
}

/// A pose the caller knows (read from a file, measured by hand); the table is at the object's
/// lowest point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownPose {
    /// The object's pose in base.
    pub X_BO: Isometry3<f64>,
}

impl ObjectPoseSource for KnownPose {
    fn locate(
        &mut self,
        _robot: Option<&mut dyn Robot>,
        mesh: &MeshSurface,
    ) -> Result<LocatedObject, PickError> {
        Ok(LocatedObject {
            X_BO: self.X_BO,
            table_z: lowest_z_B(mesh, &self.X_BO),
            origin: PoseOrigin::Given,
        })
    }
}

/// A cube (the mesh is the cube's) located in one image from a camera whose pose is given in
/// base; the table is where `config` looks for it.
#[derive(Debug, Clone)]
pub struct CubeInImage {
    /// The image.
    pub image: image::RgbImage,
    /// Its camera, `X_WC` being the camera's pose in base (W = B).
    pub camera: Camera,
    /// What to look for: size, colour, table height.
    pub config: LocateConfig,
    /// The image's name in messages (a file name).
    pub image_name: String,
}

impl ObjectPoseSource for CubeInImage {
    fn locate(
        &mut self,
        _robot: Option<&mut dyn Robot>,
        mesh: &MeshSurface,
    ) -> Result<LocatedObject, PickError> {
        let c = locate_cube(
            &self.image,
            &self.camera,
            &self.config,
            mesh,
            &self.image_name,
        )?;
        Ok(LocatedObject {
            X_BO: c.X_BO,
            table_z: self.config.table_z,
            origin: PoseOrigin::Cube {
                p_BCube: c.p_BCube,
                yaw: c.yaw,
            },
        })
    }
}

/// A cube located in one image from `arm`'s hand camera on the robot, the camera's pose from
/// FK and the hand-camera mount.
#[derive(Debug, Clone)]
pub struct HandCamera {
    /// The arm whose camera looks.
    pub arm: Arm,
    /// What to look for: size, colour, table height.
    pub config: LocateConfig,
    /// The camera's name in messages (e.g. its ROS topic).
    pub camera_name: String,
}

impl ObjectPoseSource for HandCamera {
    fn locate(
        &mut self,
        robot: Option<&mut dyn Robot>,
        mesh: &MeshSurface,
    ) -> Result<LocatedObject, PickError> {
        let robot = robot.ok_or(PickError::NeedsRobot {
            source_kind: "the hand camera",
        })?;
        let img = robot.camera_image(self.arm).map_err(|e| {
            PickError::before_motion(format!("read an image from {}", self.camera_name), e)
        })?;
        let (image, camera) = vision_input(&img)?;
        CubeInImage {
            image,
            camera,
            config: self.config.clone(),
            image_name: self.camera_name.clone(),
        }
        .locate(None, mesh)
    }
}

/// The object's frame from the robot's transform tree (`/tf` over ROS), chained to `base`;
/// the table is at the object's lowest point.
#[derive(Debug, Clone, PartialEq)]
pub struct TfFrame {
    /// The object's frame.
    pub frame: String,
    /// Longest wait for a fresh transform (s).
    pub timeout_s: f64,
}

impl ObjectPoseSource for TfFrame {
    fn locate(
        &mut self,
        robot: Option<&mut dyn Robot>,
        mesh: &MeshSurface,
    ) -> Result<LocatedObject, PickError> {
        let robot = robot.ok_or(PickError::NeedsRobot {
            source_kind: "a /tf frame",
        })?;
        let X_BO = match robot.lookup_transform("base", &self.frame, self.timeout_s) {
            Ok(X) => X,
            Err(RobotError::Timeout { what, waited_s }) => {
                return Err(PickError::TfFrame {
                    frame: self.frame.clone(),
                    reason: format!("waited {waited_s:.1} s for {what}"),
                });
            }
            Err(RobotError::InvalidCommand(m)) => return Err(PickError::BadParameter(m)),
            Err(e) => {
                return Err(PickError::before_motion(
                    format!("read /tf frame `{}`", self.frame),
                    e,
                ));
            }
        };
        Ok(LocatedObject {
            X_BO,
            table_z: lowest_z_B(mesh, &X_BO),
            origin: PoseOrigin::Frame {
                frame: self.frame.clone(),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use baxter_driver::{IkGoal, NEUTRAL, SimBaxter, SimConfig, SimObject};
    use cube_vision::ColorTarget;
    use mesh_sampling::{RepairOptions, shapes};
    use nalgebra::Vector3;

    fn cube_mesh() -> MeshSurface {
        let raw = shapes::cuboid(Vector3::repeat(0.05)).unwrap();
        MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
    }

    #[test]
    fn a_known_pose_rests_on_the_table_under_the_object() {
        let mesh = cube_mesh();
        let X_BO = Isometry3::translation(0.7, 0.3, -0.175);
        let got = KnownPose { X_BO }.locate(None, &mesh).unwrap();
        assert_eq!(got.X_BO, X_BO);
        assert!((got.table_z + 0.2).abs() < 1e-12, "{}", got.table_z);
        assert_eq!(got.origin, PoseOrigin::Given);
    }

    #[test]
    fn robot_sources_need_a_robot_and_the_simulation_has_no_tf() {
        let mesh = cube_mesh();
        let mut tf = TfFrame {
            frame: "pawn".into(),
            timeout_s: 1.0,
        };
        assert_eq!(
            tf.locate(None, &mesh).unwrap_err(),
            PickError::NeedsRobot {
                source_kind: "a /tf frame"
            }
        );
        let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
        let e = tf.locate(Some(&mut sim), &mesh).unwrap_err();
        assert!(
            matches!(&e, PickError::Robot { source: RobotError::Unsupported(_), stage, .. }
                if stage == "read /tf frame `pawn`"),
            "{e:?}"
        );
        let mut cam = HandCamera {
            arm: Arm::Left,
            config: LocateConfig::default(),
            camera_name: "left hand".into(),
        };
        assert!(matches!(
            cam.locate(None, &mesh),
            Err(PickError::NeedsRobot { .. })
        ));
    }

    #[test]
    fn the_cube_is_located_in_the_simulated_hand_camera() {
        let table_z = -0.2;
        let mut sim = SimBaxter::new(SimConfig::default()).unwrap();
        let p_BCube = Point3::new(0.62, 0.05, table_z + 0.025);
        sim.add_object(SimObject::cuboid(
            "cube",
            Vector3::repeat(0.05),
            Isometry3::new(p_BCube.coords, Vector3::z() * 0.3),
        ))
        .unwrap();
        let arm = Arm::Left;
        let model = sim.model().clone();
        let look = crate::motion::pointing_down(Vector3::new(0.57, 0.08, table_z + 0.42));
        let q = model
            .arm(arm)
            .ik(&IkGoal::Pose(look), &NEUTRAL, &Default::default())
            .unwrap()
            .q;
        sim.set_joint_positions(arm, q.as_slice()).unwrap();
        let mut source = HandCamera {
            arm,
            config: LocateConfig {
                cube_size: 0.05,
                table_z,
                color: ColorTarget::Red,
                ..LocateConfig::default()
            },
            camera_name: "left hand".into(),
        };
        let got = source.locate(Some(&mut sim), &cube_mesh()).unwrap();
        // The cube mesh is centred on O: O lands on the cube's centre.
        let err = (got.X_BO.translation.vector - p_BCube.coords).norm();
        assert!(err < 0.01, "located {:?}, expected {p_BCube}", got.X_BO);
        assert_eq!(got.table_z, table_z);
        let PoseOrigin::Cube { p_BCube: c, yaw } = got.origin else {
            panic!("a cube source reports the cube");
        };
        assert!((c.z - p_BCube.z).abs() < 0.01, "{c}");
        // A quarter turn is ambiguous for a cube: the yaw is 0.3 rad up to pi/2.
        let d = (yaw - 0.3).rem_euclid(std::f64::consts::FRAC_PI_2);
        assert!(d.min(std::f64::consts::FRAC_PI_2 - d) < 0.05, "{yaw}");
    }
}
