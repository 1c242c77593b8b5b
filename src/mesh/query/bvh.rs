//! A bounding-volume hierarchy of boxes (median splits along the longest
//! axis) searched best first, and [`MeshBvh`], the tree of a mesh's
//! triangle boxes that the closest-point query and the ray cast descend.

use glam::DVec3;

use crate::mesh::Mesh;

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
    /// The tree of `boxes` (min, max); item `i` is `boxes[i]`.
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

    /// The box (min, max) around every item; `None` for an empty tree.
    pub(crate) fn bounds(&self) -> Option<(DVec3, DVec3)> {
        self.nodes.first().map(|n| (n.lo, n.hi))
    }

    /// The item of least `key`, ties going to the lowest item number, and
    /// its key; `None` when no item has one. `bound(lo, hi)` must be at
    /// most the key of every item in the box `lo..=hi`, and `None` only when
    /// no item in it has a key. Boxes are opened nearest bound first and
    /// skipped once their bound exceeds the best key found.
    pub(crate) fn best_first(
        &self,
        bound: impl Fn(DVec3, DVec3) -> Option<f64>,
        mut key: impl FnMut(usize) -> Option<f64>,
    ) -> Option<(usize, f64)> {
        let root = self.nodes.first()?;
        let mut best: Option<(usize, f64)> = None;
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.extend(bound(root.lo, root.hi).map(|d| (0, d)));
        while let Some((n, d)) = stack.pop() {
            if best.is_some_and(|(_, b)| d > b) {
                continue;
            }
            let node = self.nodes[n as usize];
            if node.count > 0 {
                for &i in &self.order[node.first as usize..(node.first + node.count) as usize] {
                    let Some(k) = key(i as usize) else { continue };
                    if best.is_none_or(|(bi, b)| k < b || (k == b && (i as usize) < bi)) {
                        best = Some((i as usize, k));
                    }
                }
                continue;
            }
            let child = |c: u32| bound(self.nodes[c as usize].lo, self.nodes[c as usize].hi).map(|d| (c, d));
            let (a, b) = (child(node.first), child(node.first + 1));
            // Push the farther child first so the nearer one is searched first.
            match (a, b) {
                (Some(a), Some(b)) if a.1 <= b.1 => stack.extend([b, a]),
                (Some(a), Some(b)) => stack.extend([a, b]),
                (a, b) => stack.extend(a.or(b)),
            }
        }
        best
    }

    /// The item nearest `p` by `dist(item)`, which must be at least the
    /// distance from `p` to the item's box. `None` for an empty tree.
    pub(crate) fn nearest(&self, p: DVec3, mut dist: impl FnMut(usize) -> f64) -> Option<(usize, f64)> {
        self.best_first(|lo, hi| Some(box_distance(p, lo, hi)), |i| Some(dist(i)))
    }
}

/// Distance from `p` to the axis-aligned box `lo..=hi` (0 inside).
pub(crate) fn box_distance(p: DVec3, lo: DVec3, hi: DVec3) -> f64 {
    (lo - p).max(p - hi).max(DVec3::ZERO).length()
}

/// A bounding-volume hierarchy over the triangles of a mesh, for
/// [`closest_point`](MeshBvh::closest_point) and
/// [`cast_ray`](MeshBvh::cast_ray). It keeps no reference to the mesh:
/// build it once and pass the same mesh to every query.
#[derive(Debug, Clone)]
pub struct MeshBvh {
    pub(super) tree: Bvh,
}

impl MeshBvh {
    /// The tree of the triangles' bounding boxes (O(n log n)).
    pub fn new(mesh: &Mesh) -> MeshBvh {
        let boxes: Vec<(DVec3, DVec3)> = (0..mesh.face_count())
            .map(|f| {
                let [a, b, c] = mesh.corners(f);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        MeshBvh { tree: Bvh::build(&boxes) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit boxes at x = 0, 2, 4, ..., 2 (n - 1) on the x axis.
    fn row(n: usize) -> Bvh {
        let boxes: Vec<_> =
            (0..n).map(|i| (DVec3::X * (2 * i) as f64, DVec3::X * (2 * i) as f64 + DVec3::ONE)).collect();
        Bvh::build(&boxes)
    }

    #[test]
    fn nearest_box_of_a_row() {
        let tree = row(100);
        let dist = |p: DVec3| {
            move |i: usize| box_distance(p, DVec3::X * (2 * i) as f64, DVec3::X * (2 * i) as f64 + DVec3::ONE)
        };
        let p = DVec3::new(36.5, 0.5, 3.0);
        assert_eq!(tree.nearest(p, dist(p)), Some((18, 2.0)));
        // Equally near boxes 3 and 4: the lower number wins.
        let p = DVec3::new(7.5, 0.5, 0.5);
        assert_eq!(tree.nearest(p, dist(p)), Some((3, 0.5)));
        assert_eq!(row(100).bounds(), Some((DVec3::ZERO, DVec3::new(199.0, 1.0, 1.0))));
        assert_eq!(Bvh::build(&[]).nearest(p, |_| 0.0), None);
    }

    #[test]
    fn best_first_skips_items_without_a_key() {
        // Only even items have a key, their number: the least is 0 unless 0 is excluded.
        let tree = row(50);
        let key = |skip: usize| move |i: usize| (i.is_multiple_of(2) && i != skip).then_some(i as f64);
        assert_eq!(tree.best_first(|_, _| Some(0.0), key(99)), Some((0, 0.0)));
        assert_eq!(tree.best_first(|_, _| Some(0.0), key(0)), Some((2, 2.0)));
        assert_eq!(tree.best_first(|_, _| None, key(99)), None);
    }
}
