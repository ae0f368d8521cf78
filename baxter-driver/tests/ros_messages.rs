//! The generated ROS1 message types carry the md5 sums Baxter's own nodes check when a
//! topic connection is made (a mismatch means the robot refuses the connection, silently).
//!
//! The expected sums are the robot's (`rosmsg md5` on Baxter for `baxter_core_msgs`) and the
//! published ones of the std, geometry and sensor messages (as shipped in Debian's
//! python3-*-msgs). md5 of a message is over its canonical text: constants first, then fields,
//! nested types replaced by their own md5; so a wrong nested type shows up in every parent.
#![cfg(feature = "ros")]

use baxter_driver::ros::msgs::{baxter_core_msgs, geometry_msgs, sensor_msgs, std_msgs, tf2_msgs};
use roslibrust::{RosMessageType, RosServiceType};

fn md5<T: RosMessageType>() -> (&'static str, &'static str) {
    (T::DESCRIPTION.ros_type_name, T::DESCRIPTION.md5sum)
}

#[test]
fn baxter_core_msgs_md5_sums_match_the_robot() {
    let got = [
        md5::<baxter_core_msgs::JointCommand>(),
        md5::<baxter_core_msgs::EndEffectorCommand>(),
        md5::<baxter_core_msgs::EndEffectorState>(),
        md5::<baxter_core_msgs::EndpointState>(),
        md5::<baxter_core_msgs::AssemblyState>(),
    ];
    let robot = [
        (
            "baxter_core_msgs/JointCommand",
            "19bfec8434dd568ab3c633d187c36f2e",
        ),
        (
            "baxter_core_msgs/EndEffectorCommand",
            "c003234e90416f2ca02ac7837c42cbb7",
        ),
        (
            "baxter_core_msgs/EndEffectorState",
            "ade777f069d738595bc19e246b8ec7a0",
        ),
        (
            "baxter_core_msgs/EndpointState",
            "44bea01d596ff699fa1447bec34167ac",
        ),
        (
            "baxter_core_msgs/AssemblyState",
            "356d9dd237ce73b2667da9235f541933",
        ),
    ];
    assert_eq!(got, robot);
    assert_eq!(
        (
            baxter_core_msgs::SolvePositionIK::ROS_SERVICE_NAME,
            baxter_core_msgs::SolvePositionIK::MD5SUM,
        ),
        (
            "baxter_core_msgs/SolvePositionIK",
            "18cc92fd96853eb10b34de0b5c7d3cba"
        )
    );
}

#[test]
fn sensor_msgs_md5_sums_match_ros() {
    let got = [
        md5::<sensor_msgs::JointState>(),
        md5::<sensor_msgs::Image>(),
        md5::<sensor_msgs::CameraInfo>(),
        md5::<sensor_msgs::RegionOfInterest>(),
    ];
    let published = [
        ("sensor_msgs/JointState", "3066dcd76a6cfaef579bd0f34173e9fd"),
        ("sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743"),
        ("sensor_msgs/CameraInfo", "c9a58c1b0b154e0e6da7578cb991d214"),
        (
            "sensor_msgs/RegionOfInterest",
            "bdb633039d588fcccb441a4d43ccfe09",
        ),
    ];
    assert_eq!(got, published);
}

#[test]
fn std_and_geometry_msgs_md5_sums_match_ros() {
    let got = [
        md5::<std_msgs::Bool>(),
        md5::<std_msgs::Empty>(),
        md5::<std_msgs::Float64>(),
        md5::<std_msgs::Header>(),
        md5::<std_msgs::String>(),
        md5::<geometry_msgs::Point>(),
        md5::<geometry_msgs::Quaternion>(),
        md5::<geometry_msgs::Vector3>(),
        md5::<geometry_msgs::Pose>(),
        md5::<geometry_msgs::PoseStamped>(),
        md5::<geometry_msgs::Twist>(),
        md5::<geometry_msgs::Wrench>(),
    ];
    let published = [
        ("std_msgs/Bool", "8b94c1b53db61fb6aed406028ad6332a"),
        ("std_msgs/Empty", "d41d8cd98f00b204e9800998ecf8427e"),
        ("std_msgs/Float64", "fdb28210bfa9d7c91146260178d9a584"),
        ("std_msgs/Header", "2176decaecbce78abc3b96ef049fabed"),
        ("std_msgs/String", "992ce8a1687cec8c8bd883ec73ca41d1"),
        ("geometry_msgs/Point", "4a842b65f413084dc2b10fb484ea7f17"),
        (
            "geometry_msgs/Quaternion",
            "a779879fadf0160734f906b8c19c7004",
        ),
        ("geometry_msgs/Vector3", "4a842b65f413084dc2b10fb484ea7f17"),
        ("geometry_msgs/Pose", "e45d45a5a1ce597b249e23fb30fc871f"),
        (
            "geometry_msgs/PoseStamped",
            "d3812c3cbc69362b77dc0b19b345f8f5",
        ),
        ("geometry_msgs/Twist", "9f195f881246fdfa2798d1d3eebca84a"),
        ("geometry_msgs/Wrench", "4f539cf138b23283b520fd271b567936"),
    ];
    assert_eq!(got, published);
}

/// `/tf`'s message and the geometry messages it nests (Debian's python3-geometry-msgs and
/// python3-tf2-msgs).
#[test]
fn tf2_msgs_md5_sums_match_ros() {
    let got = [
        md5::<geometry_msgs::Transform>(),
        md5::<geometry_msgs::TransformStamped>(),
        md5::<tf2_msgs::TFMessage>(),
    ];
    let published = [
        (
            "geometry_msgs/Transform",
            "ac9eff44abf714214112b05d54a3cf9b",
        ),
        (
            "geometry_msgs/TransformStamped",
            "b5764a33bfeb3588febc2682852579b0",
        ),
        ("tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec"),
    ];
    assert_eq!(got, published);
}

#[test]
fn constants_are_baxters() {
    use baxter_core_msgs::{AssemblyState, EndEffectorCommand, EndEffectorState, JointCommand};
    assert_eq!(
        [
            JointCommand::POSITION_MODE,
            JointCommand::VELOCITY_MODE,
            JointCommand::TORQUE_MODE,
            JointCommand::RAW_POSITION_MODE
        ],
        [1, 2, 3, 4]
    );
    assert_eq!(
        [
            EndEffectorCommand::CMD_NO_OP,
            EndEffectorCommand::CMD_SET,
            EndEffectorCommand::CMD_CONFIGURE,
            EndEffectorCommand::CMD_REBOOT,
            EndEffectorCommand::CMD_RESET,
            EndEffectorCommand::CMD_CALIBRATE,
            EndEffectorCommand::CMD_CLEAR_CALIBRATION,
            EndEffectorCommand::CMD_PREPARE_TO_GRIP,
            EndEffectorCommand::CMD_GRIP,
            EndEffectorCommand::CMD_RELEASE,
            EndEffectorCommand::CMD_GO,
            EndEffectorCommand::CMD_STOP,
        ],
        [
            "no_op",
            "set",
            "configure",
            "reboot",
            "reset",
            "calibrate",
            "clear_calibration",
            "prepare_to_grip",
            "grip",
            "release",
            "go",
            "stop"
        ]
    );
    assert_eq!(
        [
            EndEffectorState::STATE_FALSE,
            EndEffectorState::STATE_TRUE,
            EndEffectorState::STATE_UNKNOWN
        ],
        [0, 1, 2]
    );
    assert_eq!(
        (EndEffectorState::POSITION_OPEN, EndEffectorState::FORCE_MAX),
        (100.0, 100.0)
    );
    assert_eq!(AssemblyState::ESTOP_SOURCE_BRAIN, 4);
}
