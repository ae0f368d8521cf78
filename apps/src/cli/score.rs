//! `score`: every metric for given contact pairs, normals taken from the mesh.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::choices::plan_error_message;
use super::json::{MeshReportJson, p3, v3};
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use grasp_planner::{
    PairScores, ProjectedPair, all_metrics, contact_model, project_pair, score_pair, wrench_space,
};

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
    let metrics =
        all_metrics(m.mass, m.seed).map_err(|e| AppError::BadInput(format!("--mass: {e}")))?;
    let inputs = pairs
        .iter()
        .enumerate()
        .map(|(i, g)| {
            project_pair(&mesh, *g).map_err(|e| AppError::BadInput(format!("grasp {i} {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let grasps: Vec<ScoredJson> = inputs
        .par_iter()
        .map(|p| {
            let scored = score_pair(
                &p.candidate,
                &metrics,
                model,
                space,
                &mesh,
                args.emit_wrenches,
            );
            scored_json(p, scored, space.rho(), args.emit_wrenches)
        })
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
            rho_mode: m.rho.mode(),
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

fn scored_json(p: &ProjectedPair, scored: PairScores, rho: f64, emit: bool) -> ScoredJson {
    let mut scores = BTreeMap::new();
    let mut errors = BTreeMap::new();
    for m in scored.scores {
        match m.score {
            Ok(v) => {
                scores.insert(m.metric, v.is_finite().then_some(v));
            }
            Err(e) => {
                scores.insert(m.metric, None);
                errors.insert(m.metric, e);
            }
        }
    }
    let wrench_generators = match scored.wrench_generators {
        Some(Ok(cols)) => Some(
            (0..6)
                .map(|r| cols.iter().map(|c| c[r]).collect())
                .collect(),
        ),
        Some(Err(e)) => {
            errors.insert("wrench_generators", e);
            None
        }
        None => None,
    };
    let c = &p.candidate;
    ScoredJson {
        contacts: c.contacts.map(|s| p3(&s.p_OS)),
        normals: c.contacts.map(|s| v3(&s.n_out_O)),
        projection_distance: p.distance,
        width: c.width,
        scores,
        errors,
        rho: emit.then_some(rho),
        wrench_generators,
    }
}
