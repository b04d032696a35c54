//! Settings whose right default depends on the robot model, written once: the Core applies them
//! before the user's settings, so an explicit setting still wins.
//!
//! - `robot.wheel_offset_mm`: half the model's wheel base (129 mm Create, 117.5 mm Create 2).
//! - On a robot whose obstacle sensor is the light bumper (150 mm reach) instead of the 800 mm IR range
//!   finder, the IR cutoff is that reach and the emergency-stop buffer shrinks to 40 mm, so a task
//!   sees an obstacle 110 mm before the latched stop and can steer round it (with the range
//!   finder's 100 mm buffer the light bumper's first reading would be a stop).

use crate::config::{keys, Value};
use crate::light_bumper;
use emss_oi::Model;

/// The emergency-stop buffer with the light bumper, mm.
pub const LIGHT_BUMPER_EMERGENCY_BUFFER_MM: f64 = 40.0;

pub fn defaults(model: Model) -> Vec<(&'static str, Value)> {
    let spec = model.spec();
    let mut out = vec![(keys::ROBOT_WHEEL_OFFSET_MM.name(), Value::Float(spec.wheel_base_mm / 2.0))];
    if spec.light_bumper && !spec.cargo_bay {
        out.push((keys::EMSS_IR_CUTOFF_MM.name(), Value::Float(light_bumper::REACH_MM)));
        out.push((keys::EMSS_IR_EMERGENCY_STOP_BUFFER_MM.name(), Value::Float(LIGHT_BUMPER_EMERGENCY_BUFFER_MM)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn every_default_is_a_valid_setting_and_the_create_keeps_the_schema_defaults() {
        let plain = Config::new();
        for (k, v) in defaults(Model::Create) {
            assert_eq!(plain.get(k), Some(&v), "{k}: the Create's default is the schema's");
        }
        let mut c = Config::new();
        for (k, v) in defaults(Model::Create2) {
            c.set(k, v).expect("in range");
        }
        assert_eq!(c.f64(keys::ROBOT_WHEEL_OFFSET_MM), 117.5);
        assert_eq!(c.f64(keys::EMSS_IR_EMERGENCY_STOP_BUFFER_MM), 40.0);
    }
}
