//! What a planning run is asked to do: plain configuration types with the course's defaults.

use grasp_metrics::{Metric, RobustParams};
use gripper_collision::ParallelGripper;

/// Where the N sample points of the pair sampler come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointSource {
    /// N distinct mesh vertices with vertex normals (the course). On a mesh of fewer than N
    /// vertices every vertex is used once, and the result says so in its warnings.
    Vertices,
    /// N area-uniform surface points with face normals.
    Surface,
}

impl PointSource {
    /// A stable kebab-case name (for reports): `vertices` or `surface`.
    pub fn name(self) -> &'static str {
        match self {
            PointSource::Vertices => "vertices",
            PointSource::Surface => "surface",
        }
    }
}

/// How candidate contact pairs are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    /// Random pairs of the N sample points (the course).
    Pairs,
    /// mesh-sampling's antipodal sampler (rays inside the friction cone).
    Antipodal,
}

impl Sampler {
    /// A stable kebab-case name (for reports): `pairs` or `antipodal`.
    pub fn name(self) -> &'static str {
        match self {
            Sampler::Pairs => "pairs",
            Sampler::Antipodal => "antipodal",
        }
    }
}

/// Which collision check decides feasibility.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionCheck {
    /// The course's 5 segments cast back along the approach (no table).
    Segments,
    /// The swept check (gripper-collision's `Method::Swept`): closed pose, approach sweep,
    /// closing sweep and the table.
    Swept,
}

impl CollisionCheck {
    /// A stable kebab-case name (for reports): `segments` or `swept`.
    pub fn name(self) -> &'static str {
        match self {
            CollisionCheck::Segments => "segments",
            CollisionCheck::Swept => "swept",
        }
    }
}

/// The characteristic length rho of the wrench space (torques divided by rho).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RhoChoice {
    /// GraspIt's choice: the largest distance from the centre of mass to the surface.
    Auto,
    /// An explicit value (m).
    Value(f64),
}

impl RhoChoice {
    /// How rho was chosen, for reports: `auto` or `given`.
    pub fn mode(self) -> &'static str {
        match self {
            RhoChoice::Auto => "auto",
            RhoChoice::Value(_) => "given",
        }
    }
}

/// How far down the ranked candidates a round collision-checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckDepth {
    /// The course's literal rule: only the current top N are checked; the infeasible among
    /// them are dropped and the next round resamples. On objects where most pairs collide (the
    /// course pawn: ~95% of candidate pairs) this runs out of rounds with fewer than N grasps.
    Top,
    /// Keep checking down the ranking, best first, until N feasible grasps are found or the
    /// scored pool is exhausted; only then resample. Same grasps as `Top` whenever `Top`
    /// finds N, never fewer.
    UntilTop,
}

impl CheckDepth {
    /// A stable kebab-case name (for reports): `top` or `until-top`.
    pub fn name(self) -> &'static str {
        match self {
            CheckDepth::Top => "top",
            CheckDepth::UntilTop => "until-top",
        }
    }
}

/// Every parameter of a planning run. Start from [`PlanConfig::course`] and change fields.
#[derive(Debug, Clone)]
pub struct PlanConfig {
    /// Metric to rank by, with its parameters. A randomised metric's own seed is replaced by
    /// one derived from [`PlanConfig::seed`], so that one seed decides the whole run.
    pub metric: Metric,
    /// Candidate sampler.
    pub sampler: Sampler,
    /// Sample points for the pair sampler.
    pub points: PointSource,
    /// N sample points (pair sampler). With [`PointSource::Vertices`] on a mesh of fewer than
    /// N vertices, every vertex is used once (in a seeded random order) and the result says so
    /// in its warnings: drawing with repetition would only add repeated pairs.
    pub samples: usize,
    /// Candidates drawn per round.
    pub pairs: usize,
    /// How many feasible grasps to return.
    pub top: usize,
    /// Roll angles about the closing axis checked per grasp, `theta_i = 2 pi i / n`.
    pub orientations: usize,
    /// Collision check.
    pub collision: CollisionCheck,
    /// Coulomb friction coefficient (dimensionless).
    pub mu: f64,
    /// Torsional friction coefficient (m).
    pub gamma: f64,
    /// Friction pyramid facets.
    pub facets: usize,
    /// Wrench-space characteristic length.
    pub rho: RhoChoice,
    /// Smallest contact distance (m).
    pub min_width: f64,
    /// Largest contact distance (m).
    pub max_width: f64,
    /// Both contacts at least this far above the table (m).
    pub min_height: f64,
    /// Clearance the gripper keeps above the table (m): the swept check's table plane is
    /// raised by it, so no roll brings a finger closer to the table than this.
    pub table_clearance: f64,
    /// Rounds of sampling (the first included) before giving up.
    pub max_rounds: usize,
    /// How far down the ranking each round collision-checks.
    pub check_depth: CheckDepth,
    /// Master seed: every random choice of the run derives from it ([`crate::sub_seed`]).
    pub seed: u64,
    /// The gripper.
    pub gripper: ParallelGripper,
}

impl PlanConfig {
    /// The course's defaults for a metric: 1000 vertices, 500 pairs, top 5, 100 rolls, the
    /// swept check, mu 0.5, gamma 0.1 m, 8 facets, rho auto, Baxter's gripper and its opening
    /// range, contacts 0.03 m above the table, no table clearance, 5 rounds, checking down the
    /// ranking until the top 5 are feasible, seed 0.
    ///
    /// ```
    /// use grasp_planner::{PlanConfig, PointSource};
    /// let cfg = PlanConfig::course(grasp_planner::robust_force_closure());
    /// assert_eq!((cfg.samples, cfg.top, cfg.points), (1000, 5, PointSource::Vertices));
    /// ```
    pub fn course(metric: Metric) -> Self {
        let gripper = ParallelGripper::baxter();
        let p = *gripper.params();
        Self {
            metric,
            sampler: Sampler::Pairs,
            points: PointSource::Vertices,
            samples: 1000,
            pairs: 500,
            top: 5,
            orientations: 100,
            collision: CollisionCheck::Swept,
            mu: 0.5,
            gamma: 0.1,
            facets: 8,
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

/// The course's ranking metric: robust force closure, 20 contact perturbations of sigma 1.5 cm
/// under the two-contact line test (grasp-metrics' defaults).
pub fn robust_force_closure() -> Metric {
    Metric::RobustForceClosure(RobustParams::default())
}
