//! SVG pictures of planned grasps, written by hand: per grasp a side view (looking along x of
//! the grasp frame, so the closing axis runs left to right and the gripper comes down from the
//! top) and a top view, each with the shaded mesh, the contacts, the closing axis and the
//! gripper's finger and palm boxes at the chosen roll angle.

use std::fmt::Write as _;

use mesh_sampling::MeshSurface;
use nalgebra::{Isometry3, Point3, Vector3};

use grasp_planner::{PlanConfig, PlanResult, PlannedGrasp};

use crate::error::AppError;

const PANEL: f64 = 360.0;
const MARGIN: f64 = 24.0;
const TITLE: f64 = 22.0;

/// An orthographic view: screen right `r`, screen up `u`, and the viewing direction
/// `d = -(r x u)` (from the eye into the scene), all in O.
struct View {
    r: Vector3<f64>,
    u: Vector3<f64>,
    d: Vector3<f64>,
}

impl View {
    fn new(r: Vector3<f64>, u: Vector3<f64>) -> Self {
        Self {
            d: -r.cross(&u),
            r,
            u,
        }
    }

    fn project(&self, p: &Point3<f64>) -> [f64; 2] {
        [p.coords.dot(&self.r), p.coords.dot(&self.u)]
    }
}

/// Maps view coordinates (m) into a panel's pixels.
struct Fit {
    scale: f64,
    cx: f64,
    cy: f64,
    ox: f64,
    oy: f64,
}

impl Fit {
    fn new(points: &[[f64; 2]], ox: f64, oy: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
        Self {
            scale: (PANEL - 2.0 * MARGIN) / span,
            cx: (lo[0] + hi[0]) / 2.0,
            cy: (lo[1] + hi[1]) / 2.0,
            ox,
            oy,
        }
    }

    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (
            self.ox + PANEL / 2.0 + (p[0] - self.cx) * self.scale,
            self.oy + TITLE + PANEL / 2.0 - (p[1] - self.cy) * self.scale,
        )
    }
}

/// The corners (m, frame O) of the gripper's two fingers and palm at the grasp pose.
fn gripper_boxes(g: &PlannedGrasp, cfg: &PlanConfig) -> Vec<[Point3<f64>; 8]> {
    let p = cfg.gripper.params();
    let half_gap = g.candidate.width / 2.0;
    let (fw, t, len, cd) = (
        p.finger_width / 2.0,
        p.finger_thickness,
        p.finger_length,
        p.contact_depth,
    );
    let front = cd - p.palm_offset;
    let boxes_G = [
        ([-fw, -(half_gap + t), cd - len], [fw, -half_gap, cd]),
        ([-fw, half_gap, cd - len], [fw, half_gap + t, cd]),
        (
            [
                -p.palm_size.x / 2.0,
                -p.palm_size.y / 2.0,
                front - p.palm_size.z,
            ],
            [p.palm_size.x / 2.0, p.palm_size.y / 2.0, front],
        ),
    ];
    boxes_G
        .iter()
        .map(|(lo, hi)| corners(&g.X_OG, lo, hi))
        .collect()
}

fn corners(X_OG: &Isometry3<f64>, lo: &[f64; 3], hi: &[f64; 3]) -> [Point3<f64>; 8] {
    std::array::from_fn(|i| {
        let c = Point3::new(
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        );
        X_OG * c
    })
}

/// Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise.
fn hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut out: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = out.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0
            {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

fn poly(s: &mut String, pts: &[(f64, f64)], style: &str) {
    s.push_str("<polygon points=\"");
    for (i, (x, y)) in pts.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{x:.1},{y:.1}");
    }
    let _ = writeln!(s, "\" {style}/>");
}

/// Draws one panel at pixel offset (ox, oy).
fn panel(
    s: &mut String,
    mesh: &MeshSurface,
    view: &View,
    grasp: Option<(&PlannedGrasp, &PlanConfig)>,
    title: &str,
    ox: f64,
    oy: f64,
) {
    let verts: Vec<[f64; 2]> = mesh.vertices().iter().map(|p| view.project(p)).collect();
    let boxes = grasp
        .map(|(g, cfg)| gripper_boxes(g, cfg))
        .unwrap_or_default();
    let mut fit_pts = verts.clone();
    for b in &boxes {
        fit_pts.extend(b.iter().map(|p| view.project(p)));
    }
    let fit = Fit::new(&fit_pts, ox, oy);
    let _ = writeln!(
        s,
        "<rect x=\"{ox:.1}\" y=\"{oy:.1}\" width=\"{PANEL}\" height=\"{:.1}\" fill=\"#ffffff\" stroke=\"#cccccc\"/>",
        PANEL + TITLE
    );
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"13\">{title}</text>",
        ox + 6.0,
        oy + 16.0
    );
    // Light from over the viewer's shoulder.
    let light = (-view.d + view.u * 0.5 + view.r * 0.3).normalize();
    let closed = mesh.is_closed();
    let mut tris: Vec<(f64, usize, f64)> = Vec::new();
    for (t, (tri, n)) in mesh.triangles().iter().zip(mesh.face_normals()).enumerate() {
        let facing = -n.dot(&view.d);
        if closed && facing <= 0.0 {
            continue;
        }
        let depth: f64 = tri
            .iter()
            .map(|&i| mesh.vertices()[i as usize].coords.dot(&view.d))
            .sum();
        let lambert = if closed {
            n.dot(&light).max(0.0)
        } else {
            n.dot(&light).abs()
        };
        tris.push((depth, t, 0.3 + 0.7 * lambert));
    }
    // Painter's algorithm: farthest first.
    tris.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    for (_, t, shade) in tris {
        let pts: Vec<(f64, f64)> = mesh.triangles()[t]
            .iter()
            .map(|&i| fit.px(verts[i as usize]))
            .collect();
        let (r, g, b) = (
            (90.0 + 130.0 * shade) as u8,
            (100.0 + 125.0 * shade) as u8,
            (120.0 + 120.0 * shade) as u8,
        );
        let colour = format!("#{r:02x}{g:02x}{b:02x}");
        poly(
            s,
            &pts,
            &format!("fill=\"{colour}\" stroke=\"{colour}\" stroke-width=\"0.4\""),
        );
    }
    let Some((g, _)) = grasp else {
        return;
    };
    for b in &boxes {
        let pts = hull(b.iter().map(|p| fit.px(view.project(p))).collect());
        poly(
            s,
            &pts,
            "fill=\"#2e7d32\" fill-opacity=\"0.25\" stroke=\"#1b5e20\" stroke-width=\"1.5\"",
        );
    }
    let [a, b] = g.candidate.contacts.map(|c| fit.px(view.project(&c.p_OS)));
    // The closing axis, extended a little past both contacts.
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let _ = writeln!(
        s,
        "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#d32f2f\" stroke-width=\"2\" stroke-dasharray=\"5,3\"/>",
        a.0 - 0.25 * dx,
        a.1 - 0.25 * dy,
        b.0 + 0.25 * dx,
        b.1 + 0.25 * dy
    );
    for (x, y) in [a, b] {
        let _ = writeln!(
            s,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4.5\" fill=\"#d32f2f\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>"
        );
    }
}

/// The picture of a planning result: one row per grasp (side view, top view); the bare mesh
/// from above when no grasp was found; `metric` is the ranking metric's name for the title.
pub fn plan_picture(
    mesh: &MeshSurface,
    result: &PlanResult,
    cfg: &PlanConfig,
    metric: &str,
) -> String {
    let rows = result.grasps.len().max(1);
    let (w, h) = (2.0 * PANEL, rows as f64 * (PANEL + TITLE) + 30.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"#f5f5f5\"/>");
    let _ = writeln!(
        s,
        "<text x=\"8\" y=\"20\" font-family=\"sans-serif\" font-size=\"14\" font-weight=\"bold\">{} grasps, metric {}: contacts (red), closing axis (dashed), gripper (green)</text>",
        result.grasps.len(),
        metric
    );
    let top = View::new(Vector3::x(), Vector3::y());
    if result.grasps.is_empty() {
        panel(
            &mut s,
            mesh,
            &top,
            None,
            "top view: no feasible grasp",
            0.0,
            30.0,
        );
    }
    for (i, g) in result.grasps.iter().enumerate() {
        let oy = 30.0 + i as f64 * (PANEL + TITLE);
        let R = g.X_OG.rotation;
        let side = View::new(R * Vector3::y(), -(R * Vector3::z()));
        let title = format!(
            "#{} score {:.3}, roll {} ({:.0} deg): side",
            i + 1,
            g.score,
            g.roll_index,
            g.theta.to_degrees()
        );
        panel(&mut s, mesh, &side, Some((g, cfg)), &title, 0.0, oy);
        panel(
            &mut s,
            mesh,
            &top,
            Some((g, cfg)),
            &format!("#{} top view", i + 1),
            PANEL,
            oy,
        );
    }
    s.push_str("</svg>\n");
    s
}

/// Rasterises an SVG document to PNG bytes with resvg (text in the system's sans-serif font;
/// without fonts installed the labels are left out, everything else is drawn).
///
/// # Errors
/// A message when the SVG does not parse or the PNG cannot be encoded.
pub fn png_of(svg: &str) -> Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    let mut options = usvg::Options::default();
    let fonts = options.fontdb_mut();
    fonts.load_system_fonts();
    // fontdb maps the generic `sans-serif` to Arial, which Linux rarely has.
    let family = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "Arial"]
        .into_iter()
        .find(|name| {
            fonts
                .faces()
                .any(|f| f.families.iter().any(|(n, _)| n == name))
        })
        .map(str::to_owned)
        .or_else(|| {
            fonts
                .faces()
                .next()
                .and_then(|f| f.families.first())
                .map(|(n, _)| n.clone())
        });
    if let Some(family) = family {
        fonts.set_sans_serif_family(family);
    }
    let tree =
        usvg::Tree::from_str(svg, &options).map_err(|e| format!("SVG does not parse: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("cannot allocate a {}x{} image", size.width(), size.height()))?;
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| format!("PNG encoding failed: {e}"))
}

/// Writes `svg` to `svg_path` and its rasterisation to `png_path`, each when given.
///
/// # Errors
/// [`AppError::Failure`] naming the file that could not be written or the SVG that could not
/// be rasterised.
pub fn write_picture(
    svg: &str,
    svg_path: Option<&std::path::Path>,
    png_path: Option<&std::path::Path>,
) -> Result<(), AppError> {
    if let Some(path) = svg_path {
        std::fs::write(path, svg).map_err(|e| {
            AppError::Failure(format!("cannot write SVG to {}: {e}", path.display()))
        })?;
    }
    if let Some(path) = png_path {
        let png = png_of(svg).map_err(AppError::Failure)?;
        std::fs::write(path, png).map_err(|e| {
            AppError::Failure(format!("cannot write PNG to {}: {e}", path.display()))
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point_is_the_square() {
        let h = hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.5),
            (1.0, 1.0),
            (0.0, 1.0),
        ]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(0.5, 0.5)));
    }

    #[test]
    fn views_are_right_handed() {
        let v = View::new(Vector3::x(), Vector3::y());
        assert_eq!(v.d, -Vector3::z());
        assert_eq!(v.project(&Point3::new(1.0, 2.0, 3.0)), [1.0, 2.0]);
    }
}
