//! Tasks and the Task Manager (report 5.2, 5.3.7).
//!
//! Every action other than talking to the hardware is a Task. A task never talks to the robot: each
//! tick it reads a [`TaskContext`] (tracked pose, sensors, settings) and answers with a [`TaskStep`]
//! (wheel speeds it would like, or Finished). The [`TaskManager`] runs exactly one task at a time and
//! hands the wheel speeds to the Core, which passes them through the controller's safety (bump/IR
//! emergency stop, user emergency stop, watchdog) — so safety always wins over a task.

use crate::kinematics::WheelSpeeds;
use serde::Serialize;
use thiserror::Error;

pub mod test_move;
pub mod straight_path;
pub mod spline_navigation;
pub mod weights;
pub mod weighted;
pub mod time_limit;
#[cfg(test)]
pub(crate) mod sim;

pub use crate::sensing::TaskContext;

/// A task's answer for one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskStep {
    Drive(WheelSpeeds),
    Finished,
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum TaskError {
    #[error("task parameter {name}: {value} is outside the allowed range {allowed}")]
    BadParameter { name: String, value: String, allowed: String },
    #[error("unknown task {name:?}; known tasks: {known}")]
    UnknownTask { name: String, known: String },
    #[error("task {task} does not take a parameter {name:?}; it takes: {known}")]
    UnknownParameter { task: String, name: String, known: String },
    #[error("task failed: {0}")]
    Failed(String),
}

/// What a task may ask of the Core beyond wheel speeds (collected after each tick, carried out by the
/// Core in the same tick). Tasks still never talk to the robot themselves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskRequest {
    /// Take control of the robot again (Safe, or Full if the Core runs in Full): leaves the Passive
    /// mode the robot drops to on the Home Base's contacts, which stops its charging.
    TakeControl,
    /// The robot is where `pose` says (it sits on the Home Base, whose pose is known): the tracked
    /// pose becomes `pose`, wiping out the drift since the last anchor. The maps keep their frame.
    Reanchor(crate::geometry::Pose),
}

/// A schedulable action (report 5.3.7). `tick` is called once per task-manager tick while the
/// task runs; returning an error (or panicking) marks it Failed and stops the robot.
pub trait Task {
    fn name(&self) -> &str;
    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError>;
    /// Fraction done in [0, 1] for the Task Editor.
    fn progress(&self) -> f64;
    /// The task's own figures (JSON object) for the UI and `emss-sim run`.
    fn figures(&self) -> serde_json::Value;
    /// Called once when the task is stopped before finishing (user stop or emergency stop).
    fn interrupted(&mut self) {}
    /// The robot's own map (odometry frame) for exploration tasks: drawn by `--map-out` and scored by
    /// `discovery::metrics` against the ground truth. `None` for tasks that do not map.
    fn exploration_map(&self) -> Option<&crate::maps::exploration::ExplorationMap> {
        None
    }
    /// True for a task that expects to touch walls and reacts to the bumpers and the IR reading
    /// itself (back off, turn away). The controller then neither latches a collision / IR-buffer
    /// stop nor interrupts the task for one; it still holds forward motion into the obstacle back
    /// in the same tick. The user's emergency stop and the watchdog interrupt it as any other.
    fn handles_contacts(&self) -> bool {
        false
    }
    /// True for a task that drives onto the Home Base on purpose (the Dock task, the mission): the
    /// robot dropping to Passive on the contacts is then its success, not a loss of control that
    /// latches an emergency stop.
    fn expects_dock(&self) -> bool {
        false
    }
    /// True while the task drives onto the Home Base itself (homing on its beams): inside the force
    /// field the range finder sees the base, so the Core does not hold the robot back at the IR buffer
    /// (bumps still count).
    fn homing_on_base(&self) -> bool {
        false
    }
    /// The user asked to dock now ("Dock now"); true when this task takes care of it (the mission
    /// goes home, charges and carries on).
    fn dock_now(&mut self) -> bool {
        false
    }
    /// True while the task is in the middle of a plan sliced over ticks (each of its ticks may spend
    /// its whole planning budget): a wrapping task then keeps its own planning for later ticks, so the
    /// two never add up in one tick.
    fn planning(&self) -> bool {
        false
    }
    /// Requests for the Core made during the last tick (drained by the Task Manager after each).
    fn take_requests(&mut self) -> Vec<TaskRequest> {
        Vec::new()
    }
    /// A task that wraps this one (the mission) takes the wheels for a while: this task is not
    /// ticked until `resumed`, but sees every tick through `observe` (to keep its map growing).
    fn observe(&mut self, _ctx: &TaskContext) -> Result<(), TaskError> {
        Ok(())
    }
    /// The wheels come back after a pause: the robot may be anywhere, so drop any plan in progress
    /// and restart the clocks that measure progress.
    fn resumed(&mut self, _ctx: &TaskContext) {}
}

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "state", content = "reason")]
pub enum TaskState {
    Waiting,
    Running,
    Finished,
    Interrupted(#[cfg_attr(feature = "ts", ts(type = "string"))] Interruption),
    /// The task's own error (or panic) message.
    Failed(String),
}

/// Why a running task was stopped before it finished. Shown to the user as its sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interruption {
    /// Stop in the Task Editor.
    UserStop,
    /// A latched emergency stop: the user's, the watchdog's, a bump or IR stop, a wheel drop.
    EmergencyStop,
    /// The user drove by hand; names the control (joystick, block move, wheel drive).
    TakenOver { by: &'static str },
}

impl std::fmt::Display for Interruption {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Interruption::UserStop => write!(f, "stopped by the user"),
            Interruption::EmergencyStop => write!(f, "emergency stop"),
            Interruption::TakenOver { by } => write!(f, "the user took over with {by}"),
        }
    }
}

impl Serialize for Interruption {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

pub type TaskId = u64;

struct Entry {
    id: TaskId,
    task: Box<dyn Task>,
    state: TaskState,
}

/// One row of the Task Editor's list.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskInfo {
    pub id: TaskId,
    pub name: String,
    #[serde(flatten)]
    pub state: TaskState,
    pub progress: f64,
    #[cfg_attr(feature = "ts", ts(type = "Record<string, unknown>"))]
    pub figures: serde_json::Value,
}

/// The report's Task Manager: a queue, exactly one task Running at a time.
///
/// Semantics: `start()` switches the manager on; while on, when no task is running the first Waiting
/// task starts, and after a task Finishes the next Waiting one starts by itself (the report's
/// "series of tasks"). A Failed or Interrupted task switches the manager off: nothing further starts
/// until `start()` is called again.
#[derive(Default)]
pub struct TaskManager {
    entries: Vec<Entry>,
    next_id: TaskId,
    active: bool,
    log: Vec<String>,
    /// Set when a task just ended so the next `tick` commands a stop exactly once.
    stop_pending: bool,
    /// The running task's requests of the last tick, for the Core.
    requests: Vec<TaskRequest>,
}

const ZERO: WheelSpeeds = WheelSpeeds { left_mm_s: 0.0, right_mm_s: 0.0 };

impl TaskManager {
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a task in state Waiting; returns its id.
    pub fn push(&mut self, task: Box<dyn Task>) -> TaskId {
        self.next_id += 1;
        let id = self.next_id;
        self.log.push(format!("task {id} ({}) queued", task.name()));
        self.entries.push(Entry { id, task, state: TaskState::Waiting });
        id
    }

    /// Switches the manager on: the first Waiting task starts on the next tick.
    pub fn start(&mut self) {
        self.active = true;
    }

    pub fn is_active(&self) -> bool {
        self.active
    }

    /// Stops the running task (state Interrupted) and switches the manager off.
    pub fn stop(&mut self) {
        self.interrupt(Interruption::UserStop);
    }

    /// Interrupts the running task with a reason and switches the manager off.
    pub fn interrupt(&mut self, reason: Interruption) {
        self.active = false;
        if let Some(e) = self.entries.iter_mut().find(|e| e.state == TaskState::Running) {
            e.task.interrupted();
            e.state = TaskState::Interrupted(reason);
            self.log.push(format!("task {} ({}) interrupted: {reason}", e.id, e.task.name()));
            self.stop_pending = true;
        }
    }

    /// Removes a task; removing the running one stops the robot. Returns whether it existed.
    pub fn remove(&mut self, id: TaskId) -> bool {
        match self.entries.iter().position(|e| e.id == id) {
            Some(i) => {
                if self.entries[i].state == TaskState::Running {
                    self.stop_pending = true;
                }
                let e = self.entries.remove(i);
                self.log.push(format!("task {id} ({}) removed", e.task.name()));
                true
            }
            None => false,
        }
    }

    /// Moves a task to `index` in the queue (clamped to the end). Returns whether it existed.
    pub fn move_to(&mut self, id: TaskId, index: usize) -> bool {
        match self.entries.iter().position(|e| e.id == id) {
            Some(i) => {
                let e = self.entries.remove(i);
                let at = index.min(self.entries.len());
                self.entries.insert(at, e);
                true
            }
            None => false,
        }
    }

    /// Removes every task (stopping the running one) and switches the manager off.
    pub fn clear(&mut self) {
        if self.running().is_some() {
            self.stop_pending = true;
        }
        self.entries.clear();
        self.active = false;
        self.log.push("task list cleared".into());
    }

    /// Whether the running task handles bumps and the IR buffer itself (false when none runs).
    pub fn running_handles_contacts(&self) -> bool {
        self.entries
            .iter()
            .any(|e| e.state == TaskState::Running && e.task.handles_contacts())
    }

    /// Whether the running task drives onto the Home Base on purpose (`Task::expects_dock`).
    pub fn running_expects_dock(&self) -> bool {
        self.entries.iter().any(|e| e.state == TaskState::Running && e.task.expects_dock())
    }

    /// Whether the running task homes onto the Home Base right now (`Task::homing_on_base`).
    pub fn running_homing_on_base(&self) -> bool {
        self.entries.iter().any(|e| e.state == TaskState::Running && e.task.homing_on_base())
    }

    /// Passes "Dock now" to the running task; false when none runs or it cannot.
    pub fn dock_now(&mut self) -> bool {
        self.entries.iter_mut().find(|e| e.state == TaskState::Running).is_some_and(|e| e.task.dock_now())
    }

    /// Id and name of the running task, for log lines.
    pub fn running_name(&self) -> Option<(TaskId, String)> {
        self.entries
            .iter()
            .find(|e| e.state == TaskState::Running)
            .map(|e| (e.id, e.task.name().to_string()))
    }

    pub fn running(&self) -> Option<TaskId> {
        self.entries.iter().find(|e| e.state == TaskState::Running).map(|e| e.id)
    }

    pub fn state(&self, id: TaskId) -> Option<&TaskState> {
        self.entries.iter().find(|e| e.id == id).map(|e| &e.state)
    }

    /// The figures of one task (e.g. weight contributions of the current tick).
    pub fn figures(&self, id: TaskId) -> Option<serde_json::Value> {
        self.entries.iter().find(|e| e.id == id).map(|e| e.task.figures())
    }

    pub fn exploration_map(&self, id: TaskId) -> Option<&crate::maps::exploration::ExplorationMap> {
        self.entries.iter().find(|e| e.id == id).and_then(|e| e.task.exploration_map())
    }

    pub fn list(&self) -> Vec<TaskInfo> {
        self.entries
            .iter()
            .map(|e| TaskInfo {
                id: e.id,
                name: e.task.name().to_string(),
                state: e.state.clone(),
                progress: e.task.progress().clamp(0.0, 1.0),
                figures: e.task.figures(),
            })
            .collect()
    }

    pub fn list_json(&self) -> String {
        serde_json::to_string(&self.list()).unwrap_or_else(|_| "[]".into())
    }

    /// The running task's requests since the last call.
    pub fn take_requests(&mut self) -> Vec<TaskRequest> {
        std::mem::take(&mut self.requests)
    }

    /// Log lines since the last call.
    pub fn take_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    /// One task-manager tick. Returns the running task's wheel speeds; `Some(zero)` once on the tick
    /// a task ends (finished, failed, interrupted, removed) so the robot stops; `None` when idle
    /// (the controller's other drive modes, e.g. the joystick, are free to act).
    pub fn tick(&mut self, ctx: &TaskContext) -> Option<WheelSpeeds> {
        if ctx.emergency_stop && self.running().is_some() {
            self.interrupt(Interruption::EmergencyStop);
        }
        if self.active && self.running().is_none() {
            if let Some(e) = self.entries.iter_mut().find(|e| e.state == TaskState::Waiting) {
                e.state = TaskState::Running;
                self.log.push(format!("task {} ({}) started", e.id, e.task.name()));
            } else {
                // Queue drained: stay on so a task queued later starts by itself.
            }
        }
        let Some(e) = self.entries.iter_mut().find(|e| e.state == TaskState::Running) else {
            return if std::mem::take(&mut self.stop_pending) { Some(ZERO) } else { None };
        };
        self.stop_pending = false;
        // A panicking task must not take the Core down (natively; a wasm build aborts on panic).
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| e.task.tick(ctx)));
        self.requests.extend(e.task.take_requests());
        let outcome = match result {
            Ok(Ok(step)) => Ok(step),
            Ok(Err(err)) => Err(err.to_string()),
            Err(panic) => Err(format!(
                "panicked: {}",
                panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into())
            )),
        };
        match outcome {
            Ok(TaskStep::Drive(w)) => {
                if w.left_mm_s.is_finite() && w.right_mm_s.is_finite() {
                    Some(w)
                } else {
                    let reason = format!("commanded non-finite wheel speeds {w:?}");
                    self.fail(reason);
                    Some(ZERO)
                }
            }
            Ok(TaskStep::Finished) => {
                e.state = TaskState::Finished;
                self.log.push(format!("task {} ({}) finished", e.id, e.task.name()));
                Some(ZERO)
            }
            Err(reason) => {
                self.fail(reason);
                Some(ZERO)
            }
        }
    }

    fn fail(&mut self, reason: String) {
        self.active = false;
        if let Some(e) = self.entries.iter_mut().find(|e| e.state == TaskState::Running) {
            self.log.push(format!("task {} ({}) failed: {reason}; robot stopped", e.id, e.task.name()));
            e.state = TaskState::Failed(reason);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    /// Drives at a fixed speed for `ticks` ticks, then finishes; or fails/panics on a given tick.
    struct Scripted {
        label: &'static str,
        ticks: u32,
        done: u32,
        fail_at: Option<u32>,
        panic_at: Option<u32>,
        speed: f64,
        contacts: bool,
    }
    impl Scripted {
        fn new(label: &'static str, ticks: u32, speed: f64) -> Self {
            Scripted { label, ticks, done: 0, fail_at: None, panic_at: None, speed, contacts: false }
        }
    }
    impl Task for Scripted {
        fn name(&self) -> &str {
            self.label
        }
        fn tick(&mut self, _ctx: &TaskContext) -> Result<TaskStep, TaskError> {
            if self.fail_at == Some(self.done) {
                return Err(TaskError::Failed("scripted failure".into()));
            }
            if self.panic_at == Some(self.done) {
                panic!("scripted panic");
            }
            if self.done >= self.ticks {
                return Ok(TaskStep::Finished);
            }
            self.done += 1;
            Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: self.speed, right_mm_s: self.speed }))
        }
        fn progress(&self) -> f64 {
            self.done as f64 / self.ticks.max(1) as f64
        }
        fn figures(&self) -> serde_json::Value {
            serde_json::json!({ "done": self.done })
        }
        fn handles_contacts(&self) -> bool {
            self.contacts
        }
    }

    fn speed(w: Option<WheelSpeeds>) -> Option<f64> {
        w.map(|w| w.left_mm_s)
    }

    #[test]
    fn runs_tasks_one_at_a_time_in_queue_order() {
        let cfg = Config::new();
        let ctx = TaskContext::new(&cfg);
        let mut m = TaskManager::new();
        let a = m.push(Box::new(Scripted::new("a", 2, 10.0)));
        let b = m.push(Box::new(Scripted::new("b", 1, 20.0)));
        let c = m.push(Box::new(Scripted::new("c", 1, 30.0)));
        // Reorder: c before b.
        assert!(m.move_to(c, 1));
        assert_eq!(m.tick(&ctx), None, "nothing runs before start()");
        m.start();
        let seen: Vec<Option<f64>> = (0..8).map(|_| speed(m.tick(&ctx))).collect();
        assert_eq!(
            seen,
            vec![Some(10.0), Some(10.0), Some(0.0), Some(30.0), Some(0.0), Some(20.0), Some(0.0), None]
        );
        for id in [a, b, c] {
            assert_eq!(m.state(id), Some(&TaskState::Finished));
        }
        // Still active: a task queued now starts by itself.
        m.push(Box::new(Scripted::new("d", 1, 40.0)));
        assert_eq!(speed(m.tick(&ctx)), Some(40.0));
    }

    #[test]
    fn emergency_stop_interrupts_and_nothing_restarts_by_itself() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        let mut m = TaskManager::new();
        let a = m.push(Box::new(Scripted::new("a", 100, 10.0)));
        let b = m.push(Box::new(Scripted::new("b", 100, 20.0)));
        m.start();
        assert_eq!(speed(m.tick(&ctx)), Some(10.0));
        ctx.emergency_stop = true;
        assert_eq!(speed(m.tick(&ctx)), Some(0.0));
        assert_eq!(m.state(a), Some(&TaskState::Interrupted(Interruption::EmergencyStop)));
        ctx.emergency_stop = false;
        assert_eq!(m.tick(&ctx), None);
        assert_eq!(m.state(b), Some(&TaskState::Waiting));
        m.start();
        assert_eq!(speed(m.tick(&ctx)), Some(20.0));
        m.stop();
        assert_eq!(speed(m.tick(&ctx)), Some(0.0));
        assert!(matches!(m.state(b), Some(TaskState::Interrupted(_))));
    }

    #[test]
    fn failing_task_is_marked_failed_robot_stops_next_waits() {
        let cfg = Config::new();
        let ctx = TaskContext::new(&cfg);
        for panics in [false, true] {
            let mut m = TaskManager::new();
            let mut bad = Scripted::new("bad", 10, 50.0);
            if panics {
                bad.panic_at = Some(2);
            } else {
                bad.fail_at = Some(2);
            }
            let a = m.push(Box::new(bad));
            let b = m.push(Box::new(Scripted::new("next", 1, 99.0)));
            m.start();
            assert_eq!(speed(m.tick(&ctx)), Some(50.0));
            assert_eq!(speed(m.tick(&ctx)), Some(50.0));
            assert_eq!(speed(m.tick(&ctx)), Some(0.0), "robot stops on the failing tick");
            match m.state(a) {
                Some(TaskState::Failed(r)) => assert!(r.contains(if panics { "scripted panic" } else { "scripted failure" }), "{r}"),
                other => panic!("expected Failed, got {other:?}"),
            }
            for _ in 0..3 {
                assert_eq!(m.tick(&ctx), None);
            }
            assert_eq!(m.state(b), Some(&TaskState::Waiting));
            assert!(m.take_log().iter().any(|l| l.contains("failed")));
        }
    }

    #[test]
    fn remove_and_clear_stop_the_robot() {
        let cfg = Config::new();
        let ctx = TaskContext::new(&cfg);
        let mut m = TaskManager::new();
        let a = m.push(Box::new(Scripted::new("a", 100, 10.0)));
        m.push(Box::new(Scripted::new("b", 100, 20.0)));
        m.start();
        m.tick(&ctx);
        assert!(m.remove(a));
        assert!(!m.remove(a));
        // The removed running task is gone; the manager is still on, so b starts.
        assert_eq!(speed(m.tick(&ctx)), Some(20.0));
        m.clear();
        assert_eq!(speed(m.tick(&ctx)), Some(0.0));
        assert_eq!(m.tick(&ctx), None);
        assert!(m.list().is_empty());
    }

    #[test]
    fn running_handles_contacts_follows_the_running_task() {
        let cfg = Config::new();
        let ctx = TaskContext::new(&cfg);
        let mut m = TaskManager::new();
        m.push(Box::new(Scripted::new("a", 1, 10.0)));
        m.push(Box::new(Scripted { contacts: true, ..Scripted::new("bouncer", 100, 10.0) }));
        assert!(!m.running_handles_contacts(), "nothing runs yet");
        m.start();
        m.tick(&ctx);
        assert!(!m.running_handles_contacts(), "a scripted task keeps the default (false)");
        m.tick(&ctx); // a finishes
        m.tick(&ctx); // the bouncer starts
        assert_eq!(m.running_name().map(|(_, n)| n), Some("bouncer".to_string()));
        assert!(m.running_handles_contacts());
        m.stop();
        assert!(!m.running_handles_contacts());
    }

    #[test]
    fn list_json_has_state_and_progress() {
        let cfg = Config::new();
        let ctx = TaskContext::new(&cfg);
        let mut m = TaskManager::new();
        m.push(Box::new(Scripted::new("a", 4, 10.0)));
        m.start();
        m.tick(&ctx);
        let v: serde_json::Value = serde_json::from_str(&m.list_json()).unwrap();
        assert_eq!(v[0]["state"], "Running");
        assert_eq!(v[0]["progress"], 0.25);
        assert_eq!(v[0]["name"], "a");
    }
}
