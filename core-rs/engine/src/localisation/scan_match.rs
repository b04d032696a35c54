//! Scan matching of the IR hit history against what the robot saw before (issue 12).
//!
//! One forward IR ray gives no scan, but the last couple of metres of driving and turning leave a trail
//! of hits — a "scan" taken over time, rigid as long as odometry is good over that stretch (it is:
//! drift builds up over tens of metres). The window of recent hits is matched against a likelihood field
//! of all older hits (`hit_field`), by an exhaustive search over a small x/y/θ window around the
//! tracked pose (correlative matching in the manner of Olson 2009). Every candidate offset gets the
//! log-likelihood of the window's points under the field, tempered (neighbouring hits are not
//! independent evidence), times a Gaussian prior from the tracked pose's own uncertainty. The correction
//! is the posterior's mean and the new uncertainty its covariance: along a lone straight wall the
//! likelihood is flat, so the mean stays where odometry put it in that direction and only the across-wall
//! error is removed; a corner or two walls fix both. Nothing here assumes right angles.
//!
//! The uncertainty grows with driving and turning between matches (a random walk per millimetre and per
//! degree) and jumps at a bump, where the body can slip against the wall. A window that lands on space
//! the robot's body has already driven through (the robot map's Open cells) while matching nothing it
//! saw before says the tracked pose is wrong by more than the search window: the robot is flagged lost
//! (kidnapped, or slipped badly) until a window agrees with the map again.

use std::collections::VecDeque;

use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::hit_field::HitField;
use super::wall_line::turn;
use super::PoseCorrection;
use crate::geometry::{forward, normalize_deg, Pose};
use crate::maps::exploration::{Cell, ExplorationMap};

/// IR hits beyond this range (from the bumper) are left out: table 7-2 flattens and its noise grows.
const MAX_RANGE_MM: f64 = 600.0;
/// Hits closer than this to the last one kept add nothing (standing still, or driving at the wall).
const MIN_SPACING_MM: f64 = 15.0;
/// Progress (distance driven plus `TURN_MM_PER_DEG` per degree turned) the window spans; older hits
/// join the reference field.
const WINDOW_MM: f64 = 2500.0;
/// Turning on the spot sweeps the ray along walls: it counts as progress too.
const TURN_MM_PER_DEG: f64 = 2.0;
/// A match is tried after this much progress.
const MATCH_EVERY_MM: f64 = 200.0;
/// Fewest window points for a match, and most used in one (evenly thinned beyond).
const MIN_POINTS: usize = 12;
const MAX_POINTS: usize = 64;
/// Independent points the window's evidence is worth, whatever its size (the log-likelihood is scaled
/// by this over the point count).
const EFFECTIVE_POINTS: f64 = 10.0;
/// Standard deviation of one point's distance from its surface, mm: table 7-2's noise at half a metre
/// plus the odometry drift within the window.
const NOISE_MM: f64 = 20.0;
const ITERATIONS: usize = 8;
/// A point pairs with a known surface only if their directions agree within about 30°.
const MIN_NORMAL_COS: f64 = 0.85;
/// Window neighbours within this radius make a point's own surface direction.
const LINE_RADIUS_MM: f64 = 60.0;
/// Share of the window's points that must support the best pose for the match to be used.
const MIN_SUPPORT: f64 = 0.5;
/// How far from a known surface a point may land and still be paired with it: the tracked pose's
/// uncertainty times `SEARCH_SIGMAS`, within these bounds, shrinking as the iterations converge. A
/// correction beyond the upper bound (or `MAX_TURN_DEG`) is not trusted.
const MIN_REACH_MM: f64 = 50.0;
const MAX_REACH_MM: f64 = 200.0;
const MAX_TURN_DEG: f64 = 8.0;
const SEARCH_SIGMAS: f64 = 2.5;
/// Random-walk growth of the uncertainty: variance per mm driven (along and across, mm²/mm; heading,
/// deg²/mm) and per degree turned (deg²/deg). From the drift of the noise-on runs with odometry alone:
/// about 9° and 2 m (p95) over the 300 m an hour of exploring drives.
const VAR_MM2_PER_MM: f64 = 0.25;
const VAR_DEG2_PER_MM: f64 = 2.5e-4;
const VAR_DEG2_PER_DEG: f64 = 0.005;
/// A bump: the body may slip against the wall.
const BUMP_VAR_MM2: f64 = 400.0;
const BUMP_VAR_DEG2: f64 = 4.0;
/// The uncertainty never falls below this (the search grid's resolution) nor grows beyond that.
const MIN_SD_MM: f64 = 8.0;
const MIN_SD_DEG: f64 = 0.3;
const MAX_SD_MM: f64 = 5000.0;
const MAX_SD_DEG: f64 = 45.0;
/// Lost: the match has at most this support while at least `CONTRADICTION_SHARE` of the window lies
/// deep inside the robot's driven footprint, for `LOST_STREAK` tries in a row.
const LOST_SUPPORT: f64 = 0.3;
const CONTRADICTION_SHARE: f64 = 0.25;
const LOST_STREAK: u32 = 3;

/// What the matcher knows, for the snapshot, the viewport and the figures.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ScanMatchStatus {
    /// Matches tried (enough window points), and of those used (enough support).
    pub tries: u32,
    pub matches: u32,
    pub window_points: usize,
    pub reference_hits: usize,
    /// The tracked pose's uncertainty: standard deviations and the x/y covariance (mm, mm², deg).
    pub sd_x_mm: f64,
    pub sd_y_mm: f64,
    pub cov_xy_mm2: f64,
    pub sd_heading_deg: f64,
    /// The last match's support: share of the window's points on known surfaces.
    pub last_support: f64,
    /// The window contradicts the map (a kidnapped robot, or a slip larger than the search).
    pub lost: bool,
}

#[derive(Debug, Clone, Copy)]
struct WindowHit {
    p: Vector2<f64>,
    progress_mm: f64,
}

/// The bumpers' state in one frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Bumps {
    pub left: bool,
    pub right: bool,
}

#[derive(Debug, Clone)]
pub struct ScanMatcher {
    radius_mm: f64,
    window: VecDeque<WindowHit>,
    field: HitField,
    progress_mm: f64,
    last_try_mm: f64,
    last_heading_deg: Option<f64>,
    was_bumped: bool,
    /// Covariance of (x mm, y mm, heading deg).
    cov: Matrix3<f64>,
    lost_streak: u32,
    status: ScanMatchStatus,
}

impl ScanMatcher {
    /// `radius_mm`: the body radius (the IR range is measured from the bumper).
    pub fn new(radius_mm: f64) -> Self {
        ScanMatcher {
            radius_mm,
            window: VecDeque::new(),
            field: HitField::default(),
            progress_mm: 0.0,
            last_try_mm: 0.0,
            last_heading_deg: None,
            was_bumped: false,
            cov: initial_cov(),
            lost_streak: 0,
            status: ScanMatchStatus::default(),
        }
    }

    pub fn status(&self) -> ScanMatchStatus {
        ScanMatchStatus {
            window_points: self.window.len(),
            reference_hits: self.field.hits(),
            sd_x_mm: self.cov[(0, 0)].sqrt(),
            sd_y_mm: self.cov[(1, 1)].sqrt(),
            cov_xy_mm2: self.cov[(0, 1)],
            sd_heading_deg: self.cov[(2, 2)].sqrt(),
            lost: self.lost_streak >= LOST_STREAK,
            ..self.status
        }
    }

    /// The pose jumped to a known place (a re-anchor): what was seen before was placed with the drift the
    /// jump removed, so the reference starts over, and the pose is as certain as at the start.
    pub fn pose_jumped(&mut self) {
        self.window.clear();
        self.field.clear();
        self.cov = initial_cov();
        self.lost_streak = 0;
        self.last_heading_deg = None;
    }

    /// Another correction moved the tracked pose (the wall heading prior): the window moves with it,
    /// since it hangs off the pose through odometry.
    pub fn corrected(&mut self, robot: Vector2<f64>, c: &PoseCorrection) {
        let shift = Vector2::new(c.dx_mm, c.dy_mm);
        for h in &mut self.window {
            h.p = robot + turn(h.p - robot, c.heading_deg) + shift;
        }
        if let Some(h) = self.last_heading_deg.as_mut() {
            *h = normalize_deg(*h + c.heading_deg);
        }
    }

    /// One sensor frame: the tracked pose after its odometry, the distance driven in it, the IR range
    /// from the bumper, the bumpers, and the robot map (for the lost check). Returns the correction to
    /// apply, if a match was made.
    pub fn observe(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>, bumps: Bumps, map: Option<&ExplorationMap>) -> Option<PoseCorrection> {
        if !(pose.x_mm.is_finite() && pose.y_mm.is_finite() && pose.heading_deg.is_finite()) {
            return None;
        }
        let moved_mm = if moved_mm.is_finite() { moved_mm } else { 0.0 };
        let turned_deg = self.last_heading_deg.map_or(0.0, |h| normalize_deg(pose.heading_deg - h).abs());
        self.last_heading_deg = Some(pose.heading_deg);
        self.grow(pose.heading_deg, moved_mm, turned_deg);
        self.progress_mm += moved_mm.abs() + turned_deg * TURN_MM_PER_DEG;

        let robot = Vector2::new(pose.x_mm, pose.y_mm);
        let bumped = bumps.left || bumps.right;
        if bumped && !self.was_bumped {
            self.cov[(0, 0)] += BUMP_VAR_MM2;
            self.cov[(1, 1)] += BUMP_VAR_MM2;
            self.cov[(2, 2)] += BUMP_VAR_DEG2;
            // A head-on bump touches the wall straight ahead: a surface point like an IR hit. A one-sided
            // bump could have touched anywhere over 60° of the bumper, too vague to place.
            if bumps.left && bumps.right {
                self.push(robot + forward(pose.heading_deg) * self.radius_mm);
            }
        }
        self.was_bumped = bumped;
        if let Some(r) = ir_range_mm.filter(|r| r.is_finite() && *r >= 0.0 && *r <= MAX_RANGE_MM) {
            self.push(robot + forward(pose.heading_deg) * (self.radius_mm + r));
        }
        while self.window.front().is_some_and(|h| self.progress_mm - h.progress_mm > WINDOW_MM) {
            if let Some(h) = self.window.pop_front() {
                self.field.add(h.p);
            }
        }
        if self.progress_mm - self.last_try_mm < MATCH_EVERY_MM || self.window.len() < MIN_POINTS || self.field.hits() == 0 {
            return None;
        }
        self.last_try_mm = self.progress_mm;
        let c = self.try_match(robot, map)?;
        self.corrected(robot, &c);
        Some(c)
    }

    fn push(&mut self, p: Vector2<f64>) {
        if !p.iter().all(|v| v.is_finite()) {
            return;
        }
        if self.window.back().is_some_and(|last| (last.p - p).norm() < MIN_SPACING_MM) {
            return;
        }
        self.window.push_back(WindowHit { p, progress_mm: self.progress_mm });
    }

    /// Odometry's random walk: position along the heading, heading by distance and by turning; the
    /// heading's uncertainty spreads into the position sideways as the robot drives.
    fn grow(&mut self, heading_deg: f64, moved_mm: f64, turned_deg: f64) {
        let d = moved_mm.abs();
        if d == 0.0 && turned_deg == 0.0 {
            return;
        }
        let r = heading_deg.to_radians();
        // d(position)/d(heading in degrees) for a step along forward(heading) = (cos, −sin).
        let k = moved_mm * std::f64::consts::PI / 180.0;
        let mut f = Matrix3::identity();
        f[(0, 2)] = -r.sin() * k;
        f[(1, 2)] = -r.cos() * k;
        let q = Matrix3::from_diagonal(&Vector3::new(VAR_MM2_PER_MM * d, VAR_MM2_PER_MM * d, VAR_DEG2_PER_MM * d + VAR_DEG2_PER_DEG * turned_deg));
        self.cov = f * self.cov * f.transpose() + q;
        self.cov[(0, 0)] = self.cov[(0, 0)].min(MAX_SD_MM * MAX_SD_MM);
        self.cov[(1, 1)] = self.cov[(1, 1)].min(MAX_SD_MM * MAX_SD_MM);
        self.cov[(2, 2)] = self.cov[(2, 2)].min(MAX_SD_DEG * MAX_SD_DEG);
    }

    /// Point-to-line matching: Gauss-Newton on the window's offset (x, y and a turn about the robot),
    /// each point pulled only along the normal of the surface it lands near, plus the prior; the
    /// posterior's mean is the correction and its covariance the new uncertainty. `None` when too few of
    /// the window's points land near a known surface.
    fn try_match(&mut self, robot: Vector2<f64>, map: Option<&ExplorationMap>) -> Option<PoseCorrection> {
        self.status.tries += 1;
        let step = self.window.len().div_ceil(MAX_POINTS).max(1);
        let all: Vec<Vector2<f64>> = self.window.iter().map(|h| h.p).collect();
        // Each used point with the direction of the surface it lies on, from its window neighbours: a
        // point is paired only with a known surface facing the same way, so a wall seen near a corner is
        // not pulled onto the other wall of the corner.
        let points: Vec<(Vector2<f64>, Vector2<f64>)> =
            all.iter().step_by(step).filter_map(|p| local_normal(*p, &all).map(|n| (p - robot, n))).collect();
        if points.len() < MIN_POINTS {
            return None;
        }
        let info = self.cov.try_inverse()?;
        let temper = EFFECTIVE_POINTS / points.len() as f64 / (NOISE_MM * NOISE_MM);
        let deg = std::f64::consts::PI / 180.0;
        let pos_sd = self.cov[(0, 0)].max(self.cov[(1, 1)]).sqrt();
        let mut reach = (SEARCH_SIGMAS * pos_sd).clamp(MIN_REACH_MM, MAX_REACH_MM);
        let mut delta = Vector3::zeros();
        let mut h_all = Matrix3::zeros();
        let mut matched = 0usize;
        for _ in 0..ITERATIONS {
            let (mut h, mut g) = (Matrix3::zeros(), Vector3::zeros());
            matched = 0;
            for (p, n) in &points {
                let v = turn(*p, delta.z);
                let q = robot + v + Vector2::new(delta.x, delta.y);
                let Some(s) = self.field.surface_near(q, reach) else { continue };
                let r = s.normal.dot(&(q - s.point));
                if r.abs() > reach || s.normal.dot(&turn(*n, delta.z)).abs() < MIN_NORMAL_COS {
                    continue;
                }
                matched += 1;
                // d(turn(p, θ))/dθ at θ: turn(p, θ) turned a further 90° clockwise: (v.y, −v.x).
                let j = Vector3::new(s.normal.x, s.normal.y, (s.normal.x * v.y - s.normal.y * v.x) * deg);
                h += j * j.transpose() * temper;
                g += j * (r * temper);
            }
            h_all = h;
            let Some(step) = (h + info).try_inverse() else { return None };
            let change = -(step * (g + info * delta));
            delta += change;
            if change.x.hypot(change.y) < 1.0 && change.z.abs() < 0.05 {
                break;
            }
            reach = (reach * 0.6).max(MIN_REACH_MM);
        }
        let support = matched as f64 / points.len() as f64;
        self.status.last_support = support;
        let placed: Vec<Vector2<f64>> = points.iter().map(|(p, _)| robot + turn(*p, delta.z) + Vector2::new(delta.x, delta.y)).collect();
        self.judge_lost(support, &placed, map);
        let too_far = delta.x.hypot(delta.y) > MAX_REACH_MM || delta.z.abs() > MAX_TURN_DEG;
        if support < MIN_SUPPORT || matched < MIN_POINTS || too_far {
            return None;
        }
        let mut cov = (h_all + info).try_inverse()?;
        cov[(0, 0)] = cov[(0, 0)].max(MIN_SD_MM * MIN_SD_MM);
        cov[(1, 1)] = cov[(1, 1)].max(MIN_SD_MM * MIN_SD_MM);
        cov[(2, 2)] = cov[(2, 2)].max(MIN_SD_DEG * MIN_SD_DEG);
        self.cov = cov;
        self.status.matches += 1;
        Some(PoseCorrection { heading_deg: delta.z, dx_mm: delta.x, dy_mm: delta.y })
    }

    /// A window that matches nothing while lying where the robot's body has driven contradicts the map.
    fn judge_lost(&mut self, support: f64, placed: &[Vector2<f64>], map: Option<&ExplorationMap>) {
        if support >= MIN_SUPPORT {
            self.lost_streak = 0;
            return;
        }
        let Some(map) = map else { return };
        let deep_open = |q: &Vector2<f64>| {
            let (c, r) = map.cell_of(q.x, q.y);
            [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)].iter().all(|(dc, dr)| map.get(c + dc, r + dr) == Cell::Open)
        };
        let contradicting = placed.iter().filter(|q| deep_open(q)).count() as f64 / placed.len().max(1) as f64;
        if support <= LOST_SUPPORT && contradicting >= CONTRADICTION_SHARE {
            self.lost_streak = self.lost_streak.saturating_add(1);
        }
    }
}

/// The unit normal of the straight surface `p` lies on, from the window's points around it; `None` at a
/// corner, a leg or a lone hit.
fn local_normal(p: Vector2<f64>, window: &[Vector2<f64>]) -> Option<Vector2<f64>> {
    let around: Vec<Vector2<f64>> = window.iter().copied().filter(|q| (q - p).norm_squared() <= LINE_RADIUS_MM * LINE_RADIUS_MM).collect();
    super::hit_field::line_normal(&around)
}

/// At the start the pose is what it was set to: certain to a few millimetres and a degree.
fn initial_cov() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(MIN_SD_MM * MIN_SD_MM, MIN_SD_MM * MIN_SD_MM, 1.0))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A closed room given as wall segments; the IR range from the bumper straight ahead, if within
    /// the sensor's 800 mm.
    pub(crate) struct Room {
        pub walls: Vec<(Vector2<f64>, Vector2<f64>)>,
    }

    impl Room {
        pub fn rect(w: f64, h: f64) -> Room {
            let c = [Vector2::new(0.0, 0.0), Vector2::new(w, 0.0), Vector2::new(w, h), Vector2::new(0.0, h)];
            Room { walls: (0..4).map(|i| (c[i], c[(i + 1) % 4])).collect() }
        }

        pub fn range_mm(&self, p: Pose, radius_mm: f64) -> Option<f64> {
            let o = Vector2::new(p.x_mm, p.y_mm);
            let d = forward(p.heading_deg);
            let mut best = f64::INFINITY;
            for (a, b) in &self.walls {
                let e = b - a;
                let den = d.x * e.y - d.y * e.x;
                if den.abs() < 1e-12 {
                    continue;
                }
                let w = a - o;
                let t = (w.x * e.y - w.y * e.x) / den;
                let u = (w.x * d.y - w.y * d.x) / den;
                if t > 0.0 && (0.0..=1.0).contains(&u) {
                    best = best.min(t);
                }
            }
            let r = best - radius_mm;
            (r <= 800.0).then_some(r.max(0.0))
        }
    }

    /// Drives straight, and turns on the spot by `turn_deg` when a wall is within 150 mm; returns the
    /// true pose after each 15 ms frame and the frame's true (distance, turn).
    pub(crate) fn bounce(room: &Room, start: Pose, frames: usize, turn_deg: f64) -> Vec<(Pose, f64, f64)> {
        let mut pose = start;
        let mut turning = 0u32;
        let mut out = Vec::with_capacity(frames);
        for _ in 0..frames {
            let (d, a) = if turning > 0 {
                turning -= 1;
                (0.0, 1.5)
            } else {
                (3.0, 0.0)
            };
            let step = forward(pose.heading_deg) * d;
            pose = Pose { x_mm: pose.x_mm + step.x, y_mm: pose.y_mm + step.y, heading_deg: normalize_deg(pose.heading_deg + a) };
            if turning == 0 && room.range_mm(pose, 165.0).is_some_and(|r| r < 150.0) {
                turning = (turn_deg / 1.5) as u32;
            }
            out.push((pose, d, a));
        }
        out
    }

    /// Odometry with the encoders' per-reading jitter of the emulator's table 7-1 model (3 % per wheel)
    /// and what a calibration leaves of the table's bias (1 % of distance, 0.3 % of turns).
    pub(crate) struct Odometry {
        pub rng: u64,
        pub noise: bool,
    }

    impl Odometry {
        fn gauss(&mut self) -> f64 {
            // Sum of uniforms (xorshift): enough of a bell for a test, and dependency-free.
            let mut sum = 0.0;
            for _ in 0..12 {
                self.rng ^= self.rng << 13;
                self.rng ^= self.rng >> 7;
                self.rng ^= self.rng << 17;
                sum += (self.rng >> 11) as f64 / (1u64 << 53) as f64;
            }
            sum - 6.0
        }

        /// The reading (distance, turn) for a true step.
        pub fn read(&mut self, d: f64, a: f64) -> (f64, f64) {
            if !self.noise {
                return (d, a);
            }
            let base = 258.0;
            let (l, r) = (d - a.to_radians() * base / 2.0, d + a.to_radians() * base / 2.0);
            let (l, r) = (l * (1.0 + 0.03 * self.gauss()), r * (1.0 + 0.03 * self.gauss()));
            ((l + r) / 2.0 * 0.99, ((r - l) / base).to_degrees() * 1.003)
        }
    }

    /// The tracked pose after one odometry reading (distance, turn), along the chord.
    pub(crate) fn dead_reckon(tracked: Pose, od: f64, oa: f64) -> Pose {
        let h = tracked.heading_deg + oa / 2.0;
        Pose { x_mm: tracked.x_mm + forward(h).x * od, y_mm: tracked.y_mm + forward(h).y * od, heading_deg: normalize_deg(tracked.heading_deg + oa) }
    }

    /// The tracked pose with a localisation correction applied (as the tracker applies it).
    pub(crate) fn corrected(tracked: Pose, c: &PoseCorrection) -> Pose {
        Pose { x_mm: tracked.x_mm + c.dx_mm, y_mm: tracked.y_mm + c.dy_mm, heading_deg: normalize_deg(tracked.heading_deg + c.heading_deg) }
    }

    struct Run {
        errors_mm: Vec<f64>,
        errors_deg: Vec<f64>,
        /// |Δy|: across a corridor along x.
        errors_y_mm: Vec<f64>,
        status: ScanMatchStatus,
        lost_at: Option<usize>,
    }

    pub(crate) fn p95(v: &[f64]) -> f64 {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s[(s.len() * 95 / 100).min(s.len() - 1)]
    }

    /// The robot bounces around `room` for `frames`; the tracked pose integrates the odometry and, with
    /// `matching`, takes the matcher's corrections. `disturb(frame, truth, tracked)` may move either.
    fn closed_loop(room: &Room, frames: usize, noise: bool, matching: bool, mut disturb: impl FnMut(usize, &mut Pose, &mut Pose)) -> Run {
        let start = Pose { x_mm: 1000.0, y_mm: 1200.0, heading_deg: 17.0 };
        let path = bounce(room, start, frames, 130.0);
        let mut odo = Odometry { rng: 0x9e37_79b9_7f4a_7c15, noise };
        let mut m = ScanMatcher::new(165.0);
        let mut map = ExplorationMap::new(100.0).expect("cell size");
        let mut tracked = start;
        let mut shift = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        let mut run = Run { errors_mm: Vec::new(), errors_deg: Vec::new(), errors_y_mm: Vec::new(), status: ScanMatchStatus::default(), lost_at: None };
        for (i, (planned, d, a)) in path.iter().enumerate() {
            // The truth is the planned path plus whatever a disturbance moved it by since.
            let mut truth = Pose { x_mm: planned.x_mm + shift.x_mm, y_mm: planned.y_mm + shift.y_mm, heading_deg: planned.heading_deg };
            let (od, oa) = odo.read(*d, *a);
            tracked = dead_reckon(tracked, od, oa);
            let before = truth;
            disturb(i, &mut truth, &mut tracked);
            shift.x_mm += truth.x_mm - before.x_mm;
            shift.y_mm += truth.y_mm - before.y_mm;
            let _ = map.mark_footprint(tracked, 165.0);
            if matching {
                if let Some(c) = m.observe(tracked, od, room.range_mm(truth, 165.0), Bumps::default(), Some(&map)) {
                    tracked = corrected(tracked, &c);
                }
                if run.lost_at.is_none() && m.status().lost {
                    run.lost_at = Some(i);
                }
            }
            run.errors_mm.push((truth.x_mm - tracked.x_mm).hypot(truth.y_mm - tracked.y_mm));
            run.errors_deg.push(normalize_deg(truth.heading_deg - tracked.heading_deg).abs());
            run.errors_y_mm.push((truth.y_mm - tracked.y_mm).abs());
        }
        run.status = m.status();
        run
    }

    #[test]
    fn exact_odometry_stays_exact() {
        let room = Room::rect(4000.0, 3000.0);
        let run = closed_loop(&room, 20_000, false, true, |_, _, _| {});
        assert!(run.status.matches > 20, "{:?}", run.status);
        let (mm, deg) = (run.errors_mm.iter().copied().fold(0.0, f64::max), run.errors_deg.iter().copied().fold(0.0, f64::max));
        assert!(mm < 25.0 && deg < 0.5, "worst {mm:.1} mm, {deg:.2}°, {:?}", run.status);
        assert!(!run.status.lost);
    }

    #[test]
    fn an_offset_pose_converges_back() {
        // The reference is built for 8000 frames (2 min), then the tracked pose is knocked 80 mm and 2.5° off.
        let room = Room::rect(4000.0, 3000.0);
        let run = closed_loop(&room, 20_000, false, true, |i, _, tracked| {
            if i == 8000 {
                *tracked = Pose { x_mm: tracked.x_mm + 60.0, y_mm: tracked.y_mm - 50.0, heading_deg: tracked.heading_deg + 2.5 };
            }
        });
        assert!(run.errors_mm[8000] > 70.0);
        let tail = &run.errors_mm[15_000..];
        let tail_deg = &run.errors_deg[15_000..];
        // Measured: 41 mm and 0.9° (the window straddling the knock is not rigid, so the first matches
        // after it are partial); the knock was 78 mm and 2.5°.
        assert!(p95(tail) < 55.0 && p95(tail_deg) < 1.3, "p95 after {:.1} mm {:.2}°, {:?}", p95(tail), p95(tail_deg), run.status);
    }

    #[test]
    fn noisy_odometry_stays_bounded_where_it_alone_drifts() {
        let room = Room::rect(4000.0, 3000.0);
        let alone = closed_loop(&room, 40_000, true, false, |_, _, _| {});
        let matched = closed_loop(&room, 40_000, true, true, |_, _, _| {});
        let (a, m) = (p95(&alone.errors_mm), p95(&matched.errors_mm));
        let (ad, md) = (p95(&alone.errors_deg), p95(&matched.errors_deg));
        assert!(a > 200.0 && ad > 3.0, "odometry alone should drift: {a:.0} mm, {ad:.1}°");
        // Measured: 202 mm and 6.4° against 601 mm and 23°.
        assert!(m < 0.5 * a && md < 0.5 * ad && m < 300.0 && md < 8.0, "matched p95 {m:.0} mm, {md:.2}° (alone {a:.0} mm, {ad:.1}°), {:?}", matched.status);
        assert!(!matched.status.lost);
    }

    #[test]
    fn a_corridor_is_held_across_and_does_not_run_away_along_it() {
        let room = Room::rect(8000.0, 1200.0);
        let run = closed_loop(&room, 40_000, true, true, |_, _, _| {});
        let alone = closed_loop(&room, 40_000, true, false, |_, _, _| {});
        let (across, across_alone) = (p95(&run.errors_y_mm), p95(&alone.errors_y_mm));
        eprintln!("corridor: across {across:.0} mm (alone {across_alone:.0}), all {:.0} mm (alone {:.0}), {:.1}° (alone {:.1}°)", p95(&run.errors_mm), p95(&alone.errors_mm), p95(&run.errors_deg), p95(&alone.errors_deg));
        assert!(across < 0.5 * across_alone, "across the corridor {across:.0} mm vs {across_alone:.0} mm alone");
        // Along it the walls say nothing; the end walls now and then. It must not run away.
        assert!(p95(&run.errors_mm) < p95(&alone.errors_mm), "{:.0} vs {:.0} mm alone", p95(&run.errors_mm), p95(&alone.errors_mm));
        assert!(p95(&run.errors_deg) < p95(&alone.errors_deg));
    }

    #[test]
    fn a_kidnapped_robot_is_flagged() {
        let room = Room::rect(4000.0, 3000.0);
        // Carried off 1.2 m and turned 40° without the odometry knowing, after 3 minutes.
        let run = closed_loop(&room, 20_000, false, true, |i, truth, _| {
            if i == 12_000 {
                *truth = Pose { x_mm: truth.x_mm + 900.0, y_mm: truth.y_mm + 800.0, heading_deg: truth.heading_deg };
            }
        });
        let at = run.lost_at.unwrap_or_else(|| panic!("never flagged: {:?}", run.status));
        assert!(at > 12_000, "flagged before the kidnap, at {at}");
    }
}
