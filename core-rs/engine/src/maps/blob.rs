//! The Core's maps as one binary blob, so a page reload or a crash loses no map: the page saves the
//! blob with its session and a new Core imports it before its first frame.
//!
//! Layout (all integers little-endian, deterministic: tiles sorted, no padding left undefined):
//!
//! ```text
//! header    "EMSSMAPS" (8 bytes) · u16 format version (1) · u16 section count (2)
//! section   4-byte tag ("HEAT", then "EXPL") · f64 cell_mm · u64 map version
//!           · u16 channels (heat 2, exploration 1) · u16 tile side in cells (heat 64, exploration 32)
//!           · u32 tile count · tiles, sorted by (row, col) for heat and (col, row) for exploration
//!           (the order each map's own tile listing uses), each: i32 tile col · i32 tile row
//!           · u64 tile version · channels × side² bytes, channel-major, row-major
//! trailer   u32 CRC-32 (IEEE) of every byte before it
//! ```
//!
//! Import validates everything (magic, version, checksum, every count, order, range and cell value)
//! and builds the new maps aside; a bad blob is an error naming what is wrong and changes nothing.

use thiserror::Error;

pub const MAGIC: &[u8; 8] = b"EMSSMAPS";
pub const FORMAT_VERSION: u16 = 1;
pub const SECTIONS: u16 = 2;
pub const HEAT_TAG: &[u8; 4] = b"HEAT";
pub const EXPLORATION_TAG: &[u8; 4] = b"EXPL";
/// Header + trailer: the shortest blob that can be read at all.
pub const MIN_LEN: usize = 8 + 2 + 2 + 4;

#[derive(Debug, Error, PartialEq)]
pub enum MapBlobError {
    #[error("map blob is {len} bytes, shorter than its {MIN_LEN}-byte header and checksum")]
    TooShort { len: usize },
    #[error("map blob does not start with \"EMSSMAPS\"; it is not an emss map export")]
    Magic,
    #[error("map blob format version {found}; this core reads version {FORMAT_VERSION}")]
    Version { found: u16 },
    #[error("map blob checksum is {stored:#010x} but the bytes give {computed:#010x}: the blob is corrupt")]
    Checksum { stored: u32, computed: u32 },
    #[error("map blob has {found} sections; this core expects {SECTIONS} (heat, exploration)")]
    SectionCount { found: u16 },
    #[error("map blob section {index} is tagged {found:?}, expected {expected:?}")]
    SectionTag { index: usize, expected: String, found: String },
    #[error("map blob ends inside the {map} map's {what} at byte {offset}: {need} bytes needed, {have} left")]
    Truncated { map: &'static str, what: String, offset: usize, need: usize, have: usize },
    #[error("{map} map in the blob: {what} is {found}, this core uses {expected}")]
    Layout { map: &'static str, what: &'static str, found: u64, expected: u64 },
    #[error("{map} map in the blob: cell size {cell_mm} mm is not allowed ({reason})")]
    CellSize { map: &'static str, cell_mm: f64, reason: String },
    #[error("{map} map in the blob: tile {index} at ({col}, {row}) is out of order or a duplicate (tiles must be sorted and unique)")]
    TileOrder { map: &'static str, index: usize, col: i32, row: i32 },
    #[error("{map} map in the blob: tile ({col}, {row}) is outside the map's range of ±{max} tiles")]
    TileRange { map: &'static str, col: i32, row: i32, max: i64 },
    #[error("{map} map in the blob: tile ({col}, {row}) has version {version}, outside 1..={map_version} (the map's version)")]
    TileVersion { map: &'static str, col: i32, row: i32, version: u64, map_version: u64 },
    #[error("exploration map in the blob: tile ({col}, {row}) cell {index} holds {value}, not a cell state (0..=3)")]
    CellValue { col: i32, row: i32, index: usize, value: u8 },
    #[error("map blob has {count} bytes after its last section")]
    TrailingBytes { count: usize },
    #[error("{map} map in the blob has cell size {blob_mm} mm but this core's is {core_mm} mm; change the setting back or start a new map")]
    CellSizeMismatch { map: &'static str, blob_mm: f64, core_mm: f64 },
}

/// Appends little-endian values.
pub(crate) struct Writer<'a>(pub &'a mut Vec<u8>);

impl Writer<'_> {
    pub fn bytes(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }
    pub fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes())
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes())
    }
    pub fn i32(&mut self, v: i32) {
        self.bytes(&v.to_le_bytes())
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes())
    }
    pub fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes())
    }
}

/// Reads little-endian values; running out is a `Truncated` error naming the map and the field.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    map: &'static str,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(buf: &'a [u8], pos: usize) -> Self {
        Reader { buf, pos, map: "" }
    }
    pub(crate) fn set_map(&mut self, map: &'static str) {
        self.map = map;
    }
    pub(crate) fn map(&self) -> &'static str {
        self.map
    }
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }
    pub(crate) fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }
    pub(crate) fn take(&mut self, n: usize, what: impl Into<String>) -> Result<&'a [u8], MapBlobError> {
        if self.remaining() < n {
            return Err(MapBlobError::Truncated {
                map: self.map,
                what: what.into(),
                offset: self.pos,
                need: n,
                have: self.remaining(),
            });
        }
        let out = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(out)
    }
    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], MapBlobError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }
    pub(crate) fn u16(&mut self, what: &str) -> Result<u16, MapBlobError> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }
    pub(crate) fn u32(&mut self, what: &str) -> Result<u32, MapBlobError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    pub(crate) fn i32(&mut self, what: &str) -> Result<i32, MapBlobError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }
    pub(crate) fn u64(&mut self, what: &str) -> Result<u64, MapBlobError> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    pub(crate) fn f64(&mut self, what: &str) -> Result<f64, MapBlobError> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }
}

/// One map section's fixed header, as both maps write it.
pub(crate) struct SectionHeader {
    pub cell_mm: f64,
    pub version: u64,
    pub tiles: usize,
}

pub(crate) fn write_section_header(w: &mut Writer, tag: &[u8; 4], cell_mm: f64, version: u64, channels: u16, side: u16, tiles: usize) {
    w.bytes(tag);
    w.f64(cell_mm);
    w.u64(version);
    w.u16(channels);
    w.u16(side);
    // A map with more than 4 billion tiles cannot exist in memory; saturate rather than wrap.
    w.u32(u32::try_from(tiles).unwrap_or(u32::MAX));
}

/// Reads and checks a section header: the tag, the channel count and tile side this core uses, and a
/// tile count whose tiles fit in what is left (so no allocation is sized by an unchecked number).
pub(crate) fn read_section_header(
    r: &mut Reader,
    index: usize,
    tag: &[u8; 4],
    channels: u16,
    side: u16,
) -> Result<SectionHeader, MapBlobError> {
    let found = r.take(4, "section tag")?;
    if found != tag {
        return Err(MapBlobError::SectionTag {
            index,
            expected: String::from_utf8_lossy(tag).into_owned(),
            found: String::from_utf8_lossy(found).into_owned(),
        });
    }
    let cell_mm = r.f64("cell size")?;
    let version = r.u64("version")?;
    let map = r.map();
    let ch = r.u16("channel count")?;
    if ch != channels {
        return Err(MapBlobError::Layout { map, what: "the channel count", found: ch.into(), expected: channels.into() });
    }
    let s = r.u16("tile side")?;
    if s != side {
        return Err(MapBlobError::Layout { map, what: "the tile side in cells", found: s.into(), expected: side.into() });
    }
    let tiles = r.u32("tile count")? as usize;
    let per_tile = 16 + channels as usize * side as usize * side as usize;
    let need = tiles.checked_mul(per_tile).unwrap_or(usize::MAX);
    if need > r.remaining() {
        return Err(MapBlobError::Truncated {
            map,
            what: format!("{tiles} tiles of {per_tile} bytes"),
            offset: r.pos(),
            need,
            have: r.remaining(),
        });
    }
    Ok(SectionHeader { cell_mm, version, tiles })
}

/// Checks one tile's place in the sorted, unique listing, its range and its version.
pub(crate) fn check_tile(
    map: &'static str,
    index: usize,
    key: (i32, i32),
    sort_key: (i32, i32),
    prev: Option<(i32, i32)>,
    max_tile: i64,
    version: u64,
    map_version: u64,
) -> Result<(), MapBlobError> {
    let (col, row) = key;
    if prev.is_some_and(|p| p >= sort_key) {
        return Err(MapBlobError::TileOrder { map, index, col, row });
    }
    if i64::from(col).abs() > max_tile || i64::from(row).abs() > max_tile {
        return Err(MapBlobError::TileRange { map, col, row, max: max_tile });
    }
    if version == 0 || version > map_version {
        return Err(MapBlobError::TileVersion { map, col, row, version, map_version });
    }
    Ok(())
}

const CRC_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// CRC-32 (IEEE 802.3, the one zip and PNG use).
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c = CRC_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

pub(crate) fn write_header(out: &mut Vec<u8>) {
    let mut w = Writer(out);
    w.bytes(MAGIC);
    w.u16(FORMAT_VERSION);
    w.u16(SECTIONS);
}

pub(crate) fn seal(out: &mut Vec<u8>) {
    let c = crc32(out);
    out.extend_from_slice(&c.to_le_bytes());
}

/// Checks the header and the checksum; returns a reader over the sections (the trailer cut off).
pub(crate) fn open(blob: &[u8]) -> Result<Reader<'_>, MapBlobError> {
    if blob.len() < MIN_LEN {
        return Err(MapBlobError::TooShort { len: blob.len() });
    }
    if &blob[..8] != MAGIC {
        return Err(MapBlobError::Magic);
    }
    let version = u16::from_le_bytes([blob[8], blob[9]]);
    if version != FORMAT_VERSION {
        return Err(MapBlobError::Version { found: version });
    }
    let (body, trailer) = blob.split_at(blob.len() - 4);
    let stored = u32::from_le_bytes([trailer[0], trailer[1], trailer[2], trailer[3]]);
    let computed = crc32(body);
    if stored != computed {
        return Err(MapBlobError::Checksum { stored, computed });
    }
    let sections = u16::from_le_bytes([blob[10], blob[11]]);
    if sections != SECTIONS {
        return Err(MapBlobError::SectionCount { found: sections });
    }
    Ok(Reader::new(body, 12))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::exploration::{Cell, ExplorationMap};
    use crate::maps::heat::{HeatChannel, HeatMap};
    use proptest::prelude::*;

    fn export(h: &HeatMap, e: &ExplorationMap) -> Vec<u8> {
        let mut out = Vec::new();
        write_header(&mut out);
        h.write_blob(&mut out);
        e.write_blob(&mut out);
        seal(&mut out);
        out
    }

    fn import(b: &[u8]) -> Result<(HeatMap, ExplorationMap), MapBlobError> {
        let mut r = open(b)?;
        let h = HeatMap::read_blob(&mut r, 0)?;
        let e = ExplorationMap::read_blob(&mut r, 1)?;
        if r.remaining() != 0 {
            return Err(MapBlobError::TrailingBytes { count: r.remaining() });
        }
        Ok((h, e))
    }

    /// A corrupted blob with a fresh checksum, so the structural checks behind it are reached.
    fn reseal(mut b: Vec<u8>) -> Vec<u8> {
        b.truncate(b.len() - 4);
        seal(&mut b);
        b
    }

    fn sample() -> (HeatMap, ExplorationMap) {
        let mut h = HeatMap::new(10.0).unwrap();
        h.register_heat(HeatChannel::OpenArea, 0.0, 0.0, 0.7, 40.0).unwrap(); // four tiles around the origin
        h.register_heat(HeatChannel::CollisionArea, 2000.0, -900.0, 0.3, 25.0).unwrap();
        let mut e = ExplorationMap::new(100.0).unwrap();
        e.set(1, 0, Cell::Open);
        e.set(-40, 3, Cell::Obstacle);
        e.set(70, -70, Cell::SeenFree);
        (h, e)
    }

    fn heat_cells(h: &HeatMap) -> Vec<(crate::maps::heat::TileInfo, Vec<u8>, Vec<u8>)> {
        h.tiles_since(0)
            .into_iter()
            .map(|t| {
                let o = h.tile_values(t.tx, t.ty, HeatChannel::OpenArea).unwrap().to_vec();
                let c = h.tile_values(t.tx, t.ty, HeatChannel::CollisionArea).unwrap().to_vec();
                (t, o, c)
            })
            .collect()
    }

    fn known(e: &ExplorationMap) -> Vec<(i32, i32, Cell)> {
        let mut v: Vec<_> = e.known_cells().collect();
        v.sort_by_key(|&(c, r, _)| (c, r));
        v
    }

    #[test]
    fn export_import_export_gives_the_same_bytes_tiles_and_cells() {
        let (h, e) = sample();
        let a = export(&h, &e);
        let (h2, e2) = import(&a).unwrap();
        assert_eq!(export(&h2, &e2), a);
        assert_eq!(heat_cells(&h2), heat_cells(&h));
        assert_eq!((h2.version(), h2.cell_mm(), h2.tile_count()), (h.version(), h.cell_mm(), 5));
        assert_eq!(known(&e2), known(&e));
        assert_eq!((e2.version(), e2.cell_mm(), e2.bounds()), (e.version(), e.cell_mm(), e.bounds()));
        assert_eq!(e2.changed_tiles_since(0), e.changed_tiles_since(0));
        for c in [Cell::Open, Cell::SeenFree, Cell::Obstacle] {
            assert_eq!(e2.count(c), e.count(c));
        }
        // Deterministic: a second export of the same maps is byte-identical (HashMap order does not leak).
        assert_eq!(export(&h, &e), a);
    }

    #[test]
    fn empty_maps_round_trip() {
        let h = HeatMap::new(10.0).unwrap();
        let e = ExplorationMap::new(50.0).unwrap();
        let a = export(&h, &e);
        assert_eq!(a.len(), MIN_LEN + 2 * (4 + 8 + 8 + 2 + 2 + 4));
        let (h2, e2) = import(&a).unwrap();
        assert_eq!((h2.tile_count(), h2.version(), e2.version(), e2.cell_mm()), (0, 0, 0, 50.0));
    }

    #[test]
    fn corrupt_blobs_are_refused_naming_what_is_wrong() {
        let (h, e) = sample();
        let good = export(&h, &e);
        let err = |b: &[u8]| import(b).unwrap_err().to_string();
        // Offsets: header 12; heat section: tag 12..16, cell 16..24, version 24..32, channels 32..34,
        // side 34..36, count 36..40, first tile 40.. (tx 40..44, ty 44..48, version 48..56, cells 56..).
        assert!(err(&[]).contains("0 bytes, shorter"));
        assert!(err(b"PNG not a map blob at all").contains("not an emss map export"));
        let mut b = good.clone();
        b[8] = 9;
        assert!(err(&b).contains("format version 9"));
        let mut b = good.clone();
        b[100] ^= 1;
        assert!(err(&b).contains("checksum"), "{}", err(&b));
        let mut b = good.clone();
        b[10] = 3;
        assert!(err(&reseal(b)).contains("3 sections"));
        let mut b = good.clone();
        b[12..16].copy_from_slice(b"HEAX");
        assert!(err(&reseal(b)).contains("tagged \"HEAX\", expected \"HEAT\""));
        let mut b = good.clone();
        b[16..24].copy_from_slice(&0.0f64.to_le_bytes());
        assert!(err(&reseal(b)).contains("heat map in the blob: cell size 0 mm"));
        let mut b = good.clone();
        b[16..24].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(err(&reseal(b)).contains("cell size NaN mm"));
        let mut b = good.clone();
        b[32] = 3;
        assert!(err(&reseal(b)).contains("the channel count is 3, this core uses 2"));
        let mut b = good.clone();
        b[34] = 65;
        assert!(err(&reseal(b)).contains("tile side in cells is 65, this core uses 64"));
        let mut b = good.clone();
        b[36..40].copy_from_slice(&u32::MAX.to_le_bytes());
        let m = err(&reseal(b));
        assert!(m.contains("heat map") && m.contains("4294967295 tiles"), "{m}");
        let mut b = good.clone();
        b[48..56].copy_from_slice(&0u64.to_le_bytes());
        assert!(err(&reseal(b)).contains("version 0, outside 1..="));
        let mut b = good.clone();
        b[48..56].copy_from_slice(&(h.version() + 1).to_le_bytes());
        assert!(err(&reseal(b)).contains("(the map's version)"));
        let mut b = good.clone();
        b[40..44].copy_from_slice(&5_000_000i32.to_le_bytes());
        let m = err(&reseal(b));
        assert!(m.contains("outside the map's range") || m.contains("out of order"), "{m}");
        // The second heat tile made equal to the first: a duplicate.
        let tile = 16 + 2 * 64 * 64;
        let mut b = good.clone();
        let first = b[40..48].to_vec();
        b[40 + tile..48 + tile].copy_from_slice(&first);
        let m = err(&reseal(b));
        assert!(m.contains("tile 1 at (3, -2) is out of order or a duplicate"), "{m}");
        // Exploration: a cell byte that is no state.
        let expl = 40 + 5 * tile;
        assert_eq!(&good[expl..expl + 4], b"EXPL");
        let mut b = good.clone();
        b[expl + 28 + 16 + 7] = 4;
        assert!(err(&reseal(b)).contains("cell 7 holds 4, not a cell state"));
        let mut b = good.clone();
        b[expl + 4..expl + 12].copy_from_slice(&1.0f64.to_le_bytes());
        assert!(err(&reseal(b)).contains("exploration map in the blob: cell size 1 mm"));
        // Cut short inside the exploration cells; an extra byte at the end.
        let m = err(&reseal(good[..good.len() - 100].to_vec()));
        assert!(m.contains("exploration map") && m.contains("tiles of 1040 bytes"), "{m}");
        let mut b = good[..good.len() - 4].to_vec();
        b.push(0);
        assert!(err(&reseal([b, vec![0; 4]].concat())).contains("1 bytes after its last section"));
    }

    proptest! {
        #[test]
        fn any_map_round_trips_and_any_byte_flip_is_refused_or_harmless(
            spots in proptest::collection::vec((-3000.0f64..3000.0, -3000.0f64..3000.0, 0.0f64..=1.0, 1.0f64..300.0, any::<bool>()), 0..12),
            cells in proptest::collection::vec((-200i32..200, -200i32..200, 0u8..4), 0..40),
            flip in any::<proptest::sample::Index>(),
            bit in 0u8..8,
        ) {
            let mut h = HeatMap::new(8.0).unwrap();
            for (x, y, o, s, hit) in spots {
                let ch = if hit { HeatChannel::CollisionArea } else { HeatChannel::OpenArea };
                h.register_heat(ch, x, y, o, s).unwrap();
            }
            let mut e = ExplorationMap::new(60.0).unwrap();
            for (c, r, v) in cells {
                let cell = [Cell::Unknown, Cell::Open, Cell::SeenFree, Cell::Obstacle][v as usize];
                e.set(c, r, cell);
            }
            let a = export(&h, &e);
            let (h2, e2) = import(&a).unwrap();
            prop_assert_eq!(export(&h2, &e2), a.clone());
            prop_assert_eq!(heat_cells(&h2), heat_cells(&h));
            prop_assert_eq!(known(&e2), known(&e));
            // A flipped bit is caught by the checksum; with the checksum redone, it is either refused
            // or a valid blob (a cell value changed) — never a panic.
            let mut b = a.clone();
            let i = flip.index(b.len());
            b[i] ^= 1 << bit;
            prop_assert!(import(&b).is_err());
            let _ = import(&reseal(b));
            // Any cut is refused.
            prop_assert!(import(&a[..i]).is_err());
        }
    }

    #[test]
    fn crc32_matches_the_standard_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }
}
