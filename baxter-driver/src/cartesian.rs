//! Cartesian paths with MoveIt's `computeCartesianPath` semantics.
//!
//! The path starts at the pose of the start configuration and visits the waypoints in
//! order; each segment is cut into equal steps no longer than `eef_step` (position
//! interpolated linearly, orientation slerped), and each step is solved by IK seeded with
//! the previous step's solution. The path stops at the first step that fails or that jumps
//! in joint space, and reports the fraction achieved.

#![allow(non_snake_case)]

use nalgebra::{DVector, Isometry3, Translation3};
use thiserror::Error;

use crate::chain::Chain;
use crate::error::{IkError, KinematicsError};
use crate::ik::{IkGoal, IkOptions, IkSolver};

/// Parameters of [`compute_cartesian_path`].
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianOptions {
    /// Longest translation of one step (m, default 0.01).
    pub eef_step: f64,
    /// Largest rotation of one step (rad, default 0.05). MoveIt's one-argument form only
    /// limits translation; this keeps pure rotations from becoming a single jump.
    pub max_rotation_step: f64,
    /// MoveIt's relative jump threshold: a step whose joint-space distance exceeds this
    /// multiple of the mean step truncates the path there (0 disables; default 0).
    pub jump_threshold: f64,
    /// Absolute jump threshold: the largest change of any single joint in one step
    /// (rad or m; 0 disables; default 0.5 rad).
    pub max_joint_step: f64,
    /// IK parameters for each step (tolerance, time budget, restarts seed).
    pub ik: IkOptions,
}

impl Default for CartesianOptions {
    fn default() -> Self {
        Self {
            eef_step: 0.01,
            max_rotation_step: 0.05,
            jump_threshold: 0.0,
            max_joint_step: 0.5,
            ik: IkOptions::default(),
        }
    }
}

/// Why the path was cut short (the fraction tells how much was achieved).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PathStop {
    /// Every step was solved.
    Complete,
    /// IK failed at this step index (1-based, over all interpolated steps).
    IkFailed {
        /// Step index.
        step: usize,
        /// IK's best residual (m and rad).
        best_residual: f64,
    },
    /// A joint-space jump beyond a threshold at this step index.
    Jump {
        /// Step index.
        step: usize,
    },
}

/// Result of a Cartesian path computation.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianPath {
    /// Joint configurations, starting with the start configuration.
    pub joint_path: Vec<DVector<f64>>,
    /// The interpolated tip poses `X_RootTip` the joint path reaches (same length).
    pub poses: Vec<Isometry3<f64>>,
    /// Fraction of the interpolated steps achieved, in [0, 1].
    pub fraction: f64,
    /// Why the path ended.
    pub stop: PathStop,
}

/// Bad input to [`compute_cartesian_path`].
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PathError {
    /// No waypoints.
    #[error("no waypoints given; expected at least one target pose")]
    NoWaypoints,
    /// A waypoint with a non-finite number.
    #[error("waypoint {0} is not finite; expected finite poses")]
    BadWaypoint(usize),
    /// Options out of range.
    #[error("invalid Cartesian path options: {0}")]
    BadOptions(String),
    /// The start configuration is malformed or out of limits.
    #[error("start configuration rejected: {0}")]
    BadStart(KinematicsError),
    /// IK rejected its options.
    #[error("IK rejected the step: {0}")]
    Ik(IkError),
}

/// Interpolates the start pose and `waypoints` into steps (MoveIt's rule: per segment,
/// `n = max(⌈d/eef_step⌉, ⌈θ/max_rotation_step⌉, 1)` equal steps).
pub fn interpolate_waypoints(
    X_start: &Isometry3<f64>,
    waypoints: &[Isometry3<f64>],
    eef_step: f64,
    max_rotation_step: f64,
) -> Vec<Isometry3<f64>> {
    let mut out = Vec::new();
    let mut X_prev = *X_start;
    for X_next in waypoints {
        let d = (X_next.translation.vector - X_prev.translation.vector).norm();
        let th = X_prev.rotation.angle_to(&X_next.rotation);
        let n = ((d / eef_step).ceil().max((th / max_rotation_step).ceil()) as usize).max(1);
        for k in 1..=n {
            let s = k as f64 / n as f64;
            let p = X_prev
                .translation
                .vector
                .lerp(&X_next.translation.vector, s);
            let r = X_prev
                .rotation
                .try_slerp(&X_next.rotation, s, 1e-12)
                .unwrap_or(X_next.rotation);
            out.push(Isometry3::from_parts(Translation3::from(p), r));
        }
        X_prev = *X_next;
    }
    out
}

/// Computes a Cartesian path of the chain's tip from `start_q` through `waypoints`
/// (poses `X_RootTip`, in the chain's root frame).
pub fn compute_cartesian_path(
    chain: &Chain,
    start_q: &[f64],
    waypoints: &[Isometry3<f64>],
    opts: &CartesianOptions,
) -> Result<CartesianPath, PathError> {
    if waypoints.is_empty() {
        return Err(PathError::NoWaypoints);
    }
    for (i, X) in waypoints.iter().enumerate() {
        let ok = X.translation.vector.iter().all(|v| v.is_finite())
            && X.rotation.coords.iter().all(|v| v.is_finite());
        if !ok {
            return Err(PathError::BadWaypoint(i));
        }
    }
    for (name, v) in [
        ("eef_step", opts.eef_step),
        ("max_rotation_step", opts.max_rotation_step),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(PathError::BadOptions(format!(
                "{name} must be finite and > 0, got {v}"
            )));
        }
    }
    for (name, v) in [
        ("jump_threshold", opts.jump_threshold),
        ("max_joint_step", opts.max_joint_step),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(PathError::BadOptions(format!(
                "{name} must be finite and >= 0 (0 disables), got {v}"
            )));
        }
    }
    chain.check_limits(start_q).map_err(PathError::BadStart)?;
    let X_start = chain.fk_unchecked(start_q);
    let targets = interpolate_waypoints(&X_start, waypoints, opts.eef_step, opts.max_rotation_step);
    let total = targets.len();
    let mut solver = IkSolver::new(chain);
    let mut joint_path = vec![DVector::from_column_slice(start_q)];
    let mut poses = vec![X_start];
    let mut stop = PathStop::Complete;
    for (k, X) in targets.iter().enumerate() {
        let seed = joint_path
            .last()
            .map(|q| q.as_slice().to_vec())
            .unwrap_or_default();
        let ik_opts = IkOptions {
            seed: opts.ik.seed.wrapping_add(k as u64),
            ..opts.ik.clone()
        };
        match solver.solve(&IkGoal::Pose(*X), &seed, &ik_opts) {
            Ok(sol) => {
                if opts.max_joint_step > 0.0 {
                    let worst = sol
                        .q
                        .iter()
                        .zip(&seed)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    if worst > opts.max_joint_step {
                        stop = PathStop::Jump { step: k + 1 };
                        break;
                    }
                }
                joint_path.push(sol.q);
                poses.push(*X);
            }
            Err(IkError::Unreachable { best_residual }) => {
                stop = PathStop::IkFailed {
                    step: k + 1,
                    best_residual,
                };
                break;
            }
            Err(e) => return Err(PathError::Ik(e)),
        }
    }
    if opts.jump_threshold > 0.0 && joint_path.len() > 2 {
        let steps: Vec<f64> = joint_path
            .windows(2)
            .map(|w| (&w[1] - &w[0]).norm())
            .collect();
        let mean = steps.iter().sum::<f64>() / steps.len() as f64;
        if let Some(i) = steps.iter().position(|&d| d > opts.jump_threshold * mean) {
            joint_path.truncate(i + 1);
            poses.truncate(i + 1);
            stop = PathStop::Jump { step: i + 1 };
        }
    }
    Ok(CartesianPath {
        fraction: (joint_path.len() - 1) as f64 / total as f64,
        joint_path,
        poses,
        stop,
    })
}
