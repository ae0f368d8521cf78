//! The exact Ferrari-Canny epsilon: the largest origin-centred ball inside a wrench hull.

use nalgebra::Vector6;

use crate::cayley::pair_hull;
use crate::closure::rank6;
use crate::error::MetricError;
use crate::grasp::{ContactGrasp, generator_columns};
use crate::hull::{COPLANAR_TOLERANCE, ConvexHull6, HullSummary};

/// The L-infinity hull sums one generator per contact; it refuses more candidate points.
pub const MAX_MINKOWSKI_POINTS: usize = 1 << 16;

/// What the hull says about the origin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EpsilonStatus {
    /// The origin is strictly inside the hull: force closure, `epsilon > 0`.
    ForceClosure,
    /// The generators span R^6 but the origin is not strictly inside their hull.
    NotForceClosure,
    /// The generators have rank < 6 (for example two point contacts without torsion).
    Degenerate,
}

/// The exact epsilon of a grasp and what it was computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct Epsilon {
    /// Whether the origin is strictly inside.
    pub status: EpsilonStatus,
    /// Radius of the largest origin-centred ball inside the hull (wrench-space units: N for the
    /// force part, N m / rho for the torque part); 0 unless [`EpsilonStatus::ForceClosure`].
    pub epsilon: f64,
    /// The smallest facet offset: `epsilon` when positive, else minus the distance by which the
    /// origin is outside (0 on the boundary); `-inf` for a degenerate hull.
    pub signed_distance: f64,
    /// The nearest facet's outward unit normal: the wrench direction the grasp resists worst.
    pub worst_direction: Option<Vector6<f64>>,
    /// Number of (simplicial) facets of the hull it was computed on: for the L-infinity epsilon
    /// of two contacts, of the Cayley polytope of the two contacts' sets (see [`epsilon_linf`]).
    pub facets: usize,
    /// Number of those facets' vertices (points of the two contacts' sets for the Cayley
    /// polytope).
    pub vertices: usize,
    /// Number of points whose hull the epsilon is of (for the L-infinity epsilon, the points of
    /// the Minkowski sum, however the hull was computed).
    pub points: usize,
    /// Rank of the generator set.
    pub rank: usize,
    /// Whether the hull needed the joggled rebuild.
    pub joggled: bool,
    /// The `rho` (m) of the wrench space.
    pub rho: f64,
}

/// Epsilon of an arbitrary point set in wrench space (the hull of `points`).
///
/// # Errors
/// As [`ConvexHull6::new`].
///
/// ```
/// use grasp_metrics::{EpsilonStatus, epsilon_of_points};
/// use nalgebra::Vector6;
/// // The cube [-1, 1]^6 (64 vertices): inscribed radius 1, worst direction an axis.
/// let pts: Vec<Vector6<f64>> = (0..64u32)
///     .map(|b| Vector6::from_fn(|i, _| if b >> i & 1 == 1 { 1.0 } else { -1.0 }))
///     .collect();
/// let e = epsilon_of_points(&pts, 1.0)?;
/// assert_eq!(e.status, EpsilonStatus::ForceClosure);
/// assert!((e.epsilon - 1.0).abs() < 1e-14);
/// assert!((e.worst_direction.unwrap().amax() - 1.0).abs() < 1e-14);
/// # Ok::<(), grasp_metrics::MetricError>(())
/// ```
pub fn epsilon_of_points(points: &[Vector6<f64>], rho: f64) -> Result<Epsilon, MetricError> {
    let hull = ConvexHull6::new(points)?;
    Ok(epsilon_from(points, hull.summary(), rho))
}

/// The epsilon of `points` from a summary of their hull, however it was computed.
fn epsilon_from(points: &[Vector6<f64>], hull: HullSummary, rho: f64) -> Epsilon {
    let rank = rank6(points);
    let scale = points.iter().fold(0.0f64, |m, p| m.max(p.norm()));
    let signed_distance = hull.signed_distance;
    let status = if rank < 6 {
        EpsilonStatus::Degenerate
    } else if signed_distance > 10.0 * COPLANAR_TOLERANCE * scale {
        EpsilonStatus::ForceClosure
    } else {
        EpsilonStatus::NotForceClosure
    };
    Epsilon {
        status,
        epsilon: if status == EpsilonStatus::ForceClosure {
            signed_distance
        } else {
            0.0
        },
        signed_distance,
        worst_direction: hull.worst_direction,
        facets: hull.facets,
        vertices: hull.vertices,
        points: points.len(),
        rank,
        joggled: hull.joggled,
        rho,
    }
}

/// The exact Ferrari-Canny epsilon (L1 version): the radius of the largest origin-centred ball
/// inside the convex hull of the soft-finger wrench generators. Since every generator has unit
/// normal force, it is the largest disturbance (in every direction) the grasp resists with a
/// total normal force of 1 N.
///
/// # Errors
/// As [`ConvexHull6::new`].
pub fn epsilon_l1(grasp: &ContactGrasp) -> Result<Epsilon, MetricError> {
    let gens = grasp.wrench_generators()?;
    epsilon_of_points(&gens, grasp.rho())
}

/// The L-infinity epsilon: the same ball for the hull of the Minkowski sum of the per-contact
/// generator sets, each contact pushing with a normal force of at most 1 N.
///
/// Each contact's set includes the origin (a contact may push with zero force), i.e. the hull
/// is `conv(sum_i ({0} u W_i))`, which contains the L1 hull, so `epsilon_inf >= epsilon_1`.
/// [`epsilon_linf_with`]`(grasp, false)` gives the literal sum `conv(sum_i W_i)` (every contact
/// pushing with exactly 1 N), which is degenerate for every antipodal two-finger grasp: both
/// normal forces are fixed, so the net force along the contact line is always 0.
///
/// For two contacts the hull is computed on their Cayley polytope `conv(A x {0} u B x {1})` in
/// R^7, whose facets meeting both ends are the sum's facets lifted: the same epsilon and worst
/// direction (tested against the sum's own hull) from 34 points instead of 289 and about a
/// tenth of the simplices. More contacts take the hull of the sum itself.
///
/// # Errors
/// As [`epsilon_linf_with`].
pub fn epsilon_linf(grasp: &ContactGrasp) -> Result<Epsilon, MetricError> {
    epsilon_linf_with(grasp, true)
}

/// The L-infinity epsilon with or without the origin in each contact's set (see
/// [`epsilon_linf`]).
///
/// # Errors
/// [`MetricError::TooManyPoints`] when the sum has more than [`MAX_MINKOWSKI_POINTS`] points
/// (`(2k + 1)^n` for n soft contacts with the origin), plus those of [`ConvexHull6::new`].
pub fn epsilon_linf_with(
    grasp: &ContactGrasp,
    include_origin: bool,
) -> Result<Epsilon, MetricError> {
    let map = grasp.grasp_map()?;
    let gens = generator_columns(&map);
    let ncont = grasp.contacts().len();
    let per = gens.len() / ncont;
    let set = per + usize::from(include_origin);
    let points = (0..ncont).try_fold(1usize, |acc, _| acc.checked_mul(set));
    match points {
        Some(p) if p <= MAX_MINKOWSKI_POINTS => {}
        _ => {
            return Err(MetricError::TooManyPoints {
                points: points.unwrap_or(usize::MAX),
                limit: MAX_MINKOWSKI_POINTS,
            });
        }
    }
    let sets: Vec<Vec<Vector6<f64>>> = gens
        .chunks_exact(per)
        .map(|chunk| {
            let mut members = chunk.to_vec();
            if include_origin {
                members.push(Vector6::zeros());
            }
            members
        })
        .collect();
    let mut sums = vec![Vector6::zeros()];
    for members in &sets {
        sums = sums
            .iter()
            .flat_map(|s| members.iter().map(move |g| s + g))
            .collect();
    }
    match sets.as_slice() {
        [a, b] => Ok(epsilon_from(&sums, pair_hull(a, b)?, grasp.rho())),
        _ => epsilon_of_points(&sums, grasp.rho()),
    }
}
