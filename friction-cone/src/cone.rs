//! Friction cone models: the linearised pyramid and the exact circular cone.

use nalgebra::{Matrix3, Vector3};

use crate::contact::Contact;
use crate::error::ModelError;

/// Whether the pyramid's edges lie on the true cone or its facets touch it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PyramidFit {
    /// Edges on the true cone (`|f_t| = mu f_n` at every edge); the pyramid lies inside the
    /// cone, so any force it allows is physically valid (conservative).
    #[default]
    Inscribed,
    /// Facets tangent to the true cone: edges use `mu / cos(pi / k)`; the pyramid contains
    /// the cone (optimistic).
    Circumscribed,
}

/// A Coulomb point contact with optional soft-finger torsion, linearised as a k-facet pyramid.
///
/// Edge `j` (in the contact frame C, `j = 0..k-1`, `th_j = 2 pi j / k`) is
/// `f_j = n + mu_e (cos th_j t1 + sin th_j t2)` with `mu_e = mu` (inscribed) or
/// `mu / cos(pi / k)` (circumscribed). Edges are *not* normalised: each has normal component
/// 1, so the sum of a contact's edge coefficients is its normal force (N).
///
/// Soft-finger torsion: a signed torque `tau` (N m) about the normal with
/// `|tau| <= gamma * f_n`, `gamma` in metres. This is equivalent to replacing each force
/// generator `w_j` by the two wrench generators `w_j +- gamma [0; n]`: a nonnegative
/// combination of those has normal force `sum(b+ + b-)` and torsion `gamma sum(b+ - b-)`,
/// and every `(f_n, tau)` with `|tau| <= gamma f_n` is reached that way.
///
/// With the `serde` feature, deserialising validates like [`ContactModel::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "ContactModelFields")
)]
pub struct ContactModel {
    mu: f64,
    facets: usize,
    gamma: f64,
    fit: PyramidFit,
    normal_generator: bool,
}

/// The serialised form of [`ContactModel`], validated on the way in.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct ContactModelFields {
    mu: f64,
    facets: usize,
    gamma: f64,
    fit: PyramidFit,
    normal_generator: bool,
}

#[cfg(feature = "serde")]
impl TryFrom<ContactModelFields> for ContactModel {
    type Error = ModelError;

    fn try_from(f: ContactModelFields) -> Result<Self, ModelError> {
        Ok(Self::new(f.mu, f.facets, f.gamma)?
            .with_fit(f.fit)
            .with_normal_generator(f.normal_generator))
    }
}

impl ContactModel {
    /// Default number of pyramid facets.
    pub const DEFAULT_FACETS: usize = 8;

    /// A model with friction `mu >= 0`, `k >= 3` facets and torsion coefficient `gamma >= 0` (m);
    /// inscribed pyramid, no extra normal generator.
    ///
    /// # Errors
    /// [`ModelError`] for `mu < 0`, `k < 3`, `gamma < 0` or non-finite values.
    ///
    /// ```
    /// use friction_cone::ContactModel;
    /// let m = ContactModel::new(0.5, 8, 0.1)?;
    /// assert_eq!(m.columns_per_contact(), 9); // 8 edges + torsion
    /// assert!(ContactModel::new(0.5, 2, 0.1).is_err());
    /// # Ok::<(), friction_cone::ModelError>(())
    /// ```
    pub fn new(mu: f64, facets: usize, gamma: f64) -> Result<Self, ModelError> {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(ModelError::InvalidMu { mu });
        }
        if facets < 3 {
            return Err(ModelError::TooFewFacets { k: facets });
        }
        if !(gamma.is_finite() && gamma >= 0.0) {
            return Err(ModelError::InvalidGamma { gamma });
        }
        Ok(Self {
            mu,
            facets,
            gamma,
            fit: PyramidFit::Inscribed,
            normal_generator: false,
        })
    }

    /// The same model with the given pyramid fit.
    pub fn with_fit(mut self, fit: PyramidFit) -> Self {
        self.fit = fit;
        self
    }

    /// The same model with (or without) an extra generator along the normal, as the course
    /// model appends it. Its coefficient adds to the contact's normal force.
    pub fn with_normal_generator(mut self, on: bool) -> Self {
        self.normal_generator = on;
        self
    }

    /// Friction coefficient `mu` of the true cone.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// Number of pyramid facets `k`.
    pub fn facets(&self) -> usize {
        self.facets
    }

    /// Torsion coefficient `gamma` (m).
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Inscribed or circumscribed pyramid.
    pub fn fit(&self) -> PyramidFit {
        self.fit
    }

    /// Whether an extra generator along the normal is included.
    pub fn has_normal_generator(&self) -> bool {
        self.normal_generator
    }

    /// Whether a torsion variable exists (`gamma > 0`).
    pub fn has_torsion(&self) -> bool {
        self.gamma > 0.0
    }

    /// The tangential coefficient the edges use: `mu` or `mu / cos(pi / k)`.
    pub fn edge_mu(&self) -> f64 {
        match self.fit {
            PyramidFit::Inscribed => self.mu,
            PyramidFit::Circumscribed => {
                self.mu / (std::f64::consts::PI / self.facets as f64).cos()
            }
        }
    }

    /// Number of force generators per contact: `k` edges plus the optional normal.
    pub fn force_generators_per_contact(&self) -> usize {
        self.facets + usize::from(self.normal_generator)
    }

    /// Grasp-map columns per contact: force generators plus one torsion column if `gamma > 0`.
    pub fn columns_per_contact(&self) -> usize {
        self.force_generators_per_contact() + usize::from(self.has_torsion())
    }

    /// Edge `j` in the contact frame C: `(mu_e cos th_j, mu_e sin th_j, 1)`.
    pub fn edge_C(&self, j: usize) -> Vector3<f64> {
        let th = std::f64::consts::TAU * j as f64 / self.facets as f64;
        let m = self.edge_mu();
        Vector3::new(m * th.cos(), m * th.sin(), 1.0)
    }

    /// The contact's force generators in O: the `k` edges, then the normal if enabled.
    ///
    /// Edge `j` is [`ContactModel::edge_C`] rotated by the contact frame, so edge 0 leans
    /// along the contact's `t1`.
    pub fn force_generators_O(&self, contact: &Contact) -> impl Iterator<Item = Vector3<f64>> + '_ {
        let frame = contact.frame();
        let n = contact.normal().into_inner();
        (0..self.facets)
            .map(move |j| frame.to_object(&self.edge_C(j)))
            .chain(self.normal_generator.then_some(n))
    }

    /// The true (circular) cone this pyramid approximates.
    pub fn circular(&self) -> CircularCone {
        CircularCone {
            mu: self.mu,
            gamma: self.gamma,
        }
    }
}

/// The exact Coulomb cone `|f_t| <= mu f_n` with soft-finger torsion `|tau| <= gamma f_n`,
/// for solvers that handle second-order cones.
///
/// In conic form: with a contact-frame force `f_C = (f_t1, f_t2, f_n)`,
/// `soc_map() * f_C = (mu f_n, f_t1, f_t2)` must lie in the standard second-order cone
/// `{(t, x) : |x| <= t}`; torsion adds the two linear inequalities `gamma f_n -+ tau >= 0`.
///
/// With the `serde` feature, deserialising validates like [`CircularCone::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "CircularConeFields")
)]
pub struct CircularCone {
    mu: f64,
    gamma: f64,
}

/// The serialised form of [`CircularCone`], validated on the way in.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct CircularConeFields {
    mu: f64,
    gamma: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<CircularConeFields> for CircularCone {
    type Error = ModelError;

    fn try_from(f: CircularConeFields) -> Result<Self, ModelError> {
        Self::new(f.mu, f.gamma)
    }
}

impl CircularCone {
    /// A circular cone with friction `mu >= 0` and torsion coefficient `gamma >= 0` (m).
    ///
    /// # Errors
    /// [`ModelError`] for negative or non-finite parameters.
    ///
    /// ```
    /// use friction_cone::CircularCone;
    /// use nalgebra::Vector3;
    /// let cone = CircularCone::new(0.5, 0.1)?;
    /// let f_C = Vector3::new(0.3, 0.4, 2.0); // |f_t| = 0.5 N, f_n = 2 N
    /// assert!((cone.margin(&f_C) - 0.5).abs() < 1e-15); // 0.5 * 2 N - 0.5 N
    /// assert!(cone.contains(&f_C, 0.2, 0.0)); // |tau| = gamma f_n = 0.2 N m
    /// assert!(!cone.contains(&f_C, 0.25, 0.0));
    /// assert_eq!(cone.soc_map() * f_C, Vector3::new(1.0, 0.3, 0.4));
    /// # Ok::<(), friction_cone::ModelError>(())
    /// ```
    pub fn new(mu: f64, gamma: f64) -> Result<Self, ModelError> {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(ModelError::InvalidMu { mu });
        }
        if !(gamma.is_finite() && gamma >= 0.0) {
            return Err(ModelError::InvalidGamma { gamma });
        }
        Ok(Self { mu, gamma })
    }

    /// Friction coefficient `mu`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// Torsion coefficient `gamma` (m).
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The linear map from a contact-frame force to the second-order-cone vector
    /// `(mu f_n, f_t1, f_t2)`.
    pub fn soc_map(&self) -> Matrix3<f64> {
        Matrix3::new(0.0, 0.0, self.mu, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    }

    /// Signed friction margin `mu f_n - |f_t|` (N) of a contact-frame force; `>= 0` inside.
    pub fn margin(&self, f_C: &Vector3<f64>) -> f64 {
        self.mu * f_C.z - f_C.xy().norm()
    }

    /// Whether `(f_C, tau)` satisfies both the friction and the torsion limits, with slack
    /// `tol` (N) for rounding.
    pub fn contains(&self, f_C: &Vector3<f64>, tau: f64, tol: f64) -> bool {
        f_C.z >= -tol && self.margin(f_C) >= -tol && self.gamma * f_C.z - tau.abs() >= -tol
    }
}
