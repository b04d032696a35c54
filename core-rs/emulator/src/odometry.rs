//! The distance (19) and angle (20) packets: wheel-encoder travel since the last read, as integers.
//!
//! The robot resets its counters on every read, so a client that sums the readings gets the total. To
//! keep that true with integer packets the fraction left over at a read is carried into the next one
//! (truncated toward zero, so a slow movement reads 0, 0, 1, 0, …), and the sum of all readings stays
//! within one unit of the true total — no drift however often it is read.
//!
//! With noise on, each wheel's encoder travel is scaled by the under-reporting fitted to table 7-1 for
//! that wheel's speed, times a small seeded jitter. With `coarse_angle` the angle's fraction is dropped
//! at every read instead of carried, which is how the Create 1 loses small turns when polled often.
//!
//! The same noisy wheel travel drives the Create 2's encoder counts (43/44): each wheel's travel over
//! π·72/508.8 mm per count, summed and reported as a wrapping s16. On the Create 2 the table 7-1
//! under-reporting is off (it was measured on the original Create); the jitter stays.

use rand::Rng;
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use emss_engine::odometry_error::{fitted_ratios, ratio_at};
use emss_oi::{Encoders, Model};

/// Relative standard deviation of the per-step encoder jitter with noise on. Not from the table (its
/// runs are too few to separate jitter from the stop overshoot); small enough to average out over a run.
pub(crate) const ENCODER_JITTER: f64 = 0.03;

#[derive(Debug, Clone)]
pub(crate) struct Odometry {
    wheel_base_mm: f64,
    noise: bool,
    coarse_angle: bool,
    /// Apply table 7-1's speed-dependent under-reporting (with noise on).
    table_7_1: bool,
    ratios: Vec<(f64, f64)>,
    /// Counts per mm of wheel travel, for the encoder packets.
    counts_per_mm: f64,
    /// Counts counted so far per wheel (fractional: the packets carry the integer part).
    left_counts: f64,
    right_counts: f64,
    /// Reported travel not yet read, mm and degrees.
    distance_acc_mm: f64,
    angle_acc_deg: f64,
    /// Everything ever reported by reads (for tests and the state view).
    pub total_read_distance_mm: i64,
    pub total_read_angle_deg: i64,
}

impl Odometry {
    #[cfg(test)]
    pub(crate) fn new(wheel_base_mm: f64, noise: bool, coarse_angle: bool) -> Self {
        Odometry { wheel_base_mm, ..Self::for_model(Model::Create, noise, coarse_angle) }
    }

    pub(crate) fn for_model(model: Model, noise: bool, coarse_angle: bool) -> Self {
        let spec = model.spec();
        // The Create's encoder packets do not exist; its counts are kept at the Create 2's scale.
        let mm_per_count = spec.encoders.unwrap_or(Encoders { counts_per_rev: 508.8, wheel_diameter_mm: 72.0 }).mm_per_count();
        Odometry {
            wheel_base_mm: spec.wheel_base_mm,
            noise,
            coarse_angle,
            table_7_1: spec.odometry_table_7_1,
            ratios: fitted_ratios(),
            counts_per_mm: 1.0 / mm_per_count,
            left_counts: 0.0,
            right_counts: 0.0,
            distance_acc_mm: 0.0,
            angle_acc_deg: 0.0,
            total_read_distance_mm: 0,
            total_read_angle_deg: 0,
        }
    }

    /// Record wheel travel (mm, signed) done at wheel speeds (mm/s) — what the encoders count.
    pub(crate) fn record(&mut self, left_mm: f64, right_mm: f64, left_mm_s: f64, right_mm_s: f64, rng: &mut Pcg64) {
        let (l, r) = if self.noise {
            let jl = ENCODER_JITTER * rng.sample::<f64, _>(StandardNormal);
            let jr = ENCODER_JITTER * rng.sample::<f64, _>(StandardNormal);
            let (kl, kr) = if self.table_7_1 { (ratio_at(&self.ratios, left_mm_s), ratio_at(&self.ratios, right_mm_s)) } else { (1.0, 1.0) };
            (left_mm * kl * (1.0 + jl), right_mm * kr * (1.0 + jr))
        } else {
            (left_mm, right_mm)
        };
        if l.is_finite() && r.is_finite() {
            // Kept small so the f64 never loses the fraction: only the s16 residue matters.
            self.left_counts = (self.left_counts + l * self.counts_per_mm).rem_euclid(65_536.0);
            self.right_counts = (self.right_counts + r * self.counts_per_mm).rem_euclid(65_536.0);
        }
        self.distance_acc_mm += (l + r) / 2.0;
        self.angle_acc_deg += ((r - l) / self.wheel_base_mm).to_degrees();
    }

    /// Read-and-reset the distance packet.
    pub(crate) fn take_distance_mm(&mut self) -> i16 {
        let v = take(&mut self.distance_acc_mm, false);
        self.total_read_distance_mm += i64::from(v);
        v
    }

    /// Read-and-reset the angle packet.
    pub(crate) fn take_angle_deg(&mut self) -> i16 {
        let v = take(&mut self.angle_acc_deg, self.coarse_angle);
        self.total_read_angle_deg += i64::from(v);
        v
    }

    /// Packets 43/44: each wheel's count so far, wrapping at the s16 limits (not reset by reads).
    pub(crate) fn encoder_counts(&self) -> (i16, i16) {
        (self.left_counts.floor() as i64 as u16 as i16, self.right_counts.floor() as i64 as u16 as i16)
    }

    /// Unread distance and angle (for the state view).
    pub(crate) fn pending(&self) -> (f64, f64) {
        (self.distance_acc_mm, self.angle_acc_deg)
    }
}

/// Integer part toward zero, saturated to the packet's s16; the fraction stays for the next read
/// unless `drop_fraction`. Travel beyond the s16 range is lost, as on the robot.
fn take(acc: &mut f64, drop_fraction: bool) -> i16 {
    if !acc.is_finite() {
        *acc = 0.0;
        return 0;
    }
    let whole = acc.trunc().clamp(f64::from(i16::MIN), f64::from(i16::MAX));
    *acc -= whole;
    if drop_fraction || acc.abs() >= 1.0 {
        *acc = 0.0;
    }
    whole as i16
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn carried_fraction_never_drifts() {
        let mut o = Odometry::new(258.0, false, false);
        let mut rng = Pcg64::seed_from_u64(1);
        let mut sum = 0i64;
        // 0.37 mm per step, read every step: each read is 0 or 1, but the sum tracks the truth.
        for i in 1..=10_000 {
            o.record(0.37, 0.37, 24.7, 24.7, &mut rng);
            sum += i64::from(o.take_distance_mm());
            assert!((0.37 * i as f64 - sum as f64) < 1.0 + 1e-9);
            assert!((0.37 * i as f64 - sum as f64) > -1e-9);
        }
        // Negative travel truncates toward zero too.
        let mut o = Odometry::new(258.0, false, false);
        o.record(-2.5, -2.5, -100.0, -100.0, &mut rng);
        assert_eq!(o.take_distance_mm(), -2);
        o.record(-0.6, -0.6, -100.0, -100.0, &mut rng);
        assert_eq!(o.take_distance_mm(), -1);
    }

    #[test]
    fn coarse_angle_loses_small_turns() {
        let mut rng = Pcg64::seed_from_u64(1);
        let mut fine = Odometry::new(258.0, false, false);
        let mut coarse = Odometry::new(258.0, false, true);
        let (mut sf, mut sc) = (0i64, 0i64);
        for _ in 0..100 {
            // 0.5° per step.
            let d = 258.0 * 0.5f64.to_radians() / 2.0;
            fine.record(-d, d, -10.0, 10.0, &mut rng);
            coarse.record(-d, d, -10.0, 10.0, &mut rng);
            sf += i64::from(fine.take_angle_deg());
            sc += i64::from(coarse.take_angle_deg());
        }
        assert!((sf - 50).abs() <= 1, "{sf}");
        assert_eq!(sc, 0);
    }

    #[test]
    fn encoder_counts_follow_wheel_travel_and_wrap() {
        let mut rng = Pcg64::seed_from_u64(1);
        let mut o = Odometry::for_model(Model::Create2, false, false);
        let mm_per_count = std::f64::consts::PI * 72.0 / 508.8;
        // Ten wheel turns forward on the left, one back on the right.
        o.record(10.0 * std::f64::consts::PI * 72.0, -std::f64::consts::PI * 72.0, 300.0, -30.0, &mut rng);
        assert_eq!(o.encoder_counts(), (5088, -509));
        // 40 000 counts forward wraps past +32767.
        let mut o = Odometry::for_model(Model::Create2, false, false);
        o.record(40_000.0 * mm_per_count + 0.01, 0.0, 500.0, 0.0, &mut rng);
        assert_eq!(o.encoder_counts().0, (40_000i64 - 65_536) as i16);
    }

    #[test]
    fn the_create_2_has_jitter_but_no_table_7_1_under_reporting() {
        let mut rng = Pcg64::seed_from_u64(3);
        let mut c2 = Odometry::for_model(Model::Create2, true, false);
        let mut c1 = Odometry::for_model(Model::Create, true, false);
        // 10 m straight at 300 mm/s in 15 ms steps: table 7-1 reads 0.79 of it on the Create.
        let step = 300.0 * 0.015;
        let mut rng1 = Pcg64::seed_from_u64(3);
        for _ in 0..(10_000.0 / step) as usize {
            c2.record(step, step, 300.0, 300.0, &mut rng);
            c1.record(step, step, 300.0, 300.0, &mut rng1);
        }
        let (d2, d1) = (c2.take_distance_mm() as f64, c1.take_distance_mm() as f64);
        assert!((d2 - 10_000.0).abs() < 100.0, "Create 2 reads the truth within jitter: {d2}");
        assert!(d1 < 8_500.0, "the Create under-reports: {d1}");
    }

    #[test]
    fn saturates_at_s16() {
        let mut rng = Pcg64::seed_from_u64(1);
        let mut o = Odometry::new(258.0, false, false);
        o.record(40_000.0, 40_000.0, 500.0, 500.0, &mut rng);
        assert_eq!(o.take_distance_mm(), i16::MAX);
        assert_eq!(o.take_distance_mm(), 0);
    }
}
