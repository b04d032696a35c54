//! The Create's built-in demos as its own firmware runs them: Cover (135, Demo 0), Cover and Dock
//! (143, Demo 1) and Spot (134, Demo 2). The OI manual: the robot is in Passive while a demo runs and
//! the demo drives the wheels; Start, Safe, Full or Demo 255 stop it.
//!
//! A demo is a small state machine stepped by the physics at every sub-step (≤ 15 ms). It sees only
//! what the robot senses — bumps, cliffs, packet 17 as the robot receives it — and its own wheel
//! odometry (the wheel travel of each step); never the true pose or the base's position. The emulator
//! ends it on a wheel drop, an empty pack or a charger (docking); the demo ends itself when it is done.
//!
//! - **Cover**: straight at [`COVER_SPEED_MM_S`]; a bump or a cliff backs off [`BACK_OFF_MM`] and turns
//!   away by a pseudo-random angle in [`BOUNCE_MIN_DEG`]…[`BOUNCE_MAX_DEG`] (the emulator's seeded
//!   PCG, so a run is the same for a seed), away from the side that touched.
//! - **Spot**: a spiral turning left whose radius grows from [`SPOT_START_RADIUS_MM`] by
//!   [`SPOT_PITCH_MM`] a turn to [`SPOT_MAX_RADIUS_MM`], then shrinks back the same way. With a whole
//!   number of turns out and in the wheel path sums to zero (the tent-shaped radius has no first
//!   Fourier component), so the spot ends where it began. A bump or a cliff ends it early.
//! - **Cover and Dock**: Cover until packet 17 shows the Home Base, then home on the beams. The two
//!   buoys say which side of the base's centre line the robot is on (`home_base`: red is the base's
//!   left, green its right, both on the line), never which way the robot faces, so homing has two
//!   steps. *Seek*: an outward spiral (from [`SEEK_START_RADIUS_MM`], [`SEEK_PITCH_MM`] a turn),
//!   which crosses any straight line nearby whatever the heading, until both buoys are seen or the
//!   colour flips. *Follow*: red alone → turn left, green alone → turn right, both → straight,
//!   slower once the force field is seen. That rule is stable only for a robot heading towards the
//!   base (heading away, the same turn takes it further into the colour until it has turned round),
//!   so it needs no sense of direction. Nothing received after being on the line means it left the
//!   beams heading away: it turns round. One colour for [`SIDE_LIMIT_MM`] seeks again; nothing
//!   received for [`LOST_LIMIT_MM`] of travel goes back to covering. A bump (or a stall) backs off
//!   [`HOME_BACK_OFF_MM`], turns a little at random and tries again. The emulator's charger check
//!   ends the demo on the contacts.
//!
//! The demo's odometry is the wheels' travel as driven (what the encoders turn through), not the
//! noisy distance/angle packets; a demo never reads the true pose.
//!
//! Demo numbers (136): 0 Cover, 1 Cover and Dock, 2 Spot; 3–9 (Mouse, Figure Eight, Wimp, Home, Tag,
//! Pachelbel, Banjo) and undefined numbers are refused (ignored and counted); 255 stops a demo.

use std::f64::consts::PI;

use rand::Rng;
use rand_pcg::Pcg64;

use crate::home_base::{IR_FORCE_FIELD, IR_GREEN_BUOY, IR_HOME_BASE, IR_NOTHING, IR_RED_BUOY};
use emss_engine::kinematics::WheelSpeeds;

/// Cover's straight-line speed, mm/s.
pub(crate) const COVER_SPEED_MM_S: f64 = 250.0;
/// Speed backing off an obstacle, mm/s, and how far, mm.
pub(crate) const BACK_OFF_SPEED_MM_S: f64 = 150.0;
pub(crate) const BACK_OFF_MM: f64 = 80.0;
/// Each wheel's speed turning in place, mm/s.
pub(crate) const TURN_SPEED_MM_S: f64 = 150.0;
/// Range of Cover's turn away from an obstacle, degrees.
pub(crate) const BOUNCE_MIN_DEG: f64 = 45.0;
pub(crate) const BOUNCE_MAX_DEG: f64 = 180.0;

/// Spot's speed along its spiral, mm/s.
pub(crate) const SPOT_SPEED_MM_S: f64 = 200.0;
/// Spot's spiral: first and largest radius, and growth per turn, mm ((1000 − 100) / 180 = 5 turns).
pub(crate) const SPOT_START_RADIUS_MM: f64 = 100.0;
pub(crate) const SPOT_MAX_RADIUS_MM: f64 = 1000.0;
pub(crate) const SPOT_PITCH_MM: f64 = 180.0;

/// Homing: speed in the buoys' beams and once the force field is seen, mm/s, and how much faster
/// the outer wheel turns when the robot steers towards the centre line, mm/s.
pub(crate) const HOME_SPEED_MM_S: f64 = 150.0;
pub(crate) const HOME_STEER_MM_S: f64 = 60.0;
pub(crate) const FIELD_SPEED_MM_S: f64 = 80.0;
pub(crate) const FIELD_STEER_MM_S: f64 = 30.0;
/// Homing: back-off after a bump, mm, and the largest random turn before trying again, degrees.
pub(crate) const HOME_BACK_OFF_MM: f64 = 500.0;
pub(crate) const HOME_RETRY_TURN_MAX_DEG: f64 = 30.0;
/// Homing: travel without any Home Base signal after which the robot covers again, mm.
pub(crate) const LOST_LIMIT_MM: f64 = 2500.0;
/// Homing: travel in one buoy's colour, after having been on the line, after which the robot seeks
/// the line again, mm.
pub(crate) const SIDE_LIMIT_MM: f64 = 1500.0;
/// Seeking the centre line: the spiral's first and largest radius and its growth per turn, mm.
pub(crate) const SEEK_START_RADIUS_MM: f64 = 300.0;
pub(crate) const SEEK_MAX_RADIUS_MM: f64 = 1500.0;
pub(crate) const SEEK_PITCH_MM: f64 = 300.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DemoKind {
    Cover,
    CoverAndDock,
    Spot,
}

impl DemoKind {
    /// The demo a Demo (136) number names, or None for one the emulator refuses.
    pub(crate) fn from_number(n: u8) -> Option<DemoKind> {
        match n {
            0 => Some(DemoKind::Cover),
            1 => Some(DemoKind::CoverAndDock),
            2 => Some(DemoKind::Spot),
            _ => None,
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            DemoKind::Cover => "cover",
            DemoKind::CoverAndDock => "cover and dock",
            DemoKind::Spot => "spot",
        }
    }
}

/// What the demo senses this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Senses {
    pub bump_left: bool,
    pub bump_right: bool,
    /// Any cliff sensor on the left half (left, front left) or the right half.
    pub cliff_left: bool,
    pub cliff_right: bool,
    /// Packet 17 as the robot receives it.
    pub ir_byte: u8,
    /// The wheel motors' overcurrent (packet 14): the last step was blocked. Backing into something
    /// behind (the bumper covers only the front) shows only this way.
    pub stalled: bool,
}

/// The demo's wish for this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Step {
    Drive(WheelSpeeds),
    Done,
}

/// Which side of the base's centre line the beams put the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    /// Red buoy alone: the base's left.
    BaseLeft,
    /// Green buoy alone: the base's right.
    BaseRight,
    /// Both buoys: on the centre line.
    Centre,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Cover: straight ahead.
    Straight,
    /// Reverse this much further, mm, then turn by `then_turn_deg` (counter-clockwise positive).
    BackOff { left_mm: f64, then_turn_deg: f64 },
    /// Turn in place this much further, degrees (sign: the direction).
    Turn { left_deg: f64 },
    /// Homing, the centre line not found yet: an outward spiral (heading turned so far, rad) until
    /// the buoys say the robot is on the line or has crossed it; `lost_mm` as in `Home`.
    Seek { turned_rad: f64, lost_mm: f64 },
    /// Follow the centre line; `lost_mm` is the travel since the last signal, `side_mm` since the
    /// robot was last on the line.
    Home { lost_mm: f64, side_mm: f64 },
    /// Spot's spiral; `turned_rad` is the heading change so far (own odometry).
    Spiral { turned_rad: f64 },
}

#[derive(Debug, Clone)]
pub(crate) struct Demo {
    kind: DemoKind,
    phase: Phase,
    wheel_base_mm: f64,
    /// Homing (Cover and Dock once it has seen the base): a finished turn or back-off returns here.
    homing: bool,
    /// Homing has been on the centre line (or crossed it) since it last started seeking.
    line_found: bool,
    last_side: Option<Side>,
}

fn drive(left_mm_s: f64, right_mm_s: f64) -> Step {
    Step::Drive(WheelSpeeds::new(left_mm_s, right_mm_s))
}

/// A Home Base code (240–254), not a remote's (129–143) or nothing (255).
fn is_home_base(ir: u8) -> bool {
    ir != IR_NOTHING && ir & IR_HOME_BASE == IR_HOME_BASE
}

impl Demo {
    pub(crate) fn new(kind: DemoKind, wheel_base_mm: f64) -> Demo {
        let phase = match kind {
            DemoKind::Spot => Phase::Spiral { turned_rad: 0.0 },
            DemoKind::Cover | DemoKind::CoverAndDock => Phase::Straight,
        };
        Demo { kind, phase, wheel_base_mm, homing: false, line_found: false, last_side: None }
    }

    pub(crate) fn kind(&self) -> DemoKind {
        self.kind
    }

    /// Whether Cover and Dock has seen the base and is homing on it.
    #[cfg(test)]
    pub(crate) fn homing(&self) -> bool {
        self.homing
    }

    /// The wheels' travel in the last step, mm (what the encoders count): the demo's own odometry.
    pub(crate) fn record(&mut self, left_mm: f64, right_mm: f64) {
        let distance_mm = (left_mm + right_mm) / 2.0;
        let turned_rad = (right_mm - left_mm) / self.wheel_base_mm;
        match &mut self.phase {
            Phase::Straight => {}
            Phase::BackOff { left_mm, .. } => *left_mm -= distance_mm.abs(),
            Phase::Turn { left_deg } => {
                // Counts down towards 0 from either sign.
                let d = turned_rad.to_degrees();
                *left_deg = if *left_deg > 0.0 { (*left_deg - d).max(0.0) } else { (*left_deg - d).min(0.0) };
            }
            Phase::Seek { turned_rad: t, lost_mm } => {
                *t += turned_rad.abs();
                *lost_mm += distance_mm.abs();
            }
            Phase::Home { lost_mm, side_mm } => {
                *lost_mm += distance_mm.abs();
                *side_mm += distance_mm.abs();
            }
            Phase::Spiral { turned_rad: t } => *t += turned_rad,
        }
    }

    /// The wheels this step from what the robot senses; `rng` is the emulator's seeded generator.
    pub(crate) fn step(&mut self, s: &Senses, rng: &mut Pcg64) -> Step {
        if self.kind == DemoKind::CoverAndDock && !self.homing && is_home_base(s.ir_byte) {
            self.homing = true;
            self.phase = Phase::Seek { turned_rad: 0.0, lost_mm: 0.0 };
        }
        let touched = s.bump_left || s.bump_right || s.cliff_left || s.cliff_right || s.stalled;
        match self.phase {
            Phase::Spiral { turned_rad } => {
                if touched {
                    return Step::Done;
                }
                self.spiral(turned_rad)
            }
            Phase::Straight => {
                if touched {
                    let magnitude = rng.random_range(BOUNCE_MIN_DEG..=BOUNCE_MAX_DEG);
                    let left_side = s.bump_left || s.cliff_left;
                    let right_side = s.bump_right || s.cliff_right;
                    // Turn away from the side that touched: right (clockwise, negative) after a
                    // left contact; either way, at random, after a head-on one.
                    let sign = match (left_side, right_side) {
                        (true, false) => -1.0,
                        (false, true) => 1.0,
                        _ => {
                            if rng.random_bool(0.5) {
                                1.0
                            } else {
                                -1.0
                            }
                        }
                    };
                    self.phase = Phase::BackOff { left_mm: BACK_OFF_MM, then_turn_deg: sign * magnitude };
                    return self.step_phase();
                }
                drive(COVER_SPEED_MM_S, COVER_SPEED_MM_S)
            }
            Phase::BackOff { then_turn_deg, .. } => {
                if s.stalled {
                    // Backed into something: stop backing and turn.
                    self.phase = Phase::BackOff { left_mm: 0.0, then_turn_deg };
                }
                self.step_phase()
            }
            Phase::Turn { .. } => self.step_phase(),
            Phase::Seek { .. } | Phase::Home { .. } => {
                if touched {
                    let turn = rng.random_range(-HOME_RETRY_TURN_MAX_DEG..=HOME_RETRY_TURN_MAX_DEG);
                    self.phase = Phase::BackOff { left_mm: HOME_BACK_OFF_MM, then_turn_deg: turn };
                    return self.step_phase();
                }
                self.home(s.ir_byte)
            }
        }
    }

    /// Back-off and turn: they need no sensing (backing and turning in place touch nothing new for a
    /// round body; the Create has no cliff sensors at the back).
    fn step_phase(&mut self) -> Step {
        match self.phase {
            Phase::BackOff { left_mm, then_turn_deg } => {
                if left_mm > 0.0 {
                    return drive(-BACK_OFF_SPEED_MM_S, -BACK_OFF_SPEED_MM_S);
                }
                self.phase = Phase::Turn { left_deg: then_turn_deg };
                self.step_phase()
            }
            Phase::Turn { left_deg } => {
                if left_deg > 0.0 {
                    drive(-TURN_SPEED_MM_S, TURN_SPEED_MM_S)
                } else if left_deg < 0.0 {
                    drive(TURN_SPEED_MM_S, -TURN_SPEED_MM_S)
                } else {
                    self.phase = match (self.homing, self.line_found) {
                        (false, _) => Phase::Straight,
                        (true, true) => Phase::Home { lost_mm: 0.0, side_mm: 0.0 },
                        (true, false) => Phase::Seek { turned_rad: 0.0, lost_mm: 0.0 },
                    };
                    drive(0.0, 0.0)
                }
            }
            _ => drive(0.0, 0.0),
        }
    }

    fn spiral(&mut self, turned_rad: f64) -> Step {
        let turns_out = (SPOT_MAX_RADIUS_MM - SPOT_START_RADIUS_MM) / SPOT_PITCH_MM;
        let out_rad = 2.0 * PI * turns_out;
        if turned_rad >= 2.0 * out_rad {
            return Step::Done;
        }
        // Radius grows with the heading turned, then shrinks symmetrically: r = a + p/2π · θ.
        let along = if turned_rad < out_rad { turned_rad } else { 2.0 * out_rad - turned_rad };
        let r = SPOT_START_RADIUS_MM + SPOT_PITCH_MM / (2.0 * PI) * along.max(0.0);
        let half = self.wheel_base_mm / 2.0;
        // A left turn of radius r at speed v: each wheel at v · (r ∓ half) / r.
        drive(SPOT_SPEED_MM_S * (r - half) / r, SPOT_SPEED_MM_S * (r + half) / r)
    }

    fn home(&mut self, ir: u8) -> Step {
        let (lost_mm, side_mm) = match self.phase {
            Phase::Seek { lost_mm, .. } => (lost_mm, 0.0),
            Phase::Home { lost_mm, side_mm } => (lost_mm, side_mm),
            _ => (0.0, 0.0),
        };
        if !is_home_base(ir) {
            if lost_mm > LOST_LIMIT_MM {
                // Lost the beams for good: cover until they appear again.
                self.homing = false;
                self.line_found = false;
                self.last_side = None;
                self.phase = Phase::Straight;
                return drive(COVER_SPEED_MM_S, COVER_SPEED_MM_S);
            }
            if self.line_found && self.last_side == Some(Side::Centre) {
                // It left the beams along the centre line, so heading away from the base: turn round.
                self.last_side = None;
                self.phase = Phase::Turn { left_deg: 180.0 };
                return self.step_phase();
            }
        }
        let red = ir & IR_RED_BUOY != 0 && is_home_base(ir);
        let green = ir & IR_GREEN_BUOY != 0 && is_home_base(ir);
        let field = ir & IR_FORCE_FIELD != 0 && is_home_base(ir);
        let side = match (red, green) {
            (true, true) => Some(Side::Centre),
            (true, false) => Some(Side::BaseLeft),
            (false, true) => Some(Side::BaseRight),
            // Nothing, or the force field alone (close, beside the base beyond the buoys): the last
            // buoy says which side.
            (false, false) => self.last_side,
        };
        // On the line, or straight from one colour to the other (it crossed the line between two
        // steps): from now on follow it.
        let crossed = matches!((self.last_side, side), (Some(Side::BaseLeft), Some(Side::BaseRight)) | (Some(Side::BaseRight), Some(Side::BaseLeft)));
        if side == Some(Side::Centre) || crossed {
            self.line_found = true;
        }
        if red || green {
            self.last_side = side;
        }
        let signal = is_home_base(ir);
        if !self.line_found {
            let turned_rad = match self.phase {
                Phase::Seek { turned_rad, .. } => turned_rad,
                _ => 0.0,
            };
            self.phase = Phase::Seek { turned_rad, lost_mm: if signal { 0.0 } else { lost_mm } };
            return self.seek(turned_rad, side);
        }
        if side != Some(Side::Centre) && side_mm > SIDE_LIMIT_MM {
            // Followed a colour too long without reaching the line: seek it again.
            self.line_found = false;
            self.phase = Phase::Seek { turned_rad: 0.0, lost_mm: 0.0 };
            return self.seek(0.0, side);
        }
        self.phase = Phase::Home {
            lost_mm: if signal { 0.0 } else { lost_mm },
            side_mm: if side == Some(Side::Centre) { 0.0 } else { side_mm },
        };
        if field {
            self.steer(side, FIELD_SPEED_MM_S, FIELD_STEER_MM_S)
        } else {
            self.steer(side, HOME_SPEED_MM_S, HOME_STEER_MM_S)
        }
    }

    /// An outward spiral, r = start + pitch/2π · θ: a straight line (the centre line) at any
    /// distance is crossed within a few turns, whatever the robot's heading. It turns the way the
    /// colour says the line is if the robot faced the base.
    fn seek(&self, turned_rad: f64, side: Option<Side>) -> Step {
        let r = (SEEK_START_RADIUS_MM + SEEK_PITCH_MM / (2.0 * PI) * turned_rad).min(SEEK_MAX_RADIUS_MM);
        let half = self.wheel_base_mm / 2.0;
        let (inner, outer) = (HOME_SPEED_MM_S * (r - half) / r, HOME_SPEED_MM_S * (r + half) / r);
        match side {
            Some(Side::BaseRight) => drive(outer, inner),
            _ => drive(inner, outer),
        }
    }

    /// Red alone: the base's left, which is the robot's right while it faces the base, so the line
    /// is to its left: turn left (right wheel faster). Green alone: the mirror. Unknown: turn left.
    fn steer(&self, side: Option<Side>, v: f64, dv: f64) -> Step {
        match side {
            Some(Side::Centre) => drive(v, v),
            Some(Side::BaseLeft) | None => drive(v - dv, v + dv),
            Some(Side::BaseRight) => drive(v + dv, v - dv),
        }
    }
}

/// Packet 40's word for a pair of wheel speeds, as if the demo had sent Drive: 0x8000 straight,
/// ∓1 turning in place, otherwise the centre's turning radius (left positive), within ±2000 mm.
pub(crate) fn radius_word(w: WheelSpeeds, wheel_base_mm: f64) -> i16 {
    let (l, r) = (w.left_mm_s, w.right_mm_s);
    if (r - l).abs() < 1e-9 {
        return i16::MIN;
    }
    if (r + l).abs() < 1e-9 {
        return if r > l { 1 } else { -1 };
    }
    let radius = wheel_base_mm / 2.0 * (r + l) / (r - l);
    radius.round().clamp(-2000.0, 2000.0) as i16
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn radius_words_match_drive() {
        let b = 258.0;
        assert_eq!(radius_word(WheelSpeeds::new(200.0, 200.0), b), i16::MIN);
        assert_eq!(radius_word(WheelSpeeds::new(-150.0, 150.0), b), 1);
        assert_eq!(radius_word(WheelSpeeds::new(150.0, -150.0), b), -1);
        // The OI manual's example: 500 mm radius at −200 mm/s is left −148.4, right −251.6.
        assert_eq!(radius_word(WheelSpeeds::new(-148.4, -251.6), b), 500);
        assert_eq!(radius_word(WheelSpeeds::new(100.0, 101.0), b), 2000, "clamped");
    }

    #[test]
    fn demo_numbers() {
        assert_eq!(DemoKind::from_number(0), Some(DemoKind::Cover));
        assert_eq!(DemoKind::from_number(1), Some(DemoKind::CoverAndDock));
        assert_eq!(DemoKind::from_number(2), Some(DemoKind::Spot));
        assert_eq!(DemoKind::from_number(3), None);
        assert_eq!(DemoKind::from_number(9), None);
    }

    #[test]
    fn homing_steers_by_the_buoys() {
        let mut rng = Pcg64::seed_from_u64(1);
        let mut d = Demo::new(DemoKind::CoverAndDock, 258.0);
        let senses = |ir| Senses { ir_byte: ir, ..Senses::default() };
        assert_eq!(d.step(&senses(255), &mut rng), drive(COVER_SPEED_MM_S, COVER_SPEED_MM_S));
        assert!(!d.homing());
        // First sight, red alone (248): seek the line on a spiral turning left (right wheel faster).
        let Step::Drive(w) = d.step(&senses(248), &mut rng) else { panic!("drives") };
        assert!(d.homing());
        assert!(w.right_mm_s > w.left_mm_s && (w.linear_mm_s() - HOME_SPEED_MM_S).abs() < 1e-9, "{w:?}");
        // On the line (252): follow it. Then red alone: turn left; green alone: right; + field slow.
        assert_eq!(d.step(&senses(252), &mut rng), drive(150.0, 150.0));
        assert_eq!(d.step(&senses(248), &mut rng), drive(90.0, 210.0));
        assert_eq!(d.step(&senses(244), &mut rng), drive(210.0, 90.0));
        assert_eq!(d.step(&senses(252), &mut rng), drive(150.0, 150.0));
        assert_eq!(d.step(&senses(254), &mut rng), drive(80.0, 80.0));
        // The field alone after green: still the base's right.
        d.step(&senses(246), &mut rng);
        assert_eq!(d.step(&senses(242), &mut rng), drive(110.0, 50.0));
    }

    #[test]
    fn spot_turns_a_whole_number_of_turns() {
        let turns = (SPOT_MAX_RADIUS_MM - SPOT_START_RADIUS_MM) / SPOT_PITCH_MM;
        assert_eq!(turns, 5.0, "the spiral returns to its start only for whole turns");
    }
}
