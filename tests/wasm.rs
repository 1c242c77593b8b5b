//! The wasm surface in a real browser (`wasm-pack test --headless --chrome`):
//! loading the test surfaces, picking, planning and errors as JS `Error`s
//! with the library's message, KRL export.
#![cfg(target_arch = "wasm32")]

mod common;

use js_sys::{Array, Float32Array, Function, Reflect, Uint32Array};
use mft::wasm::{capabilities, export_krl, Planner};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

const WINGLET: &[u8] = crate::mesh_bytes!("winglet_holes.stl");
const PLATE: &[u8] = crate::mesh_bytes!("plate_holes.stl");

fn get(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &JsValue::from_str(key)).unwrap()
}

/// The message of the JS Error a call threw.
fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    let err: js_sys::Error = v.dyn_into().expect("errors reach JS as Error objects");
    String::from(err.message())
}

#[wasm_bindgen_test]
fn this_build_has_every_kernel() {
    for k in ["load", "raster", "curve", "point", "spiral", "krl"] {
        assert_eq!(get(&capabilities(), k).as_bool(), Some(true), "{k}");
    }
}

#[wasm_bindgen_test]
fn loads_the_winglet_with_its_boundary() {
    let mut p = Planner::new();
    let view = p.load_mesh(WINGLET, "winglet_holes.stl", JsValue::UNDEFINED, None).unwrap();
    assert_eq!(get(&view, "triangles").as_f64(), Some(9211.0));
    let positions: Float32Array = get(&view, "positions").dyn_into().unwrap();
    let normals: Float32Array = get(&view, "normals").dyn_into().unwrap();
    let indices: Uint32Array = get(&view, "indices").dyn_into().unwrap();
    assert_eq!(positions.length(), 3 * 4799, "welded vertices");
    assert_eq!(normals.length(), positions.length());
    assert_eq!(indices.length(), 3 * 9211);
    assert!(indices.to_vec().iter().all(|&i| i < 4799));
    let loops: Array = get(&view, "loops").dyn_into().unwrap();
    let holes = loops.iter().filter(|l| get(l, "kind").as_string().as_deref() == Some("hole")).count();
    assert_eq!(holes, 3);
    let edges: Array = get(&view, "edges").dyn_into().unwrap();
    assert_eq!(edges.length(), 4, "four corners make four edges");
    // Normals are unit length and point to the tool side (+z).
    let n = normals.to_vec();
    for c in n.chunks(3) {
        let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-3, "normal length {len}");
    }
    assert!(n.chunks(3).map(|c| c[2]).sum::<f32>() > 0.0);
    assert_eq!(p.triangles(), 9211);
}

#[wasm_bindgen_test]
fn pick_hits_the_plate_where_the_ray_crosses_z0() {
    let mut p = Planner::new();
    assert!(p.pick(0.0, 0.0, 100.0, 0.0, 0.0, -1.0).is_null(), "no part, no hit");
    let view = p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let bbox: Array = get(&view, "bbox").dyn_into().unwrap();
    let lo: Array = bbox.get(0).dyn_into().unwrap();
    let hi: Array = bbox.get(1).dyn_into().unwrap();
    let (x0, x1) = (lo.get(0).as_f64().unwrap(), hi.get(0).as_f64().unwrap());
    let (y0, y1) = (lo.get(1).as_f64().unwrap(), hi.get(1).as_f64().unwrap());
    // A ray down through a point 3 % in from a corner (the holes are inside).
    let (x, y) = (x0 + 0.03 * (x1 - x0), y0 + 0.03 * (y1 - y0));
    let hit = p.pick(x, y, 100.0, 0.0, 0.0, -1.0);
    let point: Array = get(&hit, "point").dyn_into().unwrap();
    assert!((point.get(0).as_f64().unwrap() - x).abs() < 1e-9);
    assert!((point.get(1).as_f64().unwrap() - y).abs() < 1e-9);
    assert!(point.get(2).as_f64().unwrap().abs() < 1e-9, "the plate is z = 0");
    assert!((get(&hit, "t").as_f64().unwrap() - 100.0).abs() < 1e-9);
    // Pointing away from the plate misses.
    assert!(p.pick(x, y, 100.0, 0.0, 0.0, 1.0).is_null());
}

#[wasm_bindgen_test]
fn a_corrupt_file_throws_the_library_message_naming_it() {
    let mut p = Planner::new();
    let mut bytes = WINGLET[..4000].to_vec();
    bytes[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let msg = message(p.load_mesh(&bytes, "broken.stl", JsValue::UNDEFINED, None).unwrap_err());
    assert!(msg.starts_with("broken.stl: "), "{msg}");
    assert_eq!(p.triangles(), 0, "nothing loaded");
    p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let msg = message(p.load_mesh(b"solid x\nfacet normal 0 0 1\n", "cut.stl", JsValue::UNDEFINED, None).unwrap_err());
    assert!(msg.starts_with("cut.stl: "), "{msg}");
    assert_eq!(p.triangles(), 1911, "a failed load keeps the part loaded before");
}

#[wasm_bindgen_test]
fn planning_needs_a_mesh_and_a_known_kind() {
    let mut p = Planner::new();
    let msg = message(p.plan("raster", js_sys::Object::new().into(), None).unwrap_err());
    assert!(msg.contains("no mesh loaded"), "{msg}");
    p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let msg = message(p.plan("zigzag", js_sys::Object::new().into(), None).unwrap_err());
    assert!(msg.contains("zigzag"), "{msg}");
}

#[wasm_bindgen_test]
fn raster_on_the_plate_reports_progress_and_returns_path_json() {
    let mut p = Planner::new();
    p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let calls = Array::new();
    let progress = Function::new_with_args("f, stage", "this.push([f, stage])");
    let progress: Function = progress.bind0(&calls);
    let params = js_sys::JSON::parse(r#"{"edge":1,"step":50,"first":25}"#).unwrap();
    let json = p.plan("raster", params, Some(progress)).unwrap();
    let path = mft::path::Path::from_json(&json).unwrap();
    assert!(!path.passes.is_empty());
    // Every point of a plane's raster lies on the plane.
    assert!(path.points().all(|q| q.p.z.abs() < 1e-6));
    // At the start, after each regular pass (growing, below 1) and at the
    // end; fills and the closing pass are not told.
    let n = calls.length() as usize;
    assert!(n >= 4 && n <= path.passes.len() + 2, "progress: start, one call a regular pass, end ({n} calls)");
    let fraction = |i: u32| -> f64 { Array::from(&calls.get(i)).get(0).as_f64().unwrap() };
    assert_eq!(fraction(0), 0.0);
    assert!((1..calls.length() - 1).all(|i| fraction(i) > fraction(i - 1) && fraction(i) < 1.0));
    let stage = Array::from(&calls.get(1)).get(1).as_string().unwrap();
    assert_eq!(stage, "pass 1");
    assert_eq!(fraction(calls.length() - 1), 1.0);
}

#[wasm_bindgen_test]
fn export_krl_rejects_bad_path_json() {
    let msg = message(export_krl("{not json", js_sys::Object::new().into()).unwrap_err());
    assert!(msg.starts_with("path JSON:"), "{msg}");
}

#[wasm_bindgen_test]
fn a_big_part_is_drawn_simplified_but_kept_whole() {
    let mut p = Planner::new();
    let view = p.load_mesh(WINGLET, "winglet_holes.stl", JsValue::UNDEFINED, Some(2000)).unwrap();
    let shown = get(&view, "displayTriangles").as_f64().unwrap() as u32;
    assert!(shown > 500 && shown < 4000, "{shown} triangles drawn for a cap of 2000");
    assert_eq!(get(&view, "triangles").as_f64(), Some(9211.0), "the part itself is whole");
    assert_eq!(p.triangles(), 9211);
    let positions = get(&view, "positions").dyn_into::<Float32Array>().unwrap().to_vec();
    let indices = get(&view, "indices").dyn_into::<Uint32Array>().unwrap().to_vec();
    assert_eq!(indices.len() as u32, 3 * shown);
    assert!(indices.iter().all(|&i| (i as usize) < positions.len() / 3));
    // Cluster means stay inside the part's bounding box.
    let bbox: Array = get(&view, "bbox").dyn_into().unwrap();
    let lo: Array = bbox.get(0).dyn_into().unwrap();
    let hi: Array = bbox.get(1).dyn_into().unwrap();
    for c in positions.chunks(3) {
        for k in 0..3 {
            let (l, h) = (lo.get(k).as_f64().unwrap(), hi.get(k).as_f64().unwrap());
            assert!(c[k as usize] as f64 >= l - 1e-3 && c[k as usize] as f64 <= h + 1e-3);
        }
    }
    // Under the cap the mesh is drawn as is.
    let full = p.load_mesh(WINGLET, "winglet_holes.stl", JsValue::UNDEFINED, None).unwrap();
    assert_eq!(get(&full, "displayTriangles").as_f64(), Some(9211.0));
}

/// The constant coordinate (axis, value) of a straight plate edge in the view.
fn straight_edge(view: &JsValue, id: u32) -> (usize, f64) {
    let edges: Array = get(view, "edges").dyn_into().unwrap();
    let e = edges.get(id - 1);
    let pts = get(&e, "points").dyn_into::<Float32Array>().unwrap().to_vec();
    let axis =
        (0..2).find(|&k| pts.chunks(3).all(|c| (c[k] - pts[k]).abs() < 1e-3)).expect("a straight edge along x or y");
    (axis, pts[axis] as f64)
}

#[wasm_bindgen_test]
fn point_by_two_distances_on_the_plate_is_d1_d2_from_the_edges() {
    let mut p = Planner::new();
    let view = p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let (axis_a, at_a) = straight_edge(&view, 1);
    // The neighbouring edge runs along the other axis.
    let (axis_b, at_b) = straight_edge(&view, 2);
    assert_ne!(axis_a, axis_b);
    let params = js_sys::JSON::parse(r#"{"edge_a":1,"d1":120,"edge_b":2,"d2":90}"#).unwrap();
    let path = mft::path::Path::from_json(&p.plan("point", params, None).unwrap()).unwrap();
    let q = path.points().next().unwrap().p.to_array();
    assert!(((q[axis_a] - at_a).abs() - 120.0).abs() < 1e-6, "{q:?}");
    assert!(((q[axis_b] - at_b).abs() - 90.0).abs() < 1e-6, "{q:?}");
    assert!(q[2].abs() < 1e-9);
}

#[wasm_bindgen_test]
fn planner_messages_name_the_bad_parameter() {
    let mut p = Planner::new();
    p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let params = js_sys::JSON::parse(r#"{"edge":9,"step":50}"#).unwrap();
    let msg = message(p.plan("raster", params, None).unwrap_err());
    assert!(msg.contains("edge"), "{msg}");
    let params = js_sys::JSON::parse(r#"{"edge":1}"#).unwrap();
    let msg = message(p.plan("raster", params, None).unwrap_err());
    assert!(msg.starts_with("raster parameters:") && msg.contains("step"), "{msg}");
}

#[wasm_bindgen_test]
fn krl_of_a_plate_raster_is_a_timed_kuka_program() {
    let mut p = Planner::new();
    p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    let params = js_sys::JSON::parse(r#"{"edge":1,"step":100}"#).unwrap();
    let json = p.plan("raster", params, None).unwrap();
    let req = js_sys::JSON::parse(r#"{"krl":{"name":"PLATE"},"motion":{"speed":200}}"#).unwrap();
    let k = p.export_krl(&json, req).unwrap();
    let src = get(&k, "src").as_string().unwrap();
    assert!(src.starts_with("&ACCESS RVP\r\n"), "{}", &src[..40.min(src.len())]);
    assert!(src.contains("DEF PLATE( )"));
    assert!(src.contains("$VEL.CP = 0.2000"), "speed 200 mm/s is 0.2 m/s");
    assert!(get(&k, "dat").as_string().unwrap().contains("DEFDAT PLATE"));
    let linked = mft::path::Path::from_json(&get(&k, "pathJson").as_string().unwrap()).unwrap();
    let poses = linked.toolpath.expect("a timed toolpath").poses;
    assert_eq!(poses.len() as f64, get(&k, "poses").as_f64().unwrap());
    assert!(poses.windows(2).all(|w| w[1].t >= w[0].t), "time never runs backwards");
    let cycle = get(&k, "cycleTime").as_f64().unwrap();
    assert!(cycle > 0.0 && cycle >= poses.last().unwrap().t - poses[0].t - 1e-9, "cycle time {cycle} s");
    // A bad option names itself.
    let bad = js_sys::JSON::parse(r#"{"motion":{"sped":1}}"#).unwrap();
    let msg = message(p.export_krl(&json, bad).unwrap_err());
    assert!(msg.starts_with("KRL parameters:") && msg.contains("sped"), "{msg}");
}

#[wasm_bindgen_test]
fn defaults_are_plain_objects_the_kernels_take() {
    let d = mft::wasm::defaults().unwrap();
    let raster = get(&d, "raster");
    assert_eq!(get(&raster, "step").as_f64(), Some(29.4));
    assert_eq!(get(&raster, "max_gap").as_f64(), Some(5.0));
    assert!(get(&raster, "edge").is_undefined(), "an edge has no default");
    let program = get(&d, "program");
    assert_eq!(get(&get(&program, "motion"), "standoff").as_f64(), Some(35.0));
    assert_eq!(get(&get(&program, "cell"), "robot").as_string().as_deref(), Some("KR16 L6-2"));
    // The raster defaults plus an edge plan; the program defaults make the
    // same program as no parameters at all.
    let mut p = Planner::new();
    p.load_mesh(PLATE, "plate_holes.stl", JsValue::UNDEFINED, None).unwrap();
    Reflect::set(&raster, &JsValue::from_str("edge"), &JsValue::from_f64(1.0)).unwrap();
    Reflect::set(&raster, &JsValue::from_str("step"), &JsValue::from_f64(100.0)).unwrap();
    let json = p.plan("raster", raster, None).unwrap();
    let with = p.export_krl(&json, program).unwrap();
    let without = p.export_krl(&json, JsValue::UNDEFINED).unwrap();
    assert_eq!(get(&with, "src").as_string(), get(&without, "src").as_string());
}
