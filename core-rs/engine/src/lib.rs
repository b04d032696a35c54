//! The emss brain: every decision the robot makes, as plain Rust state machines advanced by explicit
//! time. No I/O, no clock, no JavaScript, and no ground truth: the emulator and the bindings are other
//! crates that this one cannot see.
//!
//! Modules are layered; each may use only the modules in the layers above it (checked by
//! `tests/layers.rs`):
//!
//! 1. `geometry`, `spline`, `kinematics`, `ir_range`, `light_bumper`, `wall_sensor`, `odometry_error` — vocabulary and sensor models
//! 2. `navigation`, `config`
//! 3. `maps`, `coverage` (the sweep planner over the robot's map), `tracker`, `localisation`, `controller`, `motion`, `power`
//! 4. `sensing` — the picture of what the robot senses, shared by tasks, discovery and the robot map
//! 5. `tasks` — the `Task` trait, the Task Manager and the driving tasks
//! 6. `discovery` — the exploration tasks and their planners
//! 7. `mission` — self-sustaining work: the Dock task and the mission (explore, dock, charge, resume)
//! 8. `registry` — every task by name, with its parameter schema
//! 9. `brain` — the report's Core: owns and ticks every component

pub mod geometry;
pub mod spline;
pub mod kinematics;
pub mod ir_range;
pub mod light_bumper;
pub mod wall_sensor;
pub mod encoders;
pub mod odometry_error;
pub mod navigation;
pub mod config;
pub mod maps;
pub mod coverage;
pub mod tracker;
pub mod localisation;
pub mod controller;
pub mod motion;
pub mod power;
pub mod sensing;
pub mod tasks;
pub mod discovery;
pub mod mission;
pub mod registry;
pub mod brain;
