//! Force closure three ways, and the minimum friction coefficient of a two-contact grasp.

use clarabel::solver::SupportedConeT;
use friction_cone::Contact;
use nalgebra::{DMatrix, Vector6};

use crate::error::MetricError;
use crate::grasp::{COINCIDENT_TOLERANCE, ContactGrasp, generator_columns};
use crate::lp::solve_lp;

/// Singular values below this fraction of the largest count as zero in rank tests.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// LP margins `n t*` (see [`SpanTest::margin`]) at or below this are not strictly positive.
pub const SPAN_LP_TOLERANCE: f64 = 1e-7;

/// The result of Nguyen's two-contact line test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineTest {
    /// Whether the segment between the contacts lies strictly inside both friction cones.
    pub closure: bool,
    /// Angle (rad) between each contact's inward normal and the line towards the other contact.
    pub angles: [f64; 2],
    /// The friction cone's half-angle `atan(mu)` (rad).
    pub half_angle: f64,
    /// `atan(mu) - max(angles)` (rad): positive exactly when `closure`.
    pub margin: f64,
}

/// Angles between each inward normal and the line to the other contact.
fn line_angles(a: &Contact, b: &Contact) -> Result<[f64; 2], MetricError> {
    let d = b.position() - a.position();
    let len = d.norm();
    if len <= COINCIDENT_TOLERANCE {
        return Err(MetricError::CoincidentContacts {
            first: 0,
            second: 1,
            distance: len,
        });
    }
    let d = d / len;
    let angle =
        |n: &nalgebra::Vector3<f64>, u: &nalgebra::Vector3<f64>| n.cross(u).norm().atan2(n.dot(u));
    Ok([angle(&a.normal(), &d), angle(&b.normal(), &-d)])
}

/// Force closure test (a), Nguyen's line test for two contacts with friction `mu`: the segment
/// between the contacts lies strictly inside both (circular) friction cones. Torsion and the
/// pyramid are ignored: this is the classical test for two soft fingers.
///
/// # Errors
/// [`MetricError::CoincidentContacts`] if the contacts are within 1e-9 m;
/// [`MetricError::Model`] for a negative or non-finite `mu`.
///
/// ```
/// use friction_cone::Contact;
/// use grasp_metrics::line_test_contacts;
/// use nalgebra::{Point3, Vector3};
/// let a = Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?;
/// let b = Contact::new(Point3::new(-0.02, 0.01, 0.0), Vector3::x())?; // 0.01 m off-axis
/// // The line leans atan(0.01 / 0.04) = 14.04 degrees from each normal.
/// assert!(line_test_contacts(&a, &b, 0.3)?.closure); // cone half-angle 16.7 degrees
/// assert!(!line_test_contacts(&a, &b, 0.2)?.closure); // 11.3 degrees
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn line_test_contacts(a: &Contact, b: &Contact, mu: f64) -> Result<LineTest, MetricError> {
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(friction_cone::ModelError::InvalidMu { mu }.into());
    }
    let angles = line_angles(a, b)?;
    let half_angle = mu.atan();
    let margin = half_angle - angles[0].max(angles[1]);
    Ok(LineTest {
        closure: margin > 0.0,
        angles,
        half_angle,
        margin,
    })
}

/// [`line_test_contacts`] for a two-contact grasp, with the model's `mu`.
///
/// # Errors
/// [`MetricError::NeedsTwoContacts`] unless the grasp has exactly two contacts.
pub fn force_closure_line(grasp: &ContactGrasp) -> Result<LineTest, MetricError> {
    let [a, b] = two(grasp)?;
    line_test_contacts(a, b, grasp.model().mu())
}

fn two(grasp: &ContactGrasp) -> Result<&[Contact; 2], MetricError> {
    grasp
        .contacts()
        .try_into()
        .map_err(|_| MetricError::NeedsTwoContacts {
            got: grasp.contacts().len(),
        })
}

/// The smallest friction coefficient for which the line test holds, in closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinFriction {
    /// `tan(max(angles))`; `f64::INFINITY` when a normal points away from the other contact
    /// (angle >= 90 degrees), so no friction suffices. The line test passes iff `mu > mu_min`.
    pub mu_min: f64,
    /// Angle (rad) between each inward normal and the line to the other contact.
    pub angles: [f64; 2],
}

/// Minimum friction coefficient for two-contact force closure (line test): `tan` of the larger
/// angle between a normal and the contact line. A continuous score: lower is better.
///
/// # Errors
/// [`MetricError::NeedsTwoContacts`].
///
/// ```
/// use friction_cone::{Contact, ContactModel, WrenchSpace};
/// use grasp_metrics::{ContactGrasp, min_friction};
/// use nalgebra::{Point3, Vector3};
/// let contacts = [
///     Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?,
///     Contact::new(Point3::new(-0.02, 0.01, 0.0), Vector3::x())?,
/// ];
/// let grasp = ContactGrasp::new(&contacts, ContactModel::new(0.5, 8, 0.1)?, WrenchSpace::new(Point3::origin(), 0.03)?)?;
/// assert!((min_friction(&grasp)?.mu_min - 0.25).abs() < 1e-12); // 0.01 m / 0.04 m
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn min_friction(grasp: &ContactGrasp) -> Result<MinFriction, MetricError> {
    let [a, b] = two(grasp)?;
    min_friction_contacts(a, b)
}

/// [`min_friction`] for two contacts.
///
/// # Errors
/// [`MetricError::CoincidentContacts`] if they are within 1e-9 m.
pub fn min_friction_contacts(a: &Contact, b: &Contact) -> Result<MinFriction, MetricError> {
    let angles = line_angles(a, b)?;
    let worst = angles[0].max(angles[1]);
    let mu_min = if worst >= std::f64::consts::FRAC_PI_2 {
        f64::INFINITY
    } else {
        worst.tan()
    };
    Ok(MinFriction { mu_min, angles })
}

/// How force closure test (b) certifies that the origin is strictly inside the generators'
/// convex cone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpanCertificate {
    /// wrench-qp's dedicated QP: `W = -sum_k w_k` is reachable (`sum_k (1 + mu_k) w_k = 0`
    /// with `mu >= 0`). Fast (a few microseconds).
    #[default]
    Qp,
    /// The LP `max t` s.t. `sum_k l_k w_k = 0`, `sum_k l_k = 1`, `l_k >= t` (Clarabel); its
    /// optimum is a margin. About 100 times slower.
    Lp,
}

/// The result of force closure test (b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanTest {
    /// Rank 6 and a strictly positive zero combination of the generators exists.
    pub closure: bool,
    /// Rank of the 6 x m' generator matrix.
    pub rank: usize,
    /// How strictly positive the zero combination is: `n min_k l_k / sum_k l_k` in `[0, 1]`
    /// (`n` generators; 1 for a perfectly balanced combination). The LP certificate maximises it;
    /// the QP one gives a lower bound `n / (n + sum mu)`. 0 when there is none.
    pub margin: f64,
}

/// Force closure test (b): the soft-finger wrench generators positively span R^6 (rank 6 and a
/// certificate that the origin is strictly inside their convex cone). Works for any number of
/// contacts; equivalent to the exact epsilon being positive.
///
/// # Errors
/// [`MetricError::Qp`] or [`MetricError::Numerical`] if a solver fails.
pub fn force_closure_span(
    grasp: &ContactGrasp,
    certificate: SpanCertificate,
) -> Result<SpanTest, MetricError> {
    let map = grasp.grasp_map()?;
    let gens = generator_columns(&map);
    let rank = rank6(&gens);
    let none = SpanTest {
        closure: false,
        rank,
        margin: 0.0,
    };
    if rank < 6 {
        return Ok(none);
    }
    let n = gens.len();
    match certificate {
        SpanCertificate::Qp => {
            let problem = wrench_qp::Problem::new(map)?;
            let target: Vector6<f64> = -gens.iter().sum::<Vector6<f64>>();
            Ok(match problem.solve(&target)? {
                wrench_qp::Outcome::Solved(s) => {
                    let total: f64 = s.normal_forces.iter().sum();
                    SpanTest {
                        closure: true,
                        rank,
                        margin: n as f64 / (n as f64 + total),
                    }
                }
                wrench_qp::Outcome::Infeasible(_) => none,
            })
        }
        SpanCertificate::Lp => {
            // Variables (l_1..l_n, t); minimise -t.
            let nv = n + 1;
            let mut q = vec![0.0; nv];
            q[n] = -1.0;
            let nrows = 7 + n;
            let mut a = vec![0.0; nrows * nv];
            let mut b = vec![0.0; nrows];
            for (k, g) in gens.iter().enumerate() {
                for r in 0..6 {
                    a[r * nv + k] = g[r];
                }
                a[6 * nv + k] = 1.0;
                // s = l_k - t >= 0.
                a[(7 + k) * nv + k] = -1.0;
                a[(7 + k) * nv + n] = 1.0;
            }
            b[6] = 1.0;
            let cones = [
                SupportedConeT::ZeroConeT(7),
                SupportedConeT::NonnegativeConeT(n),
            ];
            let x = solve_lp(&q, &a, &b, &cones)?;
            let margin = (n as f64 * x[n]).max(0.0);
            Ok(SpanTest {
                closure: margin > SPAN_LP_TOLERANCE,
                rank,
                margin,
            })
        }
    }
}

/// Rank of a set of 6-vectors (singular values above [`RANK_TOLERANCE`] times the largest).
pub(crate) fn rank6(gens: &[Vector6<f64>]) -> usize {
    if gens.is_empty() {
        return 0;
    }
    let m = DMatrix::from_fn(6, gens.len(), |r, c| gens[c][r]);
    let sv = m.svd(false, false).singular_values;
    let smax = sv.max();
    if smax == 0.0 {
        return 0;
    }
    sv.iter().filter(|&&s| s > RANK_TOLERANCE * smax).count()
}

/// The result of force closure test (c), the course's method.
#[derive(Debug, Clone, PartialEq)]
pub struct QpClosure {
    /// Whether the QP is feasible for every `+-e_i`.
    pub closure: bool,
    /// The unit wrenches `+-e_i` the grasp cannot produce, as `(i, sign)` with `i` in `0..6`.
    pub infeasible: Vec<(usize, f64)>,
}

/// Force closure test (c), as the course did: wrench-qp's QP is feasible for each of the twelve
/// wrenches `+-e_i`, `i = 1..6`. In exact arithmetic this is equivalent to (b): a convex cone
/// containing every `+-e_i` is all of R^6.
///
/// # Errors
/// [`MetricError::Qp`] if the solver fails.
pub fn force_closure_qp(grasp: &ContactGrasp) -> Result<QpClosure, MetricError> {
    let problem = grasp.problem()?;
    let mut ws = wrench_qp::Workspace::new(&problem);
    let mut infeasible = Vec::new();
    for i in 0..6 {
        for sign in [1.0, -1.0] {
            let mut w = Vector6::zeros();
            w[i] = sign;
            if !problem.solve_with(&w, &mut ws)?.is_feasible() {
                infeasible.push((i, sign));
            }
        }
    }
    Ok(QpClosure {
        closure: infeasible.is_empty(),
        infeasible,
    })
}
