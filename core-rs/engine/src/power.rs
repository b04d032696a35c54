//! Knowing the battery (issue 11 §3): the charge in %, the time left at the present draw, what driving
//! costs per metre (measured on this robot, not assumed), and how much charge a trip home needs.
//!
//! Fed from the streamed battery packets 21–26 and 34 and from the odometry distance of each tick; no
//! clock of its own. The consumption per metre is the charge drawn (packet 23 integrated over time)
//! divided by the distance driven, over windows of at least `WINDOW_M`, smoothed: it includes what
//! the electronics draw while the robot turns or plans, so the estimate of a trip home errs high.

use emss_oi::{ChargingState, SensorFrame};
use serde::{Deserialize, Serialize};

/// Distance over which one consumption sample is taken, m.
pub const WINDOW_M: f64 = 5.0;
/// Weight of a new sample in the smoothed consumption.
const SMOOTHING: f64 = 0.3;

/// What the Interface and the tasks see of the battery.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BatteryView {
    pub percent: f64,
    pub charge_mah: f64,
    pub capacity_mah: f64,
    pub voltage_mv: f64,
    /// Negative while discharging (packet 23's sign).
    pub current_ma: f64,
    pub temperature_c: f64,
    #[cfg_attr(feature = "ts", ts(type = "string"))]
    pub charging_state: ChargingState,
    /// Packet 34: the robot sits on the Home Base's contacts.
    pub on_home_base: bool,
    pub internal_charger: bool,
    /// Discharging: hours of charge left at the present draw, in s; charging: time to full, in s.
    pub time_left_s: Option<f64>,
    /// Measured (or, until measured, the `battery.default_consumption_mah_per_m` setting).
    pub mah_per_m: f64,
    pub consumption_measured: bool,
}

impl BatteryView {
    pub fn charging(&self) -> bool {
        matches!(self.charging_state, ChargingState::Reconditioning | ChargingState::Full | ChargingState::Trickle | ChargingState::Waiting)
            || self.current_ma > 0.0
    }

    /// Charge needed for a drive of `path_mm` (its distance at this battery's measured consumption),
    /// times `margin`, plus `reserve_percent` of the capacity kept in hand.
    pub fn needed_for_mah(&self, path_mm: f64, margin: f64, reserve_percent: f64) -> f64 {
        path_mm.max(0.0) / 1000.0 * self.mah_per_m * margin + self.capacity_mah * reserve_percent / 100.0
    }
}

/// The Core's battery model.
#[derive(Debug, Clone, Default)]
pub struct PowerMonitor {
    seen: bool,
    frame: Option<SensorFrame>,
    window_mah: f64,
    window_mm: f64,
    measured_mah_per_m: Option<f64>,
}

impl PowerMonitor {
    pub fn new() -> Self {
        Self::default()
    }

    /// A tick: the latest frame (when its battery packets have arrived), the odometry distance and
    /// the time since the previous tick.
    pub fn tick(&mut self, frame: Option<&SensorFrame>, distance_mm: f64, dt_ms: f64) {
        let Some(f) = frame else { return };
        self.seen = true;
        let dt_h = dt_ms.max(0.0) / 3_600_000.0;
        let charging = f.current_ma > 0 || f.home_base_available || f.internal_charger_available;
        if charging {
            // Energy flowing in says nothing of what driving costs.
            self.window_mah = 0.0;
            self.window_mm = 0.0;
        } else {
            self.window_mah += -f64::from(f.current_ma) * dt_h;
            self.window_mm += distance_mm.abs();
            if self.window_mm >= WINDOW_M * 1000.0 {
                let sample = self.window_mah / (self.window_mm / 1000.0);
                self.measured_mah_per_m = Some(match self.measured_mah_per_m {
                    None => sample,
                    Some(m) => m + SMOOTHING * (sample - m),
                });
                self.window_mah = 0.0;
                self.window_mm = 0.0;
            }
        }
        self.frame = Some(f.clone());
    }

    /// The battery as last reported; `None` before the battery packets arrived.
    pub fn view(&self, default_mah_per_m: f64) -> Option<BatteryView> {
        let f = self.frame.as_ref().filter(|_| self.seen)?;
        let capacity = f64::from(f.battery_capacity_mah);
        let charge = f64::from(f.battery_charge_mah);
        let percent = if capacity > 0.0 { (charge / capacity * 100.0).clamp(0.0, 100.0) } else { 0.0 };
        let current = f64::from(f.current_ma);
        let time_left_s = if current < -1.0 {
            Some(charge / -current * 3600.0)
        } else if current > 1.0 && capacity > charge {
            Some((capacity - charge) / current * 3600.0)
        } else {
            None
        };
        Some(BatteryView {
            percent,
            charge_mah: charge,
            capacity_mah: capacity,
            voltage_mv: f64::from(f.voltage_mv),
            current_ma: current,
            temperature_c: f64::from(f.battery_temperature_c),
            charging_state: f.charging_state,
            on_home_base: f.home_base_available,
            internal_charger: f.internal_charger_available,
            time_left_s,
            mah_per_m: self.measured_mah_per_m.unwrap_or(default_mah_per_m),
            consumption_measured: self.measured_mah_per_m.is_some(),
        })
    }

    /// The power LED as iRobot's robots show the charge: colour 0 (green) at full to 255 (red) at
    /// empty, full intensity. Quantised to 16 steps so the LED command goes out only when it changes.
    pub fn power_led(percent: f64) -> (u8, u8) {
        let step = ((100.0 - percent.clamp(0.0, 100.0)) / 100.0 * 16.0).floor().min(15.0);
        ((step * 17.0) as u8, 255)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(charge: u16, current: i16) -> SensorFrame {
        SensorFrame { battery_charge_mah: charge, battery_capacity_mah: 3000, current_ma: current, voltage_mv: 15_000, ..SensorFrame::default() }
    }

    #[test]
    fn percent_and_time_left_follow_the_packets() {
        let mut p = PowerMonitor::new();
        assert!(p.view(1.5).is_none(), "nothing before the battery packets");
        p.tick(Some(&frame(1500, -1000)), 0.0, 15.0);
        let v = p.view(1.5).unwrap();
        assert_eq!(v.percent, 50.0);
        assert_eq!(v.time_left_s, Some(1.5 * 3600.0), "1500 mAh at 1 A");
        assert_eq!(v.mah_per_m, 1.5);
        assert!(!v.consumption_measured);
        p.tick(Some(&frame(1500, 1500)), 0.0, 15.0);
        assert_eq!(p.view(1.5).unwrap().time_left_s, Some(3600.0), "1500 mAh to full at 1.5 A");
    }

    #[test]
    fn consumption_is_measured_per_metre() {
        let mut p = PowerMonitor::new();
        // 1 A at 200 mm/s: 1000 mAh per 720 m = 1.389 mAh/m.
        for _ in 0..(60_000 / 15) {
            p.tick(Some(&frame(2000, -1000)), 200.0 * 0.015, 15.0);
        }
        let v = p.view(9.0).unwrap();
        assert!(v.consumption_measured);
        assert!((v.mah_per_m - 1000.0 / 720.0).abs() < 0.01, "{}", v.mah_per_m);
        assert!((v.needed_for_mah(10_000.0, 1.5, 10.0) - (10.0 * v.mah_per_m * 1.5 + 300.0)).abs() < 1e-9);
    }

    #[test]
    fn power_led_goes_green_to_red() {
        assert_eq!(PowerMonitor::power_led(100.0), (0, 255));
        assert_eq!(PowerMonitor::power_led(0.0), (255, 255));
        assert!(PowerMonitor::power_led(40.0).0 > PowerMonitor::power_led(60.0).0);
    }
}
