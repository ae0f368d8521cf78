//! Input validation and small API facts.

mod common;

use gripper_collision::{
    BAXTER_STROKE, Checks, ContactPair, GripperCollisionError, GripperParams, ObjectGeometry,
    ParallelGripper, TablePlane, roll_angles,
};
use nalgebra::{Point3, Vector3};

#[test]
fn meshes_are_validated() {
    let v = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
    ];
    assert_eq!(
        ObjectGeometry::from_triangles(&v, &[]).unwrap_err(),
        GripperCollisionError::EmptyMesh
    );
    assert!(matches!(
        ObjectGeometry::from_triangles(&v, &[[0, 1, 3]]),
        Err(GripperCollisionError::IndexOutOfRange {
            triangle: 0,
            vertex: 3,
            count: 3
        })
    ));
    let nan = [v[0], Point3::new(f64::NAN, 0.0, 0.0), v[2]];
    assert!(matches!(
        ObjectGeometry::from_triangles(&nan, &[[0, 1, 2]]),
        Err(GripperCollisionError::NonFiniteVertex { index: 1, .. })
    ));
    let obj = common::cuboid(Point3::new(-1.0, -2.0, -3.0), Point3::new(1.0, 2.0, 3.0)).object();
    assert_eq!(obj.num_triangles(), 12);
    assert_eq!(obj.triangles().len(), 12);
    assert_eq!(obj.vertices_O().len(), 8);
    assert_eq!(obj.lowest_height(&Vector3::z_axis()), -3.0);
    assert_eq!(obj.lowest_height(&-Vector3::x_axis()), -1.0);
    assert!(format!("{obj:?}").contains("triangles: 12"));
}

#[test]
fn checks_are_validated() {
    let obj = common::cuboid(Point3::new(-1.0, -1.0, 0.5), Point3::new(1.0, 1.0, 1.0)).object();
    let c = Checks::swept(&obj);
    assert_eq!(c.orientations(), 100);
    assert_eq!(c.pre_grasp_distance(), 0.2);
    assert_eq!(c.segment_length(), 0.2);
    assert_eq!(c.table_height(), Some(0.5));
    assert_eq!(c.up_O(), Vector3::z_axis());
    assert_eq!(
        c.with_orientations(0).unwrap_err(),
        GripperCollisionError::ZeroOrientations
    );
    assert!(c.with_pre_grasp_distance(-0.1).is_err());
    assert!(c.with_pre_grasp_distance(f64::NAN).is_err());
    assert_eq!(
        c.with_pre_grasp_distance(0.1).unwrap().pre_grasp_distance(),
        0.1
    );
    assert!(c.with_segment_length(0.0).is_err());
    assert_eq!(c.with_segment_length(0.3).unwrap().segment_length(), 0.3);
    assert!(c.with_table(TablePlane::Height(f64::INFINITY)).is_err());
    assert_eq!(c.with_table(TablePlane::None).unwrap().table_height(), None);
    assert!(c.with_up(Vector3::zeros()).is_err());
    let tilted = c.with_up(Vector3::new(0.0, 0.0, -2.0)).unwrap();
    assert_eq!(tilted.up_O(), -Vector3::z_axis());
    assert_eq!(tilted.table_height(), Some(-1.0));
    let msg = c.with_pre_grasp_distance(-0.1).unwrap_err().to_string();
    assert!(
        msg.contains("pre_grasp_distance must be finite and >= 0 m, got -0.1"),
        "{msg}"
    );
}

#[test]
fn gripper_defaults_and_scaling() {
    let g = ParallelGripper::default();
    assert_eq!(g, ParallelGripper::baxter());
    assert!((BAXTER_STROKE - 0.041666).abs() < 1e-9);
    let p = g.params();
    assert_eq!(
        (p.finger_length, p.finger_width, p.finger_thickness),
        (0.0785, 0.010, 0.0135)
    );
    assert_eq!(p.palm_size, Vector3::new(0.025, 0.075, 0.035));
    assert!(g.accepts_width(0.01) && g.accepts_width(0.04) && !g.accepts_width(0.041));
    let s = g.scaled(0.5).unwrap();
    assert_eq!(s.params().finger_length, 0.03925);
    assert_eq!(s.params().palm_offset, 0.0785, "attachment points stay");
    assert_eq!(s.open_width(), g.open_width());
    assert!(matches!(
        g.scaled(0.0),
        Err(GripperCollisionError::InvalidScale { .. })
    ));
    assert!(matches!(
        g.scaled(1.5),
        Err(GripperCollisionError::InvalidScale { .. })
    ));
    // The 1 mm pad does not fit a finger thinner than 2 mm.
    assert!(matches!(
        g.scaled(0.1),
        Err(GripperCollisionError::InvalidPadClearance { .. })
    ));
    let custom = ParallelGripper::new(GripperParams {
        opening_max: 0.05,
        ..GripperParams::default()
    })
    .unwrap();
    assert!(custom.accepts_width(0.05));
    // Segment origins: closed tips at the contacts' outer side, open tips, U centre.
    let o = g.segment_origins_G(0.03);
    assert!((o[0].y + 0.015 + 0.00675).abs() < 1e-15);
    assert!((o[3].y - g.open_width() / 2.0 - 0.00675).abs() < 1e-15);
    assert!((o[4].z + 0.0785).abs() < 1e-15 && o[4].y == 0.0);
}

#[test]
fn roll_angles_and_frames() {
    let t: Vec<f64> = roll_angles(100).collect();
    assert_eq!(t.len(), 100);
    assert!((t[1] - std::f64::consts::TAU / 100.0).abs() < 1e-15);
    assert!((t[99] - std::f64::consts::TAU * 0.99).abs() < 1e-15);
    // Tilted closing axis: theta = 0 approaches along -z projected perpendicular to y.
    let g = ContactPair::new(Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, 0.03, 0.04)).unwrap();
    assert!((g.width() - 0.05).abs() < 1e-15);
    assert_eq!(g.midpoint_O(), Point3::new(0.0, 0.015, 0.02));
    assert_eq!(g.p_OC1(), Point3::origin());
    assert_eq!(g.p_OC2(), Point3::new(0.0, 0.03, 0.04));
    let z0 = g.reference_approach_O(&Vector3::z_axis());
    assert!((z0.into_inner() - Vector3::new(0.0, 0.8, -0.6)).norm() < 1e-12);
    let X = g.frame_O(std::f64::consts::FRAC_PI_2, &Vector3::z_axis());
    // x0 = y x z0 = (0.6, 0.8, 0) x ... : at theta = pi/2 the approach is x0.
    let y = g.closing_axis_O().into_inner();
    assert!((X.rotation * Vector3::z() - y.cross(&z0)).norm() < 1e-12);
    assert!((X.rotation * Vector3::y() - y).norm() < 1e-12);
}
