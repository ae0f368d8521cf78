//! The parallel-jaw gripper: box fingers, a palm box, the opening range and stroke.

use nalgebra::{Point3, Vector3};

use crate::error::GripperCollisionError;

/// Stroke of Baxter's electric parallel gripper (m): each finger's prismatic joint travels
/// 0.020833 m (`r_finger_joint` / `l_finger_joint` limits of Rethink's
/// `rethink_ee_description` electric gripper, reused in robosuite's Rethink gripper model), so
/// the gap changes by 2 x 0.020833 = 0.041667 m, the "about 41.7 mm" of the published gripper
/// description.
pub const BAXTER_STROKE: f64 = 2.0 * 0.020_833;

/// Plain parameters of a [`ParallelGripper`], all in metres and in the grasp frame G
/// (x across the fingers, y along the closing axis, z the approach from palm to fingertips).
///
/// `Default` describes Baxter's electric parallel gripper with the standard narrow fingers;
/// the source of every number is on its field.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GripperParams {
    /// Finger length along z (m). Default 0.0785: the standard narrow finger's collision box
    /// (0.075 m) plus the half-round tip, which ends 0.0785 m past the finger root in
    /// robosuite's Rethink gripper model (`r_finger_g0`, `r_finger_tip`, `r_fingertip_g0`).
    pub finger_length: f64,
    /// Finger width along x (m). Default 0.010: the finger collision box's 2 x 0.005 m.
    pub finger_width: f64,
    /// Finger thickness along the closing axis y (m). Default 0.0135: the finger collision
    /// box's 2 x 0.00675 m.
    pub finger_thickness: f64,
    /// Palm box edge lengths (x, y, z) in G (m). Default (0.025, 0.075, 0.035): the
    /// `right_gripper_base` visual box of Baxter's URDF (`baxter.urdf`).
    pub palm_size: Vector3<f64>,
    /// Distance from the fingertips back (along -z) to the palm's front face (m): the depth
    /// of the gripper's "U". Default = the finger length (fingers mounted flush on the palm).
    pub palm_offset: f64,
    /// Smallest contact distance the gripper accepts (m). Default 0.01: the course lab's
    /// finger distance bounds 0.01-0.04 m.
    pub opening_min: f64,
    /// Largest contact distance the gripper accepts (m). Default 0.04 (course lab bounds).
    pub opening_max: f64,
    /// Total change of the finger gap from closed to fully open (m). Default
    /// [`BAXTER_STROKE`]. The fully open gap is `opening_min + stroke`.
    pub stroke: f64,
    /// How far the fingertips reach past the contacts along +z (m). Default 0: the course
    /// convention, fingertips at the contacts.
    pub contact_depth: f64,
    /// Depth of the contact pad (m): the slab of this thickness on each finger's inner face
    /// may touch the object at the closed pose; deeper is a collision. Must be less than half
    /// the finger thickness. Default 0.001 (a 1 mm pad, about the compliance of Baxter's
    /// rubber fingertip inserts; a choice of this crate, not a published number).
    pub pad_clearance: f64,
}

impl Default for GripperParams {
    fn default() -> Self {
        Self {
            finger_length: 0.0785,
            finger_width: 0.010,
            finger_thickness: 0.0135,
            palm_size: Vector3::new(0.025, 0.075, 0.035),
            palm_offset: 0.0785,
            opening_min: 0.01,
            opening_max: 0.04,
            stroke: BAXTER_STROKE,
            contact_depth: 0.0,
            pad_clearance: 0.001,
        }
    }
}

/// A validated two-finger parallel gripper.
///
/// Geometry in the grasp frame G (origin at the contact midpoint, y the closing axis from
/// contact 1 to contact 2, z the approach from palm to fingertips): the fingertips lie at
/// `z = contact_depth`; finger 1 (at contact 1) is the box `|x| <= width/2`,
/// `-(g/2 + thickness) <= y <= -g/2`, `contact_depth - length <= z <= contact_depth` for a
/// finger gap `g`, finger 2 its mirror image in y; the palm is centred on the z axis with its
/// front face at `z = contact_depth - palm_offset`.
///
/// ```
/// use gripper_collision::ParallelGripper;
/// let g = ParallelGripper::baxter();
/// assert!((g.params().stroke - 0.041666).abs() < 1e-6);
/// assert!((g.open_width() - 0.051666).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ParallelGripper {
    params: GripperParams,
}

impl Default for ParallelGripper {
    fn default() -> Self {
        Self::baxter()
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), GripperCollisionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GripperCollisionError::NonPositiveLength { name, value })
    }
}

impl ParallelGripper {
    /// Baxter's electric parallel gripper with the standard narrow fingers
    /// ([`GripperParams::default`]).
    pub fn baxter() -> Self {
        Self {
            params: GripperParams::default(),
        }
    }

    /// A gripper from explicit parameters.
    ///
    /// # Errors
    /// [`GripperCollisionError`] when a size is not finite and positive, the opening range is
    /// not `0 <= w_min < w_max`, `w_max - w_min` exceeds the stroke, `contact_depth` is
    /// negative, or the pad clearance is not in `[0, finger_thickness / 2)`.
    pub fn new(params: GripperParams) -> Result<Self, GripperCollisionError> {
        positive("finger_length", params.finger_length)?;
        positive("finger_width", params.finger_width)?;
        positive("finger_thickness", params.finger_thickness)?;
        positive("palm_size.x", params.palm_size.x)?;
        positive("palm_size.y", params.palm_size.y)?;
        positive("palm_size.z", params.palm_size.z)?;
        positive("palm_offset", params.palm_offset)?;
        positive("stroke", params.stroke)?;
        let (w_min, w_max) = (params.opening_min, params.opening_max);
        if !(w_min.is_finite() && w_max.is_finite() && w_min >= 0.0 && w_min < w_max) {
            return Err(GripperCollisionError::InvalidOpening { w_min, w_max });
        }
        // A relative slack so that `w_min + stroke` computed in floating point still passes.
        if w_max - w_min > params.stroke * (1.0 + 1e-12) {
            return Err(GripperCollisionError::OpeningExceedsStroke {
                range: w_max - w_min,
                stroke: params.stroke,
            });
        }
        if !(params.contact_depth.is_finite() && params.contact_depth >= 0.0) {
            return Err(GripperCollisionError::NegativeLength {
                name: "contact_depth",
                value: params.contact_depth,
            });
        }
        let limit = params.finger_thickness / 2.0;
        if !(params.pad_clearance.is_finite()
            && params.pad_clearance >= 0.0
            && params.pad_clearance < limit)
        {
            return Err(GripperCollisionError::InvalidPadClearance {
                value: params.pad_clearance,
                limit,
            });
        }
        Ok(Self { params })
    }

    /// The parameters (m).
    pub fn params(&self) -> &GripperParams {
        &self.params
    }

    /// The finger gap when fully open (m): `opening_min + stroke`.
    pub fn open_width(&self) -> f64 {
        self.params.opening_min + self.params.stroke
    }

    /// Whether a contact distance (m) is within `[opening_min, opening_max]`.
    pub fn accepts_width(&self, width: f64) -> bool {
        (self.params.opening_min..=self.params.opening_max).contains(&width)
    }

    /// The same gripper with every box shrunk by `s` towards its anchor, for scaling
    /// studies: each finger keeps its pad face and fingertip (it shrinks back from the tip
    /// and outwards from the pad), the palm keeps the centre of its front face. Opening range,
    /// stroke, palm offset, contact depth and pad clearance are unchanged, so every part of
    /// the scaled gripper lies inside the same part of this one at every pose.
    ///
    /// # Errors
    /// [`GripperCollisionError::InvalidScale`] unless `0 < s <= 1`;
    /// [`GripperCollisionError::InvalidPadClearance`] when the pad no longer fits in the
    /// thinner finger.
    pub fn scaled(&self, s: f64) -> Result<Self, GripperCollisionError> {
        if !(s.is_finite() && s > 0.0 && s <= 1.0) {
            return Err(GripperCollisionError::InvalidScale { value: s });
        }
        let p = self.params;
        Self::new(GripperParams {
            finger_length: p.finger_length * s,
            finger_width: p.finger_width * s,
            finger_thickness: p.finger_thickness * s,
            palm_size: p.palm_size * s,
            ..p
        })
    }

    /// Centre and half extents (m, frame G) of finger `index` (0 = at contact 1, on the
    /// -y side; 1 = at contact 2) for an inner-face gap `gap` (m). With `relieved`, the pad
    /// slab of depth `pad_clearance` is removed from the inner face.
    pub(crate) fn finger_box_G(
        &self,
        index: usize,
        gap: f64,
        relieved: bool,
    ) -> (Point3<f64>, Vector3<f64>) {
        let p = &self.params;
        let relief = if relieved { p.pad_clearance } else { 0.0 };
        let thickness = p.finger_thickness - relief;
        let side = if index == 0 { -1.0 } else { 1.0 };
        let centre = Point3::new(
            0.0,
            side * (gap / 2.0 + relief + thickness / 2.0),
            p.contact_depth - p.finger_length / 2.0,
        );
        let half = Vector3::new(p.finger_width / 2.0, thickness / 2.0, p.finger_length / 2.0);
        (centre, half)
    }

    /// Centre and half extents (m, frame G) of the palm box.
    pub(crate) fn palm_box_G(&self) -> (Point3<f64>, Vector3<f64>) {
        let p = &self.params;
        let centre = Point3::new(
            0.0,
            0.0,
            p.contact_depth - p.palm_offset - p.palm_size.z / 2.0,
        );
        (centre, p.palm_size / 2.0)
    }

    /// The 5 start points (m, frame G) of the course's segment check for a contact distance
    /// `width`: fingertip centres at the contacts (fingers 1, 2), fingertip centres fully
    /// open (fingers 1, 2), and the centre of the top of the "U" (palm front face).
    pub fn segment_origins_G(&self, width: f64) -> [Point3<f64>; 5] {
        let p = &self.params;
        let tip = p.contact_depth;
        let closed = width / 2.0 + p.finger_thickness / 2.0;
        let open = self.open_width() / 2.0 + p.finger_thickness / 2.0;
        [
            Point3::new(0.0, -closed, tip),
            Point3::new(0.0, closed, tip),
            Point3::new(0.0, -open, tip),
            Point3::new(0.0, open, tip),
            Point3::new(0.0, 0.0, tip - p.palm_offset),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finger_boxes_touch_the_contact_planes() {
        let g = ParallelGripper::baxter();
        let (c, h) = g.finger_box_G(0, 0.03, false);
        assert!((c.y + h.y + 0.015).abs() < 1e-15, "inner face at -w/2");
        assert!((c.z + h.z).abs() < 1e-15, "fingertip at z = 0");
        let (c, h) = g.finger_box_G(1, 0.03, true);
        assert!((c.y - h.y - 0.016).abs() < 1e-15, "relieved face 1 mm off");
        assert!(
            (c.y + h.y - 0.015 - 0.0135).abs() < 1e-15,
            "outer face unchanged"
        );
        let (c, h) = g.palm_box_G();
        assert!(
            (c.z + h.z + 0.0785).abs() < 1e-15,
            "palm front face at the finger root"
        );
    }

    #[test]
    fn invalid_parameters_are_typed_errors() {
        let bad = |f: fn(&mut GripperParams)| {
            let mut p = GripperParams::default();
            f(&mut p);
            ParallelGripper::new(p).unwrap_err()
        };
        assert!(matches!(
            bad(|p| p.finger_length = f64::NAN),
            GripperCollisionError::NonPositiveLength {
                name: "finger_length",
                ..
            }
        ));
        assert!(matches!(
            bad(|p| p.opening_min = 0.05),
            GripperCollisionError::InvalidOpening { .. }
        ));
        assert!(matches!(
            bad(|p| p.opening_max = 0.06),
            GripperCollisionError::OpeningExceedsStroke { .. }
        ));
        assert!(matches!(
            bad(|p| p.pad_clearance = 0.007),
            GripperCollisionError::InvalidPadClearance { .. }
        ));
        assert!(matches!(
            bad(|p| p.contact_depth = -0.001),
            GripperCollisionError::NegativeLength { .. }
        ));
        let msg = bad(|p| p.opening_max = 0.06).to_string();
        assert!(msg.contains("must not exceed the stroke"), "{msg}");
    }
}
