//! Wrenches about a reference point and the grasp map.

use nalgebra::{DMatrix, Point3, Vector3, Vector6};

use crate::cone::ContactModel;
use crate::contact::Contact;
use crate::error::ModelError;

/// Where torques are taken and how they are scaled: `w = [f; (p - c) x f / rho]`.
///
/// `c` is the torque reference point (the object's centre of mass) in O and `rho` (m) a
/// characteristic length that makes wrench space dimensionless when it is not 1. Both are
/// explicit: nothing here picks or changes them behind the caller's back.
///
/// With the `serde` feature, deserialising validates like [`WrenchSpace::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "WrenchSpaceFields")
)]
pub struct WrenchSpace {
    p_OC: Point3<f64>,
    rho: f64,
}

/// The serialised form of [`WrenchSpace`], validated on the way in.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct WrenchSpaceFields {
    p_OC: Point3<f64>,
    rho: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<WrenchSpaceFields> for WrenchSpace {
    type Error = ModelError;

    fn try_from(f: WrenchSpaceFields) -> Result<Self, ModelError> {
        Self::new(f.p_OC, f.rho)
    }
}

impl WrenchSpace {
    /// Torques about `p_OC` (m, frame O), divided by `rho` (m, > 0).
    ///
    /// # Errors
    /// [`ModelError::NonFiniteCentre`] or [`ModelError::InvalidRho`].
    ///
    /// ```
    /// use friction_cone::WrenchSpace;
    /// use nalgebra::{Point3, Vector3};
    /// let ws = WrenchSpace::new(Point3::origin(), 0.05)?;
    /// let w = ws.wrench(&Vector3::new(0.0, 0.0, 1.0), &Point3::new(0.05, 0.0, 0.0));
    /// assert!((w[4] + 1.0).abs() < 1e-15); // (0.05 x 1 N) / 0.05 m about -y
    /// # Ok::<(), friction_cone::ModelError>(())
    /// ```
    pub fn new(p_OC: Point3<f64>, rho: f64) -> Result<Self, ModelError> {
        if !p_OC.iter().all(|v| v.is_finite()) {
            return Err(ModelError::NonFiniteCentre { c: p_OC.into() });
        }
        if !(rho.is_finite() && rho > 0.0) {
            return Err(ModelError::InvalidRho { rho });
        }
        Ok(Self { p_OC, rho })
    }

    /// Torques about `p_OC` in N m, unscaled (`rho = 1 m`).
    ///
    /// # Errors
    /// [`ModelError::NonFiniteCentre`].
    pub fn unscaled(p_OC: Point3<f64>) -> Result<Self, ModelError> {
        Self::new(p_OC, 1.0)
    }

    /// The torque reference point (centre of mass), m, frame O.
    pub fn centre(&self) -> Point3<f64> {
        self.p_OC
    }

    /// The characteristic length `rho` (m).
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The wrench `[f; (p - c) x f / rho]` of force `f_O` (N) applied at `p_OP`, in O.
    pub fn wrench(&self, f_O: &Vector3<f64>, p_OP: &Point3<f64>) -> Vector6<f64> {
        let tau = (p_OP - self.p_OC).cross(f_O) / self.rho;
        Vector6::new(f_O.x, f_O.y, f_O.z, tau.x, tau.y, tau.z)
    }

    /// The wrench `[0; tau n / rho]` of a pure torque `tau` (N m) about the unit axis `n_O`.
    pub fn torque_wrench(&self, n_O: &Vector3<f64>, tau: f64) -> Vector6<f64> {
        let t = n_O * (tau / self.rho);
        Vector6::new(0.0, 0.0, 0.0, t.x, t.y, t.z)
    }
}

/// Which quantity a grasp-map column stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// Pyramid edge `j` of the contact (`0..k`).
    Edge(usize),
    /// The optional generator along the normal.
    Normal,
    /// The torsion variable (a torque about the normal, N m).
    Torsion,
}

/// The grasp map `G` (6 x m): `G alpha` is the net wrench of coefficients `alpha` on the object.
///
/// # Column layout
/// Contact-major: contact `i` owns columns `i * c .. (i + 1) * c` with
/// `c = model.columns_per_contact()`; within a contact, edges `0..k-1`, then the normal
/// generator if enabled, then the torsion column `[0; n / rho]` if `gamma > 0`.
/// Edge and normal coefficients are forces (N), nonnegative; the torsion coefficient is a
/// signed torque (N m) bounded by `gamma` times the contact's normal force.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspMap {
    matrix: DMatrix<f64>,
    contacts: Vec<Contact>,
    model: ContactModel,
    space: WrenchSpace,
}

impl GraspMap {
    /// Builds `G` for `contacts` under `model`, with wrenches in `space`.
    ///
    /// # Errors
    /// [`ModelError::NoContacts`] for an empty contact set.
    ///
    /// ```
    /// use friction_cone::{Contact, ContactModel, GraspMap, WrenchSpace};
    /// use nalgebra::{Point3, Vector3};
    /// let contacts = [
    ///     Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?,
    ///     Contact::new(Point3::new(-0.02, 0.0, 0.0), Vector3::x())?,
    /// ];
    /// let model = ContactModel::new(0.5, 8, 0.1)?;
    /// let g = GraspMap::new(&contacts, model, WrenchSpace::unscaled(Point3::origin())?)?;
    /// assert_eq!(g.matrix().shape(), (6, 18));
    /// assert_eq!(g.column_index(1, friction_cone::Column::Torsion), Some(17));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        contacts: &[Contact],
        model: ContactModel,
        space: WrenchSpace,
    ) -> Result<Self, ModelError> {
        if contacts.is_empty() {
            return Err(ModelError::NoContacts);
        }
        let per = model.columns_per_contact();
        let mut matrix = DMatrix::zeros(6, per * contacts.len());
        for (i, c) in contacts.iter().enumerate() {
            let p = c.position();
            for (j, f) in model.force_generators_O(c).enumerate() {
                matrix
                    .column_mut(i * per + j)
                    .copy_from(&space.wrench(&f, &p));
            }
            if model.has_torsion() {
                matrix
                    .column_mut(i * per + per - 1)
                    .copy_from(&space.torque_wrench(&c.normal(), 1.0));
            }
        }
        Ok(Self {
            matrix,
            contacts: contacts.to_vec(),
            model,
            space,
        })
    }

    /// The 6 x m matrix.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// The contacts, in column order.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The contact model every contact uses.
    pub fn model(&self) -> &ContactModel {
        &self.model
    }

    /// The wrench space (torque reference point and `rho`).
    pub fn space(&self) -> &WrenchSpace {
        &self.space
    }

    /// Number of columns `m`.
    pub fn ncols(&self) -> usize {
        self.matrix.ncols()
    }

    /// The column of a contact's quantity, or `None` if the model has no such column.
    pub fn column_index(&self, contact: usize, column: Column) -> Option<usize> {
        if contact >= self.contacts.len() {
            return None;
        }
        let per = self.model.columns_per_contact();
        let base = contact * per;
        match column {
            Column::Edge(j) if j < self.model.facets() => Some(base + j),
            Column::Normal if self.model.has_normal_generator() => Some(base + self.model.facets()),
            Column::Torsion if self.model.has_torsion() => Some(base + per - 1),
            _ => None,
        }
    }

    /// What column `col` stands for, as `(contact, Column)`.
    pub fn column_kind(&self, col: usize) -> Option<(usize, Column)> {
        if col >= self.ncols() {
            return None;
        }
        let per = self.model.columns_per_contact();
        let (i, j) = (col / per, col % per);
        let kind = if j < self.model.facets() {
            Column::Edge(j)
        } else if self.model.has_normal_generator() && j == self.model.facets() {
            Column::Normal
        } else {
            Column::Torsion
        };
        Some((i, kind))
    }

    /// Contact `i`'s normal force (N): the sum of its edge and normal coefficients in `alpha`.
    ///
    /// # Panics
    /// If `alpha.len() != self.ncols()` or `i >= self.contacts().len()`, like slice indexing.
    pub fn normal_force(&self, alpha: &[f64], i: usize) -> f64 {
        self.contact_coefficients(alpha, i)[..self.model.force_generators_per_contact()]
            .iter()
            .sum()
    }

    /// Contact `i`'s torsion (N m) in `alpha`, 0 without a torsion column.
    ///
    /// # Panics
    /// If `alpha.len() != self.ncols()` or `i >= self.contacts().len()`, like slice indexing.
    pub fn torsion(&self, alpha: &[f64], i: usize) -> f64 {
        let a = self.contact_coefficients(alpha, i);
        if self.model.has_torsion() {
            a[a.len() - 1]
        } else {
            0.0
        }
    }

    /// Contact `i`'s force vector (N) in O for coefficients `alpha`: its edge (and normal)
    /// generators weighted by their coefficients; the torsion coefficient adds no force.
    ///
    /// # Panics
    /// If `alpha.len() != self.ncols()` or `i >= self.contacts().len()`, like slice indexing.
    pub fn contact_force_O(&self, alpha: &[f64], i: usize) -> Vector3<f64> {
        let a = self.contact_coefficients(alpha, i);
        self.model
            .force_generators_O(&self.contacts[i])
            .zip(a)
            .map(|(f, a)| f * *a)
            .sum()
    }

    /// Contact `i`'s slice of `alpha`; a wrong length or contact index is a caller bug, and
    /// reading a neighbour's columns instead would give a plausible but wrong answer.
    fn contact_coefficients<'a>(&self, alpha: &'a [f64], i: usize) -> &'a [f64] {
        assert_eq!(
            alpha.len(),
            self.ncols(),
            "alpha must have one coefficient per grasp-map column"
        );
        assert!(
            i < self.contacts.len(),
            "contact index {i} out of range for {} contacts",
            self.contacts.len()
        );
        let per = self.model.columns_per_contact();
        &alpha[i * per..(i + 1) * per]
    }

    /// The soft-finger wrench generators (6 x m'): for each force generator `f_j` of each
    /// contact, `[f_j; ((p - c) x f_j + s gamma n) / rho]` for `s = +1, -1` (in that order),
    /// or one column per force generator when `gamma = 0`.
    ///
    /// The conic hull of these columns is exactly the set of wrenches `G alpha` allowed by the
    /// torsion constraint (see [`ContactModel`]).
    pub fn wrench_generators(&self) -> DMatrix<f64> {
        let m = &self.model;
        let signs: &[f64] = if m.has_torsion() {
            &[1.0, -1.0]
        } else {
            &[0.0]
        };
        let ncols = self.contacts.len() * m.force_generators_per_contact() * signs.len();
        let mut out = DMatrix::zeros(6, ncols);
        let mut col = 0;
        for c in &self.contacts {
            let p = c.position();
            for f in m.force_generators_O(c) {
                let w = self.space.wrench(&f, &p);
                for s in signs {
                    let t = self.space.torque_wrench(&c.normal(), s * m.gamma());
                    out.column_mut(col).copy_from(&(w + t));
                    col += 1;
                }
            }
        }
        out
    }
}
