//! Checking the planner's best grasps in physics before returning them: each is tried in
//! grasp-sim, and the grasps are re-ranked by the lower end of their success interval.

use std::time::{Duration, Instant};

use grasp_sim::{
    ColliderChoice, DecompositionParams, MassSource, ObjectModel, Protocol, SimGrasp, TrialSummary,
    simulate,
};
use mesh_sampling::MeshSurface;

use crate::judge::JudgeError;
use crate::{PlanConfig, PlanResult, PlannedGrasp, Progress, plan, sub_seed};

/// How [`verify`] simulates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerifyConfig {
    /// Trials per grasp (at least 1).
    pub trials: usize,
    /// Wall-time budget (s) for building the physics model and the trials ([`verify`]; for
    /// [`plan_verified`], counted from the start of planning): grasps are tried in the
    /// planner's order while the next one, taking as long as the last one did, still ends
    /// within it; the rest keep that order behind them.
    pub budget_s: f64,
    /// The trial protocol (its `trials` and `object_mass` are replaced by `trials` and
    /// `mass_kg`).
    pub protocol: Protocol,
    /// The object's collider in the trials.
    pub collider: ColliderChoice,
    /// Where the trials' mass centre and inertia come from.
    pub mass_source: MassSource,
    /// The object's mass (kg).
    pub mass_kg: f64,
    /// How many grasps [`plan_verified`] asks the planner for and tries (at least
    /// [`PlanConfig::top`]); the best `top` of them after the trials are returned.
    pub pool: usize,
}

impl VerifyConfig {
    /// `trials` trials per grasp within 3 s, grasp-sim's default protocol, the automatic
    /// collider and mass source, 0.25 kg (the course's mass), a pool of 10 grasps.
    pub fn new(trials: usize) -> Self {
        Self {
            pool: 10,
            trials,
            budget_s: 3.0,
            protocol: Protocol::default(),
            collider: ColliderChoice::Auto,
            mass_source: MassSource::Auto,
            mass_kg: 0.25,
        }
    }

    /// The same settings with `spent` (s) taken off the budget, down to none left; a budget
    /// that is not a finite number >= 0 stays as it is, for [`verify`] to refuse.
    ///
    /// ```
    /// use grasp_planner::VerifyConfig;
    /// assert_eq!(VerifyConfig::new(4).after(1.25).budget_s, 1.75);
    /// assert_eq!(VerifyConfig::new(4).after(5.0).budget_s, 0.0);
    /// let bad = VerifyConfig { budget_s: -1.0, ..VerifyConfig::new(4) };
    /// assert_eq!(bad.after(0.5).budget_s, -1.0);
    /// ```
    pub fn after(&self, spent: f64) -> Self {
        let valid = self.budget_s.is_finite() && self.budget_s >= 0.0;
        Self {
            budget_s: if valid {
                (self.budget_s - spent).max(0.0)
            } else {
                self.budget_s
            },
            ..*self
        }
    }
}

/// A grasp as [`verify`] returns it.
#[derive(Debug, Clone)]
pub struct VerifiedGrasp {
    /// The planner's grasp (frame O).
    pub grasp: PlannedGrasp,
    /// Its rank (0-based) in the planner's order.
    pub planned_rank: usize,
    /// Its trials, `None` when the budget ran out before it.
    pub simulated: Option<TrialSummary>,
}

impl VerifiedGrasp {
    /// The lower end of the success rate's 95 % Wilson interval; `None` when not simulated
    /// or when no trial was valid.
    pub fn lower_bound(&self) -> Option<f64> {
        let s = self.simulated.as_ref()?;
        s.success_rate().map(|_| s.wilson_95.0)
    }
}

/// Simulates `result`'s grasps (the planner's run on `mesh` with `cfg`) in the planner's order
/// until `vc.budget_s` is spent, each with `vc.trials` trials seeded from `cfg.seed`, on the
/// object placed as the planner placed it (at rest under [`crate::Placement::Rest`]), and
/// returns every grasp: the simulated ones first, by the lower end of their 95 % Wilson
/// interval (ties in the planner's order), then the others in the planner's order.
///
/// ```
/// use grasp_planner::{NoProgress, PlanConfig, VerifyConfig, plan, verify};
/// use mesh_sampling::{MeshSurface, RepairOptions, shapes};
/// use nalgebra::Vector3;
/// let bar = MeshSurface::from_raw(
///     shapes::cuboid(Vector3::new(0.03, 0.03, 0.08)).unwrap(),
///     &RepairOptions::default(),
/// )
/// .unwrap();
/// let cfg = PlanConfig { pairs: 120, ..PlanConfig::physical() };
/// let result = plan(&bar, &cfg, &NoProgress).unwrap();
/// let checked = verify(&bar, &cfg, &result, &VerifyConfig::new(4)).unwrap();
/// assert_eq!(checked.len(), result.grasps.len());
/// let bounds: Vec<f64> = checked.iter().filter_map(|g| g.lower_bound()).collect();
/// assert!(bounds.windows(2).all(|w| w[0] >= w[1]));
/// ```
///
/// # Errors
/// [`JudgeError::Plan`] for `vc.trials == 0` or a budget that is not a finite non-negative
/// number, [`JudgeError::Sim`] for an object, protocol or grasp grasp-sim refuses.
pub fn verify(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    result: &PlanResult,
    vc: &VerifyConfig,
) -> Result<Vec<VerifiedGrasp>, JudgeError> {
    let t0 = Instant::now();
    if vc.trials == 0 || !(vc.budget_s.is_finite() && vc.budget_s >= 0.0) {
        return Err(crate::PlanError::Invalid {
            field: "verify",
            expected: "at least 1 trial and a finite budget >= 0 (s)",
            got: format!("{} trials, {} s", vc.trials, vc.budget_s),
        }
        .into());
    }
    let protocol = Protocol {
        trials: vc.trials,
        object_mass: vc.mass_kg,
        ..vc.protocol
    };
    protocol.validate()?;
    let budget = Duration::from_secs_f64(vc.budget_s);
    // The trials see the object as the planner placed it: on its resting face under `Rest`.
    let turned;
    let placed = match result.rest {
        Some(_) => {
            turned = mesh.transformed(&result.X_TO);
            &turned
        }
        None => mesh,
    };
    let mut model: Option<ObjectModel> = None;
    let mut out = Vec::with_capacity(result.grasps.len());
    // How long the last grasp's trials took (the model's build excluded).
    let mut last: Option<Duration> = None;
    for (rank, g) in result.grasps.iter().enumerate() {
        let simulated = if fits(t0.elapsed(), last, budget) {
            let object = match &model {
                Some(m) => m,
                None => model.insert(ObjectModel::from_mesh_with_mass(
                    placed,
                    vc.collider,
                    &DecompositionParams::default(),
                    vc.mass_source,
                )?),
            };
            let grasp = SimGrasp::new(result.X_TO * g.X_OG, g.candidate.width)?;
            let t = Instant::now();
            let summary = simulate(
                &grasp,
                object,
                &cfg.gripper,
                &protocol,
                sub_seed(cfg.seed, 2000 + rank as u64),
            )?;
            last = Some(t.elapsed());
            Some(summary)
        } else {
            None
        };
        out.push(VerifiedGrasp {
            grasp: g.clone(),
            planned_rank: rank,
            simulated,
        });
    }
    // Simulated first, by the interval's lower end; a grasp with no valid trial ranks below
    // every simulated grasp with one; the rest keep the planner's order (the sort is stable).
    out.sort_by(|a, b| {
        let key = |v: &VerifiedGrasp| match (&v.simulated, v.lower_bound()) {
            (Some(_), Some(lb)) => (0, -lb),
            (Some(_), None) => (1, 0.0),
            (None, _) => (2, 0.0),
        };
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    Ok(out)
}

/// Whether a grasp started `elapsed` into the budget ends within it, taking as long as the
/// last one did; with none tried yet, whether any budget is left.
fn fits(elapsed: Duration, last: Option<Duration>, budget: Duration) -> bool {
    match last {
        None => elapsed < budget,
        Some(d) => elapsed + d <= budget,
    }
}

/// Plans `mesh` with `cfg` for `vc.pool` grasps (at least `cfg.top`), [`verify`]s them and
/// keeps the best `cfg.top`: the result's grasps are those, in the verified order, and the
/// list beside it gives each one's trials. The planning time in the result is the planner's;
/// the trials come after it, in what it left of `vc.budget_s`.
///
/// # Errors
/// As [`plan`] and [`verify`].
pub fn plan_verified(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    progress: &dyn Progress,
    vc: &VerifyConfig,
) -> Result<(PlanResult, Vec<VerifiedGrasp>), JudgeError> {
    let wide = PlanConfig {
        top: vc.pool.max(cfg.top),
        ..cfg.clone()
    };
    let t0 = Instant::now();
    let mut result = plan(mesh, &wide, progress)?;
    let mut verified = verify(mesh, cfg, &result, &vc.after(t0.elapsed().as_secs_f64()))?;
    verified.truncate(cfg.top);
    result.grasps = verified.iter().map(|v| v.grasp.clone()).collect();
    Ok((result, verified))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grasp_starts_only_when_one_as_long_as_the_last_still_fits() {
        let ms = Duration::from_millis;
        let budget = ms(3000);
        // The first starts whenever budget is left.
        assert!(fits(ms(2999), None, budget));
        assert!(!fits(ms(3000), None, budget));
        // Later ones only when they end in time: 2.6 s + 0.4 s fits, 2.7 s + 0.4 s does not.
        assert!(fits(ms(2600), Some(ms(400)), budget));
        assert!(!fits(ms(2700), Some(ms(400)), budget));
        assert!(!fits(ms(0), Some(ms(3001)), budget));
    }
}
