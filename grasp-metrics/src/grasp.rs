//! The grasp every metric evaluates: contacts, contact model and wrench space.

use friction_cone::{Contact, ContactModel, GraspMap, Surface, WrenchSpace};
use nalgebra::{Isometry3, Point3, Vector3, Vector6};
use wrench_qp::Problem;

use crate::error::MetricError;

/// Contacts closer than this (m) are rejected as coincident.
pub const COINCIDENT_TOLERANCE: f64 = 1e-9;

/// A grasp to score: validated contacts with their friction model and wrench space; see
/// `gripper_collision::ContactPair` for the bare finger-contact pair the gripper checks use.
///
/// Contacts in frame O, their friction model and the wrench space `w = [f; (p - c) x f / rho]`.
///
/// Building one checks what the metrics need beyond [`Contact`]'s own checks: at least one
/// contact, and no two contacts within [`COINCIDENT_TOLERANCE`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactGrasp {
    contacts: Vec<Contact>,
    model: ContactModel,
    space: WrenchSpace,
}

impl ContactGrasp {
    /// A grasp from validated contacts.
    ///
    /// # Errors
    /// [`MetricError::NoContacts`] or [`MetricError::CoincidentContacts`].
    pub fn new(
        contacts: &[Contact],
        model: ContactModel,
        space: WrenchSpace,
    ) -> Result<Self, MetricError> {
        if contacts.is_empty() {
            return Err(MetricError::NoContacts);
        }
        for (i, a) in contacts.iter().enumerate() {
            for (j, b) in contacts.iter().enumerate().skip(i + 1) {
                let d = (a.position() - b.position()).norm();
                if d <= COINCIDENT_TOLERANCE {
                    return Err(MetricError::CoincidentContacts {
                        first: i,
                        second: j,
                        distance: d,
                    });
                }
            }
        }
        Ok(Self {
            contacts: contacts.to_vec(),
            model,
            space,
        })
    }

    /// A grasp from raw points and *inward* normals (frame O), as a planner produces them.
    ///
    /// # Errors
    /// [`MetricError::Contact`] for a NaN point or a zero, NaN or non-unit normal
    /// (`| |n| - 1 | > 1e-6`), plus the errors of [`ContactGrasp::new`].
    ///
    /// ```
    /// use friction_cone::{ContactModel, WrenchSpace};
    /// use grasp_metrics::{ContactGrasp, MetricError};
    /// use nalgebra::{Point3, Vector3};
    /// let model = ContactModel::new(0.5, 8, 0.1)?;
    /// let space = WrenchSpace::new(Point3::origin(), 0.02)?;
    /// let bad = [(Point3::new(0.02, 0.0, 0.0), Vector3::new(-2.0, 0.0, 0.0))];
    /// assert!(matches!(ContactGrasp::from_points(&bad, model, space), Err(MetricError::Contact { index: 0, .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_points(
        points: &[(Point3<f64>, Vector3<f64>)],
        model: ContactModel,
        space: WrenchSpace,
    ) -> Result<Self, MetricError> {
        let contacts = points
            .iter()
            .enumerate()
            .map(|(index, (p, n))| {
                Contact::new(*p, *n).map_err(|source| MetricError::Contact { index, source })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(&contacts, model, space)
    }

    /// A grasp whose characteristic length is GraspIt's default: `rho` = the largest distance
    /// from the centre of mass `p_OC` to the surface.
    ///
    /// # Errors
    /// [`MetricError::Model`] if that distance is not positive and finite, plus the errors of
    /// [`ContactGrasp::new`].
    pub fn with_surface_rho(
        contacts: &[Contact],
        model: ContactModel,
        p_OC: Point3<f64>,
        surface: &dyn Surface,
    ) -> Result<Self, MetricError> {
        let space = WrenchSpace::new(p_OC, surface.max_distance_from(&p_OC))?;
        Self::new(contacts, model, space)
    }

    /// The contacts (frame O).
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The contact model.
    pub fn model(&self) -> ContactModel {
        self.model
    }

    /// The wrench space (centre of mass and `rho`).
    pub fn space(&self) -> WrenchSpace {
        self.space
    }

    /// The characteristic length `rho` (m) every wrench of this grasp uses.
    pub fn rho(&self) -> f64 {
        self.space.rho()
    }

    /// The same grasp with other contacts (same model and wrench space).
    ///
    /// # Errors
    /// As [`ContactGrasp::new`].
    pub fn with_contacts(&self, contacts: &[Contact]) -> Result<Self, MetricError> {
        Self::new(contacts, self.model, self.space)
    }

    /// The grasp moved rigidly by `X_AO`: contacts (tangents carried) and centre of mass move,
    /// `rho` stays. Every metric of this crate is invariant under such a motion.
    ///
    /// # Errors
    /// [`MetricError::Model`] if `X_AO` is not finite (the moved centre would not be).
    pub fn transformed(&self, X_AO: &Isometry3<f64>) -> Result<Self, MetricError> {
        let space = WrenchSpace::new(X_AO * self.space.centre(), self.space.rho())?;
        Ok(Self {
            contacts: self.contacts.iter().map(|c| c.transformed(X_AO)).collect(),
            model: self.model,
            space,
        })
    }

    /// The 6 x m grasp map.
    ///
    /// # Errors
    /// Never for a valid grasp; [`MetricError::Model`] is kept for API stability.
    pub fn grasp_map(&self) -> Result<GraspMap, MetricError> {
        Ok(GraspMap::new(&self.contacts, self.model, self.space)?)
    }

    /// The prepared contact-force QP of this grasp.
    ///
    /// # Errors
    /// [`MetricError::Qp`] if the grasp map is not finite.
    pub fn problem(&self) -> Result<Problem, MetricError> {
        Ok(Problem::new(self.grasp_map()?)?)
    }

    /// The soft-finger wrench generators `[f_j; ((p - c) x f_j + s gamma n) / rho]`,
    /// `s = +-1` (one per edge when `gamma = 0`), contact-major.
    ///
    /// # Errors
    /// As [`ContactGrasp::grasp_map`].
    pub fn wrench_generators(&self) -> Result<Vec<Vector6<f64>>, MetricError> {
        Ok(generator_columns(&self.grasp_map()?))
    }
}

pub(crate) fn generator_columns(g: &GraspMap) -> Vec<Vector6<f64>> {
    let m = g.wrench_generators();
    m.column_iter()
        .map(|c| Vector6::from_iterator(c.iter().copied()))
        .collect()
}
