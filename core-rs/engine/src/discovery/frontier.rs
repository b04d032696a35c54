//! Frontier-based exploration after Yamauchi (1997, "A frontier-based approach for autonomous
//! exploration"): a frontier cell is a known-free cell with an unknown 4-neighbour; 8-connected frontier
//! cells form a frontier; the robot goes to the nearest (or best) frontier it can reach on its own map and
//! repeats until none is reachable.
//!
//! "Reachable" is decided on the inflated passability grid (`planner::PassGrid`). Frontier cells near a
//! wall lie inside the inflated zone, so a frontier counts as reachable when some reachable cell lies
//! within `approach_mm` of one of its cells; the robot's sensors see the rest from there.

use serde::{Deserialize, Serialize};

use super::planner::{AstarJob, DistanceField, DistanceJob, GridPath, PassGrid, Work};
use crate::geometry::Pose;
use crate::maps::exploration::{Cell, ExplorationMap};

/// All frontier cells in the map, sorted (row, col) for determinism.
pub fn frontier_cells(map: &ExplorationMap) -> Vec<(i32, i32)> {
    let Some((c0, r0, c1, r1)) = map.bounds() else { return Vec::new() };
    // The known bounds plus one cell all round, so every known cell has its 4 neighbours inside.
    let (ox, oy) = (c0 - 1, r0 - 1);
    let (cols, rows) = ((c1 - c0 + 3) as usize, (r1 - r0 + 3) as usize);
    let b = map.rect_bytes(ox, oy, cols, rows);
    let unknown = Cell::Unknown as u8;
    let mut out = Vec::new();
    // Row-major, so already sorted (row, col).
    for r in 1..rows - 1 {
        for c in 1..cols - 1 {
            let i = r * cols + c;
            if Cell::from_u8(b[i]).is_free() && (b[i - 1] == unknown || b[i + 1] == unknown || b[i - cols] == unknown || b[i + cols] == unknown) {
                out.push((ox + c as i32, oy + r as i32));
            }
        }
    }
    out
}

/// Groups frontier cells into 8-connected frontiers; each group sorted (row, col), groups in the order of
/// their first cell.
pub fn group_frontiers(cells: &[(i32, i32)]) -> Vec<Vec<(i32, i32)>> {
    use std::collections::{HashSet, VecDeque};
    let set: HashSet<(i32, i32)> = cells.iter().copied().collect();
    let mut seen: HashSet<(i32, i32)> = HashSet::new();
    let mut sorted = cells.to_vec();
    sorted.sort_unstable_by_key(|&(c, r)| (r, c));
    let mut groups = Vec::new();
    for &s in &sorted {
        if !seen.insert(s) {
            continue;
        }
        let mut group = vec![s];
        let mut q = VecDeque::from([s]);
        while let Some((c, r)) = q.pop_front() {
            for dr in -1..=1 {
                for dc in -1..=1 {
                    let n = (c + dc, r + dr);
                    if set.contains(&n) && seen.insert(n) {
                        group.push(n);
                        q.push_back(n);
                    }
                }
            }
        }
        group.sort_unstable_by_key(|&(c, r)| (r, c));
        groups.push(group);
    }
    groups
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FrontierChoice {
    /// Shortest path first (Yamauchi's rule).
    Nearest,
    /// Highest size / (path length + 1 m): prefers large frontiers unless they are much farther.
    Best,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrontierSettings {
    /// Obstacle inflation for planning; the robot's radius (165 mm) by default.
    pub inflate_mm: f64,
    /// Frontiers with fewer cells are ignored (noise, single-cell gaps).
    pub min_size_cells: usize,
    /// How close to a frontier cell the robot's centre must get for the frontier to count as reached.
    pub approach_mm: f64,
    pub choice: FrontierChoice,
}

impl Default for FrontierSettings {
    fn default() -> Self {
        Self { inflate_mm: 165.0, min_size_cells: 3, approach_mm: 250.0, choice: FrontierChoice::Nearest }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct FrontierTarget {
    pub cells: Vec<(i32, i32)>,
    /// The reachable cell the robot drives to.
    pub goal: (i32, i32),
    pub path: GridPath,
    /// Path way points in mm (cell centres), start first.
    pub waypoints_mm: Vec<[f64; 2]>,
    pub path_mm: f64,
}

/// The frontier to explore next from `pose`, with its planned path, or None when no frontier is reachable
/// (exploration is over). `exclude` lists goal cells the caller gave up on.
pub fn choose_frontier(map: &ExplorationMap, pose: Pose, s: &FrontierSettings, exclude: &[(i32, i32)]) -> Option<FrontierTarget> {
    let mut job = FrontierJob::new(map, pose, s, exclude);
    loop {
        if let Some(t) = job.step(&mut Work::unlimited()) {
            return t;
        }
    }
}

enum Stage {
    /// The distance field from the robot's cell.
    Field(DistanceJob),
    /// Looking for the best frontier, group by group.
    Choose { field: DistanceField, next: usize },
    /// A* to the chosen goal.
    Path { job: AstarJob, cells: Vec<(i32, i32)>, goal: (i32, i32) },
    Done,
}

/// `choose_frontier` spread over as many steps as its `Work` needs: `new` reads the robot's map once
/// (the passability grid and the frontiers, one pass each over the known bounds), then every `step`
/// goes on with the distance field, the choice and the A* until its work is spent. The answer is the
/// one `choose_frontier` gives on the map as it was at `new`.
pub struct FrontierJob {
    grid: PassGrid,
    start: (i32, i32),
    cell_mm: f64,
    s: FrontierSettings,
    exclude: std::collections::HashSet<(i32, i32)>,
    groups: Vec<Vec<(i32, i32)>>,
    best: Option<(f64, usize, (i32, i32))>,
    stage: Stage,
    /// Cells the robot's start reaches, once the distance field is done.
    reached: Option<usize>,
    /// The map's free cells when the job began.
    free_cells: usize,
}

impl FrontierJob {
    pub fn new(map: &ExplorationMap, pose: Pose, s: &FrontierSettings, exclude: &[(i32, i32)]) -> Self {
        let mut grid = PassGrid::from_exploration(map, s.inflate_mm, 2, false);
        let start = map.cell_of(pose.x_mm, pose.y_mm);
        grid.open_way_out(start, super::WAY_OUT_STEPS);
        let groups: Vec<Vec<(i32, i32)>> =
            group_frontiers(&frontier_cells(map)).into_iter().filter(|g| g.len() >= s.min_size_cells.max(1)).collect();
        let field = DistanceJob::new(&grid, start);
        let free_cells = map.count(Cell::Open) + map.count(Cell::SeenFree);
        Self {
            grid,
            start,
            cell_mm: map.cell_mm(),
            s: *s,
            // Looked up for every cell around every frontier cell: a set, not the caller's list.
            exclude: exclude.iter().copied().collect(),
            groups,
            best: None,
            stage: Stage::Field(field),
            reached: None,
            free_cells,
        }
    }

    /// Goes on until done (`Some(answer)`) or until `work` is spent (`None`).
    pub fn step(&mut self, work: &mut Work) -> Option<Option<FrontierTarget>> {
        loop {
            match &mut self.stage {
                Stage::Done => return Some(None),
                Stage::Field(job) => {
                    if !job.step(&self.grid, work) {
                        return None;
                    }
                    let Stage::Field(job) = std::mem::replace(&mut self.stage, Stage::Done) else { unreachable!() };
                    let field = job.into_field(&self.grid);
                    self.reached = Some(field.reached());
                    self.stage = Stage::Choose { field, next: 0 };
                }
                Stage::Choose { field, next } => {
                    let cell_mm = self.cell_mm;
                    let k = if self.s.approach_mm.is_finite() && self.s.approach_mm > 0.0 { (self.s.approach_mm / cell_mm).floor() as i32 } else { 0 };
                    let k = k.min(50);
                    let lim = (self.s.approach_mm / cell_mm).powi(2);
                    while *next < self.groups.len() {
                        let group = &self.groups[*next];
                        // One unit per frontier cell (each looks at the cells within the approach radius).
                        if !work.take_batch(group.len() as u64) {
                            return None;
                        }
                        // Nearest reachable cell within the approach radius of any of the frontier's cells.
                        let mut goal: Option<((i32, i32), f64)> = None;
                        for &(c, r) in group {
                            for dr in -k..=k {
                                for dc in -k..=k {
                                    if ((dc * dc + dr * dr) as f64) > lim {
                                        continue;
                                    }
                                    let n = (c + dc, r + dr);
                                    if self.exclude.contains(&n) {
                                        continue;
                                    }
                                    if let Some(d) = field.get(n.0, n.1) {
                                        if goal.is_none_or(|(g, gd)| d < gd || (d == gd && (n.1, n.0) < (g.1, g.0))) {
                                            goal = Some((n, d));
                                        }
                                    }
                                }
                            }
                        }
                        let i = *next;
                        *next += 1;
                        let Some((g, d)) = goal else { continue };
                        let score = match self.s.choice {
                            FrontierChoice::Nearest => d,
                            FrontierChoice::Best => -(group.len() as f64 * cell_mm) / (d * cell_mm + 1000.0),
                        };
                        if self.best.is_none_or(|b| score < b.0) {
                            self.best = Some((score, i, g));
                        }
                    }
                    let Some((_, i, goal)) = self.best else {
                        self.stage = Stage::Done;
                        return Some(None);
                    };
                    let cells = std::mem::take(&mut self.groups[i]);
                    self.stage = Stage::Path { job: AstarJob::new(&self.grid, self.start, goal), cells, goal };
                }
                Stage::Path { job, cells, goal } => {
                    let path = job.step(&self.grid, work)?;
                    let (cells, goal) = (std::mem::take(cells), *goal);
                    self.stage = Stage::Done;
                    let path = path?;
                    let cell_mm = self.cell_mm;
                    let center = |(c, r): (i32, i32)| [(c as f64 + 0.5) * cell_mm, (r as f64 + 0.5) * cell_mm];
                    let waypoints_mm = path.cells.iter().map(|&c| center(c)).collect();
                    let path_mm = path.length_cells * cell_mm;
                    return Some(Some(FrontierTarget { cells, goal, path, waypoints_mm, path_mm }));
                }
            }
        }
    }

    /// The map has frontiers, and the robot reaches less than `SEALED_SHARE` of its free cells: when no
    /// frontier is reachable, the robot is shut in by its own map (a gap it came through that its map
    /// has since closed, or a map bent by drift), not done.
    pub fn sealed_in(&self) -> bool {
        // A chosen group is taken out of its slot, never the slot itself: `groups` still says whether
        // there were any.
        !self.groups.is_empty() && self.reached.is_some_and(|n| (n as f64) < SEALED_SHARE * self.free_cells as f64)
    }
}

/// See `FrontierJob::sealed_in`.
const SEALED_SHARE: f64 = 0.25;

/// Whether (c, r) is a frontier cell of `map` now (free, with an unknown 4-neighbour): `frontier_cells`
/// for one cell.
pub fn is_frontier_cell(map: &ExplorationMap, (c, r): (i32, i32)) -> bool {
    map.get(c, r).is_free() && [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dc, dr)| map.get(c + dc, r + dr) == Cell::Unknown)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Builds a map from a picture: `.` Open, `s` SeenFree, `#` Obstacle, `?` Unknown, one cell per char.
    fn map_from(pic: &str, cell_mm: f64) -> ExplorationMap {
        let mut m = ExplorationMap::new(cell_mm).unwrap();
        for (r, line) in pic.lines().map(str::trim).filter(|l| !l.is_empty()).enumerate() {
            for (c, ch) in line.chars().enumerate() {
                let cell = match ch {
                    '.' => Cell::Open,
                    's' => Cell::SeenFree,
                    '#' => Cell::Obstacle,
                    _ => Cell::Unknown,
                };
                m.set(c as i32, r as i32, cell);
            }
        }
        m
    }

    #[test]
    fn frontier_cells_and_groups() {
        let m = map_from(
            "######\n\
             #...?#\n\
             #...?#\n\
             #.#.##\n\
             ??#..#\n\
             ######\n",
            100.0,
        );
        let f = frontier_cells(&m);
        // Free cells with an unknown 4-neighbour: (3,1),(3,2) next to the ? column; (1,3) above (1,4)→'?'.
        assert_eq!(f, vec![(3, 1), (3, 2), (1, 3)]);
        let groups = group_frontiers(&f);
        assert_eq!(groups, vec![vec![(3, 1), (3, 2)], vec![(1, 3)]]);
    }

    #[test]
    fn chooses_the_nearest_reachable_frontier_and_plans_around_the_wall() {
        // A room 0..=11 × 0..=6 with a wall at x=5 (gap at the bottom, rows 5), an unknown doorway on the
        // far right (x=11, rows 1..=3) and a small unknown pocket on the left (x=0, row 1..=3 behind no
        // wall: cells (0,1..=3) unknown, so (1,1..=3) are frontier cells).
        let pic = "\
            ############\n\
            ?....#.....?\n\
            ?....#.....?\n\
            ?....#.....?\n\
            #....#.....#\n\
            #..........#\n\
            ############\n";
        let m = map_from(pic, 100.0);
        let settings = FrontierSettings { inflate_mm: 0.0, min_size_cells: 2, approach_mm: 0.0, choice: FrontierChoice::Nearest };
        // Robot right of the wall at (7,2): the right doorway is 3 cells away, the left one only via the gap.
        let pose = Pose { x_mm: 750.0, y_mm: 250.0, heading_deg: 0.0 };
        let t = choose_frontier(&m, pose, &settings, &[]).unwrap();
        assert_eq!(t.cells, vec![(10, 1), (10, 2), (10, 3)]);
        assert_eq!(t.goal, (10, 2));
        assert_eq!(t.path.cells, vec![(7, 2), (8, 2), (9, 2), (10, 2)]);
        assert!((t.path_mm - 300.0).abs() < 1e-9);
        assert_eq!(t.waypoints_mm[0], [750.0, 250.0]);
        // Excluding that goal's whole frontier sends it to the left one, around the wall through row 5.
        let ex: Vec<(i32, i32)> = (1..=3).map(|r| (10, r)).collect();
        let t = choose_frontier(&m, pose, &settings, &ex).unwrap();
        assert_eq!(t.cells, vec![(1, 1), (1, 2), (1, 3)]);
        assert_eq!(t.goal, (1, 3));
        assert!(t.path.cells.contains(&(5, 5)), "through the only gap: {:?}", t.path.cells);
        // No corner cutting past (5,4) or (5,6): the gap is entered from (6,5) and left to (4,5).
        // (7,2)→(6,5) is √2+2, through the gap 2, (4,5)→(1,3) is 2√2+1: in all 5 + 3√2.
        assert!((t.path.length_cells - (5.0 + 3.0 * std::f64::consts::SQRT_2)).abs() < 1e-9, "{:?}", t.path);
    }

    #[test]
    fn a_robot_shut_in_a_small_corner_of_its_map_is_sealed_in_not_done() {
        // The robot's map: a big room with an unknown doorway on the right, and a 2 × 2 pocket on the
        // left whose way in the map has closed (a leg marked one cell more).
        let pic = "\
            ##############\n\
            #..#.........?\n\
            #..#.........?\n\
            ####.........#\n\
            #............#\n\
            #............#\n\
            ##############\n";
        let m = map_from(pic, 100.0);
        let settings = FrontierSettings { inflate_mm: 0.0, min_size_cells: 2, approach_mm: 0.0, choice: FrontierChoice::Nearest };
        let run = |x_mm: f64, y_mm: f64| {
            let mut job = FrontierJob::new(&m, Pose { x_mm, y_mm, heading_deg: 0.0 }, &settings, &[]);
            let answer = loop {
                if let Some(a) = job.step(&mut Work::unlimited()) {
                    break a;
                }
            };
            (answer.is_some(), job.sealed_in())
        };
        assert_eq!(run(150.0, 150.0), (false, true), "in the pocket: no frontier, and sealed in");
        assert_eq!(run(600.0, 450.0), (true, false), "in the room: the doorway");
        // The doorway known to be a wall: no frontier anywhere, so done, not sealed.
        let closed = map_from(&pic.replace('?', "#"), 100.0);
        let mut job = FrontierJob::new(&closed, Pose { x_mm: 150.0, y_mm: 150.0, heading_deg: 0.0 }, &settings, &[]);
        assert_eq!(job.step(&mut Work::unlimited()).map(|a| a.is_some()), Some(false));
        assert!(!job.sealed_in());
    }

    #[test]
    fn a_job_sliced_over_many_steps_chooses_what_the_one_shot_choice_does() {
        let pic = "\
            ############\n\
            ?....#.....?\n\
            ?....#.....?\n\
            ?....#.....?\n\
            #....#.....#\n\
            #..........#\n\
            ############\n";
        let m = map_from(pic, 100.0);
        let settings = FrontierSettings { inflate_mm: 0.0, min_size_cells: 2, approach_mm: 150.0, choice: FrontierChoice::Nearest };
        let pose = Pose { x_mm: 750.0, y_mm: 250.0, heading_deg: 0.0 };
        let ex: Vec<(i32, i32)> = (1..=3).map(|r| (10, r)).collect();
        let whole = choose_frontier(&m, pose, &settings, &ex);
        assert!(whole.is_some());
        let mut job = FrontierJob::new(&m, pose, &settings, &ex);
        let mut steps = 0;
        let sliced = loop {
            let mut w = Work::new(4);
            let out = job.step(&mut w);
            assert!(w.used() <= 4, "{} expansions", w.used());
            steps += 1;
            if let Some(t) = out {
                break t;
            }
        };
        assert!(steps > 10, "{steps} steps");
        assert_eq!(sliced, whole);
    }

    #[test]
    fn best_choice_prefers_larger_frontier_and_none_when_unreachable() {
        let pic = "\
            #########\n\
            ?.......#\n\
            #.......?\n\
            #.......?\n\
            #.......?\n\
            #########\n";
        let m = map_from(pic, 100.0);
        let pose = Pose { x_mm: 250.0, y_mm: 250.0, heading_deg: 0.0 };
        let mut s = FrontierSettings { inflate_mm: 0.0, min_size_cells: 1, approach_mm: 0.0, choice: FrontierChoice::Nearest };
        assert_eq!(choose_frontier(&m, pose, &s, &[]).unwrap().cells, vec![(1, 1)]);
        s.choice = FrontierChoice::Best;
        assert_eq!(choose_frontier(&m, pose, &s, &[]).unwrap().cells, vec![(7, 2), (7, 3), (7, 4)]);
        // Inflating by 2 cells closes the room's interior to a robot of that size: nothing is reachable.
        s.inflate_mm = 250.0;
        assert_eq!(choose_frontier(&m, pose, &s, &[]), None);
        // A fully known room has no frontier.
        let closed = map_from("####\n#..#\n####\n", 100.0);
        assert_eq!(choose_frontier(&closed, Pose { x_mm: 150.0, y_mm: 150.0, heading_deg: 0.0 }, &FrontierSettings::default(), &[]), None);
    }
}
