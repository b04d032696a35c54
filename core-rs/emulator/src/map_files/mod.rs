//! Maps as files other tools read: the ROS map_server occupancy grid (a PGM or PNG image and a YAML
//! file of metadata) and PNG pictures. Export of the robot's exploration map and of the heat map;
//! import of floor plans (the emulator's world) from map_server files.
//!
//! Frames: map_server's world has y **up** and its `origin` is the lower-left corner of the image's
//! lower-left pixel; ours has y **down** from the top-left. The image rows are top-down in both, so
//! only the metadata changes: a point (x_mm, y_mm) of ours is (x_mm / 1000, −y_mm / 1000) m in
//! map_server's world, and a heading θ (counter-clockwise on screen) is the same yaw θ.

mod error;
pub mod export;
pub mod floor_plan;
pub mod meta;
pub mod occupancy;
pub mod pgm;

pub use error::MapFileError;
pub use meta::{MapMeta, MapMode};
pub use occupancy::{Occupancy, OccupancyGrid};

#[cfg(test)]
mod tests;
