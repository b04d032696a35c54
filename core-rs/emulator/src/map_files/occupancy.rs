//! The occupancy grid between our maps and map_server's files: cells top row first (the image's
//! order), each free, occupied or unknown; map_server's trinary reading of an image's shades; the
//! robot's exploration map as a grid.

use emss_engine::maps::exploration::{Cell, ExplorationMap};

use super::meta::MapMeta;

/// One cell as map_server's trinary mode has it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Occupancy {
    Free,
    Occupied,
    Unknown,
}

/// The PGM/PNG shades map_saver writes for each state.
pub const FREE_SHADE: u8 = 254;
pub const OCCUPIED_SHADE: u8 = 0;
pub const UNKNOWN_SHADE: u8 = 205;

impl Occupancy {
    pub fn shade(self) -> u8 {
        match self {
            Occupancy::Free => FREE_SHADE,
            Occupancy::Occupied => OCCUPIED_SHADE,
            Occupancy::Unknown => UNKNOWN_SHADE,
        }
    }

    /// map_server's trinary rule for a pixel of brightness `shade` (0 black … 1 white) and opacity
    /// `alpha` (1 = opaque): occ = 1 − shade (shade if `negate`); occupied if occ > occupied_thresh,
    /// free if occ < free_thresh, else unknown (in scale mode map_server keeps a probability there,
    /// which a binary floor plan cannot hold: unknown too).
    pub fn from_shade(shade: f64, meta: &MapMeta) -> Occupancy {
        let occ = if meta.negate { shade } else { 1.0 - shade };
        if occ > meta.occupied_thresh {
            Occupancy::Occupied
        } else if occ < meta.free_thresh {
            Occupancy::Free
        } else {
            Occupancy::Unknown
        }
    }
}

/// A grid in image order (row 0 at the top) with map_server's metadata: `resolution_m` per cell and
/// `origin` of the lower-left cell's lower-left corner in the y-up world.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    pub width_px: u32,
    pub height_px: u32,
    pub resolution_m: f64,
    pub origin: [f64; 3],
    pub cells: Vec<Occupancy>,
}

impl OccupancyGrid {
    pub fn get(&self, col: u32, row: u32) -> Occupancy {
        self.cells[(row as usize) * (self.width_px as usize) + col as usize]
    }

    /// The centre of pixel (col, row) (row 0 at the image's top) in map_server's world, metres, as a
    /// map_server-conformant reader places it (origin yaw 0, which is all we write).
    pub fn pixel_center_world_m(&self, col: u32, row: u32) -> (f64, f64) {
        let x = self.origin[0] + (f64::from(col) + 0.5) * self.resolution_m;
        let y = self.origin[1] + (f64::from(self.height_px - 1 - row) + 0.5) * self.resolution_m;
        (x, y)
    }

    /// The robot's exploration map over its known bounds (a 1×1 unknown grid when it knows nothing):
    /// Open and SeenFree free, Obstacle occupied. Our (x_mm, y_mm) is (x / 1000, −y / 1000) m in the
    /// y-up world, so the image's bottom row `r1` has its lower edge at y = −(r1 + 1)·cell.
    pub fn from_exploration(map: &ExplorationMap) -> OccupancyGrid {
        let cell_m = map.cell_mm() / 1000.0;
        let Some((c0, r0, c1, r1)) = map.bounds() else {
            return OccupancyGrid { width_px: 1, height_px: 1, resolution_m: cell_m, origin: [0.0, 0.0, 0.0], cells: vec![Occupancy::Unknown] };
        };
        let (w, h) = ((c1 - c0 + 1) as u32, (r1 - r0 + 1) as u32);
        let mut cells = Vec::with_capacity((w * h) as usize);
        for r in r0..=r1 {
            for c in c0..=c1 {
                cells.push(match map.get(c, r) {
                    Cell::Unknown => Occupancy::Unknown,
                    Cell::Open | Cell::SeenFree => Occupancy::Free,
                    Cell::Obstacle => Occupancy::Occupied,
                });
            }
        }
        let origin = [f64::from(c0) * cell_m, -(f64::from(r1) + 1.0) * cell_m, 0.0];
        OccupancyGrid { width_px: w, height_px: h, resolution_m: cell_m, origin, cells }
    }

    /// The shades map_saver writes, row-major from the top (for a PGM or a greyscale PNG).
    pub fn shades(&self) -> Vec<u8> {
        self.cells.iter().map(|c| c.shade()).collect()
    }

    /// The metadata for this grid stored as `image`.
    pub fn meta(&self, image: &str) -> MapMeta {
        MapMeta::new(image, self.resolution_m, self.origin)
    }

    /// Where a point of map_server's world (m, y up) lies in the image frame we use for floor plans
    /// (mm from the image's top-left corner, y down).
    pub fn world_m_to_image_mm(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let x_mm = (x_m - self.origin[0]) * 1000.0;
        let y_mm = (f64::from(self.height_px) * self.resolution_m - (y_m - self.origin[1])) * 1000.0;
        (x_mm, y_mm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_server_thresholds_are_strict_and_negate_flips() {
        let m = MapMeta::new("x.pgm", 0.05, [0.0; 3]);
        assert_eq!(Occupancy::from_shade(0.0, &m), Occupancy::Occupied);
        assert_eq!(Occupancy::from_shade(254.0 / 255.0, &m), Occupancy::Free);
        // The unknown grey 205 → occ 0.19608: above free_thresh 0.196 by a hair, so unknown.
        assert_eq!(Occupancy::from_shade(205.0 / 255.0, &m), Occupancy::Unknown);
        // Exactly on a threshold is neither (map_server compares with > and <).
        let m2 = MapMeta { occupied_thresh: 0.5, free_thresh: 0.25, ..m.clone() };
        assert_eq!(Occupancy::from_shade(0.5, &m2), Occupancy::Unknown);
        assert_eq!(Occupancy::from_shade(0.75, &m2), Occupancy::Unknown);
        let neg = MapMeta { negate: true, ..m };
        assert_eq!(Occupancy::from_shade(1.0, &neg), Occupancy::Occupied);
        assert_eq!(Occupancy::from_shade(0.0, &neg), Occupancy::Free);
    }

    #[test]
    fn exploration_map_origin_is_the_lower_left_corner_in_the_y_up_world() {
        let mut map = ExplorationMap::new(100.0).unwrap();
        // Known cells from col -2 … 3, row -1 … 4; an obstacle at cell (3, 4) = x 300…400, y 400…500 mm (y down).
        map.set(-2, -1, Cell::Open);
        map.set(3, 4, Cell::Obstacle);
        let g = OccupancyGrid::from_exploration(&map);
        assert_eq!((g.width_px, g.height_px), (6, 6));
        assert_eq!(g.origin, [-0.2, -0.5, 0.0]);
        // The obstacle is the image's bottom-right pixel; its centre (350, 450) mm is (0.35, −0.45) m.
        assert_eq!(g.get(5, 5), Occupancy::Occupied);
        let (x, y) = g.pixel_center_world_m(5, 5);
        assert!((x - 0.35).abs() < 1e-12 && (y + 0.45).abs() < 1e-12, "{x} {y}");
        assert_eq!(g.get(0, 0), Occupancy::Free);
        assert_eq!(g.get(1, 0), Occupancy::Unknown);
    }
}
