//! What the checks found: collisions per roll angle and per grasp.

use nalgebra::{Isometry3, Point3};

/// Which check found a collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Stage {
    /// The course check: a segment cast back along the approach from one of 5 points.
    Segment,
    /// The closed gripper at the grasp pose (fingers at the contacts, pads relieved).
    ClosedPose,
    /// The open gripper swept from the pre-grasp pose to the grasp pose.
    Approach,
    /// The fingers closing from fully open to the contacts.
    Closing,
}

/// Which part of the gripper (or which course segment) collided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Part {
    /// The finger that presses on contact 1 (on the -y side of G).
    Finger1,
    /// The finger that presses on contact 2 (on the +y side of G).
    Finger2,
    /// The palm.
    Palm,
    /// Course segment `0..5`: 0, 1 start at the fingertips at contacts 1, 2; 2, 3 at the
    /// fingertips fully open (sides 1, 2); 4 at the centre of the top of the "U".
    Segment(usize),
}

/// What was hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Obstacle {
    /// The object mesh.
    Object,
    /// The table: a gripper part went below the table plane.
    Table,
}

/// The first collision of one part in one check.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Collision {
    /// The check.
    pub stage: Stage,
    /// The gripper part or segment.
    pub part: Part,
    /// What it hit.
    pub obstacle: Obstacle,
    /// When, as a fraction in `[0, 1]` of the motion: the approach runs from the pre-grasp
    /// pose (0) to the grasp pose (1), the closing from fully open (0) to the contacts (1), a
    /// segment from its start point (0) to its far end (1); always 0 for the closed pose.
    pub time: f64,
    /// Distance travelled before the collision (m): `time` times the motion's length.
    pub travel: f64,
    /// Where (m, frame O): a point of the obstacle at the first touch (for the closed pose, a
    /// point of the overlap; for the table, the lowest corner of the part as it crosses).
    pub p_O: Point3<f64>,
}

/// All collisions of the gripper at one roll angle.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RollReport {
    /// Roll angle about the closing axis (rad).
    pub theta: f64,
    /// The grasp frame at this roll (pose of G in O).
    pub X_OG: Isometry3<f64>,
    /// At most one collision per (stage, part, obstacle), in check order; empty = feasible.
    pub collisions: Vec<Collision>,
}

impl RollReport {
    /// No check found a collision.
    pub fn is_feasible(&self) -> bool {
        self.collisions.is_empty()
    }
}

/// The checks over all roll angles of one grasp.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GraspReport {
    /// Contact distance (m).
    pub width: f64,
    /// Whether the width is within the gripper's opening range. When it is not, no roll is
    /// feasible and `rolls` is empty (the fingers cannot be placed).
    pub width_in_range: bool,
    /// One report per roll angle theta_i = 2 pi i / n.
    pub rolls: Vec<RollReport>,
}

impl GraspReport {
    /// The feasible roll with the smallest theta.
    pub fn first_feasible(&self) -> Option<&RollReport> {
        self.rolls.iter().find(|r| r.is_feasible())
    }

    /// How many roll angles are feasible.
    pub fn feasible_count(&self) -> usize {
        self.rolls.iter().filter(|r| r.is_feasible()).count()
    }
}
