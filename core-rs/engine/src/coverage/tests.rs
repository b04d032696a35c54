//! The planner on known floors, driven by an ideal robot (straight lines between the way points, its
//! footprint marked on the map as it goes): it must sweep every cell a robot of its size can reach, with
//! a path not much longer than the sweep's lower bound (area / robot width).
//!
//! The truth is computed independently of the planner: a fine cell is reachable when some point on a
//! 25 mm lattice, connected to the start and keeping the clearance from every wall, has it within the
//! robot's radius.

use std::collections::VecDeque;

use super::grid::CoverageSettings;
use super::planner::{CoveragePlanner, PlanStep};
use crate::geometry::Pose;
use crate::maps::exploration::{Cell, ExplorationMap};

const CELL_MM: f64 = 100.0;

/// A floor from rows of text: '#' wall, '.' free (SeenFree, as the IR would have seen it).
fn floor(rows: &[&str]) -> ExplorationMap {
    let mut m = ExplorationMap::new(CELL_MM).unwrap();
    for (r, line) in rows.iter().enumerate() {
        for (c, ch) in line.chars().enumerate() {
            m.set(c as i32, r as i32, if ch == '#' { Cell::Obstacle } else { Cell::SeenFree });
        }
    }
    m
}

/// A `w`×`h` room of fine cells walled round, with optional wall blocks (col0, row0, col1, row1) inside.
fn room(w: usize, h: usize, blocks: &[(usize, usize, usize, usize)]) -> Vec<String> {
    (0..h + 2)
        .map(|r| {
            (0..w + 2)
                .map(|c| {
                    let wall = r == 0 || c == 0 || r == h + 1 || c == w + 1 || blocks.iter().any(|b| c >= b.0 && c <= b.2 && r >= b.1 && r <= b.3);
                    if wall { '#' } else { '.' }
                })
                .collect()
        })
        .collect()
}

/// Fine cells a robot keeping the clearance can pass over, starting at `start` (the truth).
fn reachable(m: &ExplorationMap, start: (f64, f64), radius: f64, clearance: f64) -> std::collections::HashSet<(i32, i32)> {
    let (c0, r0, c1, r1) = m.bounds().unwrap();
    let step = 25.0;
    let (x0, y0) = (f64::from(c0) * CELL_MM, f64::from(r0) * CELL_MM);
    let nx = ((f64::from(c1 - c0 + 1) * CELL_MM) / step) as i32;
    let ny = ((f64::from(r1 - r0 + 1) * CELL_MM) / step) as i32;
    let ok = |i: i32, j: i32| {
        let (x, y) = (x0 + f64::from(i) * step, y0 + f64::from(j) * step);
        m.get_at_mm(x, y).is_free() && m.known_cells().all(|(c, r, s)| s != Cell::Obstacle || { let (ox, oy) = m.cell_center_mm(c, r); (ox - x).hypot(oy - y) >= clearance })
    };
    let mut seen = vec![false; (nx * ny) as usize];
    let mut standable = vec![None; (nx * ny) as usize];
    let mut q = VecDeque::new();
    let si = ((start.0 - x0) / step) as i32;
    let sj = ((start.1 - y0) / step) as i32;
    q.push_back((si, sj));
    seen[(sj * nx + si) as usize] = true;
    let mut out = std::collections::HashSet::new();
    while let Some((i, j)) = q.pop_front() {
        let idx = (j * nx + i) as usize;
        let s = *standable[idx].get_or_insert_with(|| ok(i, j));
        if !s {
            continue;
        }
        let (x, y) = (x0 + f64::from(i) * step, y0 + f64::from(j) * step);
        let (a0, b0) = m.cell_of(x - radius, y - radius);
        let (a1, b1) = m.cell_of(x + radius, y + radius);
        for b in b0..=b1 {
            for a in a0..=a1 {
                let (cx, cy) = m.cell_center_mm(a, b);
                if m.get(a, b).is_free() && (cx - x).hypot(cy - y) <= radius - 5.0 {
                    out.insert((a, b));
                }
            }
        }
        for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (ni, nj) = (i + di, j + dj);
            if ni >= 0 && nj >= 0 && ni < nx && nj < ny && !seen[(nj * nx + ni) as usize] {
                seen[(nj * nx + ni) as usize] = true;
                q.push_back((ni, nj));
            }
        }
    }
    out
}

struct Swept {
    missed: usize,
    reachable: usize,
    path_mm: f64,
    bound_mm: f64,
    runs: u32,
}

/// Sweep the floor with the planner and an ideal robot; the figures against the truth.
fn sweep(rows: &[String], start: (f64, f64)) -> Swept {
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let mut m = floor(&rows);
    let s = CoverageSettings::default();
    let truth = reachable(&m, start, s.radius_mm, s.radius_mm + s.wall_margin_mm);
    let mut p = CoveragePlanner::new(s, CELL_MM).unwrap();
    let mut at = start;
    let mut path_mm = 0.0;
    let mark = |m: &mut ExplorationMap, p: &mut CoveragePlanner, x: f64, y: f64| {
        m.mark_footprint(Pose { x_mm: x, y_mm: y, heading_deg: 0.0 }, s.radius_mm).unwrap();
        p.visit(x, y);
    };
    mark(&mut m, &mut p, at.0, at.1);
    for _ in 0..10_000 {
        let (step, _) = p.step(&m, at, 20_000);
        match step {
            // No way over the fine map here (that is `discovery::sweep_bridge`, a layer up): on with the
            // next pass.
            PlanStep::Working | PlanStep::Stranded => continue,
            PlanStep::Done => break,
            PlanStep::Drive { points_mm, .. } => {
                for q in points_mm {
                    let d = (q.x - at.0).hypot(q.y - at.1);
                    let n = (d / 20.0).ceil().max(1.0) as usize;
                    for i in 1..=n {
                        let t = i as f64 / n as f64;
                        let (x, y) = (at.0 + (q.x - at.0) * t, at.1 + (q.y - at.1) * t);
                        assert!(m.get_at_mm(x, y) != Cell::Obstacle, "the path never enters a wall: ({x:.0}, {y:.0})");
                        mark(&mut m, &mut p, x, y);
                    }
                    path_mm += d;
                    at = (q.x, q.y);
                }
            }
        }
    }
    let missed = truth.iter().filter(|&&(c, r)| m.get(c, r) != Cell::Open).count();
    if std::env::var("COVERAGE_DUMP").is_ok() {
        let (c0, r0, c1, r1) = m.bounds().unwrap();
        for r in r0..=r1 {
            let line: String = (c0..=c1).map(|c| match (m.get(c, r), truth.contains(&(c, r))) { (Cell::Obstacle, _) => '#', (Cell::Open, _) => ' ', (_, true) => 'X', _ => '.' }).collect();
            eprintln!("{line}");
        }
    }
    let bound_mm = truth.len() as f64 * CELL_MM * CELL_MM / 330.0;
    eprintln!("reachable {} missed {missed} path {path_mm:.0} mm bound {bound_mm:.0} mm ({:.2}×) runs {}", truth.len(), path_mm / bound_mm, p.figures().runs);
    Swept { missed, reachable: truth.len(), path_mm, bound_mm, runs: p.figures().runs }
}

/// Measured (100 mm cells, 300 mm lanes, 20 mm wall margin): rectangle and obstacle room 0 fine cells
/// missed, path 1.27 × the bound; L 7 of 975, 1.55 ×; corridor 4 of 700, 1.62 × (single cells in
/// corners and where two wall stands meet; the corridor is driven there and back).
fn check(label: &str, s: &Swept, max_ratio: f64) {
    assert!(s.reachable > 20, "{label}: a real floor");
    assert!(s.missed as f64 <= 0.01 * s.reachable as f64, "{label}: all but 1 % of the reachable cells swept ({} of {} missed)", s.missed, s.reachable);
    assert!(s.path_mm <= max_ratio * s.bound_mm, "{label}: path {:.0} mm over {max_ratio} × bound {:.0} mm", s.path_mm, s.bound_mm);
    assert!(s.runs >= 2, "{label}: edges, then the interior");
}

#[test]
fn a_rectangle_is_swept_whole() {
    check("rectangle", &sweep(&room(40, 25, &[]), (500.0, 500.0)), 1.4);
}

#[test]
fn an_l_shape_is_swept_whole() {
    // 4 × 4 m with its top-right 2.5 × 2.5 m walled off.
    check("L", &sweep(&room(40, 40, &[(16, 0, 41, 25)]), (500.0, 3500.0)), 1.7);
}

#[test]
fn a_room_with_an_obstacle_is_swept_round_it() {
    // A 1 × 0.8 m table block in a 5 × 4 m room.
    check("obstacle", &sweep(&room(50, 40, &[(20, 15, 29, 22)]), (500.0, 500.0)), 1.4);
}

#[test]
fn a_narrow_corridor_is_swept_in_one_lane() {
    // A 0.5 m wide, 6 m long corridor off a 2 × 2 m room: one lane fits.
    let mut rows = room(80, 20, &[(21, 0, 81, 7), (21, 13, 81, 21)]);
    rows.truncate(22);
    check("corridor", &sweep(&rows, (500.0, 500.0)), 1.8);
}

