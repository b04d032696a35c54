//! Grid map (report 5.3.6, 5.3.10.16 GRID_SIZE_MM): the square grid the viewport draws under the
//! other layers. The map itself holds no data; it answers which grid lines cross a view rectangle,
//! thinned so a zoomed-out view never gets thousands of lines, and which cell a point falls in.

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub const MIN_GRID_MM: f64 = 1.0;
pub const MAX_GRID_MM: f64 = 100_000.0;

#[derive(Debug, Error, PartialEq)]
pub enum GridError {
    #[error("grid size {0} mm is outside [{MIN_GRID_MM}, {MAX_GRID_MM}] mm")]
    Size(f64),
    #[error("view rectangle ({x0_mm}, {y0_mm})–({x1_mm}, {y1_mm}) mm is not finite")]
    View {
        x0_mm: f64,
        y0_mm: f64,
        x1_mm: f64,
        y1_mm: f64,
    },
    #[error("max_lines {0} is outside 1..=10000")]
    MaxLines(usize),
}

/// Lines to draw: x positions of vertical lines, y positions of horizontal lines, and the spacing
/// actually used (a multiple of the grid size when thinned).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridLines {
    pub spacing_mm: f64,
    pub vertical_x_mm: Vec<f64>,
    pub horizontal_y_mm: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridMap {
    size_mm: f64,
}

impl GridMap {
    pub fn new(size_mm: f64) -> Result<Self, GridError> {
        if !(MIN_GRID_MM..=MAX_GRID_MM).contains(&size_mm) {
            return Err(GridError::Size(size_mm));
        }
        Ok(GridMap { size_mm })
    }

    pub fn size_mm(&self) -> f64 {
        self.size_mm
    }

    /// The (column, row) of the cell containing a point; cell (0, 0) spans [0, size) in both axes.
    pub fn cell_of(&self, x_mm: f64, y_mm: f64) -> (i64, i64) {
        (
            (x_mm / self.size_mm).floor() as i64,
            (y_mm / self.size_mm).floor() as i64,
        )
    }

    /// Grid lines crossing the rectangle (corners in any order). If more than `max_lines` would be
    /// needed along an axis, the spacing doubles until they fit (every 2nd, 4th, … line stays).
    pub fn lines_in(
        &self,
        x0_mm: f64,
        y0_mm: f64,
        x1_mm: f64,
        y1_mm: f64,
        max_lines: usize,
    ) -> Result<GridLines, GridError> {
        if ![x0_mm, y0_mm, x1_mm, y1_mm].iter().all(|v| v.is_finite()) {
            return Err(GridError::View {
                x0_mm,
                y0_mm,
                x1_mm,
                y1_mm,
            });
        }
        if !(1..=10_000).contains(&max_lines) {
            return Err(GridError::MaxLines(max_lines));
        }
        let (xa, xb) = (x0_mm.min(x1_mm), x0_mm.max(x1_mm));
        let (ya, yb) = (y0_mm.min(y1_mm), y0_mm.max(y1_mm));
        let span = (xb - xa).max(yb - ya);
        let mut spacing = self.size_mm;
        while span / spacing + 1.0 > max_lines as f64 {
            spacing *= 2.0;
        }
        Ok(GridLines {
            spacing_mm: spacing,
            vertical_x_mm: multiples_in(xa, xb, spacing),
            horizontal_y_mm: multiples_in(ya, yb, spacing),
        })
    }
}

fn multiples_in(a: f64, b: f64, step: f64) -> Vec<f64> {
    let first = (a / step).ceil() as i64;
    let last = (b / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_the_multiples_inside_the_view() {
        let g = GridMap::new(500.0).unwrap();
        let l = g.lines_in(-100.0, 1200.0, 1100.0, 0.0, 100).unwrap();
        assert_eq!(l.spacing_mm, 500.0);
        assert_eq!(l.vertical_x_mm, vec![0.0, 500.0, 1000.0]);
        assert_eq!(l.horizontal_y_mm, vec![0.0, 500.0, 1000.0]);
    }

    #[test]
    fn zoomed_out_views_are_thinned_to_the_limit() {
        let g = GridMap::new(100.0).unwrap();
        let l = g.lines_in(0.0, 0.0, 100_000.0, 1000.0, 50).unwrap();
        assert!(l.vertical_x_mm.len() <= 50, "{}", l.vertical_x_mm.len());
        assert_eq!(l.spacing_mm, 3200.0); // 100 · 2^5: the first doubling with ≤ 50 lines
        assert!(l.vertical_x_mm.iter().all(|x| (x / 100.0).fract() == 0.0));
    }

    #[test]
    fn cells_and_errors() {
        let g = GridMap::new(250.0).unwrap();
        assert_eq!(g.cell_of(-1.0, 250.0), (-1, 1));
        assert!(GridMap::new(0.0)
            .unwrap_err()
            .to_string()
            .contains("[1, 100000]"));
        assert!(g.lines_in(f64::NAN, 0.0, 1.0, 1.0, 10).is_err());
        assert!(g.lines_in(0.0, 0.0, 1.0, 1.0, 0).is_err());
    }
}
