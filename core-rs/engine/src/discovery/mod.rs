//! Autonomous exploration (issue 6 §2–3): the report's height-map discovery with cut levels (4.7) and a
//! frontier explorer after Yamauchi (1997) as the baseline, both working only on the robot's own
//! `maps::exploration::ExplorationMap`.

pub mod bounce;
pub mod bump_spots;
pub mod cut_level;
pub mod frontier;
pub mod frontier_task;
pub mod height_map;
pub mod path_sort;
pub mod planner;
pub mod recovery;
pub mod spline_discovery;
pub mod sweep_bridge;
pub mod wall_follow;
pub mod way_in;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::geometry::Pose;
use crate::maps::exploration::ExplorationMap;
use cut_level::{cut_lowering, is_explored, Termination};
use height_map::{window_origin, Discovered, FloodMode, HeightMap, HeightMapError, StatusGrid};
use path_sort::{nearest_neighbour_run, sort_nearest_neighbour, thin, Pt};

/// The height-map part of the report's SPLINEDISCOVERYTASK_* settings (5.3.10.7), in the units named.
/// The cell size of the local map is the exploration map's own (SPLINEDISCOVERYTASK_EXPLORATION_MAP_GRID_SIZE).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CutPlanSettings {
    /// SPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_WIDTH_MM / _HEIGHT_MM: the local window around the robot.
    pub relative_width_mm: f64,
    pub relative_height_mm: f64,
    /// SPLINEDISCOVERYTASK_TERRAIN_CUT_LEVEL, in height steps (cells).
    pub cut_level: i32,
    /// SPLINEDISCOVERYTASK_TERRAIN_MAP_MAX_HEIGHT.
    pub max_height: u32,
    /// SPLINEDISCOVERYTASK_TERRAIN_CUT_POINT_DISTANCE_MM.
    pub cut_point_distance_mm: f64,
    /// Fewest cut points worth a spline (the report's 3).
    pub min_points: usize,
    pub termination: Termination,
    pub flood_mode: FloodMode,
    /// Drive only the leading run of the sorted tour, up to the first jump longer than this (0 = off).
    pub max_jump_mm: f64,
    /// Unknown cells within this distance of an obstacle count as obstacles for the flood: IR hits on a
    /// wall are scattered dots, and without sealing the gaps between them the heights leak outside the
    /// room. Gaps narrower than twice this are closed — narrower than the robot for the default.
    pub seal_mm: f64,
    /// Whether seen-free cells count as discovered (map the room) or only swept ones (cover its floor).
    pub discovered: Discovered,
    /// Positive: keep only cut points a disc of this radius can reach on the robot's map and route to them
    /// with A* (see `CutPlanJob::start_field`); 0: the report's plain geometric tour.
    pub route_inflate_mm: f64,
}

impl Default for CutPlanSettings {
    fn default() -> Self {
        Self {
            relative_width_mm: 8000.0,
            relative_height_mm: 8000.0,
            cut_level: 5,
            max_height: 50,
            cut_point_distance_mm: 300.0,
            min_points: 3,
            termination: Termination::AtOrBelow(2),
            flood_mode: FloodMode::ObstaclesBlock,
            max_jump_mm: 600.0,
            seal_mm: 150.0,
            discovered: Discovered::OpenOrSeen,
            route_inflate_mm: 0.0,
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum DiscoveryError {
    #[error(transparent)]
    HeightMap(#[from] HeightMapError),
    #[error("{name} = {value} is outside the allowed range {range}")]
    Setting { name: &'static str, value: f64, range: &'static str },
}

/// What one re-plan produced.
#[derive(Debug, Clone, PartialEq)]
pub enum CutPlan {
    /// Nothing above the termination level remains in the window: exploration is finished.
    Explored,
    /// Unknown space remains but no level ≥ 1 gives `min_points` cut points (the report looped forever
    /// here); the caller decides (e.g. drive to the peak, or stop).
    NoCut { peak_mm: Option<Vector2<f64>> },
    /// Way points (floor/odometry frame, mm) for Navigation, and the level actually used.
    Path { level: i32, waypoints_mm: Vec<Vector2<f64>> },
}

/// How far (cells, 8 neighbours) a plan may lead the robot out of a blocked cell: 3 cells of 100 mm is
/// about a robot radius, as far as a margin around an obstacle can reach past the body.
pub(crate) const WAY_OUT_STEPS: usize = 3;

/// One re-plan of report 5.3.7.6 (Code 5-21 … 5-26): window, flood, cut, sort, thin.
pub fn plan_cut_path(map: &ExplorationMap, pose: Pose, s: &CutPlanSettings) -> Result<(CutPlan, HeightMap), DiscoveryError> {
    let mut job = CutPlanJob::new(map.clone(), pose, s)?;
    loop {
        if let Some(done) = job.step(&mut planner::Work::unlimited()) {
            return Ok(done);
        }
    }
}

enum CutStage {
    Flood { grid: StatusGrid, job: height_map::FloodJob },
    /// Which cells the routed plan can reach, `pass` 0 with the margins, 1 on the bare obstacles.
    Reach { heights: HeightMap, pass: usize, grid: planner::PassGrid, job: planner::ReachJob, peak: Option<(i32, i32)> },
    /// The way to the nearest of the chosen level's reachable cut points `pts`.
    Nearest { heights: HeightMap, grid: planner::PassGrid, level: i32, pts: Vec<(i32, i32)>, job: planner::NearestJob },
    /// A* to the tour's first point when the way there bends around something.
    Way { heights: HeightMap, level: i32, run: Vec<Pt>, job: GridAstar },
    Done,
}

/// `plan_cut_path` spread over as many steps as its `Work` needs (the flood and the distance fields
/// count one unit per cell taken off their queues, the A* one per expansion). It plans on its own copy
/// of the robot's map, taken at `new`, so its answer is `plan_cut_path`'s for the map and pose of then.
pub struct CutPlanJob {
    map: ExplorationMap,
    pose: Pose,
    s: CutPlanSettings,
    origin: (i32, i32),
    stage: CutStage,
}

impl CutPlanJob {
    pub fn new(map: ExplorationMap, pose: Pose, s: &CutPlanSettings) -> Result<Self, DiscoveryError> {
        check_settings(s)?;
        let cell = map.cell_mm();
        let cols = ((s.relative_width_mm / cell).round() as usize).max(1);
        let rows = ((s.relative_height_mm / cell).round() as usize).max(1);
        let center = map.cell_of(pose.x_mm, pose.y_mm);
        let mut grid = StatusGrid::window_as(&map, center, cols, rows, s.discovered)?;
        seal(&mut grid, (s.seal_mm / cell).round() as i64);
        let job = height_map::FloodJob::new(&grid, (cols / 2, rows / 2), s.max_height, s.flood_mode)?;
        let origin = window_origin(center, cols, rows);
        Ok(Self { map, pose, s: *s, origin, stage: CutStage::Flood { grid, job } })
    }

    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The copy of the robot's map this job plans on.
    pub fn into_map(self) -> ExplorationMap {
        self.map
    }

    /// Goes on until done (`Some`) or until `work` is spent (`None`).
    pub fn step(&mut self, work: &mut planner::Work) -> Option<(CutPlan, HeightMap)> {
        loop {
            match std::mem::replace(&mut self.stage, CutStage::Done) {
                CutStage::Done => return None,
                CutStage::Flood { grid, mut job } => {
                    let Some(heights) = job.step(&grid, work) else {
                        self.stage = CutStage::Flood { grid, job };
                        return None;
                    };
                    if let Some(done) = self.after_flood(heights) {
                        return Some(done);
                    }
                }
                CutStage::Reach { heights, pass, grid, mut job, peak } => {
                    if !job.step(&grid, work) {
                        self.stage = CutStage::Reach { heights, pass, grid, job, peak };
                        return None;
                    }
                    let reach = job.into_reach(&grid);
                    if let Some(done) = self.after_reach(heights, pass, grid, reach, peak) {
                        return Some(done);
                    }
                }
                CutStage::Nearest { heights, grid, level, pts, mut job } => {
                    let Some(nearest) = job.step(&grid, work) else {
                        self.stage = CutStage::Nearest { heights, grid, level, pts, job };
                        return None;
                    };
                    if let Some(done) = self.after_nearest(heights, grid, level, pts, nearest) {
                        return Some(done);
                    }
                }
                CutStage::Way { heights, level, run, mut job } => {
                    let Some(path) = job.step_path(work) else {
                        self.stage = CutStage::Way { heights, level, run, job };
                        return None;
                    };
                    let mut way: Vec<Pt> = Vec::new();
                    if let Some(p) = path {
                        way.extend(p.cells.iter().skip(1).map(|&c| self.center_mm(c)));
                    }
                    return Some(self.finish_route(heights, level, way, run));
                }
            }
        }
    }

    fn center_mm(&self, (c, r): (i32, i32)) -> Pt {
        let (x, y) = self.map.cell_center_mm(c, r);
        [x, y]
    }

    fn after_flood(&mut self, heights: HeightMap) -> Option<(CutPlan, HeightMap)> {
        let (s, (c0, r0)) = (&self.s, self.origin);
        let to_mm = |(c, r): (usize, usize)| self.center_mm((c0 + c as i32, r0 + r as i32));
        if is_explored(&heights, s.termination) {
            return Some((CutPlan::Explored, heights));
        }
        if s.route_inflate_mm > 0.0 {
            self.start_field(heights, 0, None);
            return None;
        }
        let Some(cut) = cut_lowering(&heights, s.cut_level, s.min_points) else {
            let peak_mm = heights.peak.map(|p| {
                let [x, y] = to_mm(p);
                Vector2::new(x, y)
            });
            return Some((CutPlan::NoCut { peak_mm }, heights));
        };
        let pts: Vec<Pt> = cut.points.iter().map(|&p| to_mm(p)).collect();
        let from = Some([self.pose.x_mm, self.pose.y_mm]);
        let run = if s.max_jump_mm > 0.0 { nearest_neighbour_run(&pts, from, s.max_jump_mm) } else { sort_nearest_neighbour(&pts, from) };
        let thinned = thin(&run, s.cut_point_distance_mm);
        let waypoints_mm = thinned.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        Some((CutPlan::Path { level: cut.level, waypoints_mm }, heights))
    }

    /// The cut path restricted to what the robot can reach: cut points are kept only when a disc of the
    /// inflation radius can get there on the robot's map (unknown space counted passable, obstacles
    /// inflated), the tour starts at the point nearest *along the way* rather than as the crow flies, and
    /// when that way bends around something, its A* path (thinned) is driven first. Levels are lowered
    /// until `min_points` reachable points exist; with none at any level, the reachable peak; with no
    /// reachable peak, the window is explored as far as the robot can tell. Pass 0 plans with the
    /// margins; when they leave nothing reachable — the robot boxed in between chair legs, or behind
    /// wall cells that drift moved — pass 1 plans on the bare obstacles: the robot got in, so it can get
    /// out with less clearance than it keeps in the open.
    fn start_field(&mut self, heights: HeightMap, pass: usize, peak: Option<(i32, i32)>) {
        let inflate_mm = if pass == 0 { self.s.route_inflate_mm } else { 0.0 };
        let margin = (self.s.cut_level.max(1) + 3).min(200);
        let start = self.map.cell_of(self.pose.x_mm, self.pose.y_mm);
        let mut grid = planner::PassGrid::from_exploration(&self.map, inflate_mm, margin, true);
        grid.open_way_out(start, WAY_OUT_STEPS);
        // The cut points of every level `after_reach` may choose, highest first: the search stops
        // once the level it will choose is known, without the rest of the map.
        let origin = self.origin;
        let top = self.s.cut_level.min(heights.max_height());
        let levels: Vec<Vec<(i32, i32)>> = (1..=top)
            .rev()
            .map(|level| cut_level::cut_points(&heights, level).into_iter().map(|(c, r)| (origin.0 + c as i32, origin.1 + r as i32)).collect())
            .collect();
        let job = planner::ReachJob::until_group(&grid, start, &levels, self.s.min_points.max(1));
        self.stage = CutStage::Reach { heights, pass, grid, job, peak };
    }

    /// The level and its reachable cut points (or the peak, or the second pass); then the way to the
    /// nearest of them. Reachability is all the level needs, and only the distance to the nearest
    /// point after it: a breadth-first pass and a Dijkstra that stops there instead of a distance
    /// field over the whole map (the same answer: `planner::NearestJob`).
    fn after_reach(
        &mut self,
        heights: HeightMap,
        pass: usize,
        grid: planner::PassGrid,
        field: planner::Reach,
        mut peak: Option<(i32, i32)>,
    ) -> Option<(CutPlan, HeightMap)> {
        let s = self.s;
        let origin = self.origin;
        let map_cell = |(c, r): (usize, usize)| (origin.0 + c as i32, origin.1 + r as i32);
        let top = s.cut_level.min(heights.max_height());
        let start = self.map.cell_of(self.pose.x_mm, self.pose.y_mm);
        let chosen = (1..=top).rev().find_map(|level| {
            let pts: Vec<(i32, i32)> =
                cut_level::cut_points(&heights, level).into_iter().map(map_cell).filter(|&(c, r)| field.contains(c, r)).collect();
            (pts.len() >= s.min_points.max(1)).then_some((level, pts))
        });
        let Some((level, pts)) = chosen else {
            // The highest reachable cell, if any is above 0.
            let mut best: Option<((i32, i32), i32)> = None;
            for (i, &h) in heights.heights.iter().enumerate() {
                let c = map_cell((i % heights.cols, i / heights.cols));
                if h > 0 && field.contains(c.0, c.1) && best.is_none_or(|(_, bh)| h > bh) {
                    best = Some((c, h));
                }
            }
            if let Some((c, _)) = best {
                peak = Some(c);
            }
            let inflate_mm = if pass == 0 { s.route_inflate_mm } else { 0.0 };
            if peak.is_none() && inflate_mm > 0.0 && pass == 0 {
                self.start_field(heights, 1, peak);
                return None;
            }
            let plan = match peak {
                Some(c) => CutPlan::NoCut { peak_mm: Some(Vector2::from(self.center_mm(c))) },
                None => CutPlan::Explored,
            };
            return Some((plan, heights));
        };
        let job = planner::NearestJob::new(&grid, start, &pts);
        self.stage = CutStage::Nearest { heights, grid, level, pts, job };
        None
    }

    /// The tour from the nearest cut point along the way (`nearest`: its distance and every point at
    /// that distance), led there by A* when the way bends.
    fn after_nearest(
        &mut self,
        heights: HeightMap,
        grid: planner::PassGrid,
        level: i32,
        pts: Vec<(i32, i32)>,
        nearest: Option<(f64, Vec<(i32, i32)>)>,
    ) -> Option<(CutPlan, HeightMap)> {
        let s = self.s;
        let start = self.map.cell_of(self.pose.x_mm, self.pose.y_mm);
        // Of the points at the least distance, the first in `pts`' order (row-major), as a minimum
        // over `pts` picks it.
        let (first, along) = match &nearest {
            Some((d, at)) => (pts.iter().copied().find(|p| at.contains(p)).unwrap_or(pts[0]), *d),
            None => (pts[0], 0.0),
        };
        let pts_mm: Vec<Pt> = pts.iter().map(|&p| self.center_mm(p)).collect();
        let from = Some(self.center_mm(first));
        let run = if s.max_jump_mm > 0.0 { nearest_neighbour_run(&pts_mm, from, s.max_jump_mm) } else { sort_nearest_neighbour(&pts_mm, from) };
        let crow = ((first.0 - start.0) as f64).hypot((first.1 - start.1) as f64);
        if along > 1.2 * crow + 2.0 {
            let job = GridAstar { job: planner::AstarJob::new(&grid, start, first), grid };
            self.stage = CutStage::Way { heights, level, run, job };
            return None;
        }
        Some(self.finish_route(heights, level, Vec::new(), run))
    }

    fn finish_route(&self, heights: HeightMap, level: i32, mut way: Vec<Pt>, run: Vec<Pt>) -> (CutPlan, HeightMap) {
        way.extend(run);
        let thinned = thin(&way, self.s.cut_point_distance_mm.min(3.0 * self.map.cell_mm()));
        (CutPlan::Path { level, waypoints_mm: thinned.iter().map(|p| Vector2::new(p[0], p[1])).collect() }, heights)
    }
}

/// An A* job with the grid it searches.
struct GridAstar {
    job: planner::AstarJob,
    grid: planner::PassGrid,
}

impl GridAstar {
    fn step_path(&mut self, work: &mut planner::Work) -> Option<Option<planner::GridPath>> {
        self.job.step(&self.grid, work)
    }
}

/// Turns Unknown cells within `k` cells (Chebyshev) of an Obstacle into Obstacle.
fn seal(grid: &mut StatusGrid, k: i64) {
    use height_map::Status;
    if k <= 0 {
        return;
    }
    let (cols, rows) = (grid.cols() as i64, grid.rows() as i64);
    let original = grid.clone();
    for r in 0..rows {
        for c in 0..cols {
            if original.get(c as usize, r as usize) != Some(Status::Obstacle) {
                continue;
            }
            for dr in -k..=k {
                for dc in -k..=k {
                    let (nc, nr) = (c + dc, r + dr);
                    if nc >= 0 && nr >= 0 && nc < cols && nr < rows && original.get(nc as usize, nr as usize) == Some(Status::Unknown) {
                        let _ = grid.set(nc, nr, Status::Obstacle);
                    }
                }
            }
        }
    }
}

fn check_settings(s: &CutPlanSettings) -> Result<(), DiscoveryError> {
    let mm = |name, v: f64, lo: f64, hi: f64, range| {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(DiscoveryError::Setting { name, value: v, range })
        }
    };
    mm("relative_width_mm", s.relative_width_mm, 100.0, 50_000.0, "100..=50000 mm")?;
    mm("relative_height_mm", s.relative_height_mm, 100.0, 50_000.0, "100..=50000 mm")?;
    mm("cut_level", s.cut_level as f64, 1.0, 10_000.0, "1..=10000")?;
    mm("cut_point_distance_mm", s.cut_point_distance_mm, 0.0, 10_000.0, "0..=10000 mm")?;
    mm("max_jump_mm", s.max_jump_mm, 0.0, 100_000.0, "0..=100000 mm")?;
    mm("seal_mm", s.seal_mm, 0.0, 1000.0, "0..=1000 mm")?;
    mm("route_inflate_mm", s.route_inflate_mm, 0.0, 1000.0, "0..=1000 mm")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::exploration::Cell;

    #[test]
    fn plan_around_a_known_disc_is_a_contour_at_the_cut_level() {
        // 100 mm cells; the robot's own footprint (radius 200 mm) is all that is known.
        let mut m = ExplorationMap::new(100.0).unwrap();
        let pose = Pose { x_mm: 50.0, y_mm: 50.0, heading_deg: 0.0 };
        m.mark_footprint(pose, 200.0).unwrap();
        let s = CutPlanSettings {
            relative_width_mm: 2100.0,
            relative_height_mm: 2100.0,
            cut_level: 3,
            cut_point_distance_mm: 0.0,
            max_jump_mm: 0.0,
            seal_mm: 0.0,
            ..CutPlanSettings::default()
        };
        let (plan, h) = plan_cut_path(&m, pose, &s).unwrap();
        assert_eq!(h.cols, 21);
        let CutPlan::Path { level, waypoints_mm } = plan else { panic!("{plan:?}") };
        assert_eq!(level, 3);
        // Every way point is 3 Chebyshev steps from the nearest Open cell.
        for w in &waypoints_mm {
            let (c, r) = m.cell_of(w.x, w.y);
            assert_eq!(m.get(c, r), Cell::Unknown);
            let d = m
                .known_cells()
                .map(|(kc, kr, _)| (kc - c).abs().max((kr - r).abs()))
                .min()
                .unwrap();
            assert_eq!(d, 3, "way point {w:?}");
        }
        // Steps along the tour are short: it walks around the contour, not across it.
        let long = waypoints_mm.windows(2).filter(|w| (w[1] - w[0]).norm() > 150.0).count();
        assert!(long <= 1, "{long} long steps");
    }

    #[test]
    fn explored_and_no_cut_outcomes() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        // A closed 5×5 box of walls, the inside known: nothing reachable is unknown.
        for i in -2..=2 {
            for j in -2..=2 {
                let edge = i == -2 || i == 2 || j == -2 || j == 2;
                m.set(i, j, if edge { Cell::Obstacle } else { Cell::Open });
            }
        }
        let pose = Pose::default();
        let s = CutPlanSettings { termination: Termination::AllKnown, seal_mm: 0.0, ..CutPlanSettings::default() };
        assert_eq!(plan_cut_path(&m, pose, &s).unwrap().0, CutPlan::Explored);
        // Open one unknown cell inside: unknown remains but no level has 3 points.
        m.set(1, 1, Cell::Unknown);
        let (plan, _) = plan_cut_path(&m, pose, &s).unwrap();
        assert_eq!(plan, CutPlan::NoCut { peak_mm: Some(Vector2::new(150.0, 150.0)) });
        let bad = CutPlanSettings { cut_level: 0, ..s };
        assert!(plan_cut_path(&m, pose, &bad).unwrap_err().to_string().contains("cut_level"));
    }

    #[test]
    fn a_robot_boxed_in_by_margins_still_plans_its_way_out() {
        // Obstacle dots on every other cell of a ring 2 cells out, unknown beyond: with the 130 mm
        // margin the 1-cell gaps close and the robot's pocket is a few cells, so the margined plan
        // would call the room explored. The robot is in there, so it plans on the bare dots instead.
        let mut m = ExplorationMap::new(100.0).unwrap();
        let pose = Pose { x_mm: 50.0, y_mm: 50.0, heading_deg: 0.0 };
        m.mark_footprint(pose, 150.0).unwrap();
        for c in -2i32..=2 {
            for r in -2i32..=2 {
                if c.abs().max(r.abs()) == 2 && (c + r).rem_euclid(2) == 0 {
                    m.set(c, r, Cell::Obstacle);
                }
            }
        }
        let s = CutPlanSettings {
            relative_width_mm: 2100.0,
            relative_height_mm: 2100.0,
            seal_mm: 0.0,
            route_inflate_mm: 130.0,
            ..CutPlanSettings::default()
        };
        let margined = planner::PassGrid::from_exploration(&m, 130.0, 4, true);
        assert!(planner::distance_field(&margined, (0, 0)).reached() < 10, "the margins box the robot in");
        let (plan, _) = plan_cut_path(&m, pose, &s).unwrap();
        let points = match plan {
            CutPlan::Path { waypoints_mm, .. } => waypoints_mm,
            CutPlan::NoCut { peak_mm: Some(p) } => vec![p],
            other => panic!("boxed in, the robot gave up: {other:?}"),
        };
        assert!(points.iter().any(|p| p.x.abs().max(p.y.abs()) > 250.0), "a way point beyond the ring: {points:?}");
    }

    #[test]
    fn a_re_plan_sliced_over_many_steps_is_the_one_shot_plan() {
        // The robot's disc in a room with a wall stub, routed (A* and both passes in play).
        let mut m = ExplorationMap::new(100.0).unwrap();
        let pose = Pose { x_mm: 50.0, y_mm: 50.0, heading_deg: 0.0 };
        m.mark_footprint(pose, 300.0).unwrap();
        for r in -6..=2 {
            m.set(3, r, Cell::Obstacle);
        }
        for routed in [0.0, 130.0] {
            let s = CutPlanSettings { relative_width_mm: 2500.0, relative_height_mm: 2500.0, route_inflate_mm: routed, ..CutPlanSettings::default() };
            let whole = plan_cut_path(&m, pose, &s).unwrap();
            let mut job = CutPlanJob::new(m.clone(), pose, &s).unwrap();
            let mut steps = 0;
            let sliced = loop {
                let mut w = planner::Work::new(10);
                let out = job.step(&mut w);
                assert!(w.used() <= 10);
                steps += 1;
                if let Some(done) = out {
                    break done;
                }
            };
            assert!(steps > 20, "{steps} steps");
            assert_eq!(sliced, whole, "route_inflate_mm = {routed}");
        }
    }

    #[test]
    fn sealing_closes_gaps_between_wall_dots() {
        // The robot's known disc inside a ring of obstacle dots every 3 cells, radius 6 cells. Unsealed,
        // the flood leaks between the dots to the window's edge (heights up to the window's reach);
        // sealed by 1 cell, the 2-cell gaps close and nothing outside the ring is reached.
        let mut m = ExplorationMap::new(100.0).unwrap();
        let pose = Pose { x_mm: 50.0, y_mm: 50.0, heading_deg: 0.0 };
        m.mark_footprint(pose, 150.0).unwrap();
        for c in -6i32..=6 {
            for r in -6i32..=6 {
                let ring = c.abs().max(r.abs()) == 6;
                if ring && (c + r).rem_euclid(3) == 0 {
                    m.set(c, r, Cell::Obstacle);
                }
            }
        }
        let open = CutPlanSettings { relative_width_mm: 2100.0, relative_height_mm: 2100.0, seal_mm: 0.0, ..CutPlanSettings::default() };
        let (_, h) = plan_cut_path(&m, pose, &open).unwrap();
        assert!(h.height(0, 0).is_some_and(|v| v > 0), "leaks to the corner: {:?}", h.height(0, 0));
        let sealed = CutPlanSettings { seal_mm: 100.0, ..open };
        let (_, h) = plan_cut_path(&m, pose, &sealed).unwrap();
        assert_eq!(h.height(0, 0), Some(height_map::UNREACHED));
        assert!(h.max_height() <= 4, "only the inside of the ring: {}", h.max_height());
    }
}
