//! What a front end shows of a loaded part: its figures, boundary loops and
//! numbered edges with their points, repairs and warnings, and the buffers
//! it draws ([`display_mesh`]); and of a click on it, the triangle hit.

use serde::Serialize;

use super::buffer::{F32Buffer, U32Buffer};
use crate::mesh::boundary::LoopKind;
use crate::mesh::query::{display_mesh, DisplayMesh, RayHit};
use crate::mesh::{Mesh, Part, Units};

/// Largest triangle count drawn as it is by default; a bigger part is drawn
/// from a simplified copy (picking and planning use the full mesh).
pub const DISPLAY_TRIANGLES: usize = 12_000;

/// A loaded part as the page shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct PartView {
    /// The file name.
    pub name: String,
    pub triangles: usize,
    /// Triangles in `display` (fewer than `triangles` for a big part).
    pub display_triangles: usize,
    /// Surface area, mm².
    pub area: f64,
    /// Lowest and highest corner of the bounding box, mm.
    pub bbox: [[f64; 3]; 2],
    /// The outer loop first, then the holes (hole #n is `loops[n]`).
    pub loops: Vec<LoopView>,
    /// The numbered edges #1, #2, … in order.
    pub edges: Vec<EdgeView>,
    /// Repairs made, one sentence each.
    pub repairs: Vec<String>,
    pub warnings: Vec<String>,
    /// The unit the file was read in ("mm", "m" or "in").
    pub units: Units,
    /// When the automatic unit chose metres, the one line that says so.
    pub units_notice: Option<String>,
    /// What the view draws of the part.
    pub display: DisplayView,
}

/// A closed boundary loop: its points run back to the first.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct LoopView {
    pub kind: LoopKind,
    /// Length, mm.
    pub length: f64,
    /// x, y, z of each vertex, the first again at the end.
    pub points: F32Buffer,
}

/// A numbered edge of the outer loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct EdgeView {
    /// #1, #2, … as the user names it.
    pub id: usize,
    /// Length, mm.
    pub length: f64,
    /// x, y, z of each vertex from the start corner to the end corner.
    pub points: F32Buffer,
}

/// The drawn triangles ([`DisplayMesh`]): a simplified copy for a big part.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct DisplayView {
    pub positions: F32Buffer,
    pub normals: F32Buffer,
    pub indices: U32Buffer,
}

impl PartView {
    /// The view of `part`, drawn with about `display_triangles` triangles
    /// at most ([`display_mesh`]).
    pub fn new(part: &Part, display_triangles: usize) -> PartView {
        let mesh = &part.mesh;
        let (lo, hi) = mesh.bounding_box();
        let DisplayMesh { positions, normals, indices } = display_mesh(mesh, display_triangles);
        PartView {
            name: part.name.clone(),
            triangles: mesh.face_count(),
            display_triangles: indices.len() / 3,
            area: mesh.area(),
            bbox: [lo.to_array(), hi.to_array()],
            loops: part
                .boundary
                .loops
                .iter()
                .map(|l| LoopView {
                    kind: l.kind,
                    length: l.length,
                    points: points(mesh, l.vertices.iter().chain(l.vertices.first())),
                })
                .collect(),
            edges: part
                .boundary
                .edges
                .iter()
                .map(|e| EdgeView { id: e.id, length: e.length, points: points(mesh, &e.vertices) })
                .collect(),
            repairs: part.repairs.clone(),
            warnings: part.warnings.clone(),
            units: part.units,
            units_notice: part.units_notice.clone(),
            display: DisplayView {
                positions: F32Buffer(positions),
                normals: F32Buffer(normals),
                indices: U32Buffer(indices),
            },
        }
    }
}

/// The positions of some vertices of `mesh`.
fn points<'a>(mesh: &Mesh, vertices: impl IntoIterator<Item = &'a u32>) -> F32Buffer {
    F32Buffer::of_points(vertices.into_iter().map(|&v| mesh.positions[v as usize]))
}

/// The triangle a click's ray hit first.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct PickHit {
    pub face: usize,
    /// The ray's parameter at the hit (in lengths of its direction).
    pub t: f64,
    /// The point hit, mm.
    pub point: [f64; 3],
    /// The unit normal of the face hit (toward the tool side).
    pub normal: [f64; 3],
}

impl PickHit {
    /// The hit `hit` on `mesh`, with the face's normal.
    pub fn new(mesh: &Mesh, hit: &RayHit) -> PickHit {
        PickHit { face: hit.face, t: hit.t, point: hit.point.to_array(), normal: mesh.normals[hit.face].to_array() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::plate;

    #[test]
    fn the_view_holds_the_parts_figures_boundary_and_drawn_buffers() {
        let (part, bottom, _) = plate();
        let view = PartView::new(&part, DISPLAY_TRIANGLES);
        assert_eq!((view.name.as_str(), view.triangles), (part.name.as_str(), part.mesh.face_count()));
        assert_eq!(view.display_triangles, view.triangles, "a small part is drawn as it is");
        assert_eq!(view.display, {
            let d = display_mesh(&part.mesh, DISPLAY_TRIANGLES);
            DisplayView {
                positions: F32Buffer(d.positions),
                normals: F32Buffer(d.normals),
                indices: U32Buffer(d.indices),
            }
        });
        assert_eq!(view.area, part.mesh.area());
        let (lo, hi) = part.mesh.bounding_box();
        assert_eq!(view.bbox, [lo.to_array(), hi.to_array()]);
        // Each loop's points run round to its first point; each edge's from corner to corner.
        assert_eq!(view.loops.len(), part.boundary.loops.len());
        for (l, of) in view.loops.iter().zip(&part.boundary.loops) {
            assert_eq!((l.kind, l.length), (of.kind, of.length));
            assert_eq!(l.points.0.len(), 3 * (of.vertices.len() + 1));
            assert_eq!(l.points.0[..3], l.points.0[l.points.0.len() - 3..]);
        }
        let e = &view.edges[bottom - 1];
        let of = &part.boundary.edges[bottom - 1];
        assert_eq!((e.id, e.length, e.points.0.len()), (bottom, of.length, 3 * of.vertices.len()));
        assert_eq!(e.points.0[..3], of.start.as_vec3().to_array());
        assert_eq!(e.points.0[e.points.0.len() - 3..], of.end.as_vec3().to_array());
        assert_eq!((&view.repairs, &view.warnings), (&part.repairs, &part.warnings));
    }

    #[test]
    fn a_big_part_is_drawn_simplified() {
        let (part, _, _) = plate();
        let view = PartView::new(&part, part.mesh.face_count() / 4);
        assert!(view.display_triangles < view.triangles / 2, "{} drawn", view.display_triangles);
        assert_eq!(view.display.indices.0.len(), 3 * view.display_triangles);
    }

    #[test]
    fn in_json_the_fields_are_camel_case_and_the_buffers_numbers() {
        let (part, _, _) = plate();
        let v = serde_json::to_value(PartView::new(&part, DISPLAY_TRIANGLES)).unwrap();
        assert!(v["displayTriangles"].is_u64() && v["bbox"][1][0].is_f64());
        assert_eq!(v["loops"][0]["kind"], "outer");
        assert!(v["edges"][0]["points"][0].is_f64() && v["display"]["indices"][0].is_u64());
    }

    #[test]
    fn a_pick_hit_carries_the_faces_normal() {
        let (part, _, _) = plate();
        let bvh = crate::mesh::query::MeshBvh::new(&part.mesh);
        let down = glam::DVec3::NEG_Z;
        let hit = bvh.cast_ray(&part.mesh, glam::DVec3::new(10.0, 10.0, 50.0), down).unwrap();
        let pick = PickHit::new(&part.mesh, &hit);
        assert_eq!((pick.face, pick.t, pick.point), (hit.face, 50.0, [10.0, 10.0, 0.0]));
        assert_eq!(pick.normal, part.mesh.normals[hit.face].to_array());
    }
}
