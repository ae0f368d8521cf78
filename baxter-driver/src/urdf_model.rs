//! Loading kinematic chains and collision primitives from URDF text (via `urdf-rs`).

#![allow(non_snake_case)]

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::chain::{AttachedFrame, Chain, JointInfo, JointKind};
use crate::error::ModelError;

/// A collision primitive of a link, in the link's frame.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum CollisionShape {
    /// Capsule: the segment `a`–`b` (m, link frame) swept by a sphere of `radius` (m).
    ///
    /// URDF cylinders become the capsule that contains them (same axis and radius),
    /// which is conservative by one radius at each end.
    Capsule {
        /// Segment start, link frame (m).
        a: Point3<f64>,
        /// Segment end, link frame (m).
        b: Point3<f64>,
        /// Radius (m).
        radius: f64,
    },
}

/// A parsed URDF: links, joints and collision primitives, ready to cut chains from.
#[derive(Debug, Clone)]
pub struct UrdfModel {
    robot: urdf_rs::Robot,
    /// link name → index of the joint whose child it is.
    parent_joint: HashMap<String, usize>,
}

impl UrdfModel {
    /// Parses URDF text.
    pub fn from_urdf_str(xml: &str) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(xml).map_err(|e| ModelError::Parse(e.to_string()))?;
        let parent_joint = robot
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.child.link.clone(), i))
            .collect();
        Ok(Self {
            robot,
            parent_joint,
        })
    }

    /// The robot's name attribute.
    pub fn name(&self) -> &str {
        &self.robot.name
    }

    /// All link names, in document order.
    pub fn link_names(&self) -> impl Iterator<Item = &str> {
        self.robot.links.iter().map(|l| l.name.as_str())
    }

    fn has_link(&self, name: &str) -> bool {
        self.robot.links.iter().any(|l| l.name == name)
    }

    /// Joint indices on the path root → link, or `None` if `root` is not an ancestor.
    fn path(&self, root: &str, link: &str) -> Option<Vec<usize>> {
        let mut out = Vec::new();
        let mut cur = link;
        while cur != root {
            let &j = self.parent_joint.get(cur)?;
            out.push(j);
            cur = &self.robot.joints[j].parent.link;
            if out.len() > self.robot.joints.len() {
                return None; // a cycle: not a tree
            }
        }
        out.reverse();
        Some(out)
    }

    fn origin(&self, j: usize) -> Result<Isometry3<f64>, ModelError> {
        let joint = &self.robot.joints[j];
        let xyz = joint.origin.xyz.0;
        let rpy = joint.origin.rpy.0;
        if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
            return Err(ModelError::BadOrigin(joint.name.clone()));
        }
        Ok(pose_from_xyz_rpy(xyz, rpy))
    }

    /// Cuts the serial chain from `root` to `tip`.
    ///
    /// Fixed joints are folded into the neighbouring movable joints; every link whose pose
    /// depends only on the chain's joints (links on the chain and links fixed to them, such as
    /// a hand camera) becomes a frame reachable with [`Chain::link_pose`].
    pub fn chain(&self, root: &str, tip: &str) -> Result<Chain, ModelError> {
        for l in [root, tip] {
            if !self.has_link(l) {
                return Err(ModelError::UnknownLink(l.to_string()));
            }
        }
        let path = self.path(root, tip).ok_or_else(|| ModelError::NotAChain {
            root: root.to_string(),
            tip: tip.to_string(),
        })?;
        let mut joints = Vec::new();
        let mut pre = Vec::new();
        let mut acc = Isometry3::identity();
        for &j in &path {
            let o = self.origin(j)?;
            let uj = &self.robot.joints[j];
            let kind = match uj.joint_type {
                urdf_rs::JointType::Fixed => {
                    acc *= o;
                    continue;
                }
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointKind::Revolute
                }
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                ref other => {
                    return Err(ModelError::UnsupportedJoint {
                        joint: uj.name.clone(),
                        kind: format!("{other:?}"),
                    });
                }
            };
            let a = uj.axis.xyz.0;
            let axis_v = Vector3::new(a[0], a[1], a[2]);
            let norm = axis_v.norm();
            if !norm.is_finite() || norm < 1e-12 {
                return Err(ModelError::BadAxis {
                    joint: uj.name.clone(),
                    axis: a,
                });
            }
            let (lower, upper) = if uj.joint_type == urdf_rs::JointType::Continuous {
                (-std::f64::consts::PI, std::f64::consts::PI)
            } else {
                (uj.limit.lower, uj.limit.upper)
            };
            let velocity = uj.limit.velocity;
            let usable = lower.is_finite()
                && upper.is_finite()
                && lower <= upper
                && velocity.is_finite()
                && velocity > 0.0;
            if !usable {
                return Err(ModelError::BadLimits {
                    joint: uj.name.clone(),
                    lower,
                    upper,
                    velocity,
                });
            }
            pre.push(acc * o);
            acc = Isometry3::identity();
            joints.push(JointInfo {
                name: uj.name.clone(),
                kind,
                axis: Unit::new_normalize(axis_v),
                lower,
                upper,
                velocity,
                effort: uj.limit.effort,
            });
        }
        let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
        let mut frames = Vec::new();
        for link in &self.robot.links {
            if let Some(f) = self.attach(root, &link.name, &names)? {
                frames.push(f);
            }
        }
        let tip_frame = frames
            .iter()
            .position(|f| f.name == tip)
            .ok_or_else(|| ModelError::UnknownLink(tip.to_string()))?;
        Ok(Chain {
            root: root.to_string(),
            tip: tip.to_string(),
            joints,
            pre,
            frames,
            tip_frame,
        })
    }

    /// The frame of `link` if it is rigidly attached to the chain with movable joints `names`.
    fn attach(
        &self,
        root: &str,
        link: &str,
        names: &[&str],
    ) -> Result<Option<AttachedFrame>, ModelError> {
        let Some(path) = self.path(root, link) else {
            return Ok(None);
        };
        let mut after = 0;
        let mut offset = Isometry3::identity();
        for &j in &path {
            let uj = &self.robot.joints[j];
            if uj.joint_type == urdf_rs::JointType::Fixed {
                offset *= self.origin(j)?;
            } else {
                if names.get(after) != Some(&uj.name.as_str()) {
                    return Ok(None);
                }
                after += 1;
                offset = Isometry3::identity();
            }
        }
        Ok(Some(AttachedFrame {
            name: link.to_string(),
            after,
            offset,
        }))
    }

    /// Collision primitives of `link` in its own frame (cylinders and capsules become
    /// capsules, spheres zero-length capsules; boxes and meshes are skipped: the capsule
    /// checker does not model them).
    pub fn collision_capsules(&self, link: &str) -> Result<Vec<CollisionShape>, ModelError> {
        let l = self
            .robot
            .links
            .iter()
            .find(|l| l.name == link)
            .ok_or_else(|| ModelError::UnknownLink(link.to_string()))?;
        let mut out = Vec::new();
        for c in &l.collision {
            let X = pose_from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0);
            let (half, radius) = match c.geometry {
                urdf_rs::Geometry::Cylinder { radius, length }
                | urdf_rs::Geometry::Capsule { radius, length } => (0.5 * length, radius),
                urdf_rs::Geometry::Sphere { radius } => (0.0, radius),
                _ => continue,
            };
            out.push(CollisionShape::Capsule {
                a: X * Point3::new(0.0, 0.0, -half),
                b: X * Point3::new(0.0, 0.0, half),
                radius,
            });
        }
        Ok(out)
    }
}

/// URDF origin convention: translation `xyz`, then fixed-axis roll-pitch-yaw
/// (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}
