//! Typed errors for bad input.

use thiserror::Error;

/// What went wrong building an object model, checking a protocol or running trials.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A protocol, object or statistics parameter is out of its range.
    #[error("{name} must be {expected}, got {value}")]
    InvalidParameter {
        /// Parameter name, as in the struct field.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected, with units.
        expected: &'static str,
    },
    /// The grasp frame or width is not finite.
    #[error("grasp {what} must be finite, got a NaN or infinite value")]
    NonFiniteGrasp {
        /// Which part of the grasp (`X_OG` or `width`).
        what: &'static str,
    },
    /// The grasp is wider than the open gripper or narrower than it closes.
    #[error(
        "grasp width must be within the gripper's range [{min}, {max}] m (closed gap to fully open), got {width} m"
    )]
    WidthOutOfRange {
        /// The grasp's contact distance (m).
        width: f64,
        /// Smallest finger gap (m).
        min: f64,
        /// Fully open finger gap (m).
        max: f64,
    },
    /// The mesh does not bound a solid, so it has no volume, mass centre or inertia.
    #[error(
        "the object mesh must be closed (a solid with positive volume) to give it mass, but it has {boundary_edges} boundary edges"
    )]
    OpenMesh {
        /// Boundary edges of the repaired mesh.
        boundary_edges: usize,
    },
    /// The convex hull of the mesh's vertices encloses no volume (a flat or degenerate mesh).
    #[error(
        "the convex hull of the mesh's vertices encloses no volume ({reason}); expected a mesh that spans three dimensions"
    )]
    FlatHull {
        /// Why the hull gives no solid.
        reason: String,
    },
    /// The convex decomposition produced no convex part.
    #[error("the convex decomposition produced no convex part (expected at least one)")]
    EmptyDecomposition,
    /// parry3d-f64 refused the triangle mesh.
    #[error("the triangle mesh collider could not be built: {reason}")]
    BadTriMesh {
        /// parry's reason.
        reason: String,
    },
    /// Two series to correlate have different lengths.
    #[error("scores and rates must have the same length, got {scores} scores and {rates} rates")]
    LengthMismatch {
        /// Number of scores.
        scores: usize,
        /// Number of rates.
        rates: usize,
    },
    /// Too few points for a rank correlation with a confidence interval.
    #[error("a rank correlation with a confidence interval needs at least 4 pairs, got {n}")]
    TooFewPairs {
        /// Pairs given.
        n: usize,
    },
    /// A series to correlate contains NaN or infinity.
    #[error("{what} must all be finite, entry {index} is {value}")]
    NonFiniteValue {
        /// Which series.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Every rank of one series is tied, so the correlation is undefined.
    #[error("{what} are all equal, so their rank correlation is undefined")]
    ConstantSeries {
        /// Which series.
        what: &'static str,
    },
}

pub(crate) fn check_positive(
    name: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}

pub(crate) fn check_non_negative(
    name: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}
