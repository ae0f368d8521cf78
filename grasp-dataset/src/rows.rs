//! One object's rows: what [`grasp_planner::label`] found, with optional physics labels from
//! grasp-sim, flattened to the numbers a dataset stores.

use grasp_planner::sub_seed;
use grasp_sim::{DecompositionParams, MassSource, ObjectModel, SimGrasp, simulate};
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};
use sha2::{Digest, Sha256};

use crate::{BatchConfig, ObjectSpec};

/// Physics trials of one grasp (grasp-sim, the object where it was scored).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimLabel {
    /// Trials run.
    pub trials: usize,
    /// Trials with a valid outcome.
    pub valid: usize,
    /// Trials that held.
    pub successes: usize,
    /// `successes / valid`, `None` without a valid trial.
    pub rate: Option<f64>,
    /// Failures by mode: approach collision, no grip, drop during lift, drop during shake.
    pub failures: [usize; 4],
}

/// One grasp of one object, as a dataset row.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspRow {
    /// The object's id.
    pub object_id: String,
    /// SHA-256 of the mesh file's bytes (lowercase hex).
    pub mesh_sha256: String,
    /// The mesh's unit scale.
    pub scale: f64,
    /// The object's mass (kg).
    pub mass_kg: f64,
    /// Rank (0-based) among the planner's grasps; `None` for a drawn candidate.
    pub planned_rank: Option<usize>,
    /// Pose of the grasp frame G in O, 4x4 homogeneous, row-major.
    pub X_OG: [f64; 16],
    /// The two contacts (m, frame O): `[x0, y0, z0, x1, y1, z1]`.
    pub contacts: [f64; 6],
    /// Their outward unit normals (frame O), in the same layout.
    pub normals: [f64; 6],
    /// Contact distance (m).
    pub width: f64,
    /// The roll angle about the closing axis (rad).
    pub roll: f64,
    /// Score per metric ([`grasp_planner::Labels::metrics`] order); `None` where it failed.
    pub scores: Vec<Option<f64>>,
    /// Physics trials, when the batch simulates.
    pub sim: Option<SimLabel>,
}

/// What became of one object.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ObjectStatus {
    /// Planned and labelled.
    Ok,
    /// The planner found no feasible grasp (its reason); the drawn candidates may still be
    /// rows.
    NoFeasible(String),
    /// The object could not be labelled at all (the error): an unreadable or broken mesh.
    Error(String),
}

impl ObjectStatus {
    /// `ok`, `no_feasible` or `error`, as the shard manifest names it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::NoFeasible(_) => "no_feasible",
            Self::Error(_) => "error",
        }
    }

    /// The reason of `NoFeasible` or `Error`.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Self::Ok => None,
            Self::NoFeasible(r) | Self::Error(r) => Some(r),
        }
    }
}

/// One object's rows and status.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectRows {
    /// The object.
    pub spec: ObjectSpec,
    /// SHA-256 of its mesh file (lowercase hex); `None` when the file cannot be read.
    pub mesh_sha256: Option<String>,
    /// What became of it.
    pub status: ObjectStatus,
    /// Its rows: planned grasps best first, then candidates.
    pub rows: Vec<GraspRow>,
}

/// The seed of one object: from the run's seed and the mesh's content, so an object's rows
/// are the same whichever shard, position or machine labels it.
pub fn object_seed(run_seed: u64, mesh_sha256: &[u8; 32]) -> u64 {
    let mut first = [0u8; 8];
    first.copy_from_slice(&mesh_sha256[..8]);
    sub_seed(run_seed, u64::from_le_bytes(first))
}

/// Lowercase hex of a digest (the rows' and the manifests' SHA-256 spelling).
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Labels one object under `cfg`: reads and hashes the mesh, plans and scores
/// ([`grasp_planner::label`], the configuration's seed replaced by [`object_seed`], its masses
/// by the object's), and with `cfg.simulate` runs the trials of every row on the object where
/// it was scored (the u-th row seeded `sub_seed(seed, 1000 + u)`). Never fails: what goes
/// wrong is the object's [`ObjectStatus`].
pub fn label_object(spec: &ObjectSpec, cfg: &BatchConfig) -> ObjectRows {
    let mut out = ObjectRows {
        spec: spec.clone(),
        mesh_sha256: None,
        status: ObjectStatus::Ok,
        rows: Vec::new(),
    };
    let bytes = match std::fs::read(&spec.mesh) {
        Ok(b) => b,
        Err(e) => {
            out.status = ObjectStatus::Error(format!("cannot read {}: {e}", spec.mesh.display()));
            return out;
        }
    };
    let digest: [u8; 32] = Sha256::digest(&bytes).into();
    let sha = hex(&digest);
    out.mesh_sha256 = Some(sha.clone());
    match rows_of(spec, cfg, &digest, &sha) {
        Ok((status, rows)) => {
            out.status = status;
            out.rows = rows;
        }
        Err(e) => out.status = ObjectStatus::Error(e),
    }
    out
}

fn rows_of(
    spec: &ObjectSpec,
    cfg: &BatchConfig,
    digest: &[u8; 32],
    sha: &str,
) -> Result<(ObjectStatus, Vec<GraspRow>), String> {
    let options = LoadOptions::new().with_scale(spec.scale);
    let mesh = MeshSurface::load(&spec.mesh, &options, &RepairOptions::default())
        .map_err(|e| format!("{}: {e}", spec.mesh.display()))?;
    let seed = object_seed(cfg.seed, digest);
    let mut plan_cfg = cfg.plan.clone();
    plan_cfg.seed = seed;
    if let grasp_planner::Ranking::Pfc(r) = &mut plan_cfg.ranking {
        r.mass_kg = spec.mass_kg;
    }
    let label_cfg = grasp_planner::LabelConfig {
        mass_kg: spec.mass_kg,
        ..cfg.label.clone()
    };
    let labels = grasp_planner::label(&mesh, &plan_cfg, &label_cfg).map_err(|e| e.to_string())?;
    let sims = match &cfg.simulate {
        None => vec![None; labels.grasps.len()],
        Some(protocol) => {
            let mesh_T = mesh.transformed(&labels.X_TO);
            let object = ObjectModel::from_mesh_with_mass(
                &mesh_T,
                cfg.collider,
                &DecompositionParams::default(),
                MassSource::Auto,
            )
            .map_err(|e| format!("simulation: {e}"))?;
            let protocol = grasp_sim::Protocol {
                object_mass: spec.mass_kg,
                ..*protocol
            };
            labels
                .grasps
                .iter()
                .enumerate()
                .map(|(u, g)| {
                    let grasp = SimGrasp::new(labels.X_TO * g.grasp.X_OG, g.grasp.candidate.width)?;
                    let s = simulate(
                        &grasp,
                        &object,
                        &plan_cfg.gripper,
                        &protocol,
                        sub_seed(seed, 1000 + u as u64),
                    )?;
                    let f = &s.failure_modes;
                    Ok(Some(SimLabel {
                        trials: s.trials,
                        valid: s.valid(),
                        successes: s.successes,
                        rate: s.success_rate(),
                        failures: [
                            f.approach_collision,
                            f.no_grip,
                            f.drop_during_lift,
                            f.drop_during_shake,
                        ],
                    }))
                })
                .collect::<Result<Vec<_>, grasp_sim::SimError>>()
                .map_err(|e| format!("simulation: {e}"))?
        }
    };
    let rows = labels
        .grasps
        .iter()
        .zip(sims)
        .map(|(g, sim)| {
            let m = g.grasp.X_OG.to_homogeneous();
            let c = &g.grasp.candidate.contacts;
            GraspRow {
                object_id: spec.id.clone(),
                mesh_sha256: sha.to_string(),
                scale: spec.scale,
                mass_kg: spec.mass_kg,
                planned_rank: g.planned_rank,
                X_OG: std::array::from_fn(|k| m[(k / 4, k % 4)]),
                contacts: std::array::from_fn(|k| c[k / 3].p_OS[k % 3]),
                normals: std::array::from_fn(|k| c[k / 3].n_out_O[k % 3]),
                width: g.grasp.candidate.width,
                roll: g.grasp.theta,
                scores: g.scores.clone(),
                sim,
            }
        })
        .collect();
    let status = if labels.plan.grasps.is_empty() {
        ObjectStatus::NoFeasible(labels.plan.stop_message(&plan_cfg))
    } else {
        ObjectStatus::Ok
    };
    Ok((status, rows))
}
