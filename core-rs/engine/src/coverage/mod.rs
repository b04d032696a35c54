//! Coverage planning over the robot's own map (issue 12): once the free space of a region is known,
//! sweep it at the robot's width.
//!
//! Three steps, each its own file and each pure (a map in, cells and points out, no clock, no robot):
//! - `grid`: the robot's fine map seen at the lane width — one coverage cell per lane-wide square, with
//!   where the robot's centre stands to sweep it (its anchor, pressed against the wall for the cells
//!   along a wall) and how much of its floor is still unswept. Kept up to date incrementally from the
//!   map's changed tiles, in slices of bounded work.
//! - `ordering`: which cells to sweep next — the walls first (following the edge cells round), then the
//!   interior in boustrophedon lanes, each run reached over the shortest way through sweepable cells
//!   (the backtracking of BA*, Viet et al. 2013), and at the end the cells the sweep missed.
//! - `path`: the chosen cells as way points for the wheel splines, straight runs thinned to their ends.
//!
//! When a pass has cells left that no stand leads to (a doorway narrower on the map than a stand), the
//! planner says so (`PlanStep::Stranded`) and its caller plans the way there over the fine map
//! (`discovery::sweep_bridge`, a layer above).

pub mod grid;
pub mod ordering;
pub mod path;
pub mod planner;
#[cfg(test)]
mod tests;

pub use grid::{CoverageCell, CoverageGrid, CoverageSettings, CoverageSettingsError};
pub use ordering::{next_run, Pass, Run};
pub use path::run_waypoints_mm;
pub use planner::{CoveragePlanner, PlanStep, PlannerFigures};
