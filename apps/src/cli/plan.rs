//! `plan`: the course planner on one mesh, with a human summary, JSON and an SVG picture.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use super::choices::{
    CheckDepthArg, CollisionArg, MetricArg, PointsArg, SamplerArg, plan_error_message,
};
use super::json::{GripperJson, MeshReportJson, p3, rows4, v3};
use super::progress::Bars;
use super::{ModelArgs, OutputArgs, load_mesh};
use crate::error::AppError;
use grasp_metrics::GraspMetric;
use grasp_planner::{
    BoundDefaults, Bounds, JudgeError, NoGraspReason, PlanConfig, PlanError, PlanResult, PoseNoise,
    Ranking, VerifyConfig, normalization_rule, plan, plan_verified,
};

/// Arguments of `plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Metric that ranks the candidates. Default: the profile's (`course`: robust force
    /// closure; `physical`: the probability of force closure, which no metric replaces
    /// unless given here).
    #[arg(long, value_enum)]
    pub metric: Option<MetricArg>,
    #[command(flatten)]
    pub planner: PlannerArgs,
    #[command(flatten)]
    pub pfc: PfcArgs,
    /// Try the best `--verify-pool` grasps in physics (grasp-sim, the automatic collider, the
    /// object placed as planned, `--mass`), N trials each within `--verify-budget`, and return
    /// the best `--top` by the lower end of their 95 % success interval, each with its rate in
    /// the JSON. 0: off.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub verify_sim: usize,
    /// How many of the planner's best grasps `--verify-sim` tries (at least `--top`).
    #[arg(long, default_value_t = 10)]
    pub verify_pool: usize,
    /// Wall-time budget (s) of the whole command with `--verify-sim`, from loading the mesh to
    /// the last trial: a grasp is tried only while one as long as the last still fits, and
    /// the grasps left keep the planner's order behind the tried ones.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub verify_budget: f64,
    /// Draw the selected grasps to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// The same picture as a PNG file (rasterised with resvg).
    #[arg(long)]
    pub png: Option<PathBuf>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The planner's flags (shared by `plan` and `compare`).
#[derive(Debug, Clone, clap::Args)]
pub struct PlannerArgs {
    /// Planning profile. `course`: the course's method (contact pairs of mesh vertices,
    /// fingertips on the contacts, ranked by `--metric`). `physical`: grasps seen from the
    /// gripper (antipodal candidates 5 degrees inside the friction cones, the pads' centre on
    /// the contacts, widths 2 mm above the closed gap to 6 mm per side below the open fingers,
    /// ranked by the probability that the closing jaws hold under pose and friction noise:
    /// `--pose-sigma`, `--rotation-sigma`, `--mu-sigma`, `--pfc-samples`). Default: `physical`
    /// for `plan` and `pick`; `course` for `compare` (the course's table) and `evaluate`.
    #[arg(long, value_enum)]
    pub profile: Option<ProfileArg>,
    /// Candidate sampler: random pairs of sample points (course) or antipodal rays. Default:
    /// the profile's (`course`: pairs, `physical`: antipodal).
    #[arg(long, value_enum)]
    pub sampler: Option<SamplerArg>,
    /// Sample points for the pair sampler: mesh vertices (course) or area-uniform points.
    #[arg(long, value_enum, default_value_t = PointsArg::Vertices)]
    pub points: PointsArg,
    /// Number of sample points N.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Candidate pairs drawn and scored per round.
    #[arg(long, default_value_t = 500)]
    pub pairs: usize,
    /// Number of feasible grasps to return.
    #[arg(long, default_value_t = 5)]
    pub top: usize,
    /// Roll angles about the closing axis checked per grasp.
    #[arg(long, default_value_t = 100)]
    pub orientations: usize,
    /// Collision check: the course's segments, the swept check with the table, or the open
    /// gripper's approach with the table. Default: the profile's (`course`: swept, `physical`:
    /// approach, the jaws stopping where they first touch).
    #[arg(long, value_enum)]
    pub collision: Option<CollisionArg>,
    /// Baxter's finger set: `narrow` (contacts 0.01-0.04 m apart, the course) or `wide`
    /// (0.03-0.075 m, the course's later years).
    #[arg(long, value_enum, default_value_t = Fingers::Narrow)]
    pub fingers: Fingers,
    /// Smallest contact distance (m); default the fingers' smallest opening.
    #[arg(long, allow_negative_numbers = true)]
    pub min_width: Option<f64>,
    /// Largest contact distance (m); default the fingers' largest opening.
    #[arg(long, allow_negative_numbers = true)]
    pub max_width: Option<f64>,
    /// Both contacts at least this far above the table (m). Default: as low as the fingers can
    /// reach while clearing the table by `--table-clearance` (`compare`: the course's 0.03).
    #[arg(long, allow_negative_numbers = true)]
    pub min_height: Option<f64>,
    /// How far the gripper must stay above the table (m) in the swept collision check.
    /// Default 0.005 (`compare`: 0, the course's check).
    #[arg(long, allow_negative_numbers = true)]
    pub table_clearance: Option<f64>,
    /// Sampling rounds (the first included) before giving up.
    #[arg(long, default_value_t = 5)]
    pub max_rounds: usize,
    /// How far down the ranking each round collision-checks: `top` is the course's rule (only
    /// the current top N; resample when they collide), `until-top` keeps checking the next
    /// best until N feasible grasps are found or the round's pool is exhausted.
    #[arg(long, value_enum, default_value_t = CheckDepthArg::UntilTop)]
    pub check_depth: CheckDepthArg,
}

/// The physical profile's noise model and sample count (`plan` and `pick`).
#[derive(Debug, Clone, clap::Args)]
pub struct PfcArgs {
    /// `physical`: standard deviation of the gripper's position error along each axis of its
    /// frame (m); Baxter's repeatability and the camera's error are a few millimetres.
    #[arg(long, default_value_t = 0.003, allow_negative_numbers = true)]
    pub pose_sigma: f64,
    /// `physical`: standard deviation of the gripper's rotation error about each axis (rad).
    #[arg(long, default_value_t = 0.035, allow_negative_numbers = true)]
    pub rotation_sigma: f64,
    /// `physical`: friction uncertainty, the sigma of log(mu) (mu is drawn log-normal around
    /// `--mu`).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub mu_sigma: f64,
    /// `physical`: perturbed gripper poses per candidate for the probability of force closure.
    #[arg(long, default_value_t = 50)]
    pub pfc_samples: usize,
    /// `physical`: the least probability of force closure of a returned grasp (0-1); an
    /// object with none this likely to hold is refused (exit 3).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub min_pfc: f64,
}

/// `--profile`: how candidates are made and ranked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProfileArg {
    /// The course's method ([`PlanConfig::course`]).
    Course,
    /// Grasps seen from the gripper, ranked by how likely they hold ([`PlanConfig::physical`]).
    Physical,
}

impl ProfileArg {
    /// Its name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Course => "course",
            Self::Physical => "physical",
        }
    }
}

/// `--fingers`: which of Baxter's finger sets is mounted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Fingers {
    /// Contacts 0.01-0.04 m apart (the course).
    Narrow,
    /// Contacts 0.03-0.075 m apart (the course's later years).
    Wide,
}

impl Fingers {
    /// The contact distances (m) the fingers can hold.
    pub fn range(self) -> (f64, f64) {
        match self {
            Self::Narrow => (0.01, 0.04),
            Self::Wide => (0.03, 0.075),
        }
    }

    /// Baxter's gripper with these fingers: grasp-planner's model of their opening
    /// ([`grasp_planner::gripper_with`] over [`Fingers::range`]).
    ///
    /// # Errors
    /// The planner's refusal of the range (none for the two finger sets).
    pub fn gripper(self) -> Result<gripper_collision::ParallelGripper, PlanError> {
        let (lo, hi) = self.range();
        grasp_planner::gripper_with(lo, hi, lo, hi).map(|(g, _)| g)
    }

    /// Its name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Narrow => "narrow",
            Self::Wide => "wide",
        }
    }
}

/// Every parameter used.
#[derive(Debug, Serialize)]
pub struct ParamsJson {
    pub mesh: String,
    pub scale: f64,
    /// `course` or `physical`.
    pub profile: &'static str,
    /// `as-modelled` (the mesh's z up) or `rest` (where the object settles; see `rest`).
    pub placement: &'static str,
    /// What ranked the grasps: a metric's name or `pfc`.
    pub metric: &'static str,
    pub sampler: &'static str,
    pub points: &'static str,
    pub samples: usize,
    pub pairs: usize,
    pub top: usize,
    pub orientations: usize,
    pub collision: &'static str,
    pub mu: f64,
    pub gamma: f64,
    pub facets: usize,
    pub mass: f64,
    /// The rho used (m).
    pub rho: f64,
    /// `"auto"` or `"given"`.
    pub rho_mode: &'static str,
    pub min_width: f64,
    pub max_width: f64,
    pub min_height: f64,
    /// Clearance kept above the table in the swept check (m).
    pub table_clearance: f64,
    /// `narrow` or `wide`.
    pub fingers: &'static str,
    /// Table height (m, z in the table frame T; T = O as modelled): the mesh's lowest point.
    pub table_z: f64,
    pub max_rounds: usize,
    /// `"top"` or `"until-top"` (see `--check-depth`).
    pub check_depth: &'static str,
    pub seed: u64,
    /// Physics trials per grasp of `--verify-sim` (0: off).
    pub verify_sim: usize,
    /// How `normalized_score` is computed.
    pub normalization: &'static str,
    pub gripper: GripperJson,
}

/// The resting pose the plan is for: the object put down as modelled, toppled onto a stable
/// face (mesh-sampling's `resting_pose`). The grasps stay in O.
#[derive(Debug, Serialize)]
pub struct RestJson {
    /// Orientation of O on the table, frame T (z up), as a quaternion `[x, y, z, w]`.
    pub R_TO_xyzw: [f64; 4],
    /// The direction into the table at rest (unit, frame O).
    pub down_O: [f64; 3],
    /// How far the mass centre's projection is inside the support polygon (m).
    pub margin: f64,
    /// Height of the mass centre above the table (m).
    pub height: f64,
    /// Pivots from the modelled pose to the resting one (0: it already rested as modelled).
    pub pivots: usize,
    /// The mesh vertices on the table (the support polygon's corners).
    pub support_vertices: Vec<u32>,
}

impl RestJson {
    /// The record of `rest`.
    pub fn of(rest: &mesh_sampling::RestingPose) -> Self {
        let q = rest.R_TO.quaternion();
        Self {
            R_TO_xyzw: [q.i, q.j, q.k, q.w],
            down_O: v3(&rest.down_O),
            margin: rest.margin,
            height: rest.height,
            pivots: rest.pivots,
            support_vertices: rest.support.clone(),
        }
    }
}

/// One returned grasp.
#[derive(Debug, Serialize)]
pub struct GraspJson {
    /// Contact points (m, frame O).
    pub contacts: [[f64; 3]; 2],
    /// Outward unit normals at the contacts (frame O).
    pub normals: [[f64; 3]; 2],
    /// Contact distance (m).
    pub width: f64,
    /// Raw metric score.
    pub score: f64,
    /// Score relative to the best scored candidate.
    pub normalized_score: f64,
    /// First collision-free roll index i (theta = 2 pi i / orientations).
    pub roll_index: usize,
    /// That roll angle (rad).
    pub roll_angle: f64,
    /// Pose of the grasp frame G in O, 4x4 homogeneous, one array per row.
    pub X_OG: [[f64; 4]; 4],
    /// Sampling round (0-based) that drew it.
    pub round: usize,
    /// Its physics trials under `--verify-sim` (absent without it; `null` when the budget ran
    /// out before it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulated: Option<Option<VerifiedJson>>,
}

/// One grasp's `--verify-sim` trials.
#[derive(Debug, Serialize)]
pub struct VerifiedJson {
    /// Its rank (0-based) in the planner's order before the trials.
    pub planned_rank: usize,
    pub successes: usize,
    pub trials: usize,
    /// Trials with a valid outcome.
    pub valid: usize,
    /// `successes / valid`, `null` without a valid trial.
    pub success_rate: Option<f64>,
    /// The rate's 95 % Wilson interval: the grasps are ranked by its lower end.
    pub wilson_95: [f64; 2],
}

/// Wall time per stage (ms).
#[derive(Debug, Serialize)]
pub struct TimingJson {
    pub load: f64,
    pub sample: f64,
    pub score: f64,
    pub collision: f64,
    pub planning: f64,
    pub total: f64,
}

/// Counts.
#[derive(Debug, Serialize)]
pub struct CountsJson {
    pub sampled: usize,
    pub draws: usize,
    pub filtered: usize,
    pub filtered_too_low: usize,
    pub filtered_width: usize,
    pub filtered_repeated: usize,
    pub filtered_missed: usize,
    pub filtered_outside_cone: usize,
    pub duplicates: usize,
    pub scored: usize,
    pub score_errors: usize,
    pub collision_checked: usize,
    pub collision_rejected: usize,
    pub feasible: usize,
    pub rounds: usize,
}

/// The whole `plan` output.
#[derive(Debug, Serialize)]
pub struct PlanJson {
    pub params: ParamsJson,
    pub mesh_report: MeshReportJson,
    /// How the object lies on the table the grasps were planned for (placement `rest`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest: Option<RestJson>,
    pub grasps: Vec<GraspJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing_ms: Option<TimingJson>,
    pub counts: CountsJson,
    /// `found_top`, `round_limit` or `candidates_exhausted`.
    pub stop: &'static str,
    pub message: String,
    pub warnings: Vec<String>,
}

/// Builds the planner configuration from the flags (`pfc`: the physical profile's noise flags,
/// its defaults without them; `default_profile`: the command's profile when `--profile` is not
/// given); also says whether the gripper's opening range had to be widened for the width
/// bounds.
///
/// # Errors
/// [`AppError::BadInput`] for inconsistent width bounds.
pub fn config(
    m: &ModelArgs,
    pa: &PlannerArgs,
    pfc: Option<&PfcArgs>,
    metric: Option<MetricArg>,
    defaults: BoundDefaults,
    default_profile: ProfileArg,
) -> Result<(PlanConfig, bool), AppError> {
    let profile = pa.profile.unwrap_or(default_profile);
    // Every command checks the mass, not only the gravity metric's: one convention for --mass.
    if !(m.mass.is_finite() && m.mass > 0.0) {
        return Err(AppError::BadInput(format!(
            "--mass must be positive and finite (kg), got {}",
            m.mass
        )));
    }
    let bounds = Bounds {
        min_width: pa.min_width,
        max_width: pa.max_width,
        min_height: pa.min_height,
        table_clearance: pa.table_clearance,
    };
    let metric_of = |a: MetricArg| a.metric(m.mass).map_err(AppError::BadInput);
    let bad = |e: grasp_planner::PlanError| AppError::BadInput(plan_error_message(&e));
    let (mut cfg, widened) = match profile {
        ProfileArg::Course => {
            let mut cfg =
                PlanConfig::course(metric_of(metric.unwrap_or(MetricArg::RobustForceClosure))?);
            let widened = cfg
                .fit_fingers(pa.fingers.range(), bounds, defaults)
                .map_err(bad)?;
            cfg.sampler = pa.sampler.unwrap_or(SamplerArg::Pairs).sampler();
            (cfg, widened)
        }
        ProfileArg::Physical => {
            let fingers = pa.fingers.gripper().map_err(bad)?;
            let mut cfg = PlanConfig::physical_with(fingers).map_err(bad)?;
            if let Some(a) = metric {
                cfg.metric = metric_of(a)?;
                cfg.ranking = Ranking::Metric;
            }
            if let Ranking::Pfc(r) = &mut cfg.ranking {
                r.mass_kg = m.mass;
                if let Some(a) = pfc {
                    r.samples = a.pfc_samples;
                    r.min_probability = a.min_pfc;
                    r.noise = PoseNoise {
                        translation_m: a.pose_sigma,
                        rotation_rad: a.rotation_sigma,
                        log_mu: a.mu_sigma,
                    };
                }
            }
            // The profile's bounds unless given; the planner refuses widths its fingers cannot
            // hold.
            cfg.min_width = bounds.min_width.unwrap_or(cfg.min_width);
            cfg.max_width = bounds.max_width.unwrap_or(cfg.max_width);
            cfg.min_height = bounds.min_height.unwrap_or(cfg.min_height);
            cfg.table_clearance = bounds.table_clearance.unwrap_or(cfg.table_clearance);
            if let Some(s) = pa.sampler {
                cfg.sampler = s.sampler();
            }
            (cfg, false)
        }
    };
    cfg.points = pa.points.source();
    cfg.samples = pa.samples;
    cfg.pairs = pa.pairs;
    cfg.top = pa.top;
    cfg.orientations = pa.orientations;
    if let Some(c) = pa.collision {
        cfg.collision = c.check();
    }
    cfg.mu = m.mu;
    cfg.gamma = m.gamma;
    cfg.facets = m.facets;
    cfg.rho = m.rho;
    cfg.max_rounds = pa.max_rounds;
    cfg.check_depth = pa.check_depth.depth();
    cfg.seed = m.seed;
    Ok((cfg, widened))
}

/// What a person can change when no grasp was found: grasp-planner's
/// [`PlanResult::no_grasp_reason`] in words, with the flag that moves it. Empty when grasps
/// were found.
pub fn no_grasp_hint(
    result: &PlanResult,
    cfg: &PlanConfig,
    mesh: &mesh_sampling::MeshSurface,
) -> String {
    let extent = |e: &nalgebra::Vector3<f64>| format!("{:.3} x {:.3} x {:.3} m", e.x, e.y, e.z);
    match result.no_grasp_reason(cfg, mesh) {
        None => String::new(),
        Some(NoGraspReason::Width {
            min_width,
            max_width,
            extent: e,
            likely_not_metres,
        }) => format!(
            "no two candidate contacts are {min_width}-{max_width} m apart: the object is {}{}; --fingers wide holds 0.03-0.075 m",
            extent(&e),
            if likely_not_metres {
                " (is the file in metres? --scale 0.001 reads millimetres, 0.0254 inches)"
            } else {
                ""
            }
        ),
        Some(NoGraspReason::TooLow {
            min_height,
            extent: e,
        }) => format!(
            "every candidate had a contact within --min-height {min_height} m of the table (the object is {}); lower --min-height",
            extent(&e)
        ),
        Some(NoGraspReason::Unreachable { reach_checked }) => format!(
            "the arm can execute none of the {reach_checked} collision-free grasps it tried: move the object nearer the arm or use the other --arm"
        ),
        Some(NoGraspReason::Unlikely {
            min_probability,
            unlikely,
        }) => format!(
            "each of the {unlikely} collision-free grasps holds with a probability of force closure below --min-pfc {min_probability} under the pose and friction noise: none is expected to hold; --min-pfc 0 returns them anyway"
        ),
        Some(NoGraspReason::AllCollide {
            collision_checked,
            orientations,
        }) => format!(
            "all {collision_checked} collision-checked grasps collide with the object or the table at each of the {orientations} rolls; {}",
            match cfg.sampler {
                grasp_planner::Sampler::Pairs => {
                    "--sampler antipodal or --points surface gives other candidates"
                }
                // The antipodal candidates are where the fingers close; what collides is the
                // rest of the object, too wide for them around every such place.
                grasp_planner::Sampler::Antipodal => {
                    "the open fingers do not fit around the object wherever they would close on it; --fingers wide opens to 0.075 m"
                }
            }
        ),
        Some(NoGraspReason::NoneFeasible { scored }) => format!(
            "{scored} candidates scored, none feasible; more --max-rounds or --pairs draw more"
        ),
    }
}

/// What ranked a run's grasps, as the command line spells it: `pfc`, or the metric's name.
pub fn ranking_name(cfg: &PlanConfig, metric: Option<MetricArg>) -> &'static str {
    match cfg.ranking {
        Ranking::Pfc(_) => "pfc",
        Ranking::Metric => metric.unwrap_or(MetricArg::RobustForceClosure).cli_name(),
    }
}

/// Runs `plan`.
///
/// # Errors
/// [`AppError::BadInput`] for bad flags or mesh, [`AppError::NoFeasible`] when no grasp is
/// feasible (the JSON is still written), [`AppError::Failure`] for output errors.
pub fn run(args: Args) -> Result<(), AppError> {
    let t0 = Instant::now();
    let profile = args.planner.profile.unwrap_or(ProfileArg::Physical);
    let (cfg, widened) = config(
        &args.model,
        &args.planner,
        Some(&args.pfc),
        args.metric,
        BoundDefaults::Physical,
        profile,
    )?;
    let mesh = load_mesh(&args.model)?;
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    let bars = Bars::new(args.output.quiet);
    let (result, verified) = if args.verify_sim > 0 {
        // The budget is the whole command's: what loading left of it.
        let vc = VerifyConfig {
            pool: args.verify_pool,
            budget_s: args.verify_budget,
            mass_kg: args.model.mass,
            ..VerifyConfig::new(args.verify_sim)
        }
        .after(t0.elapsed().as_secs_f64());
        let (result, verified) = plan_verified(&mesh, &cfg, &bars, &vc).map_err(|e| match e {
            JudgeError::Plan(PlanError::Invalid {
                field: "verify",
                got,
                ..
            }) => AppError::BadInput(format!(
                "--verify-sim must be at least 1 and --verify-budget finite and >= 0 (s), got {got}"
            )),
            JudgeError::Plan(p) => AppError::BadInput(plan_error_message(&p)),
            JudgeError::Sim(s) => AppError::BadInput(format!("--verify-sim: {s}")),
        })?;
        (result, Some(verified))
    } else {
        let result =
            plan(&mesh, &cfg, &bars).map_err(|e| AppError::BadInput(plan_error_message(&e)))?;
        (result, None)
    };
    bars.finish();
    if args.svg.is_some() || args.png.is_some() {
        let svg = super::svg::plan_picture(&mesh, &result, &cfg, ranking_name(&cfg, args.metric));
        super::svg::write_picture(&svg, args.svg.as_deref(), args.png.as_deref())?;
    }
    let message = result.stop_message(&cfg);
    let mut warnings = result.warnings.clone();
    if widened {
        warnings.insert(
            0,
            format!(
                "width bounds [{}, {}] m exceed Baxter's opening range; the gripper's range was widened",
                cfg.min_width, cfg.max_width
            ),
        );
    }
    let c = &result.counts;
    let json = PlanJson {
        params: ParamsJson {
            mesh: args.model.mesh.display().to_string(),
            scale: args.model.scale,
            profile: profile.name(),
            placement: cfg.placement.name(),
            metric: ranking_name(&cfg, args.metric),
            sampler: cfg.sampler.name(),
            points: cfg.points.name(),
            samples: cfg.samples,
            pairs: cfg.pairs,
            top: cfg.top,
            orientations: cfg.orientations,
            collision: cfg.collision.name(),
            mu: cfg.mu,
            gamma: cfg.gamma,
            facets: cfg.facets,
            mass: args.model.mass,
            rho: result.rho,
            rho_mode: cfg.rho.mode(),
            min_width: cfg.min_width,
            max_width: cfg.max_width,
            min_height: cfg.min_height,
            table_clearance: cfg.table_clearance,
            fingers: args.planner.fingers.name(),
            table_z: result.table_z,
            max_rounds: cfg.max_rounds,
            check_depth: cfg.check_depth.name(),
            seed: cfg.seed,
            verify_sim: args.verify_sim,
            normalization: normalization_rule(match cfg.ranking {
                Ranking::Metric => cfg.metric.higher_is_better(),
                Ranking::Pfc(_) => true,
            }),
            gripper: GripperJson::of(&cfg.gripper, widened),
        },
        mesh_report: MeshReportJson::of(&mesh),
        rest: result.rest.as_ref().map(RestJson::of),
        grasps: result
            .grasps
            .iter()
            .enumerate()
            .map(|(i, g)| GraspJson {
                contacts: g.candidate.contacts.map(|c| p3(&c.p_OS)),
                normals: g.candidate.contacts.map(|c| v3(&c.n_out_O)),
                width: g.candidate.width,
                score: g.score,
                normalized_score: g.normalized_score,
                roll_index: g.roll_index,
                roll_angle: g.theta,
                X_OG: rows4(&g.X_OG),
                round: g.round,
                simulated: verified.as_ref().map(|v| {
                    let v = &v[i];
                    v.simulated.as_ref().map(|s| VerifiedJson {
                        planned_rank: v.planned_rank,
                        successes: s.successes,
                        trials: s.trials,
                        valid: s.valid(),
                        success_rate: s.success_rate(),
                        wilson_95: [s.wilson_95.0, s.wilson_95.1],
                    })
                }),
            })
            .collect(),
        timing_ms: (!args.output.no_timing).then(|| TimingJson {
            load: load_ms,
            sample: result.timing.sample,
            score: result.timing.score,
            collision: result.timing.collision,
            planning: result.timing.planning,
            total: t0.elapsed().as_secs_f64() * 1e3,
        }),
        counts: CountsJson {
            sampled: c.sampled,
            draws: c.draws,
            filtered: c.filtered,
            filtered_too_low: c.rejected.too_low,
            filtered_width: c.rejected.width,
            filtered_repeated: c.rejected.repeated,
            filtered_missed: c.rejected.missed,
            filtered_outside_cone: c.rejected.outside_cone,
            duplicates: c.duplicates,
            scored: c.scored,
            score_errors: c.score_errors,
            collision_checked: c.collision_checked,
            collision_rejected: c.collision_rejected,
            feasible: result.grasps.len(),
            rounds: c.rounds,
        },
        stop: result.stop.name(),
        message: message.clone(),
        warnings: warnings.clone(),
    };
    args.output.write_json(&json)?;
    args.output.summary(&summary(&args, &json));
    if result.grasps.is_empty() {
        return Err(AppError::NoFeasible(format!(
            "no feasible grasp on {}: {message}; {}",
            args.model.mesh.display(),
            no_grasp_hint(&result, &cfg, &mesh)
        )));
    }
    Ok(())
}

fn summary(args: &Args, j: &PlanJson) -> String {
    let mut s = String::new();
    let r = &j.mesh_report.report;
    let _ = writeln!(
        s,
        "{}: {} triangles, {}, {} boundary / {} non-manifold edges{}",
        args.model.mesh.display(),
        r.triangles,
        if r.closed { "closed" } else { "open" },
        r.boundary_edges,
        r.non_manifold_edges,
        if r.flipped { ", flipped" } else { "" }
    );
    let c = &j.counts;
    let _ = writeln!(
        s,
        "metric {}, {} sampler: {} draws, {} filtered, {} scored, {} collision-checked, {} rejected, {} round(s)",
        j.params.metric,
        j.params.sampler,
        c.draws,
        c.filtered,
        c.scored,
        c.collision_checked,
        c.collision_rejected,
        c.rounds
    );
    for (i, g) in j.grasps.iter().enumerate() {
        let _ = writeln!(
            s,
            "  #{} score {:.4} (normalised {:.3}), width {:.4} m, roll {} ({:.1} deg)",
            i + 1,
            g.score,
            g.normalized_score,
            g.width,
            g.roll_index,
            g.roll_angle.to_degrees()
        );
        match &g.simulated {
            Some(Some(v)) => {
                let _ = writeln!(
                    s,
                    "     held {} of {} valid trials (95 % [{:.2}, {:.2}]), planner's #{}",
                    v.successes,
                    v.valid,
                    v.wilson_95[0],
                    v.wilson_95[1],
                    v.planned_rank + 1
                );
            }
            Some(None) => {
                let _ = writeln!(s, "     not simulated: the --verify-budget ran out");
            }
            None => {}
        }
    }
    let _ = writeln!(s, "{}", j.message);
    for w in &j.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    if let Some(t) = &j.timing_ms {
        let _ = writeln!(
            s,
            "time: load {:.1} ms, sample {:.1} ms, score {:.1} ms, collision {:.1} ms, planning {:.1} ms, total {:.1} ms",
            t.load, t.sample, t.score, t.collision, t.planning, t.total
        );
    }
    s
}
