//! The robot's maps (report 5.3.6): the heat map, the grid, and its own exploration map. The physical
//! map (the ground truth) is the emulator's, in `emss-emulator`.

pub mod blob;
pub mod heat;
pub mod grid;
pub mod exploration;

/// A map's tiles by their (column, row). The maps look a tile up for every cell they read or paint
/// (the planners, the look-ahead and the sensing do so thousands of times a tick), and the keys are the
/// robot's own cell coordinates, never chosen by an attacker: foldhash's fast fixed-seed hash instead of
/// the standard SipHash. Nothing depends on the table's order (every export sorts the tiles).
type TileTable<T> = std::collections::HashMap<(i32, i32), T, foldhash::fast::FixedState>;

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
