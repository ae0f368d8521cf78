//! End-to-end tests of `locate` on rendered scenes with known ground truth.

#![allow(non_snake_case)]

use cube_vision::render::{self, Noise, Solid, ViewSpec};
use cube_vision::{
    ColorTarget, LocateConfig, LocateDebug, LocateError, Method, locate, locate_with_debug,
    wrap_quarter_turn,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

fn red() -> LocateConfig {
    LocateConfig {
        color: ColorTarget::Red,
        ..LocateConfig::default()
    }
}

struct Stats {
    median_xy_mm: f64,
    p95_xy_mm: f64,
    median_yaw_deg: f64,
    failures: usize,
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn sweep(tilt_deg: f64, n: u64, method: Method) -> Stats {
    let spec = ViewSpec {
        tilt_deg,
        ..ViewSpec::default()
    };
    let cfg = LocateConfig { method, ..red() };
    let (mut xy, mut yaw, mut failures) = (Vec::new(), Vec::new(), 0);
    for seed in 0..n {
        let scene = render::random_scene(&spec, 77_000 + seed + 1000 * tilt_deg as u64);
        let img = render::render(&scene);
        let truth = scene.solids[0];
        match locate(&img, &scene.camera, &cfg) {
            Ok(e) => {
                xy.push((e.p_WCube.xy() - truth.p_WCentre.xy()).norm() * 1e3);
                yaw.push(wrap_quarter_turn(e.yaw - truth.yaw).abs().to_degrees());
                assert!((e.p_WCube.z - 0.025).abs() < 1e-12);
            }
            Err(_) => failures += 1,
        }
    }
    Stats {
        median_xy_mm: quantile(&mut xy, 0.5),
        p95_xy_mm: quantile(&mut xy, 0.95),
        median_yaw_deg: quantile(&mut yaw, 0.5),
        failures,
    }
}

fn check_contour_targets(n: u64) {
    for tilt in [0.0, 20.0, 40.0] {
        let s = sweep(tilt, n, Method::Contour);
        eprintln!(
            "contour tilt {tilt}: median {:.3} mm, p95 {:.3} mm, yaw median {:.3} deg, failures {}",
            s.median_xy_mm, s.p95_xy_mm, s.median_yaw_deg, s.failures
        );
        assert_eq!(s.failures, 0, "tilt {tilt}");
        assert!(
            s.median_xy_mm <= 1.0,
            "tilt {tilt}: median {}",
            s.median_xy_mm
        );
        assert!(s.p95_xy_mm <= 3.0, "tilt {tilt}: p95 {}", s.p95_xy_mm);
        assert!(
            s.median_yaw_deg <= 1.0,
            "tilt {tilt}: yaw {}",
            s.median_yaw_deg
        );
    }
}

#[test]
fn contour_method_meets_accuracy_targets_on_10_poses_per_tilt() {
    check_contour_targets(10);
}

/// The full protocol (100 poses per tilt); run with `cargo test --release -- --ignored`.
#[test]
#[ignore]
fn contour_method_meets_accuracy_targets_on_100_poses_per_tilt() {
    check_contour_targets(100);
}

#[test]
fn course_method_is_biased_at_tilt_as_the_issue_reports() {
    // The course's 4 strongest corners include bottom corners, projected onto the top plane.
    let s = sweep(40.0, 4, Method::Course);
    eprintln!(
        "course tilt 40: median {:.2} mm, failures {}",
        s.median_xy_mm, s.failures
    );
    assert!(s.median_xy_mm > 5.0, "course median {}", s.median_xy_mm);
    let s0 = sweep(0.0, 4, Method::Course);
    assert_eq!(s0.failures, 0);
    assert!(s0.median_xy_mm < 20.0);
}

#[test]
fn course_loop_stops_at_t0_on_a_saturated_background() {
    let spec = ViewSpec {
        table_rgb: [170.0, 140.0, 110.0],
        noise: Noise {
            sigma: 2.0,
            per_channel: true,
        },
        ..ViewSpec::default()
    };
    let scene = render::random_scene(&spec, 5);
    let img = render::render(&scene);
    let course = LocateConfig {
        method: Method::Course,
        ..red()
    };
    // The whole frame is one blob at t = 0, so it touches the border.
    assert!(matches!(
        locate(&img, &scene.camera, &course),
        Err(LocateError::CutByBorder { .. })
    ));
    // The contour method's hue gate is unaffected.
    let e = locate(&img, &scene.camera, &red()).unwrap();
    assert!((e.p_WCube.xy() - scene.solids[0].p_WCentre.xy()).norm() < 2e-3);
}

#[test]
fn hard_scene_with_distractor_tinted_table_and_colour_noise() {
    let spec = ViewSpec {
        table_rgb: [170.0, 140.0, 110.0],
        distractor: true,
        noise: Noise {
            sigma: 3.0,
            per_channel: true,
        },
        blur_sigma_px: 1.0,
        ..ViewSpec::default()
    };
    for seed in 0..4 {
        let scene = render::random_scene(&spec, 300 + seed);
        let img = render::render(&scene);
        let e = locate(&img, &scene.camera, &red()).unwrap();
        let err = (e.p_WCube.xy() - scene.solids[0].p_WCentre.xy()).norm();
        assert!(err < 2e-3, "seed {seed}: {err}");
        assert!(
            (e.edge_length_m - 0.05).abs() < 4e-3,
            "edge {}",
            e.edge_length_m
        );
        assert!(e.residual_px < 1.0, "residual {}", e.residual_px);
        // Auto sees two saturated objects (the red cube and the blue box).
        match locate(&img, &scene.camera, &LocateConfig::default()) {
            Err(LocateError::SeveralBlobs { count, .. }) => assert_eq!(count, 2),
            other => panic!("expected SeveralBlobs, got {other:?}"),
        }
        // Gating on the distractor's colour finds the distractor, not the cube.
        let blue = LocateConfig {
            color: ColorTarget::Blue,
            ..LocateConfig::default()
        };
        if let Ok(b) = locate(&img, &scene.camera, &blue) {
            assert!((b.p_WCube.xy() - scene.solids[1].p_WCentre.xy()).norm() < 0.03);
        }
    }
}

#[test]
fn lighting_changes_do_not_move_the_estimate() {
    let mut scene = render::random_scene(&ViewSpec::default(), 21);
    let truth = scene.solids[0].p_WCentre.xy();
    for (amb, dif) in [(0.25, 0.4), (0.5, 0.9), (0.7, 0.2)] {
        scene.light.ambient = amb;
        scene.light.diffuse = dif;
        let e = locate(&render::render(&scene), &scene.camera, &red()).unwrap();
        assert!(
            (e.p_WCube.xy() - truth).norm() < 1.5e-3,
            "light {amb}/{dif}"
        );
    }
}

#[test]
fn wrong_size_shows_in_the_edge_length_check() {
    let scene = render::random_scene(
        &ViewSpec {
            tilt_deg: 30.0,
            ..ViewSpec::default()
        },
        8,
    );
    let img = render::render(&scene);
    let ok = locate(&img, &scene.camera, &red()).unwrap();
    assert!((ok.edge_length_m - 0.05).abs() < 1.5e-3);
    let wrong = locate(
        &img,
        &scene.camera,
        &LocateConfig {
            cube_size: 0.04,
            ..red()
        },
    )
    .unwrap();
    assert!(wrong.residual_px > ok.residual_px);
    assert!(
        (wrong.edge_length_m - 0.05).abs() < 3e-3,
        "free-size fit still sees ~50 mm: {}",
        wrong.edge_length_m
    );
}

#[test]
fn typed_errors() {
    let scene = render::random_scene(&ViewSpec::default(), 2);
    let cam = scene.camera.clone();
    // No cube at all.
    let mut empty = scene.clone();
    empty.solids.clear();
    assert!(matches!(
        locate(&render::render(&empty), &cam, &red()),
        Err(LocateError::NoBlob(_))
    ));
    // Two identical cubes.
    let mut two = scene.clone();
    let c = two.solids[0];
    two.solids.push(Solid {
        p_WCentre: c.p_WCentre + Vector3::new(0.12, 0.0, 0.0),
        ..c
    });
    two.solids.push(Solid {
        p_WCentre: c.p_WCentre + Vector3::new(-0.12, 0.0, 0.0),
        ..c
    });
    match locate(&render::render(&two), &cam, &red()) {
        Err(LocateError::SeveralBlobs { count, areas_px }) => {
            assert!(count >= 2);
            assert_eq!(areas_px.len(), count);
        }
        other => panic!("expected SeveralBlobs, got {other:?}"),
    }
    // Cube cut by the border: aim the camera so the cube sits on the left edge.
    let p = c.p_WCentre;
    let mut cut = scene.clone();
    let down = |d: f64| {
        cube_vision::camera::look_at(
            &Point3::new(p.x + d, p.y, 0.5),
            &Point3::new(p.x + d, p.y, 0.0),
            &Vector3::x(),
        )
        .unwrap()
    };
    let d = (0..600)
        .map(|i| f64::from(i) * 0.002)
        .find(|&d| cam.with_pose(down(d)).project(&p).unwrap().x <= 2.0)
        .unwrap();
    let cam_cut = cam.with_pose(down(d));
    cut.camera = cam_cut.clone();
    let px = cam_cut.project(&p).unwrap();
    assert!(px.x.abs() < 10.0, "cube centre at column {}", px.x);
    assert!(matches!(
        locate(&render::render(&cut), &cam_cut, &red()),
        Err(LocateError::CutByBorder { .. })
    ));
    // Too few corners for the course: a 6 mm cube is a ~5x5 px blob, and minDistance = 10 px
    // leaves one Shi-Tomasi corner. The contour method still fits it.
    let mut tiny = scene.clone();
    tiny.solids[0] = Solid::cube_on_table(p.x, p.y, 0.3, 0.006, 0.0, c.rgb);
    let tiny_img = render::render(&tiny);
    let cfg = LocateConfig {
        cube_size: 0.006,
        min_area_px: 1,
        stride: 1,
        ..red()
    };
    match locate(
        &tiny_img,
        &cam,
        &LocateConfig {
            method: Method::Course,
            ..cfg.clone()
        },
    ) {
        Err(LocateError::TooFewCorners { found, needed: 4 }) => assert!(found < 4),
        other => panic!("expected TooFewCorners, got {other:?}"),
    }
    let e = locate(&tiny_img, &cam, &cfg).unwrap();
    assert!((e.p_WCube.xy() - p.xy()).norm() < 2e-3);
    // Degenerate geometry: the table plane given above the camera, so no ray meets it ahead.
    let img = render::render(&scene);
    let above = LocateConfig {
        table_z: cam.X_WC().translation.z + 0.5,
        ..red()
    };
    assert!(matches!(
        locate(&img, &cam, &above),
        Err(LocateError::DegenerateGeometry(_))
    ));
    // Bad input.
    let small = image::RgbImage::new(640, 400);
    assert!(matches!(
        locate(&small, &cam, &red()),
        Err(LocateError::BadInput(_))
    ));
    assert!(matches!(
        locate(
            &img,
            &cam,
            &LocateConfig {
                cube_size: f64::NAN,
                ..red()
            }
        ),
        Err(LocateError::BadInput(_))
    ));
    assert!(matches!(
        locate(&img, &cam, &LocateConfig { stride: 0, ..red() }),
        Err(LocateError::BadInput(_))
    ));
}

#[test]
fn debug_output_and_overlay() {
    let scene = render::random_scene(&ViewSpec::default(), 4);
    let img = render::render(&scene);
    let cfg = red();
    let mut dbg = LocateDebug::default();
    let e = locate_with_debug(&img, &scene.camera, &cfg, Some(&mut dbg)).unwrap();
    let mask = dbg.mask.as_ref().unwrap();
    let area = mask.pixels().filter(|p| p.0[0] == 255).count();
    assert_eq!(area, e.blob_area_px);
    assert!((4..=6).contains(&dbg.polygon_px.len()));
    assert!(dbg.boundary_px.len() > 100);
    assert_eq!(e.corners_px.len(), 4);
    let out = cube_vision::overlay::overlay(&img, &scene.camera, &cfg, &dbg, Some(&e));
    let c = e.corners_px[0];
    assert_eq!(
        out.get_pixel(c.x.round() as u32, c.y.round() as u32).0,
        [0, 255, 0]
    );
    // Course debug carries Canny edges.
    let mut dbg2 = LocateDebug::default();
    let e2 = locate_with_debug(
        &img,
        &scene.camera,
        &LocateConfig {
            method: Method::Course,
            ..cfg
        },
        Some(&mut dbg2),
    )
    .unwrap();
    assert_eq!(e2.method, Method::Course);
    assert!(
        dbg2.edges
            .unwrap()
            .pixels()
            .filter(|p| p.0[0] == 255)
            .count()
            > 50
    );
}

/// The case the yaw property shrank to (scene 336 turned by 0.372 rad): a 25 px cube under a
/// directional light 46 degrees up, with one unlit face seen almost edge-on and unlit faces
/// darker than the table. Sub-pixel edges cut at one saturation level sat a quarter pixel inside
/// the unlit faces' silhouette edges and 0.13 to 0.18 px outside the lit ones, and the two
/// estimates were off by +0.55 and -0.50 degrees (1.06 degrees apart from the true turn). With
/// coverage-based edges they are off by +0.45 and -0.38 degrees.
#[test]
fn yaw_of_a_turned_cube_with_a_dark_face_seen_edge_on() {
    let dyaw = 0.372_068_850_038_121_96;
    let mut scene = render::random_scene(&ViewSpec::default(), 336);
    let yaw0 = scene.solids[0].yaw;
    let e0 = locate(&render::render(&scene), &scene.camera, &red()).unwrap();
    scene.solids[0].yaw = yaw0 + dyaw;
    let e1 = locate(&render::render(&scene), &scene.camera, &red()).unwrap();
    let err0 = wrap_quarter_turn(e0.yaw - yaw0).to_degrees();
    let err1 = wrap_quarter_turn(e1.yaw - yaw0 - dyaw).to_degrees();
    assert!(
        err0.abs() < 0.5 && err1.abs() < 0.5,
        "{err0} {err1} degrees"
    );
    assert!(wrap_quarter_turn(e1.yaw - e0.yaw - dyaw).abs() < 1.0f64.to_radians());
}

fn pose_translated(X: &Isometry3<f64>, t: Vector3<f64>) -> Isometry3<f64> {
    Translation3::from(t) * X
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4))]

        /// Same image, camera pose shifted along the table (and turned about the vertical): the
        /// estimate moves (and turns) with it.
        #[test]
        fn camera_motion_along_the_table_moves_the_estimate(dx in -0.5f64..0.5, dy in -0.5f64..0.5, phi in -3.0f64..3.0, seed in 0u64..1000) {
            let scene = render::random_scene(&ViewSpec::default(), seed);
            let img = render::render(&scene);
            let e0 = locate(&img, &scene.camera, &red()).unwrap();
            let t = Vector3::new(dx, dy, 0.0);
            let moved = scene.camera.with_pose(pose_translated(scene.camera.X_WC(), t));
            let e1 = locate(&img, &moved, &red()).unwrap();
            prop_assert!((e1.p_WCube - e0.p_WCube - t).norm() < 1e-7);
            prop_assert!(wrap_quarter_turn(e1.yaw - e0.yaw).abs() < 1e-7);
            let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi);
            let turned = scene.camera.with_pose(Isometry3::from_parts(Translation3::identity(), rz) * scene.camera.X_WC());
            let e2 = locate(&img, &turned, &red()).unwrap();
            prop_assert!((e2.p_WCube - rz * e0.p_WCube).norm() < 1e-7);
            prop_assert!(wrap_quarter_turn(e2.yaw - e0.yaw - phi).abs() < 1e-7);
        }

        /// A quarter turn of the cube changes nothing modulo the cube's symmetry; a small turn
        /// shows up as that turn.
        #[test]
        fn cube_yaw_changes_the_estimated_yaw(seed in 0u64..1000, dyaw in 0.05f64..0.5) {
            let mut scene = render::random_scene(&ViewSpec::default(), seed);
            let e0 = locate(&render::render(&scene), &scene.camera, &red()).unwrap();
            let yaw0 = scene.solids[0].yaw;
            scene.solids[0].yaw = yaw0 + std::f64::consts::FRAC_PI_2;
            let e1 = locate(&render::render(&scene), &scene.camera, &red()).unwrap();
            prop_assert!(wrap_quarter_turn(e1.yaw - e0.yaw).abs() < 0.2f64.to_radians());
            scene.solids[0].yaw = yaw0 + dyaw;
            let e2 = locate(&render::render(&scene), &scene.camera, &red()).unwrap();
            prop_assert!(wrap_quarter_turn(e2.yaw - e0.yaw - dyaw).abs() < 1.0f64.to_radians());
        }
    }
}
