//! The physical map (report 5.3.6.3): the emulator's ground truth of where walls are.
//!
//! Drawn as an RGBA image: a pixel whose alpha is 255 is an obstacle, anything less is open floor
//! (the report's rule). Optionally pixels of one chosen RGBA colour are cliffs (drops such as stairs):
//! open floor the cliff sensors see and the wheels fall into. Pixel (col, row) covers
//! [col·s, (col+1)·s) × [row·s, (row+1)·s) mm with s = mm per pixel, x right and y down from the
//! image's top-left. Everything outside the image counts as obstacle, so a robot cannot leave the map.

use std::io::Cursor;

use nalgebra::Vector2;
use thiserror::Error;

use emss_engine::geometry::forward;

/// The limits of a floor-plan PNG, one table read by this crate (here, at compile time) and by the page
/// (`web/src/ui/interface/map-limits.ts` imports the same file), so the two can never disagree.
pub const MAP_LIMITS_JSON: &str = include_str!("../map-limits.json");

/// Largest accepted side, px. Beyond this a map is almost certainly a mistake (at 50 mm/px it is
/// 800 m) and would cost the browser hundreds of MB.
pub const MAX_SIDE_PX: u32 = json_number(MAP_LIMITS_JSON, "max_side_px") as u32;
/// Largest accepted pixel count (4096 × 4096): keeps the decoded RGBA under 64 MiB.
pub const MAX_PIXELS: u64 = json_number(MAP_LIMITS_JSON, "max_pixels") as u64;
/// Accepted scale range, mm per pixel.
pub const MM_PER_PX_RANGE: (f64, f64) = (json_number(MAP_LIMITS_JSON, "mm_per_px_min"), json_number(MAP_LIMITS_JSON, "mm_per_px_max"));
/// Largest accepted PNG file, bytes (checked before anything is read from it).
pub const MAX_FILE_BYTES: u64 = json_number(MAP_LIMITS_JSON, "max_file_bytes") as u64;

/// The non-negative number after `"key":` in a flat JSON object, at compile time (a missing key or a
/// malformed number fails the build). Only what `map-limits.json` needs: digits with an optional fraction.
const fn json_number(json: &str, key: &str) -> f64 {
    let (j, k) = (json.as_bytes(), key.as_bytes());
    let mut i = 0;
    while i + k.len() + 2 <= j.len() {
        // `"key"` at i?
        let mut m = j[i] == b'"' && j[i + k.len() + 1] == b'"';
        let mut n = 0;
        while m && n < k.len() {
            m = j[i + 1 + n] == k[n];
            n += 1;
        }
        if m {
            let mut p = i + k.len() + 2;
            while p < j.len() && (j[p] == b' ' || j[p] == b':' || j[p] == b'\n' || j[p] == b'\t') {
                p += 1;
            }
            let (mut v, mut scale, mut frac, mut digits) = (0.0, 1.0, false, 0);
            while p < j.len() && (j[p].is_ascii_digit() || (j[p] == b'.' && !frac)) {
                if j[p] == b'.' {
                    frac = true;
                } else if frac {
                    scale /= 10.0;
                    v += (j[p] - b'0') as f64 * scale;
                    digits += 1;
                } else {
                    v = v * 10.0 + (j[p] - b'0') as f64;
                    digits += 1;
                }
                p += 1;
            }
            assert!(digits > 0, "map-limits.json: a key has no number");
            return v;
        }
        i += 1;
    }
    panic!("map-limits.json: a key the emulator reads is missing")
}

/// The robot's body radius, mm (a 330 mm disc).
pub const ROBOT_RADIUS_MM: f64 = 165.0;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum MapError {
    #[error("not a readable PNG image: {0}")]
    NotPng(String),
    #[error("the PNG has no alpha channel (colour type {0}); the physical map needs alpha: 255 = obstacle, less = open floor")]
    NoAlpha(String),
    #[error("map size {width_px}×{height_px} px is empty; width and height must be at least 1 px")]
    ZeroSize { width_px: u32, height_px: u32 },
    #[error("map size {width_px}×{height_px} px is too large; allowed up to {max_side_px} px a side and {max_pixels} px in all")]
    TooLarge { width_px: u32, height_px: u32, max_side_px: u32, max_pixels: u64 },
    #[error("the PNG header claims {width_px}×{height_px} px; allowed up to {max_side_px} px a side and {max_pixels} px in all (refused before decoding)")]
    HeaderTooLarge { width_px: u32, height_px: u32, max_side_px: u32, max_pixels: u64 },
    #[error("the file is {bytes} bytes; a map PNG may have at most {max_bytes} bytes")]
    FileTooLarge { bytes: u64, max_bytes: u64 },
    #[error("mm per pixel {0} is out of range; allowed {min}…{max}", min = MM_PER_PX_RANGE.0, max = MM_PER_PX_RANGE.1)]
    BadScale(f64),
    #[error("RGBA buffer has {got} bytes; a {width_px}×{height_px} image needs exactly {expected} (4 per pixel)")]
    RgbaLength { width_px: u32, height_px: u32, expected: u64, got: usize },
}

/// What one pixel of the map is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    Free,
    Obstacle,
    /// A drop: open floor for collisions and the range finder, seen by the cliff sensors.
    Cliff,
}

#[derive(Debug, Clone)]
pub struct PhysicalMap {
    width_px: u32,
    height_px: u32,
    mm_per_px: f64,
    cells: Vec<Cell>,
}

pub(crate) fn check_size(width_px: u32, height_px: u32) -> Result<(), MapError> {
    if width_px == 0 || height_px == 0 {
        return Err(MapError::ZeroSize { width_px, height_px });
    }
    if width_px > MAX_SIDE_PX || height_px > MAX_SIDE_PX || u64::from(width_px) * u64::from(height_px) > MAX_PIXELS {
        return Err(MapError::TooLarge { width_px, height_px, max_side_px: MAX_SIDE_PX, max_pixels: MAX_PIXELS });
    }
    Ok(())
}

pub(crate) fn check_scale(mm_per_px: f64) -> Result<(), MapError> {
    if !(mm_per_px.is_finite() && mm_per_px >= MM_PER_PX_RANGE.0 && mm_per_px <= MM_PER_PX_RANGE.1) {
        return Err(MapError::BadScale(mm_per_px));
    }
    Ok(())
}

impl PhysicalMap {
    /// Decode an RGBA (or grey+alpha, or paletted with transparency) PNG.
    pub fn from_png(bytes: &[u8], mm_per_px: f64) -> Result<PhysicalMap, MapError> {
        Self::from_png_with_cliffs(bytes, mm_per_px, None)
    }

    /// As [`from_png`](Self::from_png), with pixels of exactly `cliff_rgba` read as cliffs.
    pub fn from_png_with_cliffs(bytes: &[u8], mm_per_px: f64, cliff_rgba: Option<[u8; 4]>) -> Result<PhysicalMap, MapError> {
        check_scale(mm_per_px)?;
        let (w, h, rgba) = decode_png_rgba(bytes)?;
        Self::from_rgba_with_cliffs(w, h, &rgba, mm_per_px, cliff_rgba)
    }

    /// Build from raw RGBA bytes, row-major from the top-left (what a browser canvas hands over).
    pub fn from_rgba(width_px: u32, height_px: u32, rgba: &[u8], mm_per_px: f64) -> Result<PhysicalMap, MapError> {
        Self::from_rgba_with_cliffs(width_px, height_px, rgba, mm_per_px, None)
    }

    pub fn from_rgba_with_cliffs(
        width_px: u32,
        height_px: u32,
        rgba: &[u8],
        mm_per_px: f64,
        cliff_rgba: Option<[u8; 4]>,
    ) -> Result<PhysicalMap, MapError> {
        check_size(width_px, height_px)?;
        check_scale(mm_per_px)?;
        let expected = u64::from(width_px) * u64::from(height_px) * 4;
        if rgba.len() as u64 != expected {
            return Err(MapError::RgbaLength { width_px, height_px, expected, got: rgba.len() });
        }
        let cells = rgba
            .chunks_exact(4)
            .map(|px| {
                if cliff_rgba.is_some_and(|c| c == [px[0], px[1], px[2], px[3]]) {
                    Cell::Cliff
                } else if px[3] == 255 {
                    Cell::Obstacle
                } else {
                    Cell::Free
                }
            })
            .collect();
        Ok(PhysicalMap { width_px, height_px, mm_per_px, cells })
    }

    pub fn width_px(&self) -> u32 {
        self.width_px
    }
    pub fn height_px(&self) -> u32 {
        self.height_px
    }
    pub fn mm_per_px(&self) -> f64 {
        self.mm_per_px
    }
    pub fn width_mm(&self) -> f64 {
        f64::from(self.width_px) * self.mm_per_px
    }
    pub fn height_mm(&self) -> f64 {
        f64::from(self.height_px) * self.mm_per_px
    }

    /// The cell by pixel index; anything outside the image is an obstacle.
    pub fn cell_px(&self, col: i64, row: i64) -> Cell {
        if col < 0 || row < 0 || col >= i64::from(self.width_px) || row >= i64::from(self.height_px) {
            return Cell::Obstacle;
        }
        self.cells[(row as usize) * (self.width_px as usize) + col as usize]
    }

    /// The cell under a point in mm (NaN counts as outside).
    pub fn cell_at(&self, x_mm: f64, y_mm: f64) -> Cell {
        if !(x_mm.is_finite() && y_mm.is_finite()) {
            return Cell::Obstacle;
        }
        self.cell_px((x_mm / self.mm_per_px).floor() as i64, (y_mm / self.mm_per_px).floor() as i64)
    }

    /// Open floor (cliffs included: they are floor that drops away, not walls).
    pub fn is_free(&self, x_mm: f64, y_mm: f64) -> bool {
        self.cell_at(x_mm, y_mm) != Cell::Obstacle
    }

    pub fn is_cliff(&self, x_mm: f64, y_mm: f64) -> bool {
        self.cell_at(x_mm, y_mm) == Cell::Cliff
    }

    /// Pixel index range whose cells can lie within `radius_mm` of (x, y), one ring beyond the image
    /// included so the outside counts as a wall.
    fn cell_span(&self, x_mm: f64, y_mm: f64, radius_mm: f64) -> (i64, i64, i64, i64) {
        let s = self.mm_per_px;
        // Low end: ceil − 1 so a cell whose far edge lies exactly on the disc's edge is included
        // (contact_points is inclusive).
        let lo = |v: f64, hi: u32| ((v / s).ceil() - 1.0).clamp(-1.0, f64::from(hi)) as i64;
        let up = |v: f64, hi: u32| (v / s).floor().clamp(-1.0, f64::from(hi)) as i64;
        (
            lo(x_mm - radius_mm, self.width_px),
            up(x_mm + radius_mm, self.width_px),
            lo(y_mm - radius_mm, self.height_px),
            up(y_mm + radius_mm, self.height_px),
        )
    }

    /// Nearest point of cell (col, row) to p.
    fn nearest_in_cell(&self, col: i64, row: i64, x_mm: f64, y_mm: f64) -> Vector2<f64> {
        let s = self.mm_per_px;
        let (x0, y0) = (col as f64 * s, row as f64 * s);
        Vector2::new(x_mm.clamp(x0, x0 + s), y_mm.clamp(y0, y0 + s))
    }

    /// Does a disc of `radius_mm` centred at (x, y) overlap an obstacle (or leave the map)? Touching
    /// counts as free, so a robot stopped exactly at a wall is not "inside" it.
    pub fn disc_collides(&self, x_mm: f64, y_mm: f64, radius_mm: f64) -> bool {
        if !(x_mm.is_finite() && y_mm.is_finite() && radius_mm.is_finite()) {
            return true;
        }
        let r2 = radius_mm * radius_mm;
        self.obstacles_near(x_mm, y_mm, radius_mm).any(|(_, d2)| d2 < r2)
    }

    /// Nearest points of every obstacle cell within `radius_mm` of (x, y) (inclusive): where a disc of
    /// that radius touches the walls. Used to decide which bumper switch a contact presses.
    pub fn contact_points(&self, x_mm: f64, y_mm: f64, radius_mm: f64) -> Vec<Vector2<f64>> {
        if !(x_mm.is_finite() && y_mm.is_finite() && radius_mm.is_finite()) {
            return Vec::new();
        }
        let r2 = radius_mm * radius_mm;
        self.obstacles_near(x_mm, y_mm, radius_mm).filter(|&(_, d2)| d2 <= r2).map(|(q, _)| q).collect()
    }

    /// The nearest point of each obstacle cell in the square that holds a disc of `radius_mm` about
    /// (x, y), row by row, with its squared distance from (x, y): the one scan collision and contact
    /// share, so "touching counts as free" is decided in one place (their `<` and `<=`).
    fn obstacles_near(&self, x_mm: f64, y_mm: f64, radius_mm: f64) -> impl Iterator<Item = (Vector2<f64>, f64)> + '_ {
        let (c0, c1, r0, r1) = self.cell_span(x_mm, y_mm, radius_mm);
        (r0..=r1)
            .flat_map(move |row| (c0..=c1).map(move |col| (col, row)))
            .filter(move |&(col, row)| self.cell_px(col, row) == Cell::Obstacle)
            .map(move |(col, row)| {
                let q = self.nearest_in_cell(col, row, x_mm, y_mm);
                (q, (q.x - x_mm).powi(2) + (q.y - y_mm).powi(2))
            })
    }

    /// Distance from (x, y) along `heading_deg` to the first obstacle (the map's edge counts), or
    /// `None` if there is none within `max_mm`. Exact to the pixel grid: it walks the cells the ray
    /// crosses (Amanatides & Woo) and returns the distance at which it enters the first obstacle cell;
    /// 0 if it starts inside one. Cliffs do not stop the ray.
    pub fn ray_cast(&self, x_mm: f64, y_mm: f64, heading_deg: f64, max_mm: f64) -> Option<f64> {
        if !(x_mm.is_finite() && y_mm.is_finite() && heading_deg.is_finite()) || max_mm.is_nan() || max_mm < 0.0 {
            return None;
        }
        let s = self.mm_per_px;
        let d = forward(heading_deg);
        let mut col = (x_mm / s).floor() as i64;
        let mut row = (y_mm / s).floor() as i64;
        if self.cell_px(col, row) == Cell::Obstacle {
            return Some(0.0);
        }
        let step_c: i64 = if d.x > 0.0 { 1 } else { -1 };
        let step_r: i64 = if d.y > 0.0 { 1 } else { -1 };
        // Ray parameter t (mm along the ray) at which it crosses the next vertical / horizontal line.
        let next_boundary = |p: f64, cell: i64, step: i64| if step > 0 { (cell + 1) as f64 * s - p } else { p - cell as f64 * s };
        let (mut t_c, dt_c) = if d.x.abs() < 1e-15 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (next_boundary(x_mm, col, step_c) / d.x.abs(), s / d.x.abs())
        };
        let (mut t_r, dt_r) = if d.y.abs() < 1e-15 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (next_boundary(y_mm, row, step_r) / d.y.abs(), s / d.y.abs())
        };
        loop {
            let t = if t_c < t_r {
                col += step_c;
                let t = t_c;
                t_c += dt_c;
                t
            } else {
                row += step_r;
                let t = t_r;
                t_r += dt_r;
                t
            };
            if t > max_mm {
                return None;
            }
            // The loop ends: the outside is an obstacle and every step moves one cell towards it.
            if self.cell_px(col, row) == Cell::Obstacle {
                return Some(t);
            }
        }
    }

    /// The bundled test room, generated so no binary file is needed: 4 m × 3 m at 20 mm/px with 40 mm
    /// walls all round and a 400 mm × 400 mm box whose sides are x 2800…3200, y 800…1200 mm.
    pub fn test_room() -> PhysicalMap {
        let (w, h, rgba) = test_room_rgba();
        // A fixed, valid size and scale: this cannot fail, and the test below proves it.
        Self::from_rgba(w, h, &rgba, TEST_ROOM_MM_PER_PX).unwrap_or_else(|_| PhysicalMap {
            width_px: 1,
            height_px: 1,
            mm_per_px: 1.0,
            cells: vec![Cell::Obstacle],
        })
    }
}

/// Scale of [`PhysicalMap::test_room`].
pub const TEST_ROOM_MM_PER_PX: f64 = 20.0;
/// Inner faces of the test room's walls, mm.
pub const TEST_ROOM_INNER_MM: (f64, f64, f64, f64) = (40.0, 40.0, 3960.0, 2960.0);
/// The test room's box: x0, y0, x1, y1 in mm.
pub const TEST_ROOM_BOX_MM: (f64, f64, f64, f64) = (2800.0, 800.0, 3200.0, 1200.0);

/// RGBA pixels of the test room: (width_px, height_px, bytes). Obstacles opaque black, floor clear.
pub fn test_room_rgba() -> (u32, u32, Vec<u8>) {
    let (w, h) = (200u32, 150u32);
    let s = TEST_ROOM_MM_PER_PX;
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    for row in 0..h {
        for col in 0..w {
            let (cx, cy) = ((f64::from(col) + 0.5) * s, (f64::from(row) + 0.5) * s);
            let (ix0, iy0, ix1, iy1) = TEST_ROOM_INNER_MM;
            let (bx0, by0, bx1, by1) = TEST_ROOM_BOX_MM;
            let wall = cx < ix0 || cy < iy0 || cx > ix1 || cy > iy1;
            let in_box = cx > bx0 && cx < bx1 && cy > by0 && cy < by1;
            if wall || in_box {
                let i = ((row * w + col) * 4) as usize;
                rgba[i + 3] = 255;
            }
        }
    }
    (w, h, rgba)
}

/// The test room with more obstacles: each `[x0, x1) × [y0, y1)` in mm (pixel centres inside are
/// walls), for tests that need a post or a leg where the room has none.
pub fn test_room_with_boxes(boxes_mm: &[(f64, f64, f64, f64)]) -> Result<PhysicalMap, MapError> {
    let (w, h, mut rgba) = test_room_rgba();
    let s = TEST_ROOM_MM_PER_PX;
    for row in 0..h {
        for col in 0..w {
            let (x, y) = ((f64::from(col) + 0.5) * s, (f64::from(row) + 0.5) * s);
            if boxes_mm.iter().any(|&(x0, y0, x1, y1)| (x0..x1).contains(&x) && (y0..y1).contains(&y)) {
                rgba[((row * w + col) * 4 + 3) as usize] = 255;
            }
        }
    }
    PhysicalMap::from_rgba(w, h, &rgba, s)
}

/// The test room as PNG bytes (for the `emss-sim` end-to-end tests and for drawing it elsewhere).
pub fn test_room_png() -> Result<Vec<u8>, MapError> {
    let (w, h, rgba) = test_room_rgba();
    encode_png_rgba(w, h, &rgba)
}

/// Encode RGBA bytes as an 8-bit RGBA PNG.
pub fn encode_png_rgba(width_px: u32, height_px: u32, rgba: &[u8]) -> Result<Vec<u8>, MapError> {
    check_size(width_px, height_px)?;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width_px, height_px);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| MapError::NotPng(e.to_string()))?;
        writer.write_image_data(rgba).map_err(|e| MapError::NotPng(e.to_string()))?;
        writer.finish().map_err(|e| MapError::NotPng(e.to_string()))?;
    }
    Ok(out)
}

/// Decode any PNG with an alpha channel (or tRNS transparency) to 8-bit RGBA.
/// Width and height from a PNG's first 24 bytes (signature, then the IHDR chunk, which must come
/// first), checked against the limits, before any decoding. `png::Decoder::read_info` needs the chunks
/// up to the first image data, so the size is read from the fixed header first: a file that claims
/// 100000×100000 px is refused from 24 bytes, whatever follows.
pub fn png_header_size(bytes: &[u8]) -> Result<(u32, u32), MapError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(MapError::FileTooLarge { bytes: bytes.len() as u64, max_bytes: MAX_FILE_BYTES });
    }
    const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    if bytes.len() < 24 || bytes[..8] != SIGNATURE {
        return Err(MapError::NotPng("the file does not start with the PNG signature".into()));
    }
    if bytes[8..12] != [0, 0, 0, 13] || &bytes[12..16] != b"IHDR" {
        return Err(MapError::NotPng("the PNG's first chunk is not a 13-byte IHDR header".into()));
    }
    let be = |o: usize| u32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let (width_px, height_px) = (be(16), be(20));
    if width_px == 0 || height_px == 0 {
        return Err(MapError::ZeroSize { width_px, height_px });
    }
    if width_px > MAX_SIDE_PX || height_px > MAX_SIDE_PX || u64::from(width_px) * u64::from(height_px) > MAX_PIXELS {
        return Err(MapError::HeaderTooLarge { width_px, height_px, max_side_px: MAX_SIDE_PX, max_pixels: MAX_PIXELS });
    }
    Ok((width_px, height_px))
}

fn decode_png_rgba(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), MapError> {
    png_header_size(bytes)?;
    let mut decoder = png::Decoder::new_with_limits(Cursor::new(bytes), png::Limits { bytes: (MAX_PIXELS as usize) * 4 + (1 << 20) });
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16 | png::Transformations::ALPHA);
    let mut reader = decoder.read_info().map_err(|e| MapError::NotPng(e.to_string()))?;
    let (w, h) = (reader.info().width, reader.info().height);
    check_size(w, h)?;
    let source = reader.info().color_type;
    let has_trns = reader.info().trns.is_some();
    if !matches!(source, png::ColorType::Rgba | png::ColorType::GrayscaleAlpha) && !has_trns {
        return Err(MapError::NoAlpha(format!("{source:?}")));
    }
    let (color, _) = reader.output_color_type();
    if !matches!(color, png::ColorType::Rgba | png::ColorType::GrayscaleAlpha) {
        return Err(MapError::NoAlpha(format!("{color:?}")));
    }
    let size = reader.output_buffer_size().ok_or_else(|| MapError::NotPng("image too large to decode".into()))?;
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| MapError::NotPng(e.to_string()))?;
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).flat_map(|ga| [ga[0], ga[0], ga[0], ga[1]]).collect(),
        other => return Err(MapError::NoAlpha(format!("{other:?}"))),
    };
    Ok((w, h, rgba))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    fn room() -> PhysicalMap {
        PhysicalMap::test_room()
    }

    #[test]
    fn test_room_is_what_it_says() {
        let m = room();
        assert_eq!((m.width_px(), m.height_px()), (200, 150));
        assert_eq!((m.width_mm(), m.height_mm()), (4000.0, 3000.0));
        assert!(!m.is_free(20.0, 1500.0), "west wall");
        assert!(m.is_free(41.0, 1500.0));
        assert!(!m.is_free(3000.0, 1000.0), "the box");
        assert!(m.is_free(2790.0, 1000.0));
        assert!(!m.is_free(-1.0, 10.0) && !m.is_free(4000.0, 10.0), "outside the image is a wall");
        assert!(!m.is_free(f64::NAN, 10.0));
    }

    #[test]
    fn png_round_trip_and_alpha_rule() {
        // Alpha 254 is floor, 255 obstacle, whatever the colour (report 5.3.6.3).
        let rgba = [10, 20, 30, 255, 255, 255, 255, 254, 0, 0, 0, 0, 255, 0, 0, 255];
        let png = encode_png_rgba(2, 2, &rgba).unwrap();
        let m = PhysicalMap::from_png(&png, 10.0).unwrap();
        assert_eq!(m.cell_px(0, 0), Cell::Obstacle);
        assert_eq!(m.cell_px(1, 0), Cell::Free);
        assert_eq!(m.cell_px(0, 1), Cell::Free);
        assert_eq!(m.cell_px(1, 1), Cell::Obstacle);
        let m = PhysicalMap::from_png_with_cliffs(&png, 10.0, Some([255, 0, 0, 255])).unwrap();
        assert_eq!(m.cell_px(1, 1), Cell::Cliff);
        assert!(m.is_free(15.0, 15.0) && m.is_cliff(15.0, 15.0));
        // The generated room survives PNG encoding.
        let m2 = PhysicalMap::from_png(&test_room_png().unwrap(), TEST_ROOM_MM_PER_PX).unwrap();
        assert_eq!(m2.cells, room().cells);
    }

    #[test]
    fn every_bundled_map_loads_with_a_free_start() {
        let index: serde_json::Value = serde_json::from_str(include_str!("../../../public/maps/index.json")).unwrap();
        let files: [(&str, &[u8]); 3] = [
            ("turtlebot3_world.png", include_bytes!("../../../public/maps/turtlebot3_world.png")),
            ("nav2_depot.png", include_bytes!("../../../public/maps/nav2_depot.png")),
            ("aws_small_house.png", include_bytes!("../../../public/maps/aws_small_house.png")),
        ];
        for (file, bytes) in files {
            let entry = index["maps"].as_array().unwrap().iter().find(|m| m["file"] == file).unwrap();
            let m = PhysicalMap::from_png(bytes, entry["mm_per_px"].as_f64().unwrap()).unwrap();
            assert_eq!(u64::from(m.width_px()), entry["width_px"].as_u64().unwrap(), "{file}");
            assert_eq!(u64::from(m.height_px()), entry["height_px"].as_u64().unwrap(), "{file}");
            let (x, y) = (entry["start_x_mm"].as_f64().unwrap(), entry["start_y_mm"].as_f64().unwrap());
            assert!(!m.disc_collides(x, y, ROBOT_RADIUS_MM), "{file}: the robot fits at the start");
        }
    }

    #[test]
    fn bundled_maps_load() {
        let bytes = include_bytes!("../../../public/maps/turtlebot3_world.png");
        let m = PhysicalMap::from_png(bytes, 50.0).unwrap();
        assert_eq!((m.width_px(), m.height_px()), (113, 104));
        // index.json's start point has ≥ 400 mm clearance to obstacle pixel centres, so ≥ 400 − 25·√2
        // to their edges (395.3 mm measured independently).
        assert!(!m.disc_collides(2425.0, 2375.0, 395.0));
        assert!(m.disc_collides(2425.0, 2375.0, 396.0));
    }

    #[test]
    fn clear_errors() {
        let e = PhysicalMap::from_png(b"GIF89a not a png", 20.0).unwrap_err();
        assert!(matches!(e, MapError::NotPng(_)), "{e}");
        let mut png = test_room_png().unwrap();
        png.truncate(png.len() / 2);
        assert!(matches!(PhysicalMap::from_png(&png, 20.0), Err(MapError::NotPng(_))));
        assert!(matches!(PhysicalMap::from_rgba(0, 5, &[], 20.0), Err(MapError::ZeroSize { .. })));
        let e = PhysicalMap::from_rgba(100_000, 2, &[], 20.0).unwrap_err();
        assert!(e.to_string().contains("100000×2") && e.to_string().contains("16384"), "{e}");
        let e = PhysicalMap::from_rgba(2, 2, &[0; 15], 20.0).unwrap_err();
        assert!(e.to_string().contains("15 bytes") && e.to_string().contains("16"), "{e}");
        let e = PhysicalMap::from_rgba(1, 1, &[0; 4], 0.0).unwrap_err();
        assert!(e.to_string().contains("mm per pixel 0"), "{e}");
        assert!(PhysicalMap::from_rgba(1, 1, &[0; 4], f64::NAN).is_err());
        // An RGB PNG without transparency has no alpha: refused, rather than read as all wall.
        let mut rgb_png = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut rgb_png, 1, 1);
            enc.set_color(png::ColorType::Rgb);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&[1, 2, 3]).unwrap();
        }
        assert!(matches!(PhysicalMap::from_png(&rgb_png, 20.0), Err(MapError::NoAlpha(_))));
    }

    #[test]
    fn disc_touching_a_wall_is_free_overlapping_collides() {
        let m = room();
        // West wall's inner face is x = 40.
        assert!(!m.disc_collides(40.0 + ROBOT_RADIUS_MM, 1500.0, ROBOT_RADIUS_MM));
        assert!(m.disc_collides(40.0 + ROBOT_RADIUS_MM - 0.001, 1500.0, ROBOT_RADIUS_MM));
        // The box's corner (2800, 800): a disc diagonally off it.
        let off = ROBOT_RADIUS_MM / 2f64.sqrt();
        assert!(!m.disc_collides(2800.0 - off - 0.01, 800.0 - off - 0.01, ROBOT_RADIUS_MM));
        assert!(m.disc_collides(2800.0 - off + 0.5, 800.0 - off + 0.5, ROBOT_RADIUS_MM));
        let pts = m.contact_points(40.0 + ROBOT_RADIUS_MM, 1500.0, ROBOT_RADIUS_MM);
        assert!(!pts.is_empty() && pts.iter().all(|p| p.x == 40.0));
    }

    #[test]
    fn ray_cast_exact_on_the_grid() {
        let m = room();
        // East from (1000, 1500): the east wall's inner face is 3960 (the box is at y 800…1200).
        assert_abs_diff_eq!(m.ray_cast(1000.0, 1500.0, 0.0, 10_000.0).unwrap(), 2960.0, epsilon = 1e-9);
        // Heading 90° is up the screen: north wall inner face y = 40.
        assert_abs_diff_eq!(m.ray_cast(1000.0, 1500.0, 90.0, 10_000.0).unwrap(), 1460.0, epsilon = 1e-9);
        assert_abs_diff_eq!(m.ray_cast(1000.0, 1500.0, 180.0, 10_000.0).unwrap(), 960.0, epsilon = 1e-9);
        assert_abs_diff_eq!(m.ray_cast(1000.0, 1500.0, -90.0, 10_000.0).unwrap(), 1460.0, epsilon = 1e-9);
        // East at y = 1000 hits the box's west face x = 2800.
        assert_abs_diff_eq!(m.ray_cast(1000.0, 1000.0, 0.0, 10_000.0).unwrap(), 1800.0, epsilon = 1e-9);
        assert_eq!(m.ray_cast(1000.0, 1000.0, 0.0, 1000.0), None, "beyond max range");
        // Diagonal down-right from (100, 100) to the 45° wall contact: the south wall y = 2960 is
        // reached at x = 2960, before the east wall.
        let t = m.ray_cast(100.0, 100.0, -45.0, 10_000.0).unwrap();
        assert_abs_diff_eq!(t, 2860.0 * 2f64.sqrt(), epsilon = 1e-6);
        assert_eq!(m.ray_cast(20.0, 20.0, 0.0, 100.0), Some(0.0), "starting in a wall");
    }

    proptest! {
        /// A ray stops at a free-to-obstacle transition: just before t the floor is free (or t = 0),
        /// just after it is obstacle.
        #[test]
        fn ray_cast_lands_on_an_obstacle(x in 41.0f64..3959.0, y in 41.0f64..2959.0, h in -180.0f64..180.0) {
            let m = room();
            prop_assume!(m.is_free(x, y));
            let t = m.ray_cast(x, y, h, 20_000.0).expect("a closed room always hits");
            let f = forward(h);
            prop_assert!(!m.is_free(x + f.x * (t + 1e-6), y + f.y * (t + 1e-6)));
            prop_assert!(m.is_free(x + f.x * (t - 1e-6), y + f.y * (t - 1e-6)));
        }

        /// disc_collides agrees with brute-force sampling: a sampled obstacle point inside the disc
        /// means a collision, and a collision means sampling a hair larger disc finds one.
        #[test]
        fn disc_matches_sampling(x in 0.0f64..4000.0, y in 0.0f64..3000.0) {
            let m = room();
            let r = ROBOT_RADIUS_MM;
            let sample = |radius: f64| {
                !m.is_free(x, y) || (0..720).any(|i| {
                    let a = (i as f64) * std::f64::consts::PI / 360.0;
                    (1..=40).any(|k| {
                        let rr = radius * (k as f64) / 40.0;
                        !m.is_free(x + rr * a.cos(), y + rr * a.sin())
                    })
                })
            };
            if sample(r - 0.01) {
                prop_assert!(m.disc_collides(x, y, r));
            }
            if m.disc_collides(x, y, r) {
                prop_assert!(sample(r + 1.0));
            }
        }

        #[test]
        fn from_rgba_never_panics(w in 0u32..8, h in 0u32..8, bytes in proptest::collection::vec(any::<u8>(), 0..300), s in -5.0f64..50.0) {
            let _ = PhysicalMap::from_rgba(w, h, &bytes, s);
            let _ = PhysicalMap::from_png(&bytes, s);
        }
    }

    /// A valid PNG's first 24 bytes with its IHDR claiming `w`×`h` (no image data follows).
    fn header_claiming(w: u32, h: u32) -> Vec<u8> {
        let mut b = test_room_png().unwrap()[..33].to_vec();
        b[16..20].copy_from_slice(&w.to_be_bytes());
        b[20..24].copy_from_slice(&h.to_be_bytes());
        b
    }

    #[test]
    fn the_limits_come_from_the_shared_json_table() {
        assert_eq!(MAX_SIDE_PX, 16_384);
        assert_eq!(MAX_PIXELS, 16 * 1024 * 1024);
        assert_eq!(MM_PER_PX_RANGE, (0.1, 1000.0));
        assert_eq!(MAX_FILE_BYTES, 32 * 1024 * 1024);
        for key in ["\"max_side_px\"", "\"max_pixels\"", "\"mm_per_px_min\"", "\"mm_per_px_max\"", "\"max_file_bytes\""] {
            assert!(MAP_LIMITS_JSON.contains(key), "{key}");
        }
    }

    #[test]
    fn the_header_gives_the_size_of_a_real_png_before_decoding() {
        let png = test_room_png().unwrap();
        assert_eq!(png_header_size(&png).unwrap(), (200, 150));
        assert_eq!(png_header_size(&png[..24]).unwrap(), (200, 150)); // 24 bytes are enough
    }

    #[test]
    fn a_header_claiming_a_huge_image_is_refused_naming_the_size_and_the_limit() {
        let tiny = header_claiming(100_000, 100_000);
        assert!(tiny.len() < 64);
        let err = png_header_size(&tiny).unwrap_err();
        assert!(matches!(err, MapError::HeaderTooLarge { width_px: 100_000, height_px: 100_000, .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains("100000×100000") && msg.contains("16384") && msg.contains("16777216"), "{msg}");
        // from_png refuses it the same way, before the png crate reads any further.
        assert_eq!(PhysicalMap::from_png(&tiny, 20.0).unwrap_err(), err);
        // Each side alone, and the pixel count alone.
        assert!(png_header_size(&header_claiming(MAX_SIDE_PX + 1, 1)).is_err());
        assert!(png_header_size(&header_claiming(1, MAX_SIDE_PX + 1)).is_err());
        assert!(png_header_size(&header_claiming(4097, 4096)).is_err());
        assert_eq!(png_header_size(&header_claiming(4096, 4096)).unwrap(), (4096, 4096));
    }

    #[test]
    fn a_malformed_header_is_refused_with_a_message() {
        assert!(matches!(png_header_size(b"GIF89a not a png at all"), Err(MapError::NotPng(_))));
        assert!(matches!(png_header_size(&test_room_png().unwrap()[..20]), Err(MapError::NotPng(_))));
        let mut no_ihdr = header_claiming(10, 10);
        no_ihdr[12..16].copy_from_slice(b"IDAT");
        assert!(png_header_size(&no_ihdr).unwrap_err().to_string().contains("IHDR"));
        assert!(matches!(png_header_size(&header_claiming(0, 10)), Err(MapError::ZeroSize { .. })));
    }

    #[test]
    fn a_file_beyond_the_byte_limit_is_refused_unread() {
        let mut big = header_claiming(10, 10);
        big.resize(MAX_FILE_BYTES as usize + 1, 0);
        let msg = png_header_size(&big).unwrap_err().to_string();
        assert!(msg.contains(&(MAX_FILE_BYTES + 1).to_string()) && msg.contains(&MAX_FILE_BYTES.to_string()), "{msg}");
    }
}
