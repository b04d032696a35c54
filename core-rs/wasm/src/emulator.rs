//! WASM binding of the emulated Create (runs in the interface's Web Worker). Bytes in and out as
//! `Uint8Array`; state as JSON strings.

use wasm_bindgen::prelude::*;

use emss_emulator::{EmulatedCreate, EmulatorConfig};
use emss_engine::geometry::Pose;
use emss_emulator::physical::PhysicalMap;

/// The emulated pack's capacity (packet 26); a starting charge outside 0…this is refused rather than
/// clamped, so a typo does not silently start a full robot.
pub const MAX_CHARGE_MAH: f64 = emss_emulator::BATTERY_CAPACITY_MAH;
/// The robot's radius, mm: the robot on the base's contacts must fit there.
const ROBOT_RADIUS_MM: f64 = 165.0;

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
    /// A robot at (x_mm, y_mm, heading_deg) on a map given as raw RGBA (alpha 255 = wall), in Off mode,
    /// its battery holding `initial_charge_mah` (0…3000 mAh). No Home Base until `set_home_base`.
    /// `model`: `"create"` (default when absent) or `"create2"`; anything else is an error naming both.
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
        initial_charge_mah: f64,
        model: Option<String>,
    ) -> Result<Emulator, JsError> {
        check_charge(initial_charge_mah).map_err(js_err)?;
        let model = match model.as_deref() {
            None | Some("") => emss_oi::Model::Create,
            Some(m) => emss_oi::Model::parse(m).map_err(js_err)?,
        };
        let map = PhysicalMap::from_rgba(width_px, height_px, rgba, mm_per_px).map_err(js_err)?;
        let config = EmulatorConfig {
            start: Pose { x_mm, y_mm, heading_deg },
            seed: u64::from(seed),
            noise,
            initial_charge_mah,
            model,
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

    /// Puts the Home Base down (or moves it): its emitter at (x_mm, y_mm) in the floor frame, the beams
    /// pointing along `heading_deg`. Refused (nothing changes) when a value is not finite, the emitter
    /// is off the map, or the robot sitting on the contacts in front of it would overlap a wall.
    pub fn set_home_base(&mut self, x_mm: f64, y_mm: f64, heading_deg: f64) -> Result<(), JsError> {
        self.place_home_base(Pose { x_mm, y_mm, heading_deg }).map_err(js_err)
    }

    /// Takes the Home Base away: no beams, no charging contacts.
    pub fn remove_home_base(&mut self) {
        self.inner.set_home_base(None);
    }

    /// The Home Base's emitter pose `{x_mm, y_mm, heading_deg}` (floor frame), or `null` without one.
    pub fn home_base_json(&self) -> String {
        to_json(&self.inner.home_base().map(|b| b.pose))
    }
}

fn check_charge(mah: f64) -> Result<(), String> {
    if mah.is_finite() && (0.0..=MAX_CHARGE_MAH).contains(&mah) {
        Ok(())
    } else {
        Err(format!("the starting charge {mah} mAh is outside 0…{MAX_CHARGE_MAH} mAh (the Create's pack)"))
    }
}

impl Emulator {
    /// The checks of `set_home_base`, as a plain `Result` so they are tested natively.
    fn place_home_base(&mut self, pose: Pose) -> Result<(), String> {
        let Pose { x_mm, y_mm, heading_deg } = pose;
        if !(x_mm.is_finite() && y_mm.is_finite() && heading_deg.is_finite()) {
            return Err(format!("Home Base pose ({x_mm}, {y_mm}, {heading_deg}°) has a non-finite value; x_mm, y_mm and heading_deg must be numbers"));
        }
        let (w, h) = (self.inner.map().width_mm(), self.inner.map().height_mm());
        if !(0.0..=w).contains(&x_mm) || !(0.0..=h).contains(&y_mm) {
            return Err(format!("Home Base at ({x_mm:.0} mm, {y_mm:.0} mm) is off the map; x must be 0…{w:.0} mm and y 0…{h:.0} mm"));
        }
        let before = self.inner.home_base().map(|b| b.pose);
        self.inner.set_home_base(Some(pose));
        // The emulator owns where the contacts are (its charge point); the robot must fit on them.
        let c = self.inner.home_base().map(|b| b.charge_point());
        if let Some(c) = c {
            if self.inner.map().disc_collides(c.x, c.y, ROBOT_RADIUS_MM) {
                self.inner.set_home_base(before);
                return Err(format!(
                    "a Home Base at ({x_mm:.0} mm, {y_mm:.0} mm) facing {heading_deg:.0}° puts the robot on its contacts at ({:.0} mm, {:.0} mm) into a wall; \
                     place the emitter against a wall with its beams facing open floor (the robot needs {ROBOT_RADIUS_MM:.0} mm around the contacts)",
                    c.x, c.y
                ));
            }
        }
        Ok(())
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
        let mut e = Emulator::new(&rgba, w, h, 20.0, 1000.0, 1500.0, 0.0, 1, false, 2700.0, None).unwrap();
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

    #[test]
    fn starting_charge_is_range_checked() {
        assert!(check_charge(0.0).is_ok());
        assert!(check_charge(MAX_CHARGE_MAH).is_ok());
        let e = check_charge(3001.0).unwrap_err();
        assert!(e.contains("3001") && e.contains("0…3000"), "{e}");
        assert!(check_charge(f64::NAN).is_err());
        assert!(check_charge(-1.0).is_err());
        let (w, h, rgba) = test_room_rgba();
        let e = Emulator::new(&rgba, w, h, 20.0, 1000.0, 1500.0, 0.0, 1, false, 300.0, None).unwrap();
        let state: serde_json::Value = serde_json::from_str(&e.state_json()).unwrap();
        assert_eq!(state["battery_charge_mah"], 300.0);
        assert_eq!(state["battery_capacity_mah"], MAX_CHARGE_MAH, "the limit is the pack's capacity");
    }

    #[test]
    fn home_base_is_placed_moved_and_removed() {
        let (w, h, rgba) = test_room_rgba();
        let mut e = Emulator::new(&rgba, w, h, 20.0, 1000.0, 1500.0, 0.0, 1, false, 2700.0, None).unwrap();
        assert_eq!(e.home_base_json(), "null");
        // On the test room's west wall, beams east.
        e.place_home_base(Pose { x_mm: 60.0, y_mm: 1500.0, heading_deg: 0.0 }).unwrap();
        let b: serde_json::Value = serde_json::from_str(&e.home_base_json()).unwrap();
        assert_eq!(b["x_mm"], 60.0);
        // Facing the wall: the contacts would be inside it; the old base stays.
        let err = e.place_home_base(Pose { x_mm: 60.0, y_mm: 1500.0, heading_deg: 180.0 }).unwrap_err();
        assert!(err.contains("into a wall"), "{err}");
        let b: serde_json::Value = serde_json::from_str(&e.home_base_json()).unwrap();
        assert_eq!(b["heading_deg"], 0.0);
        let err = e.place_home_base(Pose { x_mm: -5.0, y_mm: 1500.0, heading_deg: 0.0 }).unwrap_err();
        assert!(err.contains("off the map"), "{err}");
        assert!(e.place_home_base(Pose { x_mm: f64::NAN, y_mm: 0.0, heading_deg: 0.0 }).is_err());
        e.remove_home_base();
        assert_eq!(e.home_base_json(), "null");
    }
}
