//! Point contacts and their local frames.

use nalgebra::{Matrix3, Point3, Rotation3, Unit, Vector3};

use crate::error::ContactError;

/// How far `|n|` may be from 1 before a normal is rejected as non-unit.
///
/// Normals that pass are renormalised exactly, so downstream code can rely on `|n| = 1`
/// to machine precision.
pub const UNIT_NORMAL_TOLERANCE: f64 = 1e-6;

/// Below this `1 + n_z` the tangent rule uses its fixed basis for `n = -z` (see [`ContactFrame`]).
const SOUTH_POLE_EPS: f64 = 1e-12;

/// A point contact on an object: position and unit *inward* normal, both in the object frame O.
///
/// Inward means the normal points into the object, i.e. along the direction a finger pushes.
/// Mesh queries usually give outward normals: use [`Contact::from_outward`] for those.
///
/// With the `serde` feature, deserialising goes through [`Contact::with_tangent`], so a stored
/// contact with a bad normal or tangent is an error, not a broken value.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "ContactFields")
)]
pub struct Contact {
    p_OP: Point3<f64>,
    n_O: Unit<Vector3<f64>>,
    t1_O: Unit<Vector3<f64>>,
}

impl Contact {
    /// A contact at `p_OP` (m, frame O) with inward unit normal `n_O`.
    ///
    /// The tangent basis follows the documented rule of [`ContactFrame::from_normal`].
    ///
    /// # Errors
    /// [`ContactError`] if the point or normal is not finite, the normal is zero, or
    /// `| |n| - 1 | > UNIT_NORMAL_TOLERANCE`.
    ///
    /// ```
    /// use friction_cone::Contact;
    /// use nalgebra::{Point3, Vector3};
    /// let c = Contact::new(Point3::new(0.02, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0))?;
    /// assert_eq!(c.normal().x, -1.0);
    /// assert!(Contact::new(Point3::origin(), Vector3::new(2.0, 0.0, 0.0)).is_err());
    /// # Ok::<(), friction_cone::ContactError>(())
    /// ```
    pub fn new(p_OP: Point3<f64>, n_O: Vector3<f64>) -> Result<Self, ContactError> {
        let n_O = check_unit(n_O)?;
        check_point(&p_OP)?;
        let frame = ContactFrame::from_normal(n_O);
        Ok(Self {
            p_OP,
            n_O,
            t1_O: frame.t1(),
        })
    }

    /// A contact from an *outward* surface normal (as meshes report them); stores `-n_out_O`.
    ///
    /// # Errors
    /// As [`Contact::new`].
    pub fn from_outward(p_OP: Point3<f64>, n_out_O: Vector3<f64>) -> Result<Self, ContactError> {
        Self::new(p_OP, -n_out_O)
    }

    /// A contact whose first tangent is given explicitly instead of by the default rule.
    ///
    /// `t1_O` is projected onto the plane normal to `n_O` and normalised; it fixes the
    /// pyramid's rotation about the normal. Carrying the tangent along is what makes a
    /// rigidly moved grasp have exactly the rotated grasp map.
    ///
    /// # Errors
    /// As [`Contact::new`], plus [`ContactError::DegenerateTangent`] when `t1_O` is not
    /// finite or is (nearly) parallel to the normal.
    pub fn with_tangent(
        p_OP: Point3<f64>,
        n_O: Vector3<f64>,
        t1_O: Vector3<f64>,
    ) -> Result<Self, ContactError> {
        let n_O = check_unit(n_O)?;
        check_point(&p_OP)?;
        let t = t1_O - n_O.into_inner() * n_O.dot(&t1_O);
        let norm = t.norm();
        if !norm.is_finite() || norm < 1e-9 * t1_O.norm().max(f64::MIN_POSITIVE) || norm == 0.0 {
            return Err(ContactError::DegenerateTangent { t1: t1_O.into() });
        }
        Ok(Self {
            p_OP,
            n_O,
            t1_O: Unit::new_unchecked(t / norm),
        })
    }

    /// Position of the contact point P in the object frame O (m).
    pub fn position(&self) -> Point3<f64> {
        self.p_OP
    }

    /// Inward unit normal, expressed in O.
    pub fn normal(&self) -> Unit<Vector3<f64>> {
        self.n_O
    }

    /// The contact frame C: `z = n`, `x = t1`, `y = t2 = n x t1`.
    pub fn frame(&self) -> ContactFrame {
        ContactFrame::from_normal_tangent(self.n_O, self.t1_O)
    }

    /// This contact moved by a rigid motion `X_AO` (re-expressed in frame A), tangent carried along.
    ///
    /// The result has position `X_AO * p`, normal `R_AO n` and tangent `R_AO t1`. Carrying `t1`
    /// (instead of re-deriving it from the new normal with the default rule) is what makes the
    /// moved grasp map exactly `blockdiag(R_AO, R_AO) G` when the wrench space's centre moves too.
    ///
    /// ```
    /// use friction_cone::Contact;
    /// use nalgebra::{Isometry3, Point3, Vector3};
    /// let c = Contact::new(Point3::new(0.02, 0.0, 0.0), -Vector3::x())?;
    /// let X_AO = Isometry3::new(Vector3::new(0.0, 0.0, 0.1), Vector3::z() * std::f64::consts::FRAC_PI_2);
    /// let moved = c.transformed(&X_AO);
    /// assert!((moved.position() - Point3::new(0.0, 0.02, 0.1)).norm() < 1e-15);
    /// assert!((moved.normal().into_inner() + Vector3::y()).norm() < 1e-15);
    /// assert!((moved.frame().t1().into_inner() - X_AO.rotation * c.frame().t1().into_inner()).norm() < 1e-15);
    /// # Ok::<(), friction_cone::ContactError>(())
    /// ```
    pub fn transformed(&self, X_AO: &nalgebra::Isometry3<f64>) -> Self {
        Self {
            p_OP: X_AO * self.p_OP,
            n_O: X_AO.rotation * self.n_O,
            t1_O: X_AO.rotation * self.t1_O,
        }
    }
}

/// The serialised form of [`Contact`], validated on the way in.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct ContactFields {
    p_OP: Point3<f64>,
    n_O: Vector3<f64>,
    t1_O: Vector3<f64>,
}

#[cfg(feature = "serde")]
impl TryFrom<ContactFields> for Contact {
    type Error = ContactError;

    fn try_from(f: ContactFields) -> Result<Self, ContactError> {
        Self::with_tangent(f.p_OP, f.n_O, f.t1_O)
    }
}

fn check_point(p: &Point3<f64>) -> Result<(), ContactError> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ContactError::NonFinitePoint { p: (*p).into() })
    }
}

fn check_unit(n: Vector3<f64>) -> Result<Unit<Vector3<f64>>, ContactError> {
    if !n.iter().all(|v| v.is_finite()) {
        return Err(ContactError::NonFiniteNormal { n: n.into() });
    }
    let norm = n.norm();
    if norm == 0.0 {
        return Err(ContactError::ZeroNormal);
    }
    if (norm - 1.0).abs() > UNIT_NORMAL_TOLERANCE {
        return Err(ContactError::NonUnitNormal { norm });
    }
    Ok(Unit::new_unchecked(n / norm))
}

/// An orthonormal contact frame C expressed in O: tangents `t1`, `t2` and normal `n`
/// (right-handed: `t1 x t2 = n`).
///
/// # The tangent rule
/// [`ContactFrame::from_normal`] uses Frisvad's branch-free basis (J. Frisvad, "Building an
/// orthonormal basis from a 3D unit vector without normalization", JGT 2012): with
/// `a = 1 / (1 + n_z)` and `b = -n_x n_y a`,
///
/// `t1 = (1 - n_x^2 a, b, -n_x)`, `t2 = (b, 1 - n_y^2 a, -n_y)`.
///
/// It is smooth in `n` everywhere except at `n = -z`, where every continuous tangent field on
/// the sphere must break (hairy-ball theorem); there (`1 + n_z < 1e-12`) the frame is
/// `t1 = (0, -1, 0)`, `t2 = (-1, 0, 0)`. For `n = +z` the frame is the identity. The result is
/// re-orthogonalised so that it is orthonormal to machine precision even near `-z`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactFrame {
    rotation: Rotation3<f64>,
}

impl ContactFrame {
    /// The frame of the documented tangent rule for the unit normal `n_O`.
    ///
    /// ```
    /// use friction_cone::ContactFrame;
    /// use nalgebra::Vector3;
    /// // n = +x: a = 1, so t1 = (0, 0, -1) and t2 = n x t1 = (0, 1, 0).
    /// let f = ContactFrame::from_normal(Vector3::x_axis());
    /// assert!((f.t1().into_inner() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    /// assert!((f.t2().into_inner() - Vector3::y()).norm() < 1e-15);
    /// // n = -z: the fixed basis.
    /// let s = ContactFrame::from_normal(-Vector3::z_axis());
    /// assert_eq!(s.t1().into_inner(), Vector3::new(0.0, -1.0, 0.0));
    /// assert_eq!(s.t2().into_inner(), Vector3::new(-1.0, 0.0, 0.0));
    /// ```
    pub fn from_normal(n_O: Unit<Vector3<f64>>) -> Self {
        let n = n_O.into_inner();
        let t1 = if 1.0 + n.z < SOUTH_POLE_EPS {
            Vector3::new(0.0, -1.0, 0.0)
        } else {
            let a = 1.0 / (1.0 + n.z);
            Vector3::new(1.0 - n.x * n.x * a, -n.x * n.y * a, -n.x)
        };
        let t1 = (t1 - n * n.dot(&t1)).normalize();
        Self::from_normal_tangent(n_O, Unit::new_unchecked(t1))
    }

    /// A frame from a unit normal and a unit tangent orthogonal to it.
    fn from_normal_tangent(n_O: Unit<Vector3<f64>>, t1_O: Unit<Vector3<f64>>) -> Self {
        let t2 = n_O.cross(&t1_O);
        let m = Matrix3::from_columns(&[t1_O.into_inner(), t2, n_O.into_inner()]);
        Self {
            rotation: Rotation3::from_matrix_unchecked(m),
        }
    }

    /// `R_OC`: the rotation whose columns are `t1`, `t2`, `n` (maps C-frame vectors into O).
    pub fn rotation(&self) -> Rotation3<f64> {
        self.rotation
    }

    /// First tangent `t1` (the pyramid's edge 0 leans this way), in O.
    pub fn t1(&self) -> Unit<Vector3<f64>> {
        Unit::new_unchecked(self.rotation.matrix().column(0).into_owned())
    }

    /// Second tangent `t2 = n x t1`, in O.
    pub fn t2(&self) -> Unit<Vector3<f64>> {
        Unit::new_unchecked(self.rotation.matrix().column(1).into_owned())
    }

    /// The normal `n` (frame z axis), in O.
    pub fn normal(&self) -> Unit<Vector3<f64>> {
        Unit::new_unchecked(self.rotation.matrix().column(2).into_owned())
    }

    /// Re-express a contact-frame vector `v_C` in O.
    pub fn to_object(&self, v_C: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v_C
    }

    /// Re-express an object-frame vector `v_O` in C.
    pub fn to_contact(&self, v_O: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse_transform_vector(v_O)
    }
}
