//! What a planning run is asked to do: plain configuration types with the course's defaults.

use grasp_metrics::{Metric, RobustParams};
use gripper_collision::{GripperParams, ParallelGripper};

use crate::{PlanError, PoseNoise, TABLE_CLEARANCE};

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
    /// The open gripper's approach sweep and the table (gripper-collision's
    /// `Method::Approach`), the physical profile's: where the closing fingers stop is
    /// [`crate::close_jaws`]'s to say (at the first touch), so the closed pose at the sampled
    /// contacts' width, which a curved face overlaps beside the contact, does not refuse it.
    Approach,
}

impl CollisionCheck {
    /// A stable kebab-case name (for reports): `segments`, `swept` or `approach`.
    pub fn name(self) -> &'static str {
        match self {
            CollisionCheck::Segments => "segments",
            CollisionCheck::Swept => "swept",
            CollisionCheck::Approach => "approach",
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

/// What orders the candidates of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ranking {
    /// [`PlanConfig::metric`] of the candidate's two contact points (the course): scored
    /// first, collision-checked down the ranking.
    Metric,
    /// The probability of force closure ([`crate::pfc`]) of the gripper at the candidate's
    /// first collision-free roll: every candidate is collision-checked first, and the jaws
    /// are closed anew at each perturbed pose. Higher is better.
    Pfc(PfcRanking),
}

impl Ranking {
    /// A stable kebab-case name (for reports): the metric's name, or `pfc`.
    pub fn name(&self, metric: &Metric) -> &'static str {
        match self {
            Ranking::Metric => grasp_metrics::GraspMetric::name(metric),
            Ranking::Pfc(_) => "pfc",
        }
    }
}

/// Where the object lies on the table while the planner plans for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// As modelled: the mesh's frame O with its z up and the table under its lowest point
    /// (the course).
    AsModelled,
    /// At rest: where the object settles when put down as modelled (mesh-sampling's
    /// [`resting_pose`](mesh_sampling::MeshSurface::resting_pose) about the mesh's centre of
    /// mass). The planner plans in the table frame T of that pose and returns grasps in O;
    /// [`crate::PlanResult::rest`] says how the object lies. An object already at rest keeps
    /// its pose, so this differs from [`Placement::AsModelled`] only for objects that would
    /// tip over.
    Rest,
}

impl Placement {
    /// A stable kebab-case name (for reports): `as-modelled` or `rest`.
    pub fn name(self) -> &'static str {
        match self {
            Placement::AsModelled => "as-modelled",
            Placement::Rest => "rest",
        }
    }
}

/// The parameters of [`Ranking::Pfc`]: the hold test's load and grip ([`crate::HoldModel`]'s
/// fields other than friction, which is [`PlanConfig::mu`], and the centre of mass, which is
/// the mesh's), the pose and friction noise, and the sample count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PfcRanking {
    /// Object mass (kg). Default 0.25 (the course's gravity metric).
    pub mass_kg: f64,
    /// Normal force of each jaw (N). Default 30 (grasp-sim's Baxter gripper at full force).
    pub grip_force_n: f64,
    /// Radius of the rubber's own contact disk (m), the least torsional friction of a pad
    /// ([`crate::HoldModel::patch_radius_m`]). Default 0.004.
    pub patch_radius_m: f64,
    /// Gravity (m/s^2) along -z of O. Default 9.81.
    pub g: f64,
    /// Gripper pose and friction errors ([`PoseNoise`]'s defaults: 3 mm, 2 degrees, 20 %).
    pub noise: PoseNoise,
    /// Perturbed poses per candidate. Default 50: a grasp that holds in all of them has a
    /// Wilson 95 % lower bound of 0.93. They are counted ten at a time, and only while the
    /// candidate's upper bound (every uncounted pose held) still reaches the top, so the
    /// ranking and the returned pfc are those of the full count at a fraction of its cost
    /// where a few candidates stand out (the sugar box: a third of the time).
    pub samples: usize,
    /// Whether a perturbed pose must also be reached without collision ([`crate::pfc_reaching`])
    /// for its sample to count. Default true: with a few millimetres of error the fingers of a
    /// tight grasp hit the object on the way in, the commonest failure of a planned grasp.
    /// Only the samples that hold are checked, one roll's collision check each: a few per
    /// cent of closing the jaws.
    pub reaching: bool,
    /// The least probability of force closure of a returned grasp, in [0, 1]. Default 0.1 (5
    /// of 50 samples): a grasp that holds in fewer of its perturbed poses is one the model
    /// expects to fail, and an object with no better one gets no plan
    /// ([`crate::NoGraspReason::Unlikely`]) rather than grasps that do not hold.
    pub min_probability: f64,
}

impl Default for PfcRanking {
    fn default() -> Self {
        let hold = crate::HoldModel::new(nalgebra::Point3::origin());
        Self {
            mass_kg: hold.mass_kg,
            grip_force_n: hold.grip_force_n,
            patch_radius_m: hold.patch_radius_m,
            g: hold.g,
            noise: PoseNoise::default(),
            samples: 50,
            reaching: true,
            min_probability: 0.1,
        }
    }
}

/// How far behind the fingertips the pads' centre lies (m): half the 3 cm rubber pad of the
/// simulated Baxter's fingers, where Baxter's endpoint frame sits. The physical profile puts
/// the contacts there ([`GripperParams::contact_depth`]).
pub const PAD_CENTRE_DEPTH: f64 = 0.015;

/// How far past the contacts the fingertips reach at least where the table stops them short of
/// [`PAD_CENTRE_DEPTH`] (m): the 3.5 mm of Baxter's half-round fingertip, past the flat pad's
/// end (the finger's 0.075 m collision box and its tip at 0.0785 m,
/// [`GripperParams::finger_length`]). The physical profile's approach check backs a grasp off
/// from the table by up to `PAD_CENTRE_DEPTH - PAD_TIP_REACH`, so that a low object is held by
/// the pads' tip end.
pub const PAD_TIP_REACH: f64 = 0.0035;

/// Clearance the physical profile keeps between the object and each open finger (m): twice
/// [`PoseNoise`]'s default 3 mm position error, so a pose error of two standard deviations
/// still passes the fingers beside the object.
pub const OPENING_CLEARANCE: f64 = 0.006;

/// How much wider than the closed gap an object must be in the physical profile (m): the
/// pads must meet it before the jaws stop, with room for a millimetre of rubber each.
pub const CLOSING_MARGIN: f64 = 0.002;

/// The antipodal sampler's cone margin in the physical profile (rad, 5 degrees): candidates
/// whose contact line is within 5 degrees of a cone's edge lose closure at the first tilt.
pub const ANTIPODAL_MARGIN: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Every parameter of a planning run. Start from [`PlanConfig::course`] and change fields.
#[derive(Debug, Clone)]
pub struct PlanConfig {
    /// What orders the candidates: the metric (the course) or the probability of force closure.
    pub ranking: Ranking,
    /// Where the object lies on the table: as modelled (the course) or where it comes to rest.
    pub placement: Placement,
    /// Metric to rank by under [`Ranking::Metric`], with its parameters. A randomised metric's own seed is replaced by
    /// one derived from [`PlanConfig::seed`], so that one seed decides the whole run.
    pub metric: Metric,
    /// Candidate sampler.
    pub sampler: Sampler,
    /// The antipodal sampler draws inside friction cones narrowed by this angle (rad, in
    /// `[0, atan(mu))`): its rays and contact line keep this margin to the cones' edges.
    pub antipodal_margin_rad: f64,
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
    /// Checks every field [`crate::plan`] checks before it draws anything, so a caller that
    /// plans many objects with one configuration can refuse a bad one once.
    ///
    /// # Errors
    /// The [`PlanError`] [`crate::plan`] would return for this configuration on any mesh.
    pub fn validate(&self) -> Result<(), PlanError> {
        crate::plan::validate(self)
    }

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
            ranking: Ranking::Metric,
            placement: Placement::AsModelled,
            metric,
            sampler: Sampler::Pairs,
            antipodal_margin_rad: 0.0,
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

impl PlanConfig {
    /// The physical profile: grasps seen from the gripper, ranked by how likely they hold.
    /// Antipodal candidates with a [`ANTIPODAL_MARGIN`] cone margin, the pads' centre on the
    /// contacts ([`PAD_CENTRE_DEPTH`]), widths from [`CLOSING_MARGIN`] above the closed gap to
    /// [`OPENING_CLEARANCE`] per side below the fully open gap, contacts at least
    /// [`TABLE_CLEARANCE`] plus the lower of [`PAD_TIP_REACH`] and half a finger's width above
    /// the table, the object where it comes to rest ([`Placement::Rest`]), the open gripper's
    /// approach as the collision check ([`CollisionCheck::Approach`], backing the fingers off
    /// from the table to [`PAD_TIP_REACH`] past the contacts; the jaws stop where
    /// [`crate::close_jaws`] says), and
    /// [`Ranking::Pfc`] with its defaults. Everything else is [`PlanConfig::course`]'s (its `metric` is kept for
    /// reports but does not rank).
    ///
    /// ```
    /// use grasp_planner::{CollisionCheck, PlanConfig, Ranking, Sampler};
    /// let cfg = PlanConfig::physical();
    /// assert_eq!(cfg.sampler, Sampler::Antipodal);
    /// assert_eq!(cfg.collision, CollisionCheck::Approach);
    /// assert!(matches!(cfg.ranking, Ranking::Pfc(_)));
    /// // Baxter's narrow fingers: closed at 1 cm, open at 5.17 cm.
    /// assert!((cfg.min_width - 0.012).abs() < 1e-12);
    /// assert!((cfg.max_width - 0.039_666).abs() < 1e-6);
    /// ```
    pub fn physical() -> Self {
        Self::physical_with(ParallelGripper::baxter())
            .expect("Baxter's narrow fingers leave room for the physical profile's margins")
    }

    /// [`PlanConfig::physical`] for another finger set: `fingers` gives the closed gap
    /// (`opening_min`) and the stroke; its contact depth is replaced by [`PAD_CENTRE_DEPTH`]
    /// and its opening range by the profile's widths.
    ///
    /// # Errors
    /// [`crate::PlanError::Gripper`] when the fingers leave no width between the margins or
    /// gripper-collision refuses the result.
    pub fn physical_with(fingers: ParallelGripper) -> Result<Self, crate::PlanError> {
        let p = *fingers.params();
        let min_width = p.opening_min + CLOSING_MARGIN;
        let max_width = fingers.open_width() - 2.0 * OPENING_CLEARANCE;
        let widths = |source| crate::PlanError::Gripper {
            min_width,
            max_width,
            source,
        };
        if max_width <= min_width {
            return Err(widths(
                gripper_collision::GripperCollisionError::InvalidOpening {
                    w_min: min_width,
                    w_max: max_width,
                },
            ));
        }
        let gripper = ParallelGripper::new(GripperParams {
            contact_depth: PAD_CENTRE_DEPTH,
            opening_max: max_width,
            ..p
        })
        .map_err(widths)?;
        let course = Self::course(robust_force_closure());
        Ok(Self {
            ranking: Ranking::Pfc(PfcRanking::default()),
            placement: Placement::Rest,
            collision: CollisionCheck::Approach,
            sampler: Sampler::Antipodal,
            antipodal_margin_rad: ANTIPODAL_MARGIN,
            min_width,
            max_width,
            // The approach check backs the fingers off from the table to PAD_TIP_REACH past
            // the contacts: from above a contact needs that much height, level half a finger.
            min_height: PAD_TIP_REACH.min(p.finger_width / 2.0) + TABLE_CLEARANCE,
            table_clearance: TABLE_CLEARANCE,
            gripper,
            ..course
        })
    }
}

/// The course's ranking metric: robust force closure, 20 contact perturbations of sigma 1.5 cm
/// under the two-contact line test (grasp-metrics' defaults).
pub fn robust_force_closure() -> Metric {
    Metric::RobustForceClosure(RobustParams::default())
}
