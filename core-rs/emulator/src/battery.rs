//! Battery packets 21–26 from a simple drain/charge model of the Create's 3000 mAh NiMH pack.
//!
//! Calibrated to the report (3.4.2): "3+ hours at normal speeds", normal being 200 mm/s — so about
//! 1 A at 200 mm/s on both wheels. The draw is an idle part plus a part proportional to wheel speed.

use emss_oi::ChargingState;

/// Pack capacity, mAh (packet 26).
pub(crate) const CAPACITY_MAH: f64 = 3000.0;
/// Electronics with the motors off, mA.
pub(crate) const IDLE_MA: f64 = 200.0;
/// Extra draw per mm/s of each wheel's speed, mA: 200 + 2·(200 + 200) = 1000 mA at 200 mm/s.
pub(crate) const MA_PER_WHEEL_MM_S: f64 = 2.0;
/// Extra draw of a wheel pushing against an obstacle (stalled motor), mA.
pub(crate) const STALL_MA: f64 = 400.0;
/// Charge current of the Home Base in its fast ("full charging") state, mA.
pub(crate) const FAST_CHARGE_MA: f64 = 1500.0;
/// Trickle current once full, mA.
pub(crate) const TRICKLE_MA: f64 = 50.0;
/// Empty and full terminal voltage, mV (12 cells of NiMH).
pub(crate) const EMPTY_MV: f64 = 13_000.0;
pub(crate) const FULL_MV: f64 = 16_800.0;
/// Internal resistance, Ω — voltage sags under load (mV = mA × Ω).
pub(crate) const INTERNAL_OHM: f64 = 0.15;
/// Temperature the pack settles to at rest, °C, and how fast it follows the load.
pub(crate) const AMBIENT_C: f64 = 22.0;
pub(crate) const C_PER_AMP: f64 = 6.0;
pub(crate) const THERMAL_TIME_CONSTANT_S: f64 = 120.0;

#[derive(Debug, Clone)]
pub(crate) struct Battery {
    pub charge_mah: f64,
    pub capacity_mah: f64,
    /// Signed pack current, mA: negative discharging (packet 23's convention).
    pub current_ma: f64,
    pub temperature_c: f64,
    pub state: ChargingState,
}

impl Battery {
    pub(crate) fn new(initial_charge_mah: f64) -> Self {
        let charge = if initial_charge_mah.is_finite() { initial_charge_mah.clamp(0.0, CAPACITY_MAH) } else { CAPACITY_MAH };
        Battery {
            charge_mah: charge,
            capacity_mah: CAPACITY_MAH,
            current_ma: -IDLE_MA,
            temperature_c: AMBIENT_C,
            state: ChargingState::NotCharging,
        }
    }

    /// Advance by `dt_ms` with the wheels at these speeds; `charging` when a charger is connected and
    /// the OI mode lets the robot charge (Off or Passive).
    pub(crate) fn step(&mut self, dt_ms: f64, left_mm_s: f64, right_mm_s: f64, stalled_wheels: u32, charging: bool) {
        let load_ma = IDLE_MA + MA_PER_WHEEL_MM_S * (left_mm_s.abs() + right_mm_s.abs()) + STALL_MA * f64::from(stalled_wheels);
        let (state, supply_ma) = if !charging {
            (ChargingState::NotCharging, 0.0)
        } else if self.charge_mah < self.capacity_mah {
            (ChargingState::Full, FAST_CHARGE_MA + load_ma)
        } else {
            (ChargingState::Trickle, TRICKLE_MA + load_ma)
        };
        self.state = state;
        self.current_ma = supply_ma - load_ma;
        let dt_h = dt_ms / 3_600_000.0;
        self.charge_mah = (self.charge_mah + self.current_ma * dt_h).clamp(0.0, self.capacity_mah);
        let target_c = AMBIENT_C + C_PER_AMP * self.current_ma.abs() / 1000.0;
        let k = (dt_ms / 1000.0 / THERMAL_TIME_CONSTANT_S).min(1.0);
        self.temperature_c += (target_c - self.temperature_c) * k;
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.charge_mah <= 0.0
    }

    /// Terminal voltage, mV: linear in state of charge, sagging under discharge and rising on charge.
    pub(crate) fn voltage_mv(&self) -> f64 {
        let soc = self.charge_mah / self.capacity_mah;
        EMPTY_MV + (FULL_MV - EMPTY_MV) * soc + self.current_ma * INTERNAL_OHM
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_hours_at_normal_speed() {
        let mut b = Battery::new(CAPACITY_MAH);
        let mut t_s = 0.0;
        while !b.is_empty() && t_s < 10.0 * 3600.0 {
            b.step(1000.0, 200.0, 200.0, 0, false);
            t_s += 1.0;
        }
        // Report 3.4.2: the Create runs "3+ hours" at 200 mm/s.
        assert!((3.0 * 3600.0..3.2 * 3600.0).contains(&t_s), "{t_s} s");
    }

    #[test]
    fn charges_then_trickles() {
        let mut b = Battery::new(CAPACITY_MAH - 10.0);
        b.step(1000.0, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Full);
        assert!(b.current_ma > 0.0);
        for _ in 0..60 {
            b.step(1000.0, 0.0, 0.0, 0, true);
        }
        assert_eq!(b.charge_mah, CAPACITY_MAH);
        b.step(1000.0, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Trickle);
        let v_rest = {
            let mut c = b.clone();
            c.step(1.0, 0.0, 0.0, 0, false);
            c.voltage_mv()
        };
        let mut d = b.clone();
        d.step(1.0, 400.0, 400.0, 0, false);
        assert!(d.voltage_mv() < v_rest, "voltage sags under load");
    }
}
