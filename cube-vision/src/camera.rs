//! The camera model: pinhole intrinsics, plumb-bob (Brown-Conrady) distortion, and the camera's
//! pose `X_WC` in the world.
//!
//! Conventions follow OpenCV: the camera frame C has x right, y down and z forward (along the
//! optical axis); the pixel with integer index `(u, v)` has its centre at the continuous
//! coordinate `(u, v)`.

#![allow(non_snake_case)]

use nalgebra::{
    Isometry3, Matrix3, Matrix4, Point2, Point3, Rotation3, Translation3, UnitQuaternion, Vector2,
    Vector3,
};

/// Why a camera description or a camera query was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CameraError {
    /// A parameter is out of range or not finite.
    #[error("camera parameter {name} is invalid: got {value}, expected {expected}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The value that was given (formatted).
        value: String,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A list of numbers had the wrong length.
    #[error("camera field {name} has {got} numbers, expected {expected}")]
    WrongLength {
        /// Which field.
        name: &'static str,
        /// How many numbers were given.
        got: usize,
        /// How many were expected (as text, e.g. "5" or "0 or 5").
        expected: &'static str,
    },
    /// `X_WC` is not a rigid transform (rotation part not orthonormal with determinant +1, or the
    /// bottom row is not `0 0 0 1`).
    #[error("X_WC is not a rigid transform: {0}")]
    NotRigid(String),
    /// The ROS distortion model is not one this crate implements.
    #[error(
        "distortion model {0:?} is not supported, expected \"plumb_bob\" (or an empty string with no coefficients)"
    )]
    UnsupportedDistortionModel(String),
    /// The point lies on or behind the camera's image plane (z <= 0 in C), so it has no pixel.
    #[error("point is behind the camera (z_C = {z_C} m, expected > 0)")]
    BehindCamera {
        /// The point's depth in the camera frame, in metres.
        z_C: f64,
    },
    /// The iterative inversion of the distortion did not converge for this pixel (it lies where
    /// the distortion polynomial is not invertible, typically far outside the calibrated field).
    #[error("undistortion did not converge for pixel ({u}, {v})")]
    UndistortionDiverged {
        /// Pixel column.
        u: f64,
        /// Pixel row.
        v: f64,
    },
    /// The pixel's ray is parallel to the requested plane or meets it behind the camera.
    #[error(
        "ray through pixel ({u}, {v}) does not meet the plane z_W = {z} m in front of the camera"
    )]
    RayMissesPlane {
        /// Pixel column.
        u: f64,
        /// Pixel row.
        v: f64,
        /// Plane height in W, metres.
        z: f64,
    },
}

/// Pinhole intrinsics in pixels: `u = fx * x + skew * y + cx`, `v = fy * y + cy` for
/// distorted normalised coordinates `(x, y)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Intrinsics {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point column, pixels.
    pub cx: f64,
    /// Principal point row, pixels.
    pub cy: f64,
    /// Skew (`K[0][1]`), pixels; 0 for every real camera.
    pub skew: f64,
}

/// Plumb-bob distortion coefficients `(k1, k2, p1, p2, k3)`, OpenCV's and ROS's order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Distortion {
    /// Radial r^2 coefficient.
    pub k1: f64,
    /// Radial r^4 coefficient.
    pub k2: f64,
    /// First tangential coefficient.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
    /// Radial r^6 coefficient.
    pub k3: f64,
}

impl Distortion {
    /// Applies the distortion to undistorted normalised coordinates `(x, y)` = `(X/Z, Y/Z)`.
    pub fn distort(&self, p: Vector2<f64>) -> Vector2<f64> {
        let (x, y) = (p.x, p.y);
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        Vector2::new(
            x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x),
            y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y,
        )
    }

    /// Inverts [`Distortion::distort`] by Newton's method (from the distorted point as the
    /// first guess). Returns `None` when it does not converge to 1e-13 within 50 steps or
    /// converges onto the folded-back branch of the polynomial (where the radial map no longer
    /// grows with the radius).
    pub fn undistort(&self, pd: Vector2<f64>) -> Option<Vector2<f64>> {
        let mut p = pd;
        for _ in 0..50 {
            let (x, y) = (p.x, p.y);
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
            let dradial = self.k1 + r2 * (2.0 * self.k2 + 3.0 * self.k3 * r2); // d radial / d r2
            let f = self.distort(p) - pd;
            if !(f.x.is_finite() && f.y.is_finite()) {
                return None;
            }
            if f.norm_squared() < 1e-26 {
                // Only the branch where the radial map still grows outward is physical; beyond
                // it the lens folds points back and the "solution" is an artefact.
                let monotone = radial > 0.0 && radial + 2.0 * r2 * dradial > 0.0;
                return monotone.then_some(p);
            }
            let j00 = radial + x * dradial * 2.0 * x + 2.0 * self.p1 * y + 6.0 * self.p2 * x;
            let j01 = x * dradial * 2.0 * y + 2.0 * self.p1 * x + 2.0 * self.p2 * y;
            let j10 = y * dradial * 2.0 * x + 2.0 * self.p1 * x + 2.0 * self.p2 * y;
            let j11 = radial + y * dradial * 2.0 * y + 6.0 * self.p1 * y + 2.0 * self.p2 * x;
            let det = j00 * j11 - j01 * j10;
            if det.abs() < 1e-12 {
                return None;
            }
            p -= Vector2::new(
                (j11 * f.x - j01 * f.y) / det,
                (-j10 * f.x + j00 * f.y) / det,
            );
        }
        None
    }
}

/// The fields of a ROS `sensor_msgs/CameraInfo` message this crate uses.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CameraInfo {
    /// Image width, pixels (full sensor resolution before binning).
    pub width: u32,
    /// Image height, pixels (full sensor resolution before binning).
    pub height: u32,
    /// `"plumb_bob"`, or `""` when `d` is empty.
    pub distortion_model: String,
    /// Distortion coefficients `(k1, k2, p1, p2, k3)`, or empty for none.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major.
    pub k: [f64; 9],
    /// Horizontal binning (0 and 1 both mean none).
    pub binning_x: u32,
    /// Vertical binning (0 and 1 both mean none).
    pub binning_y: u32,
}

/// A camera described the way the JSON camera file lays it out: `width`, `height`, `K` (9 numbers,
/// row-major), `D` (5 plumb-bob coefficients) and `X_WC` (16 numbers, row-major homogeneous
/// transform, translation in metres). Convert with [`Camera::from_file_fields`].
///
/// Available with the `serde` feature, which also derives its `Serialize`/`Deserialize`.
#[cfg(feature = "serde")]
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraFile {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Intrinsic matrix, row-major.
    pub K: Vec<f64>,
    /// Plumb-bob coefficients `(k1, k2, p1, p2, k3)`.
    pub D: Vec<f64>,
    /// Pose of the camera in the world, row-major 4x4.
    pub X_WC: Vec<f64>,
}

/// A calibrated camera placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    width: u32,
    height: u32,
    intrinsics: Intrinsics,
    distortion: Distortion,
    X_WC: Isometry3<f64>,
}

fn finite(name: &'static str, v: f64) -> Result<f64, CameraError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CameraError::InvalidParameter {
            name,
            value: format!("{v}"),
            expected: "a finite number",
        })
    }
}

impl Camera {
    /// Builds a camera, checking that every number is finite, the image is non-empty and the focal
    /// lengths are positive.
    pub fn new(
        width: u32,
        height: u32,
        intrinsics: Intrinsics,
        distortion: Distortion,
        X_WC: Isometry3<f64>,
    ) -> Result<Self, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::InvalidParameter {
                name: "width x height",
                value: format!("{width}x{height}"),
                expected: "both > 0",
            });
        }
        for (name, v) in [("fx", intrinsics.fx), ("fy", intrinsics.fy)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CameraError::InvalidParameter {
                    name,
                    value: format!("{v}"),
                    expected: "> 0 and finite",
                });
            }
        }
        finite("cx", intrinsics.cx)?;
        finite("cy", intrinsics.cy)?;
        finite("skew", intrinsics.skew)?;
        for (name, v) in [
            ("k1", distortion.k1),
            ("k2", distortion.k2),
            ("p1", distortion.p1),
            ("p2", distortion.p2),
            ("k3", distortion.k3),
        ] {
            finite(name, v)?;
        }
        let m = X_WC.to_homogeneous();
        if m.iter().any(|v| !v.is_finite()) {
            return Err(CameraError::NotRigid(
                "X_WC contains a non-finite number".into(),
            ));
        }
        Ok(Self {
            width,
            height,
            intrinsics,
            distortion,
            X_WC,
        })
    }

    /// The camera in the layout of the JSON camera file: the inverse of
    /// [`Camera::from_file_fields`] (`K` and `X_WC` row-major, `D` as `(k1, k2, p1, p2, k3)`).
    /// Available with the `serde` feature.
    #[cfg(feature = "serde")]
    pub fn to_file_fields(&self) -> CameraFile {
        let k = &self.intrinsics;
        let d = &self.distortion;
        let m = self.X_WC.to_homogeneous();
        CameraFile {
            width: self.width,
            height: self.height,
            K: vec![k.fx, k.skew, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
            D: vec![d.k1, d.k2, d.p1, d.p2, d.k3],
            X_WC: (0..16).map(|i| m[(i / 4, i % 4)]).collect(),
        }
    }

    /// Builds a camera from `K` (9, row-major), `D` (5) and `X_WC` (16, row-major) as they appear
    /// in the JSON camera file. `K` must have bottom row `0 0 1` and `K[1][0] = 0`; `X_WC` must be
    /// rigid to 1e-6 (it is then re-orthonormalised). Available with the `serde` feature.
    #[cfg(feature = "serde")]
    pub fn from_file_fields(file: &CameraFile) -> Result<Self, CameraError> {
        let k = &file.K;
        if k.len() != 9 {
            return Err(CameraError::WrongLength {
                name: "K",
                got: k.len(),
                expected: "9",
            });
        }
        if file.D.len() != 5 {
            return Err(CameraError::WrongLength {
                name: "D",
                got: file.D.len(),
                expected: "5",
            });
        }
        if file.X_WC.len() != 16 {
            return Err(CameraError::WrongLength {
                name: "X_WC",
                got: file.X_WC.len(),
                expected: "16",
            });
        }
        let intrinsics = intrinsics_from_k(k)?;
        let d = &file.D;
        let distortion = Distortion {
            k1: d[0],
            k2: d[1],
            p1: d[2],
            p2: d[3],
            k3: d[4],
        };
        let X_WC = isometry_from_row_major(&file.X_WC)?;
        Self::new(file.width, file.height, intrinsics, distortion, X_WC)
    }

    /// Builds a camera from ROS `sensor_msgs/CameraInfo` fields and the camera pose `X_WC`
    /// (which ROS keeps in tf, not in the message). Binning divides the image size and the
    /// intrinsics, as ROS specifies.
    pub fn from_camera_info(info: &CameraInfo, X_WC: Isometry3<f64>) -> Result<Self, CameraError> {
        let distortion = match (info.distortion_model.as_str(), info.d.len()) {
            (_, 0) if info.distortion_model.is_empty() || info.distortion_model == "plumb_bob" => {
                Distortion::default()
            }
            ("plumb_bob", 5) => {
                let d = &info.d;
                Distortion {
                    k1: d[0],
                    k2: d[1],
                    p1: d[2],
                    p2: d[3],
                    k3: d[4],
                }
            }
            ("plumb_bob", n) => {
                return Err(CameraError::WrongLength {
                    name: "D",
                    got: n,
                    expected: "0 or 5",
                });
            }
            (m, _) => return Err(CameraError::UnsupportedDistortionModel(m.to_string())),
        };
        let mut intrinsics = intrinsics_from_k(&info.k)?;
        let bx = info.binning_x.max(1);
        let by = info.binning_y.max(1);
        if bx > 1 || by > 1 {
            // ROS: binned pixel = full-res pixel / binning, about the pixel-corner origin.
            let (sx, sy) = (1.0 / f64::from(bx), 1.0 / f64::from(by));
            intrinsics.fx *= sx;
            intrinsics.skew *= sx;
            intrinsics.cx = (intrinsics.cx + 0.5) * sx - 0.5;
            intrinsics.fy *= sy;
            intrinsics.cy = (intrinsics.cy + 0.5) * sy - 0.5;
        }
        Self::new(
            info.width / bx,
            info.height / by,
            intrinsics,
            distortion,
            X_WC,
        )
    }

    /// Image width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The pinhole intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }
    /// The distortion coefficients.
    pub fn distortion(&self) -> &Distortion {
        &self.distortion
    }
    /// Pose of the camera frame C in the world W.
    pub fn X_WC(&self) -> &Isometry3<f64> {
        &self.X_WC
    }
    /// The same camera moved to a new pose `X_WC`.
    pub fn with_pose(&self, X_WC: Isometry3<f64>) -> Self {
        Self {
            X_WC,
            ..self.clone()
        }
    }

    /// Pixel of the undistorted normalised coordinates `(x, y)` after applying distortion.
    pub fn normalized_to_pixel(&self, p: Vector2<f64>) -> Point2<f64> {
        let d = self.distortion.distort(p);
        let k = &self.intrinsics;
        Point2::new(k.fx * d.x + k.skew * d.y + k.cx, k.fy * d.y + k.cy)
    }

    /// Undistorted normalised coordinates `(X/Z, Y/Z)` of a pixel.
    pub fn pixel_to_normalized(&self, px: Point2<f64>) -> Result<Vector2<f64>, CameraError> {
        let k = &self.intrinsics;
        let yd = (px.y - k.cy) / k.fy;
        let xd = (px.x - k.cx - k.skew * yd) / k.fx;
        self.distortion
            .undistort(Vector2::new(xd, yd))
            .ok_or(CameraError::UndistortionDiverged { u: px.x, v: px.y })
    }

    /// Pixel of a point given in the camera frame, `p_CQ` in metres.
    pub fn project_C(&self, p_CQ: &Point3<f64>) -> Result<Point2<f64>, CameraError> {
        if p_CQ.z.is_nan() || p_CQ.z <= 0.0 {
            return Err(CameraError::BehindCamera { z_C: p_CQ.z });
        }
        Ok(self.normalized_to_pixel(Vector2::new(p_CQ.x / p_CQ.z, p_CQ.y / p_CQ.z)))
    }

    /// Pixel of a point given in the world frame, `p_WQ` in metres.
    pub fn project(&self, p_WQ: &Point3<f64>) -> Result<Point2<f64>, CameraError> {
        self.project_C(&self.X_WC.inverse_transform_point(p_WQ))
    }

    /// The viewing ray of a pixel: its origin (the camera centre) and unit direction, both in W.
    pub fn ray_W(&self, px: Point2<f64>) -> Result<(Point3<f64>, Vector3<f64>), CameraError> {
        let n = self.pixel_to_normalized(px)?;
        let v_C = Vector3::new(n.x, n.y, 1.0).normalize();
        Ok((
            Point3::from(self.X_WC.translation.vector),
            self.X_WC.rotation * v_C,
        ))
    }

    /// Where the ray of a pixel meets the horizontal plane `z_W = z` (metres), in W. Fails when
    /// the ray is parallel to the plane (within 1e-9 of its direction) or meets it behind the camera.
    pub fn intersect_plane_z(&self, px: Point2<f64>, z: f64) -> Result<Point3<f64>, CameraError> {
        let (o, d) = self.ray_W(px)?;
        intersect_ray_plane_z(&o, &d, z).ok_or(CameraError::RayMissesPlane {
            u: px.x,
            v: px.y,
            z,
        })
    }

    /// Whether a continuous pixel coordinate lies inside the image (pixel centres 0..width-1).
    pub fn contains(&self, px: Point2<f64>) -> bool {
        px.x >= -0.5
            && px.y >= -0.5
            && px.x < f64::from(self.width) - 0.5
            && px.y < f64::from(self.height) - 0.5
    }
}

/// Intersection of the ray `o + t d` (t > 0) with the plane `z_W = z`, or `None`.
pub(crate) fn intersect_ray_plane_z(
    o: &Point3<f64>,
    d: &Vector3<f64>,
    z: f64,
) -> Option<Point3<f64>> {
    if d.z.abs() < 1e-9 {
        return None;
    }
    let t = (z - o.z) / d.z;
    (t > 0.0 && t.is_finite()).then(|| o + d * t)
}

fn intrinsics_from_k(k: &[f64]) -> Result<Intrinsics, CameraError> {
    if k.iter().any(|v| !v.is_finite()) {
        return Err(CameraError::InvalidParameter {
            name: "K",
            value: format!("{k:?}"),
            expected: "9 finite numbers",
        });
    }
    if k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
        return Err(CameraError::InvalidParameter {
            name: "K",
            value: format!("{k:?}"),
            expected: "an upper-triangular camera matrix [fx s cx; 0 fy cy; 0 0 1]",
        });
    }
    Ok(Intrinsics {
        fx: k[0],
        skew: k[1],
        cx: k[2],
        fy: k[4],
        cy: k[5],
    })
}

/// Converts a row-major 4x4 homogeneous transform into an isometry, rejecting anything that is
/// not rigid to 1e-6.
pub fn isometry_from_row_major(m: &[f64]) -> Result<Isometry3<f64>, CameraError> {
    if m.len() != 16 {
        return Err(CameraError::WrongLength {
            name: "X_WC",
            got: m.len(),
            expected: "16",
        });
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(CameraError::NotRigid("contains a non-finite number".into()));
    }
    let h = Matrix4::from_row_slice(m);
    if h[(3, 0)] != 0.0 || h[(3, 1)] != 0.0 || h[(3, 2)] != 0.0 || h[(3, 3)] != 1.0 {
        return Err(CameraError::NotRigid(format!(
            "bottom row is [{}, {}, {}, {}], expected [0, 0, 0, 1]",
            h[(3, 0)],
            h[(3, 1)],
            h[(3, 2)],
            h[(3, 3)]
        )));
    }
    let r: Matrix3<f64> = h.fixed_view::<3, 3>(0, 0).into_owned();
    let err = (r.transpose() * r - Matrix3::identity()).abs().max();
    if err > 1e-6 || r.determinant() < 0.0 {
        return Err(CameraError::NotRigid(format!(
            "rotation block deviates from orthonormal by {err:.2e} (det {:.6}), expected <= 1e-6 and det +1",
            r.determinant()
        )));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(h[(0, 3)], h[(1, 3)], h[(2, 3)]),
        rot,
    ))
}

/// A camera pose `X_WC` looking from `p_WCam` at `p_WTarget`, with the image x axis as close as
/// possible to `x_hint_W` (for example the world x axis). Returns `None` when the viewing
/// direction is parallel to the hint or the two points coincide.
pub fn look_at(
    p_WCam: &Point3<f64>,
    p_WTarget: &Point3<f64>,
    x_hint_W: &Vector3<f64>,
) -> Option<Isometry3<f64>> {
    let z = (p_WTarget - p_WCam).try_normalize(1e-12)?;
    let x = (x_hint_W - z * z.dot(x_hint_W)).try_normalize(1e-9)?;
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Some(Isometry3::from_parts(
        Translation3::from(p_WCam.coords),
        UnitQuaternion::from_rotation_matrix(&r),
    ))
}
