//! The Sharp GP2D12 IR range finder on the Create's cargo-bay analog input (report 3.4.5, table 7-2).
//!
//! Distances here are **from the sensor** — the table's `actual_distance_mm`. The report measured from
//! the robot's front (`distance_measured_mm`) and the sensor sits [`SENSOR_OFFSET_MM`] = 75 mm behind
//! it, so actual = measured + 75. (The signal's peak, 542 ≈ 2.65 V at 75 mm, is where the GP2D12's
//! datasheet puts its maximum, which confirms that the actual column is the sensor's own distance.)
//! Use [`analog_to_front_mm`] for the gap between the robot's front and the obstacle.
//!
//! The table has 19 points, so 18 interpolation intervals; with the two open ends (closer than the
//! table → the nearest tabulated distance, fainter than the table → nothing seen) that is the report's
//! "linear piecewise function of 20 intervals".

/// How far the sensor sits behind the robot's front edge, mm (table 7-2's `sensor_offset_mm`).
pub const SENSOR_OFFSET_MM: f64 = 75.0;
/// Beyond this distance measured from the front the sensor is no longer reliable and the emulated one
/// saturates (report 3.1.3: "can detect objects up to 80 cm away").
pub const SATURATION_MEASURED_MM: f64 = 800.0;
/// The same limit from the sensor: 875 mm.
pub const SATURATION_ACTUAL_MM: f64 = SATURATION_MEASURED_MM + SENSOR_OFFSET_MM;

/// Table 7-2 as (distance_measured_mm, analog_signal), distance increasing, signal decreasing.
/// `tests::table_matches_csv` checks it against `core-rs/data/ir_range_finder_table_7_2.csv`.
pub const TABLE_7_2: [(f64, u16); 19] = [
    (0.0, 542),
    (20.0, 534),
    (40.0, 466),
    (50.0, 429),
    (60.0, 396),
    (80.0, 354),
    (100.0, 320),
    (150.0, 254),
    (200.0, 212),
    (250.0, 183),
    (300.0, 162),
    (350.0, 146),
    (400.0, 126),
    (500.0, 110),
    (600.0, 98),
    (700.0, 90),
    (800.0, 82),
    (900.0, 78),
    (1000.0, 75),
];

/// The analog value the emulated sensor reports for anything at or beyond [`SATURATION_ACTUAL_MM`].
pub const SATURATED_ANALOG: u16 = 82;

/// Distance from the sensor (mm) for a packet-33 reading, or `None` when the signal is fainter than
/// the table's farthest point (75: nothing within about a metre). Readings stronger than the nearest
/// point (542) mean the obstacle is at or inside the sensor's nearest tabulated distance (75 mm).
pub fn analog_to_mm(analog: u16) -> Option<f64> {
    let (near_mm, near_a) = TABLE_7_2[0];
    let (_, far_a) = TABLE_7_2[TABLE_7_2.len() - 1];
    if analog >= near_a {
        return Some(near_mm + SENSOR_OFFSET_MM);
    }
    if analog < far_a {
        return None;
    }
    for pair in TABLE_7_2.windows(2) {
        let ((d0, a0), (d1, a1)) = (pair[0], pair[1]);
        if analog <= a0 && analog >= a1 {
            let t = f64::from(a0 - analog) / f64::from(a0 - a1);
            return Some(d0 + t * (d1 - d0) + SENSOR_OFFSET_MM);
        }
    }
    None // unreachable for a monotonic table; kept so a bad table cannot panic
}

/// Gap between the robot's front edge and the obstacle (mm) for a packet-33 reading: [`analog_to_mm`]
/// less the 75 mm sensor offset.
pub fn analog_to_front_mm(analog: u16) -> Option<f64> {
    analog_to_mm(analog).map(|mm| mm - SENSOR_OFFSET_MM)
}

/// The packet-33 value the sensor gives for an obstacle `actual_mm` from the sensor: the inverse of
/// [`analog_to_mm`], rounded to the 10-bit integer the Create sends. Saturates at
/// [`SATURATED_ANALOG`] beyond 875 mm (800 mm from the front), and for no obstacle at all (NaN or ∞).
pub fn mm_to_analog(actual_mm: f64) -> u16 {
    if !actual_mm.is_finite() || actual_mm >= SATURATION_ACTUAL_MM {
        return SATURATED_ANALOG;
    }
    let measured = actual_mm - SENSOR_OFFSET_MM;
    if measured <= TABLE_7_2[0].0 {
        return TABLE_7_2[0].1;
    }
    for pair in TABLE_7_2.windows(2) {
        let ((d0, a0), (d1, a1)) = (pair[0], pair[1]);
        if measured >= d0 && measured <= d1 {
            let t = (measured - d0) / (d1 - d0);
            let a = f64::from(a0) + t * (f64::from(a1) - f64::from(a0));
            return a.round() as u16;
        }
    }
    SATURATED_ANALOG
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const CSV: &str = include_str!("../../data/ir_range_finder_table_7_2.csv");

    fn csv_rows() -> Vec<Vec<f64>> {
        CSV.lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|c| c.trim().parse::<f64>().expect("numeric csv cell")).collect())
            .collect()
    }

    #[test]
    fn table_matches_csv() {
        let rows = csv_rows();
        assert_eq!(rows.len(), TABLE_7_2.len());
        for (row, &(measured, analog)) in rows.iter().zip(TABLE_7_2.iter()) {
            assert_eq!(row[0], measured);
            assert_eq!(row[1], SENSOR_OFFSET_MM, "sensor offset column");
            assert_eq!(row[2], measured + SENSOR_OFFSET_MM, "actual = measured + offset");
            assert_eq!(row[3], f64::from(analog));
            assert_eq!(row[4], 1000.0 - f64::from(analog), "reverse_analog = 1000 − analog");
        }
    }

    #[test]
    fn tabulated_points_map_both_ways() {
        for &(measured, analog) in TABLE_7_2.iter() {
            let actual = measured + SENSOR_OFFSET_MM;
            assert_eq!(analog_to_mm(analog), Some(actual), "analog {analog}");
            assert_eq!(analog_to_front_mm(analog), Some(measured));
            let expected = if measured <= SATURATION_MEASURED_MM { analog } else { SATURATED_ANALOG };
            assert_eq!(mm_to_analog(actual), expected, "actual {actual} mm");
        }
    }

    #[test]
    fn interpolates_between_points_and_handles_the_ends() {
        // Half-way between (100 mm, 320) and (150 mm, 254): 287 → 125 mm measured, 200 mm actual.
        assert_eq!(analog_to_mm(287), Some(200.0));
        assert_eq!(mm_to_analog(200.0), 287);
        assert_eq!(analog_to_mm(1023), Some(75.0));
        assert_eq!(analog_to_mm(74), None);
        assert_eq!(analog_to_mm(0), None);
        assert_eq!(mm_to_analog(10.0), 542);
        assert_eq!(mm_to_analog(5000.0), SATURATED_ANALOG);
        assert_eq!(mm_to_analog(f64::INFINITY), SATURATED_ANALOG);
        assert_eq!(mm_to_analog(f64::NAN), SATURATED_ANALOG);
    }

    proptest! {
        /// Within the sensor's range the round trip loses at most half a count of the local slope.
        #[test]
        fn round_trip_within_quantisation(actual in 75.0f64..875.0) {
            let a = mm_to_analog(actual);
            let back = analog_to_mm(a).expect("in range");
            // Steepest mm per count in the table is (100 mm / 8 counts) between 700 and 800 measured.
            prop_assert!((back - actual).abs() <= 6.25 + 1e-9, "{actual} -> {a} -> {back}");
        }

        /// Nearer obstacles never give a weaker signal.
        #[test]
        fn monotonic(a in 0.0f64..1200.0, b in 0.0f64..1200.0) {
            let (near, far) = if a < b { (a, b) } else { (b, a) };
            prop_assert!(mm_to_analog(near) >= mm_to_analog(far));
        }

        #[test]
        fn never_panics(analog in any::<u16>()) {
            let _ = analog_to_mm(analog);
        }
    }
}
