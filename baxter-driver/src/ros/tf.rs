//! Frames from `/tf`: the latest transform of each child frame, and look-ups along the tree
//! between any two frames (as tf2's buffer does for the newest data).
//!
//! Each `/tf` transform says where a child frame C is in its parent P, `X_PC`. A frame has one
//! parent, so the frames form a forest; the pose of `source` S in `target` T is
//! `X_TS = X_AT⁻¹ · X_AS` through their lowest common ancestor A.
//!
//! ```
//! use std::time::Instant;
//! use baxter_driver::ros::tf::TfTree;
//! use nalgebra::{Isometry3, Vector3};
//!
//! let mut tf = TfTree::new();
//! let now = Instant::now();
//! // A tag seen by the head camera, the camera on the robot's base.
//! tf.insert("base", "head_camera", Isometry3::translation(0.1, 0.0, 0.6), now).unwrap();
//! tf.insert("/head_camera", "tag_3", Isometry3::translation(0.5, 0.2, -0.7), now).unwrap();
//! let X_BT = tf.lookup("base", "tag_3", None).unwrap();
//! assert!((X_BT.translation.vector - Vector3::new(0.6, 0.2, -0.1)).norm() < 1e-12);
//! assert!(tf.lookup("base", "tag_9", None).is_err());
//! ```

use std::collections::HashMap;
use std::time::Instant;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use thiserror::Error;

use super::msgs::geometry_msgs;

/// Why a transform could not be looked up or stored.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TfError {
    /// No transform names this frame (as child or parent).
    #[error("frame `{frame}` has not been published on /tf; frames known: [{}]", known.join(", "))]
    UnknownFrame {
        /// The frame asked for.
        frame: String,
        /// The frames that are known, sorted.
        known: Vec<String>,
    },
    /// Both frames are known but in different trees.
    #[error("frames `{target}` and `{source_frame}` are not connected by /tf transforms")]
    NotConnected {
        /// Target frame.
        target: String,
        /// Source frame.
        source_frame: String,
    },
    /// A transform on the chain arrived before the time asked for.
    #[error("the transform {parent} -> {child} is older than required (waiting for a newer one)")]
    Stale {
        /// Parent frame of the stale transform.
        parent: String,
        /// Its child frame.
        child: String,
    },
    /// The parent links loop.
    #[error("the /tf parents of `{frame}` form a loop")]
    Cycle {
        /// A frame on the loop.
        frame: String,
    },
    /// A transform that is not a rigid motion, or a frame pair that is not allowed.
    #[error("transform {parent} -> {child} refused: {reason}")]
    BadTransform {
        /// Parent frame.
        parent: String,
        /// Child frame.
        child: String,
        /// What is wrong and what was expected.
        reason: String,
    },
}

/// tf2's frame name: without a leading `/` (ROS1 tf accepted `/base` for `base`).
pub fn frame_name(name: &str) -> &str {
    name.trim_start_matches('/')
}

#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    X_PC: Isometry3<f64>,
    received: Instant,
}

/// The newest transform of every child frame seen on `/tf`.
#[derive(Debug, Clone, Default)]
pub struct TfTree {
    edges: HashMap<String, Edge>,
}

impl TfTree {
    /// An empty tree.
    pub fn new() -> Self {
        Self::default()
    }

    /// Stores `X_PC`, the pose of `child` in `parent`, received at `received`; replaces the
    /// child's previous transform (a child has one parent, the latest).
    ///
    /// # Errors
    /// [`TfError::BadTransform`] for empty names, a frame its own parent, or a non-finite pose.
    pub fn insert(
        &mut self,
        parent: &str,
        child: &str,
        X_PC: Isometry3<f64>,
        received: Instant,
    ) -> Result<(), TfError> {
        let (parent, child) = (frame_name(parent), frame_name(child));
        let bad = |reason: &str| TfError::BadTransform {
            parent: parent.to_string(),
            child: child.to_string(),
            reason: reason.to_string(),
        };
        if parent.is_empty() || child.is_empty() {
            return Err(bad("frame names must not be empty"));
        }
        if parent == child {
            return Err(bad("a frame cannot be its own parent"));
        }
        let finite = X_PC.translation.vector.iter().all(|v| v.is_finite())
            && X_PC.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(bad("the pose is not finite"));
        }
        self.edges.insert(
            child.to_string(),
            Edge {
                parent: parent.to_string(),
                X_PC,
                received,
            },
        );
        Ok(())
    }

    /// Every frame named by a stored transform, sorted.
    pub fn frames(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .edges
            .iter()
            .flat_map(|(c, e)| [c.clone(), e.parent.clone()])
            .collect();
        v.sort();
        v.dedup();
        v
    }

    fn known(&self, frame: &str) -> bool {
        self.edges.contains_key(frame) || self.edges.values().any(|e| e.parent == frame)
    }

    /// `frame`'s ancestors from itself up to its root, each with the pose of `frame` in it.
    fn ancestors(&self, frame: &str) -> Result<Vec<(String, Isometry3<f64>)>, TfError> {
        let mut out = vec![(frame.to_string(), Isometry3::identity())];
        let mut current = frame.to_string();
        while let Some(e) = self.edges.get(&current) {
            if out.len() > self.edges.len() {
                return Err(TfError::Cycle {
                    frame: frame.to_string(),
                });
            }
            let X = e.X_PC * out[out.len() - 1].1;
            out.push((e.parent.clone(), X));
            current = e.parent.clone();
        }
        Ok(out)
    }

    /// The pose of `source` in `target`, `X_TS`; with `newer_than`, every transform used must
    /// have been received at or after it.
    ///
    /// # Errors
    /// [`TfError::UnknownFrame`] naming a frame never published, [`TfError::NotConnected`],
    /// [`TfError::Stale`] or [`TfError::Cycle`].
    pub fn lookup(
        &self,
        target: &str,
        source: &str,
        newer_than: Option<Instant>,
    ) -> Result<Isometry3<f64>, TfError> {
        let (target, source) = (frame_name(target), frame_name(source));
        for f in [source, target] {
            if !self.known(f) {
                return Err(TfError::UnknownFrame {
                    frame: f.to_string(),
                    known: self.frames(),
                });
            }
        }
        let up_s = self.ancestors(source)?;
        let up_t = self.ancestors(target)?;
        let Some((i_s, i_t)) = up_s
            .iter()
            .enumerate()
            .find_map(|(i, (a, _))| up_t.iter().position(|(b, _)| b == a).map(|j| (i, j)))
        else {
            return Err(TfError::NotConnected {
                target: target.to_string(),
                source_frame: source.to_string(),
            });
        };
        if let Some(t) = newer_than {
            for path in [&up_s[..i_s], &up_t[..i_t]] {
                for (child, _) in path {
                    let e = &self.edges[child];
                    if e.received < t {
                        return Err(TfError::Stale {
                            parent: e.parent.clone(),
                            child: child.clone(),
                        });
                    }
                }
            }
        }
        Ok(up_t[i_t].1.inverse() * up_s[i_s].1)
    }
}

/// A `geometry_msgs/Transform` as an isometry.
///
/// # Errors
/// A message when a value is not finite or the quaternion is far from unit length (norm
/// outside [0.9, 1.1]); a near-unit quaternion is renormalised.
pub fn isometry_from_msg(t: &geometry_msgs::Transform) -> Result<Isometry3<f64>, String> {
    let (p, r) = (&t.translation, &t.rotation);
    let v = [p.x, p.y, p.z, r.x, r.y, r.z, r.w];
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("non-finite values {v:?}; expected finite numbers"));
    }
    let q = Quaternion::new(r.w, r.x, r.y, r.z);
    if !(0.9..=1.1).contains(&q.norm()) {
        return Err(format!(
            "rotation quaternion has norm {:.4}; expected a unit quaternion",
            q.norm()
        ));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(p.x, p.y, p.z),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// An isometry as a `geometry_msgs/Transform`.
pub fn msg_from_isometry(X: &Isometry3<f64>) -> geometry_msgs::Transform {
    let (t, r) = (X.translation.vector, X.rotation);
    geometry_msgs::Transform {
        translation: geometry_msgs::Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        rotation: geometry_msgs::Quaternion {
            x: r.i,
            y: r.j,
            z: r.k,
            w: r.w,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use proptest::prelude::*;
    use std::time::Duration;

    fn iso(v: [f64; 6]) -> Isometry3<f64> {
        Isometry3::new(
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        )
    }

    #[test]
    fn lookup_goes_through_the_common_ancestor() {
        let now = Instant::now();
        let mut tf = TfTree::new();
        let X_BA = iso([0.5, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let X_AC = Isometry3::translation(0.0, 0.1, 0.0);
        let X_BD = Isometry3::translation(0.0, 0.0, 0.3);
        tf.insert("base", "a", X_BA, now).unwrap();
        tf.insert("a", "c", X_AC, now).unwrap();
        tf.insert("/base", "/d", X_BD, now).unwrap();
        // c is at (0.5 - 0.1, 0, 0) in base (a turned a quarter about z).
        let X_BC = tf.lookup("base", "c", None).unwrap();
        assert!((X_BC.translation.vector - Vector3::new(0.4, 0.0, 0.0)).norm() < 1e-12);
        let X_DC = tf.lookup("d", "c", None).unwrap();
        assert!((X_DC.translation.vector - Vector3::new(0.4, 0.0, -0.3)).norm() < 1e-12);
        assert_eq!(tf.lookup("c", "c", None).unwrap(), Isometry3::identity());
        assert_eq!(tf.frames(), ["a", "base", "c", "d"]);
    }

    #[test]
    fn unknown_disconnected_stale_and_bad_are_typed() {
        let t0 = Instant::now();
        let mut tf = TfTree::new();
        tf.insert("base", "box", Isometry3::identity(), t0).unwrap();
        tf.insert("world", "tag", Isometry3::identity(), t0)
            .unwrap();
        let e = tf.lookup("base", "pawn", None).unwrap_err();
        assert!(matches!(&e, TfError::UnknownFrame { frame, .. } if frame == "pawn"));
        assert!(
            e.to_string()
                .contains("frames known: [base, box, tag, world]"),
            "{e}"
        );
        assert!(matches!(
            tf.lookup("base", "tag", None),
            Err(TfError::NotConnected { .. })
        ));
        let later = t0 + Duration::from_millis(10);
        assert_eq!(
            tf.lookup("base", "box", Some(later)),
            Err(TfError::Stale {
                parent: "base".into(),
                child: "box".into()
            })
        );
        tf.insert("base", "box", Isometry3::identity(), later)
            .unwrap();
        assert!(tf.lookup("base", "box", Some(later)).is_ok());
        assert!(matches!(
            tf.insert("box", "box", Isometry3::identity(), t0),
            Err(TfError::BadTransform { .. })
        ));
        assert!(tf.insert("", "x", Isometry3::identity(), t0).is_err());
        let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
        assert!(tf.insert("base", "x", nan, t0).is_err());
        // A loop: box -> base -> box.
        tf.insert("box", "base", Isometry3::identity(), t0).unwrap();
        assert!(matches!(
            tf.lookup("base", "box", None),
            Err(TfError::Cycle { .. })
        ));
    }

    #[test]
    fn messages_round_trip_and_bad_quaternions_are_refused() {
        let X = iso([0.3, -0.2, 0.1, 0.4, -0.5, 0.6]);
        let m = msg_from_isometry(&X);
        let back = isometry_from_msg(&m).unwrap();
        assert!((back.translation.vector - X.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&X.rotation) < 1e-12);
        let mut zero = m.clone();
        zero.rotation = geometry_msgs::Quaternion::default();
        assert!(
            isometry_from_msg(&zero)
                .unwrap_err()
                .contains("norm 0.0000")
        );
        let mut nan = m;
        nan.translation.x = f64::NAN;
        assert!(isometry_from_msg(&nan).unwrap_err().contains("non-finite"));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// X_TS · X_ST = identity and the chain agrees with multiplying the transforms.
        #[test]
        fn lookups_compose_and_invert(
            a in proptest::array::uniform6(-1.0f64..1.0),
            b in proptest::array::uniform6(-1.0f64..1.0),
            c in proptest::array::uniform6(-1.0f64..1.0),
        ) {
            let now = Instant::now();
            let mut tf = TfTree::new();
            tf.insert("r", "a", iso(a), now).unwrap();
            tf.insert("a", "b", iso(b), now).unwrap();
            tf.insert("r", "c", iso(c), now).unwrap();
            let X_CB = tf.lookup("c", "b", None).unwrap();
            let want = iso(c).inverse() * iso(a) * iso(b);
            prop_assert!((X_CB.translation.vector - want.translation.vector).norm() < 1e-9);
            prop_assert!(X_CB.rotation.angle_to(&want.rotation) < 1e-9);
            let X_BC = tf.lookup("b", "c", None).unwrap();
            let id = X_CB * X_BC;
            prop_assert!(id.translation.vector.norm() < 1e-9);
            prop_assert!(id.rotation.angle() < 1e-9);
        }
    }
}
