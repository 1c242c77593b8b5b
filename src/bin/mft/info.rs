//! `mft info`: what a mesh is after repair — size, components, boundary
//! loops, numbered edges, repairs and warnings — as text or JSON.

use crate::load_args::{parse_vector, LoadArgs};
use clap::Args;
use mft::mesh::boundary::{BoundaryLoop, LoopKind};
use mft::mesh::edges::edge_near;
use mft::mesh::{load_file, Part, Units};
use serde_json::json;
use std::path::PathBuf;

#[derive(Args)]
pub struct InfoArgs {
    /// The mesh file (STL binary or ASCII, PLY, OBJ).
    pub mesh: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also say which numbered edge is nearest this point (X,Y,Z in mm),
    /// the way planners take `--edge-near`.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub edge_near: Option<String>,
    #[command(flatten)]
    pub load: LoadArgs,
}

pub fn run(args: &InfoArgs) -> Result<(), String> {
    let near = args.edge_near.as_deref().map(parse_vector).transpose().map_err(|e| format!("--edge-near: {e}"))?;
    let part = load_file(&args.mesh, &args.load.options()?).map_err(|e| e.to_string())?;
    let nearest = near.and_then(|p| edge_near(&part.mesh, &part.boundary.edges, p)).map(|e| e.id);
    if args.json {
        let mut j = info_json(&part);
        if let Some(id) = nearest {
            j["edge_near"] = json!(id);
        }
        println!("{}", serde_json::to_string_pretty(&j).expect("JSON"));
    } else {
        print!("{}", info_text(&part));
        if let (Some(p), Some(id)) = (near, nearest) {
            println!("  the edge nearest ({}, {}, {}) is #{id}", p.x, p.y, p.z);
        }
    }
    Ok(())
}

fn round(x: f64, places: i32) -> f64 {
    let k = 10f64.powi(places);
    (x * k).round() / k
}

fn point(p: glam::DVec3) -> [f64; 3] {
    [round(p.x, 4), round(p.y, 4), round(p.z, 4)]
}

/// The `--json` document: the keys the issue names, plus detail.
pub fn info_json(part: &Part) -> serde_json::Value {
    let (lo, hi) = part.mesh.bounding_box();
    let b = &part.boundary;
    json!({
        "file": part.name,
        "triangles": part.mesh.face_count(),
        "vertices": part.mesh.positions.len(),
        "area_mm2": round(part.mesh.area(), 3),
        "units": part.units.name(),
        "units_notice": part.units_notice,
        "bounding_box": { "min": point(lo), "max": point(hi) },
        "components": part.components.len(),
        "component_list": part.components,
        "loops": b.loops.iter().map(|l| json!({
            "kind": l.kind, "length_mm": round(l.length, 3), "vertices": l.vertices.len(),
            "barycentre": point(l.barycentre(&part.mesh)),
        })).collect::<Vec<_>>(),
        "holes": b.loops.len() - usize::from(b.outer.is_some()),
        "edges": b.edges.iter().map(|e| json!({
            "id": e.id, "length_mm": round(e.length, 3), "start": point(e.start), "end": point(e.end)
        })).collect::<Vec<_>>(),
        "non_manifold_edges": part.non_manifold_edges,
        "repairs": part.repairs,
        "warnings": part.warnings,
    })
}

fn unit_words(units: Units) -> &'static str {
    match units {
        Units::M => "metres",
        Units::In => "inches",
        Units::Mm | Units::Auto => "millimetres",
    }
}

fn info_text(part: &Part) -> String {
    let (lo, hi) = part.mesh.bounding_box();
    let size = hi - lo;
    let b = &part.boundary;
    let mut s = format!(
        "{}: {} triangles, {} vertices, area {:.4} m²\n  bounding box {:.1} x {:.1} x {:.1} mm, from ({:.1}, {:.1}, {:.1})\n",
        part.name,
        part.mesh.face_count(),
        part.mesh.positions.len(),
        part.mesh.area() / 1e6,
        size.x,
        size.y,
        size.z,
        lo.x,
        lo.y,
        lo.z
    );
    match &part.units_notice {
        Some(n) => s += &format!("  {n}; --units mm reads it in millimetres\n"),
        None => s += &format!("  read in {}\n", unit_words(part.units)),
    }
    s += &format!("  components: {}", part.components.len());
    if let Some(c) = part.components.iter().find(|c| c.kept) {
        s += &format!(" (kept #{}: {} triangles)", c.id, c.triangles);
    }
    s += "\n";
    let holes = b.loops.len() - usize::from(b.outer.is_some());
    s += &format!("  boundary: {} loops, {} outer, {} holes\n", b.loops.len(), usize::from(b.outer.is_some()), holes);
    if let Some(o) = b.outer {
        s += &format!("    outer loop: {:.1} mm\n", b.loops[o].length);
    }
    // Holes are numbered in loop order, as `mft spiral --hole N` takes them.
    let holes: Vec<&BoundaryLoop> = b.loops.iter().filter(|l| l.kind == LoopKind::Hole).collect();
    for (i, l) in holes.iter().enumerate().take(12) {
        let c = l.barycentre(&part.mesh);
        s += &format!("    hole {}: {:.1} mm around ({:.1}, {:.1}, {:.1})\n", i + 1, l.length, c.x, c.y, c.z);
    }
    if holes.len() > 12 {
        s += &format!("    ... and {} more holes (see --json)\n", holes.len() - 12);
    }
    s += &format!("  edges of the outer loop ({}), counter-clockwise seen from the tool side:\n", b.edges.len());
    for e in &b.edges {
        s += &format!(
            "    #{}: {:.1} mm from ({:.1}, {:.1}, {:.1}) to ({:.1}, {:.1}, {:.1})\n",
            e.id, e.length, e.start.x, e.start.y, e.start.z, e.end.x, e.end.y, e.end.z
        );
    }
    if part.non_manifold_edges > 0 {
        s += &format!("  non-manifold edges: {}\n", part.non_manifold_edges);
    }
    for r in &part.repairs {
        s += &format!("  repaired: {r}\n");
    }
    for w in &part.warnings {
        s += &format!("  warning: {w}\n");
    }
    s
}
