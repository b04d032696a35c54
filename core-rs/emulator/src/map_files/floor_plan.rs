//! A floor plan (the emulator's world) from map_server files: the YAML, the image it names (PGM P5/P2
//! or PNG), read as map_server reads it, then drawn in the emulator's convention (occupied and
//! unknown = opaque black wall, free = transparent).

use std::io::Cursor;

use super::meta::{MapMeta, MapMode};
use super::occupancy::{Occupancy, OccupancyGrid};
use super::{pgm, MapFileError};
use crate::physical::{check_size, png_header_size, MapError, PhysicalMap, MAX_PIXELS};

/// A floor plan ready for `PhysicalMap::from_rgba` and the page's drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorPlan {
    pub width_px: u32,
    pub height_px: u32,
    pub mm_per_px: f64,
    /// Alpha 255 = wall, 0 = floor: the emulator's PNG convention.
    pub rgba: Vec<u8>,
    pub grid: OccupancyGrid,
}

impl FloorPlan {
    pub fn physical_map(&self) -> Result<PhysicalMap, MapError> {
        PhysicalMap::from_rgba(self.width_px, self.height_px, &self.rgba, self.mm_per_px)
    }
}

/// True for a file name the importer takes as the map_server YAML.
pub fn is_yaml_name(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    n.ends_with(".yaml") || n.ends_with(".yml")
}

fn base_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

/// Reads the YAML and finds its image among `files` (name, bytes) by its file name: the YAML's
/// `image` is a path relative to the YAML, and a browser hands over bare names.
pub fn from_files(yaml_text: &str, files: &[(&str, &[u8])]) -> Result<FloorPlan, MapFileError> {
    let meta = MapMeta::parse(yaml_text)?;
    let wanted = base_name(&meta.image);
    let Some((_, bytes)) = files.iter().find(|(n, _)| base_name(n) == wanted) else {
        let given: Vec<String> = files.iter().map(|(n, _)| format!("{n:?}")).collect();
        return Err(MapFileError::ImageMissing { image: meta.image.clone(), given: if given.is_empty() { "none".into() } else { given.join(", ") } });
    };
    from_meta_and_image(&meta, bytes)
}

/// The grid map_server would load from `meta` and the image's bytes, and the floor plan drawn from it.
pub fn from_meta_and_image(meta: &MapMeta, bytes: &[u8]) -> Result<FloorPlan, MapFileError> {
    let (w, h, shades) = if pgm::looks_like_pgm(bytes) {
        let g = pgm::decode(bytes)?;
        let shades = (0..g.height_px).flat_map(|r| (0..g.width_px).map(move |c| (r, c))).map(|(r, c)| g.shade(c, r)).collect::<Vec<_>>();
        (g.width_px, g.height_px, shades)
    } else if bytes.starts_with(&[0x89, b'P', b'N', b'G']) {
        png_shades(bytes, meta.mode)?
    } else {
        return Err(MapFileError::ImageFormat { image: meta.image.clone() });
    };
    let cells: Vec<Occupancy> = shades.iter().map(|&shade| Occupancy::from_shade(shade, meta)).collect();
    let grid = OccupancyGrid { width_px: w, height_px: h, resolution_m: meta.resolution_m, origin: meta.origin, cells };
    let mut rgba = vec![0u8; grid.cells.len() * 4];
    for (i, c) in grid.cells.iter().enumerate() {
        if *c != Occupancy::Free {
            rgba[i * 4 + 3] = 255;
        }
    }
    Ok(FloorPlan { width_px: w, height_px: h, mm_per_px: meta.resolution_m * 1000.0, rgba, grid })
}

/// Each pixel's brightness 0…1 as map_server computes it: the mean of R, G, B, and in trinary mode the
/// opacity averaged in as a fourth channel (nav2's map_io does so "to preserve existing behaviour").
/// In scale mode the opacity only makes a pixel between the thresholds unknown, which it is here anyway.
/// Width, height and each pixel's brightness, row-major from the top-left.
type Shades = (u32, u32, Vec<f64>);

fn png_shades(bytes: &[u8], mode: MapMode) -> Result<Shades, MapFileError> {
    png_header_size(bytes)?;
    let mut decoder = png::Decoder::new_with_limits(Cursor::new(bytes), png::Limits { bytes: (MAX_PIXELS as usize) * 4 + (1 << 20) });
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(|e| MapError::NotPng(e.to_string()))?;
    let (w, h) = (reader.info().width, reader.info().height);
    check_size(w, h)?;
    let size = reader.output_buffer_size().ok_or_else(|| MapError::NotPng("image too large to decode".into()))?;
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| MapError::NotPng(e.to_string()))?;
    buf.truncate(info.buffer_size());
    let px = |r: f64, g: f64, b: f64, a: Option<f64>| -> f64 {
        match (a, mode) {
            (Some(a), MapMode::Trinary) => (r + g + b + a) / 4.0 / 255.0,
            _ => (r + g + b) / 3.0 / 255.0,
        }
    };
    let f = f64::from;
    let shades: Vec<f64> = match info.color_type {
        png::ColorType::Grayscale => buf.iter().map(|&g| px(f(g), f(g), f(g), None)).collect(),
        png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).map(|p| px(f(p[0]), f(p[0]), f(p[0]), Some(f(p[1])))).collect(),
        png::ColorType::Rgb => buf.chunks_exact(3).map(|p| px(f(p[0]), f(p[1]), f(p[2]), None)).collect(),
        png::ColorType::Rgba => buf.chunks_exact(4).map(|p| px(f(p[0]), f(p[1]), f(p[2]), Some(f(p[3])))).collect(),
        other => return Err(MapError::NotPng(format!("unexpected colour type {other:?} after expansion")).into()),
    };
    if shades.len() as u64 != u64::from(w) * u64::from(h) {
        return Err(MapError::NotPng("the image data is shorter than its header says".into()).into());
    }
    Ok((w, h, shades))
}
