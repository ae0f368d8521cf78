//! Why [`crate::locate`] found no cube.

use crate::camera::CameraError;

/// Why the cube could not be located. Every variant says what was found and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LocateError {
    /// The inputs are inconsistent or out of range (image size differs from the camera's, cube
    /// size not positive, table height not finite, ...).
    #[error("bad input: {0}")]
    BadInput(String),
    /// No pixel group passes the colour gate with an area inside the limits.
    #[error("no cube blob found: {0}")]
    NoBlob(String),
    /// Several blobs could be the cube; the caller must narrow the colour or the view.
    #[error(
        "{count} candidate blobs (areas {areas_px:?} px), expected exactly one: choose the cube colour or move the arm so only one cube is in view"
    )]
    SeveralBlobs {
        /// How many candidates passed the gates.
        count: usize,
        /// Their areas in pixels, largest first.
        areas_px: Vec<usize>,
    },
    /// The only candidate touches the image border, so its outline is incomplete.
    #[error(
        "the cube blob (bounding box {bbox:?}) touches the image border: move the arm so the whole cube is in view and retry"
    )]
    CutByBorder {
        /// Inclusive bounding box `(x0, y0, x1, y1)` of the blob, pixels.
        bbox: (u32, u32, u32, u32),
    },
    /// Fewer corners than the method needs were found: move the arm and retry.
    #[error("found {found} corners, expected at least {needed}: move the arm and retry")]
    TooFewCorners {
        /// Corners found.
        found: usize,
        /// Corners required.
        needed: usize,
    },
    /// The geometry does not determine the cube: a corner's ray is parallel to the table (or
    /// meets it behind the camera), or the fit failed to converge to a cube in front of the camera.
    #[error("degenerate geometry: {0}")]
    DegenerateGeometry(String),
    /// A camera query failed.
    #[error(transparent)]
    Camera(#[from] CameraError),
}
