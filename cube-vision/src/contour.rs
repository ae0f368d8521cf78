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

/// Sub-pixel boundary points of a blob: for every boundary pixel `c` (inside) and each of its
/// 4-neighbours `q` outside the blob, the point on `c -> q` where the score crosses `level`
/// by linear interpolation. Coordinates are in the region's pixels.
pub fn subpixel_boundary(
    chain: &[(i32, i32)],
    mask: &[bool],
    score: &[u8],
    w: usize,
    h: usize,
    level: f64,
) -> Vec<Point2<f64>> {
    let mut seen = vec![0u8; w * h];
    let mut out = Vec::with_capacity(chain.len() * 2);
    let lv = level;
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
            let (qx, qy) = (x + dx, y + dy);
            if qx < 0 || qy < 0 || qx as usize >= w || qy as usize >= h {
                continue;
            }
            let j = qy as usize * w + qx as usize;
            if mask[j] {
                continue;
            }
            let (sc, sq) = (f64::from(score[i]), f64::from(score[j]));
            let f = if sc > sq {
                ((sc - lv) / (sc - sq)).clamp(0.0, 1.0)
            } else {
                0.5
            };
            out.push(Point2::new(
                f64::from(x) + f * f64::from(dx),
                f64::from(y) + f * f64::from(dy),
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
