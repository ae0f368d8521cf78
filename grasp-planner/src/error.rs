//! Why a planning run could not start: a typed error per kind of bad input.

use friction_cone::ModelError;
use gripper_collision::GripperCollisionError;
use mesh_sampling::{QueryError, SampleError};

/// A configuration the planner refuses, or an input the crates below it refuse. Messages name
/// the [`crate::PlanConfig`] field (or the [`crate::Reach`] option) and what was expected;
/// a command line maps fields to its own flags (see [`PlanError::field`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A configuration field is out of its range.
    #[error("{field} must be {expected}, got {got}")]
    Invalid {
        /// The [`crate::PlanConfig`] field (or `reach.<option>`).
        field: &'static str,
        /// What it must be, with units.
        expected: &'static str,
        /// The value given.
        got: String,
    },
    /// `min_width..max_width` is not inside the gripper's opening range.
    #[error(
        "width bounds [{min_width}, {max_width}] m exceed the gripper's opening range [{opening_min}, {opening_max}] m"
    )]
    WidthsOutsideGripper {
        /// Smallest contact distance asked for (m).
        min_width: f64,
        /// Largest contact distance asked for (m).
        max_width: f64,
        /// The gripper's smallest opening (m).
        opening_min: f64,
        /// The gripper's largest opening (m).
        opening_max: f64,
    },
    /// `min_width < max_width`, both finite and `>= 0`, does not hold.
    #[error(
        "width bounds must be finite with 0 <= min_width < max_width, got [{min_width}, {max_width}] m"
    )]
    InvalidWidths {
        /// Smallest contact distance (m).
        min_width: f64,
        /// Largest contact distance (m).
        max_width: f64,
    },
    /// No gripper could be built for the width bounds.
    #[error("no gripper for widths [{min_width}, {max_width}] m: {source}")]
    Gripper {
        /// Smallest contact distance (m).
        min_width: f64,
        /// Largest contact distance (m).
        max_width: f64,
        /// What gripper-collision refused.
        source: GripperCollisionError,
    },
    /// The contact model (`mu`, `facets`, `gamma`) is invalid.
    #[error("contact model (mu, facets, gamma): {0}")]
    ContactModel(#[source] ModelError),
    /// The wrench space's characteristic length is invalid.
    #[error("rho: {0}")]
    WrenchSpace(#[source] ModelError),
    /// The metric refused its parameters (for example a gravity load of mass <= 0).
    #[error("metric {metric}: {message}")]
    Metric {
        /// The metric's name.
        metric: &'static str,
        /// What it refused.
        message: String,
    },
    /// The vertex sampler refused the sample count.
    #[error("samples {samples}: {source}")]
    Samples {
        /// `PlanConfig::samples`.
        samples: usize,
        /// mesh-sampling's reason.
        source: SampleError,
    },
    /// The candidate sampler refused its settings.
    #[error("candidate sampling: {0}")]
    Candidates(#[source] SampleError),
    /// The mesh could not be turned into collision geometry.
    #[error("collision geometry: {0}")]
    CollisionGeometry(#[source] GripperCollisionError),
    /// The table plane of the swept check was refused.
    #[error("table: {0}")]
    Table(#[source] GripperCollisionError),
    /// The orientations (roll angles about the grasp axis) were refused by the collision checks.
    #[error("orientations: {0}")]
    Orientations(#[source] GripperCollisionError),
    /// A given contact point could not be projected onto the mesh (it is not finite).
    #[error("contact {contact}: {source}")]
    Projection {
        /// Which contact of the pair (0 or 1).
        contact: usize,
        /// mesh-sampling's reason.
        source: QueryError,
    },
    /// [`crate::Placement::Rest`] found no resting pose (the mesh's centre of mass is outside
    /// its vertices' hull, as for an open or inside-out scan).
    #[error("placement rest: {0}")]
    Rest(#[source] QueryError),
    /// A jaw's closing ray was refused by the mesh query (the grasp pose is not finite).
    #[error("closing jaw {jaw}: {source}")]
    JawRay {
        /// Which jaw (0 at G's -y, 1 at +y).
        jaw: usize,
        /// mesh-sampling's reason.
        source: QueryError,
    },
}

impl PlanError {
    /// The configuration field the error is about, when it is about one field (for mapping
    /// onto a command line's flag names).
    pub fn field(&self) -> Option<&'static str> {
        match self {
            PlanError::Invalid { field, .. } => Some(field),
            PlanError::Samples { .. } => Some("samples"),
            PlanError::Orientations(_) => Some("orientations"),
            PlanError::WrenchSpace(_) => Some("rho"),
            PlanError::Rest(_) => Some("placement"),
            _ => None,
        }
    }
}
