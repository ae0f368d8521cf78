//! Typed errors of the kinematic layer (descriptions, chains, IK, paths).

use thiserror::Error;

/// A robot description could not be turned into a kinematic model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The URDF text could not be parsed.
    #[error("URDF could not be parsed: {0}; expected a well-formed URDF <robot> document")]
    Parse(String),
    /// A link name that the description does not contain.
    #[error("link `{0}` is not in the robot description; expected one of its link names")]
    UnknownLink(String),
    /// The tip is not below the root in the kinematic tree.
    #[error(
        "link `{tip}` is not a descendant of `{root}`; expected a tip below the root in the kinematic tree"
    )]
    NotAChain {
        /// Requested root link.
        root: String,
        /// Requested tip link.
        tip: String,
    },
    /// A joint type the chain model does not handle.
    #[error("joint `{joint}` has type {kind}; expected revolute, continuous, prismatic or fixed")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// The URDF joint type.
        kind: String,
    },
    /// A joint axis that is zero or not finite.
    #[error("joint `{joint}` has axis {axis:?}; expected a non-zero finite axis")]
    BadAxis {
        /// Joint name.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// Joint limits that cannot be used (lower > upper, NaN, velocity <= 0).
    #[error(
        "joint `{joint}` has limits [{lower}, {upper}] and velocity limit {velocity}; expected finite lower <= upper and velocity > 0"
    )]
    BadLimits {
        /// Joint name.
        joint: String,
        /// Lower position limit (rad or m).
        lower: f64,
        /// Upper position limit (rad or m).
        upper: f64,
        /// Velocity limit (rad/s or m/s).
        velocity: f64,
    },
    /// A joint origin with a non-finite number.
    #[error("joint `{0}` has a non-finite origin; expected finite xyz and rpy")]
    BadOrigin(String),
}

/// Bad input to forward kinematics, Jacobians or the collision checker.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// The joint vector has the wrong number of entries.
    #[error("joint vector has {got} entries; expected {expected} (one per movable joint)")]
    WrongLength {
        /// Number of movable joints of the chain.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {index} (`{name}`) is {value}; expected a finite value")]
    NonFinite {
        /// Index in the joint vector.
        index: usize,
        /// Joint name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// A joint value outside its position limits.
    #[error("joint `{name}` = {value} is outside its limits [{lower}, {upper}]")]
    OutOfLimits {
        /// Joint name.
        name: String,
        /// The value given (rad or m).
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A frame (link) name that the chain does not carry.
    #[error(
        "frame `{0}` is not rigidly attached to this chain; expected a link on or fixed to the chain"
    )]
    UnknownFrame(String),
}

/// Inverse kinematics failed or was asked something malformed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IkError {
    /// No configuration within tolerance was found within the budget.
    #[error(
        "no joint configuration reaches the target within tolerance; best residual {best_residual:.3e} (m and rad), expected <= the tolerance"
    )]
    Unreachable {
        /// Smallest residual norm found (position in m and orientation in rad, stacked).
        best_residual: f64,
    },
    /// The target pose or position is not finite.
    #[error("IK target is not finite; expected a finite pose/position")]
    BadTarget,
    /// Options out of range.
    #[error("invalid IK options: {0}")]
    BadOptions(String),
    /// The seed is malformed (length, NaN, out of limits).
    #[error("IK seed rejected: {0}")]
    BadSeed(KinematicsError),
}
