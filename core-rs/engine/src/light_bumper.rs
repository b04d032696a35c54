//! The Create 2's light bumper (packets 45–51): six infrared proximity sensors behind the front
//! bumper, left to right, each a signal 0–4095 (stronger = nearer) and a detection bit. emss gives it
//! the role the IR range finder has on the original Create — the controller's IR buffer, the tasks'
//! look-ahead and the robot map — with its own, much shorter, range model.
//!
//! The Create 2 OI specification gives the packets and their 0–4095 range but no distance curve, so
//! the curve is emss's model, one formula the emulator and the Core share: an inverse-square fall-off,
//! `signal = 4095 · (D0 / (d + D0))²` with `d` the gap from the bumper and D0 = [`HALF_SIGNAL_MM`]'s
//! scale, cut off beyond [`REACH_MM`] (a Roomba sees a wall a hand's width away, not farther). The
//! detection bit is set from [`DETECT_SIGNAL`] up.

/// The sensors' directions from straight ahead, degrees, counter-clockwise (left) positive, in packet
/// order: left, front left, center left, center right, front right, right.
pub const SENSOR_ANGLES_DEG: [f64; 6] = [65.0, 38.0, 12.0, -12.0, -38.0, -65.0];
/// The sensors sit on the bumper's edge, this far from the robot's centre, mm.
pub const BUMPER_RADIUS_MM: f64 = 165.0;
/// Farthest gap from the bumper that still gives a signal, mm.
pub const REACH_MM: f64 = 150.0;
/// The model's scale: at this gap the signal is a quarter of full scale, mm.
pub const HALF_SIGNAL_MM: f64 = 20.0;
pub const MAX_SIGNAL: u16 = 4095;
/// Packet 45's bit is set at and above this signal (≈ 85 mm with this model).
pub const DETECT_SIGNAL: u16 = 150;
/// The weakest signal the model gives inside its reach (at `REACH_MM`); fainter is read as nothing.
pub fn min_signal() -> u16 {
    mm_to_signal(REACH_MM)
}

/// The signal for an obstacle `gap_mm` from the bumper (0 when there is none within reach).
pub fn mm_to_signal(gap_mm: f64) -> u16 {
    if !gap_mm.is_finite() || gap_mm > REACH_MM {
        return 0;
    }
    let d = gap_mm.max(0.0);
    let s = f64::from(MAX_SIGNAL) * (HALF_SIGNAL_MM / (d + HALF_SIGNAL_MM)).powi(2);
    s.round().clamp(0.0, f64::from(MAX_SIGNAL)) as u16
}

/// The gap from the bumper for a signal, mm; `None` when the signal is fainter than anything inside
/// the reach (nothing seen).
pub fn signal_to_mm(signal: u16) -> Option<f64> {
    if signal == 0 || signal < min_signal() {
        return None;
    }
    let s = f64::from(signal.min(MAX_SIGNAL));
    Some((HALF_SIGNAL_MM * ((f64::from(MAX_SIGNAL) / s).sqrt() - 1.0)).clamp(0.0, REACH_MM))
}

/// Gaps for all six signals (packet order).
pub fn ranges_mm(signals: [u16; 6]) -> [Option<f64>; 6] {
    signals.map(signal_to_mm)
}

/// The surface point each sensor sees from `pose`, in the floor frame (`None`: nothing within reach).
pub fn seen_points(pose: crate::geometry::Pose, ranges: &[Option<f64>; 6]) -> [Option<nalgebra::Vector2<f64>>; 6] {
    let centre = nalgebra::Vector2::new(pose.x_mm, pose.y_mm);
    std::array::from_fn(|i| {
        let gap = ranges[i].filter(|g| g.is_finite() && *g >= 0.0 && *g <= REACH_MM)?;
        Some(centre + crate::geometry::forward(pose.heading_deg + SENSOR_ANGLES_DEG[i]) * (BUMPER_RADIUS_MM + gap))
    })
}

/// What stands in the robot's way, as a forward range finder would report it: of the points the six
/// sensors see, those inside the corridor the body sweeps driving straight on (no farther to the side
/// than its radius), each as its distance along the heading beyond the body's front; the nearest. A
/// wall alongside, seen by a side sensor, is not in the way.
pub fn ahead_mm(ranges: &[Option<f64>; 6]) -> Option<f64> {
    let r = BUMPER_RADIUS_MM;
    SENSOR_ANGLES_DEG
        .iter()
        .zip(ranges)
        .filter_map(|(a, gap)| {
            let reach = r + (*gap)?;
            let (along, side) = (reach * a.to_radians().cos(), reach * a.to_radians().sin().abs());
            // Measured from the front of the body on the heading, as the range finder measures (at a
            // side offset the curved front is a little further back, so this errs on the near side).
            (side <= r).then(|| (along - r).max(0.0))
        })
        .min_by(f64::total_cmp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_sensor_sees_its_point_on_its_own_side() {
        // Gap 100 mm on the right sensor (−65°) and 50 mm on the front left (38°), robot at the origin
        // facing +x: the points 265 mm and 215 mm from the centre along those bearings, worked by hand.
        // The floor frame's y points down (`geometry`), so the robot's right is +y.
        let gaps = [None, Some(50.0), None, None, None, Some(100.0)];
        let p = seen_points(crate::geometry::Pose::default(), &gaps);
        let right = p[5].expect("right sensor");
        let front_left = p[1].expect("front left sensor");
        assert!((right.x - 111.99).abs() < 0.01 && (right.y - 240.17).abs() < 0.01, "{right:?}");
        assert!((front_left.x - 169.42).abs() < 0.01 && (front_left.y + 132.37).abs() < 0.01, "{front_left:?}");
        assert_eq!(p.iter().flatten().count(), 2);
        // Facing 90° (up the screen, −y) the right sensor looks toward +x; a gap beyond the reach is nothing.
        let turned = seen_points(crate::geometry::Pose { heading_deg: 90.0, ..Default::default() }, &[None, None, None, None, None, Some(100.0)]);
        let r = turned[5].expect("right sensor");
        assert!((r.x - 240.17).abs() < 0.01 && (r.y + 111.99).abs() < 0.01, "{r:?}");
        assert!(seen_points(crate::geometry::Pose::default(), &[Some(REACH_MM + 1.0); 6]).iter().all(Option::is_none));
    }

    #[test]
    fn the_model_is_inverse_square_and_its_inverse_round_trips() {
        assert_eq!(mm_to_signal(0.0), 4095);
        assert_eq!(mm_to_signal(20.0), 1024); // a quarter of 4095, rounded
        assert_eq!(mm_to_signal(150.1), 0);
        assert_eq!(mm_to_signal(f64::INFINITY), 0);
        for gap in [0.0, 5.0, 30.0, 60.0, 100.0, 149.0] {
            let back = signal_to_mm(mm_to_signal(gap)).unwrap();
            // Rounding the signal costs at most a millimetre or so at the far end.
            assert!((back - gap).abs() < 1.5, "{gap} → {back}");
        }
        assert_eq!(signal_to_mm(0), None);
        assert_eq!(signal_to_mm(min_signal() - 1), None);
        // The detection threshold sits at about 85 mm.
        let at = signal_to_mm(DETECT_SIGNAL).unwrap();
        assert!((80.0..90.0).contains(&at), "{at}");
    }

    #[test]
    fn ahead_is_what_lies_in_the_swept_corridor() {
        // A wall square ahead, 60 mm from the front: the ±12° sensors see it 60/cos12 + a little
        // from the bumper edge; ahead_mm gives back the 60 mm from the front.
        let front = 60.0;
        let gap = |a: f64| (BUMPER_RADIUS_MM + front) / a.to_radians().cos() - BUMPER_RADIUS_MM;
        let r = [None, None, Some(gap(12.0)), Some(gap(-12.0)), None, None];
        let got = ahead_mm(&r).unwrap();
        assert!((got - front).abs() < 1e-9, "{got}");
        // A wall alongside on the left, 20 mm from the body: the front-left sensor (38°) sees it
        // ((185 − 165·sin 38°) / sin 38° from the bumper), the left one too; neither is in the way.
        let side = |a: f64| (185.0 - BUMPER_RADIUS_MM * a.to_radians().sin()) / a.to_radians().sin();
        let r = [Some(side(65.0)), Some(side(38.0)), None, None, None, None];
        assert!(r[1].unwrap() < REACH_MM);
        assert_eq!(ahead_mm(&r), None);
        assert_eq!(ahead_mm(&[None; 6]), None);
    }
}
