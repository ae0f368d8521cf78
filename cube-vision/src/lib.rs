//! Locate a coloured cube resting on a table from one calibrated camera image, in world
//! coordinates.
//!
//! Two pipelines share one entry point, [`locate`]:
//!
//! * [`Method::Contour`] (the default, and the correct one): OpenCV-exact HSV gating for a named
//!   colour (red wraps around hue 0) or an automatic saturation threshold, connected components
//!   with border and area rejection found on a strided pass and refined in the blob's bounding
//!   box, the blob's outer contour, its convex polygon (4 to 6 vertices), identification of the
//!   top face by labelling vertices as top or bottom corners and intersecting their undistorted
//!   rays with the planes `z = table + size` and `z = table`, a known-size fit of
//!   `(x, y, yaw)`, refined against the sub-pixel silhouette.
//! * [`Method::Course`]: the course's recipe, faithfully (saturation threshold loop done in one
//!   union-find pass, [`canny`], [`corners::good_features_to_track`], sub-pixel refinement, 4
//!   corners back-projected to the top-face plane), kept as the baseline it is measured against.
//!
//! Frames: W is the world (z up, the table is the plane `z_W = table_z`), C the camera in
//! OpenCV's convention (x right, y down, z forward). Units are metres and radians.
//!
//! ```
//! use cube_vision::render::{self, ViewSpec};
//! use cube_vision::{locate, ColorTarget, LocateConfig};
//!
//! // A synthetic view with known ground truth: a red 50 mm cube, camera tilted 20 degrees.
//! let scene = render::random_scene(&ViewSpec { tilt_deg: 20.0, ..ViewSpec::default() }, 1);
//! let image = render::render(&scene);
//! let config = LocateConfig { color: ColorTarget::Red, ..LocateConfig::default() };
//! let est = locate(&image, &scene.camera, &config).unwrap();
//!
//! let truth = scene.solids[0].p_WCentre;
//! assert!((est.p_WCube.xy() - truth.xy()).norm() < 0.003); // within 3 mm
//! assert!((est.edge_length_m - 0.05).abs() < 0.003); // consistent with the known size
//! ```

pub mod camera;
pub mod canny;
mod components;
pub mod contour;
pub mod corners;
pub mod course;
mod error;
mod fit;
pub mod hsv;
mod locate;
pub mod overlay;
pub mod render;
pub mod segment;

pub use camera::{Camera, CameraError, CameraFile, CameraInfo, Distortion, Intrinsics};
pub use error::LocateError;
pub use fit::wrap_quarter_turn;
pub use locate::{CubeEstimate, LocateConfig, LocateDebug, Method, locate, locate_with_debug};
pub use segment::ColorTarget;
