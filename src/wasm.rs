//! The WebAssembly surface of the library for the browser page (wasm-bindgen).
//! Thin like the CLI: it loads a part, hands the page's parameters to the same
//! serde parameter structs and planners, and returns the path JSON and KRL.
//! Library errors become JS `Error` objects carrying the library's message.

// wasm-bindgen hands JS values (JsValue, Function) to exports by value.
#![allow(clippy::needless_pass_by_value)]

use crate::mesh::query::{display_mesh, MeshBvh};
use crate::mesh::{load_bytes, LoadOptions, Part};
use crate::path::Path;
use crate::robot::{program, ProgramRequest};
use js_sys::{Array, Float32Array, Function, Object, Reflect, Uint32Array};
use wasm_bindgen::prelude::*;

/// Sets up readable panic messages in the browser console.
#[wasm_bindgen(start)]
pub fn start() {
    #[cfg(feature = "console_error_panic_hook")]
    console_error_panic_hook::set_once();
}

/// The crate version, e.g. "0.1.0".
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Which kernels this build has: `{ load, raster, curve, point, spiral, krl }`,
/// each `true` or `false`. The page greys out nothing; calling a missing one
/// throws "... is not available in this build".
#[wasm_bindgen]
pub fn capabilities() -> JsValue {
    let o = Object::new();
    for (name, present) in kernels::PRESENT {
        set(&o, name, &JsValue::from_bool(*present));
    }
    o.into()
}

/// The defaults of every request, for the page's initial field values:
/// `{ load, raster, curve, point, spiral, program: { motion, config, krl,
/// cell } }` (`mft::defaults::Defaults`). Each planner's entry is its
/// parameters without the fields a request must give; `program` can be
/// passed to `exportKrl` as it is.
#[wasm_bindgen]
pub fn defaults() -> Result<JsValue, JsError> {
    use serde::Serialize;
    crate::defaults::Defaults::default()
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&format!("defaults: {e}")))
}

/// The KUKA program of a path given as its JSON text, as `mft krl` writes
/// it: `{ name, src, dat, files: [{name, text}], csv, pathJson, cycleTime,
/// status, poses, warnings }`. `params` is the library's
/// `mft::robot::ProgramRequest` `{ motion, config, krl, cell }` (each
/// optional; missing fields take the defaults the CLI has too).
/// Links are planned without the mesh (`mft krl` without `--mesh`);
/// `Planner.exportKrl` uses the loaded part.
#[wasm_bindgen(js_name = exportKrl)]
pub fn export_krl(path_json: &str, params: JsValue) -> Result<JsValue, JsError> {
    krl_view(path_json, params, None)
}

fn krl_view(path_json: &str, params: JsValue, mesh: Option<&crate::mesh::Mesh>) -> Result<JsValue, JsError> {
    let path = Path::from_json(path_json).map_err(|e| JsError::new(&format!("path JSON: {e}")))?;
    let request: ProgramRequest = if params.is_undefined() || params.is_null() {
        ProgramRequest::default()
    } else {
        // Through serde_json, as the CLI reads it: serde_wasm_bindgen looks
        // up a struct's own fields only, so it would let unknown ones pass.
        let params: serde_json::Value =
            serde_wasm_bindgen::from_value(params).map_err(|e| JsError::new(&format!("KRL parameters: {e}")))?;
        serde_json::from_value(params).map_err(|e| JsError::new(&format!("KRL parameters: {e}")))?
    };
    let p = program(&path, mesh, &request).map_err(|e| JsError::new(&e.to_string()))?;
    let o = Object::new();
    set(&o, "name", &JsValue::from_str(&p.name));
    let find = |ext: &str| p.files.iter().find(|f| f.name == format!("{}.{ext}", p.name)).map(|f| f.text.as_str());
    set(&o, "src", &JsValue::from_str(find("src").unwrap_or_default()));
    set(&o, "dat", &JsValue::from_str(find("dat").unwrap_or_default()));
    let files: Array = p
        .files
        .iter()
        .map(|file| {
            let f = Object::new();
            set(&f, "name", &JsValue::from_str(&file.name));
            set(&f, "text", &JsValue::from_str(&file.text));
            JsValue::from(f)
        })
        .collect();
    set(&o, "files", &files);
    set(&o, "csv", &JsValue::from_str(&p.csv));
    set(&o, "pathJson", &JsValue::from_str(&p.linked.to_json()));
    set(&o, "cycleTime", &JsValue::from_f64(p.solved.cycle_time));
    set(&o, "status", &JsValue::from_f64(f64::from(p.solved.status)));
    set(&o, "poses", &JsValue::from_f64(p.solved.poses.len() as f64));
    let warnings: Vec<String> = p.warnings.iter().map(ToString::to_string).collect();
    set(&o, "warnings", &strings(&warnings));
    Ok(o.into())
}

/// A loaded part, planned on by `plan`.
#[wasm_bindgen]
#[derive(Default)]
pub struct Planner {
    part: Option<Part>,
    /// The tree of `part`'s triangles, built once at load for `pick`.
    faces: Option<MeshBvh>,
}

#[wasm_bindgen]
impl Planner {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Planner {
        Planner::default()
    }

    /// Imports and repairs a mesh file (STL, PLY or OBJ; `name` gives the
    /// format by its extension and names the file in messages). `options`
    /// is `mft::mesh::LoadOptions` as a JS object (`units`, `weld_tolerance`,
    /// `component`, `tool_side`, ...; missing fields take the defaults, as
    /// in the CLI). `display_triangles` caps the triangles of the drawn
    /// buffers (default 12,000; a bigger part is drawn simplified). Returns the
    /// view of the part: `{ name, triangles, area, bbox, positions:
    /// Float32Array, normals: Float32Array, indices: Uint32Array, loops:
    /// [{kind, points}], edges: [{id, length, points}], repairs, warnings }`.
    #[wasm_bindgen(js_name = loadMesh)]
    /// A failed load keeps the part loaded before.
    pub fn load_mesh(
        &mut self,
        bytes: &[u8],
        name: &str,
        options: JsValue,
        display_triangles: Option<u32>,
    ) -> Result<JsValue, JsError> {
        let options: LoadOptions = if options.is_undefined() || options.is_null() {
            LoadOptions::default()
        } else {
            serde_wasm_bindgen::from_value(options).map_err(|e| JsError::new(&format!("load options: {e}")))?
        };
        let part = load_bytes(bytes, name, &options).map_err(|e| JsError::new(&e.to_string()))?;
        let view = part_view(&part, display_triangles.map_or(DISPLAY_TRIANGLES, |n| n as usize));
        self.faces = Some(MeshBvh::new(&part.mesh));
        self.part = Some(part);
        Ok(view)
    }

    /// Plans a path of `kind` ("raster", "curve", "point", "spiral") with
    /// the planner's parameter struct given as a JS object (the
    /// `mft::plan::PlanRequest` of that kind, without its `kind` field).
    /// `progress`, if given, is called as `progress(fraction, stage)`.
    /// Returns the path JSON text (`mft-path` version 1).
    pub fn plan(&mut self, kind: &str, params: JsValue, progress: Option<Function>) -> Result<String, JsError> {
        let part = self.part.as_ref().ok_or_else(|| JsError::new("no mesh loaded: load a mesh before planning"))?;
        let params: serde_json::Value =
            serde_wasm_bindgen::from_value(params).map_err(|e| JsError::new(&format!("{kind} parameters: {e}")))?;
        let request = kernels::plan_request(kind, params).map_err(|e| JsError::new(&e))?;
        let mut report = |fraction: f64, stage: &str| {
            if let Some(f) = &progress {
                let _ = f.call2(&JsValue::NULL, &JsValue::from_f64(fraction), &JsValue::from_str(stage));
            }
        };
        let path = crate::plan::plan(part, &request, &mut report).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(path.to_json())
    }

    /// Like the free `exportKrl`, with links checked against the loaded part
    /// (`mft krl --mesh`), when the path was planned on a part of its size.
    #[wasm_bindgen(js_name = exportKrl)]
    pub fn export_krl(&self, path_json: &str, params: JsValue) -> Result<JsValue, JsError> {
        let triangles = Path::from_json(path_json).map(|p| p.mesh.triangles).ok();
        let mesh = self.part.as_ref().map(|p| &p.mesh).filter(|m| Some(m.face_count()) == triangles);
        krl_view(path_json, params, mesh)
    }

    /// The triangle hit first by the ray `origin + t * direction` (t ≥ 0):
    /// `{ face, point: [x, y, z], normal: [nx, ny, nz], t }`, or `null`.
    pub fn pick(&self, ox: f64, oy: f64, oz: f64, dx: f64, dy: f64, dz: f64) -> JsValue {
        let (Some(part), Some(faces)) = (&self.part, &self.faces) else { return JsValue::NULL };
        let origin = glam::DVec3::new(ox, oy, oz);
        let dir = glam::DVec3::new(dx, dy, dz);
        match faces.cast_ray(&part.mesh, origin, dir) {
            Some(hit) => {
                let o = Object::new();
                set(&o, "face", &JsValue::from_f64(hit.face as f64));
                set(&o, "t", &JsValue::from_f64(hit.t));
                set(&o, "point", &triple(hit.point));
                set(&o, "normal", &triple(part.mesh.normals[hit.face]));
                o.into()
            }
            None => JsValue::NULL,
        }
    }

    /// Triangles of the loaded part (0 if none).
    #[wasm_bindgen(getter)]
    pub fn triangles(&self) -> usize {
        self.part.as_ref().map_or(0, |p| p.mesh.face_count())
    }
}

fn set(o: &Object, key: &str, value: &JsValue) {
    let _ = Reflect::set(o, &JsValue::from_str(key), value);
}

fn triple(v: glam::DVec3) -> JsValue {
    Array::of3(&v.x.into(), &v.y.into(), &v.z.into()).into()
}

fn strings(items: &[String]) -> JsValue {
    items.iter().map(|s| JsValue::from_str(s)).collect::<Array>().into()
}

fn points_f32(mesh: &crate::mesh::Mesh, vertices: impl Iterator<Item = u32>) -> Float32Array {
    let flat: Vec<f32> = vertices
        .flat_map(|v| {
            let p = mesh.positions[v as usize];
            [p.x as f32, p.y as f32, p.z as f32]
        })
        .collect();
    Float32Array::from(&flat[..])
}

/// Largest triangle count drawn as is by default; bigger parts are drawn
/// from a vertex-clustered copy (picking and planning use the full mesh).
const DISPLAY_TRIANGLES: usize = 12_000;

/// The part as GPU-ready buffers (f32) plus its boundary and reports.
fn part_view(part: &Part, display_triangles: usize) -> JsValue {
    let mesh = &part.mesh;
    let o = Object::new();
    set(&o, "name", &JsValue::from_str(&part.name));
    set(&o, "triangles", &JsValue::from_f64(mesh.face_count() as f64));
    set(&o, "area", &JsValue::from_f64(mesh.area()));
    let (lo, hi) = mesh.bounding_box();
    set(&o, "bbox", &Array::of2(&triple(lo), &triple(hi)));
    let shown = display_mesh(mesh, display_triangles);
    set(&o, "displayTriangles", &JsValue::from_f64(shown.triangle_count() as f64));
    set(&o, "positions", &Float32Array::from(&shown.positions[..]));
    set(&o, "normals", &Float32Array::from(&shown.normals[..]));
    set(&o, "indices", &Uint32Array::from(&shown.indices[..]));
    let loops: Array = part
        .boundary
        .loops
        .iter()
        .map(|l| {
            let lo = Object::new();
            let kind = if l.kind == crate::mesh::boundary::LoopKind::Outer { "outer" } else { "hole" };
            set(&lo, "kind", &JsValue::from_str(kind));
            set(&lo, "length", &JsValue::from_f64(l.length));
            let closed = l.vertices.iter().copied().chain(l.vertices.first().copied());
            set(&lo, "points", &points_f32(mesh, closed));
            JsValue::from(lo)
        })
        .collect();
    set(&o, "loops", &loops);
    let edges: Array = part
        .boundary
        .edges
        .iter()
        .map(|e| {
            let eo = Object::new();
            set(&eo, "id", &JsValue::from_f64(e.id as f64));
            set(&eo, "length", &JsValue::from_f64(e.length));
            set(&eo, "points", &points_f32(mesh, e.vertices.iter().copied()));
            JsValue::from(eo)
        })
        .collect();
    set(&o, "edges", &edges);
    set(&o, "repairs", &strings(&part.repairs));
    set(&o, "warnings", &strings(&part.warnings));
    o.into()
}

/// Which library kernels this surface has, and the page's planning request
/// read into the library's `PlanRequest`. (While a kernel was missing from
/// the library, its entry in `PRESENT` was false and calling it threw
/// "... is not available in this build".)
mod kernels {
    use crate::path::PathKind;
    use crate::plan::PlanRequest;

    /// Kernel names and whether this build has them (for `capabilities()`).
    pub const PRESENT: &[(&str, bool)] =
        &[("load", true), ("raster", true), ("curve", true), ("point", true), ("spiral", true), ("krl", true)];

    /// The request of the page's `kind` and parameters (a JSON object).
    pub fn plan_request(kind: &str, params: serde_json::Value) -> Result<PlanRequest, String> {
        let kind: PathKind = serde_json::from_value(kind.into()).map_err(|e| format!("path kind: {e}"))?;
        let serde_json::Value::Object(mut fields) = params else {
            return Err(format!("{} parameters: expected an object", kind.name()));
        };
        fields.insert("kind".into(), kind.name().into());
        serde_json::from_value(fields.into()).map_err(|e| format!("{} parameters: {e}", kind.name()))
    }
}
