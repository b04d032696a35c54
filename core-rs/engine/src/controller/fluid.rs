//! Fluid Drive (report 5.3.3.2): two joystick yokes to wheel speeds.
//!
//! The report's formula is `wheel_L = y·max − x·max`, `wheel_R = y·max + x·max`, so its yoke x > 0
//! turns counter-clockwise (left). Taken literally it exceeds the wheel limit when both yokes are
//! deflected (x = y = 1 asks for 0 and 2·max), and at y = 0 it spins at full `x·max`, which a hand on
//! a touch joystick cannot hold still or centre exactly; the report says in-place rotation is not
//! supported. The improved mapping here keeps the formula's blend but (1) treats a nearly centred
//! forward yoke as centred and then turns in place at its own, gentler turn speed, (2) scales both
//! wheels together when one would exceed the limit, so the curve's radius is kept, and (3) ignores a
//! small dead band around the centre of each yoke.
//!
//! The Core's joystick uses screen conventions, x > 0 = right, y > 0 = forward; it passes
//! `yoke_x = −x` to the report's formula so pushing right turns clockwise.

use crate::kinematics::WheelSpeeds;
use serde::{Deserialize, Serialize};

/// The report's formula exactly, no limits (yoke x > 0 turns counter-clockwise).
pub fn report_wheel_speeds(yoke_x: f64, yoke_y: f64, speed_max_mm_s: f64) -> WheelSpeeds {
    WheelSpeeds {
        left_mm_s: yoke_y * speed_max_mm_s - yoke_x * speed_max_mm_s,
        right_mm_s: yoke_y * speed_max_mm_s + yoke_x * speed_max_mm_s,
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FluidSettings {
    /// FLUIDDRIVECONTROLLER_SPEED: wheel speed at full forward yoke.
    pub speed_mm_s: f64,
    /// Wheel speed (each wheel, opposite senses) at full sideways yoke with the forward yoke centred.
    pub turn_speed_mm_s: f64,
    /// Yoke values with |v| below this count as 0.
    pub dead_band: f64,
    /// false: the report's formula (clamped to the wheel limit); true: the improved mapping.
    pub turn_in_place: bool,
    pub max_wheel_mm_s: f64,
}

/// Joystick (x right, y forward, each −1..=1) to wheel speeds by the chosen mapping.
pub fn joystick_wheel_speeds(x_right: f64, y_forward: f64, s: &FluidSettings) -> WheelSpeeds {
    let yoke_x = -x_right;
    if !s.turn_in_place {
        return clamp_each(
            report_wheel_speeds(yoke_x, y_forward, s.speed_mm_s),
            s.max_wheel_mm_s,
        );
    }
    let x = dead_band(yoke_x, s.dead_band);
    let y = dead_band(y_forward, s.dead_band);
    if y == 0.0 {
        // Forward yoke centred: rotate about the centre; yoke_x > 0 is counter-clockwise.
        let w = x * s.turn_speed_mm_s;
        return scale_to_limit(
            WheelSpeeds {
                left_mm_s: -w,
                right_mm_s: w,
            },
            s.max_wheel_mm_s,
        );
    }
    scale_to_limit(report_wheel_speeds(x, y, s.speed_mm_s), s.max_wheel_mm_s)
}

/// Rescales the dead band's outside to the full range so the yoke still reaches ±1.
fn dead_band(v: f64, band: f64) -> f64 {
    let band = band.clamp(0.0, 0.9);
    if v.abs() <= band {
        0.0
    } else {
        v.signum() * (v.abs() - band) / (1.0 - band)
    }
}

fn clamp_each(w: WheelSpeeds, limit: f64) -> WheelSpeeds {
    WheelSpeeds {
        left_mm_s: w.left_mm_s.clamp(-limit, limit),
        right_mm_s: w.right_mm_s.clamp(-limit, limit),
    }
}

/// Scales both wheels by the same factor so the faster one is at the limit; keeps the turn radius.
pub fn scale_to_limit(w: WheelSpeeds, limit: f64) -> WheelSpeeds {
    let m = w.left_mm_s.abs().max(w.right_mm_s.abs());
    if m <= limit || m == 0.0 {
        return w;
    }
    let k = limit / m;
    WheelSpeeds {
        left_mm_s: w.left_mm_s * k,
        right_mm_s: w.right_mm_s * k,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    fn settings(turn_in_place: bool) -> FluidSettings {
        FluidSettings {
            speed_mm_s: 400.0,
            turn_speed_mm_s: 120.0,
            dead_band: 0.05,
            turn_in_place,
            max_wheel_mm_s: 500.0,
        }
    }

    #[test]
    fn report_formula_values() {
        // wheel_L = y·max − x·max, wheel_R = y·max + x·max (report 5.3.3.2).
        let w = report_wheel_speeds(0.25, 0.5, 400.0);
        assert_abs_diff_eq!(w.left_mm_s, 100.0);
        assert_abs_diff_eq!(w.right_mm_s, 300.0);
        let w = report_wheel_speeds(-0.5, -1.0, 200.0);
        assert_abs_diff_eq!(w.left_mm_s, -100.0);
        assert_abs_diff_eq!(w.right_mm_s, -300.0);
    }

    #[test]
    fn report_mode_is_the_formula_clamped() {
        // Joystick right 0.25 = yoke_x −0.25: left faster, clockwise.
        let w = joystick_wheel_speeds(0.25, 0.5, &settings(false));
        assert_abs_diff_eq!(w.left_mm_s, 300.0);
        assert_abs_diff_eq!(w.right_mm_s, 100.0);
        let w = joystick_wheel_speeds(-1.0, 1.0, &settings(false));
        assert_abs_diff_eq!(w.right_mm_s, 500.0); // 800 asked, clamped
        assert_abs_diff_eq!(w.left_mm_s, 0.0);
    }

    #[test]
    fn centred_forward_yoke_turns_in_place_at_the_turn_speed() {
        let w = joystick_wheel_speeds(1.0, 0.0, &settings(true));
        assert_abs_diff_eq!(w.left_mm_s, 120.0);
        assert_abs_diff_eq!(w.right_mm_s, -120.0);
        // A trembling hand (y inside the dead band) still turns in place, both wheels opposite.
        let w = joystick_wheel_speeds(-0.5, 0.03, &settings(true));
        assert!(w.left_mm_s < 0.0 && w.right_mm_s > 0.0);
        assert_abs_diff_eq!(w.left_mm_s + w.right_mm_s, 0.0);
        // Fully centred: stands still.
        assert_eq!(
            joystick_wheel_speeds(0.02, -0.02, &settings(true)),
            WheelSpeeds::default()
        );
    }

    #[test]
    fn improved_mapping_keeps_the_curve_when_saturating() {
        let w = joystick_wheel_speeds(-0.5, 1.0, &settings(true));
        // Unlimited: yoke_x 0.5 (after the dead band 0.4737), y 1 → L 210.5, R 589.5 → scaled to 500.
        assert_abs_diff_eq!(w.right_mm_s, 500.0, epsilon = 1e-9);
        let x = (0.5 - 0.05) / 0.95;
        assert_abs_diff_eq!(
            w.left_mm_s / w.right_mm_s,
            (1.0 - x) / (1.0 + x),
            epsilon = 1e-9
        );
    }

    proptest! {
        #[test]
        fn never_beyond_the_wheel_limit(x in -1.0f64..=1.0, y in -1.0f64..=1.0, tip in proptest::bool::ANY) {
            let w = joystick_wheel_speeds(x, y, &settings(tip));
            prop_assert!(w.left_mm_s.abs() <= 500.0 + 1e-9 && w.right_mm_s.abs() <= 500.0 + 1e-9);
        }

        #[test]
        fn pushing_right_never_turns_counter_clockwise(x in 0.1f64..=1.0, y in -1.0f64..=1.0) {
            for tip in [false, true] {
                let w = joystick_wheel_speeds(x, y, &settings(tip));
                prop_assert!(w.left_mm_s >= w.right_mm_s);
            }
        }
    }
}
