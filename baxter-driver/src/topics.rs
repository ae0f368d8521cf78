//! Baxter's topic names (per arm where the robot has one per arm): plain strings, available
//! without the `ros` feature so that code naming a topic in a message needs no ROS build.

use crate::description::Arm;

/// All joint states, both arms and the head in one `sensor_msgs/JointState`.
pub const JOINT_STATES: &str = "/robot/joint_states";
/// The robot's `baxter_core_msgs/AssemblyState` (enabled, stopped, error, e-stop).
pub const ROBOT_STATE: &str = "/robot/state";
/// `std_msgs/Bool`: true enables, false disables the motors.
pub const SET_SUPER_ENABLE: &str = "/robot/set_super_enable";
/// `std_msgs/Empty`: stops the robot (as the e-stop does).
pub const SET_SUPER_STOP: &str = "/robot/set_super_stop";
/// `std_msgs/Empty`: clears a stop or an error.
pub const SET_SUPER_RESET: &str = "/robot/set_super_reset";
/// `tf2_msgs/TFMessage`: transforms between named frames (robot links, tagged objects).
pub const TF: &str = "/tf";

/// `baxter_core_msgs/JointCommand` of an arm, streamed at 100 Hz while it moves.
pub fn joint_command(arm: Arm) -> String {
    format!("/robot/limb/{}/joint_command", arm.name())
}

/// `std_msgs/Float64` (s, latched): the arm stops when commands are older than this.
pub fn joint_command_timeout(arm: Arm) -> String {
    format!("/robot/limb/{}/joint_command_timeout", arm.name())
}

/// `std_msgs/Float64` in (0, 1]: fraction of the velocity limits the arm may use.
pub fn set_speed_ratio(arm: Arm) -> String {
    format!("/robot/limb/{}/set_speed_ratio", arm.name())
}

/// `baxter_core_msgs/EndpointState`: the arm's endpoint pose, twist and wrench in `base`.
pub fn endpoint_state(arm: Arm) -> String {
    format!("/robot/limb/{}/endpoint_state", arm.name())
}

/// `baxter_core_msgs/EndEffectorCommand` of the arm's gripper.
pub fn gripper_command(arm: Arm) -> String {
    format!("/robot/end_effector/{}_gripper/command", arm.name())
}

/// `baxter_core_msgs/EndEffectorState` of the arm's gripper.
pub fn gripper_state(arm: Arm) -> String {
    format!("/robot/end_effector/{}_gripper/state", arm.name())
}

/// `sensor_msgs/Image` of the arm's hand camera.
pub fn camera_image(arm: Arm) -> String {
    format!("/cameras/{}_hand_camera/image", arm.name())
}

/// `sensor_msgs/CameraInfo` of the arm's hand camera.
pub fn camera_info(arm: Arm) -> String {
    format!("/cameras/{}_hand_camera/camera_info", arm.name())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_baxters() {
        assert_eq!(joint_command(Arm::Left), "/robot/limb/left/joint_command");
        assert_eq!(
            joint_command_timeout(Arm::Right),
            "/robot/limb/right/joint_command_timeout"
        );
        assert_eq!(
            set_speed_ratio(Arm::Left),
            "/robot/limb/left/set_speed_ratio"
        );
        assert_eq!(endpoint_state(Arm::Left), "/robot/limb/left/endpoint_state");
        assert_eq!(
            gripper_command(Arm::Left),
            "/robot/end_effector/left_gripper/command"
        );
        assert_eq!(
            gripper_state(Arm::Right),
            "/robot/end_effector/right_gripper/state"
        );
        assert_eq!(camera_image(Arm::Left), "/cameras/left_hand_camera/image");
        assert_eq!(TF, "/tf");
        assert_eq!(
            camera_info(Arm::Left),
            "/cameras/left_hand_camera/camera_info"
        );
    }
}
