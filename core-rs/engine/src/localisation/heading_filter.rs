//! The wall-grid heading prior as a Kalman filter (`tracker.localisation = walls-filter`).
//!
//! `wall_heading` corrects the heading by a fixed share of each line's disagreement with a grid learnt
//! from the first three agreeing lines. Here a line's angle, modulo 90°, is taken for what it is: the
//! wall grid's angle plus the heading error it was seen under. Both are unknown: the grid is an angle
//! of the building, the heading error a random walk that starts at zero (the tracked frame is the start
//! pose) and grows with every millimetre the wheels turn and at every bump. So the two are estimated
//! together, by a two-state Kalman filter over (heading error, grid): lines seen early, with little
//! drift, fix the grid; later lines mostly measure the drift and correct it by as much as their fit and
//! the drift since the last correction say. The gate is three standard deviations of the predicted
//! disagreement (within bounds), so a long stretch without walls widens it and walls far off the grid
//! (diagonals, round furniture) are ignored. The filter starts once `GRID_VOTES` lines agree; a room
//! that is not right-angled switches it off as in `wall_heading`.

use super::wall_heading::{off_grid_deg, RightAngleJudge, WallHeadingStatus, GRID_AGREE_DEG, GRID_VOTES};
use super::wall_line::WallLine;

/// Votes kept while no grid is known (the oldest go first).
const MAX_VOTES: usize = 64;
/// The odometry's heading random walk, deg² per metre of wheel travel (mean of both wheels' |travel|,
/// so turning on the spot counts): measured on `emss-sim` runs with `tracker.localisation = none`,
/// noise on (table 7-1 model, 3 % per-wheel jitter): 0.15–0.30 deg²/m over 1–17 minute lags.
pub const DRIFT_DEG2_PER_M: f64 = 0.3;
/// Extra heading variance at each new bumper contact: the body slips against the wall, deg².
const BUMP_DEG2: f64 = 2.0;
/// A line's angle error besides its fit: the pose moves during the run and the heading reading lags
/// the truth by up to a degree while turning (integer angle packets), deg².
const LINE_FLOOR_DEG2: f64 = 0.36;
/// The grid's variance before any line (effectively unknown), deg².
const GRID_PRIOR_DEG2: f64 = 900.0;
/// The gate on a line's disagreement with the grid: `GATE_SIGMAS` standard deviations, within these
/// bounds, deg.
const GATE_SIGMAS: f64 = 3.0;
const MIN_GATE_DEG: f64 = 5.0;
const MAX_GATE_DEG: f64 = 15.0;

/// One line's angle, kept while the grid is not known yet.
#[derive(Debug, Clone, Copy)]
struct Vote {
    angle_deg: f64,
    var_deg2: f64,
    travel_m: f64,
}

#[derive(Debug, Clone, Default)]
pub struct HeadingFilter {
    votes: Vec<Vote>,
    grid_deg: Option<f64>,
    /// Heading error estimated and not yet handed out as a correction, deg.
    error_deg: f64,
    /// Covariance of (heading error, grid), deg².
    p_ee: f64,
    p_eg: f64,
    p_gg: f64,
    /// Wheel travel so far, m.
    travel_m: f64,
    judged: RightAngleJudge,
    corrections: u32,
    last_correction_deg: f64,
}

impl HeadingFilter {
    pub fn status(&self) -> WallHeadingStatus {
        WallHeadingStatus {
            corrections: self.corrections,
            last_correction_deg: self.last_correction_deg,
            heading_uncertainty_deg: 2.0 * self.heading_var_deg2().sqrt(),
            ..self.judged.status(self.grid_deg)
        }
    }

    pub fn grid_deg(&self) -> Option<f64> {
        self.grid_deg.filter(|_| self.right_angled())
    }

    /// The heading error's variance, deg² (before a grid: the drift since the start).
    pub fn heading_var_deg2(&self) -> f64 {
        self.p_ee
    }

    fn right_angled(&self) -> bool {
        self.grid_deg.is_some() && self.judged.right_angled()
    }

    /// The odometry moved: `wheel_travel_mm` (mean of both wheels' |travel|), and whether a bumper
    /// contact just began. The heading error's variance grows by the drift model.
    pub fn predict(&mut self, wheel_travel_mm: f64, bump_began: bool) {
        if wheel_travel_mm.is_finite() && wheel_travel_mm > 0.0 {
            let m = wheel_travel_mm / 1000.0;
            self.travel_m += m;
            self.p_ee += DRIFT_DEG2_PER_M * m;
        }
        if bump_began {
            self.p_ee += BUMP_DEG2;
        }
    }

    /// The heading correction a line calls for, deg (`None`: it says nothing about the heading).
    pub fn judge(&mut self, line: &WallLine) -> Option<f64> {
        let var_deg2 = line_var_deg2(line);
        let Some(grid) = self.grid_deg else {
            self.vote(Vote { angle_deg: line.angle_deg.rem_euclid(90.0), var_deg2, travel_m: self.travel_m });
            return None;
        };
        let off = off_grid_deg(line.angle_deg, grid + self.error_deg);
        if !off.is_finite() {
            return None;
        }
        let s = self.p_ee + 2.0 * self.p_eg + self.p_gg + var_deg2;
        let gate = (GATE_SIGMAS * s.sqrt()).clamp(MIN_GATE_DEG, MAX_GATE_DEG);
        self.judged.judge(off, gate, false);
        if off.abs() > gate {
            return None;
        }
        self.update(off, var_deg2);
        if !self.right_angled() {
            return None;
        }
        // The tracked heading takes the estimated error back; the estimate restarts from zero (its
        // variance stays: the correction is only as good as the estimate).
        let c = -self.error_deg;
        self.error_deg = 0.0;
        self.corrections += 1;
        self.last_correction_deg = c;
        Some(c)
    }

    /// The Kalman update with a line that disagrees with (grid + heading error) by `innovation_deg`.
    fn update(&mut self, innovation_deg: f64, var_deg2: f64) {
        // The line measures grid + heading error: H = [1 1].
        let s = self.p_ee + 2.0 * self.p_eg + self.p_gg + var_deg2;
        let k_e = (self.p_ee + self.p_eg) / s;
        let k_g = (self.p_eg + self.p_gg) / s;
        self.error_deg += k_e * innovation_deg;
        if let Some(g) = self.grid_deg.as_mut() {
            *g = (*g + k_g * innovation_deg).rem_euclid(90.0);
        }
        // P ← (I − K H) P.
        let (ee, eg, gg) = (self.p_ee, self.p_eg, self.p_gg);
        self.p_ee = ee - k_e * (ee + eg);
        self.p_eg = eg - k_e * (eg + gg);
        self.p_gg = gg - k_g * (eg + gg);
        // Rounding must never make a variance negative.
        self.p_ee = self.p_ee.max(0.0);
        self.p_gg = self.p_gg.max(0.0);
    }

    fn vote(&mut self, v: Vote) {
        if self.votes.len() >= MAX_VOTES {
            self.votes.remove(0);
        }
        self.votes.push(v);
        // The first angle that `GRID_VOTES` lines agree on (modulo 90°) starts the filter.
        let Some(first) = self.votes.iter().position(|a| self.votes.iter().filter(|b| off_grid_deg(b.angle_deg, a.angle_deg).abs() <= GRID_AGREE_DEG).count() >= GRID_VOTES) else {
            return;
        };
        let anchor = self.votes[first].angle_deg;
        let agreeing: Vec<Vote> = self.votes.iter().copied().filter(|b| off_grid_deg(b.angle_deg, anchor).abs() <= GRID_AGREE_DEG).collect();
        self.votes.clear();
        // Replay the agreeing lines through the filter, each under the drift of its own time: the
        // heading error was zero at the start and grew by the model, so early lines weigh the most.
        let (now_m, now_var) = (self.travel_m, self.p_ee);
        self.grid_deg = Some(anchor);
        self.error_deg = 0.0;
        self.p_ee = 0.0;
        self.p_eg = 0.0;
        self.p_gg = GRID_PRIOR_DEG2;
        let mut at_m = 0.0;
        for v in agreeing {
            self.p_ee += DRIFT_DEG2_PER_M * (v.travel_m - at_m).max(0.0);
            at_m = v.travel_m;
            let off = off_grid_deg(v.angle_deg, self.grid_deg.unwrap_or(anchor) + self.error_deg);
            self.update(off, v.var_deg2);
        }
        // Then on to now (bumps since the start included, through the variance they added).
        let since_start = DRIFT_DEG2_PER_M * now_m;
        self.p_ee += (now_var - since_start).max(0.0) + DRIFT_DEG2_PER_M * (now_m - at_m).max(0.0);
    }
}

/// The variance of a line's angle, deg²: the fit's slope error (RMS off the line over the spread along
/// it, fewer points worse) and the floor for what the fit cannot see.
fn line_var_deg2(line: &WallLine) -> f64 {
    let n = line.points.len().max(2) as f64;
    let sd_along_mm = (line.span_mm / 12f64.sqrt()).max(1.0);
    let fit_rad = line.rms_mm.max(0.5) / (sd_along_mm * n.sqrt());
    let fit_deg = fit_rad.to_degrees();
    let v = LINE_FLOOR_DEG2 + fit_deg * fit_deg;
    if v.is_finite() {
        v
    } else {
        MAX_GATE_DEG * MAX_GATE_DEG
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn wall(angle_deg: f64) -> WallLine {
        // 20 points, 3 mm RMS over 400 mm: a fit error of about 0.1°, the floor dominates.
        WallLine { angle_deg, rms_mm: 3.0, span_mm: 400.0, points: vec![Vector2::zeros(); 20], robot: Vector2::zeros(), last_hit_travel_mm: 0.0 }
    }

    /// Learns the grid at `grid` from three lines and judges ten more on it, so the room is taken as
    /// right-angled; the heading drifted by nothing in between.
    fn learnt(grid: f64) -> HeadingFilter {
        let mut h = HeadingFilter::default();
        for k in 0..13 {
            h.predict(500.0, false);
            assert_eq!(h.judge(&wall(grid + 90.0 * f64::from(k % 4))).map(|c| c.abs() < 1e-9), if k >= 12 { Some(true) } else { None });
        }
        h
    }

    #[test]
    fn the_grid_is_learnt_from_agreeing_walls_and_then_corrects_the_heading_toward_it() {
        let mut h = HeadingFilter::default();
        for a in [10.0, 100.0, 190.0] {
            h.predict(500.0, false);
            assert_eq!(h.judge(&wall(a)), None, "no corrections while learning");
        }
        let g = h.status().grid_deg.expect("grid learnt");
        assert!((g - 10.0).abs() < 1e-9, "{g}");
        for a in [10.0, 100.0, 10.0, 190.0, 280.0, 10.0, 100.0, 10.0, 190.0] {
            h.predict(500.0, false);
            assert_eq!(h.judge(&wall(a)), None, "no corrections before the room is judged right-angled");
        }
        assert!(!h.status().right_angled, "nine lines are not enough to judge");
        // 20 m later the heading has drifted by +3°: walls appear 3° turned, and with a 6 deg² drift
        // variance against a line's 0.4 deg² most of it is taken back.
        h.predict(20_000.0, false);
        let c = h.judge(&wall(103.0)).expect("a correction");
        assert!(c < -2.5 && c > -3.0, "{c}");
        // A diagonal wall (45° off the grid) says nothing.
        assert_eq!(h.judge(&wall(55.0)), None);
    }

    #[test]
    fn the_correction_is_weighed_by_the_drift_since_the_last_one() {
        // Right after a correction a line that disagrees by 1° is mostly noise; after 30 m of driving
        // the same disagreement is mostly drift.
        let mut soon = learnt(0.0);
        let mut late = learnt(0.0);
        soon.predict(100.0, false);
        late.predict(30_000.0, false);
        let (cs, cl) = (soon.judge(&wall(1.0)).unwrap(), late.judge(&wall(1.0)).unwrap());
        assert!(cs > -0.5 && cl < -0.9, "soon {cs}, late {cl}");
        // A bump makes the heading doubtful too.
        let mut bumped = learnt(0.0);
        bumped.predict(100.0, true);
        assert!(bumped.judge(&wall(1.0)).unwrap() < cs - 0.3);
    }

    #[test]
    fn early_lines_fix_the_grid_more_than_late_ones() {
        // The grid is 0°; the first line is seen after 1 m (little drift), then the heading drifts to
        // +2° over 40 m and two more lines vote at 2°. The grid leans to the early line.
        let mut h = HeadingFilter::default();
        h.predict(1000.0, false);
        h.judge(&wall(0.0));
        h.predict(40_000.0, false);
        h.judge(&wall(92.0));
        h.judge(&wall(182.0));
        let g = h.status().grid_deg.unwrap();
        assert!(g.abs() < 0.5 || g > 89.5, "grid {g}");
        assert!(h.error_deg > 1.0, "the rest is heading error: {}", h.error_deg);
    }

    #[test]
    fn the_gate_widens_with_the_drift() {
        // 6° off just after learning is beyond the gate; after 200 m of driving without walls it is not.
        let mut near = learnt(0.0);
        near.predict(100.0, false);
        assert_eq!(near.judge(&wall(6.0)), None);
        let mut far = learnt(0.0);
        far.predict(200_000.0, false);
        assert!(far.judge(&wall(6.0)).is_some_and(|c| c < -5.0));
    }

    #[test]
    fn a_room_that_is_not_right_angled_switches_the_prior_off() {
        let mut h = HeadingFilter::default();
        for a in [0.0, 90.0, 180.0] {
            h.judge(&wall(a));
        }
        // A hexagonal arena: walls every 60°, so two of three are 30° off the grid.
        let mut corrections = 0;
        for k in 0..30 {
            h.predict(1000.0, false);
            corrections += h.judge(&wall(f64::from(k) * 60.0 + 1.0)).is_some() as u32;
        }
        assert!(!h.status().right_angled, "{:?}", h.status());
        assert_eq!(corrections, 0, "no corrections in a room that is not right-angled");
    }

    #[test]
    fn disagreeing_walls_never_make_a_grid() {
        let mut h = HeadingFilter::default();
        for a in [0.0, 20.0, 40.0, 65.0, 80.0] {
            assert_eq!(h.judge(&wall(a)), None);
        }
        assert_eq!(h.status().grid_deg, None);
    }

    #[test]
    fn garbage_lines_never_poison_the_filter() {
        let mut h = learnt(0.0);
        h.predict(f64::NAN, false);
        h.predict(-5.0, false);
        let bad = WallLine { rms_mm: f64::NAN, span_mm: 0.0, ..wall(1.0) };
        let _ = h.judge(&bad);
        assert!(h.p_ee.is_finite() && h.p_gg.is_finite() && h.error_deg.is_finite(), "{h:?}");
        assert!(h.status().grid_deg.is_some_and(f64::is_finite));
    }
}
