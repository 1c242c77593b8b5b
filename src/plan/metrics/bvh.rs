//! A bounding-volume hierarchy of boxes (median splits along the longest
//! axis) for nearest-item queries by best-first descent; the triangle index
//! of the metrics uses it, as it stays fast far from the surface.

use glam::DVec3;

#[derive(Debug, Clone, Copy)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// First child (inner node) or first slot in `order` (leaf).
    first: u32,
    /// Number of items of a leaf; 0 for an inner node (children `first`, `first + 1`).
    count: u32,
}

/// Items in a tree of boxes.
#[derive(Debug, Clone)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

const LEAF: usize = 4;

impl Bvh {
    pub(crate) fn build(boxes: &[(DVec3, DVec3)]) -> Bvh {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let centres: Vec<DVec3> = boxes.iter().map(|(a, b)| 0.5 * (*a + *b)).collect();
        let mut bvh = Bvh { nodes: Vec::with_capacity(2 * boxes.len() / LEAF + 1), order: Vec::new() };
        if !boxes.is_empty() {
            bvh.nodes.push(Node { lo: DVec3::ZERO, hi: DVec3::ZERO, first: 0, count: 0 });
            bvh.split(0, 0, boxes.len(), &mut order, boxes, &centres);
        }
        bvh.order = order;
        bvh
    }

    fn split(
        &mut self,
        node: usize,
        start: usize,
        end: usize,
        order: &mut [u32],
        boxes: &[(DVec3, DVec3)],
        centres: &[DVec3],
    ) {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let (mut clo, mut chi) = (lo, hi);
        for &i in &order[start..end] {
            lo = lo.min(boxes[i as usize].0);
            hi = hi.max(boxes[i as usize].1);
            clo = clo.min(centres[i as usize]);
            chi = chi.max(centres[i as usize]);
        }
        self.nodes[node].lo = lo;
        self.nodes[node].hi = hi;
        if end - start <= LEAF {
            self.nodes[node].first = start as u32;
            self.nodes[node].count = (end - start) as u32;
            return;
        }
        let axis = (chi - clo).max_position();
        let mid = (start + end) / 2;
        order[start..end].select_nth_unstable_by(mid - start, |a, b| {
            centres[*a as usize][axis].total_cmp(&centres[*b as usize][axis])
        });
        let left = self.nodes.len();
        self.nodes.push(Node { lo, hi, first: 0, count: 0 });
        self.nodes.push(Node { lo, hi, first: 0, count: 0 });
        self.nodes[node].first = left as u32;
        self.split(left, start, mid, order, boxes, centres);
        self.split(left + 1, mid, end, order, boxes, centres);
    }

    /// The item nearest `p` by `dist(item)`, which must be at least the
    /// distance from `p` to the item's box. `None` for an empty tree.
    pub(crate) fn nearest(&self, p: DVec3, mut dist: impl FnMut(usize) -> f64) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, box_distance(p, self.nodes[0].lo, self.nodes[0].hi)));
        while let Some((n, d)) = stack.pop() {
            if best.is_some_and(|(_, b)| d >= b) {
                continue;
            }
            let node = self.nodes[n as usize];
            if node.count > 0 {
                for &i in &self.order[node.first as usize..(node.first + node.count) as usize] {
                    let d = dist(i as usize);
                    if best.is_none_or(|(_, b)| d < b) {
                        best = Some((i as usize, d));
                    }
                }
                continue;
            }
            let (a, b) = (node.first, node.first + 1);
            let da = box_distance(p, self.nodes[a as usize].lo, self.nodes[a as usize].hi);
            let db = box_distance(p, self.nodes[b as usize].lo, self.nodes[b as usize].hi);
            // Push the farther child first so the nearer one is searched first.
            if da <= db {
                stack.push((b, db));
                stack.push((a, da));
            } else {
                stack.push((a, da));
                stack.push((b, db));
            }
        }
        best
    }
}

/// Distance from `p` to the axis-aligned box `lo..=hi` (0 inside).
pub(crate) fn box_distance(p: DVec3, lo: DVec3, hi: DVec3) -> f64 {
    (lo - p).max(p - hi).max(DVec3::ZERO).length()
}
