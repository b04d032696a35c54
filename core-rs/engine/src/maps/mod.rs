//! The robot's maps (report 5.3.6): the heat map, the grid, and its own exploration map. The physical
//! map (the ground truth) is the emulator's, in `emss-emulator`.

pub mod blob;
pub mod heat;
pub mod grid;
pub mod exploration;
pub mod tile_hash;

/// Both maps out of a blob from `Core::export_maps`, checked whole (magic, version, checksum, every
/// section): what `Core::import_maps` installs, and what the page's map files are made from.
pub fn read_blob(bytes: &[u8]) -> Result<(heat::HeatMap, exploration::ExplorationMap), blob::MapBlobError> {
    let mut r = blob::open(bytes)?;
    let heat = heat::HeatMap::read_blob(&mut r, 0)?;
    let exploration = exploration::ExplorationMap::read_blob(&mut r, 1)?;
    if r.remaining() != 0 {
        return Err(blob::MapBlobError::TrailingBytes { count: r.remaining() });
    }
    Ok((heat, exploration))
}
