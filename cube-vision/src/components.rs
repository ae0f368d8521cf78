//! Connected components (8-connectivity) with a union-find forest.

/// A union-find forest with path halving and union by size.
#[derive(Debug, Clone)]
pub(crate) struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }

    /// Merges the sets of `a` and `b`; returns true when they were different sets.
    pub(crate) fn union(&mut self, a: u32, b: u32) -> bool {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        if self.size[ra as usize] < self.size[rb as usize] {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb as usize] = ra;
        self.size[ra as usize] += self.size[rb as usize];
        true
    }
}

/// One connected component of a binary mask.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Component {
    /// Label as stored in the label image (1-based).
    pub label: u32,
    /// Pixel count.
    pub area: usize,
    /// Inclusive bounding box `(x0, y0, x1, y1)`.
    pub bbox: (u32, u32, u32, u32),
}

/// Labels the 8-connected components of `mask` (`w * h`, row-major). Returns the label image
/// (0 = background, labels 1..=n in raster order of first pixel) and the components.
pub(crate) fn label(mask: &[bool], w: usize, h: usize) -> (Vec<u32>, Vec<Component>) {
    let mut uf = UnionFind::new(w * h);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !mask[i] {
                continue;
            }
            if x > 0 && mask[i - 1] {
                uf.union(i as u32, (i - 1) as u32);
            }
            if y > 0 {
                let up = i - w;
                if mask[up] {
                    uf.union(i as u32, up as u32);
                }
                if x > 0 && mask[up - 1] {
                    uf.union(i as u32, (up - 1) as u32);
                }
                if x + 1 < w && mask[up + 1] {
                    uf.union(i as u32, (up + 1) as u32);
                }
            }
        }
    }
    let mut labels = vec![0u32; w * h];
    let mut root_label = vec![0u32; w * h];
    let mut comps: Vec<Component> = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !mask[i] {
                continue;
            }
            let r = uf.find(i as u32);
            let mut l = root_label[r as usize];
            if l == 0 {
                comps.push(Component {
                    label: comps.len() as u32 + 1,
                    area: 0,
                    bbox: (x as u32, y as u32, x as u32, y as u32),
                });
                l = comps.len() as u32;
                root_label[r as usize] = l;
            }
            labels[i] = l;
            let c = &mut comps[l as usize - 1];
            c.area += 1;
            c.bbox.0 = c.bbox.0.min(x as u32);
            c.bbox.1 = c.bbox.1.min(y as u32);
            c.bbox.2 = c.bbox.2.max(x as u32);
            c.bbox.3 = c.bbox.3.max(y as u32);
        }
    }
    (labels, comps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_diagonal_as_connected_and_gaps_as_separate() {
        #[rustfmt::skip]
        let m = [
            1, 0, 0, 1,
            0, 1, 0, 1,
            0, 0, 0, 0,
            1, 1, 0, 1,
        ].map(|v| v == 1);
        let (labels, comps) = label(&m, 4, 4);
        assert_eq!(comps.len(), 4);
        assert_eq!(labels[0], labels[5]);
        assert_eq!(comps[0].area, 2);
        assert_eq!(comps[1].bbox, (3, 0, 3, 1));
        assert_eq!(comps[2].area, 2);
        assert_eq!(comps[3].bbox, (3, 3, 3, 3));
    }
}
