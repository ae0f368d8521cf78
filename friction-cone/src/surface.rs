//! The surface query that grasp metrics need from a mesh, defined here so that mesh crates
//! implement it and metric crates use it without depending on each other.

use nalgebra::{Point3, Unit, Vector3};
use thiserror::Error;

use crate::contact::Contact;
use crate::error::ContactError;

/// A point on an object's surface with its *outward* unit normal, both in the object frame O.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SurfacePoint {
    /// The point on the surface (m, frame O).
    pub p_OS: Point3<f64>,
    /// The outward unit normal there, in O.
    pub n_out_O: Unit<Vector3<f64>>,
}

impl SurfacePoint {
    /// The contact a finger pressing here makes (normal flipped to point inward).
    ///
    /// # Errors
    /// [`ContactError`] if the point is not finite.
    pub fn to_contact(&self) -> Result<Contact, ContactError> {
        Contact::from_outward(self.p_OS, self.n_out_O.into_inner())
    }
}

/// Why a surface could not answer a query.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SurfaceError {
    /// The query point has a NaN or infinite coordinate.
    #[error("query point must be finite, got {p:?}")]
    NonFiniteQuery {
        /// The offending point (m, frame O).
        p: [f64; 3],
    },
    /// The query point is farther from the surface than the surface agrees to project from.
    #[error("query point is {distance} m from the surface, beyond the {limit} m projection limit")]
    TooFar {
        /// Distance to the surface (m).
        distance: f64,
        /// The surface's projection limit (m).
        limit: f64,
    },
    /// The surface has no faces to project onto.
    #[error("surface is empty: nothing to project onto")]
    Empty,
}

/// A surface that can project a point onto itself and report the outward normal there.
///
/// Implemented by mesh crates; used by metrics that perturb contacts (robust force closure)
/// and need the contacts back on the surface with fresh normals.
pub trait Surface {
    /// The closest surface point to `p_OQ` (m, frame O) and the outward normal there.
    ///
    /// # Errors
    /// [`SurfaceError`] when the query is not finite or the surface cannot project it.
    fn project(&self, p_OQ: &Point3<f64>) -> Result<SurfacePoint, SurfaceError>;

    /// The largest distance (m) from `p_OC` to any point of the surface; GraspIt's default
    /// characteristic length `rho` when `p_OC` is the centre of mass.
    fn max_distance_from(&self, p_OC: &Point3<f64>) -> f64;
}

/// An analytic sphere: the simplest exact [`Surface`], for examples and tests of code that
/// takes any surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    p_OC: Point3<f64>,
    radius: f64,
}

impl Sphere {
    /// A sphere of `radius` (m, > 0) centred at `p_OC` (frame O); `None` if either is invalid.
    pub fn new(p_OC: Point3<f64>, radius: f64) -> Option<Self> {
        (radius.is_finite() && radius > 0.0 && p_OC.iter().all(|v| v.is_finite()))
            .then_some(Self { p_OC, radius })
    }

    /// The centre (m, frame O).
    pub fn centre(&self) -> Point3<f64> {
        self.p_OC
    }

    /// The radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl Surface for Sphere {
    fn project(&self, p_OQ: &Point3<f64>) -> Result<SurfacePoint, SurfaceError> {
        if !p_OQ.iter().all(|v| v.is_finite()) {
            return Err(SurfaceError::NonFiniteQuery { p: (*p_OQ).into() });
        }
        let d = p_OQ - self.p_OC;
        // The centre is equidistant from every point; pick +z so the answer is deterministic.
        let n = Unit::try_new(d, 1e-300).unwrap_or(Vector3::z_axis());
        Ok(SurfacePoint {
            p_OS: self.p_OC + n.into_inner() * self.radius,
            n_out_O: n,
        })
    }

    fn max_distance_from(&self, p_OC: &Point3<f64>) -> f64 {
        (p_OC - self.p_OC).norm() + self.radius
    }
}
