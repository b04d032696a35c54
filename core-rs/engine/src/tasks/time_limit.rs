//! A time limit around any task (the `max_s` parameter of the exploration tasks): the inner task runs
//! until it finishes by itself or `max_s` seconds of task time have passed, whichever comes first.
//! Everything else (name, figures, the robot's map, contact handling) is the inner task's.

use super::{Task, TaskContext, TaskError, TaskStep};
use crate::maps::exploration::ExplorationMap;

pub struct TimeLimited {
    inner: Box<dyn Task>,
    max_s: f64,
    started_ms: Option<f64>,
    elapsed_s: f64,
    timed_out: bool,
}

impl TimeLimited {
    /// `max_s` ≤ 0 or non-finite means no limit.
    pub fn new(inner: Box<dyn Task>, max_s: f64) -> Self {
        let max_s = if max_s.is_finite() && max_s > 0.0 {
            max_s
        } else {
            f64::INFINITY
        };
        Self {
            inner,
            max_s,
            started_ms: None,
            elapsed_s: 0.0,
            timed_out: false,
        }
    }
}

impl Task for TimeLimited {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        let start = *self.started_ms.get_or_insert(ctx.now_ms);
        self.elapsed_s = (ctx.now_ms - start) / 1000.0;
        if self.elapsed_s >= self.max_s {
            self.timed_out = true;
            return Ok(TaskStep::Finished);
        }
        self.inner.tick(ctx)
    }

    fn progress(&self) -> f64 {
        let own = if self.max_s.is_finite() {
            (self.elapsed_s / self.max_s).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if self.timed_out {
            1.0
        } else {
            own.max(self.inner.progress())
        }
    }

    fn figures(&self) -> serde_json::Value {
        let mut v = self.inner.figures();
        if self.timed_out {
            if let Some(o) = v.as_object_mut() {
                o.insert(
                    "finished_reason".into(),
                    serde_json::Value::String(format!("time limit: max_s = {} s", self.max_s)),
                );
            }
        }
        v
    }

    fn interrupted(&mut self) {
        self.inner.interrupted();
    }

    fn expects_dock(&self) -> bool {
        self.inner.expects_dock()
    }

    fn planning(&self) -> bool {
        self.inner.planning()
    }

    fn homing_on_base(&self) -> bool {
        self.inner.homing_on_base()
    }

    fn dock_now(&mut self) -> bool {
        self.inner.dock_now()
    }

    fn take_requests(&mut self) -> Vec<super::TaskRequest> {
        self.inner.take_requests()
    }

    fn observe(&mut self, ctx: &TaskContext) -> Result<(), TaskError> {
        self.inner.observe(ctx)
    }

    fn resumed(&mut self, ctx: &TaskContext) {
        self.inner.resumed(ctx)
    }

    fn exploration_map(&self) -> Option<&ExplorationMap> {
        self.inner.exploration_map()
    }

    fn handles_contacts(&self) -> bool {
        self.inner.handles_contacts()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::kinematics::WheelSpeeds;

    struct Forever;
    impl Task for Forever {
        fn name(&self) -> &str {
            "forever"
        }
        fn tick(&mut self, _: &TaskContext) -> Result<TaskStep, TaskError> {
            Ok(TaskStep::Drive(WheelSpeeds {
                left_mm_s: 100.0,
                right_mm_s: 100.0,
            }))
        }
        fn progress(&self) -> f64 {
            0.0
        }
        fn figures(&self) -> serde_json::Value {
            serde_json::json!({})
        }
    }

    #[test]
    fn finishes_at_the_limit_counted_from_the_first_tick() {
        let cfg = Config::new();
        let mut t = TimeLimited::new(Box::new(Forever), 2.0);
        let mut ctx = TaskContext::new(&cfg);
        for (now, finished) in [(5_000.0, false), (6_999.0, false), (7_000.0, true)] {
            ctx.now_ms = now;
            assert_eq!(
                t.tick(&ctx).unwrap() == TaskStep::Finished,
                finished,
                "at {now} ms"
            );
        }
        assert_eq!(t.progress(), 1.0);
        assert!(t.figures()["finished_reason"]
            .as_str()
            .unwrap()
            .contains("max_s = 2"));
        // 0 = no limit.
        let mut t = TimeLimited::new(Box::new(Forever), 0.0);
        ctx.now_ms = 1.0e9;
        assert!(t.tick(&ctx).unwrap() != TaskStep::Finished);
    }
}
