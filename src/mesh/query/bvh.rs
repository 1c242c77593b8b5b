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
        // Centres and item numbers, moved about together so that each split
        // reads them in order.
        let mut items: Vec<(DVec3, u32)> = boxes.iter().zip(0..).map(|((lo, hi), i)| (0.5 * (*lo + *hi), i)).collect();
        let mut bvh = Bvh { nodes: Vec::with_capacity(2 * boxes.len() / LEAF + 1), order: Vec::new() };
        if !boxes.is_empty() {
            bvh.nodes.push(Node { lo: DVec3::ZERO, hi: DVec3::ZERO, first: 0, count: 0 });
            bvh.split(0, 0, &mut items, boxes);
        }
        bvh.order = items.iter().map(|(_, i)| *i).collect();
        bvh
    }

    /// Makes `node` the node of `items`, slots `start..` of the order: a leaf
    /// of at most `LEAF` items, or two children holding the halves by centre
    /// along the longest side of the centres' box. Its box is that of its
    /// items, or of its children.
    fn split(&mut self, node: usize, start: usize, items: &mut [(DVec3, u32)], boxes: &[(DVec3, DVec3)]) {
        if items.len() <= LEAF {
            let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            for (_, i) in items.iter() {
                lo = lo.min(boxes[*i as usize].0);
                hi = hi.max(boxes[*i as usize].1);
            }
            self.nodes[node] = Node { lo, hi, first: start as u32, count: items.len() as u32 };
            return;
        }
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for (c, _) in items.iter() {
            lo = lo.min(*c);
            hi = hi.max(*c);
        }
        let axis = (hi - lo).max_position();
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |a, b| a.0[axis].total_cmp(&b.0[axis]));
        let left = self.nodes.len();
        self.nodes.extend([self.nodes[node]; 2]);
        let (a, b) = items.split_at_mut(mid);
        self.split(left, start, a, boxes);
        self.split(left + 1, start + mid, b, boxes);
        let (l, r) = (self.nodes[left], self.nodes[left + 1]);
        self.nodes[node] = Node { lo: l.lo.min(r.lo), hi: l.hi.max(r.hi), first: left as u32, count: 0 };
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
