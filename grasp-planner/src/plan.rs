//! The planning loop: draw, score, rank, check, repeat.
//!
//! Everything random derives from one seed through [`sub_seed`], and every parallel step keeps
//! input order, so the result does not depend on the number of threads.

use std::collections::HashSet;
use std::time::Instant;

use grasp_metrics::GraspMetric;
use gripper_collision::{GripperCollisionError, ObjectGeometry};
use mesh_sampling::{CandidateGrasp, MeshSurface, RestingPose, StopReason};
use nalgebra::{Isometry3, Translation3, Vector3};
use rayon::prelude::*;

use crate::collision::{check, checks, collision_free_rolls};
use crate::pfc::successes_in;
use crate::reach::{Checked, reach_candidates};
use crate::{
    CheckDepth, PfcRanking, Placement, PlanConfig, PlanCounts, PlanError, PlanResult, PlanStop,
    PlanTiming, PlannedGrasp, PointSource, PoseNoise, Progress, Ranking, Reach, RhoChoice, Roll,
    Sampler, Scorer, contact_model, draw_round, normalize, sample_points, sub_seed, with_seed,
    wrench_space,
};

/// `a` ranks before `b`: better score first, ties by draw order.
fn better(a: (f64, usize), b: (f64, usize), higher: bool) -> std::cmp::Ordering {
    let by_score = if higher {
        b.0.total_cmp(&a.0)
    } else {
        a.0.total_cmp(&b.0)
    };
    by_score.then(a.1.cmp(&b.1))
}

/// The candidate's identity across rounds: its two contact points, order-free, bit-exact.
pub(crate) fn key(c: &CandidateGrasp) -> [u64; 6] {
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
    /// The metric's score, or the pfc; an unsettled pfc is the upper bound its counted samples
    /// leave (every later sample counted as held).
    score: f64,
    round: usize,
    /// The pfc ranking's race ([`settle_top`]): the roll its samples are drawn at, how many
    /// samples were counted and how many of them held, until all are. `None`: the score is final.
    race: Option<Race>,
    /// `None` unchecked, `Some(None)` infeasible, `Some(Some(roll))` feasible at `roll`.
    feasible: Option<Option<Roll>>,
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
/// [`PlanError`] for parameters the planner or the crates below it refuse (bad mu, too few
/// samples, widths outside the gripper, ...).
pub fn plan(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    progress: &dyn Progress,
) -> Result<PlanResult, PlanError> {
    plan_with(mesh, cfg, progress, None)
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
    match cfg.placement {
        Placement::AsModelled => plan_placed(mesh, cfg, progress, reach, t_all),
        Placement::Rest => {
            if reach.is_some() {
                // A robot's reach check needs the object's real pose, which is not the
                // predicted one: a caller with a robot knows the pose and plans as modelled.
                return Err(PlanError::Invalid {
                    field: "placement",
                    expected: "as-modelled with a reach check (the object's pose is known)",
                    got: "rest".into(),
                });
            }
            let at = AtRest::new(mesh, cfg)?;
            let mut result = plan_placed(&at.mesh_T, &at.cfg_T, progress, None, t_all)?;
            for g in &mut result.grasps {
                at.to_O(g);
            }
            result.rest = Some(at.rest);
            result.X_TO = at.X_TO;
            result.timing.planning = ms(t_all);
            Ok(result)
        }
    }
}

/// The object of a [`Placement::Rest`] run turned onto its resting face: the mesh and the
/// configuration to plan with in the table frame T, and the way back to O. One home for the
/// planner, [`crate::spread_candidates`] and `judge`.
pub(crate) struct AtRest {
    /// Where the object settles when put down as modelled, about the mesh's centre of mass.
    pub rest: RestingPose,
    /// Pose of O on the table (a rotation).
    pub X_TO: Isometry3<f64>,
    /// The mesh in T.
    pub mesh_T: MeshSurface,
    /// `cfg` planning as modelled, i.e. in T.
    pub cfg_T: PlanConfig,
}

impl AtRest {
    pub(crate) fn new(mesh: &MeshSurface, cfg: &PlanConfig) -> Result<Self, PlanError> {
        let rest = mesh
            .resting_pose(&mesh.mass_properties().p_OC, &-Vector3::z())
            .map_err(PlanError::Rest)?;
        let X_TO = Isometry3::from_parts(Translation3::identity(), rest.R_TO);
        Ok(Self {
            rest,
            mesh_T: mesh.transformed(&X_TO),
            cfg_T: PlanConfig {
                placement: Placement::AsModelled,
                ..cfg.clone()
            },
            X_TO,
        })
    }

    /// Turns a grasp planned in T back into O.
    pub(crate) fn to_O(&self, g: &mut PlannedGrasp) {
        *g = g.transformed(&self.X_TO.inverse());
    }
}

/// [`plan_with`] on a mesh already in the frame it is planned in (its z up, the table under it).
fn plan_placed(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    progress: &dyn Progress,
    reach: Option<&Reach<'_>>,
    t_all: Instant,
) -> Result<PlanResult, PlanError> {
    if let Some(r) = reach
        && (r.max_rolls == 0
            || r.max_grasps == 0
            || !r.min_separation_rad.is_finite()
            || r.min_separation_rad < 0.0)
    {
        return Err(PlanError::Invalid {
            field: "reach",
            expected: "max_rolls >= 1, max_grasps >= 1 and min_separation_rad >= 0 (rad)",
            got: format!("{r:?}"),
        });
    }
    let mut reach_used = 0usize;
    let model = contact_model(cfg.mu, cfg.facets, cfg.gamma)?;
    let space = wrench_space(mesh, cfg.rho)?;
    let scorer = Scorer::new(with_seed(cfg.metric, sub_seed(cfg.seed, 2)), model, space);
    let higher = match cfg.ranking {
        Ranking::Metric => cfg.metric.higher_is_better(),
        Ranking::Pfc(_) => true,
    };
    // The pfc ranking's hold test and its one seed for every candidate: common random
    // numbers, so two grasps' pfc differ by their geometry and not by their draws.
    let pfc_ranking = match &cfg.ranking {
        Ranking::Pfc(r) => Some((r, hold_model(cfg, r, mesh.mass_properties().p_OC))),
        Ranking::Metric => None,
    };
    if let Some((_, hold)) = &pfc_ranking {
        hold.validate()?;
    }
    let pfc_seed = sub_seed(cfg.seed, 3);
    let mut timing = PlanTiming::default();
    let mut counts = PlanCounts::default();
    let mut warnings = Vec::new();

    let t = Instant::now();
    let samples = sample_points(mesh, cfg)?;
    counts.sampled = samples.len();
    if cfg.sampler == Sampler::Pairs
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
    let build = || ObjectGeometry::from_triangles(mesh.vertices(), mesh.triangles());
    let mut object: Option<Result<ObjectGeometry, GripperCollisionError>> = None;
    let mut pool: Vec<Scored> = Vec::new();
    let mut seen: HashSet<[u64; 6]> = HashSet::new();
    let mut stop = PlanStop::RoundLimit;
    let mut first_error: Option<String> = None;

    for round in 0..cfg.max_rounds {
        counts.rounds = round + 1;
        // Draw this round's candidates.
        let t = Instant::now();
        // The pfc ranking checks collisions as it scores, so its geometry is built beside the
        // first round's draws (which build the mesh's own ray tree on their first cast)
        // instead of after them: two serial builds of several ms each then overlap.
        let drawn = if pfc_ranking.is_some() && object.is_none() {
            let (drawn, built) = rayon::join(|| draw_round(mesh, cfg, &samples, round), build);
            object = Some(built);
            drawn?
        } else {
            draw_round(mesh, cfg, &samples, round)?
        };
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

        // Score them. Under the metric ranking the collision geometry is built beside the first
        // round's scoring; the pfc ranking needs it first, to find each candidate's roll.
        let t = Instant::now();
        progress.stage("scoring", fresh.len() as u64);
        // The score, the collision check's outcome when it was made, and for a pfc its race.
        type ScoreOut = (f64, Option<Option<Roll>>, Option<Option<Race>>);
        let scores: Vec<Result<ScoreOut, String>> = match &pfc_ranking {
            None => {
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
                scores
                    .into_iter()
                    .map(|s| s.map(|v| (v, None, None)))
                    .collect()
            }
            Some((r, hold)) => {
                let object = geometry(&mut object, build)?;
                let checks = checks(object, cfg, table_z)?;
                fresh
                    .par_iter()
                    .map(|c| {
                        let out = match check(c, &cfg.gripper, &checks, cfg.orientations) {
                            None => Ok((0.0, Some(None), None)),
                            Some(roll) => {
                                let race = Race {
                                    roll,
                                    counted: 0,
                                    held: 0,
                                };
                                race.step(mesh, cfg, r, hold, &checks, pfc_seed)
                                    .map(|race| {
                                        // A robot's reach check picks among the rolls later.
                                        let feasible = reach.is_none().then_some(Some(roll));
                                        let bound = race.bound(r.samples);
                                        (bound, feasible, Some(race.open(r.samples)))
                                    })
                                    .map_err(|e| e.to_string())
                            }
                        };
                        progress.inc(1);
                        out
                    })
                    .collect()
            }
        };
        for (c, s) in fresh.into_iter().zip(scores) {
            counts.scored += 1;
            match s {
                Ok((score, feasible, pfc_race)) => {
                    // The pfc ranking's own checks (a reach-checked run counts its
                    // collision-free candidates when the reach stage checks them again).
                    if let Some(f) = feasible {
                        counts.collision_checked += 1;
                        counts.collision_rejected += usize::from(f.is_none());
                    }
                    // Below the floor already at its bound: it cannot reach it.
                    let unlikely = pfc_race.is_some()
                        && pfc_ranking.is_some_and(|(r, _)| score < r.min_probability);
                    counts.unlikely += usize::from(unlikely);
                    pool.push(Scored {
                        candidate: c,
                        score,
                        round,
                        race: pfc_race.flatten(),
                        feasible: if unlikely { Some(None) } else { feasible },
                    })
                }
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
            if let Some((r, hold)) = &pfc_ranking {
                let object = geometry(&mut object, build)?;
                let checks = checks(object, cfg, table_z)?;
                let settle = |s: &Scored| advance(mesh, cfg, r, hold, &checks, pfc_seed, s);
                counts.unlikely +=
                    settle_top(&mut pool, cfg.top, r.min_probability, not_rejected, settle)?;
            }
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
            let object = geometry(&mut object, build)?;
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
                                .find(|roll| r.filter.accept(&roll.X_OG))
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
    // The check of the top N alone (CheckDepth::Top) may leave unsettled grasps below the
    // settled ones it rejected; the returned grasps carry their pfc over all samples.
    if let (Some((r, hold)), Some(Ok(object))) = (&pfc_ranking, &object) {
        let checks = checks(object, cfg, table_z)?;
        let settle = |s: &Scored| advance(mesh, cfg, r, hold, &checks, pfc_seed, s);
        counts.unlikely += settle_top(&mut pool, cfg.top, r.min_probability, is_feasible, settle)?;
    }
    let best = pool
        .iter()
        .map(|s| s.score)
        .min_by(|&a, &b| better((a, 0), (b, 0), higher))
        .unwrap_or(0.0);
    let mut order = ranked(&pool, higher, is_feasible);
    order.truncate(cfg.top);
    // Every collision-free roll of the returned grasps, so callers that execute them need not
    // rebuild the geometry to find alternatives (a few grasps: the pool's checks stopped at
    // the first feasible roll).
    let t = Instant::now();
    let all_rolls: Vec<Vec<Roll>> = match &object {
        Some(Ok(object)) if !order.is_empty() => {
            let checks = checks(object, cfg, table_z)?;
            order
                .par_iter()
                .map(|&i| collision_free_rolls(&pool[i].candidate, &cfg.gripper, &checks))
                .collect()
        }
        _ => vec![Vec::new(); order.len()],
    };
    timing.collision += ms(t);
    let grasps = order
        .into_iter()
        .zip(all_rolls)
        .filter_map(|(i, rolls)| {
            let s = &pool[i];
            let roll = s.feasible.flatten()?;
            Some(PlannedGrasp {
                candidate: s.candidate,
                score: s.score,
                normalized_score: normalize(s.score, best, higher),
                roll_index: roll.index,
                theta: roll.theta,
                X_OG: roll.X_OG,
                rolls,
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
        rest: None,
        X_TO: Isometry3::identity(),
        warnings,
    })
}

/// The run's collision geometry, built on first use; a build failure is the planner's error.
fn geometry(
    object: &mut Option<Result<ObjectGeometry, GripperCollisionError>>,
    build: impl FnOnce() -> Result<ObjectGeometry, GripperCollisionError>,
) -> Result<&ObjectGeometry, PlanError> {
    object
        .get_or_insert_with(build)
        .as_ref()
        .map_err(|e| PlanError::CollisionGeometry(e.clone()))
}

/// Where a candidate's pfc race stands.
#[derive(Clone, Copy)]
struct Race {
    /// The roll its perturbed poses are drawn about.
    roll: Roll,
    /// Samples counted, the first ones of the sequence.
    counted: usize,
    /// Of them, how many held.
    held: usize,
}

impl Race {
    /// The pfc over `n` samples if every uncounted one held.
    fn bound(&self, n: usize) -> f64 {
        (self.held + n - self.counted) as f64 / n as f64
    }

    /// Itself while samples are left to count.
    fn open(self, n: usize) -> Option<Self> {
        (self.counted < n).then_some(self)
    }

    /// Counts the next [`PFC_PREFIX`] of the ranking's samples (with `reaching`, each that
    /// holds must also be approached without collision).
    fn step(
        self,
        mesh: &MeshSurface,
        cfg: &PlanConfig,
        r: &PfcRanking,
        hold: &crate::HoldModel,
        checks: &gripper_collision::Checks<'_>,
        seed: u64,
    ) -> Result<Self, PlanError> {
        let next = (self.counted + PFC_PREFIX).min(r.samples);
        // With `reaching`, a sample's approach check costs a fraction of closing its jaws,
        // and only samples that hold need it.
        let reaching = r.reaching.then_some(checks);
        let (X_OG, g, noise) = (&self.roll.X_OG, &cfg.gripper, &r.noise);
        let range = self.counted..next;
        let held = successes_in(mesh, X_OG, g, reaching, hold, noise, seed, range)?;
        Ok(Self {
            counted: next,
            held: self.held + held,
            ..self
        })
    }
}

/// A raced candidate's new score (the bound, or the pfc when all its samples are counted) and
/// race after [`Race::step`]; a settled one's as it is.
fn advance(
    mesh: &MeshSurface,
    cfg: &PlanConfig,
    r: &PfcRanking,
    hold: &crate::HoldModel,
    checks: &gripper_collision::Checks<'_>,
    seed: u64,
    s: &Scored,
) -> Result<(f64, Option<Race>), PlanError> {
    let Some(race) = s.race else {
        return Ok((s.score, None));
    };
    let race = race.step(mesh, cfg, r, hold, checks, seed)?;
    Ok((race.bound(r.samples), race.open(r.samples)))
}

/// Samples of the pfc a collision-free candidate gets at scoring, and per step of the race: the
/// rest only go, ten at a time, to the candidates whose upper bound still reaches the top
/// ([`settle_top`]).
const PFC_PREFIX: usize = 10;

/// Settles, best first, the unsettled scores among the top `n` candidates `keep` accepts until
/// the top `n` are all settled, each step counting [`PFC_PREFIX`] more samples of the first
/// `2n` unsettled in the ranking. An unsettled pfc (its counted samples, the rest counted as
/// held) bounds the settled one from above, so no candidate left unsettled could rank above the settled top
/// `n`: they are the top `n` of the pfc over all samples, at the cost of the full count for
/// the candidates that get near the top only. A score below `floor` rejects its candidate
/// (a bound there cannot rise to it); returns how many it rejected.
fn settle_top(
    pool: &mut [Scored],
    n: usize,
    floor: f64,
    keep: fn(&Scored) -> bool,
    advance: impl Fn(&Scored) -> Result<(f64, Option<Race>), PlanError> + Sync,
) -> Result<usize, PlanError> {
    let mut unlikely = 0;
    loop {
        let order = ranked(pool, true, keep);
        if order.iter().take(n).all(|&i| pool[i].race.is_none()) {
            return Ok(unlikely);
        }
        // The next 2n unsettled, not only those in the top n: with a handful per step the
        // threads would wait on each other, and the next ones are usually needed next.
        let stale: Vec<usize> = order
            .into_iter()
            .filter(|&i| pool[i].race.is_some())
            .take(2 * n)
            .collect();
        let steps: Vec<Result<(f64, Option<Race>), PlanError>> =
            stale.par_iter().map(|&i| advance(&pool[i])).collect();
        for (i, step) in stale.into_iter().zip(steps) {
            let (score, race) = step?;
            pool[i].score = score;
            pool[i].race = race;
            if score < floor {
                pool[i].race = None;
                pool[i].feasible = Some(None);
                unlikely += 1;
            }
        }
    }
}

/// The hold test of a pfc-ranked run: the run's friction and the object's centre of mass
/// `p_OCm` (m, frame O) with the ranking's load and grip.
fn hold_model(cfg: &PlanConfig, r: &PfcRanking, p_OCm: nalgebra::Point3<f64>) -> crate::HoldModel {
    crate::HoldModel {
        mu: cfg.mu,
        mass_kg: r.mass_kg,
        grip_force_n: r.grip_force_n,
        patch_radius_m: r.patch_radius_m,
        g: r.g,
        p_OCm,
    }
}

pub(crate) fn validate(cfg: &PlanConfig) -> Result<(), PlanError> {
    let bad = |field: &'static str, expected: &'static str, got: String| {
        Err(PlanError::Invalid {
            field,
            expected,
            got,
        })
    };
    if cfg.samples < 2 && cfg.sampler == Sampler::Pairs {
        return bad("samples", ">= 2", cfg.samples.to_string());
    }
    if cfg.pairs == 0 {
        return bad("pairs", ">= 1", "0".into());
    }
    if cfg.top == 0 {
        return bad("top", ">= 1", "0".into());
    }
    if cfg.orientations == 0 {
        return bad("orientations", ">= 1", "0".into());
    }
    let margin = cfg.antipodal_margin_rad;
    if !(margin.is_finite() && margin >= 0.0 && (margin == 0.0 || margin < cfg.mu.atan())) {
        return bad(
            "antipodal_margin_rad",
            "finite, >= 0 and below atan(mu) (rad)",
            margin.to_string(),
        );
    }
    if let Ranking::Pfc(r) = &cfg.ranking {
        if r.samples == 0 {
            return bad("ranking.samples", ">= 1", "0".into());
        }
        if !(0.0..=1.0).contains(&r.min_probability) {
            return bad(
                "ranking.min_probability",
                "in [0, 1]",
                r.min_probability.to_string(),
            );
        }
        hold_model(cfg, r, nalgebra::Point3::origin()).validate()?;
        PoseNoise::validate(&r.noise)?;
    }
    if cfg.max_rounds == 0 {
        return bad("max_rounds", ">= 1", "0".into());
    }
    if !(cfg.table_clearance.is_finite() && cfg.table_clearance >= 0.0) {
        return bad(
            "table_clearance",
            "finite and >= 0 (m)",
            cfg.table_clearance.to_string(),
        );
    }
    if !(cfg.min_height.is_finite() && cfg.min_height >= 0.0) {
        return bad(
            "min_height",
            "finite and >= 0 (m)",
            cfg.min_height.to_string(),
        );
    }
    if let RhoChoice::Value(v) = cfg.rho
        && !(v.is_finite() && v > 0.0)
    {
        return bad("rho", "positive and finite (m) or auto", v.to_string());
    }
    crate::gripper::check_widths(cfg.min_width, cfg.max_width)?;
    let p = cfg.gripper.params();
    if !(cfg.min_width >= p.opening_min && cfg.max_width <= p.opening_max) {
        return Err(PlanError::WidthsOutsideGripper {
            min_width: cfg.min_width,
            max_width: cfg.max_width,
            opening_min: p.opening_min,
            opening_max: p.opening_max,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use friction_cone::SurfacePoint;
    use nalgebra::{Point3, Unit};

    /// An unsettled pool entry; `round` tells the fake races apart.
    fn entry(id: usize, counted: usize, held: usize, n: usize) -> Scored {
        let at = |y: f64| SurfacePoint {
            p_OS: Point3::new(0.0, y, 0.0),
            n_out_O: Unit::new_normalize(Vector3::new(0.0, y, 0.0)),
        };
        let race = Race {
            roll: Roll {
                index: 0,
                theta: 0.0,
                X_OG: Isometry3::identity(),
            },
            counted,
            held,
        };
        Scored {
            candidate: CandidateGrasp::new(at(-0.01), at(0.01)),
            score: race.bound(n),
            round: id,
            race: Some(race),
            feasible: Some(Some(race.roll)),
        }
    }

    #[test]
    fn a_race_settles_whatever_its_first_samples_said() {
        // 50 samples, 10 counted. Candidate 0 held none of its first 10 but holds all 40 others
        // (pfc 0.8); candidate 1 held all of its first 10 and none after (0.2); candidate 2
        // holds 3 of 10, then 12 of 40 (0.3). Only an upper bound finds 0 best.
        let n = 50;
        let later = [40, 0, 12];
        let pool = || vec![entry(0, 10, 0, n), entry(1, 10, 10, n), entry(2, 10, 3, n)];
        // The later samples hold evenly over their four steps of ten.
        let advance = |s: &Scored| -> Result<(f64, Option<Race>), PlanError> {
            let race = s.race.unwrap();
            let race = Race {
                counted: race.counted + PFC_PREFIX,
                held: race.held + later[s.round] * PFC_PREFIX / 40,
                ..race
            };
            Ok((race.bound(n), race.open(n)))
        };
        let mut top1 = pool();
        let rejected = settle_top(&mut top1, 1, 0.25, not_rejected, advance).unwrap();
        let order = ranked(&top1, true, not_rejected);
        assert_eq!(top1[order[0]].round, 0);
        assert_eq!(
            (top1[order[0]].score, top1[order[0]].race.is_none()),
            (0.8, true)
        );
        // The others stop while their bounds are below 0.8, above what they would settle at.
        assert_eq!(rejected, 0);
        for (i, pfc) in [(1, 0.2), (2, 0.3)] {
            assert!(top1[i].race.is_some(), "{i}");
            assert!(top1[i].score >= pfc && top1[i].score <= 0.8, "{i}");
        }
        // All three settled: 1 falls below the 0.25 floor and is rejected.
        let mut all = pool();
        let rejected = settle_top(&mut all, 3, 0.25, not_rejected, advance).unwrap();
        assert_eq!(rejected, 1);
        let scores: Vec<(usize, f64)> = ranked(&all, true, not_rejected)
            .into_iter()
            .map(|i| (all[i].round, all[i].score))
            .collect();
        assert_eq!(scores, [(0, 0.8), (2, 0.3)]);
        assert_eq!(all[1].feasible, Some(None));
    }
}
