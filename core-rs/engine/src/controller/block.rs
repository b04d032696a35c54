//! Block Drive (report 5.3.3.1): move a distance or turn an angle at a speed, with an optional slow
//! start (linear or square ramp of the speed). The report's version blocked the calling thread for
//! the whole move; here it is a state machine: each tick gives one wheel-speed command, and progress
//! comes from the odometry the robot reports, not from elapsed time.

use crate::kinematics::WheelSpeeds;
use serde::{Deserialize, Serialize};

/// How the speed rises to its set value at the start of a block move (report: "linear or square").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlowStart {
    Off,
    Linear,
    Square,
}

impl SlowStart {
    /// Fraction of the set speed `elapsed_ms` after the start of a ramp lasting `ramp_ms`.
    pub fn factor(self, elapsed_ms: f64, ramp_ms: f64) -> f64 {
        if ramp_ms <= 0.0 || elapsed_ms >= ramp_ms {
            return 1.0;
        }
        let s = (elapsed_ms / ramp_ms).max(0.0);
        match self {
            SlowStart::Off => 1.0,
            SlowStart::Linear => s,
            SlowStart::Square => s * s,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BlockKind {
    Move,
    Turn,
}

/// Tuning shared by all block moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BlockProfile {
    pub slow_start: SlowStart,
    pub ramp_ms: f64,
    /// Lowest speed commanded while ramping, so the first ticks actually move the robot (the report
    /// measured the Create as inaccurate below about 50 mm/s and stalling near 20 mm/s).
    pub min_speed_mm_s: f64,
    pub wheel_offset_mm: f64,
    /// A move is done when within this much of the target (mm for moves, degrees for turns).
    pub accuracy: f64,
}

/// Result of one block tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BlockStep {
    Drive(WheelSpeeds),
    Finished,
    /// Odometry did not reach the target in three times the expected time (plus 2 s): the robot is
    /// stuck or the readings are wrong. Stopped rather than pushing on.
    TimedOut,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockDrive {
    pub kind: BlockKind,
    /// Signed target: mm (negative = backwards) or degrees (positive = counter-clockwise).
    pub target: f64,
    /// Set speed magnitude: mm/s for moves, deg/s for turns.
    pub speed: f64,
    /// Signed progress from odometry, same unit as `target`.
    pub progress: f64,
    pub elapsed_ms: f64,
}

impl BlockDrive {
    pub fn new(kind: BlockKind, target: f64, speed: f64) -> Self {
        BlockDrive {
            kind,
            target,
            speed: speed.abs(),
            progress: 0.0,
            elapsed_ms: 0.0,
        }
    }

    /// Fraction done, 0..=1.
    pub fn fraction(&self) -> f64 {
        if self.target == 0.0 {
            1.0
        } else {
            (self.progress / self.target).clamp(0.0, 1.0)
        }
    }

    /// Adds this tick's odometry and returns the command for the next interval.
    pub fn tick(
        &mut self,
        profile: &BlockProfile,
        dt_ms: f64,
        distance_mm: f64,
        angle_deg: f64,
    ) -> BlockStep {
        let dt_ms = if dt_ms.is_finite() {
            dt_ms.max(0.0)
        } else {
            0.0
        };
        self.elapsed_ms += dt_ms;
        self.progress += match self.kind {
            BlockKind::Move => distance_mm,
            BlockKind::Turn => angle_deg,
        };
        let remaining = (self.target.abs() - self.progress * self.target.signum()).max(0.0);
        if remaining <= profile.accuracy.max(0.0) {
            return BlockStep::Finished;
        }
        if self.speed > 0.0 {
            let expected_ms = self.target.abs() / self.speed * 1000.0;
            if self.elapsed_ms > 3.0 * expected_ms + profile.ramp_ms + 2000.0 {
                return BlockStep::TimedOut;
            }
        }
        // Turns ramp their wheel speed (mm/s) like moves, so the same minimum applies to both.
        let mm_per_unit = match self.kind {
            BlockKind::Move => 1.0,
            BlockKind::Turn => profile.wheel_offset_mm * std::f64::consts::PI / 180.0,
        };
        let set_mm_s = self.speed * mm_per_unit;
        let mut v_mm_s = set_mm_s * profile.slow_start.factor(self.elapsed_ms, profile.ramp_ms);
        v_mm_s = v_mm_s.max(profile.min_speed_mm_s.min(set_mm_s));
        // Do not overshoot within the next interval (assume it is as long as this one).
        if dt_ms > 0.0 {
            let cap_mm_s = remaining * mm_per_unit / (dt_ms / 1000.0);
            v_mm_s = v_mm_s.min(cap_mm_s.max(profile.min_speed_mm_s.min(set_mm_s)));
        }
        let s = self.target.signum();
        BlockStep::Drive(match self.kind {
            BlockKind::Move => WheelSpeeds {
                left_mm_s: s * v_mm_s,
                right_mm_s: s * v_mm_s,
            },
            // Counter-clockwise (positive angle): right wheel forward, left wheel back.
            BlockKind::Turn => WheelSpeeds {
                left_mm_s: -s * v_mm_s,
                right_mm_s: s * v_mm_s,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn profile(slow_start: SlowStart) -> BlockProfile {
        BlockProfile {
            slow_start,
            ramp_ms: 1000.0,
            min_speed_mm_s: 20.0,
            wheel_offset_mm: 129.0,
            accuracy: 1.0,
        }
    }

    /// Drives a block move against ideal odometry (each command lasts one interval) and records
    /// the commanded left wheel speed per tick.
    fn run(b: &mut BlockDrive, p: &BlockProfile, dt_ms: f64) -> (Vec<f64>, BlockStep) {
        let mut speeds = Vec::new();
        let mut last = WheelSpeeds::default();
        for _ in 0..10_000 {
            let d = (last.left_mm_s + last.right_mm_s) / 2.0 * dt_ms / 1000.0;
            let a = ((last.right_mm_s - last.left_mm_s) / (2.0 * p.wheel_offset_mm)).to_degrees()
                * dt_ms
                / 1000.0;
            match b.tick(p, dt_ms, d, a) {
                BlockStep::Drive(w) => {
                    speeds.push(w.left_mm_s);
                    last = w;
                }
                other => return (speeds, other),
            }
        }
        (speeds, BlockStep::TimedOut)
    }

    #[test]
    fn ramp_factors_at_half_time() {
        assert_abs_diff_eq!(SlowStart::Linear.factor(500.0, 1000.0), 0.5);
        assert_abs_diff_eq!(SlowStart::Square.factor(500.0, 1000.0), 0.25);
        assert_abs_diff_eq!(SlowStart::Off.factor(0.0, 1000.0), 1.0);
        assert_abs_diff_eq!(SlowStart::Square.factor(1500.0, 1000.0), 1.0);
    }

    #[test]
    fn linear_and_square_slow_starts_follow_their_profiles() {
        for (kind, at_half) in [
            (SlowStart::Linear, 150.0),
            (SlowStart::Square, 75.0),
            (SlowStart::Off, 300.0),
        ] {
            let p = profile(kind);
            let mut b = BlockDrive::new(BlockKind::Move, 1000.0, 300.0);
            let (speeds, end) = run(&mut b, &p, 20.0);
            assert_eq!(end, BlockStep::Finished, "{kind:?}");
            // Tick 25 is 500 ms into the 1000 ms ramp.
            assert_abs_diff_eq!(speeds[24], at_half, epsilon = 1e-9);
            assert_abs_diff_eq!(speeds[60], 300.0, epsilon = 1e-9);
            // Speeds never fall below the minimum nor rise above the set speed.
            assert!(speeds
                .iter()
                .all(|&v| (20.0 - 1e-9..=300.0 + 1e-9).contains(&v)));
            assert!(
                (b.progress - 1000.0).abs() <= 1.0,
                "{kind:?} progress {}",
                b.progress
            );
        }
    }

    #[test]
    fn slow_start_takes_longer_but_lands_on_the_distance() {
        let mut ticks = Vec::new();
        for kind in [SlowStart::Off, SlowStart::Linear, SlowStart::Square] {
            let mut b = BlockDrive::new(BlockKind::Move, -500.0, 200.0);
            let (speeds, end) = run(&mut b, &profile(kind), 15.0);
            assert_eq!(end, BlockStep::Finished);
            assert!(
                speeds.iter().all(|&v| v < 0.0),
                "backwards move drives backwards"
            );
            assert!((b.progress + 500.0).abs() <= 1.0);
            ticks.push(speeds.len());
        }
        // Linear ramp loses half the ramp time, square two thirds of it.
        assert!(ticks[0] < ticks[1] && ticks[1] < ticks[2], "{ticks:?}");
    }

    #[test]
    fn turns_drive_the_wheels_apart_in_the_right_sense() {
        let p = profile(SlowStart::Off);
        let mut b = BlockDrive::new(BlockKind::Turn, 90.0, 45.0);
        match b.tick(&p, 15.0, 0.0, 0.0) {
            BlockStep::Drive(w) => {
                // 45°/s about the centre = 45·π/180·129 mm/s per wheel; CCW: right forward.
                assert_abs_diff_eq!(w.right_mm_s, 45f64.to_radians() * 129.0, epsilon = 1e-9);
                assert_abs_diff_eq!(w.left_mm_s, -w.right_mm_s);
            }
            other => panic!("{other:?}"),
        }
        let (_, end) = run(&mut b, &p, 15.0);
        assert_eq!(end, BlockStep::Finished);
        assert!((b.progress - 90.0).abs() <= 1.0);
    }

    #[test]
    fn a_stuck_robot_times_out() {
        let p = profile(SlowStart::Linear);
        let mut b = BlockDrive::new(BlockKind::Move, 100.0, 100.0);
        let mut end = b.tick(&p, 15.0, 0.0, 0.0);
        for _ in 0..1000 {
            if !matches!(end, BlockStep::Drive(_)) {
                break;
            }
            end = b.tick(&p, 15.0, 0.0, 0.0);
        }
        assert_eq!(end, BlockStep::TimedOut);
        assert!(b.elapsed_ms > 3.0 * 1000.0 + 1000.0 + 2000.0);
    }
}
