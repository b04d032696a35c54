//! The particle filter's reference: the distance from any place to the nearest obstacle the robot
//! placed there earlier (IR hits and bumps), on 40 mm cells in sparse 32 × 32 tiles. Kept up to date as
//! points come in: each new point lowers the distances within `FAR_MM` of it, so the field is always
//! the exact distance transform of the points so far (to the cell centre), clamped at `FAR_MM`, and a
//! look-up is one hash probe.

use nalgebra::Vector2;

const CELL_MM: f64 = 40.0;
const TILE: i32 = 32;
/// Distances are kept up to this; beyond it a place is simply "far from anything seen".
pub const FAR_MM: f64 = 240.0;
/// Points beyond this from the origin are refused (they cannot come from a robot on a floor).
const MAX_COORD_MM: f64 = 1.0e7;

type Tiles = std::collections::HashMap<(i32, i32), Box<[u16]>, foldhash::fast::FixedState>;

#[derive(Debug, Clone, Default)]
pub struct LikelihoodField {
    tiles: Tiles,
    points: usize,
}

fn cell_of(p: Vector2<f64>) -> (i32, i32) {
    ((p.x / CELL_MM).floor() as i32, (p.y / CELL_MM).floor() as i32)
}

fn split(c: i32) -> (i32, usize) {
    (c.div_euclid(TILE), c.rem_euclid(TILE) as usize)
}

impl LikelihoodField {
    /// Points added.
    pub fn points(&self) -> usize {
        self.points
    }

    pub fn clear(&mut self) {
        self.tiles.clear();
        self.points = 0;
    }

    /// An obstacle at `p` (floor frame, mm). Non-finite or absurd points are ignored.
    pub fn add(&mut self, p: Vector2<f64>) {
        if !p.iter().all(|v| v.is_finite() && v.abs() < MAX_COORD_MM) {
            return;
        }
        self.points += 1;
        let (c0, r0) = cell_of(p);
        let reach = (FAR_MM / CELL_MM).ceil() as i32;
        for r in r0 - reach..=r0 + reach {
            for c in c0 - reach..=c0 + reach {
                let centre = Vector2::new((f64::from(c) + 0.5) * CELL_MM, (f64::from(r) + 0.5) * CELL_MM);
                let d = (centre - p).norm();
                if d >= FAR_MM {
                    continue;
                }
                let ((tc, ic), (tr, ir)) = (split(c), split(r));
                let tile = self.tiles.entry((tc, tr)).or_insert_with(|| vec![FAR_MM as u16; (TILE * TILE) as usize].into_boxed_slice());
                let slot = &mut tile[ir * TILE as usize + ic];
                *slot = (*slot).min(d.round() as u16);
            }
        }
    }

    /// Distance from `p` to the nearest point added, mm, at most `FAR_MM`.
    pub fn distance_mm(&self, p: Vector2<f64>) -> f64 {
        if !p.iter().all(|v| v.is_finite() && v.abs() < MAX_COORD_MM) {
            return FAR_MM;
        }
        let (c, r) = cell_of(p);
        let ((tc, ic), (tr, ir)) = (split(c), split(r));
        self.tiles.get(&(tc, tr)).map_or(FAR_MM, |t| f64::from(t[ir * TILE as usize + ic]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_are_to_the_nearest_point_within_a_cell() {
        let mut f = LikelihoodField::default();
        assert_eq!(f.distance_mm(Vector2::new(0.0, 0.0)), FAR_MM);
        // A wall along y = 1000 from x = 0 to 2000, every 20 mm; and one point across a tile border.
        for i in 0..=100 {
            f.add(Vector2::new(f64::from(i) * 20.0, 1000.0));
        }
        f.add(Vector2::new(-5.0, -1283.0));
        for (x, y, want) in [(500.0, 1000.0, 0.0), (500.0, 1100.0, 100.0), (1333.0, 880.0, 120.0), (500.0, 1500.0, FAR_MM), (2100.0, 1000.0, 100.0), (-5.0, -1283.0, 0.0), (-5.0, -1183.0, 100.0)] {
            let d = f.distance_mm(Vector2::new(x, y));
            assert!((d - want).abs() <= CELL_MM * 0.75, "({x}, {y}): {d} mm, want {want}");
        }
        f.add(Vector2::new(f64::NAN, 0.0));
        f.add(Vector2::new(1.0e9, 0.0));
        assert_eq!(f.points(), 102);
        assert_eq!(f.distance_mm(Vector2::new(f64::INFINITY, 0.0)), FAR_MM);
        f.clear();
        assert_eq!(f.distance_mm(Vector2::new(500.0, 1000.0)), FAR_MM);
    }
}
