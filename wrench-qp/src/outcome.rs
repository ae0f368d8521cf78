//! What a solve returns: a solution, or a typed proof that none exists.

use nalgebra::{Vector3, Vector6};

/// One inequality of the problem, as reported in a solution's active set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Constraint {
    /// A force-generator coefficient of `contact` is at its bound 0 (`generator` indexes the
    /// contact's edges, then the optional normal generator).
    NonNegative {
        /// Contact index.
        contact: usize,
        /// Generator index within the contact.
        generator: usize,
    },
    /// `tau = +gamma f_n`: the torsion of `contact` is at its upper limit.
    TorsionUpper {
        /// Contact index.
        contact: usize,
    },
    /// `tau = -gamma f_n`: the torsion of `contact` is at its lower limit.
    TorsionLower {
        /// Contact index.
        contact: usize,
    },
    /// `|f_t| = mu f_n`: the force of `contact` is on the circular cone's surface.
    ConeBoundary {
        /// Contact index.
        contact: usize,
    },
}

/// A minimum-norm feasible contact-force solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The decision variables in the grasp map's column layout (pyramid model), or
    /// `[f_t1, f_t2, f_n, tau]` per contact (circular model).
    pub alpha: Vec<f64>,
    /// Each contact's force (N), in the object frame O.
    pub forces_O: Vec<Vector3<f64>>,
    /// Each contact's torsion about its normal (N m); 0 without torsion.
    pub torsions: Vec<f64>,
    /// Each contact's normal force (N).
    pub normal_forces: Vec<f64>,
    /// The objective `|alpha|^2`.
    pub objective: f64,
    /// `|G alpha - W|` (Euclidean, in the problem's wrench units).
    pub residual: f64,
    /// The most negative constraint slack (0 when every constraint holds exactly).
    pub max_violation: f64,
    /// The inequalities that hold with equality at the solution.
    pub active: Vec<Constraint>,
    /// Whether the solver stopped at reduced accuracy (Clarabel's `AlmostSolved`: its
    /// iteration limit or a stall hit before the requested tolerances, but within Clarabel's
    /// looser "reduced" ones). `residual` and `max_violation` say how far off it is. The
    /// dedicated solver is exact to rounding and always reports `false`.
    pub reduced_accuracy: bool,
}

/// How infeasibility was proven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Certificate {
    /// `W` has a component outside the column space of `G` (for example a torque about the
    /// contact axis when there is no torsion): no coefficients at all reach it, of any sign.
    /// `residual` is the norm of that component.
    OutsideRange {
        /// Norm of the unreachable component of `W`.
        residual: f64,
    },
    /// A separating wrench direction `y` (unit norm): `y . w >= 0` for every wrench `w` the
    /// contacts can apply within their cones, while `y . W < 0`. It is a Farkas certificate,
    /// and `-y` is a direction of disturbance the grasp cannot resist.
    Farkas {
        /// The separating direction, in the problem's wrench space.
        y: Vector6<f64>,
        /// `y . W` (< 0).
        margin: f64,
    },
}

/// Why no contact forces produce the target wrench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Infeasibility {
    /// The proof.
    pub certificate: Certificate,
    /// Whether the solver only reached reduced accuracy (Clarabel's "almost" statuses).
    pub reduced_accuracy: bool,
}

/// The answer to one solve.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Feasible: the minimum-norm solution.
    Solved(Solution),
    /// Infeasible, with its certificate.
    Infeasible(Infeasibility),
}

impl Outcome {
    /// Whether the target wrench is feasible.
    pub fn is_feasible(&self) -> bool {
        matches!(self, Outcome::Solved(_))
    }

    /// The solution, if feasible.
    pub fn solution(&self) -> Option<&Solution> {
        match self {
            Outcome::Solved(s) => Some(s),
            Outcome::Infeasible(_) => None,
        }
    }

    /// The infeasibility proof, if infeasible.
    pub fn infeasibility(&self) -> Option<&Infeasibility> {
        match self {
            Outcome::Solved(_) => None,
            Outcome::Infeasible(i) => Some(i),
        }
    }
}
