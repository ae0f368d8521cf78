//! `compare`: the course experiment. Plan with every metric, score each metric's top grasps
//! under every metric, and measure how far the metrics agree (Spearman rank correlation over
//! one common candidate pool).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

use mesh_sampling::MeshSurface;
use rayon::prelude::*;
use serde::Serialize;

use super::json::{MeshReportJson, p3};
use super::plan::{PlannerArgs, config, stop_message};
use super::progress::Bars;
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use crate::planner::{
    MetricKind, PlanConfig, PlanError, Scorer, contact_model, draw_round, plan, sample_points,
    sub_seed, wrench_space,
};

/// Arguments of `compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub planner: PlannerArgs,
    #[command(flatten)]
    pub output: OutputArgs,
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
}

/// How far the metrics agree.
#[derive(Debug, Serialize)]
pub struct AgreementJson {
    /// Candidates in the common pool (the first round of the pair sampler).
    pub pool: usize,
    /// Metric order of the matrices.
    pub metrics: Vec<&'static str>,
    /// Spearman rank correlation of the "goodness" order (minimum friction negated), `null`
    /// when a metric gives every candidate the same score.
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
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing_ms: Option<f64>,
}

/// Average ranks (1-based) of the values, ties sharing their mean rank.
pub fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut out = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        let r = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            out[k] = r;
        }
        i = j + 1;
    }
    out
}

/// Spearman's rank correlation (Pearson on average ranks); `None` when either side is constant
/// or there are fewer than two values.
pub fn spearman(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() || a.len() < 2 {
        return None;
    }
    let (ra, rb) = (ranks(a), ranks(b));
    let n = a.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in ra.iter().zip(&rb) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

/// The score as "goodness": higher is better for every metric (minimum friction negated,
/// failures and infinities last).
fn goodness(kind: MetricKind, s: Option<f64>) -> f64 {
    match s {
        Some(v) if v.is_finite() => {
            if kind.higher_is_better() {
                v
            } else {
                -v
            }
        }
        _ => f64::NEG_INFINITY,
    }
}

fn scorers(mesh: &MeshSurface, cfg: &PlanConfig) -> Result<Vec<(MetricKind, Scorer)>, PlanError> {
    let model = contact_model(cfg.mu, cfg.facets, cfg.gamma)?;
    let space = wrench_space(mesh, cfg.rho)?;
    MetricKind::ALL
        .iter()
        .map(|&k| {
            Scorer::new(k, model, space, cfg.mass, sub_seed(cfg.seed, 2))
                .map(|s| (k, s))
                .map_err(|e| PlanError(format!("metric {}: {e}", k.cli_name())))
        })
        .collect()
}

/// Runs `compare`.
///
/// # Errors
/// [`AppError::BadInput`] for bad flags or mesh; [`AppError::NoFeasible`] when no metric
/// found any feasible grasp.
pub fn run(args: Args) -> Result<(), AppError> {
    let t0 = Instant::now();
    let (base, _) = config(&args.model, &args.planner, MetricKind::RobustForceClosure)?;
    let mesh = load_mesh(&args.model)?;
    let object = args
        .model
        .mesh
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let scorers = scorers(&mesh, &base).map_err(|e| AppError::BadInput(e.0))?;
    let bars = Bars::new(args.output.quiet);
    let score_all = |c: &mesh_sampling::CandidateGrasp| -> BTreeMap<&'static str, Option<f64>> {
        scorers
            .iter()
            .map(|(k, s)| {
                (
                    k.cli_name(),
                    s.score(c, &mesh).ok().filter(|v| v.is_finite()),
                )
            })
            .collect()
    };

    let mut table = Vec::new();
    let mut stops = BTreeMap::new();
    let mut any = false;
    for &kind in &MetricKind::ALL {
        let cfg = PlanConfig {
            metric: kind,
            ..base.clone()
        };
        let result = plan(&mesh, &cfg, &bars).map_err(|e| AppError::BadInput(e.0))?;
        stops.insert(kind.cli_name(), stop_message(&result, &cfg));
        any |= !result.grasps.is_empty();
        for (i, g) in result.grasps.iter().enumerate() {
            table.push(RowJson {
                object: object.clone(),
                metric: kind.cli_name(),
                trial: i + 1,
                score: g.score,
                scores: score_all(&g.candidate),
                contacts: g.candidate.contacts.map(|c| p3(&c.p_OS)),
                roll_index: g.roll_index,
            });
        }
    }
    bars.finish();

    // The common pool: the planner's first round.
    let samples = sample_points(&mesh, &base).map_err(|e| AppError::BadInput(e.0))?;
    let pool = draw_round(&mesh, &base, &samples, 0)
        .map_err(|e| AppError::BadInput(e.0))?
        .grasps;
    let pool_scores: Vec<Vec<f64>> = scorers
        .iter()
        .map(|(k, s)| {
            pool.par_iter()
                .map(|c| goodness(*k, s.score(c, &mesh).ok()))
                .collect()
        })
        .collect();
    let n = scorers.len();
    let top_sets: Vec<Vec<usize>> = pool_scores
        .iter()
        .map(|v| {
            let mut idx: Vec<usize> = (0..v.len()).collect();
            idx.sort_by(|&a, &b| v[b].total_cmp(&v[a]).then(a.cmp(&b)));
            idx.truncate(base.top);
            idx
        })
        .collect();
    let agreement = AgreementJson {
        pool: pool.len(),
        metrics: scorers.iter().map(|(k, _)| k.cli_name()).collect(),
        spearman: (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| spearman(&finite(&pool_scores[i]), &finite(&pool_scores[j])))
                    .collect()
            })
            .collect(),
        top_overlap: (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        top_sets[i]
                            .iter()
                            .filter(|x| top_sets[j].contains(x))
                            .count()
                    })
                    .collect()
            })
            .collect(),
    };
    let out = CompareJson {
        mesh: args.model.mesh.display().to_string(),
        seed: args.model.seed,
        mesh_report: MeshReportJson::of(&mesh),
        table,
        stops,
        agreement,
        timing_ms: (!args.output.no_timing).then(|| t0.elapsed().as_secs_f64() * 1e3),
    };
    args.output.write_json(&out)?;
    args.output.summary(&summary(&out));
    if !any {
        return Err(AppError::NoFeasible(format!(
            "no metric found a collision-free grasp on {}",
            args.model.mesh.display()
        )));
    }
    Ok(())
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
        s.push('\n');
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
    fn ranks_average_ties() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }

    #[test]
    fn spearman_of_monotone_and_reversed_orders() {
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
}
