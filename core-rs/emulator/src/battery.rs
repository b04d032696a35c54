//! Battery packets 21–26 from a simple drain/charge model of the Create's 3000 mAh NiMH pack.
//!
//! Calibrated to the report (3.4.2): "3+ hours at normal speeds", normal being 200 mm/s — so about
//! 1 A at 200 mm/s on both wheels. The draw is an idle part plus a part proportional to wheel speed.
//!
//! Charging follows the states a Create reports in packet 21, in the order its charger goes through
//! them: "waiting" (4) for [`WAITING_MS`] after a charger appears (the charger checks the pack
//! before it puts current in), "reconditioning" (1) at the low [`RECONDITION_CHARGE_MA`] while the
//! pack is below [`RECONDITION_BELOW_SOC`] (a deeply discharged NiMH pack is brought up gently),
//! "full charging" (2) at [`FAST_CHARGE_MA`] up to the capacity, then "trickle" (3) at
//! [`TRICKLE_MA`]. The charger also covers the robot's own load, so packet 23 is the current into
//! the pack. There is no taper near full: the fast rate runs to the capacity, which keeps the time
//! from one charge to another a closed form (charge difference / current).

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
/// Reconditioning current for a nearly empty pack, mA (a tenth of the fast rate's five times).
pub(crate) const RECONDITION_CHARGE_MA: f64 = 300.0;
/// State of charge (0…1) below which the charger reconditions instead of fast charging.
pub(crate) const RECONDITION_BELOW_SOC: f64 = 0.05;
/// Time the charger waits after it appears before charging, ms; the pack current is 0 meanwhile
/// (the charger only covers the robot's load).
pub(crate) const WAITING_MS: f64 = 2000.0;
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
    /// Time a charger has been connected without a break, ms (0 with none).
    pub charger_connected_ms: f64,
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
            charger_connected_ms: 0.0,
        }
    }

    /// Advance by `dt_ms` with the wheels at these speeds; `charging` when a charger is connected and
    /// the OI mode lets the robot charge (Off or Passive).
    pub(crate) fn step(&mut self, dt_ms: f64, left_mm_s: f64, right_mm_s: f64, stalled_wheels: u32, charging: bool) {
        let load_ma = IDLE_MA + MA_PER_WHEEL_MM_S * (left_mm_s.abs() + right_mm_s.abs()) + STALL_MA * f64::from(stalled_wheels);
        // The state is decided at the start of the step from the charge so far: a step is at most
        // 15 ms in the emulator, so a threshold is crossed by at most one step's charge.
        let (state, supply_ma) = if !charging {
            self.charger_connected_ms = 0.0;
            (ChargingState::NotCharging, 0.0)
        } else {
            let waited_ms = self.charger_connected_ms;
            self.charger_connected_ms += dt_ms;
            if waited_ms < WAITING_MS {
                (ChargingState::Waiting, load_ma)
            } else if self.charge_mah < RECONDITION_BELOW_SOC * self.capacity_mah {
                (ChargingState::Reconditioning, RECONDITION_CHARGE_MA + load_ma)
            } else if self.charge_mah < self.capacity_mah {
                (ChargingState::Full, FAST_CHARGE_MA + load_ma)
            } else {
                (ChargingState::Trickle, TRICKLE_MA + load_ma)
            }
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

    /// Step `b` on the charger in `dt_ms` steps until `done`, returning the time taken, s.
    fn charge_until(b: &mut Battery, dt_ms: f64, done: impl Fn(&Battery) -> bool) -> f64 {
        let mut t_ms = 0.0;
        while !done(b) && t_ms < 24.0 * 3_600_000.0 {
            b.step(dt_ms, 0.0, 0.0, 0, true);
            t_ms += dt_ms;
        }
        t_ms / 1000.0
    }

    #[test]
    fn charge_curve_follows_the_charger_states() {
        let dt_ms = 1000.0;
        // One step's worth of charge at the fast rate, s: the threshold tests are this coarse.
        let step_s = dt_ms / 1000.0;
        let mut b = Battery::new(0.0);
        // Waiting first: no current into the pack.
        b.step(dt_ms, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Waiting);
        assert_eq!(b.current_ma, 0.0);
        assert_eq!(b.charge_mah, 0.0);
        let waited_s = charge_until(&mut b, dt_ms, |b| b.state != ChargingState::Waiting);
        assert!((waited_s + step_s - WAITING_MS / 1000.0).abs() <= step_s, "waited {waited_s} s");
        // Reconditioning at the low current up to the threshold.
        b.step(dt_ms, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Reconditioning);
        assert_eq!(b.current_ma, RECONDITION_CHARGE_MA);
        let threshold_mah = RECONDITION_BELOW_SOC * CAPACITY_MAH;
        let recon_s = step_s + charge_until(&mut b, dt_ms, |b| b.state != ChargingState::Reconditioning);
        let expected_recon_s = threshold_mah / RECONDITION_CHARGE_MA * 3600.0;
        assert!((recon_s - expected_recon_s).abs() <= 2.0 * step_s, "reconditioned {recon_s} s, expected {expected_recon_s} s");
        assert_eq!(b.state, ChargingState::Full);
        assert_eq!(b.current_ma, FAST_CHARGE_MA);
        // 10 % to 100 % at the fast current: capacity · 0.9 / current.
        charge_until(&mut b, dt_ms, |b| b.charge_mah >= 0.1 * CAPACITY_MAH);
        let fast_s = charge_until(&mut b, dt_ms, |b| b.charge_mah >= CAPACITY_MAH);
        let expected_fast_s = CAPACITY_MAH * 0.9 / FAST_CHARGE_MA * 3600.0;
        assert!((fast_s - expected_fast_s).abs() <= 2.0 * step_s, "10→100 % in {fast_s} s, expected {expected_fast_s} s");
        assert_eq!(expected_fast_s, 6480.0, "1.8 h with these constants");
        // Full: trickle, and the charge stays at the capacity.
        b.step(dt_ms, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Trickle);
        assert_eq!(b.current_ma, TRICKLE_MA);
        assert_eq!(b.charge_mah, CAPACITY_MAH);
        // Unplugged: not charging, discharging, and the next contact waits again.
        b.step(dt_ms, 0.0, 0.0, 0, false);
        assert_eq!(b.state, ChargingState::NotCharging);
        assert!(b.current_ma < 0.0);
        b.step(dt_ms, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Waiting);
    }

    #[test]
    fn charger_covers_the_load() {
        // Driving while charging (the internal charger in Passive cannot drive, but the model allows
        // it): the pack still gets the full fast current.
        let mut b = Battery::new(1000.0);
        charge_until(&mut b, 1000.0, |b| b.state == ChargingState::Full);
        b.step(1000.0, 200.0, 200.0, 0, true);
        assert_eq!(b.current_ma, FAST_CHARGE_MA);
    }

    #[test]
    fn charges_then_trickles() {
        let mut b = Battery::new(CAPACITY_MAH - 10.0);
        b.step(WAITING_MS, 0.0, 0.0, 0, true);
        assert_eq!(b.state, ChargingState::Waiting);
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
