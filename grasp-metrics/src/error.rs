//! Typed errors for grasp metrics.

use friction_cone::{ContactError, ModelError, SurfaceError};
use thiserror::Error;
use wrench_qp::QpError;

/// Why a metric could not be evaluated. A grasp that is *not* in force closure is an answer
/// (a score of 0, a status), never an error.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MetricError {
    /// A contact could not be built (NaN point, zero or non-unit normal).
    #[error("invalid contact {index}: {source}")]
    Contact {
        /// Index of the offending contact.
        index: usize,
        /// What is wrong with it.
        source: ContactError,
    },
    /// An invalid contact model or wrench space (mu < 0, k < 3, gamma < 0, rho <= 0, no contacts).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The contact-force QP could not be built or solved.
    #[error(transparent)]
    Qp(#[from] QpError),
    /// Two contacts are (numerically) at the same point.
    #[error(
        "contacts {first} and {second} coincide ({distance} m apart); contacts must be more than 1e-9 m apart"
    )]
    CoincidentContacts {
        /// First contact index.
        first: usize,
        /// Second contact index.
        second: usize,
        /// Their distance (m).
        distance: f64,
    },
    /// A grasp needs at least one contact.
    #[error("a grasp needs at least one contact, got none")]
    NoContacts,
    /// The two-contact line test was given another number of contacts.
    #[error("the line test needs exactly 2 contacts, got {got}")]
    NeedsTwoContacts {
        /// The number of contacts given.
        got: usize,
    },
    /// The object mass is not positive and finite.
    #[error("object mass must be finite and > 0 kg, got {mass}")]
    InvalidMass {
        /// The offending mass (kg).
        mass: f64,
    },
    /// The gravitational acceleration is not positive and finite.
    #[error("gravitational acceleration must be finite and > 0 m/s^2, got {g}")]
    InvalidGravity {
        /// The offending value (m/s^2).
        g: f64,
    },
    /// The per-contact normal force limit is not positive and finite.
    #[error("normal force limit f_max must be finite and > 0 N, got {f_max}")]
    InvalidForceLimit {
        /// The offending limit (N).
        f_max: f64,
    },
    /// A sampled metric was asked for zero samples.
    #[error("number of samples must be >= 1, got 0")]
    ZeroSamples,
    /// The perturbation standard deviation is negative or not finite.
    #[error("perturbation sigma must be finite and >= 0 m, got {sigma}")]
    InvalidSigma {
        /// The offending standard deviation (m).
        sigma: f64,
    },
    /// An early-stopping threshold outside [0, 1].
    #[error("early-stopping threshold must be in [0, 1], got {threshold}")]
    InvalidThreshold {
        /// The offending threshold.
        threshold: f64,
    },
    /// The surface could not project a (perturbed) contact back onto itself.
    #[error("surface could not project perturbed contact {contact} (sample {sample}): {source}")]
    Projection {
        /// Sample index.
        sample: usize,
        /// Contact index.
        contact: usize,
        /// The surface's reason.
        source: SurfaceError,
    },
    /// A metric that perturbs contacts was evaluated without a surface.
    #[error("metric `{metric}` needs a surface to project perturbed contacts onto, got none")]
    MissingSurface {
        /// The metric's name.
        metric: &'static str,
    },
    /// No metric has this name.
    #[error("unknown metric `{name}`; expected one of {expected}")]
    UnknownMetric {
        /// The name given.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// A point set for the convex hull has a non-finite coordinate.
    #[error("hull point {index} must be finite, got {point:?}")]
    NonFinitePoint {
        /// Index of the offending point.
        index: usize,
        /// The point.
        point: [f64; 6],
    },
    /// The L-infinity hull would need more Minkowski-sum points than the limit.
    #[error("L-infinity hull needs {points} Minkowski-sum points, more than the limit of {limit}")]
    TooManyPoints {
        /// Points the Minkowski sum would have.
        points: usize,
        /// The limit ([`crate::MAX_MINKOWSKI_POINTS`]).
        limit: usize,
    },
    /// A solver or the hull failed numerically.
    #[error("numerical failure: {reason}")]
    Numerical {
        /// What failed.
        reason: String,
    },
}
