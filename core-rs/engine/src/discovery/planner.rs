//! Grid path planning on the robot's own map: a passability grid (obstacles inflated by the robot's
//! radius), A* with the octile heuristic, and a Dijkstra distance field for "which cells can I reach and
//! how far are they" (the frontier explorer asks that of every frontier at once).
//!
//! Moves are 8-connected, straight steps cost 1 cell and diagonal ones √2; a diagonal step may not cut the
//! corner of a blocked cell, since the robot's body would sweep across it.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::maps::exploration::{Cell, ExplorationMap};

/// Passability of a rectangle of exploration-map cells, addressed in map cell coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct PassGrid {
    pub origin: (i32, i32),
    pub cols: usize,
    pub rows: usize,
    /// Row-major over the grid with a one-cell border of blocked cells around it, (cols + 2) ×
    /// (rows + 2): the searches' neighbour loop steps by fixed offsets without bounds checks, and a
    /// step off the grid lands on the border, which is never passable.
    passable: Vec<bool>,
}

/// Largest grid the planner builds (cells); a 50 m × 50 m floor at 5 cm cells.
pub const MAX_GRID_CELLS: usize = 1_000_000;

impl PassGrid {
    /// All cells blocked.
    pub fn blocked(origin: (i32, i32), cols: usize, rows: usize) -> Self {
        let cols = cols.max(1);
        let rows = rows.max(1).min(MAX_GRID_CELLS / cols).max(1);
        Self { origin, cols, rows, passable: vec![false; (cols + 2) * (rows + 2)] }
    }

    /// Index into `passable` of the grid-local cell (`lc`, `lr`).
    #[inline]
    fn padded(&self, lc: usize, lr: usize) -> usize {
        (lr + 1) * (self.cols + 2) + lc + 1
    }

    /// Whether the cell at grid-local index `i` (row-major, `index`'s) is passable.
    #[inline]
    fn passable_local(&self, i: usize) -> bool {
        self.passable[self.padded(i % self.cols, i / self.cols)]
    }

    /// From an ASCII picture (`#` blocked, anything else passable), origin (0, 0). For tests.
    pub fn from_ascii(s: &str) -> Self {
        let lines: Vec<&str> = s.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
        let cols = lines.iter().map(|l| l.len()).max().unwrap_or(1);
        let mut g = PassGrid::blocked((0, 0), cols, lines.len());
        for (r, l) in lines.iter().enumerate() {
            for (c, ch) in l.chars().enumerate() {
                g.set(c as i32, r as i32, ch != '#');
            }
        }
        g
    }

    /// The robot's map's known bounds plus `margin_cells`, free cells passable (and Unknown ones when
    /// `unknown_passable`), then every cell whose centre is within `inflate_mm` of an Obstacle cell's
    /// centre blocked: the robot's centre may go where its body fits.
    pub fn from_exploration(map: &ExplorationMap, inflate_mm: f64, margin_cells: i32, unknown_passable: bool) -> Self {
        let Some(bounds) = map.bounds() else {
            return PassGrid::blocked((0, 0), 1, 1);
        };
        Self::from_exploration_within(map, inflate_mm, bounds, margin_cells, unknown_passable)
    }

    /// `from_exploration` over the cells `(c0, r0, c1, r1)` plus `margin_cells`, which may reach past
    /// what the map knows (a goal in unknown space, with `unknown_passable`). An oversized rectangle gives a fully blocked grid (`MAX_GRID_CELLS`).
    pub fn from_exploration_within(map: &ExplorationMap, inflate_mm: f64, (c0, r0, c1, r1): (i32, i32, i32, i32), margin_cells: i32, unknown_passable: bool) -> Self {
        if (i64::from(c1) - i64::from(c0) + 1) * (i64::from(r1) - i64::from(r0) + 1) > MAX_GRID_CELLS as i64 || c1 < c0 || r1 < r0 {
            return PassGrid::blocked((0, 0), 1, 1);
        }
        let m = margin_cells.clamp(0, 1000);
        let origin = (c0 - m, r0 - m);
        let cols = (c1 - c0 + 1 + 2 * m) as usize;
        let rows = (r1 - r0 + 1 + 2 * m) as usize;
        let mut g = PassGrid::blocked(origin, cols, rows);
        let bytes = map.rect_bytes(origin.0, origin.1, g.cols, g.rows);
        // Obstacle cells, grid-local.
        let mut obstacles: Vec<(usize, usize)> = Vec::new();
        let pc = g.cols + 2;
        for (lr, row) in bytes.chunks_exact(g.cols).take(g.rows).enumerate() {
            let at = (lr + 1) * pc + 1;
            for (lc, &b) in row.iter().enumerate() {
                let cell = Cell::from_u8(b);
                g.passable[at + lc] = cell.is_free() || (unknown_passable && cell == Cell::Unknown);
                if cell == Cell::Obstacle {
                    obstacles.push((lc, lr));
                }
            }
        }
        let k = if inflate_mm.is_finite() && inflate_mm > 0.0 { (inflate_mm / map.cell_mm()).ceil() as i32 } else { 0 };
        let k = k.min(200);
        let lim = (inflate_mm / map.cell_mm()).powi(2);
        let offsets: Vec<(i32, i32)> = (-k..=k)
            .flat_map(|dr| (-k..=k).map(move |dc| (dc, dr)))
            .filter(|&(dc, dr)| ((dc * dc + dr * dr) as f64) < lim)
            .collect();
        // The same cells `set` would block, by fixed offsets where the whole disc is in the grid
        // (nearly always: the margin is wider than the disc); only the order of the writes differs.
        let step_of = |&(dc, dr): &(i32, i32)| dr as isize * pc as isize + dc as isize;
        let padded_offsets: Vec<isize> = offsets.iter().map(step_of).collect();
        let ku = k as usize;
        for (lc, lr) in obstacles {
            if lc >= ku && lr >= ku && lc + ku < g.cols && lr + ku < g.rows {
                let p = g.padded(lc, lr) as isize;
                g.passable[p as usize] = false;
                for &o in &padded_offsets {
                    g.passable[(p + o) as usize] = false;
                }
            } else {
                let (oc, or) = (origin.0 + lc as i32, origin.1 + lr as i32);
                g.set(oc, or, false);
                for &(dc, dr) in &offsets {
                    g.set(oc + dc, or + dr, false);
                }
            }
        }
        g
    }

    fn index(&self, c: i32, r: i32) -> Option<usize> {
        let lc = c.checked_sub(self.origin.0)?;
        let lr = r.checked_sub(self.origin.1)?;
        (lc >= 0 && lr >= 0 && (lc as usize) < self.cols && (lr as usize) < self.rows)
            .then(|| lr as usize * self.cols + lc as usize)
    }

    pub fn passable(&self, c: i32, r: i32) -> bool {
        self.padded_of(c, r).is_some_and(|p| self.passable[p])
    }

    /// Index into `passable` of map cell (c, r), if it is in the grid.
    #[inline]
    fn padded_of(&self, c: i32, r: i32) -> Option<usize> {
        let lc = c.checked_sub(self.origin.0)?;
        let lr = r.checked_sub(self.origin.1)?;
        (lc >= 0 && lr >= 0 && (lc as usize) < self.cols && (lr as usize) < self.rows).then(|| self.padded(lc as usize, lr as usize))
    }

    /// When `start` is blocked — the robot stands inside an inflated margin, say after drift put a wall
    /// cell too close — opens the shortest way (8 neighbours) from it to the nearest passable cell at
    /// most `max_steps` away. The robot is physically there, so it can get out; without this every
    /// plan from such a cell finds nothing reachable. True when `start` is passable afterwards.
    pub fn open_way_out(&mut self, start: (i32, i32), max_steps: usize) -> bool {
        if self.passable(start.0, start.1) {
            return true;
        }
        if self.index(start.0, start.1).is_none() {
            return false;
        }
        let mut parent: std::collections::HashMap<(i32, i32), (i32, i32)> = std::collections::HashMap::new();
        let mut frontier = vec![start];
        parent.insert(start, start);
        for _ in 0..max_steps {
            let mut next = Vec::new();
            for &(c, r) in &frontier {
                for (dc, dr) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                    let nb = (c + dc, r + dr);
                    if self.index(nb.0, nb.1).is_none() || parent.contains_key(&nb) {
                        continue;
                    }
                    parent.insert(nb, (c, r));
                    if self.passable(nb.0, nb.1) {
                        let mut at = (c, r);
                        while at != start {
                            self.set(at.0, at.1, true);
                            at = parent[&at];
                        }
                        self.set(start.0, start.1, true);
                        return true;
                    }
                    next.push(nb);
                }
            }
            frontier = next;
        }
        false
    }

    pub fn set(&mut self, c: i32, r: i32, passable: bool) {
        if let Some(p) = self.padded_of(c, r) {
            self.passable[p] = passable;
        }
    }

    pub fn contains(&self, c: i32, r: i32) -> bool {
        self.index(c, r).is_some()
    }

    /// Allowed moves from (c, r): (neighbour, cost in cells).
    #[cfg(test)]
    fn moves(&self, c: i32, r: i32) -> impl Iterator<Item = ((i32, i32), f64)> + '_ {
        MOVES.iter().filter_map(move |&(dc, dr)| {
            let (nc, nr) = (c + dc, r + dr);
            if !self.passable(nc, nr) {
                return None;
            }
            if dc != 0 && dr != 0 {
                if !self.passable(c + dc, r) || !self.passable(c, r + dr) {
                    return None;
                }
                Some(((nc, nr), std::f64::consts::SQRT_2))
            } else {
                Some(((nc, nr), 1.0))
            }
        })
    }

    /// The same moves as `moves`, in the same order, from the grid-local cell (`lc`, `lr`): calls
    /// `f(local index, local col, local row, cost)` for each. The searches' inner loop: plain index
    /// arithmetic on the local grid instead of map coordinates checked cell by cell.
    #[inline]
    fn for_each_move(&self, lc: usize, lr: usize, mut f: impl FnMut(usize, usize, usize, f64)) {
        let cols = self.cols as isize;
        let pc = cols + 2;
        let p = self.padded(lc, lr) as isize;
        // Off the grid is the blocked border (`passable`), so no bounds checks.
        let open = |dc: isize, dr: isize| self.passable[(p + dr * pc + dc) as usize];
        let (c, r) = (lc as isize, lr as isize);
        for &(dc, dr) in &MOVES {
            let (dc, dr) = (dc as isize, dr as isize);
            if !open(dc, dr) {
                continue;
            }
            let (nc, nr) = (c + dc, r + dr);
            let cost = if dc != 0 && dr != 0 {
                if !open(dc, 0) || !open(0, dr) {
                    continue;
                }
                std::f64::consts::SQRT_2
            } else {
                1.0
            };
            f((nr * cols + nc) as usize, nc as usize, nr as usize, cost);
        }
    }
}

/// The 8 moves, in the order every search tries them.
const MOVES: [(i32, i32); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];

/// A search's queue entry as one integer key whose order is the searches' pop order: smallest f
/// first, then the larger g (deeper), then the smaller cell (column, then row). f and g are sums of
/// non-negative step costs (and the octile distance), so their IEEE bits order like their values; the
/// cell is grid-local (same order as map coordinates, one origin). No two entries are equal (a cell
/// is pushed again only with a smaller g), so the pops are the same whatever the heap does inside.
#[derive(Debug, Copy, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Key {
    f_bits: u64,
    /// `u64::MAX - g.to_bits()`: a larger g sorts first.
    g_rank: u64,
    /// Local column in the high half, local row in the low half.
    cell: u64,
}

impl Key {
    fn new(f: f64, g: f64, lc: usize, lr: usize) -> Self {
        Key { f_bits: f.to_bits(), g_rank: u64::MAX - g.to_bits(), cell: ((lc as u64) << 32) | lr as u64 }
    }
    fn g(self) -> f64 {
        f64::from_bits(u64::MAX - self.g_rank)
    }
    fn local(self) -> (usize, usize) {
        ((self.cell >> 32) as usize, (self.cell & 0xffff_ffff) as usize)
    }
}

fn octile(a: (i32, i32), b: (i32, i32)) -> f64 {
    octile_local((a.0 as isize, a.1 as isize), (b.0 as isize, b.1 as isize))
}

/// `octile` on any one frame's coordinates (only the differences count).
fn octile_local(a: (isize, isize), b: (isize, isize)) -> f64 {
    let dx = (a.0 - b.0).abs() as f64;
    let dy = (a.1 - b.1).abs() as f64;
    dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
}

/// A path of cells from start to goal inclusive, with its length in cells.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPath {
    pub cells: Vec<(i32, i32)>,
    pub length_cells: f64,
}

/// Deterministic planning work: how many cell expansions (heap or queue pops) a step may still do.
/// The tasks give their planners a fixed number per tick, so a plan too big for one tick is finished
/// over several and no tick does more than the budget — counted in cells, not in time, so every run
/// stays reproducible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Work {
    left: u64,
    used: u64,
}

impl Work {
    pub fn new(budget: u64) -> Self {
        Self { left: budget, used: 0 }
    }

    /// No limit (the one-shot functions).
    pub fn unlimited() -> Self {
        Self::new(u64::MAX)
    }

    /// Takes one expansion; false when the budget is spent (the caller stops and resumes next tick).
    pub fn take(&mut self) -> bool {
        if self.left == 0 {
            return false;
        }
        self.left -= 1;
        self.used += 1;
        true
    }

    /// Takes `n` expansions at once (a batch that cannot be split), when they fit in what is left —
    /// or when this step has used nothing yet, so that a batch larger than a whole budget still makes
    /// progress (counted as the budget). False: stop here and take the batch next tick.
    pub fn take_batch(&mut self, n: u64) -> bool {
        if n <= self.left {
            self.left -= n;
            self.used += n;
            true
        } else if self.used == 0 {
            self.used = self.left;
            self.left = 0;
            true
        } else {
            false
        }
    }

    pub fn exhausted(&self) -> bool {
        self.left == 0
    }

    /// Expansions taken so far.
    pub fn used(&self) -> u64 {
        self.used
    }
}

/// A* that can stop when its `Work` runs out and go on later: `step` returns `Some(result)` once done.
/// Same moves, order and result as `astar`.
#[derive(Debug, Clone)]
pub struct AstarJob {
    start: (i32, i32),
    goal: (i32, i32),
    gi: usize,
    best: Vec<f64>,
    parent: Vec<usize>,
    heap: BinaryHeap<Reverse<Key>>,
    /// Set when the answer is known before any search (bad start or goal).
    trivial: Option<Option<GridPath>>,
}

impl AstarJob {
    pub fn new(g: &PassGrid, start: (i32, i32), goal: (i32, i32)) -> Self {
        let mut job = Self { start, goal, gi: 0, best: Vec::new(), parent: Vec::new(), heap: BinaryHeap::new(), trivial: None };
        let (Some(si), Some(gi)) = (g.index(start.0, start.1), g.index(goal.0, goal.1)) else {
            job.trivial = Some(None);
            return job;
        };
        if start != goal && !g.passable_local(gi) {
            job.trivial = Some(None);
            return job;
        }
        let n = g.cols * g.rows;
        job.gi = gi;
        job.best = vec![f64::INFINITY; n];
        job.parent = vec![usize::MAX; n];
        job.best[si] = 0.0;
        job.heap.push(Reverse(Key::new(octile(start, goal), 0.0, si % g.cols, si / g.cols)));
        job
    }

    /// Runs until done (`Some`) or until `work` is spent (`None`; call again with fresh work).
    pub fn step(&mut self, g: &PassGrid, work: &mut Work) -> Option<Option<GridPath>> {
        if let Some(t) = self.trivial.take() {
            return Some(t);
        }
        let goal_local = ((self.goal.0 - g.origin.0) as isize, (self.goal.1 - g.origin.1) as isize);
        loop {
            if self.heap.is_empty() {
                return Some(None);
            }
            if !work.take() {
                return None;
            }
            let Some(Reverse(key)) = self.heap.pop() else { return Some(None) };
            let gc = key.g();
            let (lc, lr) = key.local();
            let ci = lr * g.cols + lc;
            if gc > self.best[ci] {
                continue;
            }
            if ci == self.gi {
                let mut cells = vec![(g.origin.0 + lc as i32, g.origin.1 + lr as i32)];
                let mut i = ci;
                while self.parent[i] != usize::MAX {
                    i = self.parent[i];
                    cells.push((g.origin.0 + (i % g.cols) as i32, g.origin.1 + (i / g.cols) as i32));
                }
                cells.reverse();
                self.heap.clear();
                return Some(Some(GridPath { cells, length_cells: gc }));
            }
            let (best, parent, heap) = (&mut self.best, &mut self.parent, &mut self.heap);
            g.for_each_move(lc, lr, |ni, nlc, nlr, cost| {
                let ng = gc + cost;
                if ng < best[ni] - 1e-12 {
                    best[ni] = ng;
                    parent[ni] = ci;
                    let h = octile_local((nlc as isize, nlr as isize), goal_local);
                    heap.push(Reverse(Key::new(ng + h, ng, nlc, nlr)));
                }
            });
        }
    }

    pub fn start(&self) -> (i32, i32) {
        self.start
    }
}

/// Shortest 8-connected path. The start cell is allowed even when blocked (odometry drift can put the
/// robot's centre inside an inflated zone; it must still be able to leave); the goal must be passable.
pub fn astar(g: &PassGrid, start: (i32, i32), goal: (i32, i32)) -> Option<GridPath> {
    AstarJob::new(g, start, goal).step(g, &mut Work::unlimited()).flatten()
}

/// Path length in cells from `start` to every reachable cell (Dijkstra), same moves as `astar`.
#[derive(Debug, Clone)]
pub struct DistanceField {
    grid_origin: (i32, i32),
    cols: usize,
    rows: usize,
    dist: Vec<f64>,
}

impl DistanceField {
    pub fn get(&self, c: i32, r: i32) -> Option<f64> {
        let lc = c - self.grid_origin.0;
        let lr = r - self.grid_origin.1;
        if lc < 0 || lr < 0 || lc as usize >= self.cols || lr as usize >= self.rows {
            return None;
        }
        let d = self.dist[lr as usize * self.cols + lc as usize];
        d.is_finite().then_some(d)
    }

    /// How many cells the start reaches (itself included).
    pub fn reached(&self) -> usize {
        self.dist.iter().filter(|d| d.is_finite()).count()
    }
}

/// The Dijkstra of `distance_field`, resumable like `AstarJob`.
#[derive(Debug, Clone)]
pub struct DistanceJob {
    dist: Vec<f64>,
    heap: BinaryHeap<Reverse<u128>>,
}

/// A Dijkstra entry as one integer: the distance's bits (non-negative, so they order like the value)
/// above the grid-local cell (column, then row). Its order is `Key`'s with f = g, the order the
/// field's pops always had.
fn dist_key(d: f64, lc: usize, lr: usize) -> u128 {
    (u128::from(d.to_bits()) << 64) | (u128::from(lc as u64) << 32) | u128::from(lr as u64)
}

impl DistanceJob {
    pub fn new(g: &PassGrid, start: (i32, i32)) -> Self {
        let mut dist = vec![f64::INFINITY; g.cols * g.rows];
        let mut heap = BinaryHeap::new();
        if let Some(si) = g.index(start.0, start.1) {
            dist[si] = 0.0;
            heap.push(Reverse(dist_key(0.0, si % g.cols, si / g.cols)));
        }
        Self { dist, heap }
    }

    /// True when the field is complete; false when `work` ran out first.
    pub fn step(&mut self, g: &PassGrid, work: &mut Work) -> bool {
        while !self.heap.is_empty() {
            if !work.take() {
                return false;
            }
            self.pop_and_relax(g);
        }
        true
    }

    /// Pops the nearest queued entry (the queue must not be empty) and relaxes its moves unless it is
    /// stale: (its grid-local index, whether it was live).
    fn pop_and_relax(&mut self, g: &PassGrid) -> (usize, bool) {
        let Some(Reverse(key)) = self.heap.pop() else { return (0, false) };
        let gc = f64::from_bits((key >> 64) as u64);
        let (lc, lr) = (((key >> 32) as u64 & 0xffff_ffff) as usize, (key as u64 & 0xffff_ffff) as usize);
        let ci = lr * g.cols + lc;
        if gc > self.dist[ci] {
            return (ci, false);
        }
        let (dist, heap) = (&mut self.dist, &mut self.heap);
        g.for_each_move(lc, lr, |ni, nlc, nlr, cost| {
            if gc + cost < dist[ni] - 1e-12 {
                dist[ni] = gc + cost;
                heap.push(Reverse(dist_key(gc + cost, nlc, nlr)));
            }
        });
        (ci, true)
    }

    /// The field (complete only after `step` returned true).
    pub fn into_field(self, g: &PassGrid) -> DistanceField {
        DistanceField { grid_origin: g.origin, cols: g.cols, rows: g.rows, dist: self.dist }
    }
}

/// Which cells the start reaches with `distance_field`'s moves — the cells where that field is finite —
/// found breadth-first: one pass over the component, no queue ordering, one `Work` unit per cell.
#[derive(Debug, Clone)]
pub struct ReachJob {
    reached: Vec<bool>,
    /// Grid-local (column, row) in breadth-first order; `head` is the front.
    queue: Vec<(u32, u32)>,
    head: usize,
    /// Optional early stop (`ReachJob::until_group`): each cell's group + 1 (0: none), the group
    /// sizes inside the grid, how many of each are reached, and the least count that decides.
    group_of: Vec<u32>,
    size: Vec<usize>,
    got: Vec<usize>,
    min_count: usize,
    decided: bool,
}

/// The cells a `ReachJob` found, addressed in map cell coordinates like `DistanceField`.
#[derive(Debug, Clone)]
pub struct Reach {
    grid_origin: (i32, i32),
    cols: usize,
    rows: usize,
    reached: Vec<bool>,
}

impl Reach {
    pub fn contains(&self, c: i32, r: i32) -> bool {
        let (lc, lr) = (c - self.grid_origin.0, r - self.grid_origin.1);
        lc >= 0 && lr >= 0 && (lc as usize) < self.cols && (lr as usize) < self.rows && self.reached[lr as usize * self.cols + lc as usize]
    }
}

impl ReachJob {
    /// From `start` (counted reached even when blocked, as the distance field counts it).
    pub fn new(g: &PassGrid, start: (i32, i32)) -> Self {
        Self::until_group(g, start, &[], 0)
    }

    /// `new` that may stop before the whole component is known, as soon as the answer to one
    /// question is: which is the first of `groups` (cells in map coordinates, in order of preference)
    /// whose reachable cells number at least `min_count`. It stops when some group is wholly reached
    /// with at least `min_count` cells inside the grid and every group before it has fewer than
    /// `min_count` there (so can never qualify) or is wholly reached too. The reach it gives then is
    /// complete for that group and for those before it; with no such group it runs to the end.
    /// The groups are disjoint (a cell in two counts for the first only), as cut levels are.
    pub fn until_group(g: &PassGrid, start: (i32, i32), groups: &[Vec<(i32, i32)>], min_count: usize) -> Self {
        let n = g.cols * g.rows;
        let mut job = Self {
            reached: vec![false; n],
            queue: Vec::new(),
            head: 0,
            group_of: if groups.is_empty() { Vec::new() } else { vec![0; n] },
            size: vec![0; groups.len()],
            got: vec![0; groups.len()],
            min_count: min_count.max(1),
            decided: false,
        };
        for (k, cells) in groups.iter().enumerate() {
            for &(c, r) in cells {
                if let Some(i) = g.index(c, r) {
                    if job.group_of[i] == 0 {
                        job.group_of[i] = k as u32 + 1;
                        job.size[k] += 1;
                    }
                }
            }
        }
        if let Some(si) = g.index(start.0, start.1) {
            job.mark(si);
            job.queue.push(((si % g.cols) as u32, (si / g.cols) as u32));
        }
        job
    }

    fn mark(&mut self, i: usize) {
        self.reached[i] = true;
        if let Some(&k) = self.group_of.get(i) {
            if k > 0 {
                let k = k as usize - 1;
                self.got[k] += 1;
                if self.got[k] == self.size[k] {
                    self.decided = self.is_decided();
                }
            }
        }
    }

    fn is_decided(&self) -> bool {
        for (&size, &got) in self.size.iter().zip(&self.got) {
            if got == size && size >= self.min_count {
                return true;
            }
            if got < size && size >= self.min_count {
                return false;
            }
        }
        false
    }

    /// True when done; false when `work` ran out first.
    pub fn step(&mut self, g: &PassGrid, work: &mut Work) -> bool {
        let mut fresh = Vec::with_capacity(8);
        while self.head < self.queue.len() && !self.decided {
            if !work.take() {
                return false;
            }
            let (lc, lr) = self.queue[self.head];
            self.head += 1;
            let reached = &self.reached;
            g.for_each_move(lc as usize, lr as usize, |ni, nc, nr, _| {
                if !reached[ni] {
                    fresh.push((ni, nc as u32, nr as u32));
                }
            });
            for (ni, nc, nr) in fresh.drain(..) {
                if !self.reached[ni] {
                    self.mark(ni);
                    self.queue.push((nc, nr));
                }
            }
        }
        true
    }

    pub fn into_reach(self, g: &PassGrid) -> Reach {
        Reach { grid_origin: g.origin, cols: g.cols, rows: g.rows, reached: self.reached }
    }
}

/// `distance_field`'s Dijkstra stopped as soon as the nearest of some target cells is known: the same
/// pops in the same order up to there, so the same distance (to the bit) and the same targets at it.
#[derive(Debug, Clone)]
pub struct NearestJob {
    field: DistanceJob,
    /// Grid-local targets.
    target: Vec<bool>,
    /// Distance of the nearest target once one is popped, and every target popped at it.
    found: Option<(f64, Vec<(i32, i32)>)>,
}

impl NearestJob {
    /// Targets outside the grid are ignored.
    pub fn new(g: &PassGrid, start: (i32, i32), targets: &[(i32, i32)]) -> Self {
        let mut target = vec![false; g.cols * g.rows];
        for &(c, r) in targets {
            if let Some(i) = g.index(c, r) {
                target[i] = true;
            }
        }
        Self { field: DistanceJob::new(g, start), target, found: None }
    }

    /// `Some(Some((distance, the targets at that distance, map cells in pop order)))` when done,
    /// `Some(None)` when no target is reachable, `None` when `work` ran out first.
    pub fn step(&mut self, g: &PassGrid, work: &mut Work) -> Option<Option<(f64, Vec<(i32, i32)>)>> {
        loop {
            let Some(&Reverse(key)) = self.field.heap.peek() else { return Some(self.found.take()) };
            let gc = f64::from_bits((key >> 64) as u64);
            if self.found.as_ref().is_some_and(|(d, _)| gc.to_bits() != d.to_bits()) {
                // Everything still queued is farther (or a stale entry of a cell already settled).
                return Some(self.found.take());
            }
            if !work.take() {
                return None;
            }
            let (ci, live) = self.field.pop_and_relax(g);
            if live && self.target[ci] {
                let cell = (g.origin.0 + (ci % g.cols) as i32, g.origin.1 + (ci / g.cols) as i32);
                self.found.get_or_insert_with(|| (gc, Vec::new())).1.push(cell);
            }
        }
    }
}

pub fn distance_field(g: &PassGrid, start: (i32, i32)) -> DistanceField {
    let mut job = DistanceJob::new(g, start);
    job.step(g, &mut Work::unlimited());
    job.into_field(g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_blocked_start_gets_a_way_out_to_the_nearest_free_cell() {
        let mut g = PassGrid::from_ascii("....\n####\n####\n####\n");
        // Two rows of blocked cells between the start (row 3) and the free row 0.
        assert!(distance_field(&g, (1, 3)).get(1, 0).is_none());
        assert!(!g.clone().open_way_out((1, 3), 2), "too far");
        assert!(g.open_way_out((1, 3), 3));
        assert!(distance_field(&g, (1, 3)).get(1, 0).is_some());
        // Only the way out was opened, not the whole margin.
        assert!(!g.passable(3, 3) && !g.passable(0, 2));
    }

    #[test]
    fn straight_and_diagonal_costs() {
        let g = PassGrid::from_ascii("....\n....\n....\n");
        let p = astar(&g, (0, 0), (3, 0)).unwrap();
        assert_eq!(p.cells, vec![(0, 0), (1, 0), (2, 0), (3, 0)]);
        assert_eq!(p.length_cells, 3.0);
        let p = astar(&g, (0, 0), (2, 2)).unwrap();
        assert_eq!(p.cells, vec![(0, 0), (1, 1), (2, 2)]);
        assert!((p.length_cells - 2.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
    }

    #[test]
    fn goes_around_a_wall_through_the_only_gap() {
        let g = PassGrid::from_ascii(
            "..#..\n\
             ..#..\n\
             .....\n",
        );
        let p = astar(&g, (0, 0), (4, 0)).unwrap();
        // Optimal: down the left, through (2,2), up the right: 1 + 2·√2 + ... check the length exactly:
        // (0,0)→(1,1)√2 →(2,2)√2 →(3,1)√2 →(4,0)√2 would cut the wall's corner at (2,1); not allowed.
        // Best legal: (0,0)→(0,1)? The legal optimum is (0,0)→(1,1)→(1,2)→(2,2)→(3,2)→(3,1)→(4,0):
        // √2 + 1 + 1 + 1 + 1 + √2.
        assert!((p.length_cells - (4.0 + 2.0 * std::f64::consts::SQRT_2)).abs() < 1e-9, "{p:?}");
        assert!(p.cells.contains(&(2, 2)));
        for w in p.cells.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert!(g.passable(b.0, b.1));
            assert!((a.0 - b.0).abs() <= 1 && (a.1 - b.1).abs() <= 1);
        }
        let closed = PassGrid::from_ascii("..#..\n..#..\n..#..\n");
        assert_eq!(astar(&closed, (0, 0), (4, 0)), None);
        assert_eq!(distance_field(&closed, (0, 0)).get(4, 0), None);
    }

    #[test]
    fn inflation_blocks_cells_within_the_radius() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        for c in -5..=5 {
            for r in -5..=5 {
                m.set(c, r, Cell::Open);
            }
        }
        m.set(0, 0, Cell::Obstacle);
        let g = PassGrid::from_exploration(&m, 150.0, 0, false);
        // Centres within < 1.5 cells: the 3×3 block around (0,0) (diagonal 1.41 < 1.5), not (2,0) or (1,2)...
        for (c, r) in [(0, 0), (1, 0), (1, 1), (-1, -1), (0, -1)] {
            assert!(!g.passable(c, r), "({c},{r})");
        }
        for (c, r) in [(2, 0), (1, 2), (-2, 1), (5, 5)] {
            assert!(g.passable(c, r), "({c},{r})");
        }
        assert!(!g.passable(6, 0), "outside the map's bounds is blocked");
        let with_margin = PassGrid::from_exploration(&m, 150.0, 2, true);
        assert!(with_margin.passable(6, 0), "unknown passable when asked");
    }

    #[test]
    fn sliced_searches_give_the_one_shot_answers_and_keep_to_their_budget() {
        let g = PassGrid::from_ascii(
            "..........#.........\n\
             ..######..#..#####..\n\
             ..#....#..#..#...#..\n\
             ..#.##.#.....#.#.#..\n\
             ..#..#.#######.#.#..\n\
             .....#.........#....\n",
        );
        let whole = distance_field(&g, (0, 0));
        let mut job = DistanceJob::new(&g, (0, 0));
        let mut ticks = 0;
        loop {
            let mut w = Work::new(7);
            let done = job.step(&g, &mut w);
            assert!(w.used() <= 7);
            ticks += 1;
            if done {
                break;
            }
        }
        assert!(ticks > 5, "{ticks} ticks");
        let sliced = job.into_field(&g);
        for r in 0..6 {
            for c in 0..20 {
                assert_eq!(sliced.get(c, r), whole.get(c, r), "({c},{r})");
            }
        }
        let mut a = AstarJob::new(&g, (0, 0), (16, 3));
        let path = loop {
            let mut w = Work::new(3);
            let out = a.step(&g, &mut w);
            assert!(w.used() <= 3);
            if let Some(p) = out {
                break p;
            }
        };
        assert_eq!(path, astar(&g, (0, 0), (16, 3)));
        assert!(path.is_some());
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        /// The grid against its definition, cell by cell: free (or unknown when asked) and no
        /// obstacle centre closer than the inflation radius; whether an obstacle's disc lies wholly
        /// inside the grid or is cut by its edge (margins 0..3, radii up to 4 cells).
        #[test]
        fn the_pass_grid_is_its_definition(
            cells in prop::collection::vec(0u8..4, 120), inflate_mm in 0.0f64..400.0, margin in 0i32..4, unknown in any::<bool>(),
        ) {
            let mut m = ExplorationMap::new(100.0).unwrap();
            for (i, &k) in cells.iter().enumerate() {
                let cell = [Cell::Unknown, Cell::Open, Cell::SeenFree, Cell::Obstacle][k as usize];
                if cell != Cell::Unknown {
                    m.set((i % 12) as i32 - 3, (i / 12) as i32 - 2, cell);
                }
            }
            let g = PassGrid::from_exploration(&m, inflate_mm, margin, unknown);
            let Some((c0, r0, c1, r1)) = m.bounds() else { return Ok(()) };
            prop_assert_eq!(g.origin, (c0 - margin, r0 - margin));
            let lim = (inflate_mm / 100.0).powi(2);
            for r in r0 - margin - 2..=r1 + margin + 2 {
                for c in c0 - margin - 2..=c1 + margin + 2 {
                    let inside = c >= c0 - margin && c <= c1 + margin && r >= r0 - margin && r <= r1 + margin;
                    let cell = m.get(c, r);
                    let near = (c - 5..=c + 5).any(|oc| (r - 5..=r + 5).any(|or| {
                        m.get(oc, or) == Cell::Obstacle && (((oc - c).pow(2) + (or - r).pow(2)) as f64) < lim
                    }));
                    let want = inside && (cell.is_free() || (unknown && cell == Cell::Unknown)) && !near;
                    prop_assert_eq!(g.passable(c, r), want, "({}, {})", c, r);
                }
            }
        }
    }

    proptest! {
        /// The breadth-first reach is where the distance field is finite, and the stopped Dijkstra
        /// finds the least field value over the targets, to the bit, with every target at it — sliced
        /// into small steps, as the plans run them.
        #[test]
        fn reach_and_nearest_agree_with_the_whole_distance_field(
            bits in prop::collection::vec(0u8..10, 30 * 20), sc in 0i32..30, sr in 0i32..20,
            targets in prop::collection::vec((-4i32..34, -4i32..24), 0..12),
        ) {
            let mut g = PassGrid::blocked((4, -7), 30, 20);
            for (i, b) in bits.iter().enumerate() {
                g.set(4 + i as i32 % 30, -7 + i as i32 / 30, *b >= 3);
            }
            let start = (4 + sc, -7 + sr);
            let targets: Vec<(i32, i32)> = targets.iter().map(|&(c, r)| (4 + c, -7 + r)).collect();
            let field = distance_field(&g, start);
            let mut reach = ReachJob::new(&g, start);
            while !reach.step(&g, &mut Work::new(5)) {}
            let reach = reach.into_reach(&g);
            for r in -8..14 {
                for c in 3..35 {
                    prop_assert_eq!(reach.contains(c, r), field.get(c, r).is_some(), "({}, {})", c, r);
                }
            }
            // Stopped early: the first group of targets with at least 2 reachable cells, and its
            // reachable cells, are those of the whole field.
            let mut distinct = targets.clone();
            distinct.sort();
            distinct.dedup();
            // Groups of 3, some with cells outside the grid (never reachable).
            let groups: Vec<Vec<(i32, i32)>> = distinct.chunks(3).map(|c| c.to_vec()).collect();
            let choose = |reached: &dyn Fn(i32, i32) -> bool| {
                groups.iter().enumerate().find_map(|(k, cells)| {
                    let mut at: Vec<(i32, i32)> = cells.iter().copied().filter(|&(c, r)| reached(c, r)).collect();
                    at.sort();
                    at.dedup();
                    (at.len() >= 2).then_some((k, at))
                })
            };
            let mut early = ReachJob::until_group(&g, start, &groups, 2);
            while !early.step(&g, &mut Work::new(4)) {}
            let early = early.into_reach(&g);
            prop_assert_eq!(choose(&|c, r| early.contains(c, r)), choose(&|c, r| field.get(c, r).is_some()));
            let mut job = NearestJob::new(&g, start, &targets);
            let found = loop {
                if let Some(f) = job.step(&g, &mut Work::new(3)) {
                    break f;
                }
            };
            let best = targets.iter().filter_map(|&(c, r)| field.get(c, r)).min_by(f64::total_cmp);
            match (found, best) {
                (None, None) => {}
                (Some((d, at)), Some(b)) => {
                    prop_assert_eq!(d.to_bits(), b.to_bits());
                    let mut want: Vec<(i32, i32)> = targets.iter().copied().filter(|&(c, r)| field.get(c, r).is_some_and(|v| v.to_bits() == b.to_bits())).collect();
                    want.sort();
                    want.dedup();
                    let mut at = at;
                    at.sort();
                    prop_assert_eq!(at, want);
                }
                (f, b) => prop_assert!(false, "nearest {:?}, field {:?}", f, b),
            }
        }

        /// A* length equals the Dijkstra distance, and the path is a legal chain of moves.
        #[test]
        fn astar_agrees_with_dijkstra(bits in prop::collection::vec(any::<bool>(), 64), gx in 0i32..8, gy in 0i32..8) {
            let mut g = PassGrid::blocked((0, 0), 8, 8);
            for (i, b) in bits.iter().enumerate() {
                g.set(i as i32 % 8, i as i32 / 8, *b || i % 3 == 0);
            }
            g.set(0, 0, true);
            let field = distance_field(&g, (0, 0));
            match astar(&g, (0, 0), (gx, gy)) {
                Some(p) => {
                    let d = field.get(gx, gy).unwrap();
                    prop_assert!((p.length_cells - d).abs() < 1e-9);
                    let mut sum = 0.0;
                    for w in p.cells.windows(2) {
                        let step = g.moves(w[0].0, w[0].1).find(|(n, _)| *n == w[1]);
                        prop_assert!(step.is_some());
                        sum += step.unwrap().1;
                    }
                    prop_assert!((sum - p.length_cells).abs() < 1e-9);
                }
                None => prop_assert!(field.get(gx, gy).is_none() || !g.passable(gx, gy)),
            }
        }
    }
}
