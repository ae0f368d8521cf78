//! The gripper a run plans for, and the table margins that follow from its fingers.

use gripper_collision::{GripperParams, ParallelGripper};

use crate::{PlanConfig, PlanError};

/// Clearance (m) the fingers keep above the table by default: Baxter's stated repeatability
/// (+-5 mm) covers it, so a grasp planned at this margin does not touch the table when executed.
pub const TABLE_CLEARANCE: f64 = 0.005;

/// The lowest contact height above the table (m) at which the fingers can clear the table by
/// `clearance` (m). A finger reaches `contact_depth` past its contact along the approach and
/// half its width to either side of it, so approaching from above a contact needs
/// `contact_depth` of height and approaching level needs `finger_width / 2`; the lower of the
/// two passes the filter, and the swept check (its table raised by the clearance) rejects the
/// rolls whose fingers would still come closer.
///
/// ```
/// use grasp_planner::min_height_for;
/// use gripper_collision::ParallelGripper;
/// // Baxter's fingertips are at the contacts: only the clearance is needed.
/// assert_eq!(min_height_for(&ParallelGripper::baxter(), 0.005), 0.005);
/// ```
pub fn min_height_for(gripper: &ParallelGripper, clearance: f64) -> f64 {
    let p = gripper.params();
    p.contact_depth.min(p.finger_width / 2.0) + clearance
}

/// A gripper whose opening range covers `[min_width, max_width]` (m): Baxter's own when it
/// does, otherwise Baxter's geometry with the range (and, if needed, the stroke) widened.
/// Returns the gripper and whether it had to be widened.
///
/// # Errors
/// [`PlanError::InvalidWidths`] when the bounds are not `0 <= min < max`, finite.
pub fn gripper_for(min_width: f64, max_width: f64) -> Result<(ParallelGripper, bool), PlanError> {
    let p = *ParallelGripper::baxter().params();
    gripper_with(p.opening_min, p.opening_max, min_width, max_width)
}

/// Baxter's gripper with fingers that hold contacts `fingers_min..fingers_max` apart (m),
/// widened to cover `[min_width, max_width]` (m) where those exceed the fingers' range.
/// Returns the gripper and whether it had to be widened.
///
/// ```
/// use grasp_planner::gripper_with;
/// let (g, widened) = gripper_with(0.03, 0.075, 0.02, 0.075)?;
/// assert!(widened);
/// assert_eq!(g.params().opening_min, 0.02);
/// # Ok::<(), grasp_planner::PlanError>(())
/// ```
///
/// # Errors
/// [`PlanError::InvalidWidths`] when the bounds are not `0 <= min < max`, finite;
/// [`PlanError::Gripper`] when gripper-collision refuses the widened gripper.
pub fn gripper_with(
    fingers_min: f64,
    fingers_max: f64,
    min_width: f64,
    max_width: f64,
) -> Result<(ParallelGripper, bool), PlanError> {
    check_widths(min_width, max_width)?;
    let baxter = ParallelGripper::baxter();
    let p = *baxter.params();
    let widened = min_width < fingers_min || max_width > fingers_max;
    if !widened && fingers_min == p.opening_min && fingers_max == p.opening_max {
        return Ok((baxter, false));
    }
    let opening_min = min_width.min(fingers_min);
    let opening_max = max_width.max(fingers_max);
    let params = GripperParams {
        opening_min,
        opening_max,
        stroke: p.stroke.max(opening_max - opening_min),
        ..p
    };
    ParallelGripper::new(params)
        .map(|g| (g, widened))
        .map_err(|source| PlanError::Gripper {
            min_width,
            max_width,
            source,
        })
}

/// The width bounds' own check, whatever the gripper: finite, `0 <= min < max`.
pub(crate) fn check_widths(min_width: f64, max_width: f64) -> Result<(), PlanError> {
    if min_width.is_finite() && max_width.is_finite() && 0.0 <= min_width && min_width < max_width {
        Ok(())
    } else {
        Err(PlanError::InvalidWidths {
            min_width,
            max_width,
        })
    }
}

/// Which defaults fill the height and clearance bounds a caller leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundDefaults {
    /// Contacts as low as the fingers reach ([`min_height_for`]) with the table cleared by
    /// [`TABLE_CLEARANCE`].
    Physical,
    /// The course's: [`PlanConfig::course`]'s 0.03 m above the table, no table clearance.
    Course,
}

/// The contact and table bounds of a run (m); `None` takes the fingers' or the
/// [`BoundDefaults`]' value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bounds {
    /// Smallest contact distance; default the fingers' smallest opening.
    pub min_width: Option<f64>,
    /// Largest contact distance; default the fingers' largest opening.
    pub max_width: Option<f64>,
    /// Both contacts at least this far above the table.
    pub min_height: Option<f64>,
    /// How far the gripper stays above the table in the swept check.
    pub table_clearance: Option<f64>,
}

impl PlanConfig {
    /// Sets the gripper ([`gripper_with`] for fingers holding contacts `fingers.0..fingers.1`
    /// apart, m), the width bounds, the table clearance and the height filter from `bounds`,
    /// filling what it leaves out from `defaults`. Returns whether the gripper's opening range
    /// had to be widened for the width bounds.
    ///
    /// ```
    /// use grasp_planner::{BoundDefaults, Bounds, PlanConfig, robust_force_closure};
    /// let mut cfg = PlanConfig::course(robust_force_closure());
    /// let widened = cfg.fit_fingers((0.03, 0.075), Bounds::default(), BoundDefaults::Physical)?;
    /// assert!(!widened);
    /// assert_eq!((cfg.min_width, cfg.max_width, cfg.table_clearance), (0.03, 0.075, 0.005));
    /// # Ok::<(), grasp_planner::PlanError>(())
    /// ```
    ///
    /// # Errors
    /// [`gripper_with`]'s, for width bounds that are not `0 <= min < max` or a gripper that
    /// cannot be widened; `self` is then unchanged.
    pub fn fit_fingers(
        &mut self,
        fingers: (f64, f64),
        bounds: Bounds,
        defaults: BoundDefaults,
    ) -> Result<bool, PlanError> {
        let (lo, hi) = fingers;
        let min_width = bounds.min_width.unwrap_or(lo);
        let max_width = bounds.max_width.unwrap_or(hi);
        let (gripper, widened) = gripper_with(lo, hi, min_width, max_width)?;
        let table_clearance = bounds.table_clearance.unwrap_or(match defaults {
            BoundDefaults::Physical => TABLE_CLEARANCE,
            BoundDefaults::Course => self.table_clearance,
        });
        let min_height = bounds.min_height.unwrap_or(match defaults {
            BoundDefaults::Physical => min_height_for(&gripper, table_clearance),
            BoundDefaults::Course => self.min_height,
        });
        self.min_width = min_width;
        self.max_width = max_width;
        self.min_height = min_height;
        self.table_clearance = table_clearance;
        self.gripper = gripper;
        Ok(widened)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_height_filter_follows_the_fingers() {
        let baxter = ParallelGripper::baxter();
        assert_eq!(min_height_for(&baxter, 0.005), 0.005);
        // Fingertips 8 mm past the contacts: approaching level, half the 10 mm finger width.
        let deep = ParallelGripper::new(GripperParams {
            contact_depth: 0.008,
            ..*baxter.params()
        })
        .unwrap();
        assert!((min_height_for(&deep, 0.005) - 0.010).abs() < 1e-15);
        let shallow = ParallelGripper::new(GripperParams {
            contact_depth: 0.002,
            ..*baxter.params()
        })
        .unwrap();
        assert!((min_height_for(&shallow, 0.0) - 0.002).abs() < 1e-15);
    }

    #[test]
    fn fingers_widen_only_past_their_own_range() {
        let (g, widened) = gripper_with(0.03, 0.075, 0.03, 0.075).unwrap();
        assert!(!widened);
        assert_eq!(
            (g.params().opening_min, g.params().opening_max),
            (0.03, 0.075)
        );
        let (g, widened) = gripper_with(0.03, 0.075, 0.02, 0.075).unwrap();
        assert!(widened);
        assert_eq!(g.params().opening_min, 0.02);
        let (g, widened) = gripper_with(0.01, 0.04, 0.015, 0.035).unwrap();
        assert!(!widened);
        assert_eq!(g.params(), ParallelGripper::baxter().params());
        assert!(matches!(
            gripper_with(0.01, 0.04, 0.05, 0.02),
            Err(PlanError::InvalidWidths { .. })
        ));
        assert!(gripper_for(f64::NAN, 0.02).is_err());
    }

    #[test]
    fn bounds_fill_from_the_fingers_and_the_defaults() {
        let course = PlanConfig::course(crate::robust_force_closure());
        let mut cfg = course.clone();
        let widened = cfg
            .fit_fingers((0.01, 0.04), Bounds::default(), BoundDefaults::Course)
            .unwrap();
        assert!(!widened);
        assert_eq!(
            (
                cfg.min_width,
                cfg.max_width,
                cfg.min_height,
                cfg.table_clearance
            ),
            (0.01, 0.04, 0.03, 0.0)
        );
        let mut cfg = course.clone();
        let given = Bounds {
            max_width: Some(0.09),
            table_clearance: Some(0.01),
            ..Bounds::default()
        };
        assert!(
            cfg.fit_fingers((0.03, 0.075), given, BoundDefaults::Physical)
                .unwrap()
        );
        assert_eq!((cfg.min_width, cfg.max_width), (0.03, 0.09));
        assert_eq!(cfg.gripper.params().opening_max, 0.09);
        // Baxter's fingertips sit at the contacts: the height filter is the clearance.
        assert_eq!((cfg.table_clearance, cfg.min_height), (0.01, 0.01));
        let mut cfg = course.clone();
        let bad = Bounds {
            min_width: Some(0.05),
            max_width: Some(0.02),
            ..Bounds::default()
        };
        assert!(matches!(
            cfg.fit_fingers((0.01, 0.04), bad, BoundDefaults::Physical),
            Err(PlanError::InvalidWidths { .. })
        ));
        assert_eq!(
            (cfg.min_width, cfg.min_height),
            (course.min_width, course.min_height)
        );
    }
}
