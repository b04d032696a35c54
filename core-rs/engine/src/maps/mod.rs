//! The robot's maps (report 5.3.6): the heat map, the grid, and its own exploration map. The physical
//! map (the ground truth) is the emulator's, in `emss-emulator`.

pub mod blob;
pub mod heat;
pub mod grid;
pub mod exploration;
