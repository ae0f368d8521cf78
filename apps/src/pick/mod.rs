//! What `pick` and `demo` add to baxter-pick: the `--backend` choice, pose and grasp files,
//! the JSON report, the picture of the arm's path, and exit codes for baxter-pick's errors.
//!
//! - [`backend`]: `--backend sim|ros` and `--arm`; connecting `RosBaxter` (feature `ros`).
//! - [`pose`]: the object's pose `X_BO` in Baxter's `base` frame B from a JSON file.
//! - [`grasps`]: grasps `X_OG` from the planner's JSON.
//! - [`report`], [`svg`]: the JSON report and the picture of the arm's path.
//!
//! Frames: B is `base`, O the object, G the planner's grasp frame, E the gripper's endpoint
//! (the pads' centre): `X_BE = X_BO * X_OG * X_GE`, `X_GE` the tool offset back along G's z.

pub mod backend;
pub mod grasps;
pub mod pose;
pub mod report;
pub mod svg;

use baxter_pick::PickError;

use crate::error::AppError;

/// The CLI flag that sets a baxter-pick set-up field (`PickError::InvalidField`'s path).
fn flag_of(field: &'static str) -> &'static str {
    match field {
        "sequence.approach_m" => "--approach",
        "sequence.lift_m" => "--lift",
        "sequence.lower_m" => "--lower",
        "sequence.retreat_m" => "--retreat",
        "sequence.tool_offset_m" => "--tool-offset",
        "exec.max_attempts" => "--max-attempts",
        "exec.verify.width_tolerance_m" => "--width-tolerance",
        "table_z" => "--table-z",
        other => other,
    }
}

/// baxter-pick's error as the CLI's: its exit code class, and fields named by their flags.
pub fn app_error(e: PickError) -> AppError {
    let msg = match &e {
        PickError::InvalidField {
            field,
            expected,
            value,
        } => format!(
            "invalid parameter: {} must be {expected}, got {value}",
            flag_of(field)
        ),
        PickError::Plan(p) => crate::cli::choices::plan_error_message(p),
        other => other.to_string(),
    };
    match e {
        PickError::InvalidField { .. } | PickError::BadParameter(_) | PickError::Plan(_) => {
            AppError::BadInput(msg)
        }
        PickError::CubeNotFound { .. }
        | PickError::TfFrame { .. }
        | PickError::NeedsRobot { .. }
        | PickError::NoGrasps { .. }
        | PickError::NoExecutableGrasp { .. }
        | PickError::AttemptsExhausted { .. } => AppError::NoFeasible(msg),
        PickError::Robot { .. } | PickError::Sim(_) => AppError::Failure(msg),
        // A class for what a later baxter-pick adds: the inputs were accepted, the pick failed.
        _ => AppError::Failure(msg),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_named_by_their_flags_and_classed_by_exit_code() {
        let e = app_error(PickError::InvalidField {
            field: "sequence.lift_m",
            expected: "a finite distance >= 0 m",
            value: -0.1,
        });
        assert_eq!(e.exit_code(), 2);
        assert_eq!(
            e.to_string(),
            "bad input: invalid parameter: --lift must be a finite distance >= 0 m, got -0.1"
        );
        let e = app_error(PickError::TfFrame {
            frame: "pawn".into(),
            reason: "waited 5.0 s".into(),
        });
        assert_eq!(e.exit_code(), 3);
        assert!(
            e.to_string()
                .contains("object frame `pawn` not available on /tf"),
            "{e}"
        );
        let e = app_error(PickError::Robot {
            stage: "grasp".into(),
            attempt: 1,
            source: baxter_driver::RobotError::EStop,
            stop: "stop() ok".into(),
        });
        assert_eq!(e.exit_code(), 1);
    }
}
