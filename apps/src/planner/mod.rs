//! The course's grasp planner, seeded and deterministic.
//!
//! Sample N points (vertices or area-uniform), draw candidate pairs (or antipodal candidates)
//! that pass the table-height and width filter, score them with one metric, take the top k,
//! check each over n roll angles, drop the infeasible ones and draw, score and re-rank another
//! batch until k feasible grasps exist or the round limit is hit.
//!
//! Everything random derives from one seed through [`sub_seed`], and every parallel step keeps
//! input order, so the result does not depend on the number of threads.

pub mod metric;

use std::collections::HashSet;
use std::time::Instant;

use friction_cone::{ContactModel, WrenchSpace};
use gripper_collision::{
    Checks, GripperParams, ObjectGeometry, ParallelGripper, TablePlane, check_roll, first_feasible,
};
use mesh_sampling::{
    AntipodalSampling, CandidateFilter, CandidateGrasp, Candidates, MeshSurface, PairSampling,
    Rejections, StopReason, SurfaceSample, sample_antipodal, sample_pairs, sample_surface,
    sample_vertices,
};
use nalgebra::Isometry3;
use rayon::prelude::*;

pub use metric::{MetricKind, Scorer};

/// Where the N sample points come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PointSource {
    /// N distinct mesh vertices with vertex normals (the course).
    Vertices,
    /// N area-uniform surface points with face normals.
    Surface,
}

/// How candidate pairs are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SamplerKind {
    /// Random pairs of the N samples (the course).
    Pairs,
    /// mesh-sampling's antipodal sampler (rays inside the friction cone).
    Antipodal,
}

/// Which collision check decides feasibility.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CollisionKind {
    /// The course's 5 segments cast back along the approach (no table).
    Segments,
    /// The complete check: closed pose, approach sweep, closing sweep and the table.
    Swept,
}

/// The characteristic length of the wrench space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RhoChoice {
    /// GraspIt's choice: the largest distance from the centre of mass to the surface.
    Auto,
    /// An explicit value (m).
    Value(f64),
}

/// How far down the ranked candidates a round collision-checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CheckDepth {
    /// The course's literal rule: only the current top N are checked; the infeasible among
    /// them are dropped and the next round resamples. On objects where most pairs collide (the
    /// course pawn: ~95% of candidate pairs) this runs out of rounds with fewer than N grasps.
    Top,
    /// Keep checking down the ranking, best first, until N feasible grasps are found or the
    /// scored pool is exhausted; only then resample. Same grasps as `top` whenever `top`
    /// finds N, never fewer.
    UntilTop,
}

/// Every parameter of a planning run.
#[derive(Debug, Clone)]
pub struct PlanConfig {
    /// Metric to rank by.
    pub metric: MetricKind,
    /// Candidate sampler.
    pub sampler: SamplerKind,
    /// Sample points for the pair sampler.
    pub points: PointSource,
    /// N sample points (pair sampler). With [`PointSource::Vertices`] on a mesh of fewer than
    /// N vertices, every vertex is used once (in a seeded random order) and the result says so
    /// in its warnings: drawing with repetition would only add repeated pairs.
    pub samples: usize,
    /// Candidates per round.
    pub pairs: usize,
    /// How many feasible grasps to return.
    pub top: usize,
    /// Roll angles checked per grasp.
    pub orientations: usize,
    /// Collision check.
    pub collision: CollisionKind,
    /// Friction coefficient.
    pub mu: f64,
    /// Torsional friction coefficient (m).
    pub gamma: f64,
    /// Friction pyramid facets.
    pub facets: usize,
    /// Object mass (kg), for the gravity metric.
    pub mass: f64,
    /// Wrench-space characteristic length.
    pub rho: RhoChoice,
    /// Smallest contact distance (m).
    pub min_width: f64,
    /// Largest contact distance (m).
    pub max_width: f64,
    /// Both contacts at least this far above the table (m).
    pub min_height: f64,
    /// Clearance the gripper keeps above the table (m): the complete check's table plane is
    /// raised by it, so no roll brings a finger closer to the table than this.
    pub table_clearance: f64,
    /// Rounds of sampling (the first included) before giving up.
    pub max_rounds: usize,
    /// How far down the ranking each round collision-checks.
    pub check_depth: CheckDepth,
    /// Master seed.
    pub seed: u64,
    /// The gripper.
    pub gripper: ParallelGripper,
}

impl PlanConfig {
    /// The course's defaults for a metric: 1000 vertices, 500 pairs, top 5, 100 rolls, the
    /// complete check, mu 0.5, gamma 0.1, 8 facets, 0.25 kg, rho auto, Baxter's gripper and its
    /// opening range, contacts 0.03 m above the table, no table clearance, 5 rounds, seed 0.
    pub fn course(metric: MetricKind) -> Self {
        let gripper = ParallelGripper::baxter();
        let p = *gripper.params();
        Self {
            metric,
            sampler: SamplerKind::Pairs,
            points: PointSource::Vertices,
            samples: 1000,
            pairs: 500,
            top: 5,
            orientations: 100,
            collision: CollisionKind::Swept,
            mu: 0.5,
            gamma: 0.1,
            facets: 8,
            mass: 0.25,
            rho: RhoChoice::Auto,
            min_width: p.opening_min,
            max_width: p.opening_max,
            min_height: 0.03,
            table_clearance: 0.0,
            max_rounds: 5,
            check_depth: CheckDepth::UntilTop,
            seed: 0,
            gripper,
        }
    }
}

/// Clearance (m) the fingers keep above the table by default: Baxter's stated repeatability
/// (+-5 mm) covers it, so a grasp planned at this margin does not touch the table when executed.
pub const TABLE_CLEARANCE: f64 = 0.005;

/// The lowest contact height above the table (m) at which the fingers can clear the table by
/// `clearance` (m). A finger reaches `contact_depth` past its contact along the approach and
/// half its width to either side of it, so approaching from above a contact needs
/// `contact_depth` of height and approaching level needs `finger_width / 2`; the lower of the
/// two passes the filter, and the complete check (its table raised by the clearance) rejects
/// the rolls whose fingers would still come closer.
pub fn min_height_for(gripper: &ParallelGripper, clearance: f64) -> f64 {
    let p = gripper.params();
    p.contact_depth.min(p.finger_width / 2.0) + clearance
}

/// A gripper whose opening range covers `[min_width, max_width]` (m): Baxter's own when it
/// does, otherwise Baxter's geometry with the range (and, if needed, the stroke) widened.
/// Returns the gripper and whether it had to be widened.
///
/// # Errors
/// A message when the bounds are not `0 <= min < max`, finite.
pub fn gripper_for(min_width: f64, max_width: f64) -> Result<(ParallelGripper, bool), String> {
    let p = *ParallelGripper::baxter().params();
    gripper_with(p.opening_min, p.opening_max, min_width, max_width)
}

/// Baxter's gripper with fingers that hold contacts `fingers_min..fingers_max` apart (m),
/// widened to cover `[min_width, max_width]` (m) where those exceed the fingers' range.
/// Returns the gripper and whether it had to be widened.
///
/// # Errors
/// A message when the bounds are not `0 <= min < max`, finite.
pub fn gripper_with(
    fingers_min: f64,
    fingers_max: f64,
    min_width: f64,
    max_width: f64,
) -> Result<(ParallelGripper, bool), String> {
    if !(min_width.is_finite()
        && max_width.is_finite()
        && min_width >= 0.0
        && min_width < max_width)
    {
        return Err(format!(
            "width bounds must be finite with 0 <= --min-width < --max-width, got [{min_width}, {max_width}] m"
        ));
    }
    let baxter = ParallelGripper::baxter();
    let p = *baxter.params();
    let widened = min_width < fingers_min || max_width > fingers_max;
    if !widened && fingers_min == p.opening_min && fingers_max == p.opening_max {
        return Ok((baxter, false));
    }
    let opening_min = min_width.min(fingers_min);
    let opening_max = max_width.max(fingers_max);
    let params = GripperParams {
        opening_min,
        opening_max,
        stroke: p.stroke.max(opening_max - opening_min),
        ..p
    };
    ParallelGripper::new(params)
        .map(|g| (g, widened))
        .map_err(|e| format!("no gripper for widths [{min_width}, {max_width}] m: {e}"))
}

/// Why planning stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStop {
    /// `top` feasible grasps were found.
    FoundTop,
    /// The round limit was hit first.
    RoundLimit,
    /// The sampler could not produce new candidates (draw budget exhausted).
    CandidatesExhausted,
}

impl PlanStop {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            PlanStop::FoundTop => "found_top",
            PlanStop::RoundLimit => "round_limit",
            PlanStop::CandidatesExhausted => "candidates_exhausted",
        }
    }
}

/// A returned grasp.
#[derive(Debug, Clone)]
pub struct PlannedGrasp {
    /// The contacts (frame O, outward normals) and width.
    pub candidate: CandidateGrasp,
    /// Raw metric score.
    pub score: f64,
    /// Score relative to the best scored candidate (1 = best; see [`normalize`]).
    pub normalized_score: f64,
    /// First feasible roll index i (theta = 2 pi i / n).
    pub roll_index: usize,
    /// Its roll angle (rad).
    pub theta: f64,
    /// Grasp frame at that roll.
    pub X_OG: Isometry3<f64>,
    /// Round (0-based) in which the candidate was drawn.
    pub round: usize,
}

/// What happened, in numbers.
#[derive(Debug, Clone, Default)]
pub struct PlanCounts {
    /// Sample points drawn (pair sampler; 0 for antipodal).
    pub sampled: usize,
    /// Pair or ray draws made by the candidate sampler.
    pub draws: usize,
    /// Draws rejected by the height/width filter (and, antipodal, misses and cone test).
    pub filtered: usize,
    /// The rejections by reason.
    pub rejected: Rejections,
    /// Candidates dropped because an earlier round already had them.
    pub duplicates: usize,
    /// Candidates scored.
    pub scored: usize,
    /// Candidates whose metric failed (dropped).
    pub score_errors: usize,
    /// Grasps collision-checked.
    pub collision_checked: usize,
    /// Grasps with no feasible roll.
    pub collision_rejected: usize,
    /// Collision-free grasps given to the robot's reach check ([`plan_with`] with a
    /// [`Reach`]; 0 without).
    pub reach_checked: usize,
    /// Reach-checked grasps with collision-free rolls none of which the robot can execute.
    pub reach_rejected: usize,
    /// Grasps left unchecked (and so not returned) once the reach check's budget was used up.
    pub reach_unchecked: usize,
    /// Rounds run.
    pub rounds: usize,
}

/// Wall time per stage (ms).
#[derive(Debug, Clone, Copy, Default)]
pub struct PlanTiming {
    /// Point samples and candidate pairs.
    pub sample: f64,
    /// Metric scoring (the first round's also builds the collision geometry on one thread).
    pub score: f64,
    /// Collision checks.
    pub collision: f64,
    /// The whole planning run.
    pub planning: f64,
}

/// The planner's result.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// Feasible grasps, best first (at most `top`).
    pub grasps: Vec<PlannedGrasp>,
    /// Why it stopped.
    pub stop: PlanStop,
    /// Counts.
    pub counts: PlanCounts,
    /// Timings.
    pub timing: PlanTiming,
    /// The rho used (m).
    pub rho: f64,
    /// The table height used (m, z in O).
    pub table_z: f64,
    /// Things the user should know (first metric error, ...).
    pub warnings: Vec<String>,
}

/// Why planning could not run at all (bad input).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanError(pub String);

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Progress reports from the planner (the CLI draws bars; benchmarks ignore them).
pub trait Progress: Sync {
    /// A new stage with `len` steps.
    fn stage(&self, name: &'static str, len: u64);
    /// `n` steps done.
    fn inc(&self, n: u64);
}

/// Progress that goes nowhere (benchmarks and library callers).
#[allow(dead_code)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _name: &'static str, _len: u64) {}
    fn inc(&self, _n: u64) {}
}

/// A seed for sub-task `k` of a run seeded with `seed` (splitmix64 of both).
pub fn sub_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed
        ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Normalised scores: each score relative to the best one, so the best is 1. For higher-is-better
/// metrics `s / best` (all 0 when the best is not positive); for the minimum friction
/// coefficient `best / s` (0 for infinite, 1 where `s == best`).
pub fn normalize(score: f64, best: f64, higher_is_better: bool) -> f64 {
    if higher_is_better {
        if best > 0.0 && best.is_finite() {
            score / best
        } else {
            0.0
        }
    } else if score == best {
        1.0
    } else if score.is_finite() && score > 0.0 {
        best / score
    } else {
        0.0
    }
}

/// `a` ranks before `b`: better score first, ties by draw order.
fn better(a: (f64, usize), b: (f64, usize), higher: bool) -> std::cmp::Ordering {
    let by_score = if higher {
        b.0.total_cmp(&a.0)
    } else {
        a.0.total_cmp(&b.0)
    };
    by_score.then(a.1.cmp(&b.1))
}

/// The wrench space of `mesh` for a rho choice: centre of mass from the mesh's mass properties.
///
/// # Errors
/// A message when rho is not positive and finite.
pub fn wrench_space(mesh: &MeshSurface, rho: RhoChoice) -> Result<WrenchSpace, PlanError> {
    let p_OC = mesh.mass_properties().p_OC;
    let value = match rho {
        RhoChoice::Auto => friction_cone::Surface::max_distance_from(mesh, &p_OC),
        RhoChoice::Value(v) => v,
    };
    WrenchSpace::new(p_OC, value).map_err(|e| PlanError(format!("rho: {e}")))
}

/// The contact model for the config.
///
/// # Errors
/// A message naming the bad parameter.
pub fn contact_model(mu: f64, facets: usize, gamma: f64) -> Result<ContactModel, PlanError> {
    ContactModel::new(mu, facets, gamma)
        .map_err(|e| PlanError(format!("contact model (--mu, --facets, --gamma): {e}")))
}

/// The candidate filter of the config.
fn filter(cfg: &PlanConfig) -> CandidateFilter {
    CandidateFilter::new(cfg.min_width, cfg.max_width).with_min_height(cfg.min_height)
}

fn key(c: &CandidateGrasp) -> [u64; 6] {
    let a = c.contacts[0].p_OS.coords;
    let b = c.contacts[1].p_OS.coords;
    let ka = [a.x.to_bits(), a.y.to_bits(), a.z.to_bits()];
    let kb = [b.x.to_bits(), b.y.to_bits(), b.z.to_bits()];
    let (lo, hi) = if ka <= kb { (ka, kb) } else { (kb, ka) };
    [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

struct Scored {
    candidate: CandidateGrasp,
    score: f64,
    round: usize,
    /// `None` unchecked, `Some(None)` infeasible, `Some(Some((i, theta, X_OG)))` feasible.
    feasible: Option<Option<(usize, f64, Isometry3<f64>)>>,
}

/// Indices of the pool's candidates that `keep` accepts, best first (ties by index).
fn ranked(pool: &[Scored], higher: bool, keep: impl Fn(&Scored) -> bool) -> Vec<usize> {
    let mut order: Vec<usize> = (0..pool.len()).filter(|&i| keep(&pool[i])).collect();
    order.sort_by(|&a, &b| better((pool[a].score, a), (pool[b].score, b), higher));
    order
}

/// Not collision-rejected (unchecked or feasible).
fn not_rejected(s: &Scored) -> bool {
    !matches!(s.feasible, Some(None))
}

/// Checked and feasible.
fn is_feasible(s: &Scored) -> bool {
    matches!(s.feasible, Some(Some(_)))
}

/// How many of the top `n` non-rejected candidates of the pool are checked feasible.
fn top_feasible(pool: &[Scored], n: usize, higher: bool) -> usize {
    ranked(pool, higher, not_rejected)
        .iter()
        .take(n)
        .filter(|&&i| is_feasible(&pool[i]))
        .count()
}

/// Candidates collision-checked per batch when checking down the ranking (a multiple of the
/// usual thread counts; fixed so that counts are deterministic).
const CHECK_BATCH: usize = 8;

/// Runs the planner on `mesh` (the course's behaviour: feasible means collision-free).
///
/// # Errors
/// [`PlanError`] for parameters the crates refuse (bad mu, too few vertices, ...).
pub fn plan(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    progress: &dyn Progress,
) -> Result<PlanResult, PlanError> {
    plan_with(mesh, cfg, progress, None)
}

/// A robot's test of grasp frames, for planning grasps that a particular robot can execute
/// (`pick` implements it with its arm's motion planner: see `pick::grasps::ReachCheck`).
pub trait RollFilter: Sync {
    /// The roll indices `i` worth trying, best first, given the grasp frame `X_OG` of every
    /// roll theta_i = 2 pi i / n (index = position in `frames_O`). Rolls left out are never
    /// the returned roll (for example approaches pointing back at the robot).
    fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize>;
    /// Whether the robot can execute the (collision-free) grasp frame `X_OG`.
    fn accept(&self, X_OG: &Isometry3<f64>) -> bool;
}

/// The robot-aware feasibility stage of [`plan_with`]: a grasp is feasible when one of its
/// collision-free rolls passes `filter`. Rolls are tried in the filter's order, skipping rolls
/// within `min_separation_rad` of one already tried (neighbours fail alike), at most
/// `max_rolls` per grasp; at most `max_grasps` collision-free grasps of a run are given to the
/// filter (best first, a deterministic budget), later ones are left unchecked and not returned.
#[derive(Clone, Copy)]
pub struct Reach<'f> {
    /// The robot's test.
    pub filter: &'f dyn RollFilter,
    /// Rolls given to [`RollFilter::accept`] per grasp (default 4).
    pub max_rolls: usize,
    /// Smallest roll difference between two tried rolls (rad, default pi/12).
    pub min_separation_rad: f64,
    /// Collision-free grasps reach-checked per run at most (default 48).
    pub max_grasps: usize,
}

impl<'f> Reach<'f> {
    /// The defaults for `filter`: 4 rolls per grasp 15 degrees apart, 48 grasps per run.
    pub fn new(filter: &'f dyn RollFilter) -> Self {
        Self {
            filter,
            max_rolls: 4,
            min_separation_rad: std::f64::consts::PI / 12.0,
            max_grasps: 48,
        }
    }
}

impl std::fmt::Debug for Reach<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reach")
            .field("max_rolls", &self.max_rolls)
            .field("min_separation_rad", &self.min_separation_rad)
            .field("max_grasps", &self.max_grasps)
            .finish_non_exhaustive()
    }
}

/// A feasible roll: index, angle (rad), `X_OG`.
type Roll = (usize, f64, Isometry3<f64>);

/// The outcome of one grasp's feasibility stage.
enum Checked {
    /// Feasible at this roll: index, angle (rad), `X_OG`.
    Feasible(Roll),
    /// No collision-free roll.
    Collides,
    /// Collision-free rolls, but the robot cannot execute any tried.
    Unreachable,
    /// Not checked: the reach check's budget was used up.
    Unchecked,
}

/// The collision half of the reach-aware check of one candidate (see [`Reach`]): the
/// collision-free rolls worth trying, in the filter's order, at most `max_rolls`, each at
/// least `min_separation_rad` from the ones before (neighbouring rolls reach alike). `Err`
/// when there are none: `Collides`, or `Unreachable` when the only collision-free rolls are
/// ones the filter leaves out.
fn reach_candidates(
    candidate: &CandidateGrasp,
    gripper: &ParallelGripper,
    checks: &Checks<'_>,
    n: usize,
    reach: &Reach<'_>,
) -> Result<Vec<Roll>, Checked> {
    let Ok(grasp) =
        gripper_collision::Grasp::new(candidate.contacts[0].p_OS, candidate.contacts[1].p_OS)
    else {
        return Err(Checked::Collides);
    };
    if !gripper.accepts_width(grasp.width()) {
        return Err(Checked::Collides);
    }
    let up = checks.up_O();
    let step = std::f64::consts::TAU / n as f64;
    let frames: Vec<Isometry3<f64>> = (0..n)
        .map(|i| grasp.frame_O(step * i as f64, &up))
        .collect();
    let mut chosen: Vec<Roll> = Vec::new();
    for i in reach.filter.order(&frames) {
        if i >= n
            || chosen.iter().any(|&(j, _, _)| {
                let d = i.abs_diff(j);
                (d.min(n - d) as f64) * step < reach.min_separation_rad
            })
        {
            continue;
        }
        let theta = step * i as f64;
        if check_roll(&grasp, gripper, checks, theta).is_feasible() {
            chosen.push((i, theta, frames[i]));
            if chosen.len() >= reach.max_rolls {
                break;
            }
        }
    }
    if !chosen.is_empty() {
        Ok(chosen)
    } else if first_feasible(&grasp, gripper, checks).is_some() {
        Err(Checked::Unreachable)
    } else {
        Err(Checked::Collides)
    }
}

/// Runs the planner on `mesh`; with `reach`, a grasp is feasible only when the robot can
/// execute one of its collision-free rolls (the returned `X_OG` is that roll), so the top
/// grasps are the robot's reachable ones. `plan_with(.., None)` is [`plan`].
///
/// # Errors
/// [`PlanError`] for parameters the crates refuse (bad mu, too few vertices, ...), or a
/// reach option out of range.
pub fn plan_with(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    progress: &dyn Progress,
    reach: Option<&Reach<'_>>,
) -> Result<PlanResult, PlanError> {
    let t_all = Instant::now();
    validate(cfg)?;
    if let Some(r) = reach
        && (r.max_rolls == 0
            || r.max_grasps == 0
            || !r.min_separation_rad.is_finite()
            || r.min_separation_rad < 0.0)
    {
        return Err(PlanError(format!(
            "reach check: max_rolls and max_grasps must be >= 1 and the roll separation >= 0 rad, got {r:?}"
        )));
    }
    let mut reach_used = 0usize;
    let model = contact_model(cfg.mu, cfg.facets, cfg.gamma)?;
    let space = wrench_space(mesh, cfg.rho)?;
    let scorer = Scorer::new(cfg.metric, model, space, cfg.mass, sub_seed(cfg.seed, 2))
        .map_err(|e| PlanError(format!("metric {}: {e}", cfg.metric.cli_name())))?;
    let higher = cfg.metric.higher_is_better();
    let mut timing = PlanTiming::default();
    let mut counts = PlanCounts::default();
    let mut warnings = Vec::new();

    let t = Instant::now();
    let samples = sample_points(mesh, cfg)?;
    counts.sampled = samples.len();
    if cfg.sampler == SamplerKind::Pairs
        && cfg.points == PointSource::Vertices
        && samples.len() < cfg.samples
    {
        warnings.push(format!(
            "samples: asked for {} vertices but the mesh has only {}; all {} were used once",
            cfg.samples,
            samples.len(),
            samples.len()
        ));
    }
    timing.sample += ms(t);

    let table_z = mesh.lowest_z();
    // The collision geometry (parry's BVH over the mesh, a few ms on the pawn) is built on one
    // thread while the first round is scored on the others; its error, if any, is reported
    // when the first check needs it, as before.
    let build = || {
        ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles()).map_err(|e| e.to_string())
    };
    let mut object: Option<Result<ObjectGeometry, String>> = None;
    let mut pool: Vec<Scored> = Vec::new();
    let mut seen: HashSet<[u64; 6]> = HashSet::new();
    let mut stop = PlanStop::RoundLimit;
    let mut first_error: Option<String> = None;

    for round in 0..cfg.max_rounds {
        counts.rounds = round + 1;
        // Draw this round's candidates.
        let t = Instant::now();
        let drawn = draw_round(mesh, cfg, &samples, round)?;
        counts.draws += drawn.draws;
        let r = drawn.rejected;
        let rej = &mut counts.rejected;
        rej.too_low += r.too_low;
        rej.width += r.width;
        rej.repeated += r.repeated;
        rej.missed += r.missed;
        rej.outside_cone += r.outside_cone;
        counts.filtered += r.too_low + r.width + r.repeated + r.missed + r.outside_cone;
        let accepted = drawn.grasps.len();
        let fresh: Vec<CandidateGrasp> = drawn
            .grasps
            .into_iter()
            .filter(|c| seen.insert(key(c)))
            .collect();
        let exhausted = drawn.stop == StopReason::BudgetExhausted;
        counts.duplicates += accepted - fresh.len();
        timing.sample += ms(t);
        if exhausted && round == 0 && fresh.is_empty() {
            warnings.push(format!(
                "no candidate passed the filter in {} draws (widths [{}, {}] m, {} m above the table)",
                drawn.draws, cfg.min_width, cfg.max_width, cfg.min_height
            ));
        }

        // Score them.
        let t = Instant::now();
        progress.stage("scoring", fresh.len() as u64);
        let score_all = || -> Vec<Result<f64, String>> {
            fresh
                .par_iter()
                .map(|c| {
                    let s = scorer.score(c, mesh);
                    progress.inc(1);
                    s
                })
                .collect()
        };
        let scores = if object.is_none() && !fresh.is_empty() {
            let (built, scores) = rayon::join(build, score_all);
            object = Some(built);
            scores
        } else {
            score_all()
        };
        for (c, s) in fresh.into_iter().zip(scores) {
            counts.scored += 1;
            match s {
                Ok(score) => pool.push(Scored {
                    candidate: c,
                    score,
                    round,
                    feasible: None,
                }),
                Err(e) => {
                    counts.score_errors += 1;
                    first_error.get_or_insert(e);
                }
            }
        }
        timing.score += ms(t);

        // Rank the pool (rejected grasps excluded) and check the unchecked among the top; with
        // `UntilTop`, repeat down the ranking until the top N are all feasible or the pool
        // runs out. Batches have a fixed size so the counts do not depend on the thread count.
        let t = Instant::now();
        let mut feasible;
        loop {
            let order = ranked(&pool, higher, not_rejected);
            let top = &order[..order.len().min(cfg.top)];
            feasible = top.iter().filter(|&&i| is_feasible(&pool[i])).count();
            let unchecked: Vec<usize> = match cfg.check_depth {
                CheckDepth::Top => top
                    .iter()
                    .copied()
                    .filter(|&i| pool[i].feasible.is_none())
                    .collect(),
                // Past the top N too: at the usual rejection rates they are needed next.
                CheckDepth::UntilTop if feasible < top.len() => order
                    .iter()
                    .copied()
                    .filter(|&i| pool[i].feasible.is_none())
                    .take(cfg.top.max(CHECK_BATCH))
                    .collect(),
                CheckDepth::UntilTop => Vec::new(),
            };
            if unchecked.is_empty() {
                break;
            }
            let object = object
                .get_or_insert_with(build)
                .as_ref()
                .map_err(|e| PlanError(format!("collision geometry: {e}")))?;
            let checks = checks(object, cfg, table_z)?;
            progress.stage("collision", unchecked.len() as u64);
            let n = cfg.orientations;
            let results: Vec<Checked> = match reach {
                None => unchecked
                    .par_iter()
                    .map(|&i| {
                        let r = match check(&pool[i].candidate, &cfg.gripper, &checks, n) {
                            Some(f) => Checked::Feasible(f),
                            None => Checked::Collides,
                        };
                        progress.inc(1);
                        r
                    })
                    .collect(),
                Some(r) => {
                    // Collision checks first; the reach budget is then handed out in ranking
                    // order to the grasps with collision-free rolls, so which grasps are
                    // reach-checked does not depend on the thread count.
                    let free: Vec<Result<Vec<Roll>, Checked>> = unchecked
                        .par_iter()
                        .map(|&i| {
                            let f =
                                reach_candidates(&pool[i].candidate, &cfg.gripper, &checks, n, r);
                            progress.inc(1);
                            f
                        })
                        .collect();
                    let mut allowed = Vec::with_capacity(free.len());
                    for f in &free {
                        let ok = f.is_ok() && reach_used < r.max_grasps;
                        if f.is_ok() {
                            if reach_used == r.max_grasps {
                                warnings.push(format!(
                                    "the reach check's budget of {} grasps was used up; later candidates were not checked",
                                    r.max_grasps
                                ));
                            }
                            reach_used += 1;
                        }
                        if ok {
                            counts.reach_checked += 1;
                        }
                        allowed.push(ok);
                    }
                    free.into_par_iter()
                        .zip(allowed)
                        .map(|(f, ok)| match f {
                            Err(c) => c,
                            Ok(_) if !ok => Checked::Unchecked,
                            Ok(rolls) => rolls
                                .into_iter()
                                .find(|(_, _, X_OG)| r.filter.accept(X_OG))
                                .map_or(Checked::Unreachable, Checked::Feasible),
                        })
                        .collect()
                }
            };
            for (&i, r) in unchecked.iter().zip(results) {
                counts.collision_checked += 1;
                pool[i].feasible = Some(match r {
                    Checked::Feasible(f) => Some(f),
                    Checked::Collides => {
                        counts.collision_rejected += 1;
                        None
                    }
                    Checked::Unreachable => {
                        counts.reach_rejected += 1;
                        None
                    }
                    Checked::Unchecked => {
                        counts.reach_unchecked += 1;
                        None
                    }
                });
            }
            if cfg.check_depth == CheckDepth::Top {
                feasible = top_feasible(&pool, cfg.top, higher);
                break;
            }
        }
        timing.collision += ms(t);
        if feasible >= cfg.top {
            stop = PlanStop::FoundTop;
            break;
        }
        // Further rounds could only add unchecked (unreachable) candidates.
        if reach.is_some_and(|r| reach_used >= r.max_grasps) {
            break;
        }
        if exhausted {
            stop = PlanStop::CandidatesExhausted;
            break;
        }
    }

    if let Some(e) = first_error {
        warnings.push(format!(
            "{} of {} candidates could not be scored and were dropped; first error: {e}",
            counts.score_errors, counts.scored
        ));
    }
    let best = pool
        .iter()
        .map(|s| s.score)
        .min_by(|&a, &b| better((a, 0), (b, 0), higher))
        .unwrap_or(0.0);
    let mut order = ranked(&pool, higher, is_feasible);
    order.truncate(cfg.top);
    let grasps = order
        .into_iter()
        .filter_map(|i| {
            let s = &pool[i];
            let (roll_index, theta, X_OG) = s.feasible.flatten()?;
            Some(PlannedGrasp {
                candidate: s.candidate,
                score: s.score,
                normalized_score: normalize(s.score, best, higher),
                roll_index,
                theta,
                X_OG,
                round: s.round,
            })
        })
        .collect();
    timing.planning = ms(t_all);
    Ok(PlanResult {
        grasps,
        stop,
        counts,
        timing,
        rho: space.rho(),
        table_z,
        warnings,
    })
}

/// The N sample points of a run (empty for the antipodal sampler, which needs none).
///
/// # Errors
/// [`PlanError`] when the mesh has fewer vertices than asked for.
pub fn sample_points(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
) -> Result<Vec<SurfaceSample>, PlanError> {
    Ok(match cfg.sampler {
        SamplerKind::Pairs => match cfg.points {
            // Fewer vertices than asked for: all of them, once (see `PlanConfig::samples`).
            PointSource::Vertices => sample_vertices(
                mesh,
                cfg.samples.min(mesh.vertices().len()),
                sub_seed(cfg.seed, 1),
            )
            .map_err(|e| PlanError(format!("--samples {}: {e}", cfg.samples)))?,
            PointSource::Surface => sample_surface(mesh, cfg.samples, sub_seed(cfg.seed, 1)),
        },
        SamplerKind::Antipodal => Vec::new(),
    })
}

/// The candidates of round `round` (0-based): `cfg.pairs` of them unless the draw budget
/// runs out (200 draws per pair for the pair sampler, 100 rays per candidate for antipodal).
///
/// # Errors
/// [`PlanError`] when the sampler refuses its parameters.
pub fn draw_round(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    samples: &[SurfaceSample],
    round: usize,
) -> Result<Candidates, PlanError> {
    let round_seed = sub_seed(cfg.seed, 100 + round as u64);
    let filter = filter(cfg);
    match cfg.sampler {
        SamplerKind::Pairs => {
            let settings = PairSampling {
                filter,
                target: cfg.pairs,
                max_draws: cfg.pairs.saturating_mul(200),
            };
            sample_pairs(mesh, samples, &settings, round_seed)
        }
        SamplerKind::Antipodal => {
            let settings = AntipodalSampling::new(filter, cfg.mu, cfg.pairs);
            sample_antipodal(mesh, &settings, round_seed)
        }
    }
    .map_err(|e| PlanError(format!("candidate sampling: {e}")))
}

fn validate(cfg: &PlanConfig) -> Result<(), PlanError> {
    let bad = |m: String| Err(PlanError(m));
    if cfg.samples < 2 && cfg.sampler == SamplerKind::Pairs {
        return bad(format!("--samples must be >= 2, got {}", cfg.samples));
    }
    if cfg.pairs == 0 {
        return bad("--pairs must be >= 1, got 0".into());
    }
    if cfg.top == 0 {
        return bad("--top must be >= 1, got 0".into());
    }
    if cfg.orientations == 0 {
        return bad("--orientations must be >= 1, got 0".into());
    }
    if cfg.max_rounds == 0 {
        return bad("--max-rounds must be >= 1, got 0".into());
    }
    if !(cfg.table_clearance.is_finite() && cfg.table_clearance >= 0.0) {
        return bad(format!(
            "--table-clearance must be finite and >= 0 (m), got {}",
            cfg.table_clearance
        ));
    }
    if !(cfg.min_height.is_finite() && cfg.min_height >= 0.0) {
        return bad(format!(
            "--min-height must be finite and >= 0 (m), got {}",
            cfg.min_height
        ));
    }
    if !(cfg.mass.is_finite() && cfg.mass > 0.0) {
        return bad(format!(
            "--mass must be positive and finite (kg), got {}",
            cfg.mass
        ));
    }
    if let RhoChoice::Value(v) = cfg.rho
        && !(v.is_finite() && v > 0.0)
    {
        return bad(format!(
            "--rho must be positive and finite (m) or auto, got {v}"
        ));
    }
    let p = cfg.gripper.params();
    if !(cfg.min_width >= p.opening_min && cfg.max_width <= p.opening_max) {
        return bad(format!(
            "width bounds [{}, {}] m exceed the gripper's opening range [{}, {}] m",
            cfg.min_width, cfg.max_width, p.opening_min, p.opening_max
        ));
    }
    Ok(())
}

/// The collision checks of the config, with the table at `table_z` for the complete check.
///
/// # Errors
/// A message when gripper-collision refuses a parameter.
pub fn checks<'a>(
    object: &'a ObjectGeometry,
    cfg: &PlanConfig,
    table_z: f64,
) -> Result<Checks<'a>, PlanError> {
    let base = match cfg.collision {
        CollisionKind::Segments => Checks::segments(object),
        CollisionKind::Swept => Checks::complete(object)
            .with_table(TablePlane::Height(table_z + cfg.table_clearance))
            .map_err(|e| PlanError(format!("table: {e}")))?,
    };
    base.with_roll_count(cfg.orientations)
        .map_err(|e| PlanError(format!("--orientations: {e}")))
}

/// First feasible roll of a candidate: index, angle (rad) and `X_OG`.
pub fn check(
    candidate: &CandidateGrasp,
    gripper: &ParallelGripper,
    checks: &Checks<'_>,
    n: usize,
) -> Option<(usize, f64, Isometry3<f64>)> {
    let grasp =
        gripper_collision::Grasp::new(candidate.contacts[0].p_OS, candidate.contacts[1].p_OS)
            .ok()?;
    let (theta, X_OG) = first_feasible(&grasp, gripper, checks)?;
    let i = (theta * n as f64 / std::f64::consts::TAU).round() as usize;
    Some((i, theta, X_OG))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_sampling::{RepairOptions, shapes};
    use nalgebra::Vector3;

    fn cylinder() -> MeshSurface {
        let raw = shapes::cylinder(0.016, 0.09, 48).unwrap();
        MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
    }

    fn cfg() -> PlanConfig {
        PlanConfig {
            points: PointSource::Surface,
            ..PlanConfig::course(MetricKind::RobustForceClosure)
        }
    }

    fn approach_O(X_OG: &Isometry3<f64>) -> Vector3<f64> {
        X_OG.rotation * Vector3::z()
    }

    /// Accepts grasp frames approaching within ~26 degrees of straight down (O's -z); offers
    /// only the rolls approaching from above, steepest first.
    struct FromAbove;

    impl RollFilter for FromAbove {
        fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize> {
            let mut v: Vec<usize> = (0..frames_O.len())
                .filter(|&i| approach_O(&frames_O[i]).z < -0.5)
                .collect();
            v.sort_by(|&a, &b| {
                approach_O(&frames_O[a])
                    .z
                    .total_cmp(&approach_O(&frames_O[b]).z)
            });
            v
        }
        fn accept(&self, X_OG: &Isometry3<f64>) -> bool {
            approach_O(X_OG).z < -0.9
        }
    }

    struct Nothing;

    impl RollFilter for Nothing {
        fn order(&self, frames_O: &[Isometry3<f64>]) -> Vec<usize> {
            (0..frames_O.len()).collect()
        }
        fn accept(&self, _: &Isometry3<f64>) -> bool {
            false
        }
    }

    #[test]
    fn without_a_filter_plan_with_is_the_course_plan() {
        let mesh = cylinder();
        let a = plan(&mesh, &cfg(), &NoProgress).unwrap();
        let b = plan_with(&mesh, &cfg(), &NoProgress, None).unwrap();
        assert_eq!(a.grasps.len(), 5);
        let frames = |r: &PlanResult| r.grasps.iter().map(|g| g.X_OG).collect::<Vec<_>>();
        assert_eq!(frames(&a), frames(&b));
        assert_eq!(b.counts.reach_checked, 0);
        assert_eq!(b.counts.reach_rejected + b.counts.reach_unchecked, 0);
    }

    #[test]
    fn a_reach_filter_decides_feasibility_and_the_roll() {
        let mesh = cylinder();
        let course = plan(&mesh, &cfg(), &NoProgress).unwrap();
        // The course's first feasible rolls are not all from above.
        assert!(course.grasps.iter().any(|g| approach_O(&g.X_OG).z > -0.9));
        let filter = FromAbove;
        let r = plan_with(&mesh, &cfg(), &NoProgress, Some(&Reach::new(&filter))).unwrap();
        assert_eq!(r.grasps.len(), 5);
        for g in &r.grasps {
            assert!(approach_O(&g.X_OG).z < -0.9, "{}", g.X_OG);
            let n = cfg().orientations as f64;
            assert!((g.theta - std::f64::consts::TAU * g.roll_index as f64 / n).abs() < 1e-12);
        }
        assert!(r.counts.reach_checked >= 5);
        // Same seed, same grasps.
        let again = plan_with(&mesh, &cfg(), &NoProgress, Some(&Reach::new(&filter))).unwrap();
        let frames = |r: &PlanResult| r.grasps.iter().map(|g| g.X_OG).collect::<Vec<_>>();
        assert_eq!(frames(&r), frames(&again));
    }

    #[test]
    fn the_reach_budget_is_a_hard_limit_and_bad_options_are_refused() {
        let mesh = cylinder();
        let filter = Nothing;
        let reach = Reach {
            max_grasps: 3,
            ..Reach::new(&filter)
        };
        let r = plan_with(&mesh, &cfg(), &NoProgress, Some(&reach)).unwrap();
        assert!(r.grasps.is_empty());
        assert_eq!(r.counts.reach_checked, 3);
        assert_eq!(r.counts.reach_rejected, 3);
        assert!(r.counts.reach_unchecked > 0);
        assert!(r.warnings.iter().any(|w| w.contains("budget of 3 grasps")));
        let bad = Reach {
            max_rolls: 0,
            ..Reach::new(&filter)
        };
        let e = plan_with(&mesh, &cfg(), &NoProgress, Some(&bad)).unwrap_err();
        assert!(e.0.contains("max_rolls and max_grasps must be >= 1"), "{e}");
    }

    #[test]
    fn the_height_filter_follows_the_fingers() {
        let baxter = ParallelGripper::baxter();
        // Fingertips at the contacts: only the clearance is needed.
        assert_eq!(min_height_for(&baxter, 0.005), 0.005);
        // Fingertips 8 mm past the contacts: approaching level, half the 10 mm finger width.
        let deep = ParallelGripper::new(GripperParams {
            contact_depth: 0.008,
            ..*baxter.params()
        })
        .unwrap();
        assert!((min_height_for(&deep, 0.005) - 0.010).abs() < 1e-15);
        let shallow = ParallelGripper::new(GripperParams {
            contact_depth: 0.002,
            ..*baxter.params()
        })
        .unwrap();
        assert!((min_height_for(&shallow, 0.0) - 0.002).abs() < 1e-15);
    }

    #[test]
    fn the_table_clearance_rejects_grasps_that_skim_the_table() {
        // With no height filter and no clearance, some grasp comes lowest; a clearance 5 mm
        // above it must keep every finger, and so every contact on a finger's pad (less its
        // 1 mm depth), that far above the table.
        let mesh = cylinder();
        let table = mesh.lowest_z();
        let lowest = |r: &PlanResult| {
            r.grasps
                .iter()
                .flat_map(|g| g.candidate.contacts.iter().map(|c| c.p_OS.z))
                .fold(f64::INFINITY, f64::min)
        };
        let low = PlanConfig {
            min_height: 0.0,
            ..cfg()
        };
        let skim = plan(&mesh, &low, &NoProgress).unwrap();
        assert!(!skim.grasps.is_empty());
        let clearance = lowest(&skim) - table + 0.005;
        let cleared = plan(
            &mesh,
            &PlanConfig {
                table_clearance: clearance,
                ..low.clone()
            },
            &NoProgress,
        )
        .unwrap();
        assert!(!cleared.grasps.is_empty());
        assert!(
            lowest(&cleared) >= table + clearance - 0.001 - 1e-9,
            "lowest contact {} with the table at {table} and clearance {clearance}",
            lowest(&cleared)
        );
        let bad = PlanConfig {
            table_clearance: f64::NAN,
            ..cfg()
        };
        let e = plan(&mesh, &bad, &NoProgress).unwrap_err();
        assert!(e.0.contains("--table-clearance must be finite"), "{e}");
    }

    #[test]
    fn fingers_widen_only_past_their_own_range() {
        let (g, widened) = gripper_with(0.03, 0.075, 0.03, 0.075).unwrap();
        assert!(!widened);
        assert_eq!(
            (g.params().opening_min, g.params().opening_max),
            (0.03, 0.075)
        );
        let (g, widened) = gripper_with(0.03, 0.075, 0.02, 0.075).unwrap();
        assert!(widened);
        assert_eq!(g.params().opening_min, 0.02);
        let (g, widened) = gripper_with(0.01, 0.04, 0.015, 0.035).unwrap();
        assert!(!widened);
        assert_eq!(g.params(), ParallelGripper::baxter().params());
        assert!(gripper_with(0.01, 0.04, 0.05, 0.02).is_err());
    }
}
