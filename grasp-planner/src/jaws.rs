//! Where the closing jaws of a parallel gripper first touch a mesh.
//!
//! A grasp seen from the gripper is a pose `X_OG` (G: origin at the jaw centre, y the closing
//! axis, z the approach from palm to fingertips, as in gripper-collision) and nothing else: its
//! contacts are not chosen but found, by opening the jaws fully and closing them along y until
//! each inner face meets the surface. The course's planner works the other way round (pick two
//! surface points, put the fingertips on them), which is why a few millimetres of pose error
//! leave its pads off the object.

use gripper_collision::ParallelGripper;
use mesh_sampling::{MeshSurface, RayHit};
use nalgebra::{Isometry3, Point3, Unit, Vector3};

use crate::error::PlanError;

/// Rays across each finger's inner face (along G's x) in [`close_jaws`].
pub const PAD_RAYS_ACROSS: usize = 3;

/// Rays along each finger's inner face (along G's z, fingertip to root) in [`close_jaws`].
pub const PAD_RAYS_ALONG: usize = 5;

/// How far the first touch may lie ahead of the pad centre's contact before it, not the
/// centre, is where the finger holds (m): a flat face turned a few degrees against the pad
/// touches its edge first by a millimetre or two, and a free object turns into the jaws;
/// anything standing out by more stops the finger.
pub const BLOCKING_DEPTH: f64 = 0.005;

/// Where one jaw holds the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JawContact {
    /// The contact point (m, frame O).
    pub p_OC: Point3<f64>,
    /// Outward unit surface normal at the contact (frame O).
    pub n_out_O: Unit<Vector3<f64>>,
    /// How far the jaw's inner face moved from fully open to the touch (m).
    pub travel: f64,
}

/// The outcome of closing both jaws at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JawClosure {
    /// Both jaws touched the object; `contacts[0]` is the jaw at `-y` of G (finger 1), and
    /// `width` the gap between the faces when both touch (m, `open_width - travel_1 -
    /// travel_2`), at least the gripper's closed gap.
    Closed {
        /// The contacts of finger 1 (`-y`) and finger 2 (`+y`).
        contacts: [JawContact; 2],
        /// The finger gap at the touch (m).
        width: f64,
    },
    /// A jaw met nothing before the gripper closed completely (the grasp closes on air, or
    /// on one side only).
    Missed {
        /// 0 for finger 1 (`-y`), 1 for finger 2 (`+y`).
        jaw: usize,
    },
    /// A fully open jaw's inner face is already inside the object (the object is wider than
    /// the opening there, or the pose is inside it).
    StartsInside {
        /// 0 for finger 1 (`-y`), 1 for finger 2 (`+y`).
        jaw: usize,
    },
}

impl JawClosure {
    /// The two contacts and the width, when both jaws touched.
    pub fn closed(&self) -> Option<([JawContact; 2], f64)> {
        match *self {
            Self::Closed { contacts, width } => Some((contacts, width)),
            _ => None,
        }
    }
}

/// Opens the jaws fully at `X_OG` and closes each along G's y until its inner face touches
/// `mesh`. A jaw's contact is where the ray along y through the pad's centre (G's `x = z = 0`)
/// meets the surface, as Dex-Net closes its fingers; a grid of [`PAD_RAYS_ACROSS`] x
/// [`PAD_RAYS_ALONG`] rays over the finger's inner face (its width across x, its length from
/// the fingertip at `z = contact_depth` back along -z) finds what the finger touches first:
/// when that lies more than [`BLOCKING_DEPTH`] ahead of the centre's contact, or the centre
/// ray misses, the finger holds there instead. The object is held still; with Baxter's shared
/// rack the first jaw to touch pushes the object until the other touches, which moves the
/// contacts with the object but leaves the width the same.
///
/// # Errors
/// [`PlanError::JawRay`] when the pose is not finite.
///
/// ```
/// use grasp_planner::{JawClosure, close_jaws};
/// use gripper_collision::ParallelGripper;
/// use mesh_sampling::{MeshSurface, RepairOptions, shapes};
/// use nalgebra::{Isometry3, Vector3};
/// // A 3 cm cube; G at its centre, closing along O's y, approaching along O's z.
/// let cube = MeshSurface::from_raw(shapes::cuboid(Vector3::repeat(0.03))?, &RepairOptions::default())?;
/// let closure = close_jaws(&cube, &Isometry3::identity(), &ParallelGripper::baxter())?;
/// let (contacts, width) = closure.closed().unwrap();
/// assert!((width - 0.03).abs() < 1e-9);
/// assert!((contacts[0].p_OC.y + 0.015).abs() < 1e-9 && contacts[0].n_out_O.y < -0.99);
/// // 6 cm of cube do not fit between jaws that open 5.2 cm.
/// let big = MeshSurface::from_raw(shapes::cuboid(Vector3::repeat(0.06))?, &RepairOptions::default())?;
/// let closure = close_jaws(&big, &Isometry3::identity(), &ParallelGripper::baxter())?;
/// assert_eq!(closure, JawClosure::StartsInside { jaw: 0 });
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn close_jaws(
    mesh: &MeshSurface,
    X_OG: &Isometry3<f64>,
    gripper: &ParallelGripper,
) -> Result<JawClosure, PlanError> {
    let open = gripper.open_width();
    let closed_gap = open - gripper.params().stroke;
    let a = match first_touch(mesh, X_OG, gripper, 0)? {
        Ok(c) => c,
        Err(outcome) => return Ok(outcome),
    };
    let b = match first_touch(mesh, X_OG, gripper, 1)? {
        Ok(c) => c,
        Err(outcome) => return Ok(outcome),
    };
    let width = open - a.travel - b.travel;
    if width < closed_gap {
        // Both faces reach their contacts only past the fully closed gap: the jaws close on
        // something thinner than the gripper can hold.
        return Ok(JawClosure::Missed {
            jaw: usize::from(b.travel > a.travel),
        });
    }
    Ok(JawClosure::Closed {
        contacts: [a, b],
        width,
    })
}

/// The rays of jaw `jaw` (0 at `-y` of G, closing along `+y`; 1 its mirror) from its fully
/// open inner face at pad points `xz[r] = (x, z)` of G along its closing direction: for each,
/// the surface it meets from outside within the opening, or from behind at any distance. One
/// packet through the mesh's tree for the whole pad; each hit is the single ray's.
fn jaw_rays<const N: usize>(
    mesh: &MeshSurface,
    X_OG: &Isometry3<f64>,
    open: f64,
    jaw: usize,
    xz: &[(f64, f64); N],
) -> Result<[Option<RayHit>; N], PlanError> {
    let sign = if jaw == 0 { -1.0 } else { 1.0 };
    let origins_O = xz.map(|(x, z)| X_OG * Point3::new(x, sign * open / 2.0, z));
    let d_O = X_OG.rotation * Vector3::new(0.0, -sign, 0.0);
    let mut hits = [None; N];
    // Unbounded, so that a face met from behind at any distance shows the ray started inside;
    // a touch counts as far as the other jaw's open face (an off-centre object is pushed by
    // the first jaw to touch, so one jaw may travel more than half the gap).
    mesh.cast_parallel_rays(&origins_O, &d_O, f64::INFINITY, &mut hits)
        .map_err(|source| PlanError::JawRay { jaw, source })?;
    Ok(hits.map(|hit| hit.filter(|h| !h.entering || h.distance <= open)))
}

/// Jaw `jaw`'s contact closing from fully open, or the outcome that ends the closing.
fn first_touch(
    mesh: &MeshSurface,
    X_OG: &Isometry3<f64>,
    gripper: &ParallelGripper,
    jaw: usize,
) -> Result<Result<JawContact, JawClosure>, PlanError> {
    let p = gripper.params();
    let open = gripper.open_width();
    // The centre first, then the grid fingertip to root.
    let mut xz = [(0.0, 0.0); 1 + PAD_RAYS_ACROSS * PAD_RAYS_ALONG];
    for i in 0..PAD_RAYS_ACROSS {
        // Not the very edge: a ray grazing the face's border decides nothing.
        let x = 0.9 * p.finger_width * (i as f64 / (PAD_RAYS_ACROSS - 1) as f64 - 0.5);
        for k in 0..PAD_RAYS_ALONG {
            let z = p.contact_depth - p.finger_length * k as f64 / (PAD_RAYS_ALONG - 1) as f64;
            xz[1 + i * PAD_RAYS_ALONG + k] = (x, z);
        }
    }
    let contacts = jaw_rays(mesh, X_OG, open, jaw, &xz)?.map(|hit| {
        hit.map(|h| JawContact {
            p_OC: h.p_OH,
            n_out_O: h.n_out_O,
            // Met from behind: negative travel, so it is the first touch and says so.
            travel: if h.entering { h.distance } else { -1.0 },
        })
    });
    let centre = contacts[0];
    let mut first = centre;
    for c in contacts[1..].iter().flatten() {
        if first.is_none_or(|f| c.travel < f.travel) {
            first = Some(*c);
        }
    }
    let Some(first) = first else {
        return Ok(Err(JawClosure::Missed { jaw }));
    };
    if first.travel < 0.0 {
        return Ok(Err(JawClosure::StartsInside { jaw }));
    }
    Ok(Ok(match centre {
        // The pad's centre line presses where it meets the surface, unless something stands
        // proud of it by more than BLOCKING_DEPTH and stops the finger first.
        Some(c) if c.travel <= first.travel + BLOCKING_DEPTH => c,
        // Off the object with its centre, or blocked: the finger holds where it touched.
        _ => first,
    }))
}

/// Rays across each pad (along G's x) in [`press_pads`].
pub const PRESS_RAYS_ACROSS: usize = 3;

/// Rays along each pad (along G's z, fingertip to root) in [`press_pads`]: about 1 cm apart
/// on Baxter's 7.85 cm fingers.
pub const PRESS_RAYS_ALONG: usize = 9;

const PRESS_RAYS: usize = PRESS_RAYS_ACROSS * PRESS_RAYS_ALONG;

/// Where one flat pad presses the object once the jaws have closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadContact {
    /// The pressure centre: the mean of the pressed points (m, frame O).
    pub p_OC: Point3<f64>,
    /// Outward unit normal of the object at the contact (frame O): the pad's own normal
    /// (a flat pad pressed on a rounded surface touches it where the surface is tangent to
    /// the pad, and a free object turns a face that meets the pad at a small angle flush with
    /// it), except when only the fingertip's edge touches: the surface's normal there, since
    /// the tip pushes on a face that slopes away from it.
    pub n_out_O: Unit<Vector3<f64>>,
    /// Pad points pressed, of [`PRESS_RAYS_ACROSS`] x [`PRESS_RAYS_ALONG`].
    pub pressed: usize,
    /// Mean distance of the pressed area from its centroid (m): under a uniform pressure the
    /// pad resists a twist about its normal with up to `mu F` times this (a line contact of
    /// length L about L / 4).
    pub torsion_arm: f64,
    /// How far the jaw's inner face moved from fully open to the first touch (m).
    pub travel: f64,
}

/// Both pads pressed on the object: what [`press_pads`] finds when the jaws grip.
#[derive(Debug, Clone, PartialEq)]
pub struct PadGrip {
    pads: [PadContact; 2],
    width: f64,
    points_O: [[Point3<f64>; PRESS_RAYS]; 2],
}

impl PadGrip {
    /// The pads of finger 1 (`-y` of G) and finger 2 (`+y`).
    pub fn pads(&self) -> &[PadContact; 2] {
        &self.pads
    }

    /// The finger gap at the first touch (m).
    pub fn width(&self) -> f64 {
        self.width
    }

    /// The pressed points of pad `jaw` (m, frame O).
    pub fn pressed_points(&self, jaw: usize) -> &[Point3<f64>] {
        &self.points_O[jaw][..self.pads[jaw].pressed]
    }

    /// Nguyen's two-contact test over the pressed areas: `atan(mu)` minus the smallest, over
    /// a pressed point of each pad, of the larger angle between the line joining them and
    /// the two inward normals (rad). At least 0 when some line through the two pads lies in
    /// both friction cones, so the pads can squeeze against each other.
    pub fn cone_margin(&self, mu: f64) -> f64 {
        // Pad 1 pushes along the line into the object, against its outward normal; pad 2
        // pushes back along it, against its own.
        let n1 = -self.pads[0].n_out_O.into_inner();
        let n2 = self.pads[1].n_out_O.into_inner();
        let mut best = (f64::NEG_INFINITY, Vector3::zeros());
        for p in self.pressed_points(0) {
            for q in self.pressed_points(1) {
                let line = q - p;
                let len = line.norm();
                // Touching faces have no line; they cannot squeeze anything either.
                if len > 1e-9 {
                    let cos = line.dot(&n1).min(line.dot(&n2)) / len;
                    if cos > best.0 {
                        best = (cos, line);
                    }
                }
            }
        }
        if best.0 == f64::NEG_INFINITY {
            return mu.atan() - std::f64::consts::FRAC_PI_2;
        }
        // atan2 rather than acos: the angles of good grips are near 0, where acos loses
        // half the digits.
        let angle = |n: &Vector3<f64>| best.1.cross(n).norm().atan2(best.1.dot(n));
        mu.atan() - angle(&n1).max(angle(&n2))
    }
}

/// Closes Baxter-style flat pads at `X_OG` and finds where each presses the object: each
/// jaw's inner face is sampled by [`PRESS_RAYS_ACROSS`] x [`PRESS_RAYS_ALONG`] rays along G's
/// y (across its width, from the fingertip at `z = contact_depth` to the root); the jaw
/// stops at its first touch, and the pad points within the pad's compliance
/// ([`GripperParams::pad_clearance`](gripper_collision::GripperParams::pad_clearance)) of
/// that touch are pressed. The width is the gap at the two first touches. [`close_jaws`]
/// places the contacts where the pad centre's line meets the surface, the planner's view of a
/// grasp; this is the view of a rigid flat pad, which grasp-sim's fingers also are.
///
/// # Errors
/// [`PlanError::JawRay`] when the pose is not finite.
///
/// ```
/// use grasp_planner::press_pads;
/// use gripper_collision::ParallelGripper;
/// use mesh_sampling::{MeshSurface, RepairOptions, shapes};
/// use nalgebra::{Isometry3, Translation3, Vector3};
/// // A 3 cm cube, the fingertips 2 mm below its top face: a flat face is pressed over the
/// // pad's whole overlap with it, here 3 of 9 rows (about 1 cm apart) of 3 points.
/// let cube = MeshSurface::from_raw(shapes::cuboid(Vector3::repeat(0.03))?, &RepairOptions::default())?;
/// let X_OG = Isometry3::from(Translation3::new(0.0, 0.0, 0.013));
/// let grip = press_pads(&cube, &X_OG, &ParallelGripper::baxter())?.unwrap();
/// assert!((grip.width() - 0.03).abs() < 1e-9);
/// assert_eq!(grip.pads()[0].pressed, 9);
/// assert!(grip.pads()[0].n_out_O.y < -0.999 && grip.cone_margin(0.5) > 0.4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn press_pads(
    mesh: &MeshSurface,
    X_OG: &Isometry3<f64>,
    gripper: &ParallelGripper,
) -> Result<Result<PadGrip, JawClosure>, PlanError> {
    let open = gripper.open_width();
    let closed_gap = open - gripper.params().stroke;
    let mut points_O = [[Point3::origin(); PRESS_RAYS]; 2];
    let [points_1, points_2] = &mut points_O;
    let pad_1 = match press_pad(mesh, X_OG, gripper, 0, points_1)? {
        Ok(pad) => pad,
        Err(outcome) => return Ok(Err(outcome)),
    };
    let pad_2 = match press_pad(mesh, X_OG, gripper, 1, points_2)? {
        Ok(pad) => pad,
        Err(outcome) => return Ok(Err(outcome)),
    };
    let pads = [pad_1, pad_2];
    let width = open - pads[0].travel - pads[1].travel;
    if width < closed_gap {
        return Ok(Err(JawClosure::Missed {
            jaw: usize::from(pads[1].travel > pads[0].travel),
        }));
    }
    Ok(Ok(PadGrip {
        pads,
        width,
        points_O,
    }))
}

/// Pad `jaw` pressed on the surface, its pressed points written to `points_O`.
fn press_pad(
    mesh: &MeshSurface,
    X_OG: &Isometry3<f64>,
    gripper: &ParallelGripper,
    jaw: usize,
    points_O: &mut [Point3<f64>; PRESS_RAYS],
) -> Result<Result<PadContact, JawClosure>, PlanError> {
    let p = gripper.params();
    let open = gripper.open_width();
    let dx = 0.9 * p.finger_width / (PRESS_RAYS_ACROSS - 1) as f64;
    let dz = p.finger_length / (PRESS_RAYS_ALONG - 1) as f64;
    // Ray r: column i across, row k from the fingertip towards the root, at (x, z) of G.
    let at = |r: usize| {
        let (i, k) = (r % PRESS_RAYS_ACROSS, r / PRESS_RAYS_ACROSS);
        let x = dx * i as f64 - 0.45 * p.finger_width;
        (i, k, x, p.contact_depth - dz * k as f64)
    };
    let xz: [(f64, f64); PRESS_RAYS] = std::array::from_fn(|r| {
        let (_, _, x, z) = at(r);
        (x, z)
    });
    // None where the ray misses.
    let hits = jaw_rays(mesh, X_OG, open, jaw, &xz)?;
    let mut first = f64::INFINITY;
    for h in hits.iter().flatten() {
        if !h.entering {
            return Ok(Err(JawClosure::StartsInside { jaw }));
        }
        first = first.min(h.distance);
    }
    if !first.is_finite() {
        return Ok(Err(JawClosure::Missed { jaw }));
    }
    let limit = first + p.pad_clearance;
    // Each pressed point stands for its cell of the pad, reaching half-way to a pressed or
    // missing neighbour (the surface ends somewhere between), to where the travel, linear
    // between the two, crosses the pressed limit towards one that is not pressed, and to the
    // pad's edge beyond the outer rays. The torsion arm is the area-weighted mean over the
    // cells of their mean distance from the area's centroid, a cell's own spread adding
    // (width^2 + length^2) / 12 to its centre's squared distance.
    let travel = |i: usize, k: usize| hits[k * PRESS_RAYS_ACROSS + i].map(|h| h.distance);
    let reach = |t: f64, neighbour: Option<Option<f64>>, spacing: f64, edge: f64| match neighbour {
        None => edge,
        Some(None) => spacing / 2.0,
        Some(Some(tn)) if tn <= limit => spacing / 2.0,
        Some(Some(tn)) => spacing * ((limit - t) / (tn - t)).clamp(0.0, 0.5),
    };
    let edge_x = p.finger_width / 2.0 - 0.45 * p.finger_width;
    let mut cells = [(0.0, 0.0, 0.0, 0.0); PRESS_RAYS];
    let mut m = 0;
    let mut p_sum = Vector3::zeros();
    let mut tip_only = true;
    let mut tip_normal = None;
    for (r, hit) in hits.iter().enumerate() {
        let Some(h) = hit.filter(|h| h.distance <= limit) else {
            continue;
        };
        let (i, k, x, z) = at(r);
        let (t, tip) = (h.distance, k == 0);
        points_O[m] = h.p_OH;
        p_sum += h.p_OH.coords;
        tip_only &= tip;
        if tip && t == first {
            tip_normal = Some(h.n_out_O);
        }
        let nb = |di: isize, dk: isize| {
            let (i2, k2) = (i as isize + di, k as isize + dk);
            ((0..PRESS_RAYS_ACROSS as isize).contains(&i2)
                && (0..PRESS_RAYS_ALONG as isize).contains(&k2))
            .then(|| travel(i2 as usize, k2 as usize))
        };
        let x0 = x - reach(t, nb(-1, 0), dx, edge_x);
        let x1 = x + reach(t, nb(1, 0), dx, edge_x);
        let z1 = z + reach(t, nb(0, -1), dz, 0.0);
        let z0 = z - reach(t, nb(0, 1), dz, 0.0);
        cells[m] = ((x0 + x1) / 2.0, (z0 + z1) / 2.0, x1 - x0, z1 - z0);
        m += 1;
    }
    let cells = &cells[..m];
    let area: f64 = cells.iter().map(|c| c.2 * c.3).sum();
    let torsion_arm = if area > 0.0 {
        let cx = cells.iter().map(|c| c.2 * c.3 * c.0).sum::<f64>() / area;
        let cz = cells.iter().map(|c| c.2 * c.3 * c.1).sum::<f64>() / area;
        cells
            .iter()
            .map(|&(x, z, w, l)| {
                w * l * ((x - cx).powi(2) + (z - cz).powi(2) + (w * w + l * l) / 12.0).sqrt()
            })
            .sum::<f64>()
            / area
    } else {
        0.0
    };
    let sign = if jaw == 0 { -1.0 } else { 1.0 };
    let pad_normal = Unit::new_unchecked(X_OG.rotation * Vector3::new(0.0, sign, 0.0));
    Ok(Ok(PadContact {
        p_OC: Point3::from(p_sum / m as f64),
        n_out_O: match tip_normal {
            Some(n_out) if tip_only => n_out,
            _ => pad_normal,
        },
        pressed: m,
        torsion_arm,
        travel: first,
    }))
}
