//! Welding, clean-up and orientation of raw triangles.

use std::collections::VecDeque;

use nalgebra::{Point3, Vector3};

use crate::error::MeshError;
use crate::raw::RawMesh;
use crate::report::BoundingBox;
use crate::topology::{FxHashMap, Topology};

/// How [`MeshSurface::from_raw`](crate::MeshSurface::from_raw) repairs a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RepairOptions {
    /// Weld tolerance as a fraction of the bounding-box diagonal, in `[0, 0.1]`: vertices
    /// closer than `weld_tolerance * diagonal` merge. `0` welds only identical positions.
    /// Default `1e-6`. Triangles left with a repeated vertex, or collinear to rounding, are
    /// degenerate and dropped.
    pub weld_tolerance: f64,
    /// Make the winding consistent across shared edges and flip the whole mesh when its
    /// signed volume is negative. Default `true`.
    pub orient: bool,
}

impl Default for RepairOptions {
    fn default() -> Self {
        Self {
            weld_tolerance: 1e-6,
            orient: true,
        }
    }
}

impl RepairOptions {
    /// The defaults: relative weld tolerance `1e-6`, orientation fixed.
    pub fn new() -> Self {
        Self::default()
    }

    /// Weld tolerance relative to the bounding-box diagonal.
    pub fn with_weld_tolerance(mut self, relative: f64) -> Self {
        self.weld_tolerance = relative;
        self
    }

    /// Whether to fix the winding (off keeps the file's winding, e.g. to inspect it).
    pub fn with_orient(mut self, orient: bool) -> Self {
        self.orient = orient;
        self
    }
}

/// Merges vertices closer than `tolerance` (m) to an earlier kept vertex.
///
/// Returns the kept positions (in first-seen order) and, for every input position, the index of
/// the kept vertex it merged into. Kept vertices are pairwise farther apart than `tolerance`,
/// so welding the output again changes nothing (idempotent). Each vertex joins the nearest kept
/// vertex within tolerance; identical positions always join the same one.
///
/// A negative or NaN tolerance is treated as `0` (exact duplicates only).
///
/// ```
/// use mesh_sampling::weld_vertices;
/// use nalgebra::Point3;
/// let pts = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(1e-9, 0.0, 0.0)];
/// let (kept, map) = weld_vertices(&pts, 1e-6);
/// assert_eq!(kept.len(), 2);
/// assert_eq!(map, vec![0, 1, 0]);
/// ```
pub fn weld_vertices(positions: &[Point3<f64>], tolerance: f64) -> (Vec<Point3<f64>>, Vec<u32>) {
    let tol = if tolerance > 0.0 { tolerance } else { 0.0 };
    let mut exact: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    exact.reserve(positions.len() / 2);
    let mut grid: FxHashMap<[i64; 3], Vec<u32>> = FxHashMap::default();
    let mut kept: Vec<Point3<f64>> = Vec::new();
    let mut map = Vec::with_capacity(positions.len());
    // Cells 2.5 tolerances wide: the tolerance ball around a point then reaches at most one
    // neighbour per axis (the nearer one), with a margin for rounding, so 8 cells suffice.
    let cell = 2.5 * tol;
    let cell_of = |p: &Point3<f64>| -> ([i64; 3], [i64; 3]) {
        let mut c = [0i64; 3];
        let mut side = [0i64; 3];
        for k in 0..3 {
            let x = p[k] / cell;
            let f = x.floor();
            c[k] = f as i64;
            side[k] = if x - f < 0.5 { -1 } else { 1 };
        }
        (c, side)
    };
    for p in positions {
        // -0.0 and 0.0 are the same place.
        let key = [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ];
        if let Some(&r) = exact.get(&key) {
            map.push(r);
            continue;
        }
        let r = if tol > 0.0 {
            let (c, side) = cell_of(p);
            let mut best: Option<(f64, u32)> = None;
            for corner in 0..8 {
                let nc = [
                    c[0].saturating_add(if corner & 1 == 0 { 0 } else { side[0] }),
                    c[1].saturating_add(if corner & 2 == 0 { 0 } else { side[1] }),
                    c[2].saturating_add(if corner & 4 == 0 { 0 } else { side[2] }),
                ];
                if let Some(list) = grid.get(&nc) {
                    for &k in list {
                        let d = (kept[k as usize] - p).norm();
                        if d <= tol && best.is_none_or(|(bd, bk)| d < bd || (d == bd && k < bk)) {
                            best = Some((d, k));
                        }
                    }
                }
            }
            match best {
                Some((_, k)) => k,
                None => {
                    let k = kept.len() as u32;
                    kept.push(*p);
                    grid.entry(c).or_default().push(k);
                    k
                }
            }
        } else {
            let k = kept.len() as u32;
            kept.push(*p);
            k
        };
        exact.insert(key, r);
        map.push(r);
    }
    (kept, map)
}

/// What the repair changed, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RepairCounts {
    pub input_vertices: usize,
    pub input_triangles: usize,
    pub welded_vertices: usize,
    pub unreferenced_vertices: usize,
    pub degenerate_triangles: usize,
    pub duplicate_triangles: usize,
    pub reoriented_triangles: usize,
    pub flipped: bool,
    pub weld_tolerance_m: f64,
}

pub(crate) struct Repaired {
    pub topology: Topology,
    pub positions: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
    pub colors: Option<Vec<[f64; 3]>>,
    pub counts: RepairCounts,
}

pub(crate) fn validate(raw: &RawMesh) -> Result<(), MeshError> {
    if raw.triangles.is_empty() {
        return Err(MeshError::NoTriangles);
    }
    if raw.positions.len() > u32::MAX as usize {
        return Err(MeshError::TooLarge {
            vertices: raw.positions.len(),
            max: u32::MAX as usize,
        });
    }
    for (t, tri) in raw.triangles.iter().enumerate() {
        for &i in tri {
            if i as usize >= raw.positions.len() {
                return Err(MeshError::IndexOutOfRange {
                    triangle: t,
                    index: i,
                    vertex_count: raw.positions.len(),
                });
            }
        }
    }
    if let Some(v) = raw
        .positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(MeshError::NonFiniteVertex {
            vertex: v,
            p: raw.positions[v].into(),
            line: None,
        });
    }
    Ok(())
}

pub(crate) fn repair(raw: RawMesh, options: &RepairOptions) -> Result<Repaired, MeshError> {
    if !(options.weld_tolerance.is_finite() && (0.0..=0.1).contains(&options.weld_tolerance)) {
        return Err(MeshError::InvalidTolerance {
            tolerance: options.weld_tolerance,
        });
    }
    validate(&raw)?;
    let mut counts = RepairCounts {
        input_vertices: raw.positions.len(),
        input_triangles: raw.triangles.len(),
        ..RepairCounts::default()
    };
    let bbox = BoundingBox::of_points(
        raw.triangles
            .iter()
            .flat_map(|t| t.iter().map(|&i| raw.positions[i as usize])),
    )
    .ok_or(MeshError::NoTriangles)?;
    let tol = options.weld_tolerance * bbox.diagonal();
    counts.weld_tolerance_m = tol;

    let (kept, map) = weld_vertices(&raw.positions, tol);
    counts.welded_vertices = raw.positions.len() - kept.len();

    // Remap, then drop degenerate and duplicate triangles. Copies of one vertex triple cancel
    // when wound oppositely (a zero-volume double wall, as in the course pawn), so a group keeps
    // one copy with its net winding, or none when that is zero.
    struct Group {
        first: usize,
        count: usize,
        net: i64,
    }
    let mut groups: FxHashMap<[u32; 3], Group> = FxHashMap::default();
    groups.reserve(raw.triangles.len());
    let mut candidates: Vec<([u32; 3], [u32; 3])> = Vec::with_capacity(raw.triangles.len());
    for t in &raw.triangles {
        let tri = [map[t[0] as usize], map[t[1] as usize], map[t[2] as usize]];
        if is_degenerate(&kept, tri) {
            counts.degenerate_triangles += 1;
            continue;
        }
        let key = sorted(tri);
        let parity = if is_even_rotation(tri, key) { 1 } else { -1 };
        let g = groups.entry(key).or_insert(Group {
            first: candidates.len(),
            count: 0,
            net: 0,
        });
        g.count += 1;
        g.net += parity;
        candidates.push((tri, key));
    }
    let mut triangles = Vec::with_capacity(candidates.len());
    for (i, (tri, key)) in candidates.iter().enumerate() {
        let g = &groups[key];
        if g.count == 1 {
            triangles.push(*tri);
            continue;
        }
        if g.first != i {
            continue;
        }
        // Decide the whole group at its first member.
        let keep = g.net != 0;
        counts.duplicate_triangles += g.count - usize::from(keep);
        if keep {
            let even = [key[0], key[1], key[2]];
            triangles.push(if g.net > 0 {
                even
            } else {
                [key[0], key[2], key[1]]
            });
        }
    }
    if triangles.is_empty() {
        return Err(MeshError::AllDegenerate {
            triangles: raw.triangles.len(),
            tolerance: tol,
        });
    }

    // Keep only referenced vertices, in first-kept order; colours follow their first input.
    let mut new_index = vec![u32::MAX; kept.len()];
    for t in &triangles {
        for &i in t {
            new_index[i as usize] = 0;
        }
    }
    let mut positions = Vec::with_capacity(kept.len());
    for (i, slot) in new_index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = positions.len() as u32;
            positions.push(kept[i]);
        }
    }
    counts.unreferenced_vertices = kept.len() - positions.len();
    for t in &mut triangles {
        for i in t.iter_mut() {
            *i = new_index[*i as usize];
        }
    }
    let colors = raw
        .colors
        .as_ref()
        .filter(|c| c.len() == raw.positions.len())
        .map(|src| {
            let mut out = vec![[0.0; 3]; positions.len()];
            let mut set = vec![false; positions.len()];
            for (input, &k) in map.iter().enumerate() {
                let n = new_index[k as usize];
                if n != u32::MAX && !set[n as usize] {
                    out[n as usize] = src[input];
                    set[n as usize] = true;
                }
            }
            out
        });

    let mut topology = Topology::new(&triangles);
    if options.orient {
        let flips = orient_consistently(&mut triangles, &topology);
        counts.reoriented_triangles = flips.iter().filter(|&&f| f).count();
        topology.apply_flips(|t| flips[t as usize]);
        if signed_volume(&positions, &triangles, &bbox.centre()) < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
            topology.apply_flips(|_| true);
            counts.flipped = true;
        }
    }

    Ok(Repaired {
        topology,
        positions,
        triangles,
        colors,
        counts,
    })
}

/// Zero area after welding: a repeated vertex, or three vertices collinear to rounding
/// (altitude below `1e-12` of the longest edge). Thin but real slivers (CAD strips) stay.
fn is_degenerate(p: &[Point3<f64>], t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
    let twice_area = (b - a).cross(&(c - a)).norm();
    let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
    // altitude over the longest edge = 2 area / longest edge.
    twice_area <= 1e-12 * longest * longest
}

fn sorted(mut t: [u32; 3]) -> [u32; 3] {
    t.sort_unstable();
    t
}

/// Whether `t` is a cyclic rotation of `key` (same winding), rather than a reflection.
fn is_even_rotation(t: [u32; 3], key: [u32; 3]) -> bool {
    let r1 = [key[1], key[2], key[0]];
    let r2 = [key[2], key[0], key[1]];
    t == key || t == r1 || t == r2
}

/// Signed volume (m^3) enclosed by the triangles, measured from `p_ref` (which only matters for
/// open meshes: near the middle keeps it meaningful there).
pub(crate) fn signed_volume(p: &[Point3<f64>], tris: &[[u32; 3]], p_ref: &Point3<f64>) -> f64 {
    tris.iter()
        .map(|t| {
            let a: Vector3<f64> = p[t[0] as usize] - p_ref;
            let b: Vector3<f64> = p[t[1] as usize] - p_ref;
            let c: Vector3<f64> = p[t[2] as usize] - p_ref;
            a.dot(&b.cross(&c))
        })
        .sum::<f64>()
        / 6.0
}

/// Flips triangles so that every two-triangle edge is walked once each way; returns which
/// were flipped. Works patch by patch (triangles reachable through manifold edges) and keeps
/// the winding most of a patch's triangles already had, so a correct file is left alone.
/// Non-manifold edges do not propagate orientation: which pairs of their faces belong together
/// is ambiguous.
fn orient_consistently(triangles: &mut [[u32; 3]], topo: &Topology) -> Vec<bool> {
    let n = triangles.len();
    // Up to three manifold neighbours per triangle: (neighbour, same_direction).
    let mut adj: Vec<[(u32, bool); 3]> = vec![[(u32::MAX, false); 3]; n];
    for g in topo.edge_groups() {
        if let [a, b] = g {
            let same = a.forward == b.forward;
            adj[a.triangle as usize][a.local as usize] = (b.triangle, same);
            adj[b.triangle as usize][b.local as usize] = (a.triangle, same);
        }
    }
    let mut flip = vec![false; n];
    let mut visited = vec![false; n];
    let mut queue = VecDeque::new();
    let mut patch = Vec::new();
    let mut flipped_out = vec![false; n];
    for seed in 0..n {
        if visited[seed] {
            continue;
        }
        visited[seed] = true;
        queue.push_back(seed);
        patch.clear();
        while let Some(t) = queue.pop_front() {
            patch.push(t);
            for &(u, same) in &adj[t] {
                if u == u32::MAX || visited[u as usize] {
                    continue;
                }
                visited[u as usize] = true;
                // Same walking direction on a shared edge means opposite windings.
                flip[u as usize] = flip[t] ^ same;
                queue.push_back(u as usize);
            }
        }
        let flipped = patch.iter().filter(|&&t| flip[t]).count();
        let invert = 2 * flipped > patch.len();
        for &t in &patch {
            if flip[t] ^ invert {
                triangles[t].swap(1, 2);
                flipped_out[t] = true;
            }
        }
    }
    flipped_out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weld_merges_within_tolerance_only() {
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.0, 0.0, 0.9e-3),
            Point3::new(0.0, 0.0, 1.5e-3),
            Point3::new(-0.0, 0.0, 0.0),
        ];
        let (kept, map) = weld_vertices(&pts, 1e-3);
        // 0.9 mm joins the origin; 1.5 mm is 0.6 mm from that joined point but 1.5 mm from
        // the kept origin, so it stays.
        assert_eq!(kept.len(), 2);
        assert_eq!(map, vec![0, 0, 1, 0]);
        let (kept0, map0) = weld_vertices(&pts, 0.0);
        assert_eq!(kept0.len(), 3);
        assert_eq!(map0[3], 0);
    }

    #[test]
    fn degenerate_triangles_are_detected() {
        let p = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.5, 1e-9, 0.0), // a thin but real sliver
            Point3::new(0.5, 0.1, 0.0),
        ];
        assert!(!is_degenerate(&p, [0, 1, 2]));
        assert!(!is_degenerate(&p, [0, 1, 3]));
        assert!(is_degenerate(&p, [0, 1, 1]));
        let collinear = [p[0], p[1], Point3::new(0.25, 0.0, 0.0)];
        assert!(is_degenerate(&collinear, [0, 1, 2]));
    }

    #[test]
    fn orientation_keeps_majority_winding() {
        // A closed tetrahedron with one face reversed.
        let mut tris = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 2, 3]];
        let mut topo = Topology::new(&tris);
        assert_eq!(topo.counts().inconsistent, 3);
        let flipped = orient_consistently(&mut tris, &topo);
        assert_eq!(flipped, vec![false, false, false, true]);
        assert_eq!(tris[3], [0, 3, 2]);
        // Updating the adjacency in place agrees with rebuilding it.
        topo.apply_flips(|t| flipped[t as usize]);
        let rebuilt = Topology::new(&tris);
        assert_eq!(topo.counts(), rebuilt.counts());
        let mut a = topo.uses.clone();
        a.sort_unstable();
        assert_eq!(a, rebuilt.uses);
    }
}
