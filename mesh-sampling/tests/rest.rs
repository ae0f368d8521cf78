//! Resting poses: static equilibrium at the end of the walk, the balance angle of a bar, rigid
//! motions, energy, and typed errors.

use mesh_sampling::{MeshSurface, QueryError, RepairOptions, RestingPose, shapes};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;

fn surface(raw: mesh_sampling::RawMesh) -> MeshSurface {
    MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap()
}

fn bar(w: f64, h: f64) -> MeshSurface {
    surface(shapes::cuboid(Vector3::new(w, w, h)).unwrap())
}

fn tilt_about_y(deg: f64) -> Vector3<f64> {
    let a = deg.to_radians();
    Vector3::new(a.sin(), 0.0, -a.cos())
}

/// Checks that `rest` is a static equilibrium of `mesh` with centre `p_OC`: nothing below the
/// table, at least three support corners, the centre over their polygon by `margin`.
fn assert_equilibrium(mesh: &MeshSurface, p_OC: &Point3<f64>, rest: &RestingPose) {
    let tol = 1e-6 * mesh.diagonal();
    let d = rest.down_O;
    let h = rest.height + d.dot(&p_OC.coords);
    for p in mesh.vertices() {
        assert!(d.dot(&p.coords) <= h + tol, "a vertex is below the table");
    }
    assert!(rest.support.len() >= 3, "{:?}", rest.support);
    for &i in &rest.support {
        let p = mesh.vertices()[i as usize];
        assert!(
            (d.dot(&p.coords) - h).abs() <= tol,
            "support vertex {i} off the table"
        );
    }
    // The centre's projection is inside the support polygon, at least `margin` from each edge.
    let e1 = d
        .cross(&if d.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        })
        .normalize();
    let e2 = d.cross(&e1);
    let flat = |p: &Point3<f64>| Vector2::new(e1.dot(&p.coords), e2.dot(&p.coords));
    let c = flat(p_OC);
    let corners: Vec<Vector2<f64>> = rest
        .support
        .iter()
        .map(|&i| flat(&mesh.vertices()[i as usize]))
        .collect();
    let n = corners.len();
    let signed: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (corners[k], corners[(k + 1) % n]);
            let t = (b - a).normalize();
            t.x * (c.y - a.y) - t.y * (c.x - a.x)
        })
        .collect();
    // The corners go round one way or the other, depending on the basis' handedness.
    let inside = signed.iter().all(|&s| s > 0.0) || signed.iter().all(|&s| s < 0.0);
    assert!(inside, "centre not over the support polygon: {signed:?}");
    let margin = signed.iter().map(|s| s.abs()).fold(f64::INFINITY, f64::min);
    assert!(
        (margin - rest.margin).abs() <= tol,
        "{margin} vs {}",
        rest.margin
    );
    assert!(rest.margin > 0.0);
    assert!(
        (rest.R_TO * d.into_inner() + Vector3::z()).norm() < 1e-9,
        "R_TO does not turn down_O onto -z"
    );
}

#[test]
fn a_box_on_its_face_is_already_at_rest() {
    let mesh = bar(0.04, 0.06);
    let rest = mesh
        .resting_pose(&Point3::origin(), &-Vector3::z())
        .unwrap();
    assert_eq!(rest.pivots, 0);
    assert_eq!(rest.R_TO, UnitQuaternion::identity());
    assert_eq!(rest.support.len(), 4);
    assert!((rest.height - 0.03).abs() < 1e-12);
    assert!((rest.margin - 0.02).abs() < 1e-12);
    assert_equilibrium(&mesh, &Point3::origin(), &rest);
}

#[test]
fn a_box_upside_down_rests_on_its_top() {
    let mesh = bar(0.04, 0.06);
    let rest = mesh.resting_pose(&Point3::origin(), &Vector3::z()).unwrap();
    assert_eq!(rest.pivots, 0);
    assert!((rest.R_TO * Vector3::z() + Vector3::z()).norm() < 1e-12);
    assert_equilibrium(&mesh, &Point3::origin(), &rest);
}

#[test]
fn a_heavy_end_decides_which_face_a_tilted_bar_falls_on() {
    // A bar 2 x 2 x 10 cm put down on its end's edge, tilted 30 degrees about y. With its mass
    // centre 1 cm above the end, the balance angle is atan(1 / 1) = 45 degrees: it rocks back
    // onto its end. With the centre 9 cm above the end, atan(1 / 9) = 6.3 degrees: it falls
    // onto its side x = +1 cm.
    let mesh = bar(0.02, 0.10);
    let low = Point3::new(0.0, 0.0, -0.04);
    let rest = mesh.resting_pose(&low, &tilt_about_y(30.0)).unwrap();
    assert!((rest.down_O.z + 1.0).abs() < 1e-9, "{:?}", rest.down_O);
    assert_equilibrium(&mesh, &low, &rest);
    let high = Point3::new(0.0, 0.0, 0.04);
    let rest = mesh.resting_pose(&high, &tilt_about_y(30.0)).unwrap();
    assert!((rest.down_O.x - 1.0).abs() < 1e-9, "{:?}", rest.down_O);
    assert_equilibrium(&mesh, &high, &rest);
}

#[test]
fn a_cone_on_its_tip_falls_onto_its_side_and_a_pawn_stands() {
    // A cone 4 cm wide at the base, 6 cm tall, put down tip first: it falls onto its side,
    // resting on one generating line and a point of the base rim.
    let cone = surface(shapes::revolve(&[[0.0, 0.0], [0.02, 0.0], [0.0, 0.06]], 32).unwrap());
    let p_OC = cone.mass_properties().p_OC;
    let rest = cone.resting_pose(&p_OC, &Vector3::z()).unwrap();
    assert!(rest.pivots >= 1);
    // Lying on its side: the axis (z) makes the half-angle atan(2 / 6) with the table.
    let axis_to_table = rest.down_O.z.abs().asin();
    assert!(
        (axis_to_table - (0.02f64 / 0.06).atan()).abs() < 0.02,
        "{} rad",
        axis_to_table
    );
    assert_equilibrium(&cone, &p_OC, &rest);
    let pawn = surface(shapes::pawn(0.06, 32).unwrap());
    let p_OC = pawn.mass_properties().p_OC;
    let rest = pawn.resting_pose(&p_OC, &-Vector3::z()).unwrap();
    assert_eq!(rest.pivots, 0);
    assert_equilibrium(&pawn, &p_OC, &rest);
}

#[test]
fn bad_input_is_a_typed_error() {
    let mesh = bar(0.02, 0.02);
    assert!(matches!(
        mesh.resting_pose(&Point3::new(f64::NAN, 0.0, 0.0), &-Vector3::z()),
        Err(QueryError::NonFinitePoint { .. })
    ));
    assert!(matches!(
        mesh.resting_pose(&Point3::origin(), &Vector3::zeros()),
        Err(QueryError::InvalidDirection { .. })
    ));
    assert!(matches!(
        mesh.resting_pose(&Point3::origin(), &Vector3::new(f64::INFINITY, 0.0, 1.0)),
        Err(QueryError::InvalidDirection { .. })
    ));
    let e = mesh
        .resting_pose(&Point3::new(0.5, 0.0, 0.0), &-Vector3::z())
        .unwrap_err();
    assert!(matches!(e, QueryError::NoRestingPose { .. }), "{e}");
    assert!(e.to_string().contains("not inside the hull"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A bar tilted about y rocks back below its balance angle atan(w / h) and falls past it.
    #[test]
    fn a_bar_falls_exactly_past_its_balance_angle(
        w in 0.01f64..0.05,
        aspect in 1.2f64..6.0,
        off in -0.9f64..0.9,
    ) {
        let h = w * aspect;
        let mesh = bar(w, h);
        let balance = (w / h).atan().to_degrees();
        let frac = 0.5 + off.abs() * 0.49;
        let deg = if off < 0.0 { balance * frac } else { balance + (90.0 - balance) * (1.0 - frac) };
        let rest = mesh.resting_pose(&Point3::origin(), &tilt_about_y(deg)).unwrap();
        if off < 0.0 {
            prop_assert!((rest.down_O.z + 1.0).abs() < 1e-9, "{deg} deg: {:?}", rest.down_O);
        } else {
            prop_assert!((rest.down_O.x - 1.0).abs() < 1e-9, "{deg} deg: {:?}", rest.down_O);
        }
        assert_equilibrium(&mesh, &Point3::origin(), &rest);
    }

    /// Moving the object moves its resting pose with it: the resting down direction turns with
    /// the object; height, margin, support and pivots do not change. The end is a static
    /// equilibrium, and the centre never ends higher than it started.
    #[test]
    fn resting_poses_are_rigid_motion_invariant_equilibria(
        size in (0.01f64..0.08, 0.01f64..0.08, 0.01f64..0.08),
        c in (-0.45f64..0.45, -0.45f64..0.45, -0.45f64..0.45),
        down in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        axis in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        angle in 0.0f64..3.1,
        t in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
    ) {
        let down = Vector3::new(down.0, down.1, down.2);
        prop_assume!(down.norm() > 0.1);
        let size = Vector3::new(size.0, size.1, size.2);
        let mesh = surface(shapes::cuboid(size).unwrap());
        let p_OC = Point3::from(size.component_mul(&Vector3::new(c.0, c.1, c.2)));
        let rest = mesh.resting_pose(&p_OC, &down).unwrap();
        assert_equilibrium(&mesh, &p_OC, &rest);
        let start = down.normalize();
        let start_h = mesh.vertices().iter().map(|p| start.dot(&p.coords)).fold(f64::MIN, f64::max)
            - start.dot(&p_OC.coords);
        prop_assert!(rest.height <= start_h + 1e-12, "{} > {start_h}", rest.height);

        let axis = Vector3::new(axis.0, axis.1, axis.2);
        prop_assume!(axis.norm() > 0.1);
        let X_AO = Isometry3::new(Vector3::new(t.0, t.1, t.2), axis.normalize() * angle);
        let moved = mesh.transformed(&X_AO);
        let p_AC = X_AO * p_OC;
        let rest_A = moved.resting_pose(&p_AC, &(X_AO.rotation * down)).unwrap();
        prop_assert!((rest_A.down_O.into_inner() - X_AO.rotation * rest.down_O.into_inner()).norm() < 1e-7);
        prop_assert!((rest_A.height - rest.height).abs() < 1e-9);
        prop_assert!((rest_A.margin - rest.margin).abs() < 1e-9);
        prop_assert_eq!(rest_A.pivots, rest.pivots);
        let mut a = rest.support.clone();
        let mut b = rest_A.support.clone();
        a.sort_unstable();
        b.sort_unstable();
        prop_assert_eq!(a, b);
    }
}
