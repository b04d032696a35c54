//! The panic hook: a Rust panic in the WASM module ends as a bare `RuntimeError: unreachable` in
//! JavaScript (panics abort on wasm32). The hook keeps the panic's message and location so that the
//! core worker, having caught the trap and stopped the robot, can tell the page what actually failed.

use std::sync::Mutex;
use wasm_bindgen::prelude::*;

static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Runs once when the module is instantiated (the browser's `init` and Node's `initSync` alike).
#[wasm_bindgen(start)]
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut slot) = LAST_PANIC.lock() {
            *slot = Some(info.to_string());
        }
    }));
}

/// The last panic's message ("panicked at file:line:col:\n<message>"), once: `undefined` if none.
pub fn take_panic_message_inner() -> Option<String> {
    LAST_PANIC.lock().ok().and_then(|mut slot| slot.take())
}

#[wasm_bindgen]
pub fn take_panic_message() -> Option<String> {
    take_panic_message_inner()
}

/// Fault injection for the tests of the panic path only (tests/integration/runtime-faults.test.ts):
/// panics with `message`. Neither the app's UI nor the core worker calls it.
#[wasm_bindgen]
pub fn fault_injection_panic(message: &str) {
    panic!("{message}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hook_keeps_the_message_once() {
        install_panic_hook();
        let r = std::panic::catch_unwind(|| fault_injection_panic("wheel speed out of range"));
        assert!(r.is_err());
        let m = take_panic_message_inner().expect("a message");
        assert!(m.contains("wheel speed out of range"), "{m}");
        assert!(m.contains("panic.rs"), "{m}");
        assert_eq!(take_panic_message_inner(), None);
        let _ = std::panic::take_hook();
    }
}
