//! The only place with `#[wasm_bindgen]`: thin bindings over the core, one file per area.
//! Nothing here decides anything; it converts between JS values and core types.

pub mod spline_lab;
pub mod emulator;
pub mod core;
pub mod terrain_lab;
pub mod bench;
pub mod tasks; // task manager, task editor and settings editor bindings (extra `impl Core` block)
