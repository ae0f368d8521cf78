//! Planning one grasp's whole sequence before anything moves: IK within the joint limits for
//! every waypoint, straight-line (Cartesian) segments between them, time parametrisation and
//! collision checks of every trajectory sample (arm against itself, the other arm and the table).

use std::f64::consts::PI;
use std::time::Duration;

use baxter_driver::cartesian::{CartesianOptions, PathStop, compute_cartesian_path};
use baxter_driver::collision::CollisionModel;
use baxter_driver::ik::{IkGoal, IkOptions};
use baxter_driver::trajectory::{JointTrajectory, TimingOptions, time_parametrize};
use baxter_driver::{Arm, Chain, IkError, NEUTRAL};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::{PickError, Rejection};
use crate::sequence::{SequenceParams, WAYPOINTS};
use grasp_planner::sub_seed;

/// Solver and timing parameters of the motion planning.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionOptions {
    /// IK for waypoints. The default caps iterations (4,000) with a generous time budget, so
    /// results depend on the seed only, not on the machine's load.
    pub ik: IkOptions,
    /// Cartesian segments (1 cm steps, 0.5 rad largest joint step).
    pub cartesian: CartesianOptions,
    /// Time parametrisation (default half the velocity limits, 1 rad/s^2, 100 Hz).
    pub timing: TimingOptions,
    /// Further IK solutions tried for the pre-grasp when the first one's sequence fails
    /// (default 6).
    pub ik_alternatives: usize,
}

impl Default for MotionOptions {
    fn default() -> Self {
        let ik = IkOptions {
            time_budget: Duration::from_secs(2),
            max_iterations: 4_000,
            ..IkOptions::default()
        };
        Self {
            cartesian: CartesianOptions {
                ik: IkOptions {
                    max_iterations: 600,
                    ..ik.clone()
                },
                ..CartesianOptions::default()
            },
            ik,
            timing: TimingOptions {
                velocity_scale: 0.5,
                acceleration_limit: 1.0,
                sample_period_s: 0.01,
            },
            ik_alternatives: 6,
        }
    }
}

/// One timed motion of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The waypoint it ends at.
    pub name: &'static str,
    /// Whether it is a straight line of the gripper (else a joint-space move).
    pub cartesian: bool,
    /// The trajectory, collision-checked.
    pub trajectory: JointTrajectory,
    /// The gripper pose at its end, `X_BE`.
    pub X_BE_end: Isometry3<f64>,
}

impl Segment {
    /// The final configuration (rad).
    pub fn q_end(&self) -> DVector<f64> {
        self.trajectory
            .points
            .last()
            .map(|p| p.positions.clone())
            .unwrap_or_else(|| DVector::zeros(7))
    }
}

/// A grasp's planned sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspMotion {
    /// The executed grasp pose in base.
    pub X_BE: Isometry3<f64>,
    /// Whether G was turned half a turn about its approach axis (the fingers swapped, which a
    /// symmetric parallel gripper allows) because the planner's frame was not executable.
    pub flipped: bool,
    /// Overhead to `pre_grasp` (joint move), then the Cartesian segments to `grasp`, `lift`,
    /// `over`, `place` and `retreat`.
    pub segments: Vec<Segment>,
    /// `grasp` back to `pre_grasp` along the approach line (when verification fails).
    pub back_off: Segment,
}

/// Plans motions of one arm against a fixed collision scene.
#[derive(Debug, Clone)]
pub struct MotionPlanner<'a> {
    /// The arm.
    pub arm: Arm,
    /// Its chain `base` to gripper.
    pub chain: &'a Chain,
    /// Self-collision and table model.
    pub collision: &'a CollisionModel,
    /// The other arm's configuration, held during the checks (rad).
    pub q_other: Vec<f64>,
    /// Solver options.
    pub options: MotionOptions,
}

/// Gripper pointing straight down (G's z along base -z) at `p` (m, base), G's y along base y.
pub fn pointing_down(p: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

/// The default overhead position of each arm's gripper (m, base): 0.65 m ahead, 0.35 m to the
/// arm's side, 0.10 m up, pointing down.
pub fn default_overhead(arm: Arm) -> Vector3<f64> {
    let side = if arm == Arm::Left { 1.0 } else { -1.0 };
    Vector3::new(0.65, 0.35 * side, 0.10)
}

impl<'a> MotionPlanner<'a> {
    /// IK for `X_BE` from `seed`.
    ///
    /// # Errors
    /// [`Rejection::Unreachable`] (or `Planning` for refused input) named `waypoint`.
    pub fn ik(
        &self,
        X_BE: &Isometry3<f64>,
        seed: &[f64],
        waypoint: &'static str,
    ) -> Result<DVector<f64>, Rejection> {
        match self.chain.ik(&IkGoal::Pose(*X_BE), seed, &self.options.ik) {
            Ok(s) => Ok(s.q),
            Err(IkError::Unreachable { best_residual }) => Err(Rejection::Unreachable {
                waypoint,
                best_residual,
            }),
            Err(e) => Err(Rejection::Planning {
                segment: waypoint,
                detail: e.to_string(),
            }),
        }
    }

    /// The overhead configuration for a gripper position `p_BE` (pointing down), IK from the
    /// neutral pose.
    ///
    /// # Errors
    /// [`PickError::BadParameter`] when it is not reachable.
    pub fn overhead(&self, p_BE: Vector3<f64>) -> Result<DVector<f64>, PickError> {
        self.ik(&pointing_down(p_BE), &NEUTRAL, "overhead")
            .map_err(|r| {
                PickError::BadParameter(format!(
                    "overhead pose at [{:.3}, {:.3}, {:.3}] m: {r}",
                    p_BE.x, p_BE.y, p_BE.z
                ))
            })
    }

    fn timed(
        &self,
        path: &[DVector<f64>],
        name: &'static str,
    ) -> Result<JointTrajectory, Rejection> {
        let traj = time_parametrize(self.chain, path, &self.options.timing).map_err(|e| {
            Rejection::Planning {
                segment: name,
                detail: e.to_string(),
            }
        })?;
        self.collision
            .check_trajectory(self.arm, &traj, &self.q_other)
            .map_err(|e| Rejection::Collision {
                segment: name,
                detail: e.to_string(),
            })?;
        Ok(traj)
    }

    /// A collision-checked joint-space move from `q_from` to `q_to`.
    ///
    /// # Errors
    /// [`Rejection::Collision`] or `Planning`.
    pub fn joint_move(
        &self,
        q_from: &DVector<f64>,
        q_to: &DVector<f64>,
        name: &'static str,
    ) -> Result<Segment, Rejection> {
        let trajectory = self.timed(&[q_from.clone(), q_to.clone()], name)?;
        Ok(Segment {
            name,
            cartesian: false,
            trajectory,
            X_BE_end: self.chain.fk_unchecked(q_to.as_slice()),
        })
    }

    /// A collision-checked straight line of the gripper from `q_from` to `X_BE`.
    ///
    /// # Errors
    /// [`Rejection::PathIncomplete`], `Collision` or `Planning`.
    pub fn line(
        &self,
        q_from: &DVector<f64>,
        X_BE: &Isometry3<f64>,
        name: &'static str,
    ) -> Result<(Segment, Vec<DVector<f64>>), Rejection> {
        let path = compute_cartesian_path(
            self.chain,
            q_from.as_slice(),
            &[*X_BE],
            &self.options.cartesian,
        )
        .map_err(|e| Rejection::Planning {
            segment: name,
            detail: e.to_string(),
        })?;
        if path.fraction < 1.0 {
            let why = match path.stop {
                PathStop::IkFailed {
                    step,
                    best_residual,
                } => format!("IK failed at step {step} (best residual {best_residual:.4})"),
                PathStop::Jump { step } => format!("joint-space jump at step {step}"),
                _ => "stopped early".to_string(),
            };
            return Err(Rejection::PathIncomplete {
                segment: name,
                fraction: path.fraction,
                why,
            });
        }
        let trajectory = self.timed(&path.joint_path, name)?;
        Ok((
            Segment {
                name,
                cartesian: true,
                trajectory,
                X_BE_end: *X_BE,
            },
            path.joint_path,
        ))
    }

    /// Plans the whole sequence for the grasp `X_BE` on an object at `X_BO`, starting at the
    /// overhead configuration `q_overhead`. When the planner's frame fails, the frame turned half
    /// a turn about its approach (fingers swapped) is tried; the first frame's reason is kept.
    ///
    /// # Errors
    /// The first [`Rejection`] met along the sequence.
    pub fn plan_grasp(
        &self,
        q_overhead: &DVector<f64>,
        X_BO: &Isometry3<f64>,
        X_BE: &Isometry3<f64>,
        sequence: &SequenceParams,
    ) -> Result<GraspMotion, Rejection> {
        match self.plan_frame(q_overhead, X_BO, X_BE, sequence, false) {
            Ok(m) => Ok(m),
            Err(first) => {
                let turned = X_BE * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI);
                self.plan_frame(q_overhead, X_BO, &turned, sequence, true)
                    .map_err(|_| first)
            }
        }
    }

    /// Configurations reaching `X_BE`: the IK solution from `seed` first, then solutions from
    /// deterministic pseudo-random seeds (the arm is redundant: other elbow positions can
    /// clear the table where the first cannot), distinct by at least 0.2 rad.
    fn ik_alternatives(
        &self,
        X_BE: &Isometry3<f64>,
        seed: &DVector<f64>,
        waypoint: &'static str,
    ) -> (Vec<DVector<f64>>, Option<Rejection>) {
        let mut out: Vec<DVector<f64>> = Vec::new();
        let mut first_err = None;
        let lower = self.chain.lower_limits();
        let upper = self.chain.upper_limits();
        for k in 0..=self.options.ik_alternatives {
            let s: Vec<f64> = if k == 0 {
                seed.iter().copied().collect()
            } else {
                (0..lower.len())
                    .map(|i| {
                        let u = sub_seed(self.options.ik.seed, (k * 16 + i) as u64) as f64
                            / u64::MAX as f64;
                        lower[i] + (upper[i] - lower[i]) * u
                    })
                    .collect()
            };
            match self.ik(X_BE, &s, waypoint) {
                Ok(q) => {
                    if out.iter().all(|p| (p - &q).amax() > 0.2) {
                        out.push(q);
                    }
                }
                Err(r) => {
                    first_err.get_or_insert(r);
                }
            }
        }
        (out, first_err)
    }

    fn plan_frame(
        &self,
        q_overhead: &DVector<f64>,
        X_BO: &Isometry3<f64>,
        X_BE: &Isometry3<f64>,
        sequence: &SequenceParams,
        flipped: bool,
    ) -> Result<GraspMotion, Rejection> {
        let poses = sequence.poses(X_BO, X_BE);
        let (starts, ik_err) = self.ik_alternatives(&poses[0], q_overhead, WAYPOINTS[0]);
        let mut first: Option<Rejection> = None;
        for q_pre in starts {
            match self.plan_from(q_overhead, q_pre, &poses, flipped, X_BE) {
                Ok(m) => return Ok(m),
                Err(r) => {
                    first.get_or_insert(r);
                }
            }
        }
        Err(first.or(ik_err).unwrap_or(Rejection::Planning {
            segment: WAYPOINTS[0],
            detail: "no IK attempt was made".into(),
        }))
    }

    fn plan_from(
        &self,
        q_overhead: &DVector<f64>,
        q_pre: DVector<f64>,
        poses: &[Isometry3<f64>; 6],
        flipped: bool,
        X_BE: &Isometry3<f64>,
    ) -> Result<GraspMotion, Rejection> {
        let mut segments = vec![self.joint_move(q_overhead, &q_pre, WAYPOINTS[0])?];
        let mut q = q_pre;
        let mut back_off = None;
        for (k, X) in poses.iter().enumerate().skip(1) {
            let (seg, joint_path) = self.line(&q, X, WAYPOINTS[k])?;
            if k == 1 {
                let reversed: Vec<DVector<f64>> = joint_path.into_iter().rev().collect();
                let trajectory = self.timed(&reversed, "back_off")?;
                back_off = Some(Segment {
                    name: "back_off",
                    cartesian: true,
                    trajectory,
                    X_BE_end: poses[0],
                });
            }
            q = seg.q_end();
            segments.push(seg);
        }
        let back_off = back_off.ok_or(Rejection::Planning {
            segment: "back_off",
            detail: "no approach segment".into(),
        })?;
        Ok(GraspMotion {
            X_BE: *X_BE,
            flipped,
            segments,
            back_off,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use baxter_driver::BaxterModel;
    use baxter_driver::collision::AabbObstacle;

    fn setup() -> (BaxterModel, CollisionModel) {
        let model = BaxterModel::new().unwrap();
        let collision = CollisionModel::new(&model)
            .unwrap()
            .with_obstacle(AabbObstacle::table(-0.2, 0.4, 1.2, -0.9, 0.9));
        (model, collision)
    }

    #[test]
    fn a_grasp_in_front_plans_and_a_far_one_is_unreachable() {
        let (model, collision) = setup();
        let planner = MotionPlanner {
            arm: Arm::Left,
            chain: model.arm(Arm::Left),
            collision: &collision,
            q_other: NEUTRAL.to_vec(),
            options: MotionOptions::default(),
        };
        let q0 = planner.overhead(default_overhead(Arm::Left)).unwrap();
        let X_BO = Isometry3::translation(0.7, 0.3, -0.2);
        let X_BE = pointing_down(Vector3::new(0.7, 0.3, -0.15));
        let m = planner
            .plan_grasp(&q0, &X_BO, &X_BE, &SequenceParams::default())
            .unwrap();
        let names: Vec<&str> = m.segments.iter().map(|s| s.name).collect();
        assert_eq!(names, WAYPOINTS);
        for s in &m.segments {
            let X = model.arm(Arm::Left).fk_unchecked(s.q_end().as_slice());
            assert!(
                (X.translation.vector - s.X_BE_end.translation.vector).norm() < 1e-4,
                "{}",
                s.name
            );
        }
        // Back-off ends where the approach began.
        let X = model
            .arm(Arm::Left)
            .fk_unchecked(m.back_off.q_end().as_slice());
        assert!((X.translation.z - 0.05).abs() < 1e-4);

        let far = Isometry3::translation(2.0, 0.3, -0.2);
        let r = planner
            .plan_grasp(
                &q0,
                &far,
                &(far * Isometry3::translation(0.0, 0.0, 0.05)),
                &SequenceParams::default(),
            )
            .unwrap_err();
        assert!(
            matches!(
                r,
                Rejection::Unreachable {
                    waypoint: "pre_grasp",
                    ..
                }
            ),
            "{r:?}"
        );
    }

    #[test]
    fn a_grasp_below_the_table_collides() {
        let (model, collision) = setup();
        let planner = MotionPlanner {
            arm: Arm::Left,
            chain: model.arm(Arm::Left),
            collision: &collision,
            q_other: NEUTRAL.to_vec(),
            options: MotionOptions::default(),
        };
        let q0 = planner.overhead(default_overhead(Arm::Left)).unwrap();
        let X_BO = Isometry3::translation(0.7, 0.3, -0.3);
        let X_BE = pointing_down(Vector3::new(0.7, 0.3, -0.25));
        let r = planner
            .plan_grasp(&q0, &X_BO, &X_BE, &SequenceParams::default())
            .unwrap_err();
        assert!(
            matches!(
                r,
                Rejection::Collision {
                    segment: "grasp",
                    ..
                }
            ),
            "{r:?}"
        );
        assert!(r.to_string().contains("table"), "{r}");
    }
}
