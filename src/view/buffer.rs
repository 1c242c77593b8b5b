//! The GPU buffers of the views: flat `f32`, `f64` and `u32` arrays. Natively they
//! serialise as sequences of numbers; through the wasm surface they become
//! a JS `Float32Array`, `Float64Array` and `Uint32Array` (one copy out of wasm memory, then
//! transferred between workers, never copied again).

use serde::{Serialize, Serializer};

/// A flat `f32` buffer (x, y, z a point, for example). In TypeScript a
/// `Float32Array`.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify), tsify(type = "Float32Array"))]
pub struct F32Buffer(pub Vec<f32>);

/// A flat `f64` buffer (joint angles, times: values a page must read back
/// exactly). In TypeScript a `Float64Array`.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify), tsify(type = "Float64Array"))]
pub struct F64Buffer(pub Vec<f64>);

/// A flat `u32` buffer (triangle corners, face numbers). In TypeScript a
/// `Uint32Array`.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify), tsify(type = "Uint32Array"))]
pub struct U32Buffer(pub Vec<u32>);

impl F32Buffer {
    /// x, y, z of each point, narrowed to `f32`.
    pub fn of_points(points: impl IntoIterator<Item = glam::DVec3>) -> F32Buffer {
        F32Buffer(points.into_iter().flat_map(|p| p.as_vec3().to_array()).collect())
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Serialize for F32Buffer {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Serialize for F64Buffer {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Serialize for U32Buffer {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

// In wasm the typed array is made here and handed to serde_wasm_bindgen's
// serializer as it is (`preserve`): the view must be serialised by it
// (as the wasm surface does), not by serde_json.
#[cfg(target_arch = "wasm32")]
impl Serialize for F32Buffer {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serde_wasm_bindgen::preserve::serialize(&js_sys::Float32Array::from(&self.0[..]), s)
    }
}

#[cfg(target_arch = "wasm32")]
impl Serialize for F64Buffer {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serde_wasm_bindgen::preserve::serialize(&js_sys::Float64Array::from(&self.0[..]), s)
    }
}

#[cfg(target_arch = "wasm32")]
impl Serialize for U32Buffer {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serde_wasm_bindgen::preserve::serialize(&js_sys::Uint32Array::from(&self.0[..]), s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn buffers_serialise_natively_as_numbers_and_points_are_flattened() {
        let b = F32Buffer::of_points([DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.5, -1.0, 1e9)]);
        assert_eq!(b.0, [1.0, 2.0, 3.0, 0.5, -1.0, 1e9]);
        assert_eq!(serde_json::to_string(&b).unwrap(), "[1.0,2.0,3.0,0.5,-1.0,1000000000.0]");
        assert_eq!(serde_json::to_string(&U32Buffer(vec![4, 7])).unwrap(), "[4,7]");
    }
}
