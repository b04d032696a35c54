//! WASM binding of the emulated Create (runs in the interface's Web Worker). Bytes in and out as
//! `Uint8Array`; state as JSON strings.

use wasm_bindgen::prelude::*;

use emss_emulator::{EmulatedCreate, EmulatorConfig};
use emss_engine::geometry::Pose;
use emss_emulator::physical::PhysicalMap;

#[wasm_bindgen]
pub struct Emulator {
    inner: EmulatedCreate,
}

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn to_json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

#[wasm_bindgen]
impl Emulator {
    /// A robot at (x_mm, y_mm, heading_deg) on a map given as raw RGBA (alpha 255 = wall), in Off mode.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::too_many_arguments)] // the contract's flat signature, convenient from JS
    pub fn new(
        rgba: &[u8],
        width_px: u32,
        height_px: u32,
        mm_per_px: f64,
        x_mm: f64,
        y_mm: f64,
        heading_deg: f64,
        seed: u32,
        noise: bool,
    ) -> Result<Emulator, JsError> {
        let map = PhysicalMap::from_rgba(width_px, height_px, rgba, mm_per_px).map_err(js_err)?;
        let config = EmulatorConfig {
            start: Pose { x_mm, y_mm, heading_deg },
            seed: u64::from(seed),
            noise,
            ..EmulatorConfig::default()
        };
        Ok(Emulator { inner: EmulatedCreate::new(map, config).map_err(js_err)? })
    }

    /// OI command bytes from the client.
    pub fn write(&mut self, bytes: &[u8]) {
        self.inner.write(bytes);
    }

    /// Let `dt_ms` of simulated time pass; the bytes the robot sent meanwhile.
    pub fn advance(&mut self, dt_ms: f64) -> Vec<u8> {
        self.inner.advance(dt_ms)
    }

    /// `{"x_mm":…,"y_mm":…,"heading_deg":…}` — the ground truth, not what odometry says.
    pub fn true_pose(&self) -> String {
        to_json(&self.inner.true_pose())
    }

    /// Everything readable (`EmulatorState`): mode, pose, wheels, bumps, cliffs, drops, IR, battery,
    /// charging, LEDs, songs, stream, counters.
    pub fn state_json(&self) -> String {
        to_json(&self.inner.state())
    }

}

#[cfg(test)]
mod tests {
    // Only success paths: JsError needs a JS host.
    use super::*;
    use emss_emulator::physical::test_room_rgba;

    #[test]
    fn binding_round_trip_natively() {
        let (w, h, rgba) = test_room_rgba();
        let mut e = Emulator::new(&rgba, w, h, 20.0, 1000.0, 1500.0, 0.0, 1, false).unwrap();
        e.write(&[128, 131, 137, 0, 200, 0x80, 0x00, 142, 35]);
        assert_eq!(e.advance(0.0), vec![2]);
        for _ in 0..66 {
            e.advance(15.0);
        }
        let pose: serde_json::Value = serde_json::from_str(&e.true_pose()).unwrap();
        assert!((pose["x_mm"].as_f64().unwrap() - 1198.0).abs() < 1e-6);
        let state: serde_json::Value = serde_json::from_str(&e.state_json()).unwrap();
        assert_eq!(state["mode"], "Safe");
        assert_eq!(state["battery_capacity_mah"], 3000.0);
    }
}
