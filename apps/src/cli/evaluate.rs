//! `evaluate`: every metric judged by physics. grasp-planner's `judge` draws executable
//! candidates across the whole score range, scores each under every metric (and the
//! probability of force closure under gripper pose error), simulates each with grasp-sim, and
//! reports per metric the Spearman correlation with the success rates, the mean success of its
//! top 5 and its average precision for "holds in at least 80 % of trials"; JSON, a summary
//! table and a scatter plot of score against success per metric.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use grasp_planner::{CandidatePool, JudgeConfig, JudgeError, Judgement, judge};
use grasp_sim::Protocol;
use serde::Serialize;

use super::choices::{MetricArg, plan_error_message};
use super::json::{p3, rows4};
use super::plan::{PlannerArgs, ProfileArg, config};
use super::simulate::{ColliderArg, collider_note};
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;

/// Arguments of `evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Metric whose ranking the candidates are spread over.
    #[arg(long, value_enum, default_value_t = MetricArg::RobustForceClosure)]
    pub metric: MetricArg,
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Candidates drawn across the ranking, each scored and simulated.
    #[arg(long, default_value_t = 200)]
    pub candidates: usize,
    /// Which candidates: `executable` (a collision-free roll) or `refused` (the collision check
    /// refuses every roll; each tried at its top-down roll). Without an executable candidate,
    /// the refused ones are judged instead and the run exits 3.
    #[arg(long, value_enum, default_value = "executable")]
    pub pool: PoolArg,
    /// Physics trials per candidate.
    #[arg(long, default_value_t = 20)]
    pub trials: usize,
    /// Object collider of the trials.
    #[arg(long, value_enum, default_value = "auto")]
    pub collider: ColliderArg,
    /// Perturbed gripper poses per candidate for the probability of force closure (`pfc`).
    #[arg(long, default_value_t = 100)]
    pub pfc_samples: usize,
    /// Scatter plot of score against simulated success, one panel per metric (PNG).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// The same plot as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `--pool`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PoolArg {
    /// Candidates with a collision-free roll.
    Executable,
    /// Candidates the collision check refuses at every roll.
    Refused,
}

impl PoolArg {
    fn pool(self) -> CandidatePool {
        match self {
            Self::Executable => CandidatePool::Executable,
            Self::Refused => CandidatePool::Refused,
        }
    }
}

/// One candidate's simulated outcome.
#[derive(Debug, Serialize)]
pub struct SimulatedJson {
    /// Trials that held.
    pub successes: usize,
    /// Trials that count.
    pub valid: usize,
    /// `successes / valid`.
    pub success_rate: f64,
    /// Wilson 95 % interval of the rate.
    pub wilson_95: [f64; 2],
}

/// One candidate.
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
pub struct CandidateJson {
    /// Contact points (m, frame O).
    pub contacts: [[f64; 3]; 2],
    /// Contact distance (m).
    pub width: f64,
    /// Pose of the grasp frame G in O, 4x4, one array per row.
    pub X_OG: [[f64; 4]; 4],
    /// Raw score per metric (null where the metric failed on it).
    pub scores: BTreeMap<&'static str, Option<f64>>,
    /// The trials.
    pub simulated: SimulatedJson,
}

/// How well one metric predicts the simulated success.
#[derive(Debug, Serialize)]
pub struct VerdictJson {
    /// Spearman's rho of the metric's goodness with the success rates (null when undefined).
    pub spearman: Option<f64>,
    /// Its 95 % interval.
    pub spearman_ci_95: Option<[f64; 2]>,
    /// Why rho is undefined, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spearman_reason: Option<String>,
    /// Mean success rate of the metric's 5 best candidates.
    pub top5_mean_success: Option<f64>,
    /// Average precision for "holds in at least 80 % of trials" (null when none does).
    pub average_precision: Option<f64>,
}

/// The whole `evaluate` output.
#[derive(Debug, Serialize)]
pub struct EvaluateJson {
    /// The mesh file.
    pub mesh: String,
    /// The metric the candidates were spread over.
    pub spread_by: &'static str,
    /// Trials per candidate.
    pub trials: usize,
    /// The collider the trials used.
    pub collider: &'static str,
    /// Why `--collider auto` used the exact mesh, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collider_note: Option<String>,
    /// `mesh` or `hull` (an open mesh's mass centre and inertia come from its convex hull).
    pub mass_from: &'static str,
    /// `as-modelled`, or `rest`: candidates and trials on the object where it comes to rest.
    pub placement: &'static str,
    /// `executable`, or `refused`: candidates the collision check refuses at every roll (asked
    /// for, or because no executable candidate exists).
    pub pool: &'static str,
    /// The resting pose under placement `rest` (the candidates' poses stay in O).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest: Option<super::plan::RestJson>,
    /// Candidates judged (those with at least one valid trial).
    pub candidates: Vec<CandidateJson>,
    /// Per metric.
    pub verdicts: BTreeMap<&'static str, VerdictJson>,
    /// Wall time (ms).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing_ms: Option<f64>,
}

fn judge_error(e: JudgeError) -> AppError {
    match e {
        JudgeError::Plan(p) => AppError::BadInput(plan_error_message(&p)),
        JudgeError::Sim(s) => AppError::BadInput(format!("simulation: {s}")),
    }
}

/// Runs `evaluate`.
///
/// # Errors
/// [`AppError::BadInput`] for bad flags or mesh, [`AppError::NoFeasible`] when no candidate
/// could be judged, [`AppError::Failure`] for output errors.
pub fn run(args: Args) -> Result<(), AppError> {
    let t0 = Instant::now();
    let (cfg, _) = config(
        &args.model,
        &args.planner,
        None,
        Some(args.metric),
        grasp_planner::BoundDefaults::Physical,
        ProfileArg::Course,
    )?;
    let mesh = load_mesh(&args.model)?;
    let mut jc = JudgeConfig {
        candidates: args.candidates,
        pool: args.pool.pool(),
        mass_kg: args.model.mass,
        collider: args.collider.choice(),
        protocol: Protocol {
            trials: args.trials,
            half_step_rerun: false,
            ..Protocol::default()
        },
        pfc_samples: args.pfc_samples,
        ..JudgeConfig::default()
    };
    let mut j = judge(&mesh, &cfg, &jc).map_err(judge_error)?;
    let no_executable = jc.pool == CandidatePool::Executable && j.candidates.is_empty();
    if no_executable {
        // Whether the collision check was right to refuse everything: physics on what it refused.
        jc.pool = CandidatePool::Refused;
        j = judge(&mesh, &cfg, &jc).map_err(judge_error)?;
    }
    let json = report(&args, &j, jc.pool, t0);
    if args.svg.is_some() || args.png.is_some() {
        let svg = scatter(&j, &args.model.mesh.display().to_string());
        super::svg::write_picture(&svg, args.svg.as_deref(), args.png.as_deref())?;
    }
    args.output.write_json(&json)?;
    args.output.summary(&summary(&json));
    if no_executable {
        return Err(AppError::NoFeasible(format!(
            "no executable candidate on {} to judge the metrics with; {}",
            args.model.mesh.display(),
            refused_verdict(&json)
        )));
    }
    if json.candidates.is_empty() {
        return Err(AppError::NoFeasible(format!(
            "no {} candidate on {} to judge the metrics with",
            jc.pool.name(),
            args.model.mesh.display()
        )));
    }
    Ok(())
}

/// What physics made of the refused candidates, for the exit-3 message.
fn refused_verdict(j: &EvaluateJson) -> String {
    if j.candidates.is_empty() {
        return "the collision check refused none that could be simulated either".into();
    }
    let held: usize = j.candidates.iter().map(|c| c.simulated.successes).sum();
    let valid: usize = j.candidates.iter().map(|c| c.simulated.valid).sum();
    let good = j
        .candidates
        .iter()
        .filter(|c| c.simulated.success_rate >= 0.8)
        .count();
    format!(
        "of {} candidates the collision check refused (each tried at its top-down roll), {good} \
         hold in >= 80 % of trials ({held} of {valid} trials held)",
        j.candidates.len()
    )
}

fn report(args: &Args, j: &Judgement, pool: CandidatePool, t0: Instant) -> EvaluateJson {
    let candidates = j
        .candidates
        .iter()
        .map(|c| {
            let s = &c.simulated;
            CandidateJson {
                contacts: c.grasp.candidate.contacts.map(|p| p3(&p.p_OS)),
                width: c.grasp.candidate.width,
                X_OG: rows4(&c.grasp.X_OG),
                scores: j
                    .metrics
                    .iter()
                    .copied()
                    .zip(c.scores.iter().copied())
                    .collect(),
                simulated: SimulatedJson {
                    successes: s.successes,
                    valid: s.valid(),
                    success_rate: s.success_rate().unwrap_or_default(),
                    wilson_95: [s.wilson_95.0, s.wilson_95.1],
                },
            }
        })
        .collect();
    let verdicts = j
        .metrics
        .iter()
        .zip(&j.verdicts)
        .map(|(&name, v)| {
            let (rho, ci, reason) = match &v.spearman {
                Ok(c) => (Some(c.rho), Some([c.ci_95.0, c.ci_95.1]), None),
                Err(e) => (None, None, Some(e.clone())),
            };
            let verdict = VerdictJson {
                spearman: rho,
                spearman_ci_95: ci,
                spearman_reason: reason,
                top5_mean_success: v.top_k_success,
                average_precision: v.average_precision,
            };
            (name, verdict)
        })
        .collect();
    let (kind, decomposition) = &j.collider;
    EvaluateJson {
        mesh: args.model.mesh.display().to_string(),
        spread_by: args.metric.cli_name(),
        trials: args.trials,
        collider: kind.name(),
        collider_note: collider_note(*kind, decomposition.as_ref()),
        mass_from: j.mass_source.name(),
        placement: if j.rest.is_some() {
            "rest"
        } else {
            "as-modelled"
        },
        pool: pool.name(),
        rest: j.rest.as_ref().map(super::plan::RestJson::of),
        candidates,
        verdicts,
        timing_ms: (!args.output.no_timing).then(|| t0.elapsed().as_secs_f64() * 1e3),
    }
}

fn summary(j: &EvaluateJson) -> String {
    let mut s = String::new();
    let held = j
        .candidates
        .iter()
        .filter(|c| c.simulated.success_rate >= 0.8)
        .count();
    let _ = writeln!(
        s,
        "{}: {} {} candidates across the {} ranking, {} trials each ({} collider); {} hold in >= 80 % of trials",
        j.mesh,
        j.candidates.len(),
        j.pool,
        j.spread_by,
        j.trials,
        j.collider,
        held
    );
    if let Some(note) = &j.collider_note {
        let _ = writeln!(s, "({note})");
    }
    if j.mass_from == "hull" {
        let _ = writeln!(
            s,
            "(the mesh is open: mass centre and inertia from the convex hull of its vertices)"
        );
    }
    let _ = writeln!(
        s,
        "  {:<24} {:>22} {:>8} {:>8}",
        "metric", "Spearman [95 %]", "top-5", "AP@0.8"
    );
    let num = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    for (name, v) in &j.verdicts {
        let rho = match (v.spearman, v.spearman_ci_95) {
            (Some(r), Some([lo, hi])) => format!("{r:+.2} [{lo:+.2}, {hi:+.2}]"),
            _ => "undefined".to_string(),
        };
        let _ = writeln!(
            s,
            "  {:<24} {:>22} {:>8} {:>8}",
            name,
            rho,
            num(v.top5_mean_success),
            num(v.average_precision)
        );
    }
    s
}

/// One panel per metric: the candidates' goodness (higher is better for every metric, min to
/// max across the panel; failed scores at the left edge, hollow) against their simulated
/// success rate.
fn scatter(j: &Judgement, mesh: &str) -> String {
    const W: f64 = 240.0;
    const H: f64 = 200.0;
    const PAD: f64 = 34.0;
    const COLS: usize = 4;
    let rows = j.metrics.len().div_ceil(COLS);
    let (width, height) = (COLS as f64 * W, rows as f64 * H + 30.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="white"/><text x="8" y="18" font-size="13">{}: score (goodness) against simulated success, {} candidates</text>"#,
        xml(mesh),
        j.candidates.len()
    );
    let rates: Vec<f64> = j
        .candidates
        .iter()
        .map(|c| c.simulated.success_rate().unwrap_or_default())
        .collect();
    for (k, name) in j.metrics.iter().enumerate() {
        let (ox, oy) = ((k % COLS) as f64 * W, 30.0 + (k / COLS) as f64 * H);
        let (x0, y0, x1, y1) = (ox + PAD, oy + 8.0, ox + W - 8.0, oy + H - PAD);
        let values: Vec<f64> = j.candidates.iter().map(|c| c.goodness[k]).collect();
        let (lo, hi) = values
            .iter()
            .filter(|&&v| v > f64::MIN)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let rho = match &j.verdicts[k].spearman {
            Ok(c) => format!("rho {:+.2}", c.rho),
            Err(_) => "rho undefined".into(),
        };
        let _ = writeln!(
            s,
            r##"<rect x="{x0}" y="{y0}" width="{}" height="{}" fill="none" stroke="#888"/><text x="{x0}" y="{}">{} ({rho})</text><text x="{}" y="{}" text-anchor="end">1</text><text x="{}" y="{y1}" text-anchor="end">0</text>"##,
            x1 - x0,
            y1 - y0,
            y1 + 14.0,
            xml(name),
            x0 - 3.0,
            y0 + 9.0,
            x0 - 3.0,
        );
        for (&v, rate) in values.iter().zip(&rates) {
            let y = y1 - rate * (y1 - y0);
            if v > f64::MIN {
                let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                let x = x0 + t * (x1 - x0);
                let _ = writeln!(
                    s,
                    r##"<circle cx="{x:.1}" cy="{y:.1}" r="2.5" fill="#1565c0" fill-opacity="0.6"/>"##
                );
            } else {
                let _ = writeln!(
                    s,
                    r##"<circle cx="{x0:.1}" cy="{y:.1}" r="2.5" fill="none" stroke="#c62828"/>"##
                );
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
