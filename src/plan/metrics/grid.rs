//! A uniform grid of boxes for nearest-item queries, the index of pass
//! segments of the metrics. Items are stored in every cell their bounding
//! box touches (compressed rows).

use glam::DVec3;

use crate::mesh::query::box_distance;

/// Items binned by bounding box into cubic cells of side `cell`.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    origin: DVec3,
    cell: f64,
    dims: [usize; 3],
    starts: Vec<u32>,
    items: Vec<u32>,
    /// Bounding box of each item, for pruning.
    boxes: Vec<(DVec3, DVec3)>,
}

impl Grid {
    /// Bins `boxes` (min, max) into cells of about `cell` side; the side
    /// grows if the grid would exceed `max_cells` cells.
    pub(crate) fn build(boxes: &[(DVec3, DVec3)], cell: f64, max_cells: usize) -> Grid {
        let (lo, hi) =
            boxes.iter().fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), (a, b)| {
                (lo.min(*a), hi.max(*b))
            });
        let (lo, hi) = if boxes.is_empty() { (DVec3::ZERO, DVec3::ZERO) } else { (lo, hi) };
        let extent = (hi - lo).max(DVec3::splat(1e-9));
        let mut cell = if cell.is_finite() && cell > 0.0 { cell } else { extent.max_element() };
        let dims_for = |c: f64| extent.to_array().map(|e| ((e / c).floor() as usize + 1).max(1));
        let mut dims = dims_for(cell);
        while dims.iter().product::<usize>() > max_cells.max(1) {
            cell *= 1.5;
            dims = dims_for(cell);
        }
        let mut grid = Grid { origin: lo, cell, dims, starts: Vec::new(), items: Vec::new(), boxes: boxes.to_vec() };
        grid.fill(boxes);
        grid
    }

    fn fill(&mut self, boxes: &[(DVec3, DVec3)]) {
        let n_cells = self.dims.iter().product::<usize>();
        let mut counts = vec![0u32; n_cells + 1];
        let ranges: Vec<([usize; 3], [usize; 3])> =
            boxes.iter().map(|(a, b)| (self.cell_of(*a), self.cell_of(*b))).collect();
        for (a, b) in &ranges {
            self.for_cells(*a, *b, |c| counts[c] += 1);
        }
        let mut total = 0u32;
        for c in &mut counts {
            let n = *c;
            *c = total;
            total += n;
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; total as usize];
        for (i, (a, b)) in ranges.iter().enumerate() {
            self.for_cells(*a, *b, |c| {
                items[fill[c] as usize] = i as u32;
                fill[c] += 1;
            });
        }
        self.starts = counts;
        self.items = items;
    }

    fn for_cells(&self, a: [usize; 3], b: [usize; 3], mut f: impl FnMut(usize)) {
        for k in a[2]..=b[2] {
            for j in a[1]..=b[1] {
                for i in a[0]..=b[0] {
                    f(self.index([i, j, k]));
                }
            }
        }
    }

    fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// The cell holding `p`, clamped into the grid.
    fn cell_of(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) / self.cell;
        let mut c = [0; 3];
        for (a, c) in c.iter_mut().enumerate() {
            let v = q[a].floor();
            *c = if v.is_nan() || v < 0.0 { 0 } else { (v as usize).min(self.dims[a] - 1) };
        }
        c
    }

    /// The item nearest `p` by `dist(item)`, searching shells of cells
    /// outward until no unsearched cell can hold anything closer, or
    /// nothing within `max_dist` can remain. Cells and items whose box is
    /// farther than the best so far are skipped, so `dist` must be at least
    /// the distance from `p` to the item's box. `None` if no item is within
    /// `max_dist`.
    pub(crate) fn nearest(&self, p: DVec3, max_dist: f64, mut dist: impl FnMut(usize) -> f64) -> Option<(usize, f64)> {
        let centre = self.cell_of(p);
        let mut best: Option<(usize, f64)> = None;
        let max_ring = *self.dims.iter().max().unwrap_or(&1);
        for ring in 0..=max_ring {
            let lo = centre.map(|c| c.saturating_sub(ring));
            let hi = [0, 1, 2].map(|a| (centre[a] + ring).min(self.dims[a] - 1));
            self.for_shell(lo, hi, ring, centre, |cell| {
                let limit = best.map_or(max_dist, |(_, b)| b.min(max_dist));
                if self.cell_distance(p, cell) > limit {
                    return;
                }
                for &i in &self.items[self.starts[cell] as usize..self.starts[cell + 1] as usize] {
                    let limit = best.map_or(max_dist, |(_, b)| b.min(max_dist));
                    let (a, b) = self.boxes[i as usize];
                    if box_distance(p, a, b) > limit {
                        continue;
                    }
                    let d = dist(i as usize);
                    if d <= max_dist && best.is_none_or(|(_, b)| d < b) {
                        best = Some((i as usize, d));
                    }
                }
            });
            let bound = self.unsearched_bound(p, lo, hi);
            let limit = best.map_or(max_dist, |(_, b)| b.min(max_dist));
            if bound > limit {
                break;
            }
        }
        best
    }

    /// Visits the cells of the box `lo..=hi` on the shell at Chebyshev
    /// distance `ring` from `centre` (the centre cell for ring 0).
    fn for_shell(&self, lo: [usize; 3], hi: [usize; 3], ring: usize, centre: [usize; 3], mut f: impl FnMut(usize)) {
        let on = |a: usize, c: usize| c.abs_diff(centre[a]) == ring;
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                if ring == 0 || on(2, k) || on(1, j) {
                    for i in lo[0]..=hi[0] {
                        f(self.index([i, j, k]));
                    }
                } else {
                    for i in [centre[0].checked_sub(ring), Some(centre[0] + ring)].into_iter().flatten() {
                        if i >= lo[0] && i <= hi[0] {
                            f(self.index([i, j, k]));
                        }
                    }
                }
            }
        }
    }

    /// Distance from `p` to the box of cell number `cell`.
    fn cell_distance(&self, p: DVec3, cell: usize) -> f64 {
        let i = cell % self.dims[0];
        let j = (cell / self.dims[0]) % self.dims[1];
        let k = cell / (self.dims[0] * self.dims[1]);
        let lo = self.origin + DVec3::new(i as f64, j as f64, k as f64) * self.cell;
        box_distance(p, lo, lo + DVec3::splat(self.cell))
    }

    /// A lower bound on the distance from `p` to any cell outside the box
    /// `lo..=hi` (infinite if the box is the whole grid).
    fn unsearched_bound(&self, p: DVec3, lo: [usize; 3], hi: [usize; 3]) -> f64 {
        let mut bound = f64::INFINITY;
        for a in 0..3 {
            if lo[a] > 0 {
                bound = bound.min(p[a] - (self.origin[a] + lo[a] as f64 * self.cell));
            }
            if hi[a] + 1 < self.dims[a] {
                bound = bound.min(self.origin[a] + (hi[a] + 1) as f64 * self.cell - p[a]);
            }
        }
        bound.max(0.0)
    }
}
