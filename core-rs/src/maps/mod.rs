//! Maps (report 5.3.6): the physical map (emulator ground truth), the heat map, the grid, and the
//! robot's own exploration map.

pub mod physical;
pub mod heat;
pub mod grid;
pub mod exploration;
