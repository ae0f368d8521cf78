//! Gravity resistance: the course's QP score and a physical load margin (an LP).

use clarabel::solver::SupportedConeT;
use nalgebra::{Rotation3, Unit, Vector3, Vector6};
use wrench_qp::Outcome;

use crate::error::MetricError;
use crate::grasp::ContactGrasp;
use crate::lp::solve_lp;

/// Baxter's electric gripper: default per-contact normal force limit (N).
pub const DEFAULT_F_MAX: f64 = 30.0;

/// The load to hold: object mass, gravitational acceleration and the direction of gravity in
/// the object frame O.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    mass: f64,
    g: f64,
    down_O: Unit<Vector3<f64>>,
}

impl Default for Gravity {
    /// The course's values: 0.25 kg, 9.81 m/s^2, gravity along `-z` of O (a world-aligned
    /// object frame).
    fn default() -> Self {
        Self {
            mass: 0.25,
            g: 9.81,
            down_O: -Vector3::z_axis(),
        }
    }
}

impl Gravity {
    /// A load of `mass` (kg, > 0) under `g` (m/s^2, > 0), gravity along `-z` of O.
    ///
    /// # Errors
    /// [`MetricError::InvalidMass`] or [`MetricError::InvalidGravity`].
    pub fn new(mass: f64, g: f64) -> Result<Self, MetricError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(MetricError::InvalidMass { mass });
        }
        if !(g.is_finite() && g > 0.0) {
            return Err(MetricError::InvalidGravity { g });
        }
        Ok(Self {
            mass,
            g,
            down_O: -Vector3::z_axis(),
        })
    }

    /// The same load for an object whose orientation in the world is `R_WO`: gravity (world
    /// `-z`) expressed in O is `R_WO^T (-z)`.
    pub fn with_orientation(mut self, R_WO: &Rotation3<f64>) -> Self {
        self.down_O = Unit::new_normalize(R_WO.inverse_transform_vector(&-Vector3::z()));
        self
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Gravitational acceleration (m/s^2).
    pub fn g(&self) -> f64 {
        self.g
    }

    /// Direction of gravity in O.
    pub fn down_O(&self) -> Unit<Vector3<f64>> {
        self.down_O
    }

    /// The wrench the contacts must apply, `[-m g down_O; 0]` (no torque: gravity acts at the
    /// centre of mass). For the default this is `[0, 0, m g, 0, 0, 0]`.
    pub fn wrench(&self) -> Vector6<f64> {
        let f = -self.down_O.into_inner() * (self.mass * self.g);
        Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
    }
}

/// The course's gravity resistance score.
#[derive(Debug, Clone, PartialEq)]
pub struct GravityResistance {
    /// `1 / (1 + J)`, 0 if infeasible.
    pub quality: f64,
    /// `J = |alpha|^2` of the minimum-norm solution, `None` if infeasible.
    pub cost: Option<f64>,
    /// Each contact's normal force (N) in that solution (empty if infeasible).
    pub normal_forces: Vec<f64>,
    /// The `rho` of the wrench space (m); the score does not depend on it (no torque).
    pub rho: f64,
}

/// Gravity resistance as the course did: solve the QP for `W = [0, 0, m g, 0, 0, 0]` (in the
/// world-aligned object frame), cost `J = |alpha|^2`, quality `1 / (1 + J)`, 0 if infeasible.
///
/// # Errors
/// [`MetricError::Qp`] if the solver fails.
pub fn gravity_resistance(
    grasp: &ContactGrasp,
    gravity: &Gravity,
) -> Result<GravityResistance, MetricError> {
    let problem = grasp.problem()?;
    Ok(match problem.solve(&gravity.wrench())? {
        Outcome::Solved(s) => GravityResistance {
            quality: 1.0 / (1.0 + s.objective),
            cost: Some(s.objective),
            normal_forces: s.normal_forces,
            rho: grasp.rho(),
        },
        Outcome::Infeasible(_) => GravityResistance {
            quality: 0.0,
            cost: None,
            normal_forces: Vec::new(),
            rho: grasp.rho(),
        },
    })
}

/// A physical gravity margin.
#[derive(Debug, Clone, PartialEq)]
pub struct GravityMargin {
    /// The largest `k` such that `k W` is feasible with every normal force `<= f_max`
    /// (`k >= 1`: the grasp holds the object; 0: it cannot hold any load of this direction).
    pub factor: f64,
    /// `k m g` (N): the heaviest weight the grasp can hold within the force limit.
    pub max_load: f64,
    /// Normal forces (N) at the optimum.
    pub normal_forces: Vec<f64>,
    /// The force limit used (N).
    pub f_max: f64,
    /// The `rho` of the wrench space (m); the margin does not depend on it.
    pub rho: f64,
}

/// The gravity margin LP: `max k` s.t. `G alpha = k W`, the pyramid and torsion constraints,
/// and each contact's normal force `<= f_max` (N; Baxter's gripper: [`DEFAULT_F_MAX`]).
///
/// # Errors
/// [`MetricError::InvalidForceLimit`] for `f_max <= 0`; [`MetricError::Numerical`] if Clarabel
/// fails.
pub fn gravity_margin(
    grasp: &ContactGrasp,
    gravity: &Gravity,
    f_max: f64,
) -> Result<GravityMargin, MetricError> {
    if !(f_max.is_finite() && f_max > 0.0) {
        return Err(MetricError::InvalidForceLimit { f_max });
    }
    let problem = grasp.problem()?;
    let map = problem.grasp();
    let g = map.matrix();
    let (c, _) = problem.constraints();
    let m = g.ncols();
    let nc = c.nrows();
    let ncont = map.contacts().len();
    let per = map.model().columns_per_contact();
    let nf = map.model().force_generators_per_contact();
    let w = gravity.wrench();
    let nv = m + 1;
    let nrows = 6 + nc + ncont + 1;
    let mut a = vec![0.0; nrows * nv];
    let mut b = vec![0.0; nrows];
    for r in 0..6 {
        for j in 0..m {
            a[r * nv + j] = g[(r, j)];
        }
        a[r * nv + m] = -w[r];
    }
    for r in 0..nc {
        for j in 0..m {
            a[(6 + r) * nv + j] = -c[(r, j)];
        }
    }
    for i in 0..ncont {
        let row = 6 + nc + i;
        for j in 0..nf {
            a[row * nv + i * per + j] = 1.0;
        }
        b[row] = f_max;
    }
    a[(nrows - 1) * nv + m] = -1.0;
    let mut q = vec![0.0; nv];
    q[m] = -1.0;
    let cones = [
        SupportedConeT::ZeroConeT(6),
        SupportedConeT::NonnegativeConeT(nc + ncont + 1),
    ];
    let x = solve_lp(&q, &a, &b, &cones)?;
    // Interior-point solutions are accurate to ~1e-9: a factor that small is no margin.
    let factor = if x[m] <= 1e-8 { 0.0 } else { x[m] };
    let normal_forces = (0..ncont).map(|i| map.normal_force(&x[..m], i)).collect();
    Ok(GravityMargin {
        factor,
        max_load: factor * gravity.mass() * gravity.g(),
        normal_forces,
        f_max,
        rho: grasp.rho(),
    })
}
