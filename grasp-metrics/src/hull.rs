//! A pure-Rust convex hull in six dimensions (Quickhull: beneath-beyond insertion of the
//! furthest outside point, with facet adjacency and conflict lists).
//!
//! # Numerical tolerances
//! Points are scaled by `s = max |p|` first, so every tolerance below is relative to the
//! largest point norm.
//!
//! - A point is *beyond* a facet when its signed distance exceeds [`COPLANAR_TOLERANCE`]
//!   (`1e-11 s`). Points within the tolerance of a facet are treated as on it (not visible), so
//!   the many exactly coplanar generators of symmetric grasps never create inverted facets: a
//!   point on a facet's hyperplane and beyond a neighbour produces a new simplex coplanar with
//!   that facet (the output is a triangulation, like qhull's `Qt`).
//! - The initial simplex is grown greedily from the point furthest from the centroid, each time
//!   taking the point furthest from the affine span so far; a span gain below
//!   [`AFFINE_TOLERANCE`] (`1e-9 s`) means the points are affinely degenerate (dimension < 6)
//!   and the hull has no facets.
//! - After construction adjacency is checked for reciprocity and the boundary for local
//!   convexity (each neighbour's opposite vertex at most `10 x COPLANAR_TOLERANCE` beyond the
//!   facet); a closed locally convex boundary is convex, so no input point is beyond any facet. If either check or a facet's hyperplane computation fails, the hull is rebuilt
//!   on a deterministically joggled copy of the points (uniform noise of `1e-10 s`, then
//!   `1e-9 s`, `1e-8 s`, seed 0) and every facet's hyperplane is then re-fitted through its
//!   *unjoggled* vertices, so the reported planes are those of the input points.

use nalgebra::Vector6;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::MetricError;

/// Signed distance (relative to the largest point norm) above which a point counts as beyond a
/// facet; see the module docs.
pub const COPLANAR_TOLERANCE: f64 = 1e-11;

/// Relative span gain below which the points are affinely degenerate.
pub const AFFINE_TOLERANCE: f64 = 1e-9;

const NONE: usize = usize::MAX;

/// One facet of a [`ConvexHull6`]: a 5-simplex on the hull boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullFacet {
    /// Indices of its six vertices in the input point list.
    pub vertices: [usize; 6],
    /// Outward unit normal.
    pub normal: Vector6<f64>,
    /// Offset: the facet's hyperplane is `normal . x = offset`, the hull is `normal . x <= offset`.
    /// It is the signed distance of the hyperplane from the origin (positive when the origin is
    /// beneath the facet).
    pub offset: f64,
}

/// The convex hull of a point set in R^6, triangulated into simplicial facets.
///
/// ```
/// use grasp_metrics::ConvexHull6;
/// use nalgebra::Vector6;
/// // The cross-polytope: +-e_i. 2^6 = 64 facets, each at distance 1/sqrt(6) from the origin.
/// let pts: Vec<Vector6<f64>> = (0..12)
///     .map(|k| { let mut v = Vector6::zeros(); v[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 }; v })
///     .collect();
/// let hull = ConvexHull6::new(&pts)?;
/// assert_eq!(hull.facets().len(), 64);
/// assert_eq!(hull.vertices().len(), 12);
/// assert!((hull.min_offset() - 1.0 / 6f64.sqrt()).abs() < 1e-15);
/// # Ok::<(), grasp_metrics::MetricError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexHull6 {
    facets: Vec<HullFacet>,
    vertices: Vec<usize>,
    affine_dimension: usize,
    joggled: bool,
}

impl ConvexHull6 {
    /// Computes the hull of `points`.
    ///
    /// A point set of affine dimension below 6 (including fewer than 7 points) gives a hull
    /// with no facets; see [`ConvexHull6::affine_dimension`].
    ///
    /// # Errors
    /// [`MetricError::NonFinitePoint`] for a NaN or infinite coordinate;
    /// [`MetricError::Numerical`] if even the joggled rebuilds fail (not observed in testing).
    pub fn new(points: &[Vector6<f64>]) -> Result<Self, MetricError> {
        check_finite(points)?;
        let scale = points.iter().fold(0.0f64, |m, p| m.max(p.norm()));
        if points.len() < 7 || scale == 0.0 {
            return Ok(Self::flat(0));
        }
        let pts: Vec<[f64; 6]> = points
            .iter()
            .map(|p| std::array::from_fn(|i| p[i] / scale))
            .collect();
        Ok(match construct(&pts)? {
            Construction::Flat(dim) => Self::flat(dim),
            Construction::Built(builder, joggled) => builder.finish(pts.len(), scale, joggled),
        })
    }

    fn flat(affine_dimension: usize) -> Self {
        Self {
            facets: Vec::new(),
            vertices: Vec::new(),
            affine_dimension,
            joggled: false,
        }
    }

    /// The facets (simplices of the triangulated boundary). Empty for a degenerate point set.
    pub fn facets(&self) -> &[HullFacet] {
        &self.facets
    }

    /// Indices (into the input) of the points that are vertices of some facet, ascending.
    pub fn vertices(&self) -> &[usize] {
        &self.vertices
    }

    /// The affine dimension of the point set (6 for a full-dimensional hull).
    pub fn affine_dimension(&self) -> usize {
        self.affine_dimension
    }

    /// Whether the hull had to be built on joggled points (see the module docs).
    pub fn joggled(&self) -> bool {
        self.joggled
    }

    /// The smallest facet offset: the distance from the origin to the nearest facet hyperplane
    /// when the origin is inside (negative when it is outside); `-inf` with no facets.
    pub fn min_offset(&self) -> f64 {
        self.nearest_facet().map_or(f64::NEG_INFINITY, |f| f.offset)
    }

    /// The facet with the smallest offset (the first of equal ones), if any.
    pub fn nearest_facet(&self) -> Option<&HullFacet> {
        self.facets
            .iter()
            .fold(None, |best: Option<&HullFacet>, f| match best {
                Some(b) if b.offset <= f.offset => Some(b),
                _ => Some(f),
            })
    }

    /// What the epsilon needs of this hull.
    pub(crate) fn summary(&self) -> HullSummary {
        HullSummary {
            signed_distance: self.min_offset(),
            worst_direction: self.nearest_facet().map(|f| f.normal),
            facets: self.facets.len(),
            vertices: self.vertices.len(),
            joggled: self.joggled,
        }
    }

    /// The support function `h(u) = max_i u . p_i` of the hull in direction `u` (any length).
    pub fn support(points: &[Vector6<f64>], u: &Vector6<f64>) -> f64 {
        points
            .iter()
            .map(|p| p.dot(u))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// What an epsilon needs of a hull, however it was computed ([`ConvexHull6::summary`], or the
/// Cayley polytope of two sets in [`crate::cayley`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct HullSummary {
    /// The smallest facet offset (`-inf` with no facets).
    pub signed_distance: f64,
    /// That facet's outward unit normal (the first of equal offsets).
    pub worst_direction: Option<Vector6<f64>>,
    /// Simplicial facets.
    pub facets: usize,
    /// Input points that are vertices of those facets.
    pub vertices: usize,
    /// Whether the hull needed the joggled rebuild.
    pub joggled: bool,
}

impl HullSummary {
    /// The summary of a hull with no facets.
    pub(crate) fn flat() -> Self {
        Self {
            signed_distance: f64::NEG_INFINITY,
            worst_direction: None,
            facets: 0,
            vertices: 0,
            joggled: false,
        }
    }
}

/// [`MetricError::NonFinitePoint`] for the first point with a NaN or infinite coordinate, indexed
/// in iteration order.
pub(crate) fn check_finite<'a>(
    points: impl IntoIterator<Item = &'a Vector6<f64>>,
) -> Result<(), MetricError> {
    for (index, p) in points.into_iter().enumerate() {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(MetricError::NonFinitePoint {
                index,
                point: (*p).into(),
            });
        }
    }
    Ok(())
}

#[derive(Debug, Clone)]
pub(crate) struct Facet<const D: usize> {
    pub(crate) v: [usize; D],
    nb: [usize; D],
    /// The slot of this facet in each neighbour's `nb`, so `verify` needs no search.
    ns: [u8; D],
    pub(crate) n: [f64; D],
    pub(crate) b: f64,
    pub(crate) alive: bool,
    /// First and last point of the conflict list (`NONE` when empty), linked through
    /// [`Builder::next_outside`]: one flat array instead of a `Vec` per facet.
    out_head: usize,
    out_tail: usize,
    /// Largest distance of an outside point (0 when there is none).
    far: f64,
    mark: u64,
    visible: bool,
    /// Signed distance of the current apex, set when `mark` is set.
    dist: f64,
}

/// Quickhull in `D` dimensions on points already scaled to at most unit norm; [`construct`]
/// runs it (with the joggled retries), [`ConvexHull6`] and the two-set Minkowski sum's Cayley
/// hull (`D = 7`, [`crate::cayley`]) read its facets.
#[derive(Debug)]
pub(crate) struct Builder<const D: usize> {
    pub(crate) facets: Vec<Facet<D>>,
    interior: [f64; D],
    epoch: u64,
    /// The next point in the same conflict list, per input point.
    next_outside: Vec<usize>,
}

/// A slot of the sub-ridge table: a sub-ridge of the new facets, the new facet it was first
/// seen in and its slot there (`id == NONE` once paired); occupied when `stamp` is the current
/// insertion's, so the table is never cleared.
#[derive(Debug, Clone, Copy)]
struct SubRidge {
    key: u128,
    id: usize,
    slot: u32,
    /// The insertion (epoch) that wrote the slot; epochs count insertions, so they fit in 32
    /// bits when the indices do.
    stamp: u32,
}

/// The key of a sub-ridge's `D - 2` vertices when there are more than 128 points (with at most
/// 128, the key is a bit mask): the sorted indices packed in `128 / (D - 2)` bits each (the
/// caller ensures they fit).
fn sorted_key(k: &mut [usize]) -> u128 {
    k.sort_unstable();
    let bits = 128 / k.len() as u32;
    k.iter().fold(0u128, |m, &x| m << bits | x as u128)
}

fn hash_key(k: u128, mask: usize) -> usize {
    let h = ((k as u64) ^ ((k >> 64) as u64).rotate_left(29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (h >> 32) as usize & mask
}

#[derive(Debug)]
struct BuildFailure;

fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The unit normal and offset of the hyperplane through `D` points, oriented so that `interior`
/// is strictly beneath; `None` if the points are affinely dependent.
fn hyperplane<const D: usize>(
    pts: &[[f64; D]],
    v: &[usize; D],
    interior: &[f64; D],
) -> Option<([f64; D], f64)> {
    let p0 = &pts[v[0]];
    // Rows 0..D-1 hold the edge vectors; the last row is unused (stable Rust has no `D - 1`
    // array length in a generic).
    let mut a = [[0.0; D]; D];
    for (row, &vi) in a.iter_mut().zip(&v[1..]) {
        for (c, x) in row.iter_mut().enumerate() {
            *x = pts[vi][c] - p0[c];
        }
    }
    // Gaussian elimination with full pivoting; the last (free) column gets x = 1.
    let mut perm: [usize; D] = std::array::from_fn(|i| i);
    for r in 0..D - 1 {
        let (mut bi, mut bj, mut bv) = (r, r, 0.0f64);
        for (i, row) in a.iter().enumerate().take(D - 1).skip(r) {
            for (j, x) in row.iter().enumerate().skip(r) {
                if x.abs() > bv {
                    (bi, bj, bv) = (i, j, x.abs());
                }
            }
        }
        if bv == 0.0 {
            return None;
        }
        a.swap(r, bi);
        for row in a.iter_mut() {
            row.swap(r, bj);
        }
        perm.swap(r, bj);
        let pivot_row = a[r];
        for row in a.iter_mut().take(D - 1).skip(r + 1) {
            let f = row[r] / pivot_row[r];
            for c in r..D {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    let mut x = [0.0; D];
    x[D - 1] = 1.0;
    for r in (0..D - 1).rev() {
        let s: f64 = (r + 1..D).map(|c| a[r][c] * x[c]).sum();
        x[r] = -s / a[r][r];
    }
    let mut n = [0.0; D];
    for (c, &pc) in perm.iter().enumerate() {
        n[pc] = x[c];
    }
    let norm = n.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    n.iter_mut().for_each(|c| *c /= norm);
    let mut b = v.iter().map(|&i| dot(&n, &pts[i])).sum::<f64>() / D as f64;
    let side = dot(&n, interior) - b;
    if side > 0.0 {
        n.iter_mut().for_each(|c| *c = -*c);
        b = -b;
    }
    // The interior point must be clearly beneath, or the simplex is a sliver.
    if side.abs() <= 1e-13 {
        return None;
    }
    Some((n, b))
}

/// The hyperplane of the new facet `ridge + apex` from the two facets that share the ridge:
/// both normals are orthogonal to the ridge, so the new one is the combination of them that is
/// orthogonal to `apex - ridge` (the "rotation about the ridge" of gift wrapping), O(D) instead of
/// an elimination. `None` when the result does not pass through all `D` vertices to 1e-13 (nearly
/// parallel normals), so the caller falls back to [`hyperplane`].
fn rotated_plane<const D: usize>(
    pts: &[[f64; D]],
    v: &[usize; D],
    visible: &Facet<D>,
    other: &Facet<D>,
    interior: &[f64; D],
) -> Option<([f64; D], f64)> {
    // Both facets' apex distances are those the visibility search computed.
    let (df, dg) = (visible.dist, other.dist);
    let mut n: [f64; D] = std::array::from_fn(|c| df * other.n[c] - dg * visible.n[c]);
    let norm = dot(&n, &n).sqrt();
    if norm.is_nan() || norm <= 1e-6 * (df.abs() + dg.abs()) {
        return None;
    }
    n.iter_mut().for_each(|c| *c /= norm);
    let dots: [f64; D] = std::array::from_fn(|j| dot(&n, &pts[v[j]]));
    let mut b = dots.iter().sum::<f64>() / D as f64;
    if dots.iter().any(|&d| (d - b).abs() > 1e-13) {
        return None;
    }
    let side = dot(&n, interior) - b;
    if side.abs() <= 1e-13 {
        return None;
    }
    if side > 0.0 {
        n.iter_mut().for_each(|c| *c = -*c);
        b = -b;
    }
    Some((n, b))
}

/// What [`construct`] built.
pub(crate) enum Construction<const D: usize> {
    /// The points' affine dimension is below `D`: no facets.
    Flat(usize),
    /// A verified hull, and whether it needed the joggled rebuild.
    Built(Builder<D>, bool),
}

/// Builds and verifies the hull of `pts` (scaled to at most unit norm), rebuilding on
/// deterministically joggled copies when the first build fails (see the module docs).
///
/// # Errors
/// [`MetricError::Numerical`] if even the joggled rebuilds fail.
pub(crate) fn construct<const D: usize>(pts: &[[f64; D]]) -> Result<Construction<D>, MetricError> {
    let mut builder = Builder::new();
    match builder.build(pts) {
        Ok(dim) if dim < D => return Ok(Construction::Flat(dim)),
        Ok(_) if builder.verify(pts) => return Ok(Construction::Built(builder, false)),
        _ => {}
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for amplitude in [1e-10, 1e-9, 1e-8] {
        let joggled: Vec<[f64; D]> = pts
            .iter()
            .map(|p| std::array::from_fn(|i| p[i] + amplitude * rng.random_range(-1.0..1.0)))
            .collect();
        let mut builder = Builder::new();
        match builder.build(&joggled) {
            Ok(dim) if dim < D => return Ok(Construction::Flat(dim)),
            Ok(_) if builder.verify(&joggled) => {
                builder.refit(pts);
                return Ok(Construction::Built(builder, true));
            }
            _ => {}
        }
    }
    Err(MetricError::Numerical {
        reason: "convex hull construction failed even on joggled points".into(),
    })
}

impl<const D: usize> Builder<D> {
    fn new() -> Self {
        Self {
            facets: Vec::new(),
            interior: [0.0; D],
            epoch: 0,
            next_outside: Vec::new(),
        }
    }

    /// Appends point `q` at distance `d` to facet `f`'s conflict list.
    fn push_outside(&mut self, f: usize, q: usize, d: f64) {
        self.next_outside[q] = NONE;
        let facet = &mut self.facets[f];
        if facet.out_head == NONE {
            facet.out_head = q;
        } else {
            self.next_outside[facet.out_tail] = q;
        }
        facet.out_tail = q;
        facet.far = facet.far.max(d);
    }

    /// Builds the hull; returns the affine dimension (< D means no facets were built).
    fn build(&mut self, pts: &[[f64; D]]) -> Result<usize, BuildFailure> {
        // Sub-ridge keys pack vertex indices in 128 / (D - 2) bits (25 for D = 7: such inputs
        // would not fit in memory).
        if D < 3 || (pts.len() as u128) >> (128 / (D as u32 - 2)) != 0 {
            return Err(BuildFailure);
        }
        let simplex = match initial_simplex(pts) {
            Ok(s) => s,
            Err(dim) => return Ok(dim),
        };
        // Growing the facet list by doubling would copy it several times; 40 facets per point
        // covers the grasp generator sets (about 1,200 facets created for 32 points).
        self.facets.reserve(40 * pts.len());
        self.next_outside = vec![NONE; pts.len()];
        for (c, x) in self.interior.iter_mut().enumerate() {
            *x = simplex.iter().map(|&i| pts[i][c]).sum::<f64>() / (D + 1) as f64;
        }
        for skip in 0..=D {
            let mut v = [0; D];
            let mut nb = [0; D];
            let mut ns = [0; D];
            let mut k = 0;
            for (j, &s) in simplex.iter().enumerate() {
                if j != skip {
                    v[k] = s;
                    nb[k] = j; // facet j is opposite vertex j and shares all others
                    ns[k] = if skip < j { skip } else { skip - 1 } as u8;
                    k += 1;
                }
            }
            let (n, b) = hyperplane(pts, &v, &self.interior).ok_or(BuildFailure)?;
            self.facets.push(Facet {
                v,
                nb,
                ns,
                n,
                b,
                alive: true,
                out_head: NONE,
                out_tail: NONE,
                far: 0.0,
                mark: 0,
                visible: false,
                dist: 0.0,
            });
        }
        let tol = COPLANAR_TOLERANCE;
        let in_simplex = |i: usize| simplex.contains(&i);
        for (i, p) in pts.iter().enumerate() {
            if in_simplex(i) {
                continue;
            }
            let (mut best, mut bd) = (NONE, tol);
            for (fi, f) in self.facets.iter().enumerate() {
                let d = dot(&f.n, p) - f.b;
                if d > bd {
                    (best, bd) = (fi, d);
                }
            }
            if best != NONE {
                self.push_outside(best, i, bd);
            }
        }
        let mut pending: Vec<usize> = (0..self.facets.len()).collect();
        let mut visible = Vec::new();
        let mut horizon = Vec::new();
        let mut new_ids = Vec::new();
        let mut table: Vec<SubRidge> = Vec::new();
        let bitmask = pts.len() <= 128;
        let mut planes: Vec<([f64; D], f64)> = Vec::new();
        loop {
            // Globally furthest point first: extreme points then come before boundary points of
            // symmetric inputs, which stay coplanar (not vertices) instead of being triangulated in.
            pending.retain(|&f| self.facets[f].alive && self.facets[f].out_head != NONE);
            let Some(&fid) = pending
                .iter()
                .max_by(|&&a, &&b| self.facets[a].far.total_cmp(&self.facets[b].far))
            else {
                break;
            };
            let apex = {
                // The last of equal maxima, as `Iterator::max_by` picks.
                let f = &self.facets[fid];
                let (mut best, mut bd) = (f.out_head, f64::NEG_INFINITY);
                let mut q = f.out_head;
                while q != NONE {
                    let d = dot(&f.n, &pts[q]) - f.b;
                    if d.total_cmp(&bd).is_ge() {
                        (best, bd) = (q, d);
                    }
                    q = self.next_outside[q];
                }
                best
            };
            let p = &pts[apex];
            self.epoch += 1;
            let epoch = self.epoch;
            visible.clear();
            horizon.clear();
            self.facets[fid].mark = epoch;
            self.facets[fid].visible = true;
            self.facets[fid].dist = dot(&self.facets[fid].n, p) - self.facets[fid].b;
            visible.push(fid);
            let mut qi = 0;
            while qi < visible.len() {
                let f = visible[qi];
                qi += 1;
                for k in 0..D {
                    let g = self.facets[f].nb[k];
                    let gf = &mut self.facets[g];
                    if gf.mark != epoch {
                        gf.mark = epoch;
                        gf.dist = dot(&gf.n, p) - gf.b;
                        gf.visible = gf.dist > tol;
                        if gf.visible {
                            visible.push(g);
                        }
                    }
                    if !self.facets[g].visible {
                        horizon.push((f, k));
                    }
                }
            }
            new_ids.clear();
            for &(f, k) in &horizon {
                let old = &self.facets[f];
                let g = old.nb[k];
                let mut v = [0; D];
                let mut j = 0;
                for (i, &vi) in old.v.iter().enumerate() {
                    if i != k {
                        v[j] = vi;
                        j += 1;
                    }
                }
                v[D - 1] = apex;
                let (n, b) = match rotated_plane(pts, &v, old, &self.facets[g], &self.interior) {
                    Some(plane) => plane,
                    None => hyperplane(pts, &v, &self.interior).ok_or(BuildFailure)?,
                };
                let id = self.facets.len();
                let mut nb = [NONE; D];
                nb[D - 1] = g;
                let slot = usize::from(old.ns[k]);
                if self.facets[g].nb[slot] != f {
                    return Err(BuildFailure);
                }
                self.facets[g].nb[slot] = id;
                self.facets[g].ns[slot] = (D - 1) as u8;
                let mut ns = [0; D];
                ns[D - 1] = slot as u8;
                self.facets.push(Facet {
                    v,
                    nb,
                    ns,
                    n,
                    b,
                    alive: true,
                    out_head: NONE,
                    out_tail: NONE,
                    far: 0.0,
                    mark: epoch,
                    visible: false,
                    dist: 0.0,
                });
                new_ids.push(id);
            }
            // New-new adjacency: the new facets all contain the apex, so two of them are
            // neighbours exactly when they share four horizon-ridge vertices; pair those sub-ridges
            // through a small open-addressing table.
            let needed = (2 * (D - 1) * new_ids.len()).next_power_of_two();
            if table.len() < needed {
                table.clear();
                table.resize(
                    needed,
                    SubRidge {
                        key: 0,
                        id: NONE,
                        slot: 0,
                        stamp: 0,
                    },
                );
            }
            // Only the first `needed` slots: stale ones hold older stamps, and a compact table
            // stays in cache.
            let mask = needed - 1;
            let stamp = epoch as u32;
            let mut paired = 0;
            for &id in &new_ids {
                let v = self.facets[id].v;
                let ridge = if bitmask {
                    v[..D - 1].iter().fold(0u128, |m, &x| m | 1u128 << x)
                } else {
                    0
                };
                for r in 0..D - 1 {
                    let key = if bitmask {
                        ridge ^ 1u128 << v[r]
                    } else {
                        let mut key = [0; D];
                        let mut j = 0;
                        for (i, &vi) in v[..D - 1].iter().enumerate() {
                            if i != r {
                                key[j] = vi;
                                j += 1;
                            }
                        }
                        sorted_key(&mut key[..D - 2])
                    };
                    let mut h = hash_key(key, mask);
                    loop {
                        let e = &mut table[h];
                        if e.stamp != stamp {
                            *e = SubRidge {
                                key,
                                id,
                                slot: r as u32,
                                stamp,
                            };
                            break;
                        }
                        if e.key == key {
                            let (other, slot) = (e.id, e.slot);
                            // A third facet on one sub-ridge: the boundary is not a manifold.
                            if other == NONE {
                                return Err(BuildFailure);
                            }
                            e.id = NONE;
                            self.facets[id].nb[r] = other;
                            self.facets[id].ns[r] = slot as u8;
                            self.facets[other].nb[slot as usize] = id;
                            self.facets[other].ns[slot as usize] = r as u8;
                            paired += 1;
                            break;
                        }
                        h = (h + 1) & mask;
                    }
                }
            }
            if 2 * paired != (D - 1) * new_ids.len() {
                return Err(BuildFailure);
            }
            planes.clear();
            planes.extend(
                new_ids
                    .iter()
                    .map(|&nf| (self.facets[nf].n, self.facets[nf].b)),
            );
            for &f in &visible {
                self.facets[f].alive = false;
                let mut q = self.facets[f].out_head;
                (self.facets[f].out_head, self.facets[f].out_tail) = (NONE, NONE);
                while q != NONE {
                    let next = self.next_outside[q];
                    if q != apex {
                        let (mut best, mut bd) = (NONE, tol);
                        for (&nf, (n, b)) in new_ids.iter().zip(&planes) {
                            let d = dot(n, &pts[q]) - b;
                            if d > bd {
                                (best, bd) = (nf, d);
                            }
                        }
                        if best != NONE {
                            self.push_outside(best, q, bd);
                        }
                    }
                    q = next;
                }
            }
            pending.extend(
                new_ids
                    .iter()
                    .copied()
                    .filter(|&f| self.facets[f].out_head != NONE),
            );
        }
        Ok(D)
    }

    /// Whether adjacency is reciprocal and the boundary is locally convex (every neighbour's
    /// opposite vertex beneath the facet). A closed, locally convex simplicial boundary is convex,
    /// and points dropped during construction were inside a smaller hull, so this certifies that
    /// no input point is beyond any facet (by more than the tolerance) at O(facets) cost.
    fn verify(&self, pts: &[[f64; D]]) -> bool {
        let tol = 10.0 * COPLANAR_TOLERANCE;
        self.facets
            .iter()
            .enumerate()
            .filter(|(_, f)| f.alive)
            .all(|(fi, f)| {
                f.nb.iter().zip(&f.ns).all(|(&g, &slot)| {
                    if g == NONE || !self.facets[g].alive {
                        return false;
                    }
                    let other = &self.facets[g];
                    let slot = usize::from(slot);
                    other.nb[slot] == fi && dot(&f.n, &pts[other.v[slot]]) - f.b <= tol
                })
            })
    }

    /// Re-fits every facet's hyperplane through its vertices in `pts` (the unjoggled points);
    /// a facet whose vertices are dependent there keeps its normal, with the offset moved to its
    /// furthest vertex so that the hull still contains every vertex.
    fn refit(&mut self, pts: &[[f64; D]]) {
        let interior = self.interior;
        for f in self.facets.iter_mut().filter(|f| f.alive) {
            if let Some((n, b)) = hyperplane(pts, &f.v, &interior) {
                f.n = n;
                f.b = b;
            } else {
                f.b =
                    f.v.iter()
                        .map(|&i| dot(&f.n, &pts[i]))
                        .fold(f64::NEG_INFINITY, f64::max);
            }
        }
    }
}

impl Builder<6> {
    fn finish(self, points: usize, scale: f64, joggled: bool) -> ConvexHull6 {
        let facets: Vec<HullFacet> = self
            .facets
            .iter()
            .filter(|f| f.alive)
            .map(|f| HullFacet {
                vertices: f.v,
                normal: Vector6::from_column_slice(&f.n),
                offset: f.b * scale,
            })
            .collect();
        // A mark per input point instead of sorting six indices per facet.
        let mut is_vertex = vec![false; points];
        for f in &facets {
            for &v in &f.vertices {
                is_vertex[v] = true;
            }
        }
        let vertices: Vec<usize> = (0..points).filter(|&i| is_vertex[i]).collect();
        ConvexHull6 {
            facets,
            vertices,
            affine_dimension: 6,
            joggled,
        }
    }
}

/// `D + 1` affinely independent points, greedily spread out; `Err(dim)` with the affine
/// dimension when there are none.
fn initial_simplex<const D: usize>(pts: &[[f64; D]]) -> Result<Vec<usize>, usize> {
    let mut centroid = [0.0; D];
    for p in pts {
        for c in 0..D {
            centroid[c] += p[c] / pts.len() as f64;
        }
    }
    let dist2 =
        |p: &[f64; D], q: &[f64; D]| -> f64 { p.iter().zip(q).map(|(a, b)| (a - b).powi(2)).sum() };
    let i0 = (0..pts.len())
        .max_by(|&a, &b| dist2(&pts[a], &centroid).total_cmp(&dist2(&pts[b], &centroid)))
        .ok_or(0usize)?;
    let mut chosen = vec![i0; D + 1];
    let mut basis: Vec<[f64; D]> = Vec::with_capacity(D);
    for (k, slot) in chosen.iter_mut().enumerate().skip(1) {
        let residual = |p: &[f64; D]| -> [f64; D] {
            let mut r: [f64; D] = std::array::from_fn(|c| p[c] - pts[i0][c]);
            for e in &basis {
                let s = dot(&r, e);
                for c in 0..D {
                    r[c] -= s * e[c];
                }
            }
            r
        };
        let (mut best, mut bn) = (NONE, AFFINE_TOLERANCE);
        for (i, p) in pts.iter().enumerate() {
            let r = residual(p);
            let n = dot(&r, &r).sqrt();
            if n > bn {
                (best, bn) = (i, n);
            }
        }
        if best == NONE {
            return Err(k - 1);
        }
        // Re-orthogonalise once more: classical Gram-Schmidt loses orthogonality otherwise.
        let mut r = residual(&pts[best]);
        for e in &basis {
            let s = dot(&r, e);
            for c in 0..D {
                r[c] -= s * e[c];
            }
        }
        let n = dot(&r, &r).sqrt();
        basis.push(std::array::from_fn(|c| r[c] / n));
        *slot = best;
    }
    Ok(chosen)
}
