//! Coverage of a raster (issue 15): the share of the part's area within
//! half a step of a pass, so the user learns when most of a part has no
//! path, and which reference would do better.

use super::raster::{raster, RasterParams};
use crate::mesh::{Mesh, Part};
use crate::path::Path;
use glam::{DVec3, IVec3};
use std::collections::HashMap;

/// A raster's coverage, and when it is short of [`ENOUGH`], a reference
/// that covers more.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct Coverage {
    /// Share of the part's area within S/2 (plus 0.5 % of S) of a pass, 0–1.
    pub share: f64,
    /// When `share` is under [`ENOUGH`]: the longest edge and its share, if
    /// it is another edge and covers more.
    pub better: Option<(usize, f64)>,
}

/// The share of the area a raster should cover.
pub const ENOUGH: f64 = 0.99;

/// The share of `mesh`'s area within `radius` (straight-line distance) of
/// a point of `path`'s chords, sampled at each facet's centroid weighted
/// by its area. `radius` must be positive.
///
/// ```
/// use glam::DVec3;
/// use mft::mesh::{from_raw, import::RawMesh, LoadOptions, Mesh};
/// use mft::plan::{coverage::covered_share, raster, RasterParams};
///
/// // A 100 x 60 mm plate, rastered 20 mm apart from its edge along y = 0.
/// let grid = Mesh::from_grid(20, 12, |u, v| DVec3::new(100.0 * u, 60.0 * v, 0.0));
/// let raw = RawMesh { positions: grid.positions, triangles: grid.triangles };
/// let part = from_raw(&raw, "plate", &LoadOptions::default()).unwrap();
/// let edge = part.boundary.edges.iter().find(|e| e.start.y == 0.0 && e.end.y == 0.0).unwrap().id;
/// let path = raster(&part, &RasterParams::new(edge, 20.0)).unwrap();
/// assert_eq!(covered_share(&part.mesh, &path, 10.1), 1.0);
/// assert!(covered_share(&part.mesh, &path, 1.0) < 0.2);
/// ```
pub fn covered_share(mesh: &Mesh, path: &Path, radius: f64) -> f64 {
    let cell = |p: DVec3| (p / radius).floor().as_ivec3();
    let mut chords: Vec<[DVec3; 2]> = Vec::new();
    let mut grid: HashMap<IVec3, Vec<u32>> = HashMap::new();
    for segment in path.passes.iter().flat_map(|p| &p.segments) {
        let points: Vec<DVec3> = segment.points.iter().map(|q| q.p).collect();
        let pairs = points.windows(2).map(|w| [w[0], w[1]]).chain((points.len() == 1).then(|| [points[0]; 2]));
        for [a, b] in pairs {
            let (lo, hi) = (cell(a.min(b)), cell(a.max(b)));
            for x in lo.x..=hi.x {
                for y in lo.y..=hi.y {
                    for z in lo.z..=hi.z {
                        grid.entry(IVec3::new(x, y, z)).or_default().push(chords.len() as u32);
                    }
                }
            }
            chords.push([a, b]);
        }
    }
    let within = |p: DVec3| {
        let c = cell(p);
        (-1..=1).any(|x| {
            (-1..=1).any(|y| {
                (-1..=1).any(|z| {
                    grid.get(&(c + IVec3::new(x, y, z))).is_some_and(|list| {
                        list.iter().any(|&i| {
                            let [a, b] = chords[i as usize];
                            let v = b - a;
                            let t = if v.length_squared() > 0.0 {
                                ((p - a).dot(v) / v.length_squared()).clamp(0.0, 1.0)
                            } else {
                                0.0
                            };
                            (a + v * t).distance(p) <= radius
                        })
                    })
                })
            })
        })
    };
    let (mut covered, mut total) = (0.0, 0.0);
    for f in 0..mesh.face_count() {
        let [a, b, c] = mesh.corners(f);
        let area = mesh.face_area(f);
        total += area;
        if within((a + b + c) / 3.0) {
            covered += area;
        }
    }
    if total > 0.0 {
        covered / total
    } else {
        1.0
    }
}

/// The coverage of `path`, a raster planned on `part` with `p`: within half
/// its widest spacing (plus 0.5 % of it). Under [`ENOUGH`] the raster from
/// the longest edge is planned too, and named when it covers more.
pub fn raster_coverage(part: &Part, path: &Path, p: &RasterParams) -> Coverage {
    let widest = p.steps.iter().copied().fold(p.step.max(p.distance(0)), f64::max);
    let radius = 0.505 * widest;
    let share = covered_share(&part.mesh, path, radius);
    let mut better = None;
    if share < ENOUGH {
        let longest = part.boundary.edges.iter().max_by(|a, b| a.length.total_cmp(&b.length));
        if let Some(e) = longest.filter(|e| e.id != p.edge) {
            if let Ok(other) = raster(part, &RasterParams { edge: e.id, ..p.clone() }) {
                let s = covered_share(&part.mesh, &other, radius);
                better = (s > share).then_some((e.id, s));
            }
        }
    }
    Coverage { share, better }
}
