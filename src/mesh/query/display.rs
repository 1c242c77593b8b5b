//! What a view draws of a mesh: the mesh itself, or for a big one a copy
//! decimated by vertex clustering (one vertex a grid cell, at the mean of
//! its vertices), with area-weighted vertex normals for smooth shading.

use glam::DVec3;
use std::collections::HashMap;

use crate::mesh::Mesh;

/// GPU-ready buffers of a mesh (f32, flat).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DisplayMesh {
    /// x, y, z of each vertex.
    pub positions: Vec<f32>,
    /// The unit normal of each vertex (the sum of its triangles' normals
    /// weighted by area), or zero for a vertex of no triangle.
    pub normals: Vec<f32>,
    /// Three vertex numbers a triangle, counter-clockwise like the mesh's.
    pub indices: Vec<u32>,
}

impl DisplayMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// The buffers to draw `mesh` with about `max_triangles` triangles at most.
///
/// A mesh of at most `max_triangles` triangles comes back as it is (its
/// vertices and triangles in their order). A bigger one is clustered on a
/// grid of cubic cells sized so that its surface covers about
/// `max_triangles / 2` of them; triangles whose corners fall into fewer than
/// three cells are dropped. That leaves about `max_triangles` triangles on
/// a smooth surface (a triangulated surface has about twice as many
/// triangles as vertices), more where it folds within a cell.
///
/// ```
/// use glam::DVec3;
/// use mft::mesh::{query::display_mesh, Mesh};
/// let plate = Mesh::from_grid(100, 100, |u, v| DVec3::new(100.0 * u, 100.0 * v, 0.0));
/// assert_eq!(display_mesh(&plate, 20_000).triangle_count(), 20_000);
/// let shown = display_mesh(&plate, 2_000);
/// assert!(shown.triangle_count() <= 2_000 && shown.triangle_count() > 1_000);
/// ```
pub fn display_mesh(mesh: &Mesh, max_triangles: usize) -> DisplayMesh {
    if mesh.face_count() <= max_triangles {
        return buffers(&mesh.positions, &mesh.triangles);
    }
    // Cells sized so the surface covers about max_triangles / 2 of them
    // (a triangulated surface has about twice as many triangles as vertices).
    let cell = (mesh.area() / (max_triangles as f64 / 2.0)).sqrt().max(f64::MIN_POSITIVE);
    let mut cluster_of_cell: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<(DVec3, u32)> = Vec::new();
    let cluster: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = (*p / cell).floor().as_i64vec3().to_array();
            let id = *cluster_of_cell.entry(key).or_insert_with(|| {
                sums.push((DVec3::ZERO, 0));
                sums.len() as u32 - 1
            });
            sums[id as usize].0 += *p;
            sums[id as usize].1 += 1;
            id
        })
        .collect();
    let positions: Vec<DVec3> = sums.iter().map(|(s, n)| *s / *n as f64).collect();
    let triangles: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|v| cluster[v as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .collect();
    buffers(&positions, &triangles)
}

/// The flat buffers of some triangles, with area-weighted vertex normals.
fn buffers(positions: &[DVec3], triangles: &[[u32; 3]]) -> DisplayMesh {
    let mut acc = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let weighted = (b - a).cross(c - a); // length = twice the area
        for &v in t {
            acc[v as usize] += weighted;
        }
    }
    let flat = |v: &DVec3| [v.x as f32, v.y as f32, v.z as f32];
    DisplayMesh {
        positions: positions.iter().flat_map(flat).collect(),
        normals: acc.iter().map(|n| n.normalize_or_zero()).flat_map(|n| flat(&n)).collect(),
        indices: triangles.iter().flatten().copied().collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plate(n: usize) -> Mesh {
        Mesh::from_grid(n, n, |u, v| DVec3::new(1000.0 * u, 1000.0 * v, 0.0))
    }

    #[test]
    fn a_mesh_under_the_cap_is_drawn_as_it_is() {
        // A bent 2 x 1 grid: corners (0,0,0) (1,0,0) (2,0,1) / (0,1,0) (1,1,0) (2,1,1).
        let mesh = Mesh::from_grid(2, 1, |u, v| DVec3::new(2.0 * u, v, if u > 0.5 { 2.0 * u - 1.0 } else { 0.0 }));
        let shown = display_mesh(&mesh, 4);
        assert_eq!(shown.positions, [0., 0., 0., 1., 0., 0., 2., 0., 1., 0., 1., 0., 1., 1., 0., 2., 1., 1.]);
        assert_eq!(shown.indices, [0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4]);
        // Flat half +z, sloped half (-1, 0, 1)/√2, the vertices between them in between.
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let normal = |v: usize| [shown.normals[3 * v], shown.normals[3 * v + 1], shown.normals[3 * v + 2]];
        assert_eq!(normal(0), [0.0, 0.0, 1.0]);
        assert_eq!(normal(3), [0.0, 0.0, 1.0]);
        assert_eq!(normal(2), [-s, 0.0, s]);
        assert_eq!(normal(5), [-s, 0.0, s]);
        let between = DVec3::new(-2.0, 0.0, 3.0).normalize(); // one flat triangle, two sloped
        assert_eq!(normal(1), [between.x as f32, 0.0, between.z as f32]);
        assert_eq!(display_mesh(&mesh, 4), display_mesh(&mesh, 1_000_000));
    }

    #[test]
    fn a_big_grid_is_cut_to_about_the_cap_with_normals_straight_up() {
        let mesh = plate(300); // 180,000 triangles
        for cap in [1_000, 12_000, 50_000] {
            let shown = display_mesh(&mesh, cap);
            let n = shown.triangle_count();
            assert!(n <= cap && n >= cap * 9 / 10, "cap {cap}: {n} triangles");
            assert_eq!(shown.positions.len(), shown.normals.len());
            assert!(shown.indices.iter().all(|&v| (v as usize) < shown.positions.len() / 3));
            // Every vertex of the plate z = 0 stays on it, its normal exactly ±z.
            assert!(shown.positions.chunks(3).all(|p| p[2] == 0.0));
            assert!(shown.normals.chunks(3).all(|n| n == [0.0, 0.0, 1.0] || n == [0.0, 0.0, -1.0]), "cap {cap}");
        }
    }

    #[test]
    fn the_same_mesh_gives_the_same_buffers() {
        let mesh = plate(200);
        assert_eq!(display_mesh(&mesh, 5_000), display_mesh(&mesh, 5_000));
    }
}
