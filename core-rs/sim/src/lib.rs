//! Simulation: the robot's side (`emss-engine`) against the robot's world (`emss-emulator`), through the
//! real OI bytes. This is the only crate that sees both, so it is where runs are scored against the
//! ground truth.
//!
//! - [`fixture`]: the closed loop (emulator + Core + the 15 ms step) that runs and tests are built on
//! - [`headless`]: a task run of the Core against the emulated Create (`emss-sim run`, tests, benches)
//! - [`metrics`]: exploration figures of a run against the physical map
//! - [`record`]: MCAP recordings of a run (`emss-sim run --record`) and their exact replay
//! - [`world`]: an ideal kinematic world for testing exploration tasks without the OI layer
//! - [`bench`]: the benchmark workloads, shared by `emss-bench` and the WASM build

pub mod bench;
pub mod fixture;
pub mod headless;
pub mod map_file;
pub mod metrics;
pub mod pose_error;
#[cfg(feature = "record")]
pub mod record;
pub mod world;
