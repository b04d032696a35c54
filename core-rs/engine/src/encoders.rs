//! Odometry from raw wheel encoder counts (the Create 2's packets 43/44), instead of the distance and
//! angle packets (19/20) whose firmware faults on the Create 2 are known. Each packet is a signed
//! 16-bit count that wraps around, so a reading is the wrapping difference from the previous one: a
//! wheel can turn at most 32767 counts (≈ 14.6 m) between two frames, far beyond 15 ms at 500 mm/s.

use emss_oi::Encoders;

/// Wheel travel since the previous reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderReading {
    pub left_mm: f64,
    pub right_mm: f64,
    /// Mean of both wheels, mm.
    pub distance_mm: f64,
    /// Counter-clockwise positive, degrees.
    pub angle_deg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderOdometry {
    mm_per_count: f64,
    wheel_base_mm: f64,
    last: Option<(i16, i16)>,
}

impl EncoderOdometry {
    pub fn new(encoders: Encoders, wheel_base_mm: f64) -> Self {
        EncoderOdometry { mm_per_count: encoders.mm_per_count(), wheel_base_mm, last: None }
    }

    /// The counts of one frame; the first after [`reset`](Self::reset) only sets the baseline.
    pub fn reading(&mut self, left_counts: i16, right_counts: i16) -> Option<EncoderReading> {
        let prev = self.last.replace((left_counts, right_counts))?;
        let dl = f64::from(left_counts.wrapping_sub(prev.0));
        let dr = f64::from(right_counts.wrapping_sub(prev.1));
        let (left_mm, right_mm) = (dl * self.mm_per_count, dr * self.mm_per_count);
        Some(EncoderReading {
            left_mm,
            right_mm,
            distance_mm: (left_mm + right_mm) / 2.0,
            angle_deg: ((right_mm - left_mm) / self.wheel_base_mm).to_degrees(),
        })
    }

    /// Forget the baseline (a new connection: the robot's counters are not ours to continue).
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn create2() -> EncoderOdometry {
        EncoderOdometry::new(Encoders { counts_per_rev: 508.8, wheel_diameter_mm: 72.0 }, 235.0)
    }

    #[test]
    fn one_revolution_is_pi_times_72_mm() {
        let mut o = create2();
        assert_eq!(o.reading(100, 100), None, "the first frame is the baseline");
        // 508.8 counts per turn cannot be sent; 5088 counts are ten turns.
        let r = o.reading(100 + 5088, 100 + 5088).unwrap();
        assert!((r.distance_mm - 10.0 * std::f64::consts::PI * 72.0).abs() < 1e-9);
        assert_eq!(r.angle_deg, 0.0);
    }

    #[test]
    fn counts_wrap_at_the_s16_limits_both_ways() {
        let mut o = create2();
        o.reading(32_760, -32_760);
        // Left goes forward 16 counts across +32767 → −32768; right backward 16 across −32768.
        let r = o.reading(-32_760, 32_760).unwrap();
        let mpc = std::f64::consts::PI * 72.0 / 508.8;
        assert!((r.left_mm - 16.0 * mpc).abs() < 1e-9, "{r:?}");
        assert!((r.right_mm + 16.0 * mpc).abs() < 1e-9, "{r:?}");
        // Spinning clockwise in place: left forward, right back → negative angle.
        assert!(r.angle_deg < 0.0);
        let expected = ((-16.0 * mpc - 16.0 * mpc) / 235.0f64).to_degrees();
        assert!((r.angle_deg - expected).abs() < 1e-9);
    }

    #[test]
    fn a_reset_drops_the_baseline() {
        let mut o = create2();
        o.reading(0, 0);
        o.reset();
        assert_eq!(o.reading(1000, 1000), None, "no jump across a reconnect");
        assert!(o.reading(1001, 1001).is_some());
    }
}
