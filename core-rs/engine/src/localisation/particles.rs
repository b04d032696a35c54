//! Monte Carlo localisation against the robot's own older hits (issue 12: `tracker.localisation =
//! particles`).
//!
//! A cloud of pose hypotheses follows the odometry, each with the random walk the noise-on runs
//! measured (heading and position variance per millimetre of wheel travel, more at a bump), and is
//! weighed by what the sensors say against a likelihood field of the obstacles the robot placed long
//! enough ago (`likelihood_field`): hits join it only after `DELAY_MM` of progress, so the cloud is not
//! pulled onto its own fresh, equally drifted hits. Each IR reading's end point should lie on an old
//! obstacle (table 7-2's noise, growing with range); a new bump puts the bumper's contact point on
//! one. (Penalising rays through old obstacles and a body standing on one was tried: in 20-minute
//! runs it made the position p95 1.0–2.3× worse, the old map's noise dots and grazing rays firing it.) The evidence is tempered (one ray's neighbouring
//! readings are not independent) and the cloud is resampled when its effective size falls below half.
//! The estimate is the weighted mean, its spread the covariance the viewport draws. Unlike a local
//! matcher, a hypothesis far from the tracked pose survives if the sensors favour it, so errors beyond
//! a matcher's reach are recovered; a tracked pose that contradicts the old map read after read (hits
//! in space the body has driven, far from anything old) is flagged lost.

use std::collections::VecDeque;

use nalgebra::Vector2;

use super::likelihood_field::{LikelihoodField, FAR_MM};
use super::rng::Rng;
use super::scan_match::{Bumps, ScanMatchStatus};
use super::PoseCorrection;
use crate::geometry::{forward, left_of, normalize_deg, Pose};
use crate::maps::exploration::{Cell, ExplorationMap};

/// Hypotheses in the cloud.
pub const PARTICLES: usize = 256;
/// Fixed seed: the engine has no entropy, and runs must repeat.
const SEED: u64 = 0x5eed_0f_c10d;
/// Progress (distance plus `TURN_MM_PER_DEG` per degree turned) before a hit joins the reference.
const DELAY_MM: f64 = 3000.0;
const TURN_MM_PER_DEG: f64 = 2.0;
/// Wheel travel per degree turned on the spot (half the 258 mm wheel base), for the heading walk.
const TURN_WHEEL_MM_PER_DEG: f64 = 129.0 * std::f64::consts::PI / 180.0;
/// IR hits beyond this (from the bumper) are not used: table 7-2 flattens and its noise grows.
const MAX_RANGE_MM: f64 = 700.0;
/// Readings whose hit lands closer than this to the last one used add nothing new.
const MIN_SPACING_MM: f64 = 20.0;
/// The random walk between readings: variance per mm of driving along and across the heading (mm²/mm)
/// and of the heading per mm of wheel travel (deg²/mm). The noise-on runs' heading error grows by
/// 0.15–0.30 deg² per metre (docs/BENCHMARKS.md), but single IR readings hold the heading too weakly:
/// with that much heading spread the cloud's mean heading wandered (heading p95 7–20° against 5–8°
/// with `walls` in 20-minute runs), so the cloud gets an eighth of it; and where the wall-grid prior
/// holds the heading (a right-angled building) none at all: the prior turns every particle with the
/// tracked pose, and the cloud estimates the position only (with heading spread, 2-hour runs ended
/// 10–14° off where `walls` ended 6–7°).
const VAR_ALONG_MM2_PER_MM: f64 = 0.5;
const VAR_ACROSS_MM2_PER_MM: f64 = 0.1;
const VAR_DEG2_PER_MM: f64 = 0.5e-4;
/// The same, and the bump's heading slip, while a wall-grid prior holds the heading (see
/// `set_heading_held`).
const HELD_VAR_DEG2_PER_MM: f64 = 0.0;
/// A new bump: the body may slip against what it hit.
const BUMP_SD_MM: f64 = 20.0;
const BUMP_SD_DEG: f64 = 0.5;
/// One IR end point's spread about its surface: the grid's resolution and odometry over the delay,
/// plus table 7-2's noise growing with range.
const HIT_SD_MM: f64 = 30.0;
const HIT_SD_PER_MM: f64 = 0.04;
/// The share of readings that are explained by nothing old (new surfaces, noise): keeps one reading
/// from wiping out a hypothesis.
const P_UNEXPLAINED: f64 = 0.2;
/// The bumper's contact point's spread about an old obstacle.
const BUMP_HIT_SD_MM: f64 = 50.0;
/// Evidence per reading is raised to this power: readings a couple of centimetres apart along one ray
/// are far from independent.
const TEMPER: f64 = 0.35;
/// Lost: of the last `LOST_WINDOW` telling readings, at least `LOST_SHARE` contradict the old map.
const LOST_WINDOW: usize = 30;
const LOST_MIN: usize = 12;
const LOST_SHARE: f64 = 0.6;
/// How far beyond a reading's surface the body must have driven for the reading to contradict the map.
const BEYOND_MM: f64 = 150.0;

#[derive(Debug, Clone, Copy)]
struct Particle {
    x: f64,
    y: f64,
    heading_deg: f64,
    /// Unit vectors of the heading, kept so straight frames cost no trigonometry.
    ahead: Vector2<f64>,
    left: Vector2<f64>,
    log_w: f64,
}

impl Particle {
    fn at(x: f64, y: f64, heading_deg: f64) -> Self {
        let h = normalize_deg(heading_deg);
        Particle { x, y, heading_deg: h, ahead: forward(h), left: left_of(h), log_w: 0.0 }
    }

    fn turn(&mut self, deg: f64) {
        self.heading_deg = normalize_deg(self.heading_deg + deg);
        self.ahead = forward(self.heading_deg);
        self.left = left_of(self.heading_deg);
    }

    fn xy(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }
}

#[derive(Debug, Clone)]
pub struct ParticleFilter {
    radius_mm: f64,
    particles: Vec<Particle>,
    rng: Rng,
    field: LikelihoodField,
    /// Hits placed with the estimate, waiting for `DELAY_MM` of progress before they join the field.
    pending: VecDeque<(Vector2<f64>, f64)>,
    progress_mm: f64,
    /// The tracked pose as the last frame left it (after its correction): the next frame's odometry is
    /// the step from it.
    last: Option<Pose>,
    /// Wheel travel and driving since the cloud last took its random walk.
    walk_wheel_mm: f64,
    walk_drive_mm: f64,
    last_hit: Option<Vector2<f64>>,
    was_bumped: bool,
    /// The last telling readings: `true` where the estimate contradicted the old map.
    verdicts: VecDeque<bool>,
    /// A wall-grid prior holds the heading: the cloud takes no heading walk of its own.
    heading_held: bool,
    status: ScanMatchStatus,
}

impl ParticleFilter {
    /// `radius_mm`: the body radius (the IR range is measured from the bumper).
    pub fn new(radius_mm: f64) -> Self {
        ParticleFilter {
            radius_mm,
            particles: Vec::new(),
            rng: Rng::new(SEED),
            field: LikelihoodField::default(),
            pending: VecDeque::new(),
            progress_mm: 0.0,
            last: None,
            walk_wheel_mm: 0.0,
            walk_drive_mm: 0.0,
            last_hit: None,
            was_bumped: false,
            verdicts: VecDeque::new(),
            heading_held: false,
            status: ScanMatchStatus::default(),
        }
    }

    /// What the filter knows, in the scan matcher's terms (the snapshot's and the viewport's): readings
    /// weighed (`tries`), resamplings (`matches`), the reference's size, the cloud's covariance.
    pub fn status(&self) -> ScanMatchStatus {
        let (_, cov, sd_h) = self.moments();
        ScanMatchStatus {
            window_points: self.pending.len(),
            reference_hits: self.field.points(),
            sd_x_mm: cov[0].sqrt(),
            sd_y_mm: cov[2].sqrt(),
            cov_xy_mm2: cov[1],
            sd_heading_deg: sd_h,
            lost: self.lost(),
            ..self.status
        }
    }

    fn lost(&self) -> bool {
        let bad = self.verdicts.iter().filter(|b| **b).count();
        self.verdicts.len() >= LOST_MIN && bad as f64 >= LOST_SHARE * self.verdicts.len() as f64
    }

    /// Whether a wall-grid prior holds the heading (the room was judged right-angled): the particles
    /// then keep the heading the tracked pose has, and the cloud estimates the position.
    pub fn set_heading_held(&mut self, held: bool) {
        self.heading_held = held;
    }

    /// The pose jumped to a known place (a re-anchor): the reference was placed with the drift the jump
    /// removed, so it starts over, and the cloud is rebuilt about the new pose.
    pub fn pose_jumped(&mut self) {
        self.field.clear();
        self.pending.clear();
        self.particles.clear();
        self.last = None;
        self.last_hit = None;
        self.verdicts.clear();
    }

    /// One sensor frame: the tracked pose after its odometry (and any other correction this frame), the
    /// distance driven in it, the IR range from the bumper, the bumpers, and the robot map (for the lost
    /// check). Returns the correction that moves the tracked pose onto the cloud's mean, after readings
    /// that weighed the cloud.
    pub fn observe(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>, bumps: Bumps, map: Option<&ExplorationMap>) -> Option<PoseCorrection> {
        if !(pose.x_mm.is_finite() && pose.y_mm.is_finite() && pose.heading_deg.is_finite() && pose.x_mm.abs() < 1.0e7 && pose.y_mm.abs() < 1.0e7) {
            return None;
        }
        let moved_mm = if moved_mm.is_finite() { moved_mm.abs().min(1000.0) } else { 0.0 };
        let Some(last) = self.last else {
            self.particles = (0..PARTICLES).map(|_| Particle::at(pose.x_mm, pose.y_mm, pose.heading_deg)).collect();
            self.last = Some(pose);
            return None;
        };
        let turned_deg = normalize_deg(pose.heading_deg - last.heading_deg);
        self.follow(last, pose, turned_deg);
        self.progress_mm += moved_mm + turned_deg.abs() * TURN_MM_PER_DEG;
        self.walk_drive_mm += moved_mm;
        self.walk_wheel_mm += moved_mm + turned_deg.abs() * TURN_WHEEL_MM_PER_DEG;
        self.release_pending();

        let bumped = bumps.left || bumps.right;
        let new_bump = bumped && !self.was_bumped;
        self.was_bumped = bumped;
        let mut weighed = false;
        if new_bump {
            self.walk(BUMP_SD_MM, BUMP_SD_DEG);
            self.weigh_bump(bumps);
            weighed = true;
        }
        let hit = ir_range_mm.filter(|r| r.is_finite() && (0.0..=MAX_RANGE_MM).contains(r));
        let robot = Vector2::new(pose.x_mm, pose.y_mm);
        let point = hit.map(|r| robot + forward(pose.heading_deg) * (self.radius_mm + r));
        if let Some(p) = point {
            if self.last_hit.is_none_or(|q| (q - p).norm() >= MIN_SPACING_MM) {
                self.last_hit = Some(p);
                self.walk(0.0, 0.0);
                self.weigh_reading(hit.unwrap_or_default(), map);
                weighed = true;
            }
        }
        let correction = weighed.then(|| self.settle(pose)).flatten();
        let corrected = correction.map_or(pose, |c| Pose { x_mm: pose.x_mm + c.dx_mm, y_mm: pose.y_mm + c.dy_mm, heading_deg: normalize_deg(pose.heading_deg + c.heading_deg) });
        self.last = Some(corrected);
        // What the robot sees now joins the reference later, placed where the estimate puts it.
        if let Some(r) = hit.filter(|_| weighed) {
            self.pending.push_back((Vector2::new(corrected.x_mm, corrected.y_mm) + forward(corrected.heading_deg) * (self.radius_mm + r), self.progress_mm));
        }
        if new_bump {
            let contact = Vector2::new(corrected.x_mm, corrected.y_mm) + forward(corrected.heading_deg + bump_side_deg(bumps)) * self.radius_mm;
            self.pending.push_back((contact, self.progress_mm));
        }
        correction
    }

    /// Every particle makes the frame's step: the tracked pose's chord, taken in the last frame's
    /// heading, is laid off from the particle's own heading (exact composition), then the turn.
    fn follow(&mut self, last: Pose, now: Pose, turned_deg: f64) {
        let step = Vector2::new(now.x_mm - last.x_mm, now.y_mm - last.y_mm);
        let (along, across) = (step.dot(&forward(last.heading_deg)), step.dot(&left_of(last.heading_deg)));
        for p in &mut self.particles {
            let d = p.ahead * along + p.left * across;
            p.x += d.x;
            p.y += d.y;
            if turned_deg != 0.0 {
                p.turn(turned_deg);
            }
        }
    }

    /// The random walk since the last one, plus `extra_mm` / `extra_deg` of standard deviation.
    fn walk(&mut self, extra_mm: f64, extra_deg: f64) {
        let (var_per_mm, extra_deg) = if self.heading_held { (HELD_VAR_DEG2_PER_MM, 0.0) } else { (VAR_DEG2_PER_MM, extra_deg) };
        let var_h = var_per_mm * self.walk_wheel_mm + extra_deg * extra_deg;
        let var_along = VAR_ALONG_MM2_PER_MM * self.walk_drive_mm + extra_mm * extra_mm;
        let var_across = VAR_ACROSS_MM2_PER_MM * self.walk_drive_mm + extra_mm * extra_mm;
        self.walk_wheel_mm = 0.0;
        self.walk_drive_mm = 0.0;
        if var_h <= 0.0 && var_along <= 0.0 {
            return;
        }
        let (sd_h, sd_a, sd_c) = (var_h.sqrt(), var_along.sqrt(), var_across.sqrt());
        for p in &mut self.particles {
            let (a, c) = (self.rng.normal() * sd_a, self.rng.normal() * sd_c);
            let d = p.ahead * a + p.left * c;
            p.x += d.x;
            p.y += d.y;
            let dh = self.rng.normal() * sd_h;
            p.turn(dh);
        }
    }

    /// An IR reading `range_mm` from the bumper, for every particle.
    fn weigh_reading(&mut self, range_mm: f64, map: Option<&ExplorationMap>) {
        let reach = self.radius_mm + range_mm;
        let sd = HIT_SD_MM + HIT_SD_PER_MM * range_mm;
        for p in &mut self.particles {
            let end = p.xy() + p.ahead * reach;
            let d = self.field.distance_mm(end);
            p.log_w += TEMPER * ((1.0 - P_UNEXPLAINED) * (-0.5 * (d / sd).powi(2)).exp() + P_UNEXPLAINED).ln();
        }
        self.status.tries += 1;
        self.judge(range_mm, map);
    }

    /// A new bump: the bumper's contact point should lie on an old obstacle.
    fn weigh_bump(&mut self, bumps: Bumps) {
        let side = bump_side_deg(bumps);
        for p in &mut self.particles {
            let contact = p.xy() + forward(p.heading_deg + side) * self.radius_mm;
            let d = self.field.distance_mm(contact);
            let ll = ((1.0 - P_UNEXPLAINED) * (-0.5 * (d / BUMP_HIT_SD_MM).powi(2)).exp() + P_UNEXPLAINED).ln();
            p.log_w += TEMPER * ll;
        }
    }

    /// Whether this reading, seen from the cloud's mean, contradicts the old map (a hit in space the
    /// body has driven where nothing old is) or agrees with it; other
    /// readings (new ground) say nothing. Lost is only flagged: spreading the cloud when lost was tried
    /// and made 2-hour runs worse (a false alarm throws away a good estimate; nav2_depot seed 2 ended
    /// 11 m off).
    fn judge(&mut self, range_mm: f64, map: Option<&ExplorationMap>) {
        let (m, _, _) = self.moments();
        let Some(m) = m else { return };
        let probe = Particle::at(m.x_mm, m.y_mm, m.heading_deg);
        let reach = self.radius_mm + range_mm;
        let end = probe.xy() + probe.ahead * reach;
        let d = self.field.distance_mm(end);
        let sd = HIT_SD_MM + HIT_SD_PER_MM * range_mm;
        // Where the reading puts a surface, and a little beyond it (inside the obstacle), the body
        // has driven: the pose is wrong. (The end point alone is not enough: in a narrow corridor the
        // driven band reaches the wall's own cells.)
        let beyond = probe.xy() + probe.ahead * (reach + BEYOND_MM);
        let driven = map.is_some_and(|m| m.get_at_mm(end.x, end.y) == Cell::Open && m.get_at_mm(beyond.x, beyond.y) == Cell::Open);
        let verdict = if d <= 2.0 * sd {
            Some(false)
        } else if d >= FAR_MM && driven {
            Some(true)
        } else {
            None
        };
        let Some(v) = verdict else { return };
        self.verdicts.push_back(v);
        while self.verdicts.len() > LOST_WINDOW {
            self.verdicts.pop_front();
        }
    }

    /// After readings: resample if the cloud has thinned, and return the correction onto its mean.
    fn settle(&mut self, pose: Pose) -> Option<PoseCorrection> {
        let max = self.particles.iter().map(|p| p.log_w).fold(f64::NEG_INFINITY, f64::max);
        if !max.is_finite() {
            // Nothing finite to weigh by (cannot happen with finite readings): start the weights over.
            self.particles.iter_mut().for_each(|p| p.log_w = 0.0);
            return None;
        }
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for p in &mut self.particles {
            p.log_w -= max;
            let w = p.log_w.exp();
            sum += w;
            sum_sq += w * w;
        }
        if sum * sum < 0.5 * self.particles.len() as f64 * sum_sq {
            self.resample(sum);
            self.status.matches += 1;
        }
        let (m, _, _) = self.moments();
        let m = m?;
        let c = PoseCorrection { heading_deg: normalize_deg(m.heading_deg - pose.heading_deg), dx_mm: m.x_mm - pose.x_mm, dy_mm: m.y_mm - pose.y_mm };
        (c.heading_deg.abs() > 1e-6 || c.dx_mm.abs() > 1e-3 || c.dy_mm.abs() > 1e-3).then_some(c)
    }

    /// Low-variance (systematic) resampling: one random offset, equally spaced picks.
    fn resample(&mut self, sum: f64) {
        let n = self.particles.len();
        let step = sum / n as f64;
        let mut target = self.rng.uniform() * step;
        let mut acc = 0.0;
        let mut out = Vec::with_capacity(n);
        for p in &self.particles {
            acc += p.log_w.exp();
            while acc > target && out.len() < n {
                out.push(Particle { log_w: 0.0, ..*p });
                target += step;
            }
        }
        while out.len() < n {
            // Rounding at the end of the sum: repeat the last particle.
            let last = out.last().copied().or_else(|| self.particles.last().copied());
            let Some(p) = last else { break };
            out.push(Particle { log_w: 0.0, ..p });
        }
        self.particles = out;
    }

    /// Weighted mean pose, x/y covariance (xx, xy, yy in mm²) and heading standard deviation (deg).
    fn moments(&self) -> (Option<Pose>, [f64; 3], f64) {
        let Some(first) = self.particles.first() else { return (None, [0.0; 3], 0.0) };
        let max = self.particles.iter().map(|p| p.log_w).fold(f64::NEG_INFINITY, f64::max);
        let (mut sw, mut sx, mut sy, mut sh) = (0.0, 0.0, 0.0, 0.0);
        for p in &self.particles {
            let w = (p.log_w - max).exp();
            sw += w;
            sx += w * p.x;
            sy += w * p.y;
            sh += w * normalize_deg(p.heading_deg - first.heading_deg);
        }
        if !(sw > 0.0) {
            return (None, [0.0; 3], 0.0);
        }
        let (mx, my, mh) = (sx / sw, sy / sw, first.heading_deg + sh / sw);
        let (mut cxx, mut cxy, mut cyy, mut chh) = (0.0, 0.0, 0.0, 0.0);
        for p in &self.particles {
            let w = (p.log_w - max).exp() / sw;
            let (dx, dy, dh) = (p.x - mx, p.y - my, normalize_deg(p.heading_deg - mh));
            cxx += w * dx * dx;
            cxy += w * dx * dy;
            cyy += w * dy * dy;
            chh += w * dh * dh;
        }
        (Some(Pose { x_mm: mx, y_mm: my, heading_deg: normalize_deg(mh) }), [cxx, cxy, cyy], chh.sqrt())
    }

    /// Hits that have waited long enough join the reference.
    fn release_pending(&mut self) {
        while let Some(&(p, at)) = self.pending.front() {
            if self.progress_mm - at < DELAY_MM {
                break;
            }
            self.field.add(p);
            self.pending.pop_front();
        }
    }
}

/// Where on the bumper a bump touched, relative to the heading: one side's switch, or both (ahead).
fn bump_side_deg(bumps: Bumps) -> f64 {
    match (bumps.left, bumps.right) {
        (true, false) => 45.0,
        (false, true) => -45.0,
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::super::scan_match::tests::{bounce, corrected, dead_reckon, p95, Odometry, Room};
    use super::super::{LocalisationKind, WallLocaliser};
    use super::*;

    struct Run {
        errors_mm: Vec<f64>,
        errors_deg: Vec<f64>,
        /// |Δy|: across a corridor along x.
        errors_y_mm: Vec<f64>,
        status: ScanMatchStatus,
        lost_at: Option<usize>,
    }

    /// The robot bounces around `room` for `frames` (true ray casts, the emulator's table 7-1 odometry
    /// jitter with `noise`); the tracked pose integrates the odometry and, with `filter`, takes the
    /// corrections of `tracker.localisation = particles` (the cloud and the wall-grid heading prior).
    /// `disturb(frame, truth, tracked)` may move either.
    fn closed_loop(room: &Room, frames: usize, noise: bool, filter: bool, disturb: impl FnMut(usize, &mut Pose, &mut Pose)) -> Run {
        closed_loop_with(LocalisationKind::Particles, room, frames, noise, filter, disturb)
    }

    fn closed_loop_with(kind: LocalisationKind, room: &Room, frames: usize, noise: bool, filter: bool, mut disturb: impl FnMut(usize, &mut Pose, &mut Pose)) -> Run {
        let start = Pose { x_mm: 1000.0, y_mm: 1200.0, heading_deg: 17.0 };
        let path = bounce(room, start, frames, 130.0);
        let mut odo = Odometry { rng: 0x9e37_79b9_7f4a_7c15, noise };
        let mut l = WallLocaliser::for_kind(kind, 165.0).expect("a localiser");
        let mut map = ExplorationMap::new(100.0).expect("cell size");
        let mut tracked = start;
        let mut shift = Vector2::zeros();
        let mut run = Run { errors_mm: Vec::new(), errors_deg: Vec::new(), errors_y_mm: Vec::new(), status: ScanMatchStatus::default(), lost_at: None };
        for (i, (planned, d, a)) in path.iter().enumerate() {
            let mut truth = Pose { x_mm: planned.x_mm + shift.x, y_mm: planned.y_mm + shift.y, heading_deg: planned.heading_deg };
            let (od, oa) = odo.read(*d, *a);
            tracked = dead_reckon(tracked, od, oa);
            let before = truth;
            disturb(i, &mut truth, &mut tracked);
            shift += Vector2::new(truth.x_mm - before.x_mm, truth.y_mm - before.y_mm);
            let _ = map.mark_footprint(tracked, 165.0);
            if filter {
                if let Some(c) = l.observe_frame(tracked, od, room.range_mm(truth, 165.0), false, Bumps::default(), Some(&map)) {
                    tracked = corrected(tracked, &c);
                }
                if run.lost_at.is_none() && l.status().scan.is_some_and(|s| s.lost) {
                    run.lost_at = Some(i);
                }
            }
            run.errors_mm.push((truth.x_mm - tracked.x_mm).hypot(truth.y_mm - tracked.y_mm));
            run.errors_deg.push(normalize_deg(truth.heading_deg - tracked.heading_deg).abs());
            run.errors_y_mm.push((truth.y_mm - tracked.y_mm).abs());
        }
        run.status = l.status().scan.unwrap_or_default();
        run
    }

    fn tail_p95(v: &[f64], from: usize) -> f64 {
        p95(&v[from..])
    }

    #[test]
    fn exact_odometry_is_left_nearly_alone() {
        let room = Room::rect(4000.0, 3000.0);
        let run = closed_loop(&room, 40_000, false, true, |_, _, _| {});
        // Measured 115 mm and 2.8° (p95): the cloud's own spread and the heading prior's share.
        assert!(run.status.tries > 500 && run.status.reference_hits > 500, "{:?}", run.status);
        assert!(p95(&run.errors_mm) < 160.0 && p95(&run.errors_deg) < 3.5, "{:.0} mm {:.2}°", p95(&run.errors_mm), p95(&run.errors_deg));
        assert_eq!(run.lost_at, None);
    }

    #[test]
    fn a_knocked_pose_is_pulled_back() {
        // After 2 minutes the tracked pose is knocked 156 mm off (odometry exact otherwise).
        let room = Room::rect(4000.0, 3000.0);
        let run = closed_loop(&room, 20_000, false, true, |i, _, tracked| {
            if i == 8000 {
                *tracked = Pose { x_mm: tracked.x_mm + 120.0, y_mm: tracked.y_mm - 100.0, ..*tracked };
            }
        });
        assert!(run.errors_mm[8000] > 150.0);
        // Measured: 65 mm (p95 of the last 6000 frames; 22 mm mean over the last 4000).
        let tail = tail_p95(&run.errors_mm, 14_000);
        assert!(tail < 85.0, "p95 after the knock {tail:.0} mm, {:?}", run.status);
    }

    #[test]
    fn noisy_odometry_stays_bounded_where_it_alone_drifts() {
        let room = Room::rect(4000.0, 3000.0);
        let alone = closed_loop(&room, 40_000, true, false, |_, _, _| {});
        let run = closed_loop(&room, 40_000, true, true, |_, _, _| {});
        let (a, m, ad, md) = (p95(&alone.errors_mm), p95(&run.errors_mm), p95(&alone.errors_deg), p95(&run.errors_deg));
        assert!(a > 500.0 && ad > 15.0, "odometry alone should drift: {a:.0} mm {ad:.1}°");
        // Measured: 322 mm and 7.7° against 601 mm and 23° alone. (The wall-grid prior without the
        // cloud, `wall-heading`, holds this small room to 281 mm and 8.6°: here the cloud adds nothing
        // to the position; in the corridor below it does.)
        assert!(m < 0.65 * a && md < 0.5 * ad, "{m:.0} mm {md:.1}° (alone {a:.0} mm {ad:.1}°), {:?}", run.status);
        assert_eq!(run.lost_at, None);
    }

    #[test]
    fn a_corridor_is_held_across_and_along() {
        let c = Room::rect(8000.0, 1200.0);
        let alone = closed_loop(&c, 40_000, true, false, |_, _, _| {});
        let run = closed_loop(&c, 40_000, true, true, |_, _, _| {});
        let prior = closed_loop_with(LocalisationKind::WallHeading, &c, 40_000, true, true, |_, _, _| {});
        let (across, across_alone, across_prior) = (p95(&run.errors_y_mm), p95(&alone.errors_y_mm), p95(&prior.errors_y_mm));
        // Measured: across 510 mm against 1202 mm alone and 647 mm with the wall-grid prior without the
        // cloud; in all 521 mm against 1256 mm alone and 649 mm with the prior.
        assert!(across < 0.5 * across_alone && across < across_prior, "across {across:.0} mm (alone {across_alone:.0}, prior {across_prior:.0})");
        assert!(p95(&run.errors_mm) < p95(&prior.errors_mm), "{:.0} mm (prior alone {:.0})", p95(&run.errors_mm), p95(&prior.errors_mm));
        assert!(p95(&run.errors_mm) < 0.5 * p95(&alone.errors_mm), "{:.0} mm (alone {:.0})", p95(&run.errors_mm), p95(&alone.errors_mm));
    }

    #[test]
    fn a_kidnapped_robot_is_flagged() {
        let room = Room::rect(4000.0, 3000.0);
        // Carried 1.2 m without the odometry knowing, after 3 minutes.
        let run = closed_loop(&room, 20_000, false, true, |i, truth, _| {
            if i == 12_000 {
                *truth = Pose { x_mm: truth.x_mm + 900.0, y_mm: truth.y_mm + 800.0, ..*truth };
            }
        });
        let at = run.lost_at.unwrap_or_else(|| panic!("never flagged: {:?}", run.status));
        // Measured: flagged 3078 frames (46 s) after.
        assert!(at > 12_000 && at < 16_000, "flagged at {at}");
    }

    #[test]
    fn garbage_input_is_ignored_and_the_cloud_repeats() {
        let mut a = ParticleFilter::new(165.0);
        let mut b = ParticleFilter::new(165.0);
        let p = Pose { x_mm: 500.0, y_mm: 500.0, heading_deg: 0.0 };
        for f in [&mut a, &mut b] {
            assert!(f.observe(Pose { x_mm: f64::NAN, ..p }, 1.0, Some(100.0), Bumps::default(), None).is_none());
            assert!(f.observe(Pose { x_mm: 1.0e12, ..p }, 1.0, Some(100.0), Bumps::default(), None).is_none());
            for i in 0..3000 {
                let q = Pose { x_mm: 500.0 + f64::from(i % 1000), ..p };
                let range = [Some(f64::NAN), Some(-5.0), Some(1.0e9), Some(300.0), None][i as usize % 5];
                let _ = f.observe(q, if i % 7 == 0 { f64::INFINITY } else { 1.0 }, range, Bumps { left: i % 50 == 0, right: false }, None);
            }
        }
        let (sa, sb) = (a.status(), b.status());
        assert_eq!(sa, sb);
        assert!(sa.sd_x_mm.is_finite() && sa.sd_heading_deg.is_finite() && sa.tries > 0);
    }
}
