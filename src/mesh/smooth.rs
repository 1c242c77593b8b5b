//! The smooth surface a mesh samples, for measuring lengths on that surface
//! rather than on the facets (plan::lift): a normal at each vertex, how far
//! the surface bulges over each edge, and how far it turns over each facet.
//!
//! A vertex's normal is the facet normals around it weighted by their
//! angles there. Inside the mesh the fan surrounds the vertex and the bias
//! cancels to first order; on the boundary the fan is one-sided and every
//! facet leans the same way, by half its length over the radius (40° off at
//! the shared ellipsoid's tips). So a boundary vertex's normal is that of a
//! least-squares quadric `z = a x² + b xy + c y² + d x + e y` through it,
//! fitted to its neighbours up to two edges away (three at a sparse
//! corner) in the frame of the averaged normal: the quadratic terms take
//! up the curvature, and the normal is `(−d, −e, 1)`. Where the fit is
//! ill-posed (too few or collinear neighbours) or tilts far from the
//! facets, the averaged normal is kept.
//!
//! An edge `ij` bulges by `h_ij = (p_j − p_i)·(n_j − n_i) / 2`: the surface
//! rises `t(1 − t) h_ij` over the point at `t` along it. On a sphere of
//! radius R, `h = L²/2R`, so the rise at the middle is the sagitta `L²/8R`.
//! The bulge is 0 near a crease (a boundary vertex whose neighbours stray
//! from its quadric by more than [`CREASE_RESIDUAL`], or an edge whose
//! vertex normals are more than 25° apart: the facets are the surface
//! there) and where the middle rises less than [`FLAT`] (a zigzag of δ over
//! a chord ℓ lengthens it by about δ²/2ℓ: a few micrometres), so measuring
//! on flat ground skips the arithmetic.

use super::Mesh;
use glam::DVec3;
use nalgebra::{Matrix5, Vector5};

/// A fit tilted more than this from the angle-weighted normal (cos 5°) is
/// done again in its own frame.
const COS_REFIT: f64 = 0.996;

/// A fitted normal further than this from the angle-weighted one (cos 60°)
/// is not trusted: the neighbourhood is not one smooth sheet. (At a curved
/// part's boundary corner the averaged normal can be 40° off.)
const COS_MAX_TILT: f64 = 0.5;

/// Fewer neighbours than this within two edges (a corner with one or two
/// facets) and the third ring is taken too.
const ENOUGH_NEIGHBOURS: usize = 12;

/// Vertex normals more than this apart along an edge (cos 25°) mark a crease.
const COS_CREASE: f64 = 0.906_307_787_036_65;

/// A quadric whose points stray from it by more than this share of their
/// distance (rms) is not fitted to one smooth sheet. (A 90° fold: about a
/// third; a scan's 0.05 mm noise at 2 mm spacing: 2.5%.)
pub const CREASE_RESIDUAL: f64 = 0.05;

/// An edge whose middle rises less than this (mm) is taken as flat.
pub const FLAT: f64 = 0.1;

/// The smooth surface over a mesh (see the module text).
#[derive(Debug, Clone, Default)]
pub struct Smooth {
    /// Unit normal at each vertex, toward the tool side.
    pub normals: Vec<DVec3>,
    /// `h` of each half-edge's edge, mm (0 where flat or across a crease).
    pub bulges: Vec<f32>,
    /// For each facet, the largest angle between its vertex normals
    /// (radians): how far the surface turns over it.
    pub turns: Vec<f32>,
}

impl Smooth {
    /// Fits the normals and works out the bulges.
    pub fn fit(mesh: &Mesh) -> Smooth {
        let (normals, sheet) = fitted_vertex_normals(mesh);
        Smooth::with_normals(mesh, normals, &sheet)
    }

    /// The bulges for given vertex normals (unit, toward the tool side);
    /// `sheet[v]` tells whether the surface is smooth around vertex `v`
    /// (its edges bulge only then).
    pub fn with_normals(mesh: &Mesh, normals: Vec<DVec3>, sheet: &[bool]) -> Smooth {
        let bulges = (0..3 * mesh.face_count())
            .map(|h| {
                let (u, w) = mesh.half_edge_vertices(h);
                let (a, b) = (mesh.positions[u as usize], mesh.positions[w as usize]);
                let (na, nb) = (normals[u as usize], normals[w as usize]);
                let h = 0.5 * (b - a).dot(nb - na);
                let crease = !sheet[u as usize] || !sheet[w as usize] || na.dot(nb) < COS_CREASE;
                if crease || h.abs() < 4.0 * FLAT {
                    0.0
                } else {
                    h as f32
                }
            })
            .collect();
        let turns = mesh
            .triangles
            .iter()
            .map(|t| {
                let n = t.map(|v| normals[v as usize]);
                n[0].dot(n[1]).min(n[1].dot(n[2])).min(n[2].dot(n[0])).clamp(-1.0, 1.0).acos() as f32
            })
            .collect();
        Smooth { normals, bulges, turns }
    }
}

/// Unit normals at the mesh's vertices, toward the tool side (see the
/// module text), and whether each vertex's neighbourhood is one smooth
/// sheet: a boundary vertex's fit whose points stray from it by more than
/// [`CREASE_RESIDUAL`] of their distance (rms) spans a crease, or failed.
pub fn fitted_vertex_normals(mesh: &Mesh) -> (Vec<DVec3>, Vec<bool>) {
    let mut fans = Fans::new(mesh);
    let averaged = angle_weighted_normals(mesh);
    let mut on_boundary = vec![false; mesh.positions.len()];
    for h in (0..mesh.opposite.len()).filter(|&h| mesh.opposite[h] == super::NO_HALF_EDGE) {
        let (a, b) = mesh.half_edge_vertices(h);
        on_boundary[a as usize] = true;
        on_boundary[b as usize] = true;
    }
    let mut near = Vec::with_capacity(64);
    (0..mesh.positions.len())
        .map(|v| {
            if !on_boundary[v] {
                return (averaged[v], true);
            }
            fans.neighbourhood(mesh, v, &mut near);
            let (p, n0) = (mesh.positions[v], averaged[v]);
            let points = || near.iter().map(|&u| mesh.positions[u as usize]);
            let Some(fit) = quadric_normal(p, n0, points()) else { return (n0, false) };
            // Far from the frame's axis the graph is steep: fit again in the new frame.
            let (n, residual) =
                if fit.0.dot(n0) < COS_REFIT { quadric_normal(p, fit.0, points()).unwrap_or(fit) } else { fit };
            if n.dot(n0) >= COS_MAX_TILT {
                (n, residual <= CREASE_RESIDUAL)
            } else {
                (n0, false)
            }
        })
        .unzip()
}

/// Each vertex's normal as the facet normals around it weighted by the
/// facet's angle there (zero for an unused vertex).
pub fn angle_weighted_normals(mesh: &Mesh) -> Vec<DVec3> {
    let mut sum = vec![DVec3::ZERO; mesh.positions.len()];
    for (t, n) in mesh.triangles.iter().zip(&mesh.normals) {
        for k in 0..3 {
            let p = mesh.positions[t[k] as usize];
            let (a, b) = (mesh.positions[t[(k + 1) % 3] as usize] - p, mesh.positions[t[(k + 2) % 3] as usize] - p);
            sum[t[k] as usize] += *n * a.angle_between(b);
        }
    }
    sum.into_iter().map(DVec3::normalize_or_zero).collect()
}

/// The normal at `p` of the quadric fitted to `points` in the frame of
/// `n0`, and the rms distance of the points from it over their mean
/// distance from `p`; `None` when the fit is ill-posed.
fn quadric_normal(p: DVec3, n0: DVec3, points: impl Iterator<Item = DVec3>) -> Option<(DVec3, f64)> {
    let (e1, e2) = n0.try_normalize()?.any_orthonormal_pair();
    let local: Vec<DVec3> = points.map(|q| q - p).map(|q| DVec3::new(q.dot(e1), q.dot(e2), q.dot(n0))).collect();
    if local.len() < 6 {
        return None;
    }
    // Coordinates scaled by the mean neighbour distance, for conditioning.
    let scale = local.iter().map(|q| q.truncate().length()).sum::<f64>() / local.len() as f64;
    if scale <= 0.0 {
        return None;
    }
    let (mut ata, mut atz) = (Matrix5::<f64>::zeros(), Vector5::<f64>::zeros());
    for q in &local {
        let (x, y, z) = (q.x / scale, q.y / scale, q.z / scale);
        let row = Vector5::new(x * x, x * y, y * y, x, y);
        ata += row * row.transpose();
        atz += row * z;
    }
    // A neighbourhood on one line (or too close to it) leaves the fit free.
    let trace = ata.trace();
    let chol = (ata + Matrix5::identity() * (1e-9 * trace)).cholesky()?;
    let c = chol.solve(&atz);
    if chol.l().diagonal().min() < 1e-4 * trace.sqrt() {
        return None;
    }
    let n = (n0 - e1 * c[3] - e2 * c[4]).normalize();
    let off2: f64 = local
        .iter()
        .map(|q| (q.x / scale, q.y / scale, q.z / scale))
        .map(|(x, y, z)| (z - (c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y)).powi(2))
        .sum();
    Some((n, (off2 / local.len() as f64).sqrt()))
}

/// The facets around each vertex, in compressed rows, and scratch marks for
/// gathering neighbourhoods.
struct Fans {
    start: Vec<u32>,
    faces: Vec<u32>,
    /// Per vertex: the vertex whose neighbourhood last took it, and at what ring.
    taken: Vec<(u32, u8)>,
    /// Per facet: the vertex whose neighbourhood last took it.
    facet_taken: Vec<u32>,
    queue: Vec<u32>,
}

impl Fans {
    fn new(mesh: &Mesh) -> Fans {
        let n = mesh.positions.len();
        let mut start = vec![0u32; n + 1];
        for t in &mesh.triangles {
            for &v in t {
                start[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut faces = vec![0u32; start[n] as usize];
        for (f, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                faces[fill[v as usize] as usize] = f as u32;
                fill[v as usize] += 1;
            }
        }
        Fans {
            start,
            faces,
            taken: vec![(u32::MAX, 0); n],
            facet_taken: vec![u32::MAX; mesh.face_count()],
            queue: Vec::new(),
        }
    }

    /// Appends to `out` the vertices (not `v`) of the facets around `v` and
    /// of those joined to them, edge to edge, that touch `v`'s first ring:
    /// about the second ring. While that is fewer than [`ENOUGH_NEIGHBOURS`] (a sparse
    /// corner), the facets touching those are taken too.
    fn neighbourhood(&mut self, mesh: &Mesh, v: usize, out: &mut Vec<u32>) {
        let mark = v as u32;
        self.taken[v] = (mark, 0);
        self.queue.clear();
        for &f in &self.faces[self.start[v] as usize..self.start[v + 1] as usize] {
            self.facet_taken[f as usize] = mark;
            self.queue.push(f);
            for u in mesh.triangles[f as usize] {
                if self.taken[u as usize].0 != mark {
                    self.taken[u as usize] = (mark, 1);
                }
            }
        }
        for ring in 1..=2u8 {
            let mut i = 0;
            while i < self.queue.len() {
                let f = self.queue[i] as usize;
                i += 1;
                for h in 3 * f..3 * f + 3 {
                    let o = mesh.opposite[h];
                    if o == super::NO_HALF_EDGE {
                        continue;
                    }
                    let g = o as usize / 3;
                    let touches = mesh.triangles[g]
                        .iter()
                        .any(|&u| self.taken[u as usize].0 == mark && self.taken[u as usize].1 <= ring);
                    if self.facet_taken[g] != mark && touches {
                        self.facet_taken[g] = mark;
                        self.queue.push(g as u32);
                    }
                }
            }
            out.clear();
            out.extend(self.queue.iter().flat_map(|&f| mesh.triangles[f as usize]).filter(|&u| u as usize != v));
            out.sort_unstable();
            out.dedup();
            if out.len() >= ENOUGH_NEIGHBOURS || ring == 2 {
                break;
            }
            for &u in out.iter() {
                if self.taken[u as usize].0 != mark {
                    self.taken[u as usize] = (mark, ring + 1);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_normals_are_radial_even_at_a_corner() {
        // A coarse 60° patch of a sphere of radius 100: its corner vertex has
        // a one-sided fan, whose averaged normal leans inward.
        let mesh = Mesh::from_grid(8, 8, |u, v| {
            let (a, b) = ((u - 0.5) * 1.0, (v - 0.5) * 1.0);
            DVec3::new(a.tan(), b.tan(), 1.0).normalize() * 100.0
        });
        let (fitted, sheet) = fitted_vertex_normals(&mesh);
        assert!(sheet.iter().all(|&s| s), "a sphere is one smooth sheet");
        let averaged = angle_weighted_normals(&mesh);
        let worst = |normals: &[DVec3]| {
            mesh.positions.iter().zip(normals).map(|(p, n)| p.normalize().angle_between(*n)).fold(0.0, f64::max)
        };
        assert!(worst(&fitted) < 0.5f64.to_radians(), "fitted: {}°", worst(&fitted).to_degrees());
        assert!(worst(&averaged) > 2.0f64.to_radians(), "averaged: {}°", worst(&averaged).to_degrees());
    }
}
