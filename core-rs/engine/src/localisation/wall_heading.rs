//! The heading prior of a building whose walls meet at right angles ("Manhattan world").
//!
//! A wall line's angle is the wall's true angle plus the heading error it was seen under. The wall
//! grid (the walls' angle modulo 90°) is learnt from the first `GRID_VOTES` lines that agree — early,
//! while the heading has hardly drifted. From then on each line within the tolerance of the grid
//! corrects the heading by part of the difference. The tolerance grows with the distance driven since
//! the last correction (drift grows with it), so a long stretch without walls does not lock the prior
//! out; walls far off the grid (diagonals, round furniture) are ignored. A heading that drifted past
//! the tolerance's cap is caught again when walls across each other agree on how far it drifted. A
//! room that is not right-angled (most lines off the grid) switches the prior off rather than let it
//! pull the heading toward a grid that is not there.

use serde::{Deserialize, Serialize};

use super::wall_line::WallLine;
use crate::geometry::normalize_deg;

/// Lines that must agree (within `GRID_AGREE_DEG`, modulo 90°) before the grid is taken as known.
pub(super) const GRID_VOTES: usize = 3;
pub(super) const GRID_AGREE_DEG: f64 = 4.0;
/// Lines that end before the robot has driven this far come from the spin on the start pose: their
/// heading error is the spin's alone (no translation has happened), so two of them that agree fix the
/// grid better than any three lines seen later, which carry whatever drift the first metres brought.
const START_SPIN_TRAVEL_MM: f64 = 100.0;
const START_SPIN_VOTES: usize = 2;
/// A line within this much of the grid corrects the heading; plus the drift allowance below.
const BASE_TOLERANCE_DEG: f64 = 5.0;
const TOLERANCE_PER_M_DEG: f64 = 0.25;
const MAX_TOLERANCE_DEG: f64 = 15.0;
/// Share of a line's disagreement with the grid taken as the heading's error (one line is noisy).
const GAIN: f64 = 0.6;
/// The room is right-angled while at least this share of the lines judged lies on the grid.
const MIN_ON_GRID_SHARE: f64 = 0.75;
/// A line counts as on the grid, for judging whether the room is right-angled, within the correction's
/// tolerance but never more than this: a hexagonal room's walls lie 30° off any right-angled grid.
const ON_GRID_MAX_DEG: f64 = 12.0;
/// Lines judged before the share is trusted either way.
const MIN_LINES_JUDGED: u32 = 10;
/// A line beyond the tolerance's cap still corrects when this many of the lines judged just before it
/// agree with it (within `GRID_AGREE_DEG`, as they would be seen now), one of them across it. A
/// heading that drifted past the cap (a stretch whose walls were too few to correct it; measured: 8
/// lines in the first 70 m) shows as walls of both directions off by the same amount; judged one by
/// one they all lay off the grid, and the prior switched itself off for the rest of the run. A
/// slanted wall seen again and again agrees with itself, never with a wall across it.
const AGREEING_LINES: usize = 2;
/// The lines judged just before, kept for that agreement.
const AGREEMENT_LINES: usize = 4;
/// How far an agreement reaches: the drift allowance without the tolerance's cap, and never beyond
/// this (walls 45° off the grid are as near to it one way as the other).
const MAX_AGREED_DEG: f64 = 40.0;

/// What the prior knows, for the snapshot and the figures.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct WallHeadingStatus {
    /// The wall grid's angle modulo 90°, once learnt, deg.
    pub grid_deg: Option<f64>,
    /// Lines judged against the grid, and of those the ones on it.
    pub lines_judged: u32,
    pub lines_on_grid: u32,
    /// Whether the room looks right-angled enough for the prior to correct the heading.
    pub right_angled: bool,
    pub corrections: u32,
    /// The last correction applied, deg.
    pub last_correction_deg: f64,
    /// How far the heading may have drifted since the last correction (the tolerance in force), deg.
    pub heading_uncertainty_deg: f64,
}

#[derive(Debug, Clone, Default)]
pub struct WallHeading {
    /// Each line's angle modulo 90° and the distance driven when its last hit was taken, mm.
    votes: Vec<(f64, f64)>,
    grid_deg: Option<f64>,
    travel_at_correction_mm: f64,
    judged: RightAngleJudge,
    corrections: u32,
    last_correction_deg: f64,
    tolerance_deg: f64,
    /// The last lines: each one's offset from the grid as it would be seen now (each correction
    /// since turned it with the heading) and its direction, deg; the newest last.
    recent: std::collections::VecDeque<RecentLine>,
}

impl WallHeading {
    pub fn status(&self) -> WallHeadingStatus {
        WallHeadingStatus {
            corrections: self.corrections,
            last_correction_deg: self.last_correction_deg,
            heading_uncertainty_deg: self.tolerance_deg.max(BASE_TOLERANCE_DEG),
            ..self.judged.status(self.grid_deg)
        }
    }

    pub fn grid_deg(&self) -> Option<f64> {
        self.grid_deg.filter(|_| self.right_angled())
    }

    fn right_angled(&self) -> bool {
        self.grid_deg.is_some() && self.judged.right_angled()
    }

    /// The heading correction a line calls for, deg (`None`: it says nothing about the heading).
    /// `travel_mm` is the distance driven so far.
    pub fn judge(&mut self, line: &WallLine, travel_mm: f64) -> Option<f64> {
        let since_m = (travel_mm - self.travel_at_correction_mm).max(0.0) / 1000.0;
        let drift_allowance_deg = BASE_TOLERANCE_DEG + TOLERANCE_PER_M_DEG * since_m;
        self.tolerance_deg = drift_allowance_deg.min(MAX_TOLERANCE_DEG);
        let Some(grid) = self.grid_deg else {
            self.vote(line.angle_deg, line.last_hit_travel_mm, travel_mm);
            return None;
        };
        let off = off_grid_deg(line.angle_deg, grid);
        let agreeing: Vec<&RecentLine> = self.recent.iter().filter(|r| (off - r.off_deg).abs() <= GRID_AGREE_DEG).collect();
        let across = agreeing.iter().any(|r| normalize_deg(2.0 * (line.angle_deg - r.angle_deg)).abs() > 90.0);
        // Only beyond the tolerance's cap: within it each line is judged on its own (walls of an
        // irregular room agree by chance too often to take them whole there: measured). And only as
        // far as the drift since the last correction could reach.
        let reach_deg = drift_allowance_deg.min(MAX_AGREED_DEG);
        // Lines that agree are one measurement of the drift, better than any of them: taken whole.
        let agreed_off_deg = (agreeing.len() >= AGREEING_LINES && across && off.abs() > MAX_TOLERANCE_DEG && off.abs() <= reach_deg)
            .then(|| (off + agreeing.iter().map(|r| r.off_deg).sum::<f64>()) / (agreeing.len() + 1) as f64);
        let agreed = agreed_off_deg.is_some();
        self.judged.judge(off, self.tolerance_deg, agreed);
        if self.recent.len() >= AGREEMENT_LINES {
            self.recent.pop_front();
        }
        self.recent.push_back(RecentLine { off_deg: off, angle_deg: line.angle_deg });
        if !(off.abs() <= self.tolerance_deg || agreed) || !self.right_angled() {
            return None;
        }
        let c = agreed_off_deg.map_or(-GAIN * off, |a| -a);
        for r in &mut self.recent {
            r.off_deg += c;
        }
        self.corrections += 1;
        self.last_correction_deg = c;
        self.travel_at_correction_mm = travel_mm;
        Some(c)
    }

    /// A line's vote: its angle, the distance driven at its last hit and now, mm.
    fn vote(&mut self, angle_deg: f64, hit_travel_mm: f64, travel_mm: f64) {
        self.votes.push((angle_deg.rem_euclid(90.0), hit_travel_mm));
        let spin: Vec<f64> = self.votes.iter().filter(|v| v.1 <= START_SPIN_TRAVEL_MM).map(|v| v.0).collect();
        // Lines end after their last hit; the first whose hits came after the spin says it is over.
        let spinning = hit_travel_mm <= START_SPIN_TRAVEL_MM;
        // The start spin's lines first, once it is over (or once they alone are enough); then, if
        // they were too few to agree, the first angle `GRID_VOTES` lines of any time agree on.
        let grid = if spinning {
            agreed(&spin, GRID_VOTES)
        } else {
            agreed(&spin, START_SPIN_VOTES).or_else(|| agreed(&self.votes.iter().map(|v| v.0).collect::<Vec<_>>(), GRID_VOTES))
        };
        if let Some(g) = grid {
            self.grid_deg = Some(g);
            self.travel_at_correction_mm = travel_mm;
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct RecentLine {
    off_deg: f64,
    angle_deg: f64,
}

/// The first angle (modulo 90°) that at least `votes` of the angles agree on, as their mean.
fn agreed(angles: &[f64], votes: usize) -> Option<f64> {
    angles.iter().find_map(|&a| {
        let near: Vec<f64> = angles.iter().map(|&b| off_grid_deg(b, a)).filter(|d| d.abs() <= GRID_AGREE_DEG).collect();
        (near.len() >= votes).then(|| (a + near.iter().sum::<f64>() / near.len() as f64).rem_euclid(90.0))
    })
}

/// `angle` relative to the grid, wrapped into [−45°, 45°).
pub fn off_grid_deg(angle_deg: f64, grid_deg: f64) -> f64 {
    (angle_deg - grid_deg + 45.0).rem_euclid(90.0) - 45.0
}

/// The latest lines judged, whose common offset from the grid is the heading's drift.
const RECENT_LINES: usize = 9;
/// Fewest recent lines whose median is taken as the common offset.
const MIN_RECENT_LINES: usize = 5;

/// Whether the room is right-angled: the lines judged against the grid and those on it (shared with
/// `heading_filter`).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RightAngleJudge {
    pub lines_judged: u32,
    pub lines_on_grid: u32,
    /// The last `RECENT_LINES` lines' offsets from the grid, deg (a ring; `recent_n` of them filled).
    recent: [f64; RECENT_LINES],
    recent_n: usize,
}

impl RightAngleJudge {
    /// A line `off_deg` off the grid, judged with the tolerance in force. It is on the grid when it is
    /// within the tolerance of it, or within `GRID_AGREE_DEG` of the recent lines' common offset: walls
    /// at right angles seen under a heading that has drifted all lie off the grid by the same amount,
    /// and counting them off would switch the prior off just when the heading needs it most (a room
    /// whose walls are not at right angles gives offsets that do not agree). `agreed`: the line agrees
    /// with recent lines across it (see `AGREEING_LINES`), so it is on the grid however far off.
    pub fn judge(&mut self, off_deg: f64, tolerance_deg: f64, agreed: bool) {
        if !off_deg.is_finite() {
            return;
        }
        self.recent[self.lines_judged as usize % RECENT_LINES] = off_deg;
        self.lines_judged += 1;
        self.recent_n = (self.recent_n + 1).min(RECENT_LINES);
        let within = off_deg.abs() <= tolerance_deg.min(ON_GRID_MAX_DEG);
        let shared = self.shared_offset_deg().is_some_and(|m| (off_deg - m).abs() <= GRID_AGREE_DEG);
        self.lines_on_grid += u32::from(within || shared || agreed);
    }

    /// The recent lines' median offset, when there are enough of them and it is a drift the
    /// correction could still take back.
    fn shared_offset_deg(&self) -> Option<f64> {
        if self.recent_n < MIN_RECENT_LINES {
            return None;
        }
        let mut r: Vec<f64> = self.recent[..self.recent_n].to_vec();
        r.sort_by(f64::total_cmp);
        Some(r[r.len() / 2]).filter(|m| m.abs() <= MAX_TOLERANCE_DEG)
    }

    /// The judgement's part of the status, with the grid it was made against.
    pub fn status(&self, grid_deg: Option<f64>) -> WallHeadingStatus {
        WallHeadingStatus {
            grid_deg,
            lines_judged: self.lines_judged,
            lines_on_grid: self.lines_on_grid,
            right_angled: grid_deg.is_some() && self.right_angled(),
            ..WallHeadingStatus::default()
        }
    }

    /// Not before enough lines were judged: a wrong pull early costs more than a late start.
    pub fn right_angled(&self) -> bool {
        self.lines_judged >= MIN_LINES_JUDGED && f64::from(self.lines_on_grid) >= MIN_ON_GRID_SHARE * f64::from(self.lines_judged)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn wall(angle_deg: f64) -> WallLine {
        wall_at(angle_deg, 0.0)
    }

    /// A wall line whose last hit was taken after `travel_mm` of driving.
    fn wall_at(angle_deg: f64, travel_mm: f64) -> WallLine {
        WallLine { angle_deg, rms_mm: 3.0, span_mm: 400.0, points: Vec::new(), robot: Vector2::zeros(), last_hit_travel_mm: travel_mm }
    }

    #[test]
    fn the_grid_is_learnt_from_agreeing_walls_and_then_corrects_the_heading_toward_it() {
        let mut h = WallHeading::default();
        for a in [10.0, 100.0, 190.0] {
            assert_eq!(h.judge(&wall(a), 0.0), None, "no corrections while learning");
        }
        let g = h.status().grid_deg.expect("grid learnt");
        assert!((g - 10.0).abs() < 1e-9, "{g}");
        for a in [10.0, 100.0, 10.0, 190.0, 280.0, 10.0, 100.0, 10.0, 190.0] {
            assert_eq!(h.judge(&wall(a), 100.0), None, "no corrections before the room is judged right-angled");
        }
        assert!(!h.status().right_angled, "nine lines are not enough to judge");
        // The heading drifted by +3°: walls appear 3° turned; the correction is −GAIN·3°.
        let c = h.judge(&wall(103.0), 200.0).expect("a correction");
        assert!((c + GAIN * 3.0).abs() < 1e-9, "{c}");
        // A diagonal wall (45° off the grid) says nothing.
        assert_eq!(h.judge(&wall(55.0), 300.0), None);
    }

    #[test]
    fn walls_seen_under_a_drifted_heading_keep_the_prior_on() {
        let mut h = WallHeading::default();
        for (i, a) in [0.0, 90.0, 180.0].iter().enumerate() {
            h.judge(&wall(*a), 100.0 * i as f64);
        }
        for k in 0..10 {
            h.judge(&wall(90.0 * f64::from(k) + 0.5), 1000.0 + 500.0 * f64::from(k));
        }
        assert!(h.status().right_angled);
        // The heading then drifts 9° (a stretch of curves): every wall of the right-angled building
        // now lies 9° off the grid, more than the tolerance until the drift allowance has grown.
        let mut corrections = 0;
        for k in 0..16 {
            corrections += u32::from(h.judge(&wall(90.0 * f64::from(k) + 9.0), 6000.0 + 2500.0 * f64::from(k)).is_some());
        }
        assert!(h.status().right_angled, "the walls agree with each other: {:?}", h.status());
        assert!(corrections >= 1, "the drift is taken back once the tolerance reaches it: {:?}", h.status());
    }

    /// The grid learnt at 0° and the room judged right-angled, all within the first metre.
    fn learnt_at_0() -> WallHeading {
        let mut h = WallHeading::default();
        for k in 0..13 {
            h.judge(&wall(90.0 * f64::from(k % 4)), 50.0 * f64::from(k));
        }
        assert!(h.status().right_angled, "{:?}", h.status());
        h
    }

    /// Walls seen after `travel_mm` of driving, `off_deg` off the grid, alternately along and across
    /// it (or all along it), each seen under the corrections made so far; returns those corrections.
    fn walls_off(h: &mut WallHeading, off_deg: f64, travel_mm: f64, across: bool) -> Vec<f64> {
        let mut corrections = Vec::new();
        for k in 0..6 {
            let dir = if across { 90.0 * f64::from(k % 2) } else { 180.0 * f64::from(k % 2) };
            let a = off_deg + dir + corrections.iter().sum::<f64>();
            if let Some(c) = h.judge(&wall(a), travel_mm + 200.0 * f64::from(k)) {
                corrections.push(c);
            }
        }
        corrections
    }

    #[test]
    fn a_heading_drifted_beyond_the_tolerance_is_caught_again_by_walls_that_agree() {
        // 80 m without a wall that corrected: the heading drifted by 18°, past the tolerance's 15°
        // cap. Every wall now lies 18° off; walls of both directions agree on it, so the room stays
        // right-angled and the heading is taken back.
        let mut h = learnt_at_0();
        let corrections = walls_off(&mut h, 18.0, 80_000.0, true);
        assert!(h.status().right_angled, "{:?}", h.status());
        let left: f64 = 18.0 + corrections.iter().sum::<f64>();
        assert!(corrections.len() >= 3 && left.abs() < 3.0, "{corrections:?}: {left}° left");
    }

    #[test]
    fn agreeing_walls_say_nothing_beyond_the_drift_the_travel_allows() {
        // The same walls 18° off, a metre after the grid was learnt: no drift gets that far so soon
        // (a wing of the building turned by 18°, not the heading).
        let mut h = learnt_at_0();
        assert_eq!(walls_off(&mut h, 18.0, 1000.0, true), Vec::<f64>::new());
        // Walls 30° off after 80 m (a hexagonal bay): beyond the allowance still.
        let mut h = learnt_at_0();
        assert_eq!(walls_off(&mut h, 30.0, 80_000.0, true), Vec::<f64>::new());
    }

    #[test]
    fn one_slanted_wall_seen_again_and_again_is_not_an_agreement() {
        // A wall 18° off the grid, driven along in runs after 80 m: its lines agree with each other,
        // but no wall across it does, so it is a slanted wall, not a turned heading.
        let mut h = learnt_at_0();
        assert_eq!(walls_off(&mut h, 18.0, 80_000.0, false), Vec::<f64>::new());
    }

    #[test]
    fn garbage_lines_never_poison_the_agreement() {
        // Lines with no finite angle say nothing, and the walls after them are judged as before.
        let mut h = learnt_at_0();
        for (k, a) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY].iter().enumerate() {
            assert_eq!(h.judge(&wall(*a), 80_000.0 + 100.0 * k as f64), None);
        }
        let corrections = walls_off(&mut h, 18.0, 81_000.0, true);
        let left: f64 = 18.0 + corrections.iter().sum::<f64>();
        assert!(left.abs() < 3.0 && h.status().right_angled, "{corrections:?}: {left}° left");
    }

    #[test]
    fn a_room_that_is_not_right_angled_switches_the_prior_off() {
        let mut h = WallHeading::default();
        for a in [0.0, 90.0, 180.0] {
            h.judge(&wall(a), 0.0);
        }
        // A hexagonal arena: walls every 60°, so two of three are 30° off the grid.
        let mut corrections = 0;
        for k in 0..30 {
            corrections += h.judge(&wall(f64::from(k) * 60.0 + 1.0), 1000.0 * f64::from(k)).is_some() as u32;
        }
        assert!(!h.status().right_angled, "{:?}", h.status());
        assert_eq!(corrections, 0, "no corrections in a room that is not right-angled");
    }

    #[test]
    fn the_start_spins_lines_fix_the_grid_before_the_drifted_later_ones() {
        // Two walls seen in the spin on the start pose at 1.0° and 91.2° (grid 1.1°); then, after the
        // first metres drifted the heading by 3°, three lines at 4°, 94°, 184°. The first three agreeing
        // lines of any time (1.0, 1.2, 4.0) would make a grid of 2.07°: the spin's two make it 1.1°.
        let mut h = WallHeading::default();
        assert_eq!(h.judge(&wall(1.0), 260.0), None, "a line ends once the robot drove on without a hit");
        assert_eq!(h.judge(&wall_at(91.2, 20.0), 300.0), None);
        assert_eq!(h.status().grid_deg, None, "the spin is not over yet, and two lines are not three");
        h.judge(&wall_at(4.0, 900.0), 900.0);
        let g = h.status().grid_deg.expect("grid learnt once the spin is over");
        assert!((g - 1.1).abs() < 1e-9, "{g}");
        // With only one line in the spin, the first three agreeing lines decide, as before.
        let mut h = WallHeading::default();
        h.judge(&wall(1.0), 0.0);
        for (a, travel) in [(4.0, 900.0), (94.0, 1500.0)] {
            h.judge(&wall_at(a, travel), travel);
        }
        let g = h.status().grid_deg.expect("three agreeing lines");
        assert!((g - 3.0).abs() < 1e-9, "{g}");
    }

    #[test]
    fn disagreeing_walls_never_make_a_grid() {
        let mut h = WallHeading::default();
        for a in [0.0, 20.0, 40.0, 65.0, 80.0] {
            assert_eq!(h.judge(&wall(a), 0.0), None);
        }
        assert_eq!(h.status().grid_deg, None);
    }
}
