//! Baxter's own description: the embedded URDF, the two arms and their chains.

use crate::chain::Chain;
use crate::error::ModelError;
use crate::urdf_model::UrdfModel;

/// The crate's URDF of Baxter's two 7-joint arms (base, torso, arms, hands, hand cameras,
/// grippers), written by this project from the published kinematic facts.
pub const BAXTER_URDF: &str = include_str!("baxter.urdf");

/// Baxter's neutral arm pose (s0 s1 e0 e1 w0 w1 w2, rad), the same for both arms.
pub const NEUTRAL: [f64; 7] = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0];

/// The seven arm joint suffixes, shoulder to wrist.
pub const JOINT_SUFFIXES: [&str; 7] = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"];

/// Which of Baxter's arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arm {
    /// The left arm (positive y in `base`).
    Left,
    /// The right arm (negative y in `base`).
    Right,
}

impl Arm {
    /// Both arms, left first.
    pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

    /// `"left"` or `"right"`, the prefix of every link and joint name of the arm.
    pub fn name(self) -> &'static str {
        match self {
            Arm::Left => "left",
            Arm::Right => "right",
        }
    }

    /// The other arm.
    pub fn other(self) -> Arm {
        match self {
            Arm::Left => Arm::Right,
            Arm::Right => Arm::Left,
        }
    }

    /// Joint names of this arm, shoulder to wrist (e.g. `left_s0` … `left_w2`).
    pub fn joint_names(self) -> [String; 7] {
        JOINT_SUFFIXES.map(|s| format!("{}_{s}", self.name()))
    }

    /// The gripper endpoint link (`left_gripper` / `right_gripper`).
    pub fn gripper_link(self) -> String {
        format!("{}_gripper", self.name())
    }

    /// The hand camera link (`left_hand_camera` / `right_hand_camera`).
    pub fn camera_link(self) -> String {
        format!("{}_hand_camera", self.name())
    }
}

/// Baxter's kinematic model: the parsed description and one chain per arm, `base` → gripper.
#[derive(Debug, Clone)]
pub struct BaxterModel {
    urdf: UrdfModel,
    left: Chain,
    right: Chain,
}

impl BaxterModel {
    /// Loads the embedded description ([`BAXTER_URDF`]).
    pub fn new() -> Result<Self, ModelError> {
        Self::from_urdf_str(BAXTER_URDF)
    }

    /// Loads Baxter from other URDF text with the same link and joint names
    /// (for example Rethink's published `baxter.urdf`).
    pub fn from_urdf_str(xml: &str) -> Result<Self, ModelError> {
        let urdf = UrdfModel::from_urdf_str(xml)?;
        let left = urdf.chain("base", "left_gripper")?;
        let right = urdf.chain("base", "right_gripper")?;
        Ok(Self { urdf, left, right })
    }

    /// The arm's chain `base` → `<arm>_gripper` (7 joints).
    pub fn arm(&self, arm: Arm) -> &Chain {
        match arm {
            Arm::Left => &self.left,
            Arm::Right => &self.right,
        }
    }

    /// The parsed description (to cut other chains or read collision primitives).
    pub fn urdf(&self) -> &UrdfModel {
        &self.urdf
    }
}
