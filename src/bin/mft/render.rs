//! `mft render`: a quick look without the browser — an SVG of the part seen
//! from the tool side (outer loop and holes filled even-odd, numbered edges
//! labelled) with the passes of a path file drawn over it.

use crate::load_args::LoadArgs;
use clap::Args;
use glam::{DVec2, DVec3};
use mft::mesh::boundary::mean_normal;
use mft::mesh::{load_file, Part};
use mft::path::Path;
use std::fmt::Write;
use std::path::PathBuf;

#[derive(Args)]
pub struct RenderArgs {
    /// The mesh file.
    pub mesh: PathBuf,
    /// A path file (from `mft raster`, `curve`, `spiral`, `point`) to draw over the part.
    #[arg(long, value_name = "PATH.json")]
    pub path: Option<PathBuf>,
    /// Where to write the SVG.
    #[arg(short, long, value_name = "FILE.svg")]
    pub output: PathBuf,
    /// Width of the picture in pixels.
    #[arg(long, default_value_t = 900)]
    pub width: u32,
    #[command(flatten)]
    pub load: LoadArgs,
}

pub fn run(args: &RenderArgs) -> Result<(), String> {
    let part = load_file(&args.mesh, &args.load.options()?).map_err(|e| e.to_string())?;
    let path = args.path.as_deref().map(Path::from_file).transpose().map_err(|e| e.to_string())?;
    let svg = render(&part, path.as_ref(), args.width.max(100));
    crate::output::write_atomically(&args.output, svg.as_bytes())
}

/// An orthographic view along the mean normal, x to the right.
struct View {
    u: DVec3,
    v: DVec3,
    origin: DVec2,
    scale: f64,
    height: f64,
}

impl View {
    fn new(part: &Part, width: f64) -> View {
        let n = mean_normal(&part.mesh);
        let u = (DVec3::X - n * n.x).try_normalize().unwrap_or(DVec3::Y.cross(n).normalize());
        let v = n.cross(u);
        let flat: Vec<DVec2> = part.mesh.positions.iter().map(|&p| DVec2::new(p.dot(u), p.dot(v))).collect();
        let lo = flat.iter().fold(DVec2::splat(f64::INFINITY), |a, &b| a.min(b));
        let hi = flat.iter().fold(DVec2::splat(f64::NEG_INFINITY), |a, &b| a.max(b));
        let margin = 30.0;
        let scale = (width - 2.0 * margin) / (hi.x - lo.x).max(1e-9);
        let height = (hi.y - lo.y) * scale + 2.0 * margin;
        View { u, v, origin: DVec2::new(lo.x - margin / scale, hi.y + margin / scale), scale, height }
    }

    fn at(&self, p: DVec3) -> (f64, f64) {
        ((p.dot(self.u) - self.origin.x) * self.scale, (self.origin.y - p.dot(self.v)) * self.scale)
    }
}

fn render(part: &Part, path: Option<&Path>, width: u32) -> String {
    let view = View::new(part, width as f64);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{:.0}" viewBox="0 0 {width} {:.0}" font-family="sans-serif">"#,
        view.height, view.height
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#fbfbfd"/>"##);
    let mut d = String::new();
    for l in &part.boundary.loops {
        for (i, &v) in l.vertices.iter().enumerate() {
            let (x, y) = view.at(part.mesh.positions[v as usize]);
            let _ = write!(d, "{}{x:.1},{y:.1}", if i == 0 { "M" } else { "L" });
        }
        d.push('Z');
    }
    let _ = writeln!(s, r##"<path d="{d}" fill="#d9dde6" fill-rule="evenodd" stroke="#5a6275" stroke-width="1"/>"##);
    if let Some(path) = path {
        draw_passes(&mut s, &view, path);
    }
    for e in &part.boundary.edges {
        let mid = e.vertices[e.vertices.len() / 2];
        let (x, y) = view.at(part.mesh.positions[mid as usize]);
        let (sx, sy) = view.at(e.start);
        let _ = writeln!(s, r##"<circle cx="{sx:.1}" cy="{sy:.1}" r="4" fill="#c0392b"/>"##);
        let _ = writeln!(
            s,
            r##"<text x="{x:.1}" y="{y:.1}" font-size="16" fill="#c0392b" text-anchor="middle" dy="-6">#{}</text>"##,
            e.id
        );
    }
    s.push_str("</svg>\n");
    s
}

fn draw_passes(s: &mut String, view: &View, path: &Path) {
    let count = path.passes.len().max(1);
    for pass in &path.passes {
        let hue = 210.0 - 180.0 * pass.index as f64 / count as f64;
        for seg in &pass.segments {
            let pts: Vec<String> = seg
                .points
                .iter()
                .map(|q| {
                    let (x, y) = view.at(q.p);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            if pts.len() == 1 {
                let _ = writeln!(
                    s,
                    r##"<circle cx="{}" r="5" fill="hsl({hue:.0},70%,40%)"/>"##,
                    pts[0].replace(',', "\" cy=\"")
                );
            } else {
                let _ = writeln!(
                    s,
                    r##"<polyline points="{}" fill="none" stroke="hsl({hue:.0},70%,40%)" stroke-width="1.5"/>"##,
                    pts.join(" ")
                );
            }
        }
    }
}
