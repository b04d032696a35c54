//! The check behind a loaded task file (web/src/ui/editors/task-file.ts): one task's name and
//! parameters validated by the registry exactly as the Task Manager would on add, without a Core.

use wasm_bindgen::prelude::*;

use emss_engine::config::Config;
use emss_engine::registry;

/// Ok when the Core would queue task `name` with `params_json` (the Task Editor's parameter object,
/// defaults from the default settings); else the registry's message naming the value and what is allowed.
#[wasm_bindgen]
pub fn task_check(name: &str, params_json: &str) -> Result<(), JsError> {
    let params = crate::core::parse_task_params(params_json)?;
    registry::build(name, &params, &[], &Config::new()).map(|_| ()).map_err(|e| JsError::new(&e.to_string()))
}
