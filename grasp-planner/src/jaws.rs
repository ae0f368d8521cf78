//! Where the closing jaws of a parallel gripper first touch a mesh.
//!
//! A grasp seen from the gripper is a pose `X_OG` (G: origin at the jaw centre, y the closing
//! axis, z the approach from palm to fingertips, as in gripper-collision) and nothing else: its
//! contacts are not chosen but found, by opening the jaws fully and closing them along y until
//! each inner face meets the surface. The course's planner works the other way round (pick two
//! surface points, put the fingertips on them), which is why a few millimetres of pose error
//! leave its pads off the object.

use gripper_collision::ParallelGripper;
use mesh_sampling::MeshSurface;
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

/// Jaw `jaw`'s contact closing from fully open, or the outcome that ends the closing.
fn first_touch(
    mesh: &MeshSurface,
    X_OG: &Isometry3<f64>,
    gripper: &ParallelGripper,
    jaw: usize,
) -> Result<Result<JawContact, JawClosure>, PlanError> {
    let p = gripper.params();
    let open = gripper.open_width();
    // Finger 1 sits at -y and closes along +y.
    let sign = if jaw == 0 { -1.0 } else { 1.0 };
    let d_O = X_OG.rotation * Vector3::new(0.0, -sign, 0.0);
    let cast = |x: f64, z: f64| -> Result<Option<JawContact>, PlanError> {
        let p_OR = X_OG * Point3::new(x, sign * open / 2.0, z);
        // Unbounded, so that a face met from behind at any distance shows the ray started
        // inside; a touch counts as far as the other jaw's open face (an off-centre object
        // is pushed by the first jaw to touch, so one jaw may travel more than half the gap).
        let hit = mesh
            .cast_ray(&p_OR, &d_O, f64::INFINITY)
            .map_err(|source| PlanError::JawRay { jaw, source })?;
        Ok(hit
            .filter(|h| !h.entering || h.distance <= open)
            .map(|h| JawContact {
                p_OC: h.p_OH,
                n_out_O: h.n_out_O,
                // Met from behind: negative travel, so it is the first touch and says so.
                travel: if h.entering { h.distance } else { -1.0 },
            }))
    };
    let centre = cast(0.0, 0.0)?;
    let mut first = centre;
    for i in 0..PAD_RAYS_ACROSS {
        // Not the very edge: a ray grazing the face's border decides nothing.
        let x = 0.9 * p.finger_width * (i as f64 / (PAD_RAYS_ACROSS - 1) as f64 - 0.5);
        for k in 0..PAD_RAYS_ALONG {
            let z = p.contact_depth - p.finger_length * k as f64 / (PAD_RAYS_ALONG - 1) as f64;
            if let Some(c) = cast(x, z)?
                && first.is_none_or(|f| c.travel < f.travel)
            {
                first = Some(c);
            }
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
