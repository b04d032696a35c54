//! emss core: every decision the robot makes, as plain Rust state machines advanced by explicit time.
//! No I/O and no clock live here; the browser (through `wasm`) and the native binaries drive it.

pub mod geometry;
pub mod spline;
pub mod navigation;
pub mod kinematics;
pub mod oi;
pub mod ir_range;
pub mod odometry_error;
pub mod emulator;
pub mod maps;
pub mod tracker;
pub mod controller;
pub mod config;
pub mod tasks;
pub mod discovery;
pub mod brain; // the report's Core: owns and ticks every component
pub mod bench;
pub mod wasm;
