//! Differential steering by a system of weights (report 4.5.2, planned there but never built).
//!
//! A channel W[vL, vR] starts at (0, 0); each weight is an independent function of the channel value
//! and its own inputs, applied in order. Values stay in [0, 1] (collision avoidance may push vL
//! below 0 down to −1 to spin away) until the last weight scales them to mm/s. Every weight's
//! before/after is kept so the UI can show each contribution for the current tick.
//!
//! Two deliberate departures from the report's draft formulas, both to meet its own stated cases:
//! - Orientation: the report writes vL + (−α/180) and vR + α/180 "divided by 1" and says a target
//!   straight behind gives vL = 0, vR = 1; from (1, 1) the sums are (0, 2), so the division must be
//!   a normalisation. We divide both by max(1, vL, vR), which leaves α = 0 at (1, 1) and gives
//!   (0, 1) at α = 180.
//! - Joystick: the report's right-wheel term keeps `(1 − λ)·vL` — a typo; it is `(1 − λ)·vR`.

use serde::Serialize;

/// The channel value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Channel {
    pub v_left: f64,
    pub v_right: f64,
}

/// One weight of the chain.
pub trait Weight {
    fn name(&self) -> &'static str;
    fn apply(&self, v: Channel) -> Channel;
}

/// w1: "we just want to drive with full speed".
#[derive(Debug, Clone, Copy)]
pub struct FullSpeed;
impl Weight for FullSpeed {
    fn name(&self) -> &'static str {
        "full_speed"
    }
    fn apply(&self, v: Channel) -> Channel {
        Channel { v_left: v.v_left + 1.0, v_right: v.v_right + 1.0 }
    }
}

/// w2: orient toward the next navigation point. `alpha_deg` in (−180, 180] is the angle from the
/// robot's heading to the point, counter-clockwise positive (point to the left → speed up the right).
#[derive(Debug, Clone, Copy)]
pub struct Orientation {
    pub alpha_deg: f64,
}
impl Weight for Orientation {
    fn name(&self) -> &'static str {
        "orientation"
    }
    fn apply(&self, v: Channel) -> Channel {
        let a = if self.alpha_deg.is_finite() { crate::geometry::normalize_deg(self.alpha_deg) } else { 0.0 };
        // −180 and 180 are the same direction; the report's range is (−180, 180].
        let a = if a <= -180.0 { 180.0 } else { a };
        let l = v.v_left - a / 180.0;
        let r = v.v_right + a / 180.0;
        let norm = 1.0f64.max(l).max(r);
        Channel { v_left: l / norm, v_right: r / norm }
    }
}

/// Not in the report: near a navigation point, take away forward speed in proportion to how far the
/// point is off to the side, so the robot turns on the spot instead of orbiting it. Pure orientation
/// steering has a fixed point: circling a point that sits inside the turning circle with α ≈ 90°.
/// `closeness` is 1 at the point and 0 from the slow-down distance on.
#[derive(Debug, Clone, Copy)]
pub struct Approach {
    pub alpha_deg: f64,
    pub closeness: f64,
}
impl Weight for Approach {
    fn name(&self) -> &'static str {
        "approach"
    }
    fn apply(&self, v: Channel) -> Channel {
        let c = if self.closeness.is_finite() { self.closeness.clamp(0.0, 1.0) } else { 0.0 };
        let a = if self.alpha_deg.is_finite() { self.alpha_deg.abs().min(180.0) } else { 0.0 };
        let k = (c * a / 45.0).min(1.0);
        let mean = (v.v_left + v.v_right) / 2.0;
        Channel { v_left: v.v_left - k * mean, v_right: v.v_right - k * mean }
    }
}

/// w3: steer left away from an obstacle ahead; `s_collision_mm` = s_max when nothing is seen.
#[derive(Debug, Clone, Copy)]
pub struct CollisionAvoidance {
    pub s_collision_mm: f64,
    pub s_max_mm: f64,
}
impl Weight for CollisionAvoidance {
    fn name(&self) -> &'static str {
        "collision_avoidance"
    }
    fn apply(&self, v: Channel) -> Channel {
        let ratio = if self.s_max_mm > 0.0 && self.s_collision_mm.is_finite() {
            (self.s_collision_mm / self.s_max_mm).clamp(0.0, 1.0)
        } else {
            1.0
        };
        Channel { v_left: (v.v_left - (1.0 - ratio)).max(-1.0), v_right: v.v_right }
    }
}

/// w4: joystick override. `on` is λ; `x`, `y` the yoke in [−1, 1] (x right, y forward).
#[derive(Debug, Clone, Copy)]
pub struct Joystick {
    pub on: bool,
    pub x: f64,
    pub y: f64,
}
impl Weight for Joystick {
    fn name(&self) -> &'static str {
        "joystick"
    }
    fn apply(&self, v: Channel) -> Channel {
        let lambda = if self.on { 1.0 } else { 0.0 };
        let x = if self.x.is_finite() { self.x.clamp(-1.0, 1.0) } else { 0.0 };
        let y = if self.y.is_finite() { self.y.clamp(-1.0, 1.0) } else { 0.0 };
        Channel {
            v_left: lambda * ((1.0 + x) * y) + (1.0 - lambda) * v.v_left,
            // The report has (1 − λ)·vL here; the right wheel keeps its own value.
            v_right: lambda * ((1.0 - x) * y) + (1.0 - lambda) * v.v_right,
        }
    }
}

/// w5: the emergency-stop kill bit ε.
#[derive(Debug, Clone, Copy)]
pub struct EmergencyStop {
    pub engaged: bool,
}
impl Weight for EmergencyStop {
    fn name(&self) -> &'static str {
        "emergency_stop"
    }
    fn apply(&self, v: Channel) -> Channel {
        let k = if self.engaged { 0.0 } else { 1.0 };
        Channel { v_left: v.v_left * k, v_right: v.v_right * k }
    }
}

/// w6: scale to the controller's speed v_max (mm/s).
#[derive(Debug, Clone, Copy)]
pub struct MaxSpeed {
    pub v_max_mm_s: f64,
}
impl Weight for MaxSpeed {
    fn name(&self) -> &'static str {
        "max_speed"
    }
    fn apply(&self, v: Channel) -> Channel {
        let m = if self.v_max_mm_s.is_finite() { self.v_max_mm_s } else { 0.0 };
        Channel { v_left: v.v_left * m, v_right: v.v_right * m }
    }
}

/// One weight's effect on the channel this tick.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contribution {
    pub weight: &'static str,
    pub before: Channel,
    pub after: Channel,
}

/// Runs the chain from (0, 0) and returns the output with every weight's contribution.
pub fn evaluate(chain: &[&dyn Weight]) -> (Channel, Vec<Contribution>) {
    let mut v = Channel::default();
    let mut contributions = Vec::with_capacity(chain.len());
    for w in chain {
        let after = w.apply(v);
        contributions.push(Contribution { weight: w.name(), before: v, after });
        v = after;
    }
    (v, contributions)
}

/// The report's six-weight draft system (figure 4-10) for given inputs.
#[derive(Debug, Clone, Copy)]
pub struct WeightInputs {
    pub alpha_deg: f64,
    pub s_collision_mm: f64,
    pub s_max_mm: f64,
    pub joystick: Option<(f64, f64)>,
    pub emergency_stop: bool,
    pub v_max_mm_s: f64,
}

pub fn report_system(i: &WeightInputs) -> (Channel, Vec<Contribution>) {
    let (jx, jy) = i.joystick.unwrap_or((0.0, 0.0));
    evaluate(&[
        &FullSpeed,
        &Orientation { alpha_deg: i.alpha_deg },
        &CollisionAvoidance { s_collision_mm: i.s_collision_mm, s_max_mm: i.s_max_mm },
        &Joystick { on: i.joystick.is_some(), x: jx, y: jy },
        &EmergencyStop { engaged: i.emergency_stop },
        &MaxSpeed { v_max_mm_s: i.v_max_mm_s },
    ])
}

/// The chain the Weighted task runs: the report's six with [`Approach`] after orientation.
pub fn task_system(i: &WeightInputs, closeness: f64) -> (Channel, Vec<Contribution>) {
    let (jx, jy) = i.joystick.unwrap_or((0.0, 0.0));
    evaluate(&[
        &FullSpeed,
        &Orientation { alpha_deg: i.alpha_deg },
        &Approach { alpha_deg: i.alpha_deg, closeness },
        &CollisionAvoidance { s_collision_mm: i.s_collision_mm, s_max_mm: i.s_max_mm },
        &Joystick { on: i.joystick.is_some(), x: jx, y: jy },
        &EmergencyStop { engaged: i.emergency_stop },
        &MaxSpeed { v_max_mm_s: i.v_max_mm_s },
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(alpha: f64) -> WeightInputs {
        WeightInputs { alpha_deg: alpha, s_collision_mm: 800.0, s_max_mm: 800.0, joystick: None, emergency_stop: false, v_max_mm_s: 1.0 }
    }

    #[test]
    fn target_ahead_gives_equal_speeds() {
        let (v, _) = report_system(&inputs(0.0));
        assert_eq!((v.v_left, v.v_right), (1.0, 1.0));
    }

    #[test]
    fn target_behind_gives_left_zero_right_one_before_scaling() {
        for a in [180.0, -180.0] {
            let (v, c) = report_system(&inputs(a));
            assert_eq!((v.v_left, v.v_right), (0.0, 1.0), "alpha {a}");
            assert_eq!(c[1].after, Channel { v_left: 0.0, v_right: 1.0 });
        }
    }

    #[test]
    fn orientation_turns_toward_the_target_side() {
        // Target 90° to the left (counter-clockwise): the right wheel is faster, so the robot turns left.
        let (v, _) = report_system(&inputs(90.0));
        assert!(v.v_right > v.v_left && v.v_right <= 1.0 && v.v_left >= 0.0);
        let (w, _) = report_system(&inputs(-90.0));
        assert!((w.v_left - v.v_right).abs() < 1e-12 && (w.v_right - v.v_left).abs() < 1e-12);
    }

    #[test]
    fn emergency_bit_gives_zero_whatever_else() {
        let mut i = inputs(37.0);
        i.emergency_stop = true;
        i.joystick = Some((0.5, 1.0));
        i.s_collision_mm = 100.0;
        i.v_max_mm_s = 500.0;
        let (v, c) = report_system(&i);
        assert_eq!((v.v_left, v.v_right), (0.0, 0.0));
        assert_eq!(c.len(), 6);
        assert_eq!(c[4].weight, "emergency_stop");
    }

    #[test]
    fn collision_steers_left_harder_when_closer() {
        let mut far = inputs(0.0);
        far.s_collision_mm = 600.0;
        let mut near = far;
        near.s_collision_mm = 100.0;
        let (f, _) = report_system(&far);
        let (n, _) = report_system(&near);
        assert_eq!(f.v_right, 1.0);
        assert!((f.v_left - 0.75).abs() < 1e-12);
        assert!(n.v_left < f.v_left);
    }

    #[test]
    fn joystick_overrides_and_right_wheel_keeps_its_own_value() {
        // Joystick off with an asymmetric channel: vR must stay vR (the report's typo would copy vL).
        let j = Joystick { on: false, x: 0.3, y: 0.7 };
        let out = j.apply(Channel { v_left: 0.2, v_right: 0.9 });
        assert_eq!(out, Channel { v_left: 0.2, v_right: 0.9 });
        // Joystick on: full forward, right yoke → left wheel faster (turn clockwise/right).
        let mut i = inputs(120.0);
        i.joystick = Some((0.5, 1.0));
        let (v, _) = report_system(&i);
        assert_eq!((v.v_left, v.v_right), (1.5, 0.5));
    }

    #[test]
    fn approach_turns_on_the_spot_when_close_and_is_neutral_when_far_or_ahead() {
        let i = inputs(90.0);
        let (far, _) = task_system(&i, 0.0);
        let (report, _) = report_system(&i);
        assert_eq!(far, report);
        let (near, _) = task_system(&i, 1.0);
        assert!((near.v_left + near.v_right).abs() < 1e-12 && near.v_right > 0.0, "{near:?}");
        let (ahead, _) = task_system(&inputs(0.0), 1.0);
        assert_eq!((ahead.v_left, ahead.v_right), (1.0, 1.0));
    }

    #[test]
    fn max_speed_scales_last() {
        let mut i = inputs(0.0);
        i.v_max_mm_s = 300.0;
        let (v, c) = report_system(&i);
        assert_eq!((v.v_left, v.v_right), (300.0, 300.0));
        assert_eq!(c[5].before, Channel { v_left: 1.0, v_right: 1.0 });
    }
}
