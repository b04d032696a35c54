//! Spline Lab bindings (report 5.4.5, the "Spline Test" app): way points in, curves, wheel nodes and
//! wheel speeds out as JSON. All maths is `navigation::WheelSplines`; this only converts.

use nalgebra::Vector2;
use serde::Serialize;
use wasm_bindgen::prelude::*;

use emss_engine::navigation::{NavKernel, NavigationSettings, WheelSplines};
use emss_engine::spline::{Kernel, Spline1D};

/// Points per curve segment in `curve`, and arc length between samples of `left`/`right`.
const CURVE_SAMPLES_PER_SEGMENT: u32 = 32;
const WHEEL_CURVE_STEP_MM: f64 = 10.0;

#[wasm_bindgen]
pub struct SplineLab {
    xs_mm: Vec<f64>,
    ys_mm: Vec<f64>,
    kernel: String,
    settings: NavigationSettings,
}

#[derive(Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[cfg_attr(test, ts(rename = "SplineLabResult"))]
pub(crate) struct LabResult {
    curve: Vec<[f64; 2]>,
    left: Vec<[f64; 2]>,
    right: Vec<[f64; 2]>,
    left_nodes: Vec<[f64; 2]>,
    right_nodes: Vec<[f64; 2]>,
    /// [left_mm_s, right_mm_s] per tick.
    speeds: Vec<[f64; 2]>,
    path_length_mm: f64,
    max_wheel_speed_mm_s: f64,
    ticks: usize,
    interval_ms: f64,
    start_heading_deg: f64,
}

fn pairs(points: &[Vector2<f64>]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.x, p.y]).collect()
}

#[wasm_bindgen]
impl SplineLab {
    #[wasm_bindgen(constructor)]
    pub fn new() -> SplineLab {
        SplineLab { xs_mm: Vec::new(), ys_mm: Vec::new(), kernel: "natural".into(), settings: NavigationSettings::default() }
    }

    /// Way points in mm (floor frame). Checked by `compute`.
    pub fn set_points(&mut self, xs_mm: Vec<f64>, ys_mm: Vec<f64>) {
        self.xs_mm = xs_mm;
        self.ys_mm = ys_mm;
    }

    /// "natural" | "clamped" | "catmull-rom"; an unknown name makes `compute` fail with its name.
    pub fn set_kernel(&mut self, name: &str) {
        self.kernel = name.to_string();
    }

    /// Checked by `compute`, which names any value out of range.
    pub fn set_params(&mut self, target_speed_mm_s: f64, interval_ms: f64, wheel_offset_mm: f64) {
        self.settings.target_speed_mm_s = target_speed_mm_s;
        self.settings.interval_ms = interval_ms;
        self.settings.wheel_offset_mm = wheel_offset_mm;
    }

    pub fn set_chord_length(&mut self, on: bool) {
        self.settings.chord_length = on;
    }

    /// JSON `{ curve, left, right, left_nodes, right_nodes, speeds, path_length_mm,
    /// max_wheel_speed_mm_s, ticks, interval_ms, start_heading_deg }`; points as [x_mm, y_mm].
    pub fn compute(&self) -> Result<String, JsError> {
        self.compute_json().map_err(|e| JsError::new(&e))
    }
}

impl Default for SplineLab {
    fn default() -> Self {
        SplineLab::new()
    }
}

impl SplineLab {
    /// The JS-free part of `compute`, so native tests can run it.
    fn compute_json(&self) -> Result<String, String> {
        if self.xs_mm.len() != self.ys_mm.len() {
            return Err(format!(
                "set_points got {} x values and {} y values; they must be the same length",
                self.xs_mm.len(),
                self.ys_mm.len()
            ));
        }
        let kernel = NavKernel::from_name(&self.kernel).map_err(|e| e.to_string())?;
        let points: Vec<Vector2<f64>> = self.xs_mm.iter().zip(&self.ys_mm).map(|(&x, &y)| Vector2::new(x, y)).collect();
        let ws = WheelSplines::build(&points, NavigationSettings { kernel, ..self.settings }).map_err(|e| e.to_string())?;
        let result = LabResult {
            curve: pairs(&ws.curve_samples(CURVE_SAMPLES_PER_SEGMENT)),
            left: pairs(&ws.left_curve_samples(WHEEL_CURVE_STEP_MM)),
            right: pairs(&ws.right_curve_samples(WHEEL_CURVE_STEP_MM)),
            left_nodes: pairs(&ws.left_nodes()),
            right_nodes: pairs(&ws.right_nodes()),
            speeds: ws.speeds().iter().map(|s| [s.left_mm_s, s.right_mm_s]).collect(),
            path_length_mm: ws.path_length_mm(),
            max_wheel_speed_mm_s: ws.max_wheel_speed_mm_s(),
            ticks: ws.tick_count(),
            interval_ms: self.settings.interval_ms,
            start_heading_deg: ws.start_heading_deg(),
        };
        serde_json::to_string(&result).map_err(|e| format!("could not encode the result: {e}"))
    }
}

/// Samples a 1-D spline through `values` (nodes at 0, 1, 2, …): `samples_per_segment` values per
/// segment at t = k/samples_per_segment, then the last node. "clamped" uses zero end slopes.
#[wasm_bindgen]
pub fn spline_sample(values: Vec<f64>, kernel: &str, samples_per_segment: u32) -> Result<Vec<f64>, JsError> {
    spline_sample_native(&values, kernel, samples_per_segment).map_err(|e| JsError::new(&e))
}

fn spline_sample_native(values: &[f64], kernel: &str, samples_per_segment: u32) -> Result<Vec<f64>, String> {
    let kernel: Kernel = Kernel::from_name(kernel).map_err(|e| e.to_string())?;
    let s = Spline1D::from_values(kernel, values).map_err(|e| e.to_string())?;
    s.sample(samples_per_segment).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_json_has_the_contract_shape() {
        let mut lab = SplineLab::new();
        lab.set_points(vec![0.0, 500.0, 1000.0], vec![0.0, 0.0, 0.0]);
        lab.set_params(200.0, 100.0, 129.0);
        lab.set_kernel("catmull-rom");
        let v: serde_json::Value = serde_json::from_str(&lab.compute_json().unwrap()).unwrap();
        for key in ["curve", "left", "right", "left_nodes", "right_nodes", "speeds"] {
            assert!(v[key].as_array().is_some_and(|a| !a.is_empty()), "{key}");
        }
        assert_eq!(v["ticks"], 50);
        assert_eq!(v["speeds"].as_array().unwrap().len(), 50);
        assert_eq!(v["left_nodes"].as_array().unwrap().len(), 51);
        assert!((v["path_length_mm"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
        assert!((v["speeds"][7][0].as_f64().unwrap() - 200.0).abs() < 1e-9);
        assert!((v["left"][0][1].as_f64().unwrap() + 129.0).abs() < 1e-9, "left of heading 0 is −y");
    }

    #[test]
    fn lab_errors_name_the_problem() {
        let mut lab = SplineLab::new();
        lab.set_points(vec![0.0, 1.0], vec![0.0]);
        assert!(lab.compute_json().unwrap_err().contains("2 x values and 1 y values"));
        lab.set_points(vec![0.0], vec![0.0]);
        assert!(lab.compute_json().unwrap_err().contains("at least 2"));
        lab.set_points(vec![0.0, 100.0], vec![0.0, 0.0]);
        lab.set_kernel("bezier");
        assert!(lab.compute_json().unwrap_err().contains("bezier"));
        lab.set_kernel("natural");
        lab.set_params(900.0, 100.0, 129.0);
        assert!(lab.compute_json().unwrap_err().contains("target_speed_mm_s"));
    }

    #[test]
    fn sample_matches_the_golden_values() {
        let s = spline_sample_native(&[0.0, 1.0, 0.0, 1.0], "natural", 2).unwrap();
        let want = [0.0, 0.75, 1.0, 0.5, 0.0, 0.25, 1.0];
        assert_eq!(s.len(), want.len());
        for (a, b) in s.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{s:?}");
        }
        assert!(spline_sample_native(&[1.0], "natural", 4).is_err());
        assert!(spline_sample_native(&[1.0, f64::NAN], "natural", 4).is_err());
    }
}
