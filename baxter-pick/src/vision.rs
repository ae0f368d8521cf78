//! The cube in a camera image as the object's pose.
//!
//! cube-vision works in a world frame W given by the camera's pose `X_WC`. Here the camera's
//! pose is always given in Baxter's `base` frame B (the hand camera's from FK and its mount),
//! so W = B and cube-vision's `p_WCube` is the cube's centre in base.

use baxter_driver::robot::ImageEncoding;
use cube_vision::{Camera, Distortion, Intrinsics, LocateConfig, LocateError};
use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::error::PickError;

/// A robot's camera image as cube-vision's image and camera: the intrinsics it came with, no
/// distortion (Baxter's `camera_info` for rectified use), and its `X_BC` as the camera's pose
/// (W = B).
///
/// # Errors
/// [`PickError::BadParameter`] for an image whose size, encoding or intrinsics cube-vision
/// cannot use.
pub fn vision_input(img: &baxter_driver::Image) -> Result<(image::RgbImage, Camera), PickError> {
    let bad = |m: String| PickError::BadParameter(format!("hand camera image: {m}"));
    let n = img.width as usize * img.height as usize;
    let bpp = img.encoding.bytes_per_pixel();
    if img.data.len() != n * bpp {
        return Err(bad(format!(
            "{}x{} with {} bytes, expected {}",
            img.width,
            img.height,
            img.data.len(),
            n * bpp
        )));
    }
    let rgb: Vec<u8> = match img.encoding {
        ImageEncoding::Rgb8 => img.data.clone(),
        ImageEncoding::Bgra8 => img
            .data
            .chunks_exact(4)
            .flat_map(|p| [p[2], p[1], p[0]])
            .collect(),
        ImageEncoding::Mono8 => img.data.iter().flat_map(|&v| [v, v, v]).collect(),
        other => return Err(bad(format!("encoding {other:?} is not supported"))),
    };
    let image = image::RgbImage::from_raw(img.width, img.height, rgb)
        .ok_or_else(|| bad("buffer does not match its size".into()))?;
    let k = &img.intrinsics;
    let camera = Camera::new(
        img.width,
        img.height,
        Intrinsics {
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
            skew: 0.0,
        },
        Distortion::default(),
        img.X_BC,
    )
    .map_err(|e| bad(e.to_string()))?;
    Ok((image, camera))
}

/// The pose of a cube mesh's frame O from a located cube: the centre of the mesh's bounding
/// box `p_OCentre` goes to the located centre `p_BCube`, rotated by `yaw` (rad) about base z.
pub fn cube_pose(p_BCube: &Point3<f64>, yaw: f64, p_OCentre: &Point3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(p_BCube.coords),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    ) * Translation3::from(-p_OCentre.coords)
}

/// A cube located in an image: the cube mesh's pose `X_BO`, the cube's centre `p_BCube`
/// (m, base) and its yaw about base z (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocatedCube {
    /// The cube mesh's pose in base.
    pub X_BO: Isometry3<f64>,
    /// The cube's centre (m, base).
    pub p_BCube: Point3<f64>,
    /// Its yaw about base z (rad).
    pub yaw: f64,
}

/// Locates the cube in `image` seen by `camera` (its pose in base) and places `mesh` (the
/// cube's mesh, frame O) on it.
///
/// # Errors
/// [`PickError::CubeNotFound`] naming `image_name` and what was looked for, or
/// [`PickError::BadParameter`] for input cube-vision refuses.
pub fn locate_cube(
    image: &image::RgbImage,
    camera: &Camera,
    config: &LocateConfig,
    mesh: &MeshSurface,
    image_name: &str,
) -> Result<LocatedCube, PickError> {
    let est = cube_vision::locate(image, camera, config).map_err(|e| match e {
        LocateError::BadInput(m) => PickError::BadParameter(format!("cube location: {m}")),
        other => PickError::CubeNotFound {
            image: image_name.to_string(),
            reason: format!(
                "{other} (looked for a {:?} cube of {} m on the table at z = {} m)",
                config.color, config.cube_size, config.table_z
            ),
        },
    })?;
    let bb = &mesh.report().bounding_box;
    let p_OCentre = Point3::from((bb.min.coords + bb.max.coords) / 2.0);
    Ok(LocatedCube {
        X_BO: cube_pose(&est.p_WCube, est.yaw, &p_OCentre),
        p_BCube: est.p_WCube,
        yaw: est.yaw,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use baxter_driver::robot::CameraIntrinsics;

    #[test]
    fn robot_images_become_vision_input_with_their_intrinsics_and_pose() {
        let X_BC = Isometry3::translation(0.6, 0.1, 0.3);
        let img = baxter_driver::Image {
            width: 2,
            height: 1,
            encoding: ImageEncoding::Bgra8,
            data: vec![10, 20, 30, 255, 1, 2, 3, 255],
            intrinsics: CameraIntrinsics {
                fx: 400.0,
                fy: 401.0,
                cx: 1.0,
                cy: 0.5,
            },
            X_BC,
            stamp_s: 0.0,
        };
        let (rgb, cam) = vision_input(&img).unwrap();
        assert_eq!(rgb.get_pixel(0, 0).0, [30, 20, 10]);
        assert_eq!(rgb.get_pixel(1, 0).0, [3, 2, 1]);
        assert_eq!(cam.intrinsics().fy, 401.0);
        assert_eq!(*cam.X_WC(), X_BC);
        let short = baxter_driver::Image {
            data: vec![0; 7],
            ..img
        };
        let e = vision_input(&short).unwrap_err();
        assert!(
            e.to_string().contains("2x1 with 7 bytes, expected 8"),
            "{e}"
        );
    }

    #[test]
    fn cube_pose_puts_the_mesh_centre_on_the_cube() {
        let X = cube_pose(
            &Point3::new(0.6, 0.1, -0.175),
            0.3,
            &Point3::new(0.0, 0.0, 0.025),
        );
        let p = X * Point3::new(0.0, 0.0, 0.025);
        assert!((p - Point3::new(0.6, 0.1, -0.175)).norm() < 1e-12);
        let bottom = X * Point3::new(0.0, 0.0, 0.0);
        assert!((bottom.z + 0.2).abs() < 1e-12);
    }
}
