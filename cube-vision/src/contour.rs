//! Blob outlines: Moore-neighbour contour tracing, sub-pixel boundary points, convex hulls and
//! polygon simplification.

use nalgebra::{Point2, Vector2};

/// Neighbour offsets, clockwise on screen (y down) starting east.
const DIRS: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Traces the outer boundary of the 8-connected blob `mask` (`w * h`, row-major) that contains
/// its first pixel in raster order. Returns the boundary pixels in order (clockwise on screen),
/// each pixel once per visit; empty when the mask is empty.
pub fn trace_outer(mask: &[bool], w: usize, h: usize) -> Vec<(i32, i32)> {
    let Some(first) = mask.iter().position(|&m| m) else {
        return Vec::new();
    };
    let inside = |x: i32, y: i32| {
        x >= 0
            && y >= 0
            && (x as usize) < w
            && (y as usize) < h
            && mask[y as usize * w + x as usize]
    };
    let start = ((first % w) as i32, (first / w) as i32);
    let mut chain = vec![start];
    let mut cur = start;
    // The backtrack neighbour: west of the first raster pixel is outside by construction.
    let mut back = 4usize;
    let mut second: Option<(i32, i32)> = None;
    let cap = 4 * mask.len() + 8;
    for _ in 0..cap {
        let mut next = None;
        for i in 1..=8 {
            let d = (back + i) % 8;
            let (nx, ny) = (cur.0 + DIRS[d].0, cur.1 + DIRS[d].1);
            if inside(nx, ny) {
                next = Some(((nx, ny), d));
                break;
            }
        }
        let Some((n, d)) = next else {
            return chain; // isolated pixel
        };
        if cur == start {
            match second {
                None => second = Some(n),
                Some(s) if s == n => {
                    chain.pop(); // the start pixel was pushed again on return
                    return chain;
                }
                Some(_) => {}
            }
        }
        // New backtrack: the neighbour examined just before `n`, seen from `n`.
        let prev_dir = (d + 7) % 8;
        let b = (cur.0 + DIRS[prev_dir].0, cur.1 + DIRS[prev_dir].1);
        back = DIRS
            .iter()
            .position(|&o| (n.0 + o.0, n.1 + o.1) == b)
            .unwrap_or((d + 4) % 8);
        cur = n;
        chain.push(cur);
    }
    chain
}

/// The colour direction of a blob: the mean colour of its interior pixels (those whose four
/// neighbours are in the blob too), scaled to unit length; the mean of all its pixels when it has
/// no interior. Every face of a uniformly coloured cube, however it is lit, has this direction.
pub(crate) fn blob_colour_direction(
    mask: &[bool],
    rgb: &[[u8; 3]],
    w: usize,
    h: usize,
) -> Option<[f64; 3]> {
    let inside = |x: usize, y: usize| mask[y * w + x];
    let (mut interior_sum, mut all_sum) = ([0.0f64; 3], [0.0f64; 3]);
    for y in 0..h {
        for x in 0..w {
            if !inside(x, y) {
                continue;
            }
            let c = rgb[y * w + x].map(f64::from);
            let interior = x > 0
                && y > 0
                && x + 1 < w
                && y + 1 < h
                && inside(x - 1, y)
                && inside(x + 1, y)
                && inside(x, y - 1)
                && inside(x, y + 1);
            for k in 0..3 {
                all_sum[k] += c[k];
                if interior {
                    interior_sum[k] += c[k];
                }
            }
        }
    }
    let m = if interior_sum.iter().any(|&v| v > 0.0) {
        interior_sum
    } else {
        all_sum
    };
    let n = m.iter().map(|v| v * v).sum::<f64>().sqrt();
    (n > 0.0).then(|| m.map(|v| v / n))
}

/// Sub-pixel boundary points of a blob of colour direction `face` (see
/// [`blob_colour_direction`]): for every boundary pixel `c` (inside) and each of its
/// 4-neighbours `q` outside the blob, the point on the line through `c` and `q` where the blob
/// covers half a pixel, within 2 pixels of `c`. Coordinates are in the region's pixels.
///
/// Coverage comes from unmixing each pixel of the profile `c - 3 .. c + 3` as
/// `a * face + b * background`, the background being the colour 2 (else 3) pixels outside:
/// `1 - b` is linear in how much of the pixel the blob covers, whatever the brightness of the
/// face (or faces) next to the edge. Saturation cut at one level (what this
/// replaced) is not: a mixed pixel's saturation reaches half the face's only where the face covers
/// `T / (V_face + T)` of it (`T` the grey background's value), so edges along faces darker
/// than the table move inwards and along brighter ones outwards, by up to about half a pixel
/// under a directional light, which turns the fitted outline. A level taken from the face
/// further inside fails the other way, on a dark face seen almost edge-on in front of a bright
/// one. When the background's colour is too close to black or to the face's direction for
/// unmixing, the profile's chroma, cut half-way between its values inside and outside, stands
/// in.
pub(crate) fn subpixel_boundary_unmixed(
    chain: &[(i32, i32)],
    mask: &[bool],
    rgb: &[[u8; 3]],
    w: usize,
    h: usize,
    face: [f64; 3],
) -> Vec<Point2<f64>> {
    type Sample = Option<([f64; 3], bool)>;
    let at = |x: i32, y: i32| -> Sample {
        (x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h).then(|| {
            let j = y as usize * w + x as usize;
            (rgb[j].map(f64::from), mask[j])
        })
    };
    let chroma = |c: &[f64; 3]| c[0].max(c[1]).max(c[2]) - c[0].min(c[1]).min(c[2]);
    let mean = |v: &[Option<[f64; 3]>]| -> Option<[f64; 3]> {
        let n = v.iter().flatten().count();
        (n > 0).then(|| {
            let mut m = [0.0; 3];
            for c in v.iter().flatten() {
                for k in 0..3 {
                    m[k] += c[k] / n as f64;
                }
            }
            m
        })
    };
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut seen = vec![0u8; w * h];
    let mut out = Vec::with_capacity(chain.len() * 2);
    for &(x, y) in chain {
        let i = y as usize * w + x as usize;
        for (k, (dx, dy)) in [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
            .into_iter()
            .enumerate()
        {
            if seen[i] & (1 << k) != 0 {
                continue;
            }
            seen[i] |= 1 << k;
            if !matches!(at(x + dx, y + dy), Some((_, false))) {
                continue;
            }
            // The profile along the step, t = -3..=3 pixels from c (t = 1 is q).
            let prof: [Sample; 7] =
                std::array::from_fn(|m| at(x + (m as i32 - 3) * dx, y + (m as i32 - 3) * dy));
            let colour = |t: i32| prof[(t + 3) as usize].map(|p| p.0);
            let inside = |t: i32| prof[(t + 3) as usize].filter(|p| p.1).map(|p| p.0);
            let outside = |t: i32| prof[(t + 3) as usize].filter(|p| !p.1).map(|p| p.0);
            // The background nearest the edge that the blob does not reach (2 pixels out, where
            // a 0.7 px blur leaves under 1% of the blob): a contact shadow or the table's grain
            // a few pixels further out would bias the coverage.
            let Some(bg) = outside(2).or_else(|| outside(3)).or_else(|| colour(1)) else {
                continue;
            };
            // Coverage of each profile pixel: least squares of p = a face + b bg, coverage 1 - b.
            let (ff, fb, bb) = (dot(&face, &face), dot(&face, &bg), dot(&bg, &bg));
            let det = ff * bb - fb * fb;
            let coverage: [Option<f64>; 7] = if bb > 400.0 && det > 0.05 * ff * bb {
                std::array::from_fn(|m| {
                    prof[m].map(|(p, _)| 1.0 - (ff * dot(&bg, &p) - fb * dot(&face, &p)) / det)
                })
            } else {
                // Chroma between its local values inside and outside.
                let hi = mean(&[inside(-2), inside(-3)])
                    .or_else(|| inside(-1))
                    .or_else(|| colour(0))
                    .map_or(0.0, |c| chroma(&c));
                let lo = chroma(&bg);
                if hi <= lo {
                    [None; 7]
                } else {
                    std::array::from_fn(|m| prof[m].map(|(p, _)| (chroma(&p) - lo) / (hi - lo)))
                }
            };
            let cov = |t: i32| coverage[(t + 3) as usize];
            // The half-coverage crossing nearest the mask's edge: between c and q first, then
            // further in or out.
            let mut t_edge = 0.5;
            for t in [0, -1, 1, -2] {
                if let (Some(a), Some(b)) = (cov(t), cov(t + 1))
                    && a >= 0.5
                    && b < 0.5
                {
                    t_edge = f64::from(t) + (a - 0.5) / (a - b);
                    break;
                }
            }
            out.push(Point2::new(
                f64::from(x) + t_edge * f64::from(dx),
                f64::from(y) + t_edge * f64::from(dy),
            ));
        }
    }
    out
}

fn cross(o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise in the coordinates' own orientation
/// (positive signed area), without collinear points.
pub fn convex_hull(points: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut p: Vec<Point2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<Point2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point2<f64>>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in iter {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
}

/// Signed area of a polygon (positive when counter-clockwise in its own coordinates).
pub fn signed_area(poly: &[Point2<f64>]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| poly[i].x * poly[(i + 1) % n].y - poly[(i + 1) % n].x * poly[i].y)
        .sum::<f64>()
        * 0.5
}

/// Distance from `p` to the line through `a` and `b`.
fn line_distance(p: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let d: Vector2<f64> = b - a;
    let n = d.norm();
    if n < 1e-12 {
        (p - a).norm()
    } else {
        cross(a, b, p).abs() / n
    }
}

/// Simplifies a closed polygon by repeatedly deleting the vertex closest to the chord of its two
/// neighbours, while more than `max_vertices` remain or that distance is below `tolerance`,
/// never going below `min_vertices`.
pub fn simplify_closed(
    poly: &[Point2<f64>],
    min_vertices: usize,
    max_vertices: usize,
    tolerance: f64,
) -> Vec<Point2<f64>> {
    let mut p = poly.to_vec();
    while p.len() > min_vertices.max(3) {
        let n = p.len();
        let (k, d) = (0..n)
            .map(|i| {
                (
                    i,
                    line_distance(&p[i], &p[(i + n - 1) % n], &p[(i + 1) % n]),
                )
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("n > 3");
        if n <= max_vertices && d >= tolerance {
            break;
        }
        p.remove(k);
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn traces_a_rectangle_clockwise_once() {
        let (w, h) = (6, 5);
        let mut m = vec![false; w * h];
        for y in 1..4 {
            for x in 1..5 {
                m[y * w + x] = true;
            }
        }
        let c = trace_outer(&m, w, h);
        // A 4x3 rectangle has 4 + 4 + 2 boundary pixels, each visited once.
        assert_eq!(c.len(), 10);
        assert_eq!(c[0], (1, 1));
        assert_eq!(c[1], (2, 1));
        assert_eq!(c[3], (4, 1));
        assert_eq!(c[4], (4, 2));
        assert_eq!(*c.last().unwrap(), (1, 2));
    }

    #[test]
    fn traces_single_pixel_and_thin_line() {
        let m = [false, true, false];
        assert_eq!(trace_outer(&m, 3, 1), vec![(1, 0)]);
        let m = [true, true, true];
        assert_eq!(trace_outer(&m, 3, 1), vec![(0, 0), (1, 0), (2, 0), (1, 0)]);
    }

    /// A face covering `x < edge` on rows 2..8 of a grey table, its right edge blurred into a
    /// 2-pixel linear ramp (coverage `0.5 + (edge - x) / 2` at pixel centre `x`).
    fn face_on_table(face: [f64; 3], table: f64, edge: f64) -> (Vec<[u8; 3]>, Vec<bool>) {
        let (w, h) = (20, 10);
        let mut rgb = vec![[0u8; 3]; w * h];
        let mut mask = vec![false; w * h];
        for y in 0..h {
            for x in 0..w {
                let a = if (2..8).contains(&y) {
                    (0.5 + (edge - x as f64) / 2.0).clamp(0.0, 1.0) * f64::from(u8::from(x >= 2))
                } else {
                    0.0
                };
                rgb[y * w + x] = face.map(|f| (a * f + (1.0 - a) * table).round() as u8);
                mask[y * w + x] = a > 0.3;
            }
        }
        (rgb, mask)
    }

    #[test]
    fn unmixed_edges_do_not_depend_on_the_face_brightness() {
        let (w, h) = (20, 10);
        let albedo = [200.0, 30.0, 35.0];
        for gain in [0.36, 0.6, 0.85, 1.2] {
            for edge in [10.0, 10.3, 10.5, 10.8] {
                let face = albedo.map(|c| c * gain);
                let (rgb, mask) = face_on_table(face, 127.0, edge);
                let chain = trace_outer(&mask, w, h);
                let dir = blob_colour_direction(&mask, &rgb, w, h).unwrap();
                let pts = subpixel_boundary_unmixed(&chain, &mask, &rgb, w, h, dir);
                let right: Vec<_> = pts
                    .iter()
                    .filter(|p| p.x > 5.0 && p.y.fract() == 0.0 && (3.0..=6.0).contains(&p.y))
                    .collect();
                assert_eq!(right.len(), 4, "gain {gain} edge {edge}: {pts:?}");
                for p in right {
                    // 8-bit rounding of the mixed pixel bounds the error.
                    assert!((p.x - edge).abs() < 0.02, "gain {gain} edge {edge}: {p:?}");
                }
            }
        }
    }

    #[test]
    fn hull_and_simplification_of_a_noisy_square() {
        let mut pts = Vec::new();
        for i in 0..=20 {
            let t = f64::from(i) / 20.0;
            pts.push(Point2::new(10.0 * t, 0.0));
            pts.push(Point2::new(10.0, 10.0 * t));
            pts.push(Point2::new(10.0 * t, 10.0 + 0.1 * (t * 9.0).sin()));
            pts.push(Point2::new(0.0, 10.0 * t));
        }
        let hull = convex_hull(&pts);
        assert!(signed_area(&hull) > 99.0 && signed_area(&hull) < 102.0);
        let s = simplify_closed(&hull, 4, 6, 0.5);
        assert_eq!(s.len(), 4);
        for c in [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)] {
            assert!(
                s.iter()
                    .any(|p| (p.x - c.0).abs() < 0.2 && (p.y - c.1).abs() < 0.2),
                "{c:?} in {s:?}"
            );
        }
    }
}
