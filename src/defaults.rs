//! Every default of the requests in one value, so a front end (the page)
//! can take its initial field values from the library instead of copying
//! numbers. The defaults themselves live beside their structs.

use serde::Serialize;

use crate::mesh::LoadOptions;
use crate::plan::{Centre, CurveParams, PointParams, RasterParams, SpiralParams, DEFAULT_STEP};
use crate::robot::ProgramRequest;

/// The defaults of every request.
///
/// Each planner's entry is its parameter struct (as in
/// [`PlanRequest`](crate::plan::PlanRequest)) without the fields a request
/// must give (edges, distances, the centre), with [`DEFAULT_STEP`] offered
/// for a raster's step and a spiral's pitch:
///
/// ```
/// let d = serde_json::to_value(mft::defaults::Defaults::default()).unwrap();
/// assert_eq!(d["raster"]["step"], 29.4);
/// assert_eq!(d["raster"]["max_gap"], 5.0);
/// assert!(d["raster"].get("edge").is_none());
/// assert_eq!(d["program"]["motion"]["standoff"], 35.0);
/// assert_eq!(d["program"]["cell"]["robot"], "KR16 L6-2");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Defaults {
    /// How a mesh is read and repaired.
    pub load: LoadOptions,
    pub raster: serde_json::Value,
    pub curve: serde_json::Value,
    pub point: serde_json::Value,
    pub spiral: serde_json::Value,
    /// The robot program request with nothing given (the built-in cell).
    pub program: ProgramRequest,
}

impl Default for Defaults {
    fn default() -> Defaults {
        let point = PointParams { edge_a: 0, d1: 0.0, edge_b: 0, d2: 0.0 };
        Defaults {
            load: LoadOptions::default(),
            raster: without(RasterParams::new(0, DEFAULT_STEP), &["edge"]),
            curve: without(CurveParams::new(0, 0.0), &["edge", "distance"]),
            point: without(point, &["edge_a", "d1", "edge_b", "d2"]),
            spiral: without(SpiralParams::new(Centre::Hole(0), DEFAULT_STEP), &["centre"]),
            program: ProgramRequest::default(),
        }
    }
}

/// `params` as a JSON object without the fields named in `required`.
fn without(params: impl Serialize, required: &[&str]) -> serde_json::Value {
    let mut v = serde_json::to_value(params).expect("parameter structs serialise");
    if let Some(fields) = v.as_object_mut() {
        for name in required {
            fields.remove(*name);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::PlanRequest;
    use serde_json::json;

    /// The request of `kind` made of its defaults and `given`.
    fn with_defaults(kind: &str, given: serde_json::Value) -> PlanRequest {
        let d = serde_json::to_value(Defaults::default()).unwrap();
        let mut fields = d[kind].as_object().unwrap().clone();
        let serde_json::Value::Object(given) = given else { panic!("given fields are an object") };
        fields.extend(given);
        fields.insert("kind".into(), kind.into());
        serde_json::from_value(fields.into()).unwrap()
    }

    fn request(v: serde_json::Value) -> PlanRequest {
        serde_json::from_value(v).unwrap()
    }

    #[test]
    fn the_planners_defaults_are_those_a_request_takes_when_left_out() {
        let raster = with_defaults("raster", json!({"edge": 2}));
        assert_eq!(raster, request(json!({"kind": "raster", "edge": 2, "step": DEFAULT_STEP})));
        let curve = with_defaults("curve", json!({"edge": 2, "distance": 40}));
        assert_eq!(curve, request(json!({"kind": "curve", "edge": 2, "distance": 40})));
        let point = with_defaults("point", json!({"edge_a": 1, "d1": 5, "edge_b": 2, "d2": 6}));
        assert_eq!(point, request(json!({"kind": "point", "edge_a": 1, "d1": 5, "edge_b": 2, "d2": 6})));
        let spiral = with_defaults("spiral", json!({"centre": {"hole": 1}}));
        assert_eq!(spiral, request(json!({"kind": "spiral", "centre": {"hole": 1}, "pitch": DEFAULT_STEP})));
    }

    #[test]
    fn the_rest_are_the_structs_defaults() {
        let d = Defaults::default();
        assert_eq!(d.program, ProgramRequest::default());
        assert_eq!(d.load, LoadOptions::default());
        assert_eq!(d.point, json!({}));
        let v = serde_json::to_value(&d).unwrap();
        let program: ProgramRequest = serde_json::from_value(v["program"].clone()).unwrap();
        assert_eq!(program, d.program, "the program defaults read back as a request");
    }
}
