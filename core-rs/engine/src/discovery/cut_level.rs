//! Cut levels (report 4.7, Code 5-24) and the termination test.
//!
//! The cut level is a horizontal section through the height surface: the cells whose height equals the
//! level form a contour at that many steps from everything known. The robot drives along it.
//!
//! The report's Code 5-24 lowers the level until at least three points are found but never stops: when
//! no level ≥ 1 has three cells the loop runs forever (and it keeps the points of every level it tried).
//! Here one level is returned — the highest ≤ the requested level with enough points — or `None`.

use serde::{Deserialize, Serialize};

use super::height_map::HeightMap;

/// Cells of height exactly `level`, in row-major order.
pub fn cut_points(h: &HeightMap, level: i32) -> Vec<(usize, usize)> {
    h.heights
        .iter()
        .enumerate()
        .filter(|(_, &v)| v == level)
        .map(|(i, _)| (i % h.cols, i / h.cols))
        .collect()
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cut {
    pub level: i32,
    pub points: Vec<(usize, usize)>,
}

/// The highest level in 1..=`start_level` with at least `min_points` cells at it. Level 0 is never used:
/// its cells are the known ones, not a boundary of the unknown.
pub fn cut_lowering(h: &HeightMap, start_level: i32, min_points: usize) -> Option<Cut> {
    let top = start_level.min(h.max_height());
    (1..=top).rev().find_map(|level| {
        let points = cut_points(h, level);
        (points.len() >= min_points.max(1)).then_some(Cut { level, points })
    })
}

/// The report's two ways to decide that exploration is done (4.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Termination {
    /// Every reached cell is known (all heights 0).
    AllKnown,
    /// No height above this level remains; cheaper, since contours at very low levels are chaotic.
    AtOrBelow(i32),
}

pub fn is_explored(h: &HeightMap, t: Termination) -> bool {
    match t {
        Termination::AllKnown => h.max_height() <= 0,
        Termination::AtOrBelow(level) => h.max_height() <= level,
    }
}

#[cfg(test)]
mod tests {
    use super::super::height_map::{flood, FloodMode, StatusGrid};
    use super::*;

    #[test]
    fn cut_points_of_a_level_on_the_ring_map() {
        // All unknown 5×5 from the centre: level 1 is the 8-ring, level 2 the outer 16-ring.
        let g = StatusGrid::new(5, 5).unwrap();
        let h = flood(&g, (2, 2), 10, FloodMode::Report).unwrap();
        assert_eq!(cut_points(&h, 1), vec![(1, 1), (2, 1), (3, 1), (1, 2), (3, 2), (1, 3), (2, 3), (3, 3)]);
        assert_eq!(cut_points(&h, 2).len(), 16);
        assert!(cut_points(&h, 3).is_empty());
        let c = cut_lowering(&h, 7, 3).unwrap();
        assert_eq!(c.level, 2, "levels above the highest height are skipped down to it");
        assert_eq!(c.points.len(), 16);
    }

    #[test]
    fn lowering_stops_instead_of_looping_forever() {
        // One unknown cell next to the robot in a known world: level 1 has a single point.
        let g = StatusGrid::from_ascii("...\n.?.\n...\n").unwrap();
        let h = flood(&g, (0, 0), 10, FloodMode::Report).unwrap();
        assert_eq!(cut_points(&h, 1), vec![(1, 1)]);
        assert_eq!(cut_lowering(&h, 5, 3), None);
        assert_eq!(cut_lowering(&h, 5, 1).map(|c| c.level), Some(1));
        let none = StatusGrid::from_ascii("..\n..\n").unwrap();
        let h = flood(&none, (0, 0), 10, FloodMode::Report).unwrap();
        assert_eq!(cut_lowering(&h, 5, 1), None);
    }

    #[test]
    fn lowering_picks_the_highest_level_with_enough_points() {
        // Robot at (0,1) in a 6×3 strip, known column at x=0: heights by column 0,1,2,3,4,5.
        let g = StatusGrid::from_ascii(".?????\n.?????\n.?????\n").unwrap();
        let h = flood(&g, (0, 1), 10, FloodMode::ObstaclesBlock).unwrap();
        assert_eq!(h.heights[..6], [0, 1, 2, 3, 4, 5]);
        let c = cut_lowering(&h, 4, 3).unwrap();
        assert_eq!((c.level, c.points), (4, vec![(4, 0), (4, 1), (4, 2)]));
    }

    #[test]
    fn termination_criteria() {
        let g = StatusGrid::from_ascii("...\n.??\n").unwrap();
        let h = flood(&g, (0, 0), 10, FloodMode::Report).unwrap();
        assert_eq!(h.max_height(), 1);
        assert!(!is_explored(&h, Termination::AllKnown));
        assert!(is_explored(&h, Termination::AtOrBelow(1)));
        assert!(!is_explored(&h, Termination::AtOrBelow(0)));
        let g = StatusGrid::from_ascii("..\n.#\n").unwrap();
        let h = flood(&g, (0, 0), 10, FloodMode::Report).unwrap();
        assert!(is_explored(&h, Termination::AllKnown));
    }
}
