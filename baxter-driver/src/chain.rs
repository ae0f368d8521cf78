//! Serial kinematic chains: forward kinematics, geometric Jacobian, manipulability.
//!
//! A [`Chain`] is precomputed from a URDF path root → tip: the fixed transforms between
//! movable joints are folded into one isometry per joint, so forward kinematics is one
//! isometry product and one axis rotation per movable joint, with no allocation.

#![allow(non_snake_case)]

use nalgebra::{
    Isometry3, Matrix6, Matrix6xX, Translation3, Unit, UnitQuaternion, Vector3, Vector6,
};

use crate::error::KinematicsError;

/// How a movable joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about the axis; the joint value is an angle in rad.
    Revolute,
    /// Translation along the axis; the joint value is a distance in m.
    Prismatic,
}

/// One movable joint of a chain, with its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct JointInfo {
    /// Joint name as in the description (e.g. `left_s0`).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis, expressed in the joint frame (the frame given by the joint's URDF origin).
    pub axis: Unit<Vector3<f64>>,
    /// Lower position limit (rad or m). Continuous joints get -π.
    pub lower: f64,
    /// Upper position limit (rad or m). Continuous joints get +π.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s), > 0.
    pub velocity: f64,
    /// Effort limit (N·m or N) as written in the description.
    pub effort: f64,
}

/// A frame (link) rigidly attached to a chain: after `after` movable joints, at a fixed offset.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AttachedFrame {
    pub(crate) name: String,
    /// Number of movable joints between the root and this frame.
    pub(crate) after: usize,
    /// Pose of the frame in the child frame of movable joint `after - 1` (or in the root if 0).
    pub(crate) offset: Isometry3<f64>,
}

/// Index of a frame of a [`Chain`], from [`Chain::frame_id`]; cheap to copy and look up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(pub(crate) usize);

/// A serial chain from a root link to a tip link, with every link rigidly attached to it.
///
/// Poses are of the tip (or of a named frame) in the root frame, `X_RootTip`.
/// The geometric Jacobian maps joint velocities to the spatial velocity
/// `[v; ω]` of the frame's origin, both expressed in the root frame.
#[derive(Debug, Clone)]
pub struct Chain {
    pub(crate) root: String,
    pub(crate) tip: String,
    pub(crate) joints: Vec<JointInfo>,
    /// `pre[i]`: pose of joint i's frame (before its motion) in the child frame of joint i-1.
    pub(crate) pre: Vec<Isometry3<f64>>,
    pub(crate) frames: Vec<AttachedFrame>,
    pub(crate) tip_frame: usize,
}

impl Chain {
    /// Name of the root link (the frame poses are expressed in).
    pub fn root(&self) -> &str {
        &self.root
    }

    /// Name of the tip link.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// Number of movable joints (the length of every joint vector).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The movable joints, root to tip.
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// Names of the movable joints, root to tip.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Lower position limits (rad or m), root to tip.
    pub fn lower_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.lower).collect()
    }

    /// Upper position limits (rad or m), root to tip.
    pub fn upper_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.upper).collect()
    }

    /// Velocity limits (rad/s or m/s), root to tip.
    pub fn velocity_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.velocity).collect()
    }

    /// The joint vector halfway between the limits (TRAC-IK's seed).
    pub fn mid_range(&self) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| 0.5 * (j.lower + j.upper))
            .collect()
    }

    /// Names of every frame rigidly attached to the chain (links on it and fixed to them).
    pub fn frame_names(&self) -> impl Iterator<Item = &str> {
        self.frames.iter().map(|f| f.name.as_str())
    }

    /// Looks a frame up by link name.
    pub fn frame_id(&self, name: &str) -> Result<FrameId, KinematicsError> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| KinematicsError::UnknownFrame(name.to_string()))
    }

    /// The tip's frame id.
    pub fn tip_id(&self) -> FrameId {
        FrameId(self.tip_frame)
    }

    /// Number of movable joints that move the frame (0 = fixed to the root).
    pub fn frame_dof(&self, id: FrameId) -> usize {
        self.frames[id.0].after
    }

    /// Checks length and finiteness of a joint vector.
    pub fn check_joints(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() != self.joints.len() {
            return Err(KinematicsError::WrongLength {
                expected: self.joints.len(),
                got: q.len(),
            });
        }
        for (i, (&v, j)) in q.iter().zip(&self.joints).enumerate() {
            if !v.is_finite() {
                return Err(KinematicsError::NonFinite {
                    index: i,
                    name: j.name.clone(),
                    value: v,
                });
            }
        }
        Ok(())
    }

    /// Checks a joint vector and that every entry is within its position limits.
    pub fn check_limits(&self, q: &[f64]) -> Result<(), KinematicsError> {
        self.check_joints(q)?;
        for (&v, j) in q.iter().zip(&self.joints) {
            if v < j.lower || v > j.upper {
                return Err(KinematicsError::OutOfLimits {
                    name: j.name.clone(),
                    value: v,
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
        Ok(())
    }

    #[inline]
    fn motion(&self, i: usize, qi: f64) -> Isometry3<f64> {
        let j = &self.joints[i];
        match j.kind {
            JointKind::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&j.axis, qi),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(j.axis.into_inner() * qi),
                UnitQuaternion::identity(),
            ),
        }
    }

    /// Pose of the child frame of the first `k` movable joints, in the root frame.
    #[inline]
    fn after_joints(&self, q: &[f64], k: usize) -> Isometry3<f64> {
        let mut X = Isometry3::identity();
        for (i, &qi) in q.iter().enumerate().take(k) {
            X = X * self.pre[i] * self.motion(i, qi);
        }
        X
    }

    /// Forward kinematics of the tip: `X_RootTip`, without checking `q`.
    ///
    /// `q` must have [`Chain::dof`] finite entries; extra entries are ignored and missing
    /// ones panic. Use [`Chain::fk`] for checked input.
    #[inline]
    pub fn fk_unchecked(&self, q: &[f64]) -> Isometry3<f64> {
        let f = &self.frames[self.tip_frame];
        self.after_joints(q, f.after) * f.offset
    }

    #[inline]
    pub(crate) fn frame_pose_unchecked(&self, q: &[f64], id: FrameId) -> Isometry3<f64> {
        let f = &self.frames[id.0];
        self.after_joints(q, f.after) * f.offset
    }

    /// Forward kinematics of the tip: the pose `X_RootTip` (m, unit quaternion).
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_joints(q)?;
        Ok(self.fk_unchecked(q))
    }

    /// Forward kinematics of any attached frame: `X_RootFrame`.
    pub fn frame_pose(&self, q: &[f64], id: FrameId) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_joints(q)?;
        let f = self
            .frames
            .get(id.0)
            .ok_or_else(|| KinematicsError::UnknownFrame(format!("#{}", id.0)))?;
        Ok(self.after_joints(q, f.after) * f.offset)
    }

    /// Forward kinematics of a frame by link name: `X_RootLink`.
    pub fn link_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, KinematicsError> {
        let id = self.frame_id(link)?;
        self.frame_pose(q, id)
    }

    /// Poses of all attached frames (in [`Chain::frame_names`] order) into `out`, reusing its storage.
    pub fn all_frame_poses(
        &self,
        q: &[f64],
        out: &mut Vec<Isometry3<f64>>,
    ) -> Result<(), KinematicsError> {
        self.check_joints(q)?;
        let mut after = [Isometry3::identity(); 1].to_vec();
        after.reserve(self.dof());
        let mut X = Isometry3::identity();
        for (i, &qi) in q.iter().enumerate() {
            X = X * self.pre[i] * self.motion(i, qi);
            after.push(X);
        }
        out.clear();
        out.extend(self.frames.iter().map(|f| after[f.after] * f.offset));
        Ok(())
    }

    /// Pose of frame `id` and its Jacobian columns, written into `cols` (length ≥ dof).
    ///
    /// Allocation-free: the IK inner loop calls this.
    pub(crate) fn pose_and_jacobian_into(
        &self,
        q: &[f64],
        id: FrameId,
        cols: &mut [Vector6<f64>],
    ) -> Isometry3<f64> {
        let f = &self.frames[id.0];
        // Joint origins and axes in the root frame, reusing `cols` as scratch:
        // top = origin p_i, bottom = axis z_i, until the frame's position is known.
        let mut X = Isometry3::identity();
        for i in 0..f.after {
            let Xj = X * self.pre[i];
            let z = Xj.rotation * self.joints[i].axis.into_inner();
            let p = Xj.translation.vector;
            cols[i] = Vector6::new(p.x, p.y, p.z, z.x, z.y, z.z);
            X = Xj * self.motion(i, q[i]);
        }
        let X_F = X * f.offset;
        let p_F = X_F.translation.vector;
        for (c, j) in cols.iter_mut().zip(&self.joints).take(f.after) {
            let p = Vector3::new(c[0], c[1], c[2]);
            let z = Vector3::new(c[3], c[4], c[5]);
            *c = match j.kind {
                JointKind::Revolute => {
                    let v = z.cross(&(p_F - p));
                    Vector6::new(v.x, v.y, v.z, z.x, z.y, z.z)
                }
                JointKind::Prismatic => Vector6::new(z.x, z.y, z.z, 0.0, 0.0, 0.0),
            };
        }
        for c in cols.iter_mut().take(self.dof()).skip(f.after) {
            *c = Vector6::zeros();
        }
        X_F
    }

    /// Geometric Jacobian of the tip (6 × dof): rows `[v; ω]` of the tip origin, in the root frame.
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.frame_jacobian(q, self.tip_id())
    }

    /// Geometric Jacobian of any attached frame (6 × dof; columns of joints that do not move
    /// the frame are zero), expressed in the root frame.
    pub fn frame_jacobian(
        &self,
        q: &[f64],
        id: FrameId,
    ) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.check_joints(q)?;
        if id.0 >= self.frames.len() {
            return Err(KinematicsError::UnknownFrame(format!("#{}", id.0)));
        }
        let mut cols = vec![Vector6::zeros(); self.dof()];
        self.pose_and_jacobian_into(q, id, &mut cols);
        Ok(Matrix6xX::from_columns(&cols))
    }

    /// Yoshikawa's manipulability `sqrt(det(J Jᵀ))` of the tip (units mixed: m and rad).
    ///
    /// Zero at a singularity; for chains with fewer than 6 joints it is always 0.
    pub fn manipulability(&self, q: &[f64]) -> Result<f64, KinematicsError> {
        self.check_joints(q)?;
        let mut cols = vec![Vector6::zeros(); self.dof()];
        self.pose_and_jacobian_into(q, self.tip_id(), &mut cols);
        let mut JJt = Matrix6::zeros();
        for c in &cols {
            JJt += c * c.transpose();
        }
        Ok(JJt.determinant().max(0.0).sqrt())
    }
}

/// Six-vector pose error `[p_target − p; log(R_target Rᵀ)]` in the root frame (m, rad).
pub(crate) fn pose_error(X_target: &Isometry3<f64>, X: &Isometry3<f64>) -> Vector6<f64> {
    let dp = X_target.translation.vector - X.translation.vector;
    let dr = (X_target.rotation * X.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Position and orientation distance between two poses: (|Δp| in m, rotation angle in rad).
#[allow(non_snake_case)]
pub fn pose_distance(X_A: &Isometry3<f64>, X_B: &Isometry3<f64>) -> (f64, f64) {
    let dp = (X_A.translation.vector - X_B.translation.vector).norm();
    (dp, X_A.rotation.angle_to(&X_B.rotation))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_error_is_translation_and_rotation_vector() {
        let X = Isometry3::translation(0.1, 0.2, 0.3);
        let X_t = Isometry3::new(Vector3::new(0.2, 0.2, 0.3), Vector3::new(0.0, 0.0, 0.25));
        let e = pose_error(&X_t, &X);
        assert!((e - Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.25)).norm() < 1e-12);
    }
}
