//! Exploration figures for `emss-sim run` (issue 6 §5). These are the judge's side: they read the
//! ground truth (`PhysicalMap`) and the true path, which the robot never sees.
//!
//! All four shares are computed on an evaluation grid of `eval_cell_mm` cells over the physical map:
//! - reachable centres: cells whose centre a disc of the robot's radius can occupy without touching an
//!   obstacle, connected (8-neighbours) to the start's cell;
//! - sweepable area: every cell whose centre lies within the radius of a reachable centre — the floor a
//!   330 mm disc could pass over from the start;
//! - `swept_coverage`: share of the sweepable cells within the radius of the true path;
//! - `mapped_coverage`: share of the sweepable cells the robot's map marks Open or SeenFree, the robot's
//!   map laid over the floor through the start pose (its odometry start ↦ the true start);
//! - `map_accuracy`: of the robot's classified cells, the share the truth agrees with: a free cell where
//!   the floor is free at its centre, an Obstacle cell where some obstacle lies within one cell of its
//!   centre (hits sit on a wall's surface, so the centre of the hit cell is often just in front of it);
//! - `wall_recall`: of the wall cells (obstacle at the centre) touching the sweepable area, the share
//!   with a robot Obstacle cell within one robot cell.

use serde::Serialize;

use emss_engine::geometry::Pose;
use emss_engine::maps::exploration::{Cell, ExplorationMap};
use emss_emulator::physical::PhysicalMap;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExplorationFigures {
    pub swept_coverage: f64,
    pub mapped_coverage: f64,
    pub map_accuracy: f64,
    pub wall_recall: f64,
    /// The sweepable area the shares are of, m².
    pub sweepable_area_m2: f64,
    /// Path length of the true path, mm.
    pub true_path_mm: f64,
    /// The physical lower bound for sweeping the area: area / robot diameter, mm.
    pub sweep_lower_bound_mm: f64,
}

/// Rigid transform from the odometry frame to the floor frame: `odom_start` ↦ `true_start`.
#[derive(Debug, Clone, Copy)]
pub struct OdomToFloor {
    odom: Pose,
    floor: Pose,
    cos: f64,
    sin: f64,
}

impl OdomToFloor {
    pub fn new(odom_start: Pose, true_start: Pose) -> Self {
        let t = (true_start.heading_deg - odom_start.heading_deg).to_radians();
        Self { odom: odom_start, floor: true_start, cos: t.cos(), sin: t.sin() }
    }

    // A counter-clockwise-on-screen turn by θ with y down maps (x, y) to (x cos θ + y sin θ, −x sin θ + y cos θ):
    // it takes forward(0) = (1, 0) to forward(θ) = (cos θ, −sin θ).
    pub fn to_floor(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.odom.x_mm, y - self.odom.y_mm);
        (self.floor.x_mm + dx * self.cos + dy * self.sin, self.floor.y_mm - dx * self.sin + dy * self.cos)
    }

    pub fn to_odom(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.floor.x_mm, y - self.floor.y_mm);
        (self.odom.x_mm + dx * self.cos - dy * self.sin, self.odom.y_mm + dx * self.sin + dy * self.cos)
    }
}

struct Grid {
    cols: usize,
    rows: usize,
    cell_mm: f64,
}

impl Grid {
    fn center(&self, i: usize) -> (f64, f64) {
        (((i % self.cols) as f64 + 0.5) * self.cell_mm, ((i / self.cols) as f64 + 0.5) * self.cell_mm)
    }
    fn index(&self, x: f64, y: f64) -> Option<usize> {
        let c = (x / self.cell_mm).floor();
        let r = (y / self.cell_mm).floor();
        (c >= 0.0 && r >= 0.0 && (c as usize) < self.cols && (r as usize) < self.rows).then(|| r as usize * self.cols + c as usize)
    }
    /// Offsets of cells whose centre is within `radius_mm` of a cell's centre.
    fn disc(&self, radius_mm: f64) -> Vec<(i64, i64)> {
        let k = (radius_mm / self.cell_mm).ceil() as i64;
        let lim = (radius_mm / self.cell_mm).powi(2);
        (-k..=k).flat_map(|r| (-k..=k).map(move |c| (c, r))).filter(|&(c, r)| ((c * c + r * r) as f64) <= lim).collect()
    }
    fn stamp(&self, mask: &mut [bool], i: usize, disc: &[(i64, i64)]) {
        let (c, r) = ((i % self.cols) as i64, (i / self.cols) as i64);
        for &(dc, dr) in disc {
            let (nc, nr) = (c + dc, r + dr);
            if nc >= 0 && nr >= 0 && (nc as usize) < self.cols && (nr as usize) < self.rows {
                mask[nr as usize * self.cols + nc as usize] = true;
            }
        }
    }
}

/// The figures for one run. `true_path` is the emulator's true poses in order (any sampling: gaps are
/// interpolated); `odom_start` is the tracked pose when the run began.
pub fn exploration_figures(
    physical: &PhysicalMap,
    true_start: Pose,
    odom_start: Pose,
    robot_map: &ExplorationMap,
    true_path: &[Pose],
    robot_radius_mm: f64,
    eval_cell_mm: f64,
) -> ExplorationFigures {
    let cell_mm = if eval_cell_mm.is_finite() && eval_cell_mm >= 5.0 { eval_cell_mm } else { 50.0 };
    let radius = if robot_radius_mm.is_finite() && robot_radius_mm > 0.0 { robot_radius_mm } else { 165.0 };
    let cols = ((physical.width_mm() / cell_mm).ceil() as usize).clamp(1, 8192);
    let rows = ((physical.height_mm() / cell_mm).ceil() as usize).clamp(1, 8192);
    let g = Grid { cols, rows, cell_mm };
    let n = cols * rows;

    // Reachable centres: flood from the start through cells where the disc fits.
    let fits: Vec<bool> = (0..n).map(|i| {
        let (x, y) = g.center(i);
        !physical.disc_collides(x, y, radius)
    }).collect();
    let mut reach = vec![false; n];
    let mut queue = std::collections::VecDeque::new();
    if let Some(s) = g.index(true_start.x_mm, true_start.y_mm) {
        // The start itself may sit a few mm off a cell centre that does not fit; take the nearest that does.
        let s = if fits[s] { Some(s) } else { (0..n).filter(|&i| fits[i]).min_by(|&a, &b| dist2(g.center(a), true_start).total_cmp(&dist2(g.center(b), true_start))) };
        if let Some(s) = s {
            reach[s] = true;
            queue.push_back(s);
        }
    }
    while let Some(i) = queue.pop_front() {
        let (c, r) = ((i % cols) as i64, (i / cols) as i64);
        for dr in -1..=1i64 {
            for dc in -1..=1i64 {
                let (nc, nr) = (c + dc, r + dr);
                if nc < 0 || nr < 0 || nc as usize >= cols || nr as usize >= rows {
                    continue;
                }
                let j = nr as usize * cols + nc as usize;
                if fits[j] && !reach[j] {
                    reach[j] = true;
                    queue.push_back(j);
                }
            }
        }
    }
    let disc = g.disc(radius);
    let mut sweepable = vec![false; n];
    for i in (0..n).filter(|&i| reach[i]) {
        g.stamp(&mut sweepable, i, &disc);
    }
    for (i, s) in sweepable.iter_mut().enumerate() {
        let (x, y) = g.center(i);
        *s = *s && physical.is_free(x, y);
    }

    // Swept by the true footprint, the path sampled at half a cell.
    let mut swept = vec![false; n];
    let mut true_path_mm = 0.0;
    for w in true_path.windows(2).chain(true_path.first().map(std::slice::from_ref).filter(|_| true_path.len() == 1)) {
        let (a, b) = (w[0], *w.last().unwrap_or(&w[0]));
        let len = (b.x_mm - a.x_mm).hypot(b.y_mm - a.y_mm);
        if !len.is_finite() {
            continue;
        }
        true_path_mm += len;
        let steps = ((len / (cell_mm / 2.0)).ceil() as usize).clamp(1, 1_000_000);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            if let Some(i) = g.index(a.x_mm + (b.x_mm - a.x_mm) * t, a.y_mm + (b.y_mm - a.y_mm) * t) {
                g.stamp(&mut swept, i, &disc);
            }
        }
    }

    let tf = OdomToFloor::new(odom_start, true_start);
    let robot_cell = |x: f64, y: f64| {
        let (ox, oy) = tf.to_odom(x, y);
        robot_map.get_at_mm(ox, oy)
    };
    let total = sweepable.iter().filter(|&&s| s).count();
    let share = |k: usize, of: usize| if of == 0 { 0.0 } else { k as f64 / of as f64 };
    let swept_k = (0..n).filter(|&i| sweepable[i] && swept[i]).count();
    let mapped_k = (0..n).filter(|&i| sweepable[i] && { let (x, y) = g.center(i); robot_cell(x, y).is_free() }).count();

    // Accuracy over the robot's own classified cells.
    let rc = robot_map.cell_mm();
    let mut classified = 0usize;
    let mut agree = 0usize;
    for (c, r, state) in robot_map.known_cells() {
        let (ox, oy) = robot_map.cell_center_mm(c, r);
        let (x, y) = tf.to_floor(ox, oy);
        classified += 1;
        let ok = match state {
            Cell::Obstacle => obstacle_within(physical, x, y, rc),
            _ => physical.is_free(x, y),
        };
        agree += ok as usize;
    }

    // Wall cells bordering the sweepable floor.
    let mut walls = 0usize;
    let mut recalled = 0usize;
    for i in 0..n {
        let (x, y) = g.center(i);
        if physical.is_free(x, y) {
            continue;
        }
        let (c, r) = ((i % cols) as i64, (i / cols) as i64);
        let borders = (-1..=1i64).any(|dr| (-1..=1i64).any(|dc| {
            let (nc, nr) = (c + dc, r + dr);
            nc >= 0 && nr >= 0 && (nc as usize) < cols && (nr as usize) < rows && sweepable[nr as usize * cols + nc as usize]
        }));
        if !borders {
            continue;
        }
        walls += 1;
        let (ox, oy) = tf.to_odom(x, y);
        let (mc, mr) = robot_map.cell_of(ox, oy);
        let hit = (-1..=1).any(|dr| (-1..=1).any(|dc| robot_map.get(mc + dc, mr + dr) == Cell::Obstacle));
        recalled += hit as usize;
    }

    let area_m2 = total as f64 * cell_mm * cell_mm / 1.0e6;
    ExplorationFigures {
        swept_coverage: share(swept_k, total),
        mapped_coverage: share(mapped_k, total),
        map_accuracy: share(agree, classified),
        wall_recall: share(recalled, walls),
        sweepable_area_m2: area_m2,
        true_path_mm,
        sweep_lower_bound_mm: area_m2 * 1.0e6 / (2.0 * radius),
    }
}

fn dist2(a: (f64, f64), p: Pose) -> f64 {
    (a.0 - p.x_mm).powi(2) + (a.1 - p.y_mm).powi(2)
}

fn obstacle_within(m: &PhysicalMap, x: f64, y: f64, r_mm: f64) -> bool {
    let step = (m.mm_per_px()).max(1.0).min(r_mm / 2.0);
    let k = (r_mm / step).ceil() as i64;
    (-k..=k).any(|j| (-k..=k).any(|i| {
        let (dx, dy) = (i as f64 * step, j as f64 * step);
        dx * dx + dy * dy <= r_mm * r_mm && !m.is_free(x + dx, y + dy)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A room of `w`×`h` mm free inside a 100 mm wall, drawn at 20 mm per px.
    fn room(w_mm: f64, h_mm: f64) -> PhysicalMap {
        let px = 20.0;
        let (wp, hp) = (((w_mm + 200.0) / px) as u32, ((h_mm + 200.0) / px) as u32);
        let mut rgba = vec![0u8; (wp * hp * 4) as usize];
        for r in 0..hp {
            for c in 0..wp {
                let wall = c < 5 || r < 5 || c >= wp - 5 || r >= hp - 5;
                rgba[((r * wp + c) * 4 + 3) as usize] = if wall { 255 } else { 0 };
            }
        }
        PhysicalMap::from_rgba(wp, hp, &rgba, px).unwrap()
    }

    #[test]
    fn transform_round_trips_and_turns_the_right_way() {
        let tf = OdomToFloor::new(Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 }, Pose { x_mm: 1000.0, y_mm: 500.0, heading_deg: 90.0 });
        // One metre ahead in odometry (heading 0 = +x) is one metre ahead of the true start facing 90° (−y).
        let (x, y) = tf.to_floor(1000.0, 0.0);
        assert!((x - 1000.0).abs() < 1e-9 && (y + 500.0).abs() < 1e-9, "({x},{y})");
        let (ox, oy) = tf.to_odom(x, y);
        assert!((ox - 1000.0).abs() < 1e-9 && oy.abs() < 1e-9);
    }

    #[test]
    fn a_robot_that_saw_and_swept_everything_scores_one() {
        let phys = room(2000.0, 1000.0);
        let start = Pose { x_mm: 1100.0, y_mm: 600.0, heading_deg: 0.0 };
        let mut map = ExplorationMap::new(50.0).unwrap();
        // The robot's map in odometry = floor frame shifted by the start (odometry starts at 0,0).
        let odom0 = Pose::default();
        let mut path = Vec::new();
        // Lawn-mower over the free interior (x 100..2100, y 100..1100) at lanes 300 mm apart.
        for (k, y) in [265.0, 565.0, 865.0, 935.0].iter().enumerate() {
            let xs = if k % 2 == 0 { [265.0, 1935.0] } else { [1935.0, 265.0] };
            for x in xs {
                path.push(Pose { x_mm: x, y_mm: *y, heading_deg: 0.0 });
            }
        }
        for x in (100..2100).step_by(25) {
            for y in (100..1100).step_by(25) {
                let (c, r) = map.cell_of(x as f64 - start.x_mm, y as f64 - start.y_mm);
                map.set(c, r, Cell::Open);
            }
        }
        let f = exploration_figures(&phys, start, odom0, &map, &path, 165.0, 50.0);
        assert!(f.swept_coverage > 0.97, "{f:?}");
        assert!(f.mapped_coverage > 0.97, "{f:?}");
        assert!(f.map_accuracy > 0.97, "{f:?}");
        assert_eq!(f.wall_recall, 0.0, "no obstacle seen");
        // Sweepable area is the whole free interior (a disc reaches the corners up to its roundness).
        assert!((f.sweepable_area_m2 - 2.0).abs() < 0.1, "{f:?}");
        assert!((f.sweep_lower_bound_mm - f.sweepable_area_m2 * 1e6 / 330.0).abs() < 1e-6);
    }

    #[test]
    fn nothing_seen_scores_zero_and_walls_count() {
        let phys = room(2000.0, 1000.0);
        let start = Pose { x_mm: 1100.0, y_mm: 600.0, heading_deg: 0.0 };
        let mut map = ExplorationMap::new(50.0).unwrap();
        let f = exploration_figures(&phys, start, start, &map, &[start], 165.0, 50.0);
        assert_eq!(f.mapped_coverage, 0.0);
        assert!(f.swept_coverage > 0.0 && f.swept_coverage < 0.1, "the start disc alone: {f:?}");
        // Mark the whole top wall surface (y = 100 in the floor, odometry = floor here) as Obstacle.
        for i in 0..45 {
            let (c, r) = map.cell_of(100.0 + i as f64 * 50.0, 90.0);
            map.set(c, r, Cell::Obstacle);
        }
        let f = exploration_figures(&phys, start, start, &map, &[start], 165.0, 50.0);
        assert!(f.map_accuracy > 0.99, "{f:?}");
        // Top wall is one of four sides of a 2000×1000 room: about 2000/6000 of the border.
        assert!(f.wall_recall > 0.25 && f.wall_recall < 0.42, "{f:?}");
        // A wrong claim lowers accuracy: free cells painted inside the wall.
        for i in 0..45 {
            let (c, r) = map.cell_of(100.0 + i as f64 * 50.0, 30.0);
            map.set(c, r, Cell::Open);
        }
        let f = exploration_figures(&phys, start, start, &map, &[start], 165.0, 50.0);
        assert!((f.map_accuracy - 0.5).abs() < 0.05, "{f:?}");
    }
}
