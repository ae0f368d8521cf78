//! The trial protocol: every number of the physics model and of the approach, close, lift and
//! shake sequence, with its default and unit.

use crate::error::{SimError, check_non_negative, check_positive};

/// Physics engine settings (rapier3d-f64).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engine {
    /// Time step (s). Default 1/480: at 240 Hz mesh objects disagree by up to 0.3 in success
    /// rate, hence [`Protocol::half_step_rerun`].
    pub dt: f64,
    /// Solver iterations per step. Default 4.
    pub solver_iterations: usize,
    /// Natural frequency of contact constraints (Hz). Default 1000: rapier's 30 Hz default
    /// lets 30 N fingers sink 2 cm into a box.
    pub contact_frequency: f64,
    /// Damping ratio of contact constraints. Default 1.
    pub contact_damping_ratio: f64,
    /// Length scale of the scene (m), which sets rapier's tolerances. Default 0.1: at 1 m,
    /// contacts report force without touching on 3 cm objects.
    pub length_unit: f64,
    /// Gap (m) within which the engine makes speculative contacts, which push like touching
    /// ones. Default 0.002, rapier's own at this length unit. A known limit of the judge: a
    /// finger sliding down 1-2 mm from a face is pushed hard enough to abort the approach.
    /// At 0.0005 m such fingers pass (and the approach's peak 0.8 mm per default step still
    /// tunnels through nothing), but a convex cylinder's full-pad grasp then loses its grip
    /// in 1 of 100 trials (the mesh collider; at 0.001 m both colliders), which no physical
    /// cause explains yet, so the default stays.
    pub prediction_distance: f64,
    /// Gravitational acceleration (m/s^2), along -z of the world. Default 9.81.
    pub gravity: f64,
}

impl Default for Engine {
    fn default() -> Self {
        Self {
            dt: 1.0 / 480.0,
            solver_iterations: 4,
            contact_frequency: 1000.0,
            contact_damping_ratio: 1.0,
            length_unit: 0.1,
            prediction_distance: 0.002,
            gravity: 9.81,
        }
    }
}

/// The gripper's actuation: two dynamic fingers on prismatic joints of a kinematic palm, each
/// driven by a force-limited velocity motor, their midpoint held by a spring-damper (Baxter's
/// fingers share one rack; two free fingers drift 1-2 cm together when shaken).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    /// Largest force each finger's motor applies (N). Default 30: Baxter's electric gripper.
    pub grip_force: f64,
    /// Finger speed while opening and closing (m/s). Default 0.05.
    pub finger_speed: f64,
    /// Mass of each finger (kg). Default 0.05.
    pub finger_mass: f64,
    /// Stiffness of the midpoint coupling (N/m per finger). Default 2000.
    pub coupling_stiffness: f64,
    /// Damping of the midpoint coupling (N s/m per finger). Default 20.
    pub coupling_damping: f64,
}

impl Default for Actuation {
    fn default() -> Self {
        Self {
            grip_force: 30.0,
            finger_speed: 0.05,
            finger_mass: 0.05,
            coupling_stiffness: 2000.0,
            coupling_damping: 20.0,
        }
    }
}

/// Per-trial randomness, drawn from the trial's seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Standard deviation of the contact positions per axis in the plane perpendicular to the
    /// closing axis (m). Default 0.005.
    pub contact_sigma: f64,
    /// Whether each contact gets its own offset (tilting the closing axis by about
    /// `contact_sigma * sqrt(2) / width` rad: 11 degrees on a 3.5 cm box) instead of both
    /// sharing one (a gripper position error, the default: false).
    pub independent_contacts: bool,
    /// Friction between fingers and object, uniform in `[min, max]`. Default [0.4, 0.6].
    pub friction_range: [f64; 2],
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            contact_sigma: 0.005,
            independent_contacts: false,
            friction_range: [0.4, 0.6],
        }
    }
}

impl Noise {
    /// No noise: contacts as given, friction fixed at `mu`.
    pub fn none(mu: f64) -> Self {
        Self {
            contact_sigma: 0.0,
            independent_contacts: false,
            friction_range: [mu, mu],
        }
    }
}

/// The approach, close, lift and shake sequence, and what counts as success or an invalid
/// trial. All lengths in m, times in s, speeds in m/s, forces in N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    /// Engine settings.
    pub engine: Engine,
    /// Gripper actuation.
    pub actuation: Actuation,
    /// Per-trial noise.
    pub noise: Noise,
    /// Number of trials. Default 50.
    pub trials: usize,
    /// Object mass (kg). Default 0.1.
    pub object_mass: f64,
    /// Friction between table and object. Default 0.5.
    pub table_friction: f64,
    /// Time the object settles on the table before the first trial (s). Default 0.5.
    pub settle_time: f64,
    /// Start of the approach, behind the grasp along its approach axis (m). Default 0.10.
    pub approach_distance: f64,
    /// Duration of the approach (s, minimum-jerk profile). Default 0.5.
    pub approach_time: f64,
    /// A contact force above this during the approach aborts the trial as an approach
    /// collision (N). Default 2.
    pub approach_abort_force: f64,
    /// Duration of closing (s). Default 1.0.
    pub close_time: f64,
    /// Lift height (m). Default 0.20.
    pub lift_height: f64,
    /// Duration of the lift (s, minimum-jerk profile). Default 1.0.
    pub lift_time: f64,
    /// Peak palm speed of the shake (m/s). Default 0.10.
    pub shake_speed: f64,
    /// Shake frequency (Hz). Default 2.
    pub shake_frequency: f64,
    /// Full shake cycles along each world axis x, y, z in turn. Default 2.
    pub shake_cycles: usize,
    /// Success needs the object to rise at least `lift_height - rise_tolerance` (m). Default 0.02.
    pub rise_tolerance: f64,
    /// A trial ends early as a drop once the object lags the palm's rise by this much (m).
    /// Default 0.05.
    pub drop_lag: f64,
    /// Success needs both fingers to carry more than this force on the object (N). Default 0.2.
    pub min_finger_force: f64,
    /// An object faster than this makes the trial invalid (m/s). Default 2.
    pub invalid_speed: f64,
    /// An object sinking deeper than this into the table makes the trial invalid (m).
    /// Default 0.005.
    pub invalid_sink: f64,
    /// Rerun every trial at half the time step and report the success rate there as a check
    /// of step-size sensitivity (costs 2x the trials). Default false.
    pub half_step_rerun: bool,
}

impl Default for Protocol {
    fn default() -> Self {
        Self {
            engine: Engine::default(),
            actuation: Actuation::default(),
            noise: Noise::default(),
            trials: 50,
            object_mass: 0.1,
            table_friction: 0.5,
            settle_time: 0.5,
            approach_distance: 0.10,
            approach_time: 0.5,
            approach_abort_force: 2.0,
            close_time: 1.0,
            lift_height: 0.20,
            lift_time: 1.0,
            shake_speed: 0.10,
            shake_frequency: 2.0,
            shake_cycles: 2,
            rise_tolerance: 0.02,
            drop_lag: 0.05,
            min_finger_force: 0.2,
            invalid_speed: 2.0,
            invalid_sink: 0.005,
            half_step_rerun: false,
        }
    }
}

impl Protocol {
    /// Simulated time of one trial after settling (s).
    pub fn trial_duration(&self) -> f64 {
        self.approach_time
            + self.close_time
            + self.lift_time
            + 3.0 * self.shake_cycles as f64 / self.shake_frequency
    }

    /// Checks every number.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SimError> {
        const POS_S: &str = "positive and finite (s)";
        const POS_M: &str = "positive and finite (m)";
        const NONNEG_S: &str = "non-negative and finite (s)";
        let e = &self.engine;
        if !(e.dt.is_finite() && e.dt > 0.0 && e.dt <= 0.02) {
            return Err(SimError::InvalidParameter {
                name: "engine.dt",
                value: e.dt,
                expected: "in (0, 0.02] s",
            });
        }
        if e.solver_iterations == 0 {
            return Err(SimError::InvalidParameter {
                name: "engine.solver_iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        check_positive(
            "engine.contact_frequency",
            e.contact_frequency,
            "positive and finite (Hz)",
        )?;
        check_positive(
            "engine.contact_damping_ratio",
            e.contact_damping_ratio,
            "positive and finite",
        )?;
        check_positive("engine.length_unit", e.length_unit, POS_M)?;
        check_positive("engine.prediction_distance", e.prediction_distance, POS_M)?;
        check_non_negative(
            "engine.gravity",
            e.gravity,
            "non-negative and finite (m/s^2)",
        )?;
        let a = &self.actuation;
        check_positive(
            "actuation.grip_force",
            a.grip_force,
            "positive and finite (N)",
        )?;
        check_positive(
            "actuation.finger_speed",
            a.finger_speed,
            "positive and finite (m/s)",
        )?;
        check_positive(
            "actuation.finger_mass",
            a.finger_mass,
            "positive and finite (kg)",
        )?;
        check_non_negative(
            "actuation.coupling_stiffness",
            a.coupling_stiffness,
            "non-negative and finite (N/m)",
        )?;
        check_non_negative(
            "actuation.coupling_damping",
            a.coupling_damping,
            "non-negative and finite (N s/m)",
        )?;
        check_non_negative(
            "noise.contact_sigma",
            self.noise.contact_sigma,
            "non-negative and finite (m)",
        )?;
        let [lo, hi] = self.noise.friction_range;
        check_non_negative("noise.friction_range[0]", lo, "non-negative and finite")?;
        if !(hi.is_finite() && hi >= lo) {
            return Err(SimError::InvalidParameter {
                name: "noise.friction_range[1]",
                value: hi,
                expected: "finite and at least friction_range[0]",
            });
        }
        if self.trials == 0 {
            return Err(SimError::InvalidParameter {
                name: "trials",
                value: 0.0,
                expected: "at least 1",
            });
        }
        check_positive("object_mass", self.object_mass, "positive and finite (kg)")?;
        check_non_negative(
            "table_friction",
            self.table_friction,
            "non-negative and finite",
        )?;
        check_non_negative("settle_time", self.settle_time, NONNEG_S)?;
        check_positive("approach_distance", self.approach_distance, POS_M)?;
        check_positive("approach_time", self.approach_time, POS_S)?;
        check_positive(
            "approach_abort_force",
            self.approach_abort_force,
            "positive and finite (N)",
        )?;
        check_positive("close_time", self.close_time, POS_S)?;
        check_positive("lift_height", self.lift_height, POS_M)?;
        check_positive("lift_time", self.lift_time, POS_S)?;
        check_non_negative(
            "shake_speed",
            self.shake_speed,
            "non-negative and finite (m/s)",
        )?;
        check_positive(
            "shake_frequency",
            self.shake_frequency,
            "positive and finite (Hz)",
        )?;
        check_non_negative(
            "rise_tolerance",
            self.rise_tolerance,
            "non-negative and finite (m)",
        )?;
        check_positive("drop_lag", self.drop_lag, POS_M)?;
        check_non_negative(
            "min_finger_force",
            self.min_finger_force,
            "non-negative and finite (N)",
        )?;
        check_positive(
            "invalid_speed",
            self.invalid_speed,
            "positive and finite (m/s)",
        )?;
        check_positive("invalid_sink", self.invalid_sink, POS_M)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_issue_protocol_and_valid() {
        let p = Protocol::default();
        p.validate().unwrap();
        assert_eq!(p.engine.dt, 1.0 / 480.0);
        assert_eq!(p.actuation.grip_force, 30.0);
        // 0.5 s approach + 1 s close + 1 s lift + 3 axes x 2 cycles at 2 Hz.
        assert!((p.trial_duration() - 5.5).abs() < 1e-12);
    }

    #[test]
    fn bad_numbers_name_their_field() {
        let mut p = Protocol::default();
        p.noise.friction_range = [0.6, 0.4];
        assert!(matches!(
            p.validate(),
            Err(SimError::InvalidParameter {
                name: "noise.friction_range[1]",
                ..
            })
        ));
        let mut p = Protocol::default();
        p.engine.dt = f64::NAN;
        let e = p.validate().unwrap_err();
        assert_eq!(e.to_string(), "engine.dt must be in (0, 0.02] s, got NaN");
        let p = Protocol {
            trials: 0,
            ..Protocol::default()
        };
        assert!(p.validate().is_err());
        let p = Protocol {
            object_mass: -0.1,
            ..Protocol::default()
        };
        assert!(matches!(
            p.validate(),
            Err(SimError::InvalidParameter {
                name: "object_mass",
                ..
            })
        ));
    }
}
