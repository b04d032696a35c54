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

/// The grid map_server would load from `meta` and the image's bytes (PGM or PNG), and the floor plan.
pub fn from_meta_and_image(meta: &MapMeta, bytes: &[u8]) -> Result<FloorPlan, MapFileError> {
    if pgm::looks_like_pgm(bytes) {
        from_meta_and_pgm(meta, bytes)
    } else if bytes.starts_with(&[0x89, b'P', b'N', b'G']) {
        let (w, h, channels, data) = decode_png8(bytes)?;
        from_meta_and_pixels(meta, w, h, channels, &data)
    } else {
        Err(MapFileError::ImageFormat { image: meta.image.clone() })
    }
}

/// The floor plan from a PGM image (P5 or P2; brightness = sample / maximum value).
pub fn from_meta_and_pgm(meta: &MapMeta, bytes: &[u8]) -> Result<FloorPlan, MapFileError> {
    let g = pgm::decode(bytes)?;
    let shades = (0..g.height_px).flat_map(|r| (0..g.width_px).map(move |c| (r, c))).map(|(r, c)| g.shade(c, r)).collect::<Vec<_>>();
    Ok(from_shades(meta, g.width_px, g.height_px, &shades))
}

/// The same from decoded 8-bit pixels, `channels` a pixel (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA),
/// row-major from the top-left: what the page hands over after decoding a PNG itself. Brightness as
/// map_server computes it: the mean of R, G, B, and in trinary mode the opacity averaged in as a fourth
/// channel (nav2's map_io does so "to preserve existing behaviour"); in scale mode the opacity only
/// makes a pixel between the thresholds unknown, which it is here anyway.
pub fn from_meta_and_pixels(meta: &MapMeta, width_px: u32, height_px: u32, channels: u8, data: &[u8]) -> Result<FloorPlan, MapFileError> {
    check_size(width_px, height_px)?;
    let n = (width_px as usize) * (height_px as usize);
    if !(1..=4).contains(&channels) || data.len() != n * channels as usize {
        return Err(MapError::NotPng(format!(
            "{} bytes of pixels with {channels} channels do not make a {width_px}×{height_px} image (1–4 channels of 8 bits)",
            data.len()
        ))
        .into());
    }
    let f = f64::from;
    let trinary = meta.mode == MapMode::Trinary;
    let mean = |r: u8, g: u8, b: u8, a: Option<u8>| -> f64 {
        match a {
            Some(a) if trinary => (f(r) + f(g) + f(b) + f(a)) / 4.0 / 255.0,
            _ => (f(r) + f(g) + f(b)) / 3.0 / 255.0,
        }
    };
    let shades: Vec<f64> = match channels {
        1 => data.iter().map(|&g| mean(g, g, g, None)).collect(),
        2 => data.chunks_exact(2).map(|p| mean(p[0], p[0], p[0], Some(p[1]))).collect(),
        3 => data.chunks_exact(3).map(|p| mean(p[0], p[1], p[2], None)).collect(),
        _ => data.chunks_exact(4).map(|p| mean(p[0], p[1], p[2], Some(p[3]))).collect(),
    };
    Ok(from_shades(meta, width_px, height_px, &shades))
}

fn from_shades(meta: &MapMeta, w: u32, h: u32, shades: &[f64]) -> FloorPlan {
    let cells: Vec<Occupancy> = shades.iter().map(|&shade| Occupancy::from_shade(shade, meta)).collect();
    let grid = OccupancyGrid { width_px: w, height_px: h, resolution_m: meta.resolution_m, origin: meta.origin, cells };
    let mut rgba = vec![0u8; grid.cells.len() * 4];
    for (i, c) in grid.cells.iter().enumerate() {
        if *c != Occupancy::Free {
            rgba[i * 4 + 3] = 255;
        }
    }
    FloorPlan { width_px: w, height_px: h, mm_per_px: meta.resolution_m * 1000.0, rgba, grid }
}

/// A PNG as 8-bit pixels: (width, height, channels, bytes); palettes and low bit depths expanded,
/// 16-bit samples cut to 8, the size checked against the map-limits table before decoding.
fn decode_png8(bytes: &[u8]) -> Result<(u32, u32, u8, Vec<u8>), MapFileError> {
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
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => return Err(MapError::NotPng(format!("unexpected colour type {other:?} after expansion")).into()),
    };
    if buf.len() != (w as usize) * (h as usize) * channels {
        return Err(MapError::NotPng("the image data is shorter than its header says".into()).into());
    }
    Ok((w, h, channels as u8, buf))
}
