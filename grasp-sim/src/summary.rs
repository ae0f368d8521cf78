//! Many trials of one grasp: [`simulate`] and its [`TrialSummary`].

use grasp_metrics::{Z_95, wilson_interval};
use gripper_collision::ParallelGripper;
use nalgebra::Isometry3;
use rayon::prelude::*;

use crate::error::SimError;
use crate::grasp::SimGrasp;
use crate::object::ObjectModel;
use crate::protocol::Protocol;
use crate::trial::{self, FailureMode, InvalidReason, Outcome, TrialRecord};

/// How many valid trials failed, by mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FailureCounts {
    /// Contact above the abort force while approaching.
    pub approach_collision: usize,
    /// A finger carried no force after closing.
    pub no_grip: usize,
    /// Lost while lifting.
    pub drop_during_lift: usize,
    /// Lost while shaking.
    pub drop_during_shake: usize,
}

impl FailureCounts {
    /// Total failures.
    pub fn total(&self) -> usize {
        self.approach_collision + self.no_grip + self.drop_during_lift + self.drop_during_shake
    }
}

/// How many trials were invalid, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct InvalidCounts {
    /// The object exceeded the speed limit.
    pub too_fast: usize,
    /// The object sank into the table.
    pub sank_into_table: usize,
}

/// The success rate at half the time step, as a check of step-size sensitivity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfStepCheck {
    /// The time step of the rerun (s).
    pub dt: f64,
    /// Successes in the rerun.
    pub successes: usize,
    /// Valid trials in the rerun.
    pub valid: usize,
    /// Wilson 95 % interval of the rerun's success rate.
    pub wilson_95: (f64, f64),
    /// Rerun rate minus the main rate (`None` if either has no valid trial).
    pub rate_difference: Option<f64>,
    /// Whether the two Wilson intervals overlap.
    pub agrees: bool,
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSummary {
    /// Successful trials.
    pub successes: usize,
    /// Trials run (valid and invalid).
    pub trials: usize,
    /// Trials that do not count (see [`InvalidReason`]).
    pub invalid: usize,
    /// Wilson 95 % interval of `successes / (trials - invalid)`.
    pub wilson_95: (f64, f64),
    /// Failures by mode.
    pub failure_modes: FailureCounts,
    /// Invalid trials by reason.
    pub invalid_reasons: InvalidCounts,
    /// Mean slip (m) of the object in the palm frame from closing to the end of the trial,
    /// over valid trials that closed on the object; `None` if none did.
    pub mean_slip: Option<f64>,
    /// The object's settled pose on the table, shared by all trials (world frame W: table top
    /// at z = 0, gravity along -z).
    pub X_WO: Isometry3<f64>,
    /// Every trial, in index order.
    pub records: Vec<TrialRecord>,
    /// The half-step rerun, when [`Protocol::half_step_rerun`] is set.
    pub half_step: Option<HalfStepCheck>,
}

impl TrialSummary {
    /// Valid trials.
    pub fn valid(&self) -> usize {
        self.trials - self.invalid
    }

    /// `successes / valid`, `None` when no trial is valid.
    pub fn success_rate(&self) -> Option<f64> {
        (self.valid() > 0).then(|| self.successes as f64 / self.valid() as f64)
    }

    fn from_records(records: Vec<TrialRecord>, X_WO: Isometry3<f64>) -> Self {
        let mut failures = FailureCounts::default();
        let mut invalid = InvalidCounts::default();
        let mut successes = 0;
        let (mut slip_sum, mut slip_n) = (0.0, 0usize);
        for r in &records {
            match r.outcome {
                Outcome::Success => successes += 1,
                Outcome::Failure(FailureMode::ApproachCollision) => {
                    failures.approach_collision += 1
                }
                Outcome::Failure(FailureMode::NoGrip) => failures.no_grip += 1,
                Outcome::Failure(FailureMode::DropDuringLift) => failures.drop_during_lift += 1,
                Outcome::Failure(FailureMode::DropDuringShake) => failures.drop_during_shake += 1,
                Outcome::Invalid(InvalidReason::TooFast) => invalid.too_fast += 1,
                Outcome::Invalid(InvalidReason::SankIntoTable) => invalid.sank_into_table += 1,
            }
            if let (Some(s), false) = (r.slip, matches!(r.outcome, Outcome::Invalid(_))) {
                slip_sum += s;
                slip_n += 1;
            }
        }
        let trials = records.len();
        let n_invalid = invalid.too_fast + invalid.sank_into_table;
        Self {
            successes,
            trials,
            invalid: n_invalid,
            wilson_95: wilson_interval(successes, trials - n_invalid, Z_95),
            failure_modes: failures,
            invalid_reasons: invalid,
            mean_slip: (slip_n > 0).then(|| slip_sum / slip_n as f64),
            X_WO,
            records,
            half_step: None,
        }
    }
}

fn check_width(grasp: &SimGrasp, gripper: &ParallelGripper) -> Result<(), SimError> {
    let (min, max) = (gripper.params().opening_min, gripper.open_width());
    if grasp.width() < min || grasp.width() > max {
        return Err(SimError::WidthOutOfRange {
            width: grasp.width(),
            min,
            max,
        });
    }
    Ok(())
}

/// Lets the object settle on the table and returns its pose `X_WO` (world frame W: table top
/// at z = 0, gravity along -z; the object starts with its lowest point on the table and its
/// bounding box centred over the origin).
///
/// # Errors
/// [`SimError::InvalidParameter`] for a bad protocol.
pub fn settle(object: &ObjectModel, protocol: &Protocol) -> Result<Isometry3<f64>, SimError> {
    protocol.validate()?;
    Ok(trial::settle(object, protocol, protocol.engine.dt))
}

/// Runs trial `index` of `seed` on an object settled at `X_WO` (from [`settle`]): the same
/// draw of contact noise and friction as trial `index` of [`simulate`] with that seed.
///
/// # Errors
/// [`SimError::InvalidParameter`] for a bad protocol, [`SimError::WidthOutOfRange`] for a
/// grasp the gripper cannot span.
pub fn run_trial(
    grasp: &SimGrasp,
    object: &ObjectModel,
    gripper: &ParallelGripper,
    protocol: &Protocol,
    X_WO: &Isometry3<f64>,
    seed: u64,
    index: usize,
) -> Result<TrialRecord, SimError> {
    protocol.validate()?;
    check_width(grasp, gripper)?;
    let (noisy, friction) = trial::draw_trial(grasp, protocol, seed, index);
    Ok(trial::run(
        object,
        gripper,
        protocol,
        X_WO,
        &noisy,
        friction,
        protocol.engine.dt,
    ))
}

fn run_all(
    grasp: &SimGrasp,
    object: &ObjectModel,
    gripper: &ParallelGripper,
    protocol: &Protocol,
    seed: u64,
    dt: f64,
) -> TrialSummary {
    let X_WO = trial::settle(object, protocol, dt);
    let records: Vec<TrialRecord> = (0..protocol.trials)
        .into_par_iter()
        .map(|i| {
            let (noisy, friction) = trial::draw_trial(grasp, protocol, seed, i);
            trial::run(object, gripper, protocol, &X_WO, &noisy, friction, dt)
        })
        .collect();
    TrialSummary::from_records(records, X_WO)
}

/// Runs [`Protocol::trials`] physics trials of `grasp` (frame O) on `object` with `gripper`,
/// in parallel on rayon's current pool. Trial `i` draws its noise from its own ChaCha8 stream
/// of `seed`, so the summary depends only on the inputs and the seed, never on the thread
/// count.
///
/// # Errors
/// [`SimError::InvalidParameter`] for a bad protocol, [`SimError::WidthOutOfRange`] for a
/// grasp wider than the open gripper or narrower than its closed gap.
pub fn simulate(
    grasp: &SimGrasp,
    object: &ObjectModel,
    gripper: &ParallelGripper,
    protocol: &Protocol,
    seed: u64,
) -> Result<TrialSummary, SimError> {
    protocol.validate()?;
    check_width(grasp, gripper)?;
    let dt = protocol.engine.dt;
    let mut summary = run_all(grasp, object, gripper, protocol, seed, dt);
    if protocol.half_step_rerun {
        let half = run_all(grasp, object, gripper, protocol, seed, dt / 2.0);
        let (a, b) = (summary.wilson_95, half.wilson_95);
        summary.half_step = Some(HalfStepCheck {
            dt: dt / 2.0,
            successes: half.successes,
            valid: half.valid(),
            wilson_95: b,
            rate_difference: half
                .success_rate()
                .zip(summary.success_rate())
                .map(|(h, f)| h - f),
            agrees: a.0 <= b.1 && b.0 <= a.1,
        });
    }
    Ok(summary)
}
