//! The robot's maps as files: the exploration map as map_server PGM + YAML or a greyscale PNG of the
//! same shades, the heat map as an RGBA PNG.

use std::io::Cursor;

use emss_engine::maps::exploration::ExplorationMap;
use emss_engine::maps::heat::{HeatMap, TILE_SIZE_CELLS};

use super::occupancy::OccupancyGrid;
use super::{pgm, MapFileError};
use crate::physical::{check_size, encode_png_rgba, MapError};

/// The robot map as a PGM and the YAML naming it `image_name`.
pub fn robot_map_pgm_yaml(map: &ExplorationMap, image_name: &str) -> (Vec<u8>, String) {
    let g = OccupancyGrid::from_exploration(map);
    (pgm::encode_p5(g.width_px, g.height_px, &g.shades()), g.meta(image_name).to_yaml())
}

/// The robot map as an 8-bit greyscale PNG of map_saver's shades (a YAML may name it as its image).
pub fn robot_map_png(map: &ExplorationMap) -> Result<Vec<u8>, MapFileError> {
    let g = OccupancyGrid::from_exploration(map);
    check_size(g.width_px, g.height_px)?;
    encode_png_grey(g.width_px, g.height_px, &g.shades())
}

/// The YAML for the robot map stored as `image_name` (e.g. beside `robot_map_png`'s file).
pub fn robot_map_yaml(map: &ExplorationMap, image_name: &str) -> String {
    OccupancyGrid::from_exploration(map).meta(image_name).to_yaml()
}

pub fn encode_png_grey(width_px: u32, height_px: u32, shades: &[u8]) -> Result<Vec<u8>, MapFileError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(Cursor::new(&mut out), width_px, height_px);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| MapError::NotPng(e.to_string()))?;
        w.write_image_data(shades).map_err(|e| MapError::NotPng(e.to_string()))?;
        w.finish().map_err(|e| MapError::NotPng(e.to_string()))?;
    }
    Ok(out)
}

/// The heat map over its painted tiles as RGBA (open heat in `open_rgb`, collisions over it, alpha =
/// heat), one pixel per cell, top-left = the top-left painted tile: (width, height, rgba, top-left
/// cell (col, row)). A map with nothing painted is one transparent pixel.
pub fn heat_map_rgba(heat: &HeatMap, open_rgb: [u8; 3], collision_rgb: [u8; 3]) -> Result<(u32, u32, Vec<u8>, (i64, i64)), MapFileError> {
    let tiles = heat.tiles_since(0);
    if tiles.is_empty() {
        return Ok((1, 1, vec![0, 0, 0, 0], (0, 0)));
    }
    let (tx0, ty0) = (tiles.iter().map(|t| t.tx).min().unwrap_or(0), tiles.iter().map(|t| t.ty).min().unwrap_or(0));
    let (tx1, ty1) = (tiles.iter().map(|t| t.tx).max().unwrap_or(0), tiles.iter().map(|t| t.ty).max().unwrap_or(0));
    let side = TILE_SIZE_CELLS as i64;
    let (w, h) = ((i64::from(tx1) - i64::from(tx0) + 1) * side, (i64::from(ty1) - i64::from(ty0) + 1) * side);
    check_size(u32::try_from(w).unwrap_or(u32::MAX), u32::try_from(h).unwrap_or(u32::MAX))?;
    let (w, h) = (w as usize, h as usize);
    let mut rgba = vec![0u8; w * h * 4];
    for t in &tiles {
        let Some(px) = heat.tile_rgba(t.tx, t.ty, open_rgb, collision_rgb) else { continue };
        let (ox, oy) = (((i64::from(t.tx) - i64::from(tx0)) * side) as usize, ((i64::from(t.ty) - i64::from(ty0)) * side) as usize);
        for r in 0..TILE_SIZE_CELLS {
            let dst = ((oy + r) * w + ox) * 4;
            rgba[dst..dst + TILE_SIZE_CELLS * 4].copy_from_slice(&px[r * TILE_SIZE_CELLS * 4..(r + 1) * TILE_SIZE_CELLS * 4]);
        }
    }
    Ok((w as u32, h as u32, rgba, (i64::from(tx0) * side, i64::from(ty0) * side)))
}

/// `heat_map_rgba` as a PNG, and its top-left cell.
pub fn heat_map_png(heat: &HeatMap, open_rgb: [u8; 3], collision_rgb: [u8; 3]) -> Result<(Vec<u8>, (i64, i64)), MapFileError> {
    let (w, h, rgba, origin) = heat_map_rgba(heat, open_rgb, collision_rgb)?;
    Ok((encode_png_rgba(w, h, &rgba)?, origin))
}
