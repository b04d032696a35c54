//! Walls as landmarks: the position half of the wall localisation.
//!
//! Once the heading sits on the wall grid, every wall line runs along one of the grid's two axes and
//! has an offset across it. The first sighting of a wall is kept as a landmark (axis, offset, extent,
//! and the side the robot saw it from). A later line on the same axis and side, overlapping the
//! landmark's extent and within `GATE_MM` of its offset, is the same wall seen again: the difference
//! of offsets is how far the tracked position has drifted across that wall, and part of it is taken
//! back. Two walls' worth of sightings on different axes pin the position in both directions. A
//! sighting that could be two landmarks is ambiguous and ignored; one that matches none starts a new
//! landmark.
//!
//! Beside the corrections, an honest figure of how far off the position may be: a variance per grid
//! axis that grows with the distance driven and shrinks when a landmark is seen again, but never below
//! what that landmark itself carries (a landmark made from a drifted pose holds the robot at that
//! drift: docs/BENCHMARKS.md, "The wall landmarks hold the robot at the error it had when it made them").

use nalgebra::{Matrix2, Vector2};

use super::wall_line::{turn, WallLine};
use super::wall_heading::off_grid_deg;

/// Largest drift across a wall that a re-sighting may correct, mm. Parallel walls closer than this
/// (the two faces of a thin wall) are told apart by the side they are seen from, and a sighting two
/// landmarks could explain is ignored. The tracked position drifts 0.6–0.9 m on average over a
/// 2-hour sweep, so a tighter gate (250 mm was tried) let most re-sightings start a second landmark
/// for the same wall instead of correcting: over 24 seeds a 600 mm gate cut stage_cave's mean
/// position error from 868 to 735 mm and raised its map accuracy by 0.02; 900 mm cost aws_small_house
/// coverage.
const GATE_MM: f64 = 600.0;
/// Extents must overlap by this much (after `EXTENT_MARGIN_MM` on each side of the landmark), mm.
const MIN_OVERLAP_MM: f64 = 100.0;
const EXTENT_MARGIN_MM: f64 = 150.0;
/// Share of the offset difference taken back per sighting.
const GAIN: f64 = 0.5;
/// A landmark's offset follows its sightings until it has this many, then stays put.
const MAX_SIGHTINGS: u32 = 8;
/// Lines farther off the grid than this (after the heading correction) are not used for position.
const MAX_OFF_GRID_DEG: f64 = 3.0;
const MAX_LANDMARKS: usize = 4000;
/// How fast the position's variance along each grid axis grows with the distance driven, mm² per mm,
/// while the heading is held (times `drift_scale`, which grows as the heading goes uncorrected).
/// Fitted to the emulator with the table 7-1 noise over 27 runs (docs/BENCHMARKS.md, "An honest
/// position uncertainty for the wall landmarks").
const DRIFT_MM2_PER_MM: f64 = 0.7;
/// Variance of one sighting's offset across its wall, mm².
const SIGHTING_VAR_MM2: f64 = 900.0;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Landmark {
    /// 0: the wall runs along the grid's first axis; 1: along the second.
    axis: u8,
    /// Coordinate across the wall, in the grid frame, mm.
    offset_mm: f64,
    /// Extent along the wall, in the grid frame, mm.
    lo_mm: f64,
    hi_mm: f64,
    /// +1 when the robot was on the greater-offset side.
    side: i8,
    sightings: u32,
    /// How far off the offset may be, mm²: the robot's variance across the wall when it was made.
    var_mm2: f64,
}

/// A sighting in grid coordinates.
struct Sighting {
    axis: u8,
    offset_mm: f64,
    lo_mm: f64,
    hi_mm: f64,
    side: i8,
}

#[derive(Debug, Clone, Default)]
pub struct WallLandmarks {
    landmarks: Vec<Landmark>,
    resightings: u32,
    /// The tracked position's variance along the grid's two axes, mm², as of `var_travel_mm`.
    var_mm2: [f64; 2],
    var_travel_mm: f64,
    /// The grid the variances are along, once one is known.
    grid_deg: Option<f64>,
}

impl WallLandmarks {
    pub fn len(&self) -> usize {
        self.landmarks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.landmarks.is_empty()
    }

    /// Re-sightings that corrected the position.
    pub fn resightings(&self) -> u32 {
        self.resightings
    }

    /// Forgets every landmark (the frame changed under them: the pose jumped to a known one).
    pub fn clear(&mut self) {
        self.landmarks.clear();
        self.var_mm2 = [SIGHTING_VAR_MM2; 2];
    }

    /// The tracked position's covariance in the floor frame, mm² (`travel_mm`: the distance driven
    /// so far; `drift_scale`: see `drift_scale`).
    pub fn position_cov_mm2(&self, travel_mm: f64, drift_scale: f64) -> Matrix2<f64> {
        let grown = self.grown_mm2(travel_mm, drift_scale);
        // The grid's axes in the floor frame.
        let grid_deg = self.grid_deg.unwrap_or(0.0);
        let (first, second) = (turn(Vector2::new(1.0, 0.0), grid_deg), turn(Vector2::new(0.0, 1.0), grid_deg));
        first * first.transpose() * (self.var_mm2[0] + grown) + second * second.transpose() * (self.var_mm2[1] + grown)
    }

    /// What the variances have grown by since `var_travel_mm`, mm².
    fn grown_mm2(&self, travel_mm: f64, drift_scale: f64) -> f64 {
        drift_scale * DRIFT_MM2_PER_MM * (travel_mm - self.var_travel_mm).max(0.0)
    }

    fn drive_to(&mut self, travel_mm: f64, drift_scale: f64) {
        if travel_mm.is_finite() {
            let grown = self.grown_mm2(travel_mm, drift_scale);
            self.var_mm2.iter_mut().for_each(|v| *v += grown);
            self.var_travel_mm = self.var_travel_mm.max(travel_mm);
        }
    }

    /// The position correction (floor frame, mm) a wall line calls for. The line must already be in
    /// the corrected heading; `grid_deg` is the wall grid.
    /// `travel_mm` is the distance driven so far, `drift_scale` how fast the position drifts now.
    pub fn observe(&mut self, line: &WallLine, grid_deg: f64, travel_mm: f64, drift_scale: f64) -> Option<Vector2<f64>> {
        self.drive_to(travel_mm, drift_scale);
        self.grid_deg = Some(grid_deg);
        let off = off_grid_deg(line.angle_deg, grid_deg);
        if off.abs() > MAX_OFF_GRID_DEG {
            return None;
        }
        let s = sighting(line, grid_deg, off)?;
        let near: Vec<usize> = (0..self.landmarks.len())
            .filter(|&i| {
                let l = &self.landmarks[i];
                l.axis == s.axis
                    && l.side == s.side
                    && (s.offset_mm - l.offset_mm).abs() <= GATE_MM
                    && s.hi_mm.min(l.hi_mm + EXTENT_MARGIN_MM) - s.lo_mm.max(l.lo_mm - EXTENT_MARGIN_MM) >= MIN_OVERLAP_MM
            })
            .collect();
        // A wall along the grid's first axis measures the position along its second, and vice versa.
        let measured = 1 - usize::from(s.axis);
        let robot_var = self.var_mm2[measured];
        match near.as_slice() {
            [] => {
                if self.landmarks.len() < MAX_LANDMARKS {
                    self.landmarks.push(Landmark { axis: s.axis, offset_mm: s.offset_mm, lo_mm: s.lo_mm, hi_mm: s.hi_mm, side: s.side, sightings: 1, var_mm2: robot_var + SIGHTING_VAR_MM2 });
                }
                None
            }
            [i] => {
                let l = &mut self.landmarks[*i];
                // Half the difference is taken back (`GAIN`): what is left is the landmark's own error
                // and a quarter of the drift since it was made (the two errors are not independent, so
                // this is no Kalman update).
                let after = l.var_mm2 + GAIN * GAIN * (robot_var - l.var_mm2).max(0.0) + SIGHTING_VAR_MM2;
                self.var_mm2[measured] = robot_var.min(after);
                l.var_mm2 = l.var_mm2.min(self.var_mm2[measured] + SIGHTING_VAR_MM2);
                let drift_mm = s.offset_mm - l.offset_mm;
                let take = GAIN * drift_mm;
                // The corrected sighting refines the landmark while it is young.
                if l.sightings < MAX_SIGHTINGS {
                    let n = f64::from(l.sightings);
                    l.offset_mm = (l.offset_mm * n + (s.offset_mm - take)) / (n + 1.0);
                    l.sightings += 1;
                }
                l.lo_mm = l.lo_mm.min(s.lo_mm);
                l.hi_mm = l.hi_mm.max(s.hi_mm);
                self.resightings += 1;
                // Across the wall is the grid's second axis for axis 0 and its first for axis 1.
                let across = if s.axis == 0 { Vector2::new(0.0, 1.0) } else { Vector2::new(1.0, 0.0) };
                Some(turn(across, grid_deg) * -take)
            }
            _ => None,
        }
    }
}

/// How much faster than `DRIFT_MM2_PER_MM` the position drifts when the heading prior allows
/// `heading_uncertainty_deg` of heading error: 1 at its 5° floor, up to 3 at its 15° cap. A heading
/// left uncorrected for metres drifts the position faster; without this the ellipse was too small on
/// the plans where lines come seldom (within 2σ in 0.47–0.93 of the samples on aws_small_house and
/// stage_cave seeds 1–3, against 0.75–1.00 with it).
pub fn drift_scale(heading_uncertainty_deg: f64) -> f64 {
    if heading_uncertainty_deg.is_finite() { (heading_uncertainty_deg / 5.0).clamp(1.0, 3.0) } else { 3.0 }
}

/// The line in the grid frame (the grid turned onto the axes): which axis it runs along, its offset
/// across, its extent along, and the robot's side.
fn sighting(line: &WallLine, grid_deg: f64, off_deg: f64) -> Option<Sighting> {
    // The line runs along grid axis 0 when its angle is near grid (mod 180°), along axis 1 near grid + 90°.
    let along_first = (line.angle_deg - grid_deg - off_deg).rem_euclid(180.0);
    let axis = if along_first < 45.0 || along_first > 135.0 { 0 } else { 1 };
    let to_grid = |p: Vector2<f64>| turn(p, -grid_deg);
    let pts: Vec<Vector2<f64>> = line.points.iter().map(|&p| to_grid(p)).collect();
    if pts.is_empty() {
        return None;
    }
    // (across, along) the wall.
    let across = |p: &Vector2<f64>| if axis == 0 { (p.y, p.x) } else { (p.x, p.y) };
    let offset_mm = pts.iter().map(|p| across(p).0).sum::<f64>() / pts.len() as f64;
    let (lo_mm, hi_mm) = pts.iter().map(|p| across(p).1).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| (lo.min(a), hi.max(a)));
    let robot = across(&to_grid(line.robot)).0;
    let side = if robot >= offset_mm { 1 } else { -1 };
    (offset_mm.is_finite() && lo_mm.is_finite() && hi_mm.is_finite()).then_some(Sighting { axis, offset_mm, lo_mm, hi_mm, side })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::localisation::wall_line::tests::line;

    /// A sighting of the wall along x (angle 0°) at y = `y_mm`, x from `x0` to `x0 + 400`, seen from
    /// the robot at (x0 + 200, `robot_y`).
    fn along_x(y_mm: f64, x0: f64, robot_y: f64) -> WallLine {
        WallLine { angle_deg: 0.0, rms_mm: 2.0, span_mm: 400.0, points: line(Vector2::new(x0, y_mm), 0.0, 21, 20.0, 2.0), robot: Vector2::new(x0 + 200.0, robot_y), last_hit_travel_mm: 0.0 }
    }

    #[test]
    fn a_wall_seen_again_takes_back_part_of_the_drift_across_it() {
        let mut w = WallLandmarks::default();
        assert_eq!(w.observe(&along_x(1000.0, 0.0, 600.0), 0.0, 0.0, 1.0), None, "the first sighting is a new landmark");
        // Seen again 80 mm farther along y: the tracked position has drifted 80 mm across the wall, and
        // GAIN of it is taken back.
        let d = w.observe(&along_x(1080.0, 100.0, 680.0), 0.0, 0.0, 1.0).expect("a correction");
        assert!((d.x).abs() < 1e-6 && (d.y + GAIN * 80.0).abs() < 1e-6, "{d:?}");
        assert_eq!(w.resightings(), 1);
    }

    #[test]
    fn the_other_face_of_a_thin_wall_and_a_far_wall_are_new_landmarks() {
        let mut w = WallLandmarks::default();
        w.observe(&along_x(1000.0, 0.0, 600.0), 0.0, 0.0, 1.0);
        assert_eq!(w.observe(&along_x(1100.0, 0.0, 1500.0), 0.0, 0.0, 1.0), None, "seen from the other side");
        assert_eq!(w.observe(&along_x(2000.0, 0.0, 1600.0), 0.0, 0.0, 1.0), None, "beyond the gate");
        assert_eq!(w.observe(&along_x(1000.0, 3000.0, 600.0), 0.0, 0.0, 1.0), None, "no overlap along the wall");
        assert_eq!(w.len(), 4);
        assert_eq!(w.resightings(), 0);
    }

    #[test]
    fn a_turned_grid_corrects_along_its_own_axes() {
        // The same wall in a building turned by 30°: the correction is turned with it.
        let mut w = WallLandmarks::default();
        let turned = |l: WallLine| WallLine {
            angle_deg: l.angle_deg + 30.0,
            points: l.points.iter().map(|&p| turn(p, 30.0)).collect(),
            robot: turn(l.robot, 30.0),
            ..l
        };
        w.observe(&turned(along_x(1000.0, 0.0, 600.0)), 30.0, 0.0, 1.0);
        let d = w.observe(&turned(along_x(1080.0, 100.0, 680.0)), 30.0, 0.0, 1.0).expect("a correction");
        let want = turn(Vector2::new(0.0, -GAIN * 80.0), 30.0);
        assert!((d - want).norm() < 1e-6, "{d:?} vs {want:?}");
    }

    /// The variances along the grid's axes (grid 0°: x and y), mm².
    fn vars(w: &WallLandmarks, travel_mm: f64) -> (f64, f64) {
        let c = w.position_cov_mm2(travel_mm, 1.0);
        (c[(0, 0)], c[(1, 1)])
    }

    #[test]
    fn the_position_uncertainty_grows_with_the_drive_and_an_early_landmark_takes_it_back() {
        let mut w = WallLandmarks::default();
        // A wall along x seen 1 m into the run: it measures y.
        w.observe(&along_x(1000.0, 0.0, 600.0), 0.0, 1000.0, 1.0);
        let (x0, y0) = vars(&w, 1000.0);
        assert!((x0 - DRIFT_MM2_PER_MM * 1000.0).abs() < 1e-9 && (y0 - x0).abs() < 1e-9, "{x0} {y0}");
        // 50 m later both have grown by the drive alone.
        let (x1, y1) = vars(&w, 51_000.0);
        assert!((x1 - DRIFT_MM2_PER_MM * 51_000.0).abs() < 1e-9 && (y1 - x1).abs() < 1e-9);
        // Seen again: y comes back to about what the landmark carries; x, which it says nothing of, does not.
        w.observe(&along_x(1040.0, 100.0, 640.0), 0.0, 51_000.0, 1.0);
        let (x2, y2) = vars(&w, 51_000.0);
        assert!((x2 - x1).abs() < 1e-9, "{x2} vs {x1}");
        let landmark = DRIFT_MM2_PER_MM * 1000.0 + SIGHTING_VAR_MM2;
        let want = landmark + GAIN * GAIN * (y1 - landmark) + SIGHTING_VAR_MM2;
        assert!((y2 - want).abs() < 1e-6 && y2 < 0.4 * y1, "{y2} vs {want}, {y1} before");
    }

    #[test]
    fn a_landmark_made_from_the_drifted_pose_itself_does_not_make_the_robot_surer() {
        let mut w = WallLandmarks::default();
        w.observe(&along_x(1000.0, 0.0, 600.0), 0.0, 40_000.0, 1.0);
        let (_, y0) = vars(&w, 40_000.0);
        w.observe(&along_x(1010.0, 100.0, 610.0), 0.0, 40_500.0, 1.0);
        let (_, y1) = vars(&w, 40_500.0);
        assert!((y1 - (y0 + DRIFT_MM2_PER_MM * 500.0)).abs() < 1e-6, "{y1} vs {y0}");
    }

    #[test]
    fn a_landmark_seen_from_a_well_placed_pose_becomes_surer_itself() {
        let mut w = WallLandmarks::default();
        // A made early (sure); after 50 m, B made (as unsure as the robot was then).
        w.observe(&along_x(1000.0, 0.0, 600.0), 0.0, 1000.0, 1.0);
        w.observe(&along_x(3000.0, 0.0, 2600.0), 0.0, 51_000.0, 1.0);
        // A seen again puts the robot back; B seen from there is then known about as well as the robot.
        w.observe(&along_x(1000.0, 100.0, 600.0), 0.0, 51_000.0, 1.0);
        w.observe(&along_x(3000.0, 100.0, 2600.0), 0.0, 51_000.0, 1.0);
        // 50 m on, B alone brings the robot back about as far as A would have.
        w.observe(&along_x(3000.0, 200.0, 2600.0), 0.0, 101_000.0, 1.0);
        let (_, y) = vars(&w, 101_000.0);
        let unsure_b = DRIFT_MM2_PER_MM * 51_000.0 + SIGHTING_VAR_MM2;
        assert!(y < 0.6 * unsure_b, "{y} vs B as made {unsure_b}");
    }

    #[test]
    fn the_uncertainty_turns_with_the_grid_and_restarts_on_a_jump() {
        let mut w = WallLandmarks::default();
        let turned = |l: WallLine| WallLine { angle_deg: l.angle_deg + 30.0, points: l.points.iter().map(|&p| turn(p, 30.0)).collect(), robot: turn(l.robot, 30.0), ..l };
        w.observe(&turned(along_x(1000.0, 0.0, 600.0)), 30.0, 1000.0, 1.0);
        w.observe(&turned(along_x(1040.0, 100.0, 640.0)), 30.0, 61_000.0, 1.0);
        let c = w.position_cov_mm2(61_000.0, 1.0);
        // Small across the wall (the grid's second axis, turned by 30°), large along it.
        let across = turn(Vector2::new(0.0, 1.0), 30.0);
        let along = turn(Vector2::new(1.0, 0.0), 30.0);
        let (va, vl) = ((across.transpose() * c * across)[0], (along.transpose() * c * along)[0]);
        assert!(va < 0.4 * vl && (vl - DRIFT_MM2_PER_MM * 61_000.0).abs() < 1e-6, "{va} {vl}");
        w.clear();
        let (x, y) = vars(&w, 61_000.0);
        assert!(x <= SIGHTING_VAR_MM2 + 1e-9 && y <= SIGHTING_VAR_MM2 + 1e-9, "{x} {y}");
    }

    #[test]
    fn the_position_drifts_faster_while_the_heading_goes_uncorrected() {
        assert_eq!((drift_scale(5.0), drift_scale(2.0), drift_scale(10.0), drift_scale(15.0), drift_scale(40.0), drift_scale(f64::NAN)), (1.0, 1.0, 2.0, 3.0, 3.0, 3.0));
        let mut w = WallLandmarks::default();
        w.observe(&along_x(1000.0, 0.0, 600.0), 0.0, 1000.0, 3.0);
        let (x, _) = vars(&w, 1000.0);
        assert!((x - 3.0 * DRIFT_MM2_PER_MM * 1000.0).abs() < 1e-9, "{x}");
        assert!((w.position_cov_mm2(2000.0, 2.0)[(0, 0)] - x - 2.0 * DRIFT_MM2_PER_MM * 1000.0).abs() < 1e-9);
    }

    #[test]
    fn a_line_off_the_grid_says_nothing_about_position() {
        let mut w = WallLandmarks::default();
        let mut l = along_x(1000.0, 0.0, 600.0);
        l.angle_deg = 10.0;
        assert_eq!(w.observe(&l, 0.0, 0.0, 1.0), None);
        assert!(w.is_empty());
    }
}
