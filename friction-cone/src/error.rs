//! Typed errors for contacts, cone models and wrench spaces.

use thiserror::Error;

/// A contact could not be built from the given point and normal.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ContactError {
    /// The contact point has a NaN or infinite coordinate.
    #[error("contact point must be finite, got {p:?}")]
    NonFinitePoint {
        /// The offending point (m, frame O).
        p: [f64; 3],
    },
    /// The normal has a NaN or infinite component.
    #[error("contact normal must be finite, got {n:?}")]
    NonFiniteNormal {
        /// The offending normal.
        n: [f64; 3],
    },
    /// The normal is the zero vector.
    #[error("contact normal must be a unit vector, got the zero vector")]
    ZeroNormal,
    /// The normal's length is not 1 within [`crate::UNIT_NORMAL_TOLERANCE`].
    #[error("contact normal must be a unit vector (|n| = 1 +- 1e-6), got |n| = {norm}")]
    NonUnitNormal {
        /// The normal's length.
        norm: f64,
    },
    /// An explicit tangent is not finite or is parallel to the normal.
    #[error("contact tangent must be finite and not parallel to the normal, got {t1:?}")]
    DegenerateTangent {
        /// The offending tangent.
        t1: [f64; 3],
    },
}

/// A friction-cone model or wrench space has an invalid parameter.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The friction coefficient is negative or not finite.
    #[error("friction coefficient mu must be finite and >= 0, got {mu}")]
    InvalidMu {
        /// The offending coefficient.
        mu: f64,
    },
    /// Fewer than three pyramid facets.
    #[error("a friction pyramid needs k >= 3 facets, got k = {k}")]
    TooFewFacets {
        /// The offending facet count.
        k: usize,
    },
    /// The torsion coefficient is negative or not finite.
    #[error("torsion coefficient gamma must be finite and >= 0 (m), got {gamma}")]
    InvalidGamma {
        /// The offending coefficient (m).
        gamma: f64,
    },
    /// The characteristic length is not strictly positive and finite.
    #[error("characteristic length rho must be finite and > 0 (m), got {rho}")]
    InvalidRho {
        /// The offending length (m).
        rho: f64,
    },
    /// The torque reference point (centre of mass) is not finite.
    #[error("centre of mass must be finite, got {c:?}")]
    NonFiniteCentre {
        /// The offending point (m, frame O).
        c: [f64; 3],
    },
    /// A grasp map was requested for no contacts.
    #[error("a grasp needs at least one contact, got none")]
    NoContacts,
}
