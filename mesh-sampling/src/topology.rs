//! Edge adjacency of an indexed triangle list, and the counts the report needs.

use std::hash::{BuildHasherDefault, Hasher};

/// A fast, deterministic hasher for integer keys (FxHash's mixing step): the std SipHash costs
/// more than the whole repair of the pawn otherwise.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher {
    hash: u64,
}

impl FxHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(b));
        }
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    #[inline]
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

pub(crate) type FxBuild = BuildHasherDefault<FxHasher>;
pub(crate) type FxHashMap<K, V> = std::collections::HashMap<K, V, FxBuild>;

/// One use of an undirected edge by a triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct EdgeUse {
    /// `(min vertex << 32) | max vertex`.
    pub key: u64,
    pub triangle: u32,
    /// Local edge: 0 = (v0, v1), 1 = (v1, v2), 2 = (v2, v0), as the BVH numbers features.
    pub local: u8,
    /// Whether the triangle walks the edge from the smaller to the larger vertex index.
    pub forward: bool,
}

/// Edge uses sorted by edge, and the group boundaries.
pub(crate) struct Topology {
    pub uses: Vec<EdgeUse>,
    /// `uses[groups[g]..groups[g + 1]]` are the uses of edge g.
    pub groups: Vec<usize>,
}

/// Counts over the edges of a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct EdgeCounts {
    pub edges: usize,
    pub boundary: usize,
    pub non_manifold: usize,
    pub inconsistent: usize,
}

impl Topology {
    pub fn new(triangles: &[[u32; 3]]) -> Self {
        let mut uses = Vec::with_capacity(triangles.len() * 3);
        for (t, tri) in triangles.iter().enumerate() {
            for local in 0..3u8 {
                let a = tri[local as usize];
                let b = tri[(local as usize + 1) % 3];
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                uses.push(EdgeUse {
                    key: (u64::from(lo) << 32) | u64::from(hi),
                    triangle: t as u32,
                    local,
                    forward: a < b,
                });
            }
        }
        uses.sort_unstable();
        let mut groups = Vec::with_capacity(uses.len() / 2 + 1);
        for (i, u) in uses.iter().enumerate() {
            if i == 0 || uses[i - 1].key != u.key {
                groups.push(i);
            }
        }
        groups.push(uses.len());
        Self { uses, groups }
    }

    /// Updates the uses after `swap(1, 2)` of every triangle for which `flipped` is true:
    /// each edge is walked the other way, and local edges 0 and 2 trade places.
    pub fn apply_flips(&mut self, flipped: impl Fn(u32) -> bool) {
        for u in &mut self.uses {
            if flipped(u.triangle) {
                u.forward = !u.forward;
                u.local = 2 - u.local;
            }
        }
    }

    pub fn edge_groups(&self) -> impl Iterator<Item = &[EdgeUse]> + '_ {
        self.groups.windows(2).map(|w| &self.uses[w[0]..w[1]])
    }

    pub fn counts(&self) -> EdgeCounts {
        let mut c = EdgeCounts::default();
        for g in self.edge_groups() {
            c.edges += 1;
            match g.len() {
                1 => c.boundary += 1,
                n => {
                    if n > 2 {
                        c.non_manifold += 1;
                    }
                    let fwd = g.iter().filter(|u| u.forward).count();
                    if 2 * fwd != n {
                        c.inconsistent += 1;
                    }
                }
            }
        }
        c
    }

    /// Number of edge-connected components of the triangles.
    pub fn components(&self, triangle_count: usize) -> usize {
        let mut uf = UnionFind::new(triangle_count);
        for g in self.edge_groups() {
            for w in g.windows(2) {
                uf.union(w[0].triangle as usize, w[1].triangle as usize);
            }
        }
        (0..triangle_count).filter(|&t| uf.find(t) == t).count()
    }
}

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins so the result does not depend on union order.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi] = lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tetrahedron_is_closed_and_consistent() {
        let tris = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let t = Topology::new(&tris);
        let c = t.counts();
        assert_eq!(c.edges, 6);
        assert_eq!(c.boundary, 0);
        assert_eq!(c.non_manifold, 0);
        assert_eq!(c.inconsistent, 0);
        assert_eq!(t.components(4), 1);
    }

    #[test]
    fn flipped_face_is_inconsistent_and_loose_triangles_are_components() {
        let tris = [[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 3, 2], [4, 5, 6]];
        let t = Topology::new(&tris);
        let c = t.counts();
        // Face 0 is reversed: its three edges are each walked twice the same way.
        assert_eq!(c.inconsistent, 3);
        assert_eq!(c.boundary, 3);
        assert_eq!(t.components(5), 2);
    }
}
