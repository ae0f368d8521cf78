//! An SVG picture of the arm's path in base: a top view (Baxter at the bottom looking up the
//! page) and a front view (looking at Baxter), with the gripper's path, the named waypoints,
//! the arm's skeleton at chosen waypoints and the objects before and after.

use std::fmt::Write as _;

use baxter_driver::Chain;
use nalgebra::{Isometry3, Point3};

use baxter_pick::ExecutionLog;

const W: f64 = 480.0;
const H: f64 = 420.0;
const M: f64 = 30.0;

/// Something to draw.
#[derive(Debug, Clone, Default)]
pub struct PathPicture {
    /// Title line.
    pub title: String,
    /// Gripper paths (m, base), one colour each, with a legend label.
    pub paths: Vec<(String, Vec<Point3<f64>>)>,
    /// Named waypoints (m, base).
    pub waypoints: Vec<(String, Point3<f64>)>,
    /// Arm skeletons: polylines through the chain's frame origins (m, base).
    pub skeletons: Vec<Vec<Point3<f64>>>,
    /// Objects as point sets (m, base): label, points, RGB colour.
    pub objects: Vec<(String, Vec<Point3<f64>>, &'static str)>,
    /// Table top height (m, base).
    pub table_z: f64,
}

const COLOURS: [&str; 4] = ["#1565c0", "#e65100", "#6a1b9a", "#2e7d32"];

/// The skeleton of `chain` at `q`: the origins of every frame on the chain (m, base).
pub fn skeleton(chain: &Chain, q: &[f64]) -> Vec<Point3<f64>> {
    let mut poses: Vec<Isometry3<f64>> = Vec::new();
    if chain.all_frame_poses(q, &mut poses).is_err() {
        return Vec::new();
    }
    poses
        .iter()
        .map(|X| Point3::from(X.translation.vector))
        .collect()
}

impl PathPicture {
    /// Adds a pick's log: its path, its waypoints, and the arm at `grasp` and `place`.
    pub fn add_log(&mut self, label: &str, chain: &Chain, log: &ExecutionLog) {
        self.paths.push((label.to_string(), log.path_B.clone()));
        for w in &log.waypoints {
            self.waypoints.push((
                format!("{label}: {}", w.name),
                Point3::from(w.X_BE.translation.vector),
            ));
            if w.name == "grasp" || w.name == "place" {
                self.skeletons.push(skeleton(chain, &w.joints));
            }
        }
    }

    /// Renders the SVG text.
    pub fn render(&self) -> String {
        // Views: top (right = -y, up = x) and front (right = -y, up = z).
        let top = |p: &Point3<f64>| [-p.y, p.x];
        let front = |p: &Point3<f64>| [-p.y, p.z];
        let mut all: Vec<Point3<f64>> = Vec::new();
        for (_, p) in &self.paths {
            all.extend(p.iter().copied());
        }
        for (_, p, _) in &self.objects {
            all.extend(p.iter().copied());
        }
        for s in &self.skeletons {
            all.extend(s.iter().copied());
        }
        if all.is_empty() {
            all.push(Point3::origin());
        }
        let mut s = String::new();
        let total_w = 2.0 * W;
        let total_h = H + 40.0 + 18.0 * self.paths.len() as f64;
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{total_w:.0}\" height=\"{total_h:.0}\" viewBox=\"0 0 {total_w:.0} {total_h:.0}\">"
        );
        let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>");
        let _ = writeln!(
            s,
            "<text x=\"8\" y=\"20\" font-family=\"sans-serif\" font-size=\"15\" font-weight=\"bold\">{}</text>",
            escape(&self.title)
        );
        for (k, (view, name, is_top)) in [
            (
                &top as &dyn Fn(&Point3<f64>) -> [f64; 2],
                "top view (x up the page, y to the left)",
                true,
            ),
            (
                &front as &dyn Fn(&Point3<f64>) -> [f64; 2],
                "front view (z up, y to the left)",
                false,
            ),
        ]
        .into_iter()
        .enumerate()
        {
            let ox = k as f64 * W;
            let oy = 30.0;
            let pts: Vec<[f64; 2]> = all.iter().map(view).collect();
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in &pts {
                lo = [lo[0].min(p[0]), lo[1].min(p[1])];
                hi = [hi[0].max(p[0]), hi[1].max(p[1])];
            }
            if !is_top {
                lo[1] = lo[1].min(self.table_z);
            }
            let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
            let scale = (W.min(H) - 2.0 * M) / span;
            let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
            let px = |p: [f64; 2]| {
                (
                    ox + W / 2.0 + (p[0] - c[0]) * scale,
                    oy + H / 2.0 - (p[1] - c[1]) * scale,
                )
            };
            let _ = writeln!(
                s,
                "<rect x=\"{:.1}\" y=\"{oy:.1}\" width=\"{:.1}\" height=\"{H:.1}\" fill=\"#ffffff\" stroke=\"#bdbdbd\"/>",
                ox + 4.0,
                W - 8.0
            );
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"12\">{name}</text>",
                ox + 10.0,
                oy + 16.0
            );
            if !is_top {
                let (_, y) = px([0.0, self.table_z]);
                let _ = writeln!(
                    s,
                    "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#8d6e63\" stroke-width=\"3\"/>",
                    ox + 6.0,
                    ox + W - 6.0
                );
            }
            for (_, p, colour) in &self.objects {
                let step = (p.len() / 600).max(1);
                for q in p.iter().step_by(step) {
                    let (x, y) = px(view(q));
                    let _ = writeln!(
                        s,
                        "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"1.2\" fill=\"{colour}\" fill-opacity=\"0.6\"/>"
                    );
                }
            }
            for sk in &self.skeletons {
                let line: Vec<String> = sk
                    .iter()
                    .map(|q| {
                        let (x, y) = px(view(q));
                        format!("{x:.1},{y:.1}")
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"#757575\" stroke-width=\"2\" stroke-opacity=\"0.6\"/>",
                    line.join(" ")
                );
            }
            for (i, (_, path)) in self.paths.iter().enumerate() {
                let line: Vec<String> = path
                    .iter()
                    .map(|q| {
                        let (x, y) = px(view(q));
                        format!("{x:.1},{y:.1}")
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"/>",
                    line.join(" "),
                    COLOURS[i % COLOURS.len()]
                );
            }
            for (label, p) in &self.waypoints {
                let (x, y) = px(view(p));
                let _ = writeln!(
                    s,
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"#d32f2f\"><title>{}</title></circle>",
                    escape(label)
                );
            }
        }
        for (i, (label, _)) in self.paths.iter().enumerate() {
            let y = H + 50.0 + 18.0 * i as f64;
            let _ = writeln!(
                s,
                "<line x1=\"10\" y1=\"{:.1}\" x2=\"40\" y2=\"{:.1}\" stroke=\"{}\" stroke-width=\"2\"/><text x=\"46\" y=\"{y:.1}\" font-family=\"sans-serif\" font-size=\"12\">{} (waypoints red, arm at grasp and place grey)</text>",
                y - 4.0,
                y - 4.0,
                COLOURS[i % COLOURS.len()],
                escape(label)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picture_has_both_views_and_every_path() {
        let pic = PathPicture {
            title: "a <test>".into(),
            paths: vec![(
                "pawn".into(),
                vec![Point3::new(0.6, 0.3, 0.1), Point3::new(0.7, 0.3, -0.1)],
            )],
            waypoints: vec![("grasp".into(), Point3::new(0.7, 0.3, -0.1))],
            skeletons: vec![],
            objects: vec![("pawn".into(), vec![Point3::new(0.7, 0.3, -0.2)], "#888")],
            table_z: -0.2,
        };
        let s = pic.render();
        assert!(s.starts_with("<svg"));
        assert!(s.contains("top view") && s.contains("front view"));
        assert_eq!(s.matches("<polyline").count(), 2); // one path, two views
        assert!(s.contains("a &lt;test&gt;"));
        assert!(s.trim_end().ends_with("</svg>"));
    }
}
