//! `score`: every metric for given contact pairs, normals taken from the mesh.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use friction_cone::{Contact, SurfacePoint};
use grasp_metrics::{DEFAULT_F_MAX, GraspMetric, Gravity, Metric, SpanCertificate};
use mesh_sampling::{CandidateGrasp, MeshSurface};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::choices::plan_error_message;
use super::json::{MeshReportJson, p3, v3};
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use grasp_planner::{COURSE_GRAVITY, RhoChoice, contact_model, sub_seed, wrench_space};

/// Arguments of `score`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// JSON file with the contact pairs: `{"grasps": [{"contacts": [[x,y,z],[x,y,z]]}]}` (m, frame O).
    #[arg(long)]
    pub grasps: PathBuf,
    /// Also list each grasp's wrench generators (6 x m, the columns exact epsilon uses) and rho.
    #[arg(long)]
    pub emit_wrenches: bool,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The input file.
#[derive(Debug, Deserialize)]
pub struct GraspsFile {
    /// The grasps.
    pub grasps: Vec<GraspIn>,
}

/// One input grasp.
#[derive(Debug, Deserialize)]
pub struct GraspIn {
    /// Two contact points (m, frame O); extra fields (normals, scores) are ignored.
    pub contacts: Vec<[f64; 3]>,
}

/// One scored grasp.
#[derive(Debug, Serialize)]
pub struct ScoredJson {
    /// The contacts projected onto the mesh (m, frame O).
    pub contacts: [[f64; 3]; 2],
    /// Outward unit normals at the projected contacts (frame O).
    pub normals: [[f64; 3]; 2],
    /// Distance from each given point to its projection (m).
    pub projection_distance: [f64; 2],
    /// Contact distance after projection (m).
    pub width: f64,
    /// Every metric by grasp-metrics name; `null` for an infinite minimum friction or a
    /// metric that failed (see `errors`).
    pub scores: BTreeMap<&'static str, Option<f64>>,
    /// Metrics that could not be computed, with the reason.
    pub errors: BTreeMap<&'static str, String>,
    /// rho (m), with `--emit-wrenches`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rho: Option<f64>,
    /// The 6 x m generator matrix, one array per row, with `--emit-wrenches`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wrench_generators: Option<Vec<Vec<f64>>>,
}

/// Parameters used.
#[derive(Debug, Serialize)]
pub struct ScoreParams {
    pub mesh: String,
    pub scale: f64,
    pub mu: f64,
    pub gamma: f64,
    pub facets: usize,
    pub mass: f64,
    pub rho: f64,
    pub rho_mode: &'static str,
    pub center_of_mass: [f64; 3],
    pub seed: u64,
}

/// The whole output.
#[derive(Debug, Serialize)]
pub struct ScoreJson {
    pub params: ScoreParams,
    pub mesh_report: MeshReportJson,
    pub grasps: Vec<ScoredJson>,
}

/// Every grasp-metrics metric with the run's mass and seed (the planner's seeds, so `plan`
/// and `score` agree).
///
/// # Errors
/// A message for a bad mass.
pub fn all_metrics(mass: f64, seed: u64) -> Result<Vec<Metric>, String> {
    let s = sub_seed(seed, 2);
    let gravity = Gravity::new(mass, COURSE_GRAVITY).map_err(|e| format!("--mass: {e}"))?;
    Metric::NAMES
        .iter()
        .map(|name| {
            let m = Metric::from_name(name).map_err(|e| e.to_string())?;
            Ok(match m {
                Metric::ForceClosureSpan(_) => Metric::ForceClosureSpan(SpanCertificate::Qp),
                Metric::GravityResistance(_) => Metric::GravityResistance(gravity),
                Metric::GravityMargin { .. } => Metric::GravityMargin {
                    gravity,
                    f_max: DEFAULT_F_MAX,
                },
                Metric::FerrariCannySampled(p) => {
                    Metric::FerrariCannySampled(grasp_metrics::SampledParams { seed: s, ..p })
                }
                Metric::RobustForceClosure(p) => {
                    Metric::RobustForceClosure(grasp_metrics::RobustParams { seed: s, ..p })
                }
                other => other,
            })
        })
        .collect()
}

fn project(mesh: &MeshSurface, p: [f64; 3], what: &str) -> Result<(SurfacePoint, f64), AppError> {
    let q = nalgebra::Point3::from(p);
    let pr = mesh
        .project_point(&q)
        .map_err(|e| AppError::BadInput(format!("{what}: {e}")))?;
    Ok((pr.surface_point(), pr.distance()))
}

/// Parses the contact pairs of a `score --grasps` file; the message says which grasp is
/// malformed and what was expected.
pub fn parse_grasps(text: &str) -> Result<Vec<[[f64; 3]; 2]>, String> {
    let file: GraspsFile = serde_json::from_str(text).map_err(|e| {
        format!("expected {{\"grasps\": [{{\"contacts\": [[x,y,z],[x,y,z]]}}]}}: {e}")
    })?;
    file.grasps
        .iter()
        .enumerate()
        .map(|(i, g)| match g.contacts.as_slice() {
            [a, b] => Ok([*a, *b]),
            other => Err(format!(
                "grasp {i} has {} contacts, expected 2",
                other.len()
            )),
        })
        .collect()
}

/// Runs `score`.
///
/// # Errors
/// [`AppError::BadInput`] for a bad mesh, grasps file or flag.
pub fn run(args: Args) -> Result<(), AppError> {
    let text = std::fs::read_to_string(&args.grasps).map_err(|e| {
        AppError::BadInput(format!(
            "--grasps {}: cannot read: {e}",
            args.grasps.display()
        ))
    })?;
    let pairs = parse_grasps(&text)
        .map_err(|m| AppError::BadInput(format!("--grasps {}: {m}", args.grasps.display())))?;
    let m = &args.model;
    let model = contact_model(m.mu, m.facets, m.gamma)
        .map_err(|e| AppError::BadInput(plan_error_message(&e)))?;
    let mesh = load_mesh(m)?;
    let space =
        wrench_space(&mesh, m.rho).map_err(|e| AppError::BadInput(plan_error_message(&e)))?;
    let metrics = all_metrics(m.mass, m.seed).map_err(AppError::BadInput)?;
    let mut inputs = Vec::with_capacity(pairs.len());
    for (i, g) in pairs.iter().enumerate() {
        let (a, da) = project(&mesh, g[0], &format!("grasp {i} contact 0"))?;
        let (b, db) = project(&mesh, g[1], &format!("grasp {i} contact 1"))?;
        inputs.push((CandidateGrasp::new(a, b), [da, db]));
    }
    let grasps: Vec<ScoredJson> = inputs
        .par_iter()
        .map(|(c, dist)| score_one(c, *dist, &metrics, model, space, &mesh, args.emit_wrenches))
        .collect();
    let out = ScoreJson {
        params: ScoreParams {
            mesh: m.mesh.display().to_string(),
            scale: m.scale,
            mu: m.mu,
            gamma: m.gamma,
            facets: m.facets,
            mass: m.mass,
            rho: space.rho(),
            rho_mode: match m.rho {
                RhoChoice::Auto => "auto",
                RhoChoice::Value(_) => "given",
            },
            center_of_mass: p3(&space.centre()),
            seed: m.seed,
        },
        mesh_report: MeshReportJson::of(&mesh),
        grasps,
    };
    args.output.write_json(&out)?;
    let mut s = String::new();
    for (i, g) in out.grasps.iter().enumerate() {
        let _ = write!(s, "grasp {i}: width {:.4} m", g.width);
        for (k, v) in &g.scores {
            match v {
                Some(v) => {
                    let _ = write!(s, ", {k} {v:.4}");
                }
                None => {
                    let _ = write!(s, ", {k} -");
                }
            }
        }
        s.push('\n');
        for (k, e) in &g.errors {
            let _ = writeln!(s, "  {k}: {e}");
        }
    }
    args.output.summary(&s);
    Ok(())
}

fn score_one(
    c: &CandidateGrasp,
    dist: [f64; 2],
    metrics: &[Metric],
    model: friction_cone::ContactModel,
    space: friction_cone::WrenchSpace,
    mesh: &MeshSurface,
    emit: bool,
) -> ScoredJson {
    let mut scores = BTreeMap::new();
    let mut errors = BTreeMap::new();
    let contacts: Result<Vec<Contact>, String> = c
        .contacts
        .iter()
        .map(|s| s.to_contact().map_err(|e| e.to_string()))
        .collect();
    let grasp = contacts.and_then(|cs| {
        grasp_metrics::ContactGrasp::new(&cs, model, space).map_err(|e| e.to_string())
    });
    let mut generators = None;
    match &grasp {
        Ok(g) => {
            for m in metrics {
                match m.score(g, Some(mesh)) {
                    Ok(v) => {
                        scores.insert(m.name(), v.is_finite().then_some(v));
                    }
                    Err(e) => {
                        scores.insert(m.name(), None);
                        errors.insert(m.name(), e.to_string());
                    }
                }
            }
            if emit {
                match g.wrench_generators() {
                    Ok(cols) => {
                        generators = Some(
                            (0..6)
                                .map(|r| cols.iter().map(|c| c[r]).collect())
                                .collect(),
                        );
                    }
                    Err(e) => {
                        errors.insert("wrench_generators", e.to_string());
                    }
                }
            }
        }
        Err(e) => {
            for m in metrics {
                scores.insert(m.name(), None);
                errors.insert(m.name(), e.clone());
            }
        }
    }
    ScoredJson {
        contacts: c.contacts.map(|s| p3(&s.p_OS)),
        normals: c.contacts.map(|s| v3(&s.n_out_O)),
        projection_distance: dist,
        width: c.width,
        scores,
        errors,
        rho: emit.then(|| space.rho()),
        wrench_generators: generators,
    }
}
