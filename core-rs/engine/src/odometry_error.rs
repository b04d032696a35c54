//! The Create's odometry error, measured (report 7.2, table 7-1): the wheel encoders under-report the
//! distance driven, the more so the faster the wheels turn (0.97 of the truth at 20 mm/s, 0.79 at
//! 300 mm/s). The emulator uses this to make its encoders lie like the real ones; the movement tracker
//! uses it to undo the lie (its calibration), which is what a robot would do with a measured bias.

use serde::{Deserialize, Serialize};

/// Table 7-1 as (speed_mm_s, distance_reported_mm, actual_distance_mm). Checked against
/// `core-rs/data/odometry_accuracy_table_7_1.csv` by `tests::table_matches_csv`.
pub const TABLE_7_1: [(f64, f64, f64); 35] = [
    (20.0, 103.0, 111.0),
    (20.0, 200.0, 210.0),
    (20.0, 403.0, 416.0),
    (20.0, 504.0, 519.0),
    (20.0, 1002.0, 1025.0),
    (40.0, 111.0, 122.0),
    (40.0, 207.0, 223.0),
    (40.0, 409.0, 430.0),
    (40.0, 506.0, 528.0),
    (40.0, 1009.0, 1036.0),
    (60.0, 118.0, 140.0),
    (60.0, 201.0, 229.0),
    (60.0, 411.0, 438.0),
    (60.0, 515.0, 544.0),
    (60.0, 1019.0, 1057.0),
    (80.0, 104.0, 132.0),
    (80.0, 215.0, 240.0),
    (80.0, 411.0, 430.0),
    (80.0, 522.0, 539.0),
    (80.0, 1026.0, 1030.0),
    (100.0, 130.0, 163.0),
    (100.0, 230.0, 260.0),
    (100.0, 401.0, 428.0),
    (100.0, 502.0, 528.0),
    (100.0, 1010.0, 1031.0),
    (150.0, 151.0, 205.0),
    (150.0, 203.0, 254.0),
    (150.0, 412.0, 461.0),
    (150.0, 513.0, 564.0),
    (150.0, 1033.0, 1082.0),
    (300.0, 106.0, 318.0),
    (300.0, 214.0, 312.0),
    (300.0, 429.0, 535.0),
    (300.0, 535.0, 643.0),
    (300.0, 1070.0, 1175.0),
];

/// Reported / actual distance for each measured speed: Σ reported / Σ actual over that speed's runs
/// (the aggregate under-reporting, 0.97 at 20 mm/s down to 0.79 at 300 mm/s).
pub fn fitted_ratios() -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    for &(v, rep, act) in TABLE_7_1.iter() {
        match out.last_mut() {
            Some(last) if last.0 == v => {
                last.1 += rep;
                last.2 += act;
            }
            _ => out.push((v, rep, act)),
        }
    }
    out.into_iter().map(|(v, rep, act)| (v, rep / act)).collect()
}

/// The fitted ratio at `speed_mm_s` (magnitude), linear between the measured speeds and held
/// constant outside 20…300 mm/s.
pub fn ratio_at(ratios: &[(f64, f64)], speed_mm_s: f64) -> f64 {
    let v = speed_mm_s.abs();
    let (Some(first), Some(last)) = (ratios.first(), ratios.last()) else { return 1.0 };
    if v <= first.0 {
        return first.1;
    }
    if v >= last.0 {
        return last.1;
    }
    for w in ratios.windows(2) {
        let ((v0, r0), (v1, r1)) = (w[0], w[1]);
        if v >= v0 && v <= v1 {
            return r0 + (v - v0) / (v1 - v0) * (r1 - r0);
        }
    }
    1.0
}

/// Which correction the movement tracker applies to the odometry readings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CalibrationKind {
    /// Table 7-1's unless the robot is an emulator with exact encoders (the Core is told which).
    Auto,
    /// Readings taken as they are (the report's trackers).
    None,
    /// Each wheel's share of a reading divided by table 7-1's ratio at that wheel's speed.
    Table7_1,
}

impl CalibrationKind {
    pub const NAMES: [&'static str; 3] = ["auto", "none", "table_7_1"];

    pub fn parse(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "auto" => Some(CalibrationKind::Auto),
            "none" => Some(CalibrationKind::None),
            "table_7_1" => Some(CalibrationKind::Table7_1),
            _ => None,
        }
    }
}

/// Undoes the speed-dependent under-reporting of table 7-1 on one reading.
///
/// A reading is the mean wheel travel `d` and the heading change `Δθ`, so each wheel's own travel is
/// recoverable: `left = d − Δθ·b/2`, `right = d + Δθ·b/2` (b = wheel base). Each is divided by the
/// ratio at its wheel's speed and the two are recombined. This matters most for the heading: on a
/// curve the faster outer wheel under-reports more than the inner one, so uncorrected readings turn the
/// tracked pose less than the robot turned, and that error grows without bound.
#[derive(Debug, Clone, PartialEq)]
pub struct OdometryCalibration {
    wheel_base_mm: f64,
    ratios: Vec<(f64, f64)>,
}

impl OdometryCalibration {
    pub fn table_7_1(wheel_base_mm: f64) -> Self {
        OdometryCalibration {
            wheel_base_mm,
            ratios: fitted_ratios(),
        }
    }

    /// The corrected `(distance_mm, angle_deg)` of a reading taken while the wheels ran at
    /// `left_mm_s` / `right_mm_s`. Non-finite input comes back unchanged for the tracker to reject.
    pub fn correct(&self, distance_mm: f64, angle_deg: f64, left_mm_s: f64, right_mm_s: f64) -> (f64, f64) {
        let half_turn_mm = angle_deg.to_radians() * self.wheel_base_mm / 2.0;
        let left = (distance_mm - half_turn_mm) / ratio_at(&self.ratios, left_mm_s);
        let right = (distance_mm + half_turn_mm) / ratio_at(&self.ratios, right_mm_s);
        if !(left.is_finite() && right.is_finite()) {
            return (distance_mm, angle_deg);
        }
        ((left + right) / 2.0, ((right - left) / self.wheel_base_mm).to_degrees())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = include_str!("../../data/odometry_accuracy_table_7_1.csv");

    #[test]
    fn table_matches_csv() {
        let rows: Vec<Vec<f64>> = CSV
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|c| c.trim().parse().expect("numeric")).collect())
            .collect();
        assert_eq!(rows.len(), TABLE_7_1.len());
        for (row, &(v, rep, act)) in rows.iter().zip(TABLE_7_1.iter()) {
            assert_eq!((row[0], row[2], row[3]), (v, rep, act));
            assert_eq!(row[7 - 1], act - rep, "actual_error_mm column");
        }
    }

    #[test]
    fn fitted_ratios_follow_the_table() {
        let r = fitted_ratios();
        assert_eq!(r.len(), 7);
        // Independently: at 300 mm/s the runs reported 2354 mm of 2983 mm driven.
        assert!((ratio_at(&r, 300.0) - 2354.0 / 2983.0).abs() < 1e-12);
        assert!((ratio_at(&r, 20.0) - 2212.0 / 2281.0).abs() < 1e-12);
        assert!((ratio_at(&r, 500.0) - ratio_at(&r, 300.0)).abs() < 1e-12, "held beyond the table");
        let mid = ratio_at(&r, 225.0);
        assert!(mid < ratio_at(&r, 150.0) && mid > ratio_at(&r, 300.0));
    }

    #[test]
    fn calibration_restores_table_7_1_distances() {
        // The 300 mm/s runs: 2354 mm reported of 2983 mm driven, straight.
        let c = OdometryCalibration::table_7_1(258.0);
        let (d, a) = c.correct(2354.0, 0.0, 300.0, 300.0);
        assert!((d - 2983.0).abs() < 1e-9, "{d}");
        assert_eq!(a, 0.0);
        // Backwards the same.
        let (d, _) = c.correct(-2354.0, 0.0, -300.0, -300.0);
        assert!((d + 2983.0).abs() < 1e-9);
    }

    #[test]
    fn calibration_restores_a_turn_in_place_and_a_curve() {
        let b = 258.0;
        let c = OdometryCalibration::table_7_1(b);
        let r = fitted_ratios();
        // Turn in place at 150 mm/s: both wheels under-report by the 150 mm/s ratio, so does the angle.
        let reported = 90.0 * ratio_at(&r, 150.0);
        let (d, a) = c.correct(0.0, reported, -150.0, 150.0);
        assert!(d.abs() < 1e-9 && (a - 90.0).abs() < 1e-9, "{d} {a}");
        // A curve with wheels at 100 and 300 mm/s for one second: true travel 100 and 300 mm.
        let (l, rt) = (100.0 * ratio_at(&r, 100.0), 300.0 * ratio_at(&r, 300.0));
        let (d, a) = c.correct((l + rt) / 2.0, ((rt - l) / b).to_degrees(), 100.0, 300.0);
        assert!((d - 200.0).abs() < 1e-9, "{d}");
        assert!((a - (200.0 / b).to_degrees()).abs() < 1e-9, "{a}");
    }

    #[test]
    fn calibration_names_parse() {
        assert_eq!(CalibrationKind::parse("TABLE_7_1"), Some(CalibrationKind::Table7_1));
        assert_eq!(CalibrationKind::parse("none"), Some(CalibrationKind::None));
        assert_eq!(CalibrationKind::parse("kalman"), None);
    }
}
