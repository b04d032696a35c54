//! Movement trackers (report 5.3.4): turn the Create's odometry readings (distance packet 19 = mean arc
//! length of both wheels in mm, angle packet 20 = heading change in degrees, counter-clockwise) into a
//! pose in the floor frame, and emit each move for the maps.
//!
//! * `Raw` is the report's Raw Movement Tracker (5.3.4.1). Its Controller emits the distance signal and
//!   then the angle signal for every reading (Code 5-7), and the tracker appends a translation along the
//!   current heading and then a rotation to its transformation (Code 5-13). So within one reading it
//!   moves along the *old* heading, which is exact for straight motion and off by `d·Δθ/2` sideways
//!   per reading on a curve.
//! * `Arc` integrates the reading exactly, assuming the wheels ran at constant speeds during the
//!   reading: the robot moved on a circular arc of length `d` turning by `Δθ`, so it ends up along the
//!   chord of that arc, of length `d·sin(Δθ/2)/(Δθ/2)`, in the direction of the mid heading `θ + Δθ/2`.

use crate::geometry::{forward, normalize_deg, Pose};
use crate::config::{keys, Config};
use crate::odometry_error::{CalibrationKind, OdometryCalibration};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Which integration a tracker uses.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrackerKind {
    Raw,
    Arc,
}

impl TrackerKind {
    pub fn parse(name: &str) -> Result<Self, TrackerError> {
        match name.to_ascii_lowercase().as_str() {
            "raw" => Ok(TrackerKind::Raw),
            "arc" => Ok(TrackerKind::Arc),
            _ => Err(TrackerError::UnknownKind(name.to_string())),
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum TrackerError {
    #[error("unknown tracker kind {0:?}; allowed: \"raw\", \"arc\"")]
    UnknownKind(String),
}

/// One tracked move from one odometry reading, for the maps (heat trail, exploration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackerMove {
    pub from: Pose,
    pub to: Pose,
}

/// Moves kept for the maps if nobody drains them; older ones are dropped (the pose is still right).
const MAX_PENDING_MOVES: usize = 4096;

/// The Create's distance packet is an s16 in mm and its angle packet an s16 in degrees: a reading
/// beyond these bounds cannot come from the robot, and non-finite ones would poison the pose forever.
const MAX_READING_MM: f64 = 32768.0;
const MAX_READING_DEG: f64 = 32768.0;

/// The angle packet is an integer (toward zero) and the robot carries the fraction into the next read,
/// so after a turn the robot still holds up to a degree it has not reported, on the side it last
/// turned. Nothing says where in [0°, 1°) it is: its mean, half a degree, is the estimate (measured
/// on the emulator's traces it halves the heading error's short-term variance, 0.38 → 0.21 deg²).
const UNREAD_TURN_DEG: f64 = 0.5;
/// A corrected reading at least this large came from a non-zero packet (a whole degree, scaled by
/// the calibration by at most a third); smaller ones are the calibration's share of a straight move.
const WHOLE_DEGREE_READING_DEG: f64 = 0.5;

#[derive(Debug, Clone)]
pub struct MovementTracker {
    kind: TrackerKind,
    pose: Pose,
    moves: Vec<TrackerMove>,
    total_distance_mm: f64,
    rejected_readings: u32,
    calibration: Option<OdometryCalibration>,
    /// Whether readings come from the integer angle packet with its fraction carried (the Create),
    /// rather than fine-grained encoder counts (the Create 2).
    integer_angle: bool,
    /// The turn the robot has made but not reported yet (see `UNREAD_TURN_DEG`), deg; `pose()` adds
    /// it to the integrated heading. Never integrated: it is reported later and must not count twice.
    unread_turn_deg: f64,
}

/// The odometry calibration the `tracker.calibration` setting asks for. `auto` applies table 7-1
/// except when the robot's encoders are known to be exact (an emulator with noise off).
pub fn calibration_from_config(c: &Config, exact_encoders: bool) -> Option<OdometryCalibration> {
    match CalibrationKind::parse(c.choice(keys::TRACKER_CALIBRATION)) {
        Some(CalibrationKind::Auto) if exact_encoders => None,
        Some(CalibrationKind::Table7_1 | CalibrationKind::Auto) => {
            Some(OdometryCalibration::table_7_1(2.0 * c.f64(keys::ROBOT_WHEEL_OFFSET_MM)))
        }
        _ => None,
    }
}

impl MovementTracker {
    pub fn new(kind: TrackerKind, start: Pose) -> Self {
        MovementTracker {
            kind,
            pose: Pose {
                heading_deg: normalize_heading_deg(start.heading_deg),
                ..start
            },
            moves: Vec::new(),
            total_distance_mm: 0.0,
            rejected_readings: 0,
            calibration: None,
            integer_angle: false,
            unread_turn_deg: 0.0,
        }
    }

    /// `true` when the readings come from the integer angle packet (20) whose fraction the robot
    /// carries: the pose then includes the half degree the robot has most likely turned but not yet
    /// reported. Off by default (exact readings).
    pub fn set_integer_angle(&mut self, on: bool) {
        self.integer_angle = on;
        if !on {
            self.unread_turn_deg = 0.0;
        }
    }

    pub fn kind(&self) -> TrackerKind {
        self.kind
    }

    /// Switching keeps the current pose: only future readings are integrated differently.
    pub fn set_kind(&mut self, kind: TrackerKind) {
        self.kind = kind;
    }

    /// `None` takes readings as they come; otherwise [`corrected`](Self::corrected) undoes the
    /// encoders' bias before the caller integrates the reading with [`update`](Self::update).
    pub fn set_calibration(&mut self, calibration: Option<OdometryCalibration>) {
        self.calibration = calibration;
    }

    pub fn calibration(&self) -> Option<&OdometryCalibration> {
        self.calibration.as_ref()
    }

    /// The reading as the tracker integrates it: corrected by the calibration for the wheel speeds
    /// it was taken at, if there is one.
    pub fn corrected(&self, distance_mm: f64, angle_deg: f64, left_mm_s: f64, right_mm_s: f64) -> (f64, f64) {
        match &self.calibration {
            Some(c) => c.correct(distance_mm, angle_deg, left_mm_s, right_mm_s),
            None => (distance_mm, angle_deg),
        }
    }

    /// The pose integrated from the readings: what the controller steers by. It holds still while no
    /// reading comes, where the estimate below jumps by a degree when the turn reverses; steering by
    /// the estimate would chase that jump (a turn onto a heading then never settles).
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The best estimate of the pose: the integrated one with the turn the robot has most likely made
    /// but not yet reported. What the sensors' readings are placed with, and what the Core reports.
    pub fn estimate(&self) -> Pose {
        Pose { heading_deg: normalize_heading_deg(self.pose.heading_deg + self.unread_turn_deg), ..self.pose }
    }

    /// The turn made but not yet reported (the estimate less the integrated heading), deg.
    pub fn unread_turn_deg(&self) -> f64 {
        self.unread_turn_deg
    }

    pub fn total_distance_mm(&self) -> f64 {
        self.total_distance_mm
    }

    /// Readings ignored because they were not finite or outside the packets' s16 range.
    pub fn rejected_readings(&self) -> u32 {
        self.rejected_readings
    }

    pub fn reset(&mut self, pose: Pose) {
        self.pose = Pose {
            heading_deg: normalize_heading_deg(pose.heading_deg),
            ..pose
        };
        self.moves.clear();
        self.total_distance_mm = 0.0;
        self.unread_turn_deg = 0.0;
    }

    /// The robot is known to be at `pose` (it sits on the Home Base): the pose jumps there, the
    /// distance driven and the heat trail go on. Returns how far the tracked pose was off, mm and deg.
    pub fn reanchor(&mut self, pose: Pose) -> (f64, f64) {
        let off_mm = (self.pose.x_mm - pose.x_mm).hypot(self.pose.y_mm - pose.y_mm);
        let off_deg = normalize_heading_deg(self.estimate().heading_deg - pose.heading_deg).abs();
        // The robot still holds its unread fraction: the integrated heading is that much short of it.
        self.pose = Pose { heading_deg: normalize_heading_deg(pose.heading_deg - self.unread_turn_deg), ..pose };
        // A move across the jump would paint a trail the robot never drove.
        self.moves.clear();
        (off_mm, off_deg)
    }

    /// A localisation correction: turns the tracked heading by `heading_deg` and moves the position by
    /// (`dx_mm`, `dy_mm`). The distance driven stays and no move is emitted (the robot did not move).
    pub fn correct(&mut self, heading_deg: f64, dx_mm: f64, dy_mm: f64) {
        if heading_deg.is_finite() && dx_mm.is_finite() && dy_mm.is_finite() {
            self.pose = Pose {
                x_mm: self.pose.x_mm + dx_mm,
                y_mm: self.pose.y_mm + dy_mm,
                heading_deg: normalize_heading_deg(self.pose.heading_deg + heading_deg),
            };
        }
    }

    /// Integrates one odometry reading and returns the new estimate. Invalid readings are counted and
    /// ignored (the pose stays), never a panic.
    pub fn update(&mut self, distance_mm: f64, angle_deg: f64) -> Pose {
        let valid = distance_mm.is_finite()
            && angle_deg.is_finite()
            && distance_mm.abs() <= MAX_READING_MM
            && angle_deg.abs() <= MAX_READING_DEG;
        if !valid {
            self.rejected_readings = self.rejected_readings.saturating_add(1);
            return self.estimate();
        }
        if distance_mm == 0.0 && angle_deg == 0.0 {
            return self.estimate();
        }
        if self.integer_angle && angle_deg.abs() >= WHOLE_DEGREE_READING_DEG {
            self.unread_turn_deg = UNREAD_TURN_DEG.copysign(angle_deg);
        }
        let from = self.pose;
        let to = match self.kind {
            TrackerKind::Raw => raw_step(from, distance_mm, angle_deg),
            TrackerKind::Arc => arc_step(from, distance_mm, angle_deg),
        };
        self.pose = to;
        self.total_distance_mm += distance_mm.abs();
        if self.moves.len() >= MAX_PENDING_MOVES {
            self.moves.remove(0);
        }
        self.moves.push(TrackerMove { from, to });
        self.estimate()
    }

    /// The moves since the last call, oldest first.
    pub fn take_moves(&mut self) -> Vec<TrackerMove> {
        std::mem::take(&mut self.moves)
    }
}

/// The report's order (Code 5-7 then 5-13): translate along the current heading, then rotate.
fn raw_step(from: Pose, distance_mm: f64, angle_deg: f64) -> Pose {
    let ahead = forward(from.heading_deg) * distance_mm;
    Pose {
        x_mm: from.x_mm + ahead.x,
        y_mm: from.y_mm + ahead.y,
        heading_deg: normalize_heading_deg(from.heading_deg + angle_deg),
    }
}

/// Exact constant-curvature step: along the chord at the mid heading.
fn arc_step(from: Pose, distance_mm: f64, angle_deg: f64) -> Pose {
    let half_rad = angle_deg.to_radians() / 2.0;
    // sin(x)/x, with its series near 0 so straight moves lose no precision.
    let sinc = if half_rad.abs() < 1e-6 {
        1.0 - half_rad * half_rad / 6.0
    } else {
        half_rad.sin() / half_rad
    };
    let chord = forward(from.heading_deg + angle_deg / 2.0) * (distance_mm * sinc);
    Pose {
        x_mm: from.x_mm + chord.x,
        y_mm: from.y_mm + chord.y,
        heading_deg: normalize_heading_deg(from.heading_deg + angle_deg),
    }
}

/// Heading in (−180, 180]; readings are checked finite before they get here.
fn normalize_heading_deg(a: f64) -> f64 {
    let n = normalize_deg(a);
    if n.is_finite() {
        n
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    fn origin() -> Pose {
        Pose {
            x_mm: 1000.0,
            y_mm: 1000.0,
            heading_deg: 0.0,
        }
    }

    #[test]
    fn straight_moves_are_exact_for_both_kinds() {
        for kind in [TrackerKind::Raw, TrackerKind::Arc] {
            let mut t = MovementTracker::new(
                kind,
                Pose {
                    heading_deg: 90.0,
                    ..origin()
                },
            );
            for _ in 0..10 {
                t.update(10.0, 0.0);
            }
            // Heading 90° faces up the screen: y decreases.
            assert_abs_diff_eq!(t.pose().x_mm, 1000.0, epsilon = 1e-9);
            assert_abs_diff_eq!(t.pose().y_mm, 900.0, epsilon = 1e-9);
        }
    }

    #[test]
    fn arc_step_lands_on_the_circle() {
        // Quarter circle of radius 500 mm counter-clockwise in one reading, starting facing +x.
        // Centre is to the robot's left: (1000, 500); the end is at (1500, 500) facing 90°.
        let mut t = MovementTracker::new(TrackerKind::Arc, origin());
        let p = t.update(500.0 * std::f64::consts::FRAC_PI_2, 90.0);
        assert_abs_diff_eq!(p.x_mm, 1500.0, epsilon = 1e-9);
        assert_abs_diff_eq!(p.y_mm, 500.0, epsilon = 1e-9);
        assert_abs_diff_eq!(p.heading_deg, 90.0, epsilon = 1e-12);
    }

    #[test]
    fn raw_step_follows_the_old_heading() {
        let mut t = MovementTracker::new(TrackerKind::Raw, origin());
        let p = t.update(100.0, 30.0);
        assert_abs_diff_eq!(p.x_mm, 1100.0, epsilon = 1e-9);
        assert_abs_diff_eq!(p.y_mm, 1000.0, epsilon = 1e-9);
        assert_abs_diff_eq!(p.heading_deg, 30.0, epsilon = 1e-12);
    }

    #[test]
    fn arc_is_closer_than_raw_on_a_quarter_circle_with_coarse_readings() {
        // 9 readings of 10° each on a circle of radius 300 mm (centre to the left, at (1000, 700)):
        // the quarter ends at (1300, 700) facing 90°. A full circle would not do: Raw's regular
        // polygon closes on itself too.
        let step_mm = 300.0 * 10f64.to_radians();
        let mut raw = MovementTracker::new(TrackerKind::Raw, origin());
        let mut arc = MovementTracker::new(TrackerKind::Arc, origin());
        for _ in 0..9 {
            raw.update(step_mm, 10.0);
            arc.update(step_mm, 10.0);
        }
        let err = |p: Pose| ((p.x_mm - 1300.0).powi(2) + (p.y_mm - 700.0).powi(2)).sqrt();
        assert!(err(arc.pose()) < 1e-9, "arc error {}", err(arc.pose()));
        // Raw is off by about d·Δθ/2 per reading, sideways: clearly more than a millimetre here.
        assert!(err(raw.pose()) > 10.0, "raw error {}", err(raw.pose()));
    }

    #[test]
    fn invalid_readings_are_ignored_and_counted() {
        let mut t = MovementTracker::new(TrackerKind::Arc, origin());
        t.update(f64::NAN, 0.0);
        t.update(1e9, 0.0);
        t.update(0.0, f64::INFINITY);
        assert_eq!(t.pose(), origin());
        assert_eq!(t.rejected_readings(), 3);
        assert!(t.take_moves().is_empty());
    }

    #[test]
    fn moves_are_emitted_in_order_and_drained() {
        let mut t = MovementTracker::new(TrackerKind::Raw, origin());
        t.update(10.0, 0.0);
        t.update(0.0, 0.0); // no motion, no move
        t.update(10.0, 0.0);
        let m = t.take_moves();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].to, m[1].from);
        assert!(t.take_moves().is_empty());
        assert_abs_diff_eq!(t.total_distance_mm(), 20.0);
    }

    #[test]
    fn calibration_applies_only_when_set() {
        let mut t = MovementTracker::new(TrackerKind::Arc, origin());
        let step = |t: &mut MovementTracker| {
            let (d, a) = t.corrected(100.0, 0.0, 300.0, 300.0);
            t.update(d, a);
        };
        step(&mut t);
        assert_abs_diff_eq!(t.pose().x_mm, 1100.0, epsilon = 1e-9);
        t.set_calibration(Some(OdometryCalibration::table_7_1(258.0)));
        step(&mut t);
        // Table 7-1 at 300 mm/s: 2354 mm reported of 2983 mm driven.
        assert_abs_diff_eq!(t.pose().x_mm, 1200.0 + 100.0 * (2983.0 / 2354.0 - 1.0), epsilon = 1e-9);
    }

    /// The Create's angle packet: whole degrees toward zero, the fraction carried to the next read.
    fn angle_packet(acc_deg: &mut f64, turned_deg: f64) -> f64 {
        *acc_deg += turned_deg;
        let whole = acc_deg.trunc();
        *acc_deg -= whole;
        whole
    }

    #[test]
    fn the_unread_fraction_of_a_turn_is_allowed_for_with_integer_angles_only() {
        // A spin at 1.37° a frame (205.5° in all) then a stop, read through the packet: the tracker trails the true
        // heading by the carried fraction; with the allowance its error is the fraction less half a degree.
        let run = |integer: bool| {
            let mut t = MovementTracker::new(TrackerKind::Arc, origin());
            t.set_integer_angle(integer);
            let (mut acc, mut truth, mut err_sum, mut worst) = (0.0, 0.0, 0.0, 0.0f64);
            for k in 0..200 {
                let turned = if k < 150 { 1.37 } else { 0.0 };
                truth += turned;
                let p = t.update(0.0, angle_packet(&mut acc, turned));
                let e = normalize_deg(p.heading_deg - truth).abs();
                err_sum += e;
                worst = worst.max(e);
            }
            (err_sum / 200.0, worst)
        };
        let (mean_off, worst_off) = run(false);
        let (mean_on, worst_on) = run(true);
        // Without: the fraction, uniform in [0°, 1°) while turning (mean ≈ 0.5°), and 0.5° once stopped.
        assert!(mean_off > 0.4 && worst_off > 0.85, "{mean_off} {worst_off}");
        // With: within half a degree always, and much closer on average.
        assert!(worst_on <= 0.5 + 1e-9 && mean_on < 0.5 * mean_off, "{mean_on} {worst_on}");
        // Turning the other way flips the allowance; a re-anchor lands exactly where it is told.
        let mut t = MovementTracker::new(TrackerKind::Arc, origin());
        t.set_integer_angle(true);
        assert_abs_diff_eq!(t.update(0.0, 2.0).heading_deg, 2.5, epsilon = 1e-12);
        assert_abs_diff_eq!(t.update(0.0, -1.0).heading_deg, 0.5, epsilon = 1e-12);
        assert_abs_diff_eq!(t.update(50.0, 0.0).heading_deg, 0.5, epsilon = 1e-12); // a straight move keeps it
        assert_abs_diff_eq!(t.pose().heading_deg, 1.0, epsilon = 1e-12); // the controller's pose: the readings alone
        t.reanchor(Pose { heading_deg: 90.0, ..origin() });
        assert_abs_diff_eq!(t.estimate().heading_deg, 90.0, epsilon = 1e-12);
    }

    #[test]
    fn kind_names_parse() {
        assert_eq!(TrackerKind::parse("Arc"), Ok(TrackerKind::Arc));
        assert!(TrackerKind::parse("kalman")
            .unwrap_err()
            .to_string()
            .contains("\"raw\""));
    }

    proptest! {
        #[test]
        fn heading_stays_normalized(readings in proptest::collection::vec((-50.0f64..50.0, -40.0f64..40.0), 1..50)) {
            for kind in [TrackerKind::Raw, TrackerKind::Arc] {
                let mut t = MovementTracker::new(kind, origin());
                for (d, a) in &readings {
                    let p = t.update(*d, *a);
                    prop_assert!(p.heading_deg > -180.0 && p.heading_deg <= 180.0);
                }
            }
        }

        #[test]
        fn arc_reverses_exactly(d in -200.0f64..200.0, a in -90.0f64..90.0) {
            // Driving an arc and then the same arc backwards returns to the start.
            let mut t = MovementTracker::new(TrackerKind::Arc, origin());
            t.update(d, a);
            let p = t.update(-d, -a);
            prop_assert!((p.x_mm - 1000.0).abs() < 1e-6 && (p.y_mm - 1000.0).abs() < 1e-6);
        }

        #[test]
        fn step_length_never_exceeds_the_arc(d in -200.0f64..200.0, a in -180.0f64..180.0) {
            let mut t = MovementTracker::new(TrackerKind::Arc, origin());
            let p = t.update(d, a);
            let chord = ((p.x_mm - 1000.0).powi(2) + (p.y_mm - 1000.0).powi(2)).sqrt();
            prop_assert!(chord <= d.abs() + 1e-9);
        }
    }
}
