//! Capsule self-collision and obstacle (table) checks for Baxter's two arms.
//!
//! Every link's URDF collision primitives become capsules ([`crate::urdf_model::CollisionShape`]).
//! Pairs that cannot collide or always touch are skipped, as MoveIt's SRDF would: links of
//! one arm with at most two movable joints between them, and pairs already in contact at
//! the neutral pose. Obstacles are axis-aligned boxes in `base` (a table is one).

#![allow(non_snake_case)]

use nalgebra::{Isometry3, Point3, Vector3};
use thiserror::Error;

use crate::chain::FrameId;
use crate::description::{Arm, BaxterModel, NEUTRAL};
use crate::error::{KinematicsError, ModelError};
use crate::trajectory::JointTrajectory;
use crate::urdf_model::CollisionShape;

/// A capsule: the segment `a`–`b` swept by a sphere of `radius` (m), in some frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// Segment start (m).
    pub a: Point3<f64>,
    /// Segment end (m).
    pub b: Point3<f64>,
    /// Radius (m), ≥ 0.
    pub radius: f64,
}

impl Capsule {
    /// The capsule moved by `X` (maps its frame into another).
    pub fn transformed(&self, X: &Isometry3<f64>) -> Capsule {
        Capsule {
            a: X * self.a,
            b: X * self.b,
            radius: self.radius,
        }
    }

    /// Signed distance between the surfaces (m): negative when they overlap.
    pub fn distance(&self, other: &Capsule) -> f64 {
        segment_distance(&self.a, &self.b, &other.a, &other.b) - self.radius - other.radius
    }

    /// Signed distance from the capsule's surface to an axis-aligned box (m).
    pub fn distance_to_box(&self, b: &AabbObstacle) -> f64 {
        // Distance from a point moving linearly to a convex set is convex in the
        // parameter: a golden-section search finds its minimum.
        let f = |t: f64| b.distance_to_point(&(self.a + (self.b - self.a) * t));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut x1 = hi - g * (hi - lo);
        let mut x2 = lo + g * (hi - lo);
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..48 {
            if f1 < f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
        f(0.0).min(f(1.0)).min(f1.min(f2)) - self.radius
    }
}

/// Closest distance between segments p1–q1 and p2–q2 (Ericson, *Real-Time Collision Detection*, 5.1.9).
pub fn segment_distance(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let eps = 1e-18;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    (c1 - c2).norm()
}

/// An axis-aligned box obstacle in `base` (m), e.g. a table.
#[derive(Debug, Clone, PartialEq)]
pub struct AabbObstacle {
    /// Name reported in collisions (e.g. `"table"`).
    pub name: String,
    /// Minimum corner in `base` (m).
    pub min_B: Point3<f64>,
    /// Maximum corner in `base` (m).
    pub max_B: Point3<f64>,
}

impl AabbObstacle {
    /// A table: top surface at height `top_z` (m, in `base`), spanning x in `[x_min, x_max]`,
    /// y in `[y_min, y_max]`, 5 cm thick.
    pub fn table(top_z: f64, x_min: f64, x_max: f64, y_min: f64, y_max: f64) -> Self {
        Self {
            name: "table".to_string(),
            min_B: Point3::new(x_min, y_min, top_z - 0.05),
            max_B: Point3::new(x_max, y_max, top_z),
        }
    }

    /// Euclidean distance from `p_B` to the box (0 inside).
    pub fn distance_to_point(&self, p_B: &Point3<f64>) -> f64 {
        let d = Vector3::new(
            (self.min_B.x - p_B.x).max(p_B.x - self.max_B.x).max(0.0),
            (self.min_B.y - p_B.y).max(p_B.y - self.max_B.y).max(0.0),
            (self.min_B.z - p_B.z).max(p_B.z - self.max_B.z).max(0.0),
        );
        d.norm()
    }
}

/// A collision found by the checker.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// Two bodies closer than the margin at one configuration.
    #[error(
        "`{link_a}` and `{link_b}` collide (signed distance {distance:.4} m, margin {margin} m); expected clearance above the margin"
    )]
    InContact {
        /// First link (or obstacle) name.
        link_a: String,
        /// Second link (or obstacle) name.
        link_b: String,
        /// Signed surface distance (m), negative = overlap.
        distance: f64,
        /// The margin checked against (m).
        margin: f64,
    },
    /// A trajectory collides at a time.
    #[error(
        "trajectory collides at t = {time_s:.3} s: `{link_a}` and `{link_b}` (signed distance {distance:.4} m)"
    )]
    Trajectory {
        /// First link (or obstacle) name.
        link_a: String,
        /// Second link (or obstacle) name.
        link_b: String,
        /// Time of the first colliding sample (s).
        time_s: f64,
        /// Signed surface distance (m).
        distance: f64,
    },
    /// A joint vector is malformed.
    #[error("configuration rejected: {0}")]
    Kinematics(#[from] KinematicsError),
    /// A clearance margin that is negative or not finite.
    #[error("collision margin must be finite and >= 0 m, got {0}")]
    BadMargin(f64),
    /// The trajectory's joint names do not belong to the arm.
    #[error("trajectory joints {got:?} do not match the arm's joints {expected:?}")]
    WrongJoints {
        /// The arm's joint names.
        expected: Vec<String>,
        /// The trajectory's joint names.
        got: Vec<String>,
    },
}

#[derive(Debug, Clone)]
struct Body {
    link: String,
    /// `None`: fixed to `base` (torso); otherwise the arm and the frame in its chain.
    arm: Option<(Arm, FrameId, usize)>,
    X_BL_fixed: Isometry3<f64>,
    capsule_L: Capsule,
}

/// Capsule model of Baxter's torso and arms, with box obstacles.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    model: BaxterModel,
    bodies: Vec<Body>,
    pairs: Vec<(usize, usize)>,
    obstacles: Vec<AabbObstacle>,
    margin: f64,
}

impl CollisionModel {
    /// Builds the capsule model from the description's collision primitives.
    pub fn new(model: &BaxterModel) -> Result<Self, ModelError> {
        let mut bodies = Vec::new();
        let left = model.arm(Arm::Left);
        for name in left.frame_names() {
            let id = left
                .frame_id(name)
                .map_err(|_| ModelError::UnknownLink(name.into()))?;
            if left.frame_dof(id) == 0 {
                let X = left
                    .frame_pose(&NEUTRAL, id)
                    .map_err(|_| ModelError::UnknownLink(name.into()))?;
                push_capsules(model, name, None, X, &mut bodies)?;
            }
        }
        for arm in Arm::BOTH {
            let c = model.arm(arm);
            for name in c.frame_names() {
                let id = c
                    .frame_id(name)
                    .map_err(|_| ModelError::UnknownLink(name.into()))?;
                let dof = c.frame_dof(id);
                if dof > 0 {
                    push_capsules(
                        model,
                        name,
                        Some((arm, id, dof)),
                        Isometry3::identity(),
                        &mut bodies,
                    )?;
                }
            }
        }
        let mut me = Self {
            model: model.clone(),
            bodies,
            pairs: Vec::new(),
            obstacles: Vec::new(),
            margin: 0.0,
        };
        let world = me
            .capsules_in_base(&NEUTRAL, &NEUTRAL)
            .map_err(|_| ModelError::UnknownLink("arm".into()))?;
        for i in 0..me.bodies.len() {
            for j in (i + 1)..me.bodies.len() {
                let (a, b) = (&me.bodies[i], &me.bodies[j]);
                if a.link == b.link {
                    continue;
                }
                let dof = |x: &Body| x.arm.map_or((None, 0), |(arm, _, d)| (Some(arm), d));
                let (arm_a, da) = dof(a);
                let (arm_b, db) = dof(b);
                let same_arm = arm_a.is_none() || arm_b.is_none() || arm_a == arm_b;
                if same_arm && da.abs_diff(db) <= 2 {
                    continue;
                }
                if world[i].distance(&world[j]) <= 0.0 {
                    continue;
                }
                me.pairs.push((i, j));
            }
        }
        Ok(me)
    }

    /// Adds a box obstacle (e.g. [`AabbObstacle::table`]).
    pub fn with_obstacle(mut self, obstacle: AabbObstacle) -> Self {
        self.obstacles.push(obstacle);
        self
    }

    /// Requires this clearance (m, finite and ≥ 0) between every checked pair (default 0).
    pub fn with_margin(mut self, margin: f64) -> Result<Self, CollisionError> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(CollisionError::BadMargin(margin));
        }
        self.margin = margin;
        Ok(self)
    }

    /// Link pairs that are checked against each other.
    pub fn checked_pairs(&self) -> Vec<(&str, &str)> {
        self.pairs
            .iter()
            .map(|&(i, j)| (self.bodies[i].link.as_str(), self.bodies[j].link.as_str()))
            .collect()
    }

    /// All capsules in `base` for the two arms' configurations.
    pub fn capsules_in_base(
        &self,
        q_left: &[f64],
        q_right: &[f64],
    ) -> Result<Vec<Capsule>, KinematicsError> {
        let mut poses = [Vec::new(), Vec::new()];
        self.model
            .arm(Arm::Left)
            .all_frame_poses(q_left, &mut poses[0])?;
        self.model
            .arm(Arm::Right)
            .all_frame_poses(q_right, &mut poses[1])?;
        Ok(self
            .bodies
            .iter()
            .map(|b| match b.arm {
                None => b.capsule_L.transformed(&b.X_BL_fixed),
                Some((arm, id, _)) => {
                    let k = usize::from(arm == Arm::Right);
                    b.capsule_L.transformed(&poses[k][id.0])
                }
            })
            .collect())
    }

    /// Checks one configuration of both arms; the first pair closer than the margin is an error.
    pub fn check_state(&self, q_left: &[f64], q_right: &[f64]) -> Result<(), CollisionError> {
        let caps = self.capsules_in_base(q_left, q_right)?;
        for &(i, j) in &self.pairs {
            let d = caps[i].distance(&caps[j]);
            if d < self.margin {
                return Err(CollisionError::InContact {
                    link_a: self.bodies[i].link.clone(),
                    link_b: self.bodies[j].link.clone(),
                    distance: d,
                    margin: self.margin,
                });
            }
        }
        for o in &self.obstacles {
            for (i, b) in self.bodies.iter().enumerate() {
                if b.arm.is_none() {
                    continue; // the torso stands on its own pedestal, not on the table
                }
                let d = caps[i].distance_to_box(o);
                if d < self.margin {
                    return Err(CollisionError::InContact {
                        link_a: b.link.clone(),
                        link_b: o.name.clone(),
                        distance: d,
                        margin: self.margin,
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks every sample of `trajectory` for `arm`, the other arm held at `q_other`.
    pub fn check_trajectory(
        &self,
        arm: Arm,
        trajectory: &JointTrajectory,
        q_other: &[f64],
    ) -> Result<(), CollisionError> {
        let expected = self.model.arm(arm).joint_names();
        if trajectory.joint_names != expected {
            return Err(CollisionError::WrongJoints {
                expected,
                got: trajectory.joint_names.clone(),
            });
        }
        for p in &trajectory.points {
            let q = p.positions.as_slice();
            let r = match arm {
                Arm::Left => self.check_state(q, q_other),
                Arm::Right => self.check_state(q_other, q),
            };
            match r {
                Ok(()) => {}
                Err(CollisionError::InContact {
                    link_a,
                    link_b,
                    distance,
                    ..
                }) => {
                    return Err(CollisionError::Trajectory {
                        link_a,
                        link_b,
                        time_s: p.time_s,
                        distance,
                    });
                }
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }
}

fn push_capsules(
    model: &BaxterModel,
    link: &str,
    arm: Option<(Arm, FrameId, usize)>,
    X_BL_fixed: Isometry3<f64>,
    out: &mut Vec<Body>,
) -> Result<(), ModelError> {
    for shape in model.urdf().collision_capsules(link)? {
        let CollisionShape::Capsule { a, b, radius } = shape;
        out.push(Body {
            link: link.to_string(),
            arm,
            X_BL_fixed,
            capsule_L: Capsule { a, b, radius },
        });
    }
    Ok(())
}
