//! Conversions between ROS messages and the crate's types.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::msgs::{baxter_core_msgs as bcm, geometry_msgs, sensor_msgs};
use crate::description::{Arm, BaxterModel};
use crate::robot::{CameraIntrinsics, GripperState, Image, ImageEncoding, RobotError};

/// A POSITION_MODE `joint_command` for `arm`: the targets `q` with the arm's joint names.
pub(super) fn joint_command_msg(arm: Arm, q: &[f64]) -> bcm::JointCommand {
    bcm::JointCommand {
        mode: bcm::JointCommand::POSITION_MODE,
        command: q.to_vec(),
        names: arm.joint_names().to_vec(),
    }
}

/// A pose message as an isometry; `None` when the position is not finite or the quaternion
/// is too far from unit length (below 0.5) to be a rotation that was meant.
pub(super) fn pose_from_msg(pose: &geometry_msgs::Pose) -> Option<Isometry3<f64>> {
    let (p, o) = (&pose.position, &pose.orientation);
    let q = Quaternion::new(o.w, o.x, o.y, o.z);
    if !(q.norm() > 0.5 && [p.x, p.y, p.z].iter().all(|v| v.is_finite())) {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(p.x, p.y, p.z),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// The crate's gripper state from Baxter's `EndEffectorState` (whose flags are `0`/`1`).
pub(super) fn gripper_state_from_msg(g: &bcm::EndEffectorState) -> GripperState {
    GripperState {
        position_percent: f64::from(g.position),
        force_percent: f64::from(g.force),
        gripping: g.gripping == 1,
        missed: g.missed == 1,
        moving: g.moving == 1,
        calibrated: g.calibrated == 1,
    }
}

/// The crate's image from a camera's `image` and `camera_info`: the rows without their
/// padding, the intrinsics from `K`, and `X_BC` from `model`'s arm at joint positions `q`.
///
/// # Errors
/// [`RobotError::Unsupported`] for an encoding other than rgb8, bgra8 or mono8;
/// [`RobotError::Fault`] when the data is shorter than its step and height say, or the arm
/// has no camera frame.
pub(super) fn image_from_msg(
    model: &BaxterModel,
    arm: Arm,
    m: &sensor_msgs::Image,
    info: &sensor_msgs::CameraInfo,
    stamp_s: f64,
    q: &[f64],
) -> Result<Image, RobotError> {
    let encoding = match m.encoding.as_str() {
        "rgb8" => ImageEncoding::Rgb8,
        "bgra8" => ImageEncoding::Bgra8,
        "mono8" => ImageEncoding::Mono8,
        other => {
            return Err(RobotError::Unsupported(format!(
                "image encoding `{other}`; expected rgb8, bgra8 or mono8"
            )));
        }
    };
    let row = m.width as usize * encoding.bytes_per_pixel();
    let step = m.step as usize;
    if step < row || m.data.len() < step * m.height as usize {
        return Err(RobotError::Fault(format!(
            "image {}x{} step {} has {} bytes; expected at least {}",
            m.width,
            m.height,
            m.step,
            m.data.len(),
            step * m.height as usize
        )));
    }
    let mut data = Vec::with_capacity(row * m.height as usize);
    for r in 0..m.height as usize {
        data.extend_from_slice(&m.data[r * step..r * step + row]);
    }
    let k = &info.K;
    let chain = model.arm(arm);
    let cam = chain
        .frame_id(&arm.camera_link())
        .map_err(|e| RobotError::Fault(format!("camera frame: {e}")))?;
    let X_BC = chain.frame_pose_unchecked(q, cam);
    Ok(Image {
        width: m.width,
        height: m.height,
        encoding,
        data,
        intrinsics: CameraIntrinsics {
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
        },
        X_BC,
        stamp_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_command_is_position_mode_with_names() {
        let m = joint_command_msg(Arm::Left, &[0.1; 7]);
        assert_eq!(m.mode, 1);
        assert_eq!(m.names[0], "left_s0");
        assert_eq!(m.names[6], "left_w2");
        assert_eq!(m.command, vec![0.1; 7]);
    }

    fn pose(p: [f64; 3], q: [f64; 4]) -> geometry_msgs::Pose {
        geometry_msgs::Pose {
            position: geometry_msgs::Point {
                x: p[0],
                y: p[1],
                z: p[2],
            },
            orientation: geometry_msgs::Quaternion {
                x: q[0],
                y: q[1],
                z: q[2],
                w: q[3],
            },
        }
    }

    #[test]
    fn poses_are_refused_unless_finite_with_a_near_unit_quaternion() {
        // A quaternion a little off unit length is normalised, not refused.
        let X = pose_from_msg(&pose([0.6, 0.3, -0.1], [0.0, 0.0, 0.0, 1.001])).unwrap();
        assert_eq!(X.translation.vector.as_slice(), &[0.6, 0.3, -0.1]);
        assert!(X.rotation.angle() < 1e-12);
        assert!(pose_from_msg(&pose([0.0; 3], [0.0; 4])).is_none());
        assert!(pose_from_msg(&pose([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])).is_none());
        assert!(pose_from_msg(&pose([0.0; 3], [f64::NAN, 0.0, 0.0, 1.0])).is_none());
    }

    #[test]
    fn images_lose_their_row_padding_and_take_the_intrinsics_from_k() {
        let model = BaxterModel::new().unwrap();
        let info = sensor_msgs::CameraInfo {
            K: [400.0, 0.0, 320.0, 0.0, 410.0, 200.0, 0.0, 0.0, 1.0],
            ..Default::default()
        };
        // 2x2 mono8 with rows padded to 4 bytes.
        let mut m = sensor_msgs::Image {
            height: 2,
            width: 2,
            encoding: "mono8".into(),
            step: 4,
            data: vec![1, 2, 0, 0, 3, 4, 0, 0],
            ..Default::default()
        };
        let img = image_from_msg(&model, Arm::Left, &m, &info, 1.5, &[0.0; 7]).unwrap();
        assert_eq!(img.data, vec![1, 2, 3, 4]);
        assert_eq!(
            (
                img.intrinsics.fx,
                img.intrinsics.fy,
                img.intrinsics.cx,
                img.intrinsics.cy
            ),
            (400.0, 410.0, 320.0, 200.0)
        );
        assert_eq!(img.stamp_s, 1.5);
        m.data.truncate(7);
        let short = image_from_msg(&model, Arm::Left, &m, &info, 1.5, &[0.0; 7]);
        assert!(matches!(short, Err(RobotError::Fault(_))), "{short:?}");
        m.encoding = "yuv422".into();
        let other = image_from_msg(&model, Arm::Left, &m, &info, 1.5, &[0.0; 7]);
        assert!(
            matches!(other, Err(RobotError::Unsupported(_))),
            "{other:?}"
        );
    }
}
