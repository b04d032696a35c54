//! Localisation beyond dead reckoning (report 5.3.4 asks for "more advanced trackers"; issue 12).
//!
//! The Create here senses sparsely: one forward IR range finder, bumpers, a binary wall sensor. What a
//! single forward ray does give, whenever the robot turns or curves in front of a wall, is a run of
//! hits along that wall: a short straight segment (`wall_line`). The wall sensor gives the same while
//! the robot follows a wall on its right (`discovery::wall_follow`), and on the Create 2 each of the
//! light bumper's six short rays as it passes a wall (`light_bumper::seen_points`). Indoors most walls
//! meet at right angles, so every such segment says what the heading error is, modulo 90°, once the
//! building's wall grid is known (`wall_heading`); and a wall seen a second time says how far the
//! position drifted across it (`wall_landmarks`). Heading error is what makes dead reckoning drift (a
//! degree off is 17 mm of sideways error per metre driven), so the heading prior removes most of the
//! drift and the landmarks most of the rest. Rooms that are not right-angled switch the prior off by
//! themselves.

pub mod heading_filter;
pub mod hit_field;
pub mod likelihood_field;
pub mod particles;
pub mod rng;
pub mod scan_match;
pub mod wall_heading;
pub mod wall_landmarks;
pub mod wall_line;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::geometry::Pose;
use crate::maps::exploration::ExplorationMap;
use crate::wall_sensor;
use heading_filter::HeadingFilter;
use particles::ParticleFilter;
pub use scan_match::{Bumps, ScanMatchStatus, ScanMatcher};
pub use wall_heading::{WallHeading, WallHeadingStatus};
use wall_landmarks::WallLandmarks;
use wall_line::{turn, WallLineFinder};

/// What `tracker.localisation` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalisationKind {
    /// Dead reckoning only (the report's trackers).
    None,
    /// The heading pulled onto the building's wall grid.
    WallHeading,
    /// The heading as above, and the position corrected from walls seen again.
    Walls,
    /// As `Walls`, with the heading prior a Kalman filter over (heading error, grid) (`heading_filter`).
    WallsFilter,
    /// The recent IR hits matched against the older ones (`scan_match`), with the wall-grid heading
    /// prior where the room is right-angled.
    ScanMatch,
    /// Monte Carlo localisation against the robot's own older hits (`particles`), with the wall-grid
    /// heading prior where the room is right-angled.
    Particles,
}

impl LocalisationKind {
    pub const NAMES: [&'static str; 6] = ["none", "wall-heading", "walls", "walls-filter", "scan-match", "particles"];

    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "none" => Some(Self::None),
            "wall-heading" => Some(Self::WallHeading),
            "walls" => Some(Self::Walls),
            "walls-filter" => Some(Self::WallsFilter),
            "scan-match" => Some(Self::ScanMatch),
            "particles" => Some(Self::Particles),
            _ => None,
        }
    }
}

/// A correction of the tracked pose: turn the heading by `heading_deg` about the robot, then move it by
/// (`dx_mm`, `dy_mm`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseCorrection {
    pub heading_deg: f64,
    pub dx_mm: f64,
    pub dy_mm: f64,
}

/// What the localisation knows, for the snapshot, the viewport and the figures.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LocalisationStatus {
    pub heading: WallHeadingStatus,
    pub lines: u32,
    pub landmarks: usize,
    pub position_corrections: u32,
    /// The scan matcher's state (`scan-match`), or the particle cloud's in the same terms (`particles`).
    pub scan: Option<ScanMatchStatus>,
    /// How far off the tracked position may be, with the wall landmarks (`walls`, `walls-filter`).
    pub position: Option<PositionUncertainty>,
}

/// The tracked position's uncertainty: standard deviations and the x/y covariance (mm, mm²).
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PositionUncertainty {
    pub sd_x_mm: f64,
    pub sd_y_mm: f64,
    pub cov_xy_mm2: f64,
}

/// Wheel travel per degree turned on the spot: half the Create's 258 mm wheel base, in mm per degree
/// (the heading drift model counts both driving and turning).
const TURN_WHEEL_MM_PER_DEG: f64 = 129.0 * std::f64::consts::PI / 180.0;

/// The most a frame may turn per mm driven for its wall-sensor hit to count, deg/mm: the wall
/// follower's turn away from a wall it holds is 0.045°/mm, its turn back toward one up to 0.22°/mm.
const MAX_SIDE_TURN_DEG_PER_MM: f64 = 0.06;

/// The heading prior in use: a fixed share of each line's disagreement (`wall_heading`), or the
/// Kalman filter (`heading_filter`).
#[derive(Debug, Clone)]
enum HeadingPrior {
    Share(WallHeading),
    Filter(HeadingFilter),
}

impl HeadingPrior {
    fn status(&self) -> WallHeadingStatus {
        match self {
            HeadingPrior::Share(h) => h.status(),
            HeadingPrior::Filter(h) => h.status(),
        }
    }

    fn grid_deg(&self) -> Option<f64> {
        match self {
            HeadingPrior::Share(h) => h.grid_deg(),
            HeadingPrior::Filter(h) => h.grid_deg(),
        }
    }

    fn judge(&mut self, line: &wall_line::WallLine, travel_mm: f64) -> Option<f64> {
        match self {
            HeadingPrior::Share(h) => h.judge(line, travel_mm),
            HeadingPrior::Filter(h) => h.judge(line),
        }
    }
}

#[derive(Debug, Clone)]
pub struct WallLocaliser {
    finder: WallLineFinder,
    /// Lines from the wall sensor's hits along the robot's right side.
    side: WallLineFinder,
    /// Lines from each of the Create 2's light-bumper sensors (packets 46–51), which stand in for the
    /// range finder there: its forward reading alone, one short ray, gave a 2-hour run about 30 lines.
    light: [WallLineFinder; 6],
    heading: HeadingPrior,
    landmarks: Option<WallLandmarks>,
    scan: Option<ScanMatcher>,
    particles: Option<ParticleFilter>,
    lines: u32,
    /// The heading the last frame left the pose at (after its correction), for the turn since.
    last_heading_deg: Option<f64>,
    bumping: bool,
}

impl WallLocaliser {
    /// `radius_mm`: the body radius (the IR range is measured from the bumper); `positions`: also
    /// correct the position from walls seen again.
    pub fn new(radius_mm: f64, positions: bool) -> Self {
        WallLocaliser {
            finder: WallLineFinder::new(radius_mm),
            side: WallLineFinder::new(radius_mm),
            light: std::array::from_fn(|_| WallLineFinder::new(radius_mm)),
            heading: HeadingPrior::Share(WallHeading::default()),
            landmarks: positions.then(WallLandmarks::default),
            scan: None,
            particles: None,
            lines: 0,
            last_heading_deg: None,
            bumping: false,
        }
    }

    /// The body radius the hits are placed with.
    pub fn radius_mm(&self) -> f64 {
        self.finder.radius_mm()
    }

    /// The localiser `tracker.localisation` asks for, `None` for odometry alone.
    pub fn for_kind(kind: LocalisationKind, radius_mm: f64) -> Option<Self> {
        match kind {
            LocalisationKind::None => None,
            LocalisationKind::WallHeading => Some(Self::new(radius_mm, false)),
            LocalisationKind::Walls => Some(Self::new(radius_mm, true)),
            LocalisationKind::WallsFilter => Some(WallLocaliser { heading: HeadingPrior::Filter(HeadingFilter::default()), ..Self::new(radius_mm, true) }),
            LocalisationKind::ScanMatch => Some(WallLocaliser { scan: Some(ScanMatcher::new(radius_mm)), ..Self::new(radius_mm, false) }),
            LocalisationKind::Particles => Some(WallLocaliser { particles: Some(ParticleFilter::new(radius_mm)), ..Self::new(radius_mm, false) }),
        }
    }

    pub fn status(&self) -> LocalisationStatus {
        LocalisationStatus {
            heading: self.heading.status(),
            lines: self.lines,
            landmarks: self.landmarks.as_ref().map_or(0, WallLandmarks::len),
            position_corrections: self.landmarks.as_ref().map_or(0, WallLandmarks::resightings) + self.scan.as_ref().map_or(0, |s| s.status().matches),
            scan: self.scan.as_ref().map(ScanMatcher::status).or_else(|| self.particles.as_ref().map(ParticleFilter::status)),
            position: self.position_uncertainty(),
        }
    }

    /// How far off the tracked position may be (with the wall landmarks; `None` without them).
    pub fn position_uncertainty(&self) -> Option<PositionUncertainty> {
        let cov = self.landmarks.as_ref()?.position_cov_mm2(self.finder.travel_mm(), self.drift_scale());
        Some(PositionUncertainty { sd_x_mm: cov[(0, 0)].sqrt(), sd_y_mm: cov[(1, 1)].sqrt(), cov_xy_mm2: cov[(0, 1)] })
    }

    /// How fast the position drifts now, for the landmarks' variances (`wall_landmarks::drift_scale`).
    fn drift_scale(&self) -> f64 {
        wall_landmarks::drift_scale(self.heading.status().heading_uncertainty_deg)
    }

    /// The pose jumped (a re-anchor on the Home Base): the run in progress is dropped, and so are the
    /// landmarks, which were placed with the drift the jump just removed. The grid stays: it is an
    /// angle of the building, and the jump's heading is the base's, in the same frame.
    pub fn pose_jumped(&mut self) {
        self.finder.clear();
        self.side.clear();
        self.light.iter_mut().for_each(WallLineFinder::clear);
        self.last_heading_deg = None;
        if let Some(l) = self.landmarks.as_mut() {
            l.clear();
        }
        if let Some(s) = self.scan.as_mut() {
            s.pose_jumped();
        }
        if let Some(p) = self.particles.as_mut() {
            p.pose_jumped();
        }
    }

    /// One sensor frame with everything the localisation may use: the wall lines (from the IR range
    /// and from the wall sensor, `wall`), and for the scan matcher the bumpers and the robot map.
    /// Returns the correction to apply, if any.
    pub fn observe_frame(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>, wall: bool, bumps: Bumps, map: Option<&ExplorationMap>) -> Option<PoseCorrection> {
        self.observe_frame_with_light(pose, moved_mm, ir_range_mm, None, wall, bumps, map)
    }

    /// `observe_frame` with the light bumper's six gaps (`light_bumper::ranges_mm`) where the robot has
    /// one: each sensor's hits are a run of their own, and its forward reading in `ir_range_mm` is then
    /// not used again.
    #[allow(clippy::too_many_arguments)]
    pub fn observe_frame_with_light(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>, light_mm: Option<&[Option<f64>; 6]>, wall: bool, bumps: Bumps, map: Option<&ExplorationMap>) -> Option<PoseCorrection> {
        let out = self.observe_both(pose, moved_mm, ir_range_mm, light_mm, wall, bumps, map);
        let c = out.unwrap_or_default();
        self.last_heading_deg = Some(pose.heading_deg + c.heading_deg).filter(|h| h.is_finite());
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn observe_both(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>, light_mm: Option<&[Option<f64>; 6]>, wall: bool, bumps: Bumps, map: Option<&ExplorationMap>) -> Option<PoseCorrection> {
        let turned_deg = self.last_heading_deg.map_or(0.0, |h| crate::geometry::normalize_deg(pose.heading_deg - h).abs());
        let bumping = bumps.left || bumps.right;
        let wheel_mm = if moved_mm.is_finite() { moved_mm.abs() } else { 0.0 } + if turned_deg.is_finite() { turned_deg * TURN_WHEEL_MM_PER_DEG } else { 0.0 };
        if let HeadingPrior::Filter(h) = &mut self.heading {
            h.predict(wheel_mm, bumping && !self.bumping);
        }
        self.bumping = bumping;
        // The wall sensor places its wall only while the robot drives along it: turning, the sensor
        // sweeps round the body with the bit still on, and those points lie on no wall.
        let along_wall = wall && moved_mm > 0.5 && turned_deg <= MAX_SIDE_TURN_DEG_PER_MM * moved_mm;
        let walls = self.observe(pose, moved_mm, ir_range_mm, light_mm, along_wall);
        if let Some(cloud) = self.particles.as_mut() {
            cloud.set_heading_held(self.heading.status().right_angled);
            // The heading prior's turn reaches the cloud as part of the frame's step (about each
            // particle), then the cloud weighs the frame's readings.
            let pose = walls.map_or(pose, |c| Pose { x_mm: pose.x_mm + c.dx_mm, y_mm: pose.y_mm + c.dy_mm, heading_deg: pose.heading_deg + c.heading_deg });
            let Some(m) = cloud.observe(pose, moved_mm, ir_range_mm, bumps, map) else { return walls };
            let w = walls.unwrap_or_default();
            return Some(PoseCorrection { heading_deg: w.heading_deg + m.heading_deg, dx_mm: w.dx_mm + m.dx_mm, dy_mm: w.dy_mm + m.dy_mm });
        }
        let Some(scan) = self.scan.as_mut() else { return walls };
        let robot = Vector2::new(pose.x_mm, pose.y_mm);
        let mut pose = pose;
        if let Some(c) = &walls {
            scan.corrected(robot, c);
            pose = Pose { x_mm: pose.x_mm + c.dx_mm, y_mm: pose.y_mm + c.dy_mm, heading_deg: pose.heading_deg + c.heading_deg };
        }
        let Some(m) = scan.observe(pose, moved_mm, ir_range_mm, bumps, map) else { return walls };
        // Both: the wall correction first (about the robot), then the match's about where that put it.
        let w = walls.unwrap_or_default();
        Some(PoseCorrection { heading_deg: w.heading_deg + m.heading_deg, dx_mm: w.dx_mm + m.dx_mm, dy_mm: w.dy_mm + m.dy_mm })
    }

    /// One sensor frame's wall line, if one ended (see `WallLineFinder::observe`), from the IR range
    /// or the wall sensor. Returns the correction to apply, if any.
    fn observe(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>, light_mm: Option<&[Option<f64>; 6]>, wall: bool) -> Option<PoseCorrection> {
        let seen = wall.then(|| wall_sensor::seen_point(pose, self.finder.radius_mm()));
        let side = self.side.observe_point(pose, moved_mm, seen);
        let mut light = None;
        if let Some(gaps) = light_mm {
            for (finder, point) in self.light.iter_mut().zip(crate::light_bumper::seen_points(pose, gaps)) {
                // Every finder takes its point each frame (`or` is eager): a skipped frame would break its run.
                light = light.or(finder.observe_point(pose, moved_mm, point));
            }
        }
        let ir = self.finder.observe(pose, moved_mm, if light_mm.is_some() { None } else { ir_range_mm });
        // Two ending on one frame is rare; ranged hits make the surer line, then the wall sensor's.
        let mut line = ir.or(light).or(side)?;
        self.lines += 1;
        let heading_deg = self.heading.judge(&line, self.finder.travel_mm()).unwrap_or(0.0);
        let mut correction = PoseCorrection { heading_deg, ..PoseCorrection::default() };
        let drift_scale = self.drift_scale();
        if let (Some(landmarks), Some(grid)) = (self.landmarks.as_mut(), self.heading.grid_deg()) {
            // The line as it would have been seen with the corrected heading: turned about the robot.
            let robot = Vector2::new(pose.x_mm, pose.y_mm);
            for p in &mut line.points {
                *p = robot + turn(*p - robot, heading_deg);
            }
            line.angle_deg += heading_deg;
            if let Some(d) = landmarks.observe(&line, grid, self.finder.travel_mm(), drift_scale) {
                correction.dx_mm = d.x;
                correction.dy_mm = d.y;
            }
        }
        (correction != PoseCorrection::default()).then_some(correction)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{spec_by_any_name, Kind};

    #[test]
    fn the_setting_offers_exactly_the_kinds_there_are() {
        let spec = spec_by_any_name("tracker.localisation").expect("tracker.localisation");
        let Kind::Choice { choices } = spec.kind else { panic!("{:?}", spec.kind) };
        assert_eq!(choices, &LocalisationKind::NAMES[..]);
        assert!(choices.iter().all(|c| LocalisationKind::parse(c).is_some()));
    }

    /// Drives `frames` steps of 50 ms at `wheels` from `pose`, the wall sensor reading `wall`;
    /// returns where it ended.
    fn drive(l: &mut WallLocaliser, mut pose: Pose, wheels: crate::kinematics::WheelSpeeds, frames: usize, wall: bool) -> Pose {
        for _ in 0..frames {
            let next = crate::kinematics::exact_step(pose, wheels, 50.0, 258.0);
            let moved = (next.x_mm - pose.x_mm).hypot(next.y_mm - pose.y_mm) * wheels.linear_mm_s().signum();
            pose = next;
            l.observe_frame(pose, moved, None, wall, Bumps::default(), None);
        }
        pose
    }

    #[test]
    fn a_wall_alongside_seen_by_the_light_bumpers_side_sensor_is_a_line() {
        use crate::light_bumper::{BUMPER_RADIUS_MM, SENSOR_ANGLES_DEG};
        // A Create 2 drives 1.5 m along y = 0 with a wall 250 mm to its right (y = 250: y points down), then 300 mm past
        // its end. Only the right sensor (−65°) reaches it: (165 + gap)·sin 65° = 250 gives a 111 mm gap.
        let gaps = |x_mm: f64| -> [Option<f64>; 6] {
            std::array::from_fn(|i| {
                let down = -SENSOR_ANGLES_DEG[i].to_radians().sin();
                let gap = (down > 0.0).then(|| 250.0 / down - BUMPER_RADIUS_MM).filter(|g| *g <= crate::light_bumper::REACH_MM);
                gap.filter(|_| x_mm <= 1500.0)
            })
        };
        assert_eq!(gaps(0.0).iter().flatten().count(), 1);
        let forward_only = |g: &[Option<f64>; 6]| crate::light_bumper::ahead_mm(g);
        let (mut with_light, mut alone) = (WallLocaliser::new(165.0, true), WallLocaliser::new(165.0, true));
        for step in 1..=180 {
            let pose = Pose { x_mm: f64::from(step) * 10.0, y_mm: 0.0, heading_deg: 0.0 };
            let g = gaps(pose.x_mm);
            with_light.observe_frame_with_light(pose, 10.0, forward_only(&g), Some(&g), false, Bumps::default(), None);
            alone.observe_frame(pose, 10.0, forward_only(&g), false, Bumps::default(), None);
        }
        assert_eq!(with_light.status().lines, 1, "{:?}", with_light.status());
        assert_eq!(alone.status().lines, 0, "the forward reading does not see a wall alongside");
    }

    #[test]
    fn a_wall_held_by_the_wall_sensor_is_a_line_and_an_arc_with_the_sensor_on_is_none() {
        use crate::kinematics::WheelSpeeds;
        let straight = WheelSpeeds { left_mm_s: 200.0, right_mm_s: 200.0 };
        // 1.5 m along a wall with the sensor on, then 300 mm on without it: the run ends as a line
        // along the heading (0°), the IR having seen nothing.
        let mut l = WallLocaliser::new(165.0, true);
        let p = drive(&mut l, Pose::default(), straight, 150, true);
        drive(&mut l, p, straight, 30, false);
        assert_eq!(l.status().lines, 1, "{:?}", l.status());
        // A 25° arc of 700 mm radius with the sensor on: the points it would place lie on a curve
        // smooth enough to pass for a wall (about 7 mm RMS), and on no wall at all.
        let mut l = WallLocaliser::new(165.0, true);
        let arc = WheelSpeeds { left_mm_s: 163.1, right_mm_s: 236.9 };
        let p = drive(&mut l, Pose::default(), arc, 31, true);
        drive(&mut l, p, straight, 30, false);
        assert_eq!(l.status().lines, 0, "{:?}", l.status());
    }
}
