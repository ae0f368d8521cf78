//! `compare`: the course experiment. Plan with every metric, score each metric's top grasps
//! under every metric, and measure how far the metrics agree (Spearman rank correlation over
//! one common candidate pool).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

use grasp_sim::Protocol;
use mesh_sampling::MeshSurface;
use serde::Serialize;

use super::choices::{MetricArg, plan_error_message};
use super::json::{MeshReportJson, p3};
use super::plan::{PlannerArgs, ProfileArg, config, no_grasp_hint};
use super::progress::Bars;
use super::simulate::{ColliderArg, collider_note};
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use grasp_planner::{
    BoundDefaults, Comparison, JudgeError, PlanConfig, compare, simulate_comparison,
};

/// Arguments of `compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Run physics trials (grasp-sim) of every planned grasp and, per metric, correlate its
    /// scores with the simulated success rates (Spearman, 95% interval).
    #[arg(long)]
    pub simulate: bool,
    /// Physics trials per grasp with `--simulate`.
    #[arg(long, default_value_t = 20)]
    pub trials: usize,
    /// Object collider of the trials with `--simulate`.
    #[arg(long, value_enum, default_value = "auto")]
    pub collider: ColliderArg,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// A grasp's simulated outcome.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SimRowJson {
    /// Successful trials.
    pub successes: usize,
    /// Valid trials (invalid ones do not count).
    pub valid: usize,
    /// `successes / valid` (`null` when no trial was valid).
    pub rate: Option<f64>,
    /// Wilson 95% interval of the rate.
    pub wilson_95: (f64, f64),
}

/// One metric's agreement with the simulation.
#[derive(Debug, Serialize)]
pub struct SimCorrelationJson {
    /// Spearman's rho between the metric's goodness and the simulated success rate.
    pub rho: Option<f64>,
    /// Its 95% interval (Fisher z).
    pub ci_95: Option<(f64, f64)>,
    /// Grasps in the correlation (distinct planned grasps with a valid trial).
    pub n: usize,
    /// Why there is no correlation, when there is none (e.g. constant scores).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The physics trials of `--simulate`.
#[derive(Debug, Serialize)]
pub struct SimulationJson {
    /// Trials per grasp.
    pub trials: usize,
    /// The collider the trials used: `"decomposition"` or `"mesh"`.
    pub collider: &'static str,
    /// Why `--collider auto` used the exact mesh, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collider_note: Option<String>,
    /// Object mass (kg), the same as the gravity metric's.
    pub mass: f64,
    /// Distinct grasps simulated (a grasp planned by several metrics runs once).
    pub grasps: usize,
    /// Per metric, over all distinct planned grasps.
    pub correlations: BTreeMap<&'static str, SimCorrelationJson>,
}

/// One row of the course's table.
#[derive(Debug, Serialize)]
pub struct RowJson {
    /// The mesh file's stem.
    pub object: String,
    /// The metric that selected the grasp.
    pub metric: &'static str,
    /// 1-based rank among that metric's grasps.
    pub trial: usize,
    /// Its score under the selecting metric.
    pub score: f64,
    /// Its score under every metric (`null` = infinite or failed).
    pub scores: BTreeMap<&'static str, Option<f64>>,
    /// Contacts (m, frame O).
    pub contacts: [[f64; 3]; 2],
    /// First feasible roll index.
    pub roll_index: usize,
    /// The physics trials of this grasp (`--simulate`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulated: Option<SimRowJson>,
}

/// How far the metrics agree.
#[derive(Debug, Serialize)]
pub struct AgreementJson {
    /// Candidates in the common pool (the first round of the pair sampler).
    pub pool: usize,
    /// Metric order of the matrices.
    pub metrics: Vec<&'static str>,
    /// Spearman rank correlation of the "goodness" order (minimum friction negated), `null`
    /// when a metric gives every candidate the same score or the pool has fewer than four.
    pub spearman: Vec<Vec<Option<f64>>>,
    /// How many of the top-`top` pool candidates two metrics share.
    pub top_overlap: Vec<Vec<usize>>,
}

/// The whole output.
#[derive(Debug, Serialize)]
pub struct CompareJson {
    pub mesh: String,
    pub seed: u64,
    pub mesh_report: MeshReportJson,
    pub table: Vec<RowJson>,
    /// Per metric, why its planning run stopped.
    pub stops: BTreeMap<&'static str, String>,
    pub agreement: AgreementJson,
    /// Physics trials and each metric's correlation with them (`--simulate`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulation: Option<SimulationJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing_ms: Option<f64>,
}

/// Spearman's rho between two metrics' goodness over the pool: grasp-sim's rank correlation
/// (Pearson on average ranks) of the scores with failures ranked last; `None` when either side
/// is constant or the pool holds fewer than four candidates.
fn rank_agreement(a: &[f64], b: &[f64]) -> Option<f64> {
    grasp_sim::spearman(&finite(a), &finite(b))
        .ok()
        .map(|c| c.rho)
}

/// Runs `compare`.
///
/// # Errors
/// [`AppError::BadInput`] for bad flags or mesh; [`AppError::NoFeasible`] when no metric
/// found any feasible grasp.
pub fn run(args: Args) -> Result<(), AppError> {
    let t0 = Instant::now();
    let (base, _) = config(
        &args.model,
        &args.planner,
        None,
        Some(MetricArg::RobustForceClosure),
        BoundDefaults::Course,
        ProfileArg::Course,
    )?;
    let mesh = load_mesh(&args.model)?;
    let object = args
        .model
        .mesh
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let metrics = MetricArg::ALL
        .iter()
        .map(|k| k.metric(args.model.mass))
        .collect::<Result<Vec<_>, _>>()
        .map_err(AppError::BadInput)?;
    let bars = Bars::new(args.output.quiet);
    let cmp = compare(&mesh, &base, &metrics, &bars)
        .map_err(|e| AppError::BadInput(plan_error_message(&e)))?;
    bars.finish();
    let names = MetricArg::ALL.map(MetricArg::cli_name);
    let mut table = Vec::new();
    let mut stops = BTreeMap::new();
    // Why the last metric found nothing (the candidates, and so the reason, are the same for all).
    let mut hint = String::new();
    for (&name, run) in names.iter().zip(&cmp.runs) {
        stops.insert(name, run.result.stop_message(&run.config));
        if run.result.grasps.is_empty() {
            hint = no_grasp_hint(&run.result, &run.config, &mesh);
        }
        for (i, (g, scores)) in run.result.grasps.iter().zip(&run.scores).enumerate() {
            table.push(RowJson {
                object: object.clone(),
                metric: name,
                trial: i + 1,
                score: g.score,
                scores: names.iter().copied().zip(scores.iter().copied()).collect(),
                contacts: g.candidate.contacts.map(|c| p3(&c.p_OS)),
                roll_index: g.roll_index,
                simulated: None,
            });
        }
    }
    let any = !table.is_empty();
    let simulation = if args.simulate {
        Some(simulate_rows(&args, &mesh, &base, &cmp, &mut table)?)
    } else {
        None
    };
    let ag = &cmp.agreement;
    let agreement = AgreementJson {
        pool: ag.pool.len(),
        metrics: names.to_vec(),
        spearman: ag
            .goodness
            .iter()
            .map(|a| ag.goodness.iter().map(|b| rank_agreement(a, b)).collect())
            .collect(),
        top_overlap: ag.top_overlap.clone(),
    };
    let out = CompareJson {
        mesh: args.model.mesh.display().to_string(),
        seed: args.model.seed,
        mesh_report: MeshReportJson::of(&mesh),
        table,
        stops,
        agreement,
        simulation,
        timing_ms: (!args.output.no_timing).then(|| t0.elapsed().as_secs_f64() * 1e3),
    };
    args.output.write_json(&out)?;
    args.output.summary(&summary(&out));
    if !any {
        return Err(AppError::NoFeasible(format!(
            "no metric found a collision-free grasp on {} with the course's settings: {hint}",
            args.model.mesh.display()
        )));
    }
    Ok(())
}

/// Simulates every distinct planned grasp (grasp-planner's `simulate_comparison`), fills the
/// rows' `simulated`, and reports each metric's correlation with the success rates.
fn simulate_rows(
    args: &Args,
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    cmp: &Comparison,
    table: &mut [RowJson],
) -> Result<SimulationJson, AppError> {
    let protocol = Protocol {
        trials: args.trials,
        object_mass: args.model.mass,
        half_step_rerun: false,
        ..Protocol::default()
    };
    let t = simulate_comparison(mesh, cfg, cmp, args.collider.choice(), &protocol).map_err(
        |e| match e {
            JudgeError::Plan(p) => AppError::BadInput(plan_error_message(&p)),
            JudgeError::Sim(s) => AppError::BadInput(format!("--simulate: {s}")),
        },
    )?;
    for (row, &u) in table.iter_mut().zip(&t.of_grasp) {
        let s = &t.distinct[u];
        row.simulated = Some(SimRowJson {
            successes: s.successes,
            valid: s.valid(),
            rate: s.success_rate(),
            wilson_95: s.wilson_95,
        });
    }
    let correlations = MetricArg::ALL
        .iter()
        .zip(&t.correlations)
        .map(|(kind, (r, n))| {
            let json = SimCorrelationJson {
                rho: r.as_ref().ok().map(|r| r.rho),
                ci_95: r.as_ref().ok().map(|r| r.ci_95),
                n: *n,
                reason: r.as_ref().err().cloned(),
            };
            (kind.cli_name(), json)
        })
        .collect();
    let (kind, decomposition) = &t.collider;
    Ok(SimulationJson {
        trials: args.trials,
        collider: kind.name(),
        collider_note: collider_note(*kind, decomposition.as_ref()),
        mass: args.model.mass,
        grasps: t.distinct.len(),
        correlations,
    })
}

/// Failures rank below every real score but must stay finite for the rank arithmetic.
fn finite(v: &[f64]) -> Vec<f64> {
    v.iter()
        .map(|&x| if x.is_finite() { x } else { f64::MIN })
        .collect()
}

fn summary(out: &CompareJson) -> String {
    let mut s = String::new();
    let names = &out.agreement.metrics;
    let _ = write!(
        s,
        "{:<14} {:<22} {:>5} {:>10}",
        "object", "metric", "trial", "score"
    );
    for n in names {
        let _ = write!(s, " {:>12}", short(n));
    }
    if out.simulation.is_some() {
        let _ = write!(s, " {:>16}", "simulated");
    }
    s.push('\n');
    for r in &out.table {
        let _ = write!(
            s,
            "{:<14} {:<22} {:>5} {:>10.4}",
            r.object, r.metric, r.trial, r.score
        );
        for n in names {
            match r.scores.get(n).copied().flatten() {
                Some(v) => {
                    let _ = write!(s, " {v:>12.4}");
                }
                None => {
                    let _ = write!(s, " {:>12}", "-");
                }
            }
        }
        if let Some(sim) = r.simulated {
            let _ = write!(s, " {:>9}/{:<3}", sim.successes, sim.valid);
            if let Some(rate) = sim.rate {
                let _ = write!(s, " {rate:.2}");
            }
        }
        s.push('\n');
    }
    if let Some(sim) = &out.simulation {
        let _ = writeln!(
            s,
            "\nSpearman rank correlation of each metric with the simulated success rate \
             ({} distinct grasps, {} trials each, {} collider):",
            sim.grasps, sim.trials, sim.collider
        );
        if let Some(note) = &sim.collider_note {
            let _ = writeln!(s, "({note})");
        }
        for (m, c) in &sim.correlations {
            match (c.rho, c.ci_95) {
                (Some(rho), Some((lo, hi))) => {
                    let _ = writeln!(
                        s,
                        "  {m:<22} {rho:>6.3}  95% [{lo:.3}, {hi:.3}]  n = {}",
                        c.n
                    );
                }
                _ => {
                    let _ = writeln!(
                        s,
                        "  {m:<22}      -  ({})",
                        c.reason.as_deref().unwrap_or("no correlation")
                    );
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "\nSpearman rank correlation over {} pool candidates:",
        out.agreement.pool
    );
    let _ = write!(s, "{:<22}", "");
    for n in names {
        let _ = write!(s, " {:>12}", short(n));
    }
    s.push('\n');
    for (n, row) in names.iter().zip(&out.agreement.spearman) {
        let _ = write!(s, "{n:<22}");
        for v in row {
            match v {
                Some(v) => {
                    let _ = write!(s, " {v:>12.3}");
                }
                None => {
                    let _ = write!(s, " {:>12}", "-");
                }
            }
        }
        s.push('\n');
    }
    for (m, stop) in &out.stops {
        let _ = writeln!(s, "{m}: {stop}");
    }
    s
}

fn short(name: &str) -> &str {
    match name {
        "robust-force-closure" => "robust-fc",
        "ferrari-canny" => "ferrari",
        "exact-epsilon" => "epsilon",
        "force-closure" => "fc-line",
        "min-friction" => "min-mu",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_of_monotone_and_reversed_orders() {
        // Average ranks with ties are pinned in grasp-sim's own tests.
        let spearman = rank_agreement;
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [10.0, 20.0, 25.0, 100.0];
        assert!((spearman(&a, &b).unwrap() - 1.0).abs() < 1e-12);
        let c = [4.0, 3.0, 2.0, 1.0];
        assert!((spearman(&a, &c).unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(spearman(&a, &[1.0; 4]), None);
        // One swap of neighbours among 4: 1 - 6 * 2 / (4 * 15) = 0.8.
        let d = [2.0, 1.0, 3.0, 4.0];
        assert!((spearman(&a, &d).unwrap() - 0.8).abs() < 1e-12);
    }

    #[test]
    fn agreement_ranks_failures_last_and_needs_four_candidates() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let failed = [f64::NEG_INFINITY, 2.0, f64::NAN, 4.0];
        let last = [f64::MIN, 2.0, f64::MIN, 4.0];
        assert_eq!(rank_agreement(&a, &failed), rank_agreement(&a, &last));
        assert!(rank_agreement(&a, &failed).is_some());
        assert_eq!(rank_agreement(&a[..3], &a[..3]), None);
        assert_eq!(rank_agreement(&a, &a[..3]), None);
        assert_eq!(rank_agreement(&a, &a), Some(1.0));
    }
}
