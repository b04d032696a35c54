//! The only place with `#[wasm_bindgen]`: thin bindings over the core, one file per area.
//! Nothing here decides anything; it converts between JS values and core types.
//!
//! The JSON the methods return is declared for TypeScript from the Rust structs themselves (ts-rs,
//! `ts_types`, checked by a test); the typed facades in `web/src/core/` parse it.

pub mod spline_lab;
pub mod emulator;
pub mod core;
pub mod panic; // the panic hook: a panic's message reaches the page (take_panic_message)
pub mod terrain_lab;
pub mod task_files; // a task file's tasks checked by the registry
pub mod map_files; // map_server PGM + YAML and PNG: robot and heat map out, floor plans in
#[cfg(feature = "bench")]
pub mod bench; // only in `npm run bench`'s own module, not in the app's
pub mod tasks; // task manager, task editor and settings editor bindings (extra `impl Core` block)
#[cfg(test)]
mod ts_types;
