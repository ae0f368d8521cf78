//! Errors of the contact-force problem.

use friction_cone::{ContactError, ModelError};
use thiserror::Error;

/// Why a problem could not be built or solved. Infeasibility is *not* an error: it is the
/// [`crate::Outcome::Infeasible`] answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum QpError {
    /// An invalid contact model or wrench space (mu < 0, k < 3, gamma < 0, rho <= 0, no contacts).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// An invalid contact (non-finite point, zero or non-unit normal).
    #[error(transparent)]
    Contact(#[from] ContactError),
    /// A vector has the wrong length.
    #[error("{what} must have length {expected}, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The length the problem needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The target wrench has a NaN or infinite component.
    #[error("target wrench must be finite, got {w:?}")]
    NonFiniteWrench {
        /// The offending wrench.
        w: [f64; 6],
    },
    /// The grasp map itself is not finite (a contact far outside f64 range, for example).
    #[error(
        "grasp map is not finite or too badly scaled to factor; contacts, centre and rho must give finite wrenches"
    )]
    NonFiniteGraspMap,
    /// The solver stopped without an answer it can vouch for.
    #[error("solver failed: {reason}")]
    Numerical {
        /// What the solver reported (for Clarabel, its status).
        reason: String,
    },
}
