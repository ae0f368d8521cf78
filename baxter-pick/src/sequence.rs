//! The course's pick-and-place waypoints, every distance a parameter.
//!
//! From the default overhead pose: `pre_grasp` (`approach_m` behind the grasp along its
//! approach, -z of G), `grasp`, close, `lift` (`lift_m` up in base z), `over` (`lower_m` above
//! the place pose), `place` (the grasp pose carried to the target), open, `retreat`
//! (`retreat_m` up). The place pose is the grasp pose moved with the object from `X_BO` to
//! the target pose, by default 15 cm over in base y.

use nalgebra::{Isometry3, Translation3, Vector3};

use crate::error::PickError;

/// Where the object should end up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlaceTarget {
    /// Move the object by this offset in base (m).
    Offset(Vector3<f64>),
    /// Put the object at this pose `X_BO` in base.
    Pose(Isometry3<f64>),
}

/// The sequence's distances (m) and the place target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequenceParams {
    /// Pre-grasp distance behind the grasp along the approach (m, default 0.20).
    pub approach_m: f64,
    /// Lift after closing, base z (m, default 0.20).
    pub lift_m: f64,
    /// Height above the place pose from which the object is lowered (m, default 0.20).
    pub lower_m: f64,
    /// Retreat after opening, base z (m, default 0.32).
    pub retreat_m: f64,
    /// The target (default: 15 cm over in base y).
    pub place: PlaceTarget,
    /// How far the robot's endpoint frame E (the pads' centre) sits behind the planner's grasp frame along the
    /// approach (m, default 0.015). The planner puts the fingertips at the contacts
    /// (gripper-collision's `contact_depth` = 0); Baxter's endpoint is the centre of the
    /// finger pads, half a pad length (the simulated pads are 3 cm long) behind the tips, so
    /// the pads close on the part of the object the planner checked the fingers against.
    pub tool_offset_m: f64,
}

impl Default for SequenceParams {
    fn default() -> Self {
        Self {
            approach_m: 0.20,
            lift_m: 0.20,
            lower_m: 0.20,
            retreat_m: 0.32,
            place: PlaceTarget::Offset(Vector3::new(0.0, 0.15, 0.0)),
            tool_offset_m: 0.015,
        }
    }
}

/// The named Cartesian waypoints of one grasp, in execution order.
pub const WAYPOINTS: [&str; 6] = ["pre_grasp", "grasp", "lift", "over", "place", "retreat"];

impl SequenceParams {
    /// Checks every distance is finite and >= 0 and the target is finite.
    ///
    /// # Errors
    /// [`PickError::InvalidField`] naming the distance, [`PickError::BadParameter`] for a
    /// place target that is not finite.
    pub fn validate(&self) -> Result<(), PickError> {
        for (name, v) in [
            ("sequence.approach_m", self.approach_m),
            ("sequence.lift_m", self.lift_m),
            ("sequence.lower_m", self.lower_m),
            ("sequence.retreat_m", self.retreat_m),
            ("sequence.tool_offset_m", self.tool_offset_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(PickError::InvalidField {
                    field: name,
                    expected: "a finite distance >= 0 m",
                    value: v,
                });
            }
        }
        let finite = match &self.place {
            PlaceTarget::Offset(d) => d.iter().all(|v| v.is_finite()),
            PlaceTarget::Pose(X) => {
                X.translation.vector.iter().all(|v| v.is_finite())
                    && X.rotation.coords.iter().all(|v| v.is_finite())
            }
        };
        if !finite {
            return Err(PickError::BadParameter(
                "the place target must be finite".into(),
            ));
        }
        Ok(())
    }

    /// The object's target pose `X_BO` after placing, for an object now at `X_BO`.
    pub fn target_X_BO(&self, X_BO: &Isometry3<f64>) -> Isometry3<f64> {
        match self.place {
            PlaceTarget::Offset(d) => Translation3::from(d) * X_BO,
            PlaceTarget::Pose(X) => X,
        }
    }

    /// The endpoint frame E's pose in base for a planned grasp `X_OG` on an object at `X_BO`:
    /// `X_BE = X_BO * X_OG * X_GE` with `X_GE` a translation of [`Self::tool_offset_m`] back
    /// along G's approach (z).
    pub fn endpoint_pose(&self, X_BO: &Isometry3<f64>, X_OG: &Isometry3<f64>) -> Isometry3<f64> {
        X_BO * X_OG * Translation3::new(0.0, 0.0, -self.tool_offset_m)
    }

    /// The waypoint poses `X_BE` of [`WAYPOINTS`] for a grasp at `X_BE` on an object at `X_BO`.
    pub fn poses(&self, X_BO: &Isometry3<f64>, X_BE: &Isometry3<f64>) -> [Isometry3<f64>; 6] {
        let up = |d: f64| Translation3::new(0.0, 0.0, d);
        let pre = X_BE * Translation3::new(0.0, 0.0, -self.approach_m);
        let X_BE_place = self.target_X_BO(X_BO) * X_BO.inverse() * X_BE;
        [
            pre,
            *X_BE,
            up(self.lift_m) * X_BE,
            up(self.lower_m) * X_BE_place,
            X_BE_place,
            up(self.retreat_m) * X_BE_place,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn course_sequence_distances() {
        let s = SequenceParams::default();
        s.validate().unwrap();
        let X_BO = Isometry3::translation(0.7, 0.3, -0.2);
        // A grasp approaching along base -z (gripper pointing down).
        let down = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
        let X_BE = Isometry3::from_parts(Translation3::new(0.7, 0.3, -0.15), down);
        let p = s.poses(&X_BO, &X_BE).map(|X| X.translation.vector);
        let expect = [
            Vector3::new(0.7, 0.3, 0.05),  // 20 cm behind along the approach = above
            Vector3::new(0.7, 0.3, -0.15), // grasp
            Vector3::new(0.7, 0.3, 0.05),  // 20 cm up
            Vector3::new(0.7, 0.45, 0.05), // 15 cm over in y
            Vector3::new(0.7, 0.45, -0.15), // 20 cm down
            Vector3::new(0.7, 0.45, 0.17), // 32 cm up
        ];
        for (a, b) in p.iter().zip(expect) {
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
        let t = s.target_X_BO(&X_BO);
        // The endpoint E sits 1.5 cm behind the contacts: above them for a top grasp.
        let X_OG = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.05), down);
        let g = s.endpoint_pose(&X_BO, &X_OG).translation.vector;
        assert!((g - Vector3::new(0.7, 0.3, -0.135)).norm() < 1e-12, "{g}");
        assert!((t.translation.vector - Vector3::new(0.7, 0.45, -0.2)).norm() < 1e-12);
    }

    #[test]
    fn a_target_pose_carries_the_grasp_rigidly() {
        let target = Isometry3::from_parts(
            Translation3::new(0.6, 0.1, -0.2),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5),
        );
        let s = SequenceParams {
            place: PlaceTarget::Pose(target),
            ..SequenceParams::default()
        };
        let X_BO = Isometry3::translation(0.7, 0.3, -0.2);
        let X_BE = X_BO * Isometry3::translation(0.0, 0.01, 0.05);
        let place = s.poses(&X_BO, &X_BE)[4];
        // The grasp relative to the object is unchanged at the target.
        let X_OG_after = target.inverse() * place;
        assert!((X_OG_after.translation.vector - Vector3::new(0.0, 0.01, 0.05)).norm() < 1e-12);
        let bad = SequenceParams {
            lift_m: -0.1,
            ..SequenceParams::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "sequence.lift_m must be a finite distance >= 0 m, got -0.1"
        );
    }
}
