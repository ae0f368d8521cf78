//! What a pick can fail with, and why a single grasp was not executed.

use baxter_driver::{RobotError, SimError};
use grasp_planner::PlanError;
use thiserror::Error;

/// Why a pick failed as a whole.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PickError {
    /// A numeric field of the pick's set-up out of range, named by its path in
    /// [`crate::PickSetup`] (e.g. `sequence.lift_m`).
    #[error("{field} must be {expected}, got {value}")]
    InvalidField {
        /// The field's path, e.g. `exec.max_attempts`.
        field: &'static str,
        /// What it must be, e.g. `a finite distance >= 0 m`.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// An input the pick cannot use (a collision model that cannot be built, an image of the
    /// wrong size, an overhead pose out of reach): the message says which and why.
    #[error("invalid parameter: {0}")]
    BadParameter(String),
    /// cube-vision found no usable cube in the image.
    #[error("no cube located in {image}: {reason}")]
    CubeNotFound {
        /// The image (file name or `hand camera`).
        image: String,
        /// cube-vision's explanation.
        reason: String,
    },
    /// The object's frame did not arrive from the robot's transform tree (`/tf` over ROS).
    #[error("object frame `{frame}` not available on /tf: {reason}")]
    TfFrame {
        /// The frame (`--tf-frame`).
        frame: String,
        /// What was awaited and which frames did arrive.
        reason: String,
    },
    /// The pose source reads the robot (its camera or its transform tree) and was given none.
    #[error("{source_kind} needs a robot to read, and none was given")]
    NeedsRobot {
        /// The source, e.g. `the hand camera`.
        source_kind: &'static str,
    },
    /// The grasp planner refused its configuration.
    #[error("grasp planning: {0}")]
    Plan(#[from] PlanError),
    /// Planning found no grasp on the object.
    #[error("no grasp planned on {object}: {reason}")]
    NoGrasps {
        /// Object name.
        object: String,
        /// The planner's message.
        reason: String,
    },
    /// No grasp has a feasible sequence; the arm did not move.
    #[error(
        "none of the {count} grasps has a reachable, collision-free sequence, so the arm did not move: {summary}"
    )]
    NoExecutableGrasp {
        /// Grasps considered.
        count: usize,
        /// Each grasp's rejection, one clause each.
        summary: String,
    },
    /// Every attempt failed verification (missed, wrong width or dropped).
    #[error("{attempts} attempt(s) failed and no grasp is left within the limit: {summary}")]
    AttemptsExhausted {
        /// Attempts executed.
        attempts: usize,
        /// Each grasp's rejection, one clause each.
        summary: String,
    },
    /// The driver failed mid-sequence; the arm was stopped where it was.
    #[error(
        "robot error during `{stage}` (attempt {attempt}): {source}; the arm was stopped ({stop})"
    )]
    Robot {
        /// The waypoint or gripper action under way.
        stage: String,
        /// 1-based attempt.
        attempt: usize,
        /// The driver's error.
        source: RobotError,
        /// What the safe stop returned (`stop() ok` or its error).
        stop: String,
    },
    /// The simulation could not be set up.
    #[error("simulation set-up: {0}")]
    Sim(#[from] SimError),
}

impl PickError {
    /// A driver error before anything moved (connecting, enabling, reading the robot):
    /// [`PickError::Robot`] at `stage`, attempt 0, with nothing to stop.
    pub fn before_motion(stage: impl Into<String>, source: RobotError) -> Self {
        PickError::Robot {
            stage: stage.into(),
            attempt: 0,
            source,
            stop: "nothing was moving".into(),
        }
    }
}

/// Why one grasp was not executed, or why its execution was abandoned.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Rejection {
    /// No IK solution within the joint limits for a waypoint.
    Unreachable {
        /// Waypoint name.
        waypoint: &'static str,
        /// IK's best residual (m and rad stacked).
        best_residual: f64,
    },
    /// A straight-line segment could not be completed.
    PathIncomplete {
        /// Segment name (its end waypoint).
        segment: &'static str,
        /// Fraction achieved, in [0, 1).
        fraction: f64,
        /// Why it ended (IK failure or joint jump).
        why: String,
    },
    /// A segment's trajectory collides (arm with itself or the table).
    Collision {
        /// Segment name.
        segment: &'static str,
        /// The checker's message.
        detail: String,
    },
    /// A planning call refused its input (a bug-level condition, reported not hidden).
    Planning {
        /// Segment name.
        segment: &'static str,
        /// The message.
        detail: String,
    },
    /// The gripper closed without an object.
    Missed {
        /// Reported opening (m).
        width_m: f64,
    },
    /// The gripper holds something at a width inconsistent with the grasp.
    WidthMismatch {
        /// Reported opening (m).
        width_m: f64,
        /// The grasp's width (m).
        expected_m: f64,
        /// Allowed difference (m).
        tolerance_m: f64,
    },
    /// The object was lost after the lift.
    Dropped {
        /// Segment after which the gripper no longer held it.
        segment: &'static str,
    },
    /// Not tried: the attempt limit was reached first.
    AttemptLimit {
        /// The limit.
        max_attempts: usize,
    },
}

impl Rejection {
    /// A stable machine-readable name.
    pub fn kind(&self) -> &'static str {
        match self {
            Rejection::Unreachable { .. } => "unreachable",
            Rejection::PathIncomplete { .. } => "path_incomplete",
            Rejection::Collision { .. } => "collision",
            Rejection::Planning { .. } => "planning_error",
            Rejection::Missed { .. } => "missed",
            Rejection::WidthMismatch { .. } => "width_mismatch",
            Rejection::Dropped { .. } => "dropped",
            Rejection::AttemptLimit { .. } => "attempt_limit",
        }
    }

    /// Whether the grasp was executed (and failed verification) rather than rejected in planning.
    pub fn was_executed(&self) -> bool {
        matches!(
            self,
            Rejection::Missed { .. } | Rejection::WidthMismatch { .. } | Rejection::Dropped { .. }
        )
    }
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::Unreachable {
                waypoint,
                best_residual,
            } => write!(
                f,
                "no IK solution within the joint limits for `{waypoint}` (best residual {best_residual:.4})"
            ),
            Rejection::PathIncomplete {
                segment,
                fraction,
                why,
            } => write!(
                f,
                "straight line to `{segment}` only {:.0} % feasible ({why})",
                100.0 * fraction
            ),
            Rejection::Collision { segment, detail } => {
                write!(f, "motion to `{segment}` collides: {detail}")
            }
            Rejection::Planning { segment, detail } => {
                write!(f, "planning `{segment}` failed: {detail}")
            }
            Rejection::Missed { width_m } => write!(
                f,
                "gripper closed to {:.1} mm and reported `missed` (no object between the fingers)",
                width_m * 1e3
            ),
            Rejection::WidthMismatch {
                width_m,
                expected_m,
                tolerance_m,
            } => write!(
                f,
                "gripper holds at {:.1} mm, expected {:.1} mm +/- {:.1} mm for this grasp",
                width_m * 1e3,
                expected_m * 1e3,
                tolerance_m * 1e3
            ),
            Rejection::Dropped { segment } => {
                write!(f, "gripper no longer holding after `{segment}`")
            }
            Rejection::AttemptLimit { max_attempts } => {
                write!(
                    f,
                    "not tried: the limit of {max_attempts} attempt(s) was reached"
                )
            }
        }
    }
}

/// One clause per rejected grasp, `#i: reason; #j: reason`.
pub fn summarize(rejected: &[(usize, Rejection)]) -> String {
    rejected
        .iter()
        .map(|(i, r)| format!("#{}: {r}", i + 1))
        .collect::<Vec<_>>()
        .join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_driver_error_before_motion_says_nothing_was_moving() {
        let e = PickError::before_motion("enable", RobotError::EStop);
        assert_eq!(
            e.to_string(),
            "robot error during `enable` (attempt 0): robot is e-stopped; expected a reset \
             before commanding; the arm was stopped (nothing was moving)"
        );
    }

    #[test]
    fn a_missing_tf_frame_names_the_frame() {
        let e = PickError::TfFrame {
            frame: "pawn".into(),
            reason: "waited 5.0 s".into(),
        };
        assert_eq!(
            e.to_string(),
            "object frame `pawn` not available on /tf: waited 5.0 s"
        );
    }

    #[test]
    fn summary_numbers_grasps_from_one() {
        let s = summarize(&[
            (
                0,
                Rejection::Unreachable {
                    waypoint: "grasp",
                    best_residual: 0.1,
                },
            ),
            (2, Rejection::Missed { width_m: 0.0 }),
        ]);
        assert!(s.starts_with("#1: no IK solution"), "{s}");
        assert!(s.contains("; #3: gripper closed to 0.0 mm"), "{s}");
        assert!(Rejection::Missed { width_m: 0.0 }.was_executed());
        assert_eq!(
            Rejection::AttemptLimit { max_attempts: 3 }.kind(),
            "attempt_limit"
        );
    }
}
