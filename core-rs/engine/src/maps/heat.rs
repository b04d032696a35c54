//! Heat map (report 5.3.6.1): "heat" registered along the robot's path (Open Area, drawn green) and
//! at collisions and IR obstacles (Collision Area, drawn red), consulted by tasks (Code 5-17 looks for
//! zero collision heat ahead) and drawn by the viewport.
//!
//! Storage is sparse square tiles of `TILE_SIZE_CELLS`² cells, created on first heat, because the
//! odometry frame has no bounds known in advance (the robot may drive to negative coordinates). Each
//! cell holds one byte per channel, 0 = no heat … 255 = full. A spot is painted like a translucent
//! disc: `v ← v + opacity·(255 − v)`, so repeated spots saturate and a cell stays exactly 0 until heat
//! touches it (what Code 5-17's `heat == 0.0` test relies on). Every change bumps a global version and
//! stamps it on the touched tiles, so the viewport asks for "tiles changed since version N" and
//! fetches only those.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use thiserror::Error;

use super::blob::{read_section_header, write_section_header, check_tile, MapBlobError, Reader, Writer, HEAT_TAG};

/// The report's two kinds of heat. IR obstacles go on the collision channel (the report forms the
/// environment's boundary from both), with their own opacity setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HeatChannel {
    OpenArea,
    CollisionArea,
}

impl HeatChannel {
    pub const ALL: [HeatChannel; 2] = [HeatChannel::OpenArea, HeatChannel::CollisionArea];

    fn index(self) -> usize {
        match self {
            HeatChannel::OpenArea => 0,
            HeatChannel::CollisionArea => 1,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            HeatChannel::OpenArea => "open",
            HeatChannel::CollisionArea => "collision",
        }
    }

    pub fn parse(name: &str) -> Result<Self, HeatError> {
        match name.to_ascii_lowercase().as_str() {
            "open" | "openarea" | "open_area" => Ok(HeatChannel::OpenArea),
            "collision" | "collisionarea" | "collision_area" => Ok(HeatChannel::CollisionArea),
            _ => Err(HeatError::UnknownChannel(name.to_string())),
        }
    }
}

pub const TILE_SIZE_CELLS: usize = 64;
const CHANNELS: usize = 2;
const TILE_CELLS: usize = TILE_SIZE_CELLS * TILE_SIZE_CELLS;

pub const MIN_CELL_MM: f64 = 1.0;
pub const MAX_CELL_MM: f64 = 1000.0;
pub const MAX_SPOT_MM: f64 = 5000.0;
/// A spot may cover at most this many cells across, so one call stays well under a millisecond.
pub const MAX_SPOT_CELLS: f64 = 512.0;
/// ±1 km around the origin: far beyond any room, small enough that tile indices stay sane.
pub const MAX_COORD_MM: f64 = 1.0e6;

#[derive(Debug, Error, PartialEq)]
pub enum HeatError {
    #[error("unknown heat channel {0:?}; allowed: \"open\", \"collision\"")]
    UnknownChannel(String),
    #[error("heat opacity {0} is outside 0..=1")]
    Opacity(f64),
    #[error("heat spot size {0} mm is outside (0, {MAX_SPOT_MM}] mm")]
    SpotSize(f64),
    #[error("heat position ({x_mm}, {y_mm}) mm is outside ±{MAX_COORD_MM} mm")]
    Position { x_mm: f64, y_mm: f64 },
    #[error("heat spot of {size_mm} mm spans {cells} cells at {cell_mm} mm per cell; at most {MAX_SPOT_CELLS} across")]
    SpotCells { size_mm: f64, cell_mm: f64, cells: f64 },
    #[error("heat cell size {0} mm is outside [{MIN_CELL_MM}, {MAX_CELL_MM}] mm")]
    CellSize(f64),
}

#[derive(Debug, Clone)]
struct Tile {
    version: u64,
    /// Channel-major: `values[channel * TILE_CELLS + row * TILE_SIZE_CELLS + col]`.
    values: Vec<u8>,
}

/// A changed tile's header, as the viewport sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TileInfo {
    /// Tile column and row: the tile covers x from `tx·tile_mm` to `(tx+1)·tile_mm`, likewise y.
    pub tx: i32,
    pub ty: i32,
    pub version: u64,
}

#[derive(Debug, Clone)]
pub struct HeatMap {
    cell_mm: f64,
    version: u64,
    tiles: super::TileTable<Tile>,
}

impl HeatMap {
    pub fn new(cell_mm: f64) -> Result<Self, HeatError> {
        if !(MIN_CELL_MM..=MAX_CELL_MM).contains(&cell_mm) {
            return Err(HeatError::CellSize(cell_mm));
        }
        Ok(HeatMap {
            cell_mm,
            version: 0,
            tiles: HashMap::default(),
        })
    }

    pub fn cell_mm(&self) -> f64 {
        self.cell_mm
    }

    pub fn tile_size_cells(&self) -> usize {
        TILE_SIZE_CELLS
    }

    pub fn tile_mm(&self) -> f64 {
        self.cell_mm * TILE_SIZE_CELLS as f64
    }

    /// Bumped on every change; 0 means nothing was ever registered.
    pub fn version(&self) -> u64 {
        self.version
    }

    pub fn tile_count(&self) -> usize {
        self.tiles.len()
    }

    pub fn clear(&mut self) {
        self.tiles.clear();
        self.version += 1;
    }

    /// Paints a disc of diameter `size_mm` centred at (x, y) with `opacity` (0..=1) on `channel`:
    /// every cell whose centre is inside the disc, and at least the cell under the centre (so a spot
    /// smaller than a cell still registers).
    pub fn register_heat(
        &mut self,
        channel: HeatChannel,
        x_mm: f64,
        y_mm: f64,
        opacity: f64,
        size_mm: f64,
    ) -> Result<(), HeatError> {
        if !(0.0..=1.0).contains(&opacity) {
            return Err(HeatError::Opacity(opacity));
        }
        if !(size_mm > 0.0 && size_mm <= MAX_SPOT_MM) {
            return Err(HeatError::SpotSize(size_mm));
        }
        check_position(x_mm, y_mm)?;
        let cells = size_mm / self.cell_mm;
        if cells > MAX_SPOT_CELLS {
            return Err(HeatError::SpotCells { size_mm, cell_mm: self.cell_mm, cells });
        }
        if opacity == 0.0 {
            return Ok(());
        }
        let radius_mm = size_mm / 2.0;
        let c = self.cell_mm;
        let col0 = ((x_mm - radius_mm) / c).floor() as i64;
        let col1 = ((x_mm + radius_mm) / c).floor() as i64;
        let row0 = ((y_mm - radius_mm) / c).floor() as i64;
        let row1 = ((y_mm + radius_mm) / c).floor() as i64;
        let centre = ((x_mm / c).floor() as i64, (y_mm / c).floor() as i64);
        self.version += 1;
        let version = self.version;
        let r2 = radius_mm * radius_mm;
        for row in row0..=row1 {
            let cy = (row as f64 + 0.5) * c - y_mm;
            for col in col0..=col1 {
                let cx = (col as f64 + 0.5) * c - x_mm;
                if cx * cx + cy * cy > r2 && (col, row) != centre {
                    continue;
                }
                self.blend(channel, col, row, opacity, version);
            }
        }
        Ok(())
    }

    fn blend(&mut self, channel: HeatChannel, col: i64, row: i64, opacity: f64, version: u64) {
        let n = TILE_SIZE_CELLS as i64;
        let key = (col.div_euclid(n) as i32, row.div_euclid(n) as i32);
        let idx = channel.index() * TILE_CELLS
            + row.rem_euclid(n) as usize * TILE_SIZE_CELLS
            + col.rem_euclid(n) as usize;
        let tile = self.tiles.entry(key).or_insert_with(|| Tile {
            version,
            values: vec![0; CHANNELS * TILE_CELLS],
        });
        let v = tile.values[idx];
        if v == 255 {
            return;
        }
        // Round, but always move at least one step so faint repeated heat still accumulates.
        let add = (opacity * f64::from(255 - v)).round().max(1.0) as u16;
        tile.values[idx] = (u16::from(v) + add).min(255) as u8;
        tile.version = version;
    }

    /// Heat of `channel` at a point, 0..=1. Outside any painted tile, and for invalid positions, 0.
    pub fn channel_value(&self, channel: HeatChannel, x_mm: f64, y_mm: f64) -> f64 {
        if check_position(x_mm, y_mm).is_err() {
            return 0.0;
        }
        let col = (x_mm / self.cell_mm).floor() as i64;
        let row = (y_mm / self.cell_mm).floor() as i64;
        f64::from(self.cell(channel, col, row)) / 255.0
    }

    fn cell(&self, channel: HeatChannel, col: i64, row: i64) -> u8 {
        let n = TILE_SIZE_CELLS as i64;
        let key = (col.div_euclid(n) as i32, row.div_euclid(n) as i32);
        match self.tiles.get(&key) {
            Some(t) => {
                t.values[channel.index() * TILE_CELLS
                    + row.rem_euclid(n) as usize * TILE_SIZE_CELLS
                    + col.rem_euclid(n) as usize]
            }
            None => 0,
        }
    }

    /// Tiles whose version is greater than `version`, sorted by (ty, tx). Pass the map's `version()`
    /// from the previous call to get only what changed since.
    pub fn tiles_since(&self, version: u64) -> Vec<TileInfo> {
        let mut out: Vec<TileInfo> = self
            .tiles
            .iter()
            .filter(|(_, t)| t.version > version)
            .map(|(&(tx, ty), t)| TileInfo {
                tx,
                ty,
                version: t.version,
            })
            .collect();
        out.sort_by_key(|t| (t.ty, t.tx));
        out
    }

    /// One channel of one tile, row-major, `TILE_SIZE_CELLS`² bytes; `None` if the tile has no heat.
    pub fn tile_values(&self, tx: i32, ty: i32, channel: HeatChannel) -> Option<&[u8]> {
        self.tiles.get(&(tx, ty)).map(|t| {
            let start = channel.index() * TILE_CELLS;
            &t.values[start..start + TILE_CELLS]
        })
    }

    /// A tile as RGBA pixels (one per cell, row-major) for `putImageData`: open heat in `open_rgb`,
    /// collision heat in `collision_rgb` over it, each with alpha = heat. `None` if the tile is empty.
    pub fn tile_rgba(
        &self,
        tx: i32,
        ty: i32,
        open_rgb: [u8; 3],
        collision_rgb: [u8; 3],
    ) -> Option<Vec<u8>> {
        let t = self.tiles.get(&(tx, ty))?;
        let mut out = vec![0u8; TILE_CELLS * 4];
        for i in 0..TILE_CELLS {
            let open = f64::from(t.values[i]) / 255.0;
            let hit = f64::from(t.values[TILE_CELLS + i]) / 255.0;
            // Source-over of collision on open, both on a transparent background.
            let alpha = hit + open * (1.0 - hit);
            if alpha <= 0.0 {
                continue;
            }
            for k in 0..3 {
                let c = (f64::from(collision_rgb[k]) * hit
                    + f64::from(open_rgb[k]) * open * (1.0 - hit))
                    / alpha;
                out[i * 4 + k] = c.round().clamp(0.0, 255.0) as u8;
            }
            out[i * 4 + 3] = (alpha * 255.0).round() as u8;
        }
        Some(out)
    }
}

impl HeatMap {
    /// Appends this map's section of the map blob (`maps::blob`): cell size, version, every tile with
    /// its version and both channels' raw bytes, tiles sorted by (ty, tx).
    pub fn write_blob(&self, out: &mut Vec<u8>) {
        let infos = self.tiles_since(0);
        let mut w = Writer(out);
        write_section_header(&mut w, HEAT_TAG, self.cell_mm, self.version, CHANNELS as u16, TILE_SIZE_CELLS as u16, infos.len());
        for t in infos {
            w.i32(t.tx);
            w.i32(t.ty);
            w.u64(t.version);
            w.bytes(&self.tiles[&(t.tx, t.ty)].values);
        }
    }

    /// Reads a section written by `write_blob`, validating every field; the map as it was exported.
    pub fn read_blob(r: &mut Reader, index: usize) -> Result<HeatMap, MapBlobError> {
        r.set_map("heat");
        let h = read_section_header(r, index, HEAT_TAG, CHANNELS as u16, TILE_SIZE_CELLS as u16)?;
        let mut map = HeatMap::new(h.cell_mm).map_err(|e| MapBlobError::CellSize {
            map: "heat",
            cell_mm: h.cell_mm,
            reason: e.to_string(),
        })?;
        map.version = h.version;
        // Tiles reach ±MAX_COORD_MM (plus a spot's radius), one more for the floor at the border.
        let max_tile = ((MAX_COORD_MM + MAX_SPOT_MM) / map.tile_mm()).ceil() as i64 + 1;
        let mut prev = None;
        for i in 0..h.tiles {
            let tx = r.i32("tile column")?;
            let ty = r.i32("tile row")?;
            let version = r.u64("tile version")?;
            check_tile("heat", i, (tx, ty), (ty, tx), prev, max_tile, version, h.version)?;
            prev = Some((ty, tx));
            let values = r.take(CHANNELS * TILE_CELLS, format!("tile ({tx}, {ty}) cells"))?.to_vec();
            map.tiles.insert((tx, ty), Tile { version, values });
        }
        Ok(map)
    }
}

fn check_position(x_mm: f64, y_mm: f64) -> Result<(), HeatError> {
    if x_mm.is_finite()
        && y_mm.is_finite()
        && x_mm.abs() <= MAX_COORD_MM
        && y_mm.abs() <= MAX_COORD_MM
    {
        Ok(())
    } else {
        Err(HeatError::Position { x_mm, y_mm })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn untouched_map_is_cold_everywhere() {
        let m = HeatMap::new(10.0).unwrap();
        assert_eq!(
            m.channel_value(HeatChannel::CollisionArea, 123.0, -456.0),
            0.0
        );
        assert!(m.tiles_since(0).is_empty());
    }

    #[test]
    fn spot_covers_its_disc_and_nothing_beyond() {
        let mut m = HeatMap::new(10.0).unwrap();
        m.register_heat(HeatChannel::OpenArea, 500.0, 500.0, 1.0, 100.0)
            .unwrap();
        // Inside the 50 mm radius: full heat; just outside: none; other channel untouched.
        assert_eq!(m.channel_value(HeatChannel::OpenArea, 500.0, 500.0), 1.0);
        assert_eq!(m.channel_value(HeatChannel::OpenArea, 544.0, 500.0), 1.0);
        assert_eq!(m.channel_value(HeatChannel::OpenArea, 560.0, 500.0), 0.0);
        assert_eq!(m.channel_value(HeatChannel::OpenArea, 540.0, 540.0), 0.0); // 56 mm away diagonally
        assert_eq!(
            m.channel_value(HeatChannel::CollisionArea, 500.0, 500.0),
            0.0
        );
        // Area: about π·50² / 10² ≈ 78.5 cells.
        let cells = (0..100)
            .flat_map(|r| (0..100).map(move |c| (c, r)))
            .filter(|&(c, r)| {
                m.channel_value(
                    HeatChannel::OpenArea,
                    c as f64 * 10.0 + 5.0,
                    r as f64 * 10.0 + 5.0,
                ) > 0.0
            })
            .count();
        assert!((70..=90).contains(&cells), "cells {cells}");
    }

    #[test]
    fn opacity_blends_toward_full() {
        let mut m = HeatMap::new(10.0).unwrap();
        m.register_heat(HeatChannel::CollisionArea, 5.0, 5.0, 0.5, 10.0)
            .unwrap();
        let once = m.channel_value(HeatChannel::CollisionArea, 5.0, 5.0);
        assert!((once - 128.0 / 255.0).abs() < 1e-12, "{once}");
        m.register_heat(HeatChannel::CollisionArea, 5.0, 5.0, 0.5, 10.0)
            .unwrap();
        let twice = m.channel_value(HeatChannel::CollisionArea, 5.0, 5.0);
        assert!((twice - 192.0 / 255.0).abs() < 1e-12, "{twice}"); // 128 + round(0.5·127)
        for _ in 0..400 {
            m.register_heat(HeatChannel::CollisionArea, 5.0, 5.0, 0.01, 10.0)
                .unwrap();
        }
        assert_eq!(m.channel_value(HeatChannel::CollisionArea, 5.0, 5.0), 1.0);
    }

    #[test]
    fn negative_coordinates_and_tile_borders_work() {
        let mut m = HeatMap::new(10.0).unwrap();
        // Straddles tile (−1, −1), (0, −1), (−1, 0) and (0, 0).
        m.register_heat(HeatChannel::OpenArea, 0.0, 0.0, 1.0, 40.0)
            .unwrap();
        assert_eq!(m.channel_value(HeatChannel::OpenArea, -5.0, -5.0), 1.0);
        assert_eq!(m.channel_value(HeatChannel::OpenArea, 5.0, 5.0), 1.0);
        let tiles: Vec<(i32, i32)> = m.tiles_since(0).iter().map(|t| (t.tx, t.ty)).collect();
        assert_eq!(tiles, vec![(-1, -1), (0, -1), (-1, 0), (0, 0)]);
    }

    #[test]
    fn only_changed_tiles_are_reported() {
        let mut m = HeatMap::new(10.0).unwrap();
        m.register_heat(HeatChannel::OpenArea, 100.0, 100.0, 0.5, 20.0)
            .unwrap();
        m.register_heat(HeatChannel::OpenArea, 2000.0, 100.0, 0.5, 20.0)
            .unwrap();
        let seen = m.version();
        assert_eq!(m.tiles_since(0).len(), 2);
        assert!(m.tiles_since(seen).is_empty());
        m.register_heat(HeatChannel::CollisionArea, 2000.0, 100.0, 0.5, 20.0)
            .unwrap();
        let changed = m.tiles_since(seen);
        assert_eq!(changed.len(), 1);
        assert_eq!((changed[0].tx, changed[0].ty), (3, 0)); // 2000 mm / 640 mm per tile
        assert_eq!(changed[0].version, m.version());
    }

    #[test]
    fn tile_rgba_colours_and_alpha() {
        let mut m = HeatMap::new(10.0).unwrap();
        m.register_heat(HeatChannel::OpenArea, 5.0, 5.0, 1.0, 5.0)
            .unwrap();
        m.register_heat(HeatChannel::CollisionArea, 15.0, 5.0, 1.0, 5.0)
            .unwrap();
        let px = m.tile_rgba(0, 0, [0, 200, 0], [220, 0, 0]).unwrap();
        assert_eq!(&px[0..4], &[0, 200, 0, 255]);
        assert_eq!(&px[4..8], &[220, 0, 0, 255]);
        assert_eq!(&px[8..12], &[0, 0, 0, 0]);
        assert!(m.tile_rgba(5, 5, [0; 3], [0; 3]).is_none());
        assert_eq!(
            m.tile_values(0, 0, HeatChannel::CollisionArea).unwrap()[1],
            255
        );
    }

    #[test]
    fn bad_input_is_an_error_naming_the_value() {
        let mut m = HeatMap::new(10.0).unwrap();
        let e = m
            .register_heat(HeatChannel::OpenArea, 0.0, 0.0, 1.5, 10.0)
            .unwrap_err();
        assert!(e.to_string().contains("1.5") && e.to_string().contains("0..=1"));
        assert!(m
            .register_heat(HeatChannel::OpenArea, 0.0, 0.0, 0.5, 0.0)
            .is_err());
        assert!(m
            .register_heat(HeatChannel::OpenArea, f64::NAN, 0.0, 0.5, 10.0)
            .is_err());
        assert!(m
            .register_heat(HeatChannel::OpenArea, 2e6, 0.0, 0.5, 10.0)
            .is_err());
        assert!(HeatMap::new(0.0).is_err());
        let e = HeatMap::new(1.0).unwrap().register_heat(HeatChannel::OpenArea, 0.0, 0.0, 0.5, 4000.0).unwrap_err();
        assert!(e.to_string().contains("4000 mm spans 4000 cells"), "{e}");
        assert!(HeatChannel::parse("lava")
            .unwrap_err()
            .to_string()
            .contains("\"open\""));
        assert_eq!(m.version(), 0);
    }

    proptest! {
        #[test]
        fn heat_is_monotonic_and_bounded(spots in proptest::collection::vec((-500.0f64..500.0, -500.0f64..500.0, 0.0f64..=1.0, 1.0f64..200.0), 1..30),
                                          probe in (-500.0f64..500.0, -500.0f64..500.0)) {
            let mut m = HeatMap::new(7.0).unwrap();
            let mut last = 0.0;
            for (x, y, o, s) in spots {
                m.register_heat(HeatChannel::OpenArea, x, y, o, s).unwrap();
                let v = m.channel_value(HeatChannel::OpenArea, probe.0, probe.1);
                prop_assert!(v >= last && v <= 1.0);
                last = v;
            }
        }
    }
}
