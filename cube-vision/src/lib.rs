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
//!   `(x, y, yaw)`, refined against the sub-pixel silhouette (where the cube covers half a
//!   pixel, by unmixing each edge pixel into the cube's colour and the background's, so that
//!   lit and unlit faces give unbiased edges alike).
//! * [`Method::Course`]: the course's recipe, faithfully (saturation threshold loop done in one
//!   union-find pass, [`canny`], [`corners::good_features_to_track`], sub-pixel refinement, 4
//!   corners back-projected to the top-face plane), kept as the baseline it is measured against.
//!
//! Frames: W is the world (z up, the table is the plane `z_W = table_z`), C the camera in
//! OpenCV's convention (x right, y down, z forward). Units are metres and radians.
//!
//! # Cargo features
//!
//! The default build is the locating API alone: the camera model ([`Camera`], [`CameraInfo`]),
//! [`locate`] and its configuration, errors, and the segmentation, edge and corner stages.
//!
//! * `serde`: `Serialize`/`Deserialize` on the plain camera description types ([`Intrinsics`],
//!   [`Distortion`], [`CameraInfo`]), and the JSON camera-file layout `CameraFile` with
//!   `Camera::from_file_fields` / `Camera::to_file_fields`.
//! * `render`: the synthetic scene renderer, `cube_vision::render`, that this crate's tests,
//!   benchmarks and examples (and the apps demo) draw their images with. It is a test tool, not
//!   part of the locating API.
//!
//! # Example
//!
//! With the `render` feature, on a synthetic view with known ground truth:
//!
//! ```
//! # #[cfg(feature = "render")] {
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
//! # }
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
#[cfg(feature = "render")]
pub mod render;
pub mod segment;

#[cfg(feature = "serde")]
pub use camera::CameraFile;
pub use camera::{Camera, CameraError, CameraInfo, Distortion, Intrinsics};
pub use error::LocateError;
pub use fit::wrap_quarter_turn;
pub use locate::{CubeEstimate, LocateConfig, LocateDebug, Method, locate, locate_with_debug};
pub use segment::ColorTarget;
