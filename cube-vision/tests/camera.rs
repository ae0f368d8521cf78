//! Camera model: construction from file fields (`serde` feature) and CameraInfo, projection
//! round trips, errors.

#![allow(non_snake_case)]

use cube_vision::camera::{CameraError, isometry_from_row_major, look_at};
use cube_vision::{Camera, CameraInfo, Distortion, Intrinsics};
use nalgebra::{Isometry3, Point2, Point3, Vector2, Vector3};
use proptest::prelude::*;

/// `X_WC` of the test camera, row-major: 0.6 m above the origin looking straight down
/// (x_C = x_W, y_C = -y_W, z_C = -z_W).
const X_WC_ROW_MAJOR: [f64; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.6, 0.0, 0.0, 0.0, 1.0,
];

/// The test camera: 1280x800, fx = 406, fy = 405, principal point (641, 398), mild distortion.
fn camera() -> Camera {
    Camera::new(
        1280,
        800,
        Intrinsics {
            fx: 406.0,
            fy: 405.0,
            cx: 641.0,
            cy: 398.0,
            skew: 0.0,
        },
        Distortion {
            k1: -0.05,
            k2: 0.01,
            p1: 0.001,
            p2: -0.0005,
            k3: 0.0,
        },
        isometry_from_row_major(&X_WC_ROW_MAJOR).unwrap(),
    )
    .unwrap()
}

/// The JSON camera-file layout, behind the `serde` feature.
#[cfg(feature = "serde")]
mod file_fields {
    use super::*;
    use cube_vision::CameraFile;

    /// The test camera in the camera-file layout.
    fn file() -> CameraFile {
        CameraFile {
            width: 1280,
            height: 800,
            K: vec![406.0, 0.0, 641.0, 0.0, 405.0, 398.0, 0.0, 0.0, 1.0],
            D: vec![-0.05, 0.01, 0.001, -0.0005, 0.0],
            X_WC: X_WC_ROW_MAJOR.to_vec(),
        }
    }

    #[test]
    fn file_fields_round_trip() {
        let cam = Camera::from_file_fields(&file()).unwrap();
        assert_eq!(cam, camera());
        assert_eq!(cam.to_file_fields(), file());
        assert_eq!(
            Camera::from_file_fields(&cam.to_file_fields()).unwrap(),
            cam
        );
    }

    #[test]
    fn file_field_errors_name_the_problem() {
        let mut f = file();
        f.D = vec![0.0; 4];
        assert_eq!(
            Camera::from_file_fields(&f),
            Err(CameraError::WrongLength {
                name: "D",
                got: 4,
                expected: "5"
            })
        );
        let mut f = file();
        f.K[8] = 2.0;
        assert!(matches!(
            Camera::from_file_fields(&f),
            Err(CameraError::InvalidParameter { name: "K", .. })
        ));
        let mut f = file();
        f.K[0] = -1.0;
        assert!(matches!(
            Camera::from_file_fields(&f),
            Err(CameraError::InvalidParameter { name: "fx", .. })
        ));
        let mut f = file();
        f.X_WC[0] = 1.1;
        assert!(matches!(
            Camera::from_file_fields(&f),
            Err(CameraError::NotRigid(_))
        ));
        let mut f = file();
        f.X_WC[15] = 0.0;
        assert!(matches!(
            Camera::from_file_fields(&f),
            Err(CameraError::NotRigid(_))
        ));
        let mut f = file();
        f.D[0] = f64::NAN;
        assert!(matches!(
            Camera::from_file_fields(&f),
            Err(CameraError::InvalidParameter { name: "k1", .. })
        ));
        let mut f = file();
        f.width = 0;
        assert!(Camera::from_file_fields(&f).is_err());
    }
}

#[test]
fn projects_the_origin_to_the_principal_point() {
    let cam = camera();
    assert_eq!((cam.width(), cam.height()), (1280, 800));
    let px = cam.project(&Point3::origin()).unwrap();
    assert!((px - Point2::new(641.0, 398.0)).norm() < 1e-9);
    // 0.1 m along +x_W at depth 0.6 m: x_n = 1/6, distorted by the radial and tangential terms.
    let px = cam.project(&Point3::new(0.1, 0.0, 0.0)).unwrap();
    let x: f64 = 1.0 / 6.0;
    let r2 = x * x;
    let xd = x * (1.0 - 0.05 * r2 + 0.01 * r2 * r2) + (-0.0005) * (r2 + 2.0 * x * x);
    let yd = 0.001 * r2;
    assert!((px.x - (406.0 * xd + 641.0)).abs() < 1e-9);
    assert!((px.y - (405.0 * yd + 398.0)).abs() < 1e-9);
    // Back onto the table plane.
    let p = cam.intersect_plane_z(px, 0.0).unwrap();
    assert!((p - Point3::new(0.1, 0.0, 0.0)).norm() < 1e-9);
}

#[test]
fn camera_info_with_binning_and_models() {
    let X_WC = isometry_from_row_major(&X_WC_ROW_MAJOR).unwrap();
    let info = CameraInfo {
        width: 1280,
        height: 800,
        distortion_model: "plumb_bob".into(),
        d: vec![-0.05, 0.01, 0.001, -0.0005, 0.0],
        k: [406.0, 0.0, 641.0, 0.0, 405.0, 398.0, 0.0, 0.0, 1.0],
        binning_x: 0,
        binning_y: 0,
    };
    let full = Camera::from_camera_info(&info, X_WC).unwrap();
    assert_eq!(full, camera());
    let binned = Camera::from_camera_info(
        &CameraInfo {
            binning_x: 2,
            binning_y: 2,
            ..info.clone()
        },
        X_WC,
    )
    .unwrap();
    assert_eq!((binned.width(), binned.height()), (640, 400));
    assert_eq!(binned.intrinsics().fx, 203.0);
    assert_eq!(binned.intrinsics().cx, 320.25);
    // A point's pixel halves (about the pixel-corner origin) under 2x binning.
    let p = Point3::new(0.07, -0.05, 0.0);
    let (a, b) = (full.project(&p).unwrap(), binned.project(&p).unwrap());
    assert!(
        ((a.x + 0.5) / 2.0 - 0.5 - b.x).abs() < 1e-9
            && ((a.y + 0.5) / 2.0 - 0.5 - b.y).abs() < 1e-9
    );
    let none = Camera::from_camera_info(
        &CameraInfo {
            distortion_model: String::new(),
            d: vec![],
            ..info.clone()
        },
        X_WC,
    )
    .unwrap();
    assert_eq!(*none.distortion(), Distortion::default());
    assert_eq!(
        Camera::from_camera_info(
            &CameraInfo {
                distortion_model: "equidistant".into(),
                d: vec![0.0; 4],
                ..info.clone()
            },
            X_WC
        ),
        Err(CameraError::UnsupportedDistortionModel(
            "equidistant".into()
        ))
    );
    assert!(matches!(
        Camera::from_camera_info(
            &CameraInfo {
                d: vec![0.0; 3],
                ..info
            },
            X_WC
        ),
        Err(CameraError::WrongLength {
            name: "D",
            got: 3,
            ..
        })
    ));
}

#[test]
fn query_errors() {
    let cam = camera();
    assert!(matches!(
        cam.project(&Point3::new(0.0, 0.0, 1.0)),
        Err(CameraError::BehindCamera { .. })
    ));
    // A plane above the camera is never met in front of it.
    assert!(matches!(
        cam.intersect_plane_z(Point2::new(600.0, 400.0), 1.0),
        Err(CameraError::RayMissesPlane { .. })
    ));
    // A horizontal camera's central ray is parallel to every horizontal plane.
    let side = cam.with_pose(
        look_at(
            &Point3::new(0.0, 0.0, 0.3),
            &Point3::new(1.0, 0.0, 0.3),
            &Vector3::y(),
        )
        .unwrap(),
    );
    let k = side.intrinsics();
    assert!(matches!(
        side.intersect_plane_z(Point2::new(k.cx, k.cy), 0.0),
        Err(CameraError::RayMissesPlane { .. })
    ));
    // Strong distortion is not invertible far outside the image.
    let wild = Camera::new(
        100,
        100,
        Intrinsics {
            fx: 50.0,
            fy: 50.0,
            cx: 50.0,
            cy: 50.0,
            skew: 0.0,
        },
        Distortion {
            k1: -0.9,
            ..Distortion::default()
        },
        Isometry3::identity(),
    )
    .unwrap();
    assert!(matches!(
        wild.pixel_to_normalized(Point2::new(5000.0, 5000.0)),
        Err(CameraError::UndistortionDiverged { .. })
    ));
    assert!(cam.contains(Point2::new(0.0, 0.0)) && !cam.contains(Point2::new(1280.0, 10.0)));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn undistort_inverts_distort(x in -0.8f64..0.8, y in -0.6f64..0.6, k1 in -0.3f64..0.1, k2 in -0.05f64..0.1, p1 in -0.002f64..0.002, p2 in -0.002f64..0.002) {
        let d = Distortion { k1, k2, p1, p2, k3: 0.0 };
        let p = Vector2::new(x, y);
        let q = d.undistort(d.distort(p)).unwrap();
        prop_assert!((q - p).norm() < 1e-10);
    }

    #[test]
    fn project_then_intersect_round_trips(x in -0.3f64..0.3, y in -0.2f64..0.2, z in 0.0f64..0.1) {
        let cam = camera();
        let p = Point3::new(x, y, z);
        let px = cam.project(&p).unwrap();
        let q = cam.intersect_plane_z(px, z).unwrap();
        prop_assert!((q - p).norm() < 1e-9);
        let (o, d) = cam.ray_W(px).unwrap();
        prop_assert!(((p - o).normalize() - d).norm() < 1e-9);
    }
}
