//! Typed errors for gripper parameters, object meshes, grasps and check settings.

use thiserror::Error;

/// Something given to this crate is not a valid gripper, mesh, grasp or check setting.
///
/// Every message says what was wrong and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GripperCollisionError {
    /// A length that must be strictly positive is zero, negative or not finite.
    #[error("{name} must be finite and > 0 m, got {value}")]
    NonPositiveLength {
        /// Which parameter.
        name: &'static str,
        /// The offending value (m).
        value: f64,
    },
    /// A length that must be non-negative is negative or not finite.
    #[error("{name} must be finite and >= 0 m, got {value}")]
    NegativeLength {
        /// Which parameter.
        name: &'static str,
        /// The offending value (m).
        value: f64,
    },
    /// The opening range is not `0 <= w_min < w_max`.
    #[error("opening range must satisfy 0 <= w_min < w_max (m), got [{w_min}, {w_max}]")]
    InvalidOpening {
        /// Smallest opening (m).
        w_min: f64,
        /// Largest opening (m).
        w_max: f64,
    },
    /// The opening range is wider than the fingers can travel.
    #[error(
        "opening range w_max - w_min = {range} m must not exceed the stroke {stroke} m (the fingers cannot travel further)"
    )]
    OpeningExceedsStroke {
        /// `w_max - w_min` (m).
        range: f64,
        /// The stroke (m).
        stroke: f64,
    },
    /// The pad clearance is not in `[0, finger_thickness / 2)`.
    #[error(
        "pad clearance must be finite, >= 0 and < half the finger thickness ({limit} m), got {value}"
    )]
    InvalidPadClearance {
        /// The offending clearance (m).
        value: f64,
        /// Half the finger thickness (m).
        limit: f64,
    },
    /// A scale factor is not in `(0, 1]`.
    #[error("scale factor must be finite and in (0, 1], got {value}")]
    InvalidScale {
        /// The offending factor.
        value: f64,
    },
    /// The mesh has no triangles.
    #[error("object mesh must have at least one triangle, got none")]
    EmptyMesh,
    /// A mesh vertex has a NaN or infinite coordinate.
    #[error("object mesh vertex {index} must be finite, got {p:?}")]
    NonFiniteVertex {
        /// Index of the vertex.
        index: usize,
        /// Its coordinates (m, frame O).
        p: [f64; 3],
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {vertex}, but the mesh has only {count} vertices"
    )]
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
        /// The number of vertices.
        count: usize,
    },
    /// parry3d rejected the mesh (for example, every triangle is degenerate).
    #[error("object mesh could not be built: {reason}")]
    InvalidMesh {
        /// parry3d's explanation.
        reason: String,
    },
    /// A grasp contact has a NaN or infinite coordinate.
    #[error("grasp contact {index} must be finite, got {p:?}")]
    NonFiniteContact {
        /// 1 or 2.
        index: usize,
        /// Its coordinates (m, frame O).
        p: [f64; 3],
    },
    /// The two grasp contacts (nearly) coincide, so there is no closing axis.
    #[error(
        "grasp contacts must be at least 1e-9 m apart to define a closing axis, got {distance} m"
    )]
    CoincidentContacts {
        /// Their distance (m).
        distance: f64,
    },
    /// The up direction is zero or not finite.
    #[error("up direction must be a finite, non-zero vector, got {v:?}")]
    InvalidUp {
        /// The offending vector (frame O).
        v: [f64; 3],
    },
    /// The table height is not finite.
    #[error("table height must be finite, got {value}")]
    NonFiniteTableHeight {
        /// The offending height (m).
        value: f64,
    },
    /// The number of roll angles about the grasp axis (orientations) is zero.
    #[error("orientations must be >= 1, got 0")]
    ZeroOrientations,
}
