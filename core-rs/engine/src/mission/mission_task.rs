//! The mission: explore, go home, charge, carry on.
//!
//! It runs an exploration task (Spline Discovery by default) and keeps the robot alive. Every few
//! seconds it plans the way home on the robot's map and prices it: path length × the measured
//! consumption per metre × `battery.return_margin`, plus `battery.reserve_percent` of the capacity.
//! When the charge left would not cover that, it pauses the exploration (keeping its state and map),
//! docks, waits on the contacts until `battery.resume_percent`, undocks (Safe, back off, turn) and
//! resumes it. Done exploring, it docks and stays there charging (or, with more passes, charges and
//! explores afresh). Odometry drifts with distance, so it also docks every `mission.anchor_every_m`
//! to re-anchor the pose on the base (touch and go unless the charge is low). A dock that fails is
//! tried again from where the robot then is, `DOCK_RETRIES` times, before the mission fails with the
//! robot stopped — unless the dock was only to re-anchor the pose: then the charge is not short, so it
//! explores on and tries again one `mission.anchor_every_m` later (once whatever the charge; again
//! only while the charge is at least `mission.anchor_charge_below_percent`, so a base it cannot find
//! ends the mission while the charge left can still stop it safely, never stranded). The paused exploration still sees every tick (`Task::observe`), so its map grows on
//! the way home too.

use super::dock::DockTask;
use super::route::DistanceEstimate;
use crate::config::keys;
use crate::discovery::planner::Work;
use crate::geometry::{forward, heading_difference_deg, Pose};
use crate::kinematics::WheelSpeeds;
use crate::maps::exploration::ExplorationMap;
use crate::tasks::{Task, TaskContext, TaskError, TaskRequest, TaskStep};
use nalgebra::Vector2;
use serde::Serialize;

/// Fresh docking tries after a failed one, before the mission gives up.
const DOCK_RETRIES: u32 = 2;
/// Re-anchoring docks in a row whose every try failed that the mission explores on from whatever
/// the charge (more while the charge is at least `mission.anchor_charge_below_percent`).
const ANCHOR_GIVE_UPS_IN_ROW: u32 = 1;
/// How often the way home is re-priced, ms.
const PRICE_EVERY_MS: f64 = 5000.0;
/// Planning work per tick for pricing the way home (on top of the exploration's own).
const PRICE_BUDGET: u64 = 6000;
/// Undocking: back this far off the contacts, mm, then turn this much, degrees.
const UNDOCK_BACK_MM: f64 = 450.0;
const UNDOCK_TURN_DEG: f64 = 180.0;
const UNDOCK_MM_S: f64 = 120.0;
/// The longest the backing off (3.75 s free) and the turn (about 4 s free) may take before the
/// mission goes on exploring from where the robot is, ms.
const UNDOCK_BACK_LIMIT_MS: f64 = 10_000.0;
const UNDOCK_TURN_LIMIT_MS: f64 = 15_000.0;
/// Wait for the robot to report Safe after asking for control, ms, before backing off anyway.
const TAKE_CONTROL_WAIT_MS: f64 = 1500.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionPhase {
    Exploring,
    Returning,
    Docking,
    Charging,
    Undocking,
    Done,
    Failed,
}

impl MissionPhase {
    pub fn name(self) -> &'static str {
        match self {
            MissionPhase::Exploring => "exploring",
            MissionPhase::Returning => "returning",
            MissionPhase::Docking => "docking",
            MissionPhase::Charging => "charging",
            MissionPhase::Undocking => "undocking",
            MissionPhase::Done => "done",
            MissionPhase::Failed => "failed",
        }
    }
}

/// One entry of the phase history: `{phase, start_s, end_s}` in mission time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhaseSpan {
    pub phase: MissionPhase,
    pub start_s: f64,
    pub end_s: Option<f64>,
}

/// Why the mission goes home.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Why {
    /// The battery: charge to `battery.resume_percent`.
    Battery,
    /// Re-anchor the drifting pose (`mission.anchor_every_m`): touch and go unless the charge is low.
    Anchor,
    /// The exploration is over (or the user said "Dock now"): charge, then as the passes say.
    Last,
}

enum State {
    Exploring,
    Docking { dock: Box<DockTask>, why: Why },
    Charging { why: Why },
    /// `back`: where and when (ms) the backing off began; `turn`: the last heading and when the turn
    /// began (each step has a time limit).
    Undocking { asked_ms: f64, back: Option<(Vector2<f64>, f64)>, turn: Option<(f64, f64)>, turned_deg: f64 },
    Done(String),
    Failed(String),
}

/// Makes a fresh exploration task for each pass.
pub type ExploreFactory = Box<dyn Fn() -> Result<Box<dyn Task>, TaskError>>;

pub struct MissionTask {
    explore: Box<dyn Task>,
    make_explore: ExploreFactory,
    /// Exploration passes to run (0: until stopped) and passes begun.
    passes: u32,
    pass: u32,
    state: State,
    started_ms: Option<f64>,
    phases: Vec<PhaseSpan>,
    docks: u32,
    dock_attempts: u32,
    charge_cycles: u32,
    /// The priced way home: its length, mm, and when it was priced.
    home_mm: Option<f64>,
    pricing: Option<DistanceEstimate>,
    priced_ms: f64,
    next_return_s: Option<f64>,
    dock_requested: bool,
    requests: Vec<TaskRequest>,
    battery_min_percent: Option<f64>,
    /// Tracked distance driven since the last dock, mm, and where it was last measured from.
    since_anchor_mm: f64,
    last_pos: Option<Vector2<f64>>,
    anchor_docks: u32,
    /// Arrivals on the contacts the exploration drove onto (no Dock task), re-anchored all the same.
    chance_anchors: u32,
    /// Re-anchoring docks given up (every try failed) and explored on from: in all, and since the last dock.
    anchors_given_up: u32,
    anchors_given_up_in_row: u32,
    /// Docks made because the charge no longer covered the way home (or on "Dock now").
    battery_docks: u32,
    /// Failed docking tries since the last dock.
    dock_failures: u32,
    /// Every dock's spoiled approaches by reason, and every failed dock's reason.
    misses: std::collections::BTreeMap<String, u32>,
    /// Each dock: when (mission s), whether the Dock task measured the centre line for it, and how many
    /// of its measurements gave up.
    dock_log: Vec<(f64, bool, u32)>,
}

impl MissionTask {
    /// A mission running `passes` exploration passes (0: until stopped), each a task from `make`.
    pub fn new(make: ExploreFactory, passes: u32) -> Result<Self, TaskError> {
        Ok(MissionTask {
            explore: make()?,
            make_explore: make,
            passes,
            pass: 1,
            state: State::Exploring,
            started_ms: None,
            phases: Vec::new(),
            docks: 0,
            dock_attempts: 0,
            charge_cycles: 0,
            home_mm: None,
            pricing: None,
            priced_ms: f64::NEG_INFINITY,
            next_return_s: None,
            dock_requested: false,
            requests: Vec::new(),
            battery_min_percent: None,
            since_anchor_mm: 0.0,
            last_pos: None,
            anchor_docks: 0,
            chance_anchors: 0,
            anchors_given_up: 0,
            anchors_given_up_in_row: 0,
            battery_docks: 0,
            dock_failures: 0,
            misses: std::collections::BTreeMap::new(),
            dock_log: Vec::new(),
        })
    }

    pub fn phase(&self) -> MissionPhase {
        match &self.state {
            State::Exploring => MissionPhase::Exploring,
            State::Docking { dock, .. } => match dock.phase() {
                super::dock::DockPhase::Route => MissionPhase::Returning,
                _ => MissionPhase::Docking,
            },
            State::Charging { .. } => MissionPhase::Charging,
            State::Undocking { .. } => MissionPhase::Undocking,
            State::Done(_) => MissionPhase::Done,
            State::Failed(_) => MissionPhase::Failed,
        }
    }

    fn t_s(&self, ctx: &TaskContext) -> f64 {
        (ctx.now_ms - self.started_ms.unwrap_or(ctx.now_ms)) / 1000.0
    }

    /// Records the phase history when the phase changed.
    fn note_phase(&mut self, ctx: &TaskContext) {
        let now = self.phase();
        let t = self.t_s(ctx);
        if self.phases.last().is_none_or(|p| p.phase != now) {
            if let Some(p) = self.phases.last_mut() {
                p.end_s = Some(t);
            }
            self.phases.push(PhaseSpan { phase: now, start_s: t, end_s: None });
        }
    }

    /// Re-prices the way home every `PRICE_EVERY_MS`, sliced over ticks.
    fn price_way_home(&mut self, ctx: &TaskContext, approach: Vector2<f64>) {
        if self.explore.planning() {
            // The exploration may spend its whole planning budget this tick: price on another.
            return;
        }
        if let Some(job) = self.pricing.as_mut() {
            let mut work = Work::new(PRICE_BUDGET);
            if let Some(mm) = job.step(&mut work, approach) {
                self.home_mm = Some(mm);
                self.pricing = None;
            }
            return;
        }
        if ctx.now_ms - self.priced_ms < PRICE_EVERY_MS {
            return;
        }
        self.priced_ms = ctx.now_ms;
        match ctx.robot_map.filter(|m| m.bounds().is_some()) {
            Some(map) => self.pricing = Some(DistanceEstimate::new(map, ctx.pose, approach, ctx.settings.f64(keys::ROBOT_RADIUS_MM))),
            None => self.home_mm = Some((approach - Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm)).norm() * 1.5),
        }
    }

    /// Whether the charge left no longer covers the way home with its margin and reserve.
    fn must_go_home(&mut self, ctx: &TaskContext, base: Pose) -> bool {
        let approach = Vector2::new(base.x_mm, base.y_mm) + forward(base.heading_deg) * super::dock::APPROACH_MM;
        self.price_way_home(ctx, approach);
        let Some(b) = ctx.battery else { return false };
        let here = (approach - Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm)).norm();
        // Never price the way below the straight line (the map's path may be stale).
        let path_mm = self.home_mm.unwrap_or(here * 1.5).max(here);
        let s = ctx.settings;
        let needed = b.needed_for_mah(path_mm, s.f64(keys::BATTERY_RETURN_MARGIN), s.f64(keys::BATTERY_RESERVE_PERCENT));
        self.next_return_s = (b.current_ma < -1.0).then(|| ((b.charge_mah - needed) / -b.current_ma * 3600.0).max(0.0));
        b.charge_mah <= needed
    }

    fn start_docking(&mut self, why: Why) {
        self.state = State::Docking { dock: Box::new(DockTask::new()), why };
    }

    fn step(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        let Some(base) = ctx.home_base else {
            return Err(TaskError::Failed("no Home Base known: set home_base.pose (x_mm,y_mm,heading_deg) or start the robot on the base".into()));
        };
        for _ in 0..3 {
            match &mut self.state {
                State::Exploring => {
                    if ctx.on_home_base() {
                        // Started (or left) on the contacts: charge first if needed, else leave.
                        // Having driven there (the exploration's way crossed the base), the arrival
                        // fixes the pose as a dock does: the contacts close only in the docked pose.
                        if self.since_anchor_mm > 0.0 {
                            self.requests.push(TaskRequest::Reanchor(super::reanchor_pose(base, ctx.pose.heading_deg, None)));
                            self.since_anchor_mm = 0.0;
                            self.chance_anchors += 1;
                        }
                        self.state = State::Charging { why: Why::Battery };
                        continue;
                    }
                    let anchor_every_mm = ctx.settings.f64(keys::MISSION_ANCHOR_EVERY_M) * 1000.0;
                    if std::mem::take(&mut self.dock_requested) || self.must_go_home(ctx, base) {
                        self.start_docking(Why::Battery);
                        continue;
                    }
                    if anchor_every_mm > 0.0 && self.since_anchor_mm >= anchor_every_mm {
                        self.start_docking(Why::Anchor);
                        continue;
                    }
                    match self.explore.tick(ctx)? {
                        TaskStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                        TaskStep::Finished => {
                            self.start_docking(Why::Last);
                            continue;
                        }
                    }
                }
                State::Docking { dock, why } => {
                    let why = *why;
                    self.explore.observe(ctx)?;
                    let step = dock.tick(ctx);
                    self.requests.extend(dock.take_requests());
                    if step.is_err() || matches!(step, Ok(TaskStep::Finished)) {
                        for (why, n) in &dock.misses {
                            *self.misses.entry(format!("missed: {why}")).or_default() += n;
                        }
                        if let Err(e) = &step {
                            *self.misses.entry(format!("failed: {e}")).or_default() += 1;
                        }
                    }
                    match step {
                        Ok(TaskStep::Drive(w)) => return Ok(TaskStep::Drive(w)),
                        Ok(TaskStep::Finished) => {
                            self.docks += 1;
                            self.dock_log.push(((ctx.now_ms - self.started_ms.unwrap_or(ctx.now_ms)) / 1000.0, dock.line_measured(), dock.line_tries()));
                            self.dock_failures = 0;
                            self.anchors_given_up_in_row = 0;
                            self.dock_attempts += dock.attempts;
                            self.since_anchor_mm = 0.0;
                            match why {
                                Why::Anchor => self.anchor_docks += 1,
                                Why::Battery => self.battery_docks += 1,
                                Why::Last => {}
                            }
                            self.state = State::Charging { why };
                        }
                        Err(e) => {
                            self.dock_attempts += dock.attempts;
                            self.dock_failures += 1;
                            if self.dock_failures <= DOCK_RETRIES {
                                // From wherever the failed try left the robot: the way home is planned anew.
                                self.start_docking(why);
                            } else if why == Why::Anchor
                                && (self.anchors_given_up_in_row < ANCHOR_GIVE_UPS_IN_ROW
                                    || ctx.battery.is_some_and(|b| b.percent >= ctx.settings.f64(keys::MISSION_ANCHOR_CHARGE_BELOW_PERCENT)))
                            {
                                // Only the pose's re-anchoring failed, and the battery did not ask for
                                // it: losing the mission for it would waste the charge left. Exploring
                                // on takes the robot elsewhere (a drifted pose often has it searching
                                // the wrong side of a wall), and the next re-anchoring looks again from
                                // there. Past the first in a row only while the charge is at least
                                // `mission.anchor_charge_below_percent`: an unanchored pose keeps
                                // drifting, and the way home the battery will need must still be found.
                                self.anchors_given_up += 1;
                                self.anchors_given_up_in_row += 1;
                                self.dock_failures = 0;
                                self.since_anchor_mm = 0.0;
                                self.explore.resumed(ctx);
                                self.state = State::Exploring;
                            } else {
                                self.state = State::Failed(format!("docking failed {} times; the last: {e}", self.dock_failures));
                            }
                        }
                    }
                }
                State::Charging { why } => {
                    let why = *why;
                    let b = ctx.battery;
                    if !ctx.on_home_base() {
                        // Knocked off the contacts (or never on them): dock again.
                        self.start_docking(why);
                        continue;
                    }
                    let resume = ctx.settings.f64(keys::BATTERY_RESUME_PERCENT);
                    let resume = if why == Why::Anchor && b.is_some_and(|b| b.percent >= ctx.settings.f64(keys::MISSION_ANCHOR_CHARGE_BELOW_PERCENT)) {
                        0.0 // re-anchored with charge to spare: carry on at once
                    } else {
                        resume
                    };
                    if why != Why::Last && b.is_some_and(|b| b.percent >= resume) {
                        self.requests.push(TaskRequest::TakeControl);
                        self.state = State::Undocking { asked_ms: ctx.now_ms, back: None, turn: None, turned_deg: 0.0 };
                        continue;
                    }
                    return Ok(TaskStep::Drive(WheelSpeeds::default()));
                }
                State::Undocking { asked_ms, back, turn, turned_deg } => {
                    self.explore.observe(ctx)?;
                    let in_control = matches!(ctx.oi_mode, Some(emss_oi::OiMode::Safe | emss_oi::OiMode::Full));
                    if !in_control {
                        if ctx.now_ms - *asked_ms > TAKE_CONTROL_WAIT_MS {
                            // The request may have been lost: ask again.
                            *asked_ms = ctx.now_ms;
                            self.requests.push(TaskRequest::TakeControl);
                        }
                        return Ok(TaskStep::Drive(WheelSpeeds::default()));
                    }
                    let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
                    let (start, backing_since) = *back.get_or_insert((here, ctx.now_ms));
                    // The Create has no bumper behind: something there stops the wheels without a
                    // word, and backing on would hold the robot in Safe, off the contacts, until
                    // the battery is flat. So each step has a time limit, then the next one.
                    let backed_long_enough = ctx.now_ms - backing_since > UNDOCK_BACK_LIMIT_MS;
                    if (here - start).norm() < UNDOCK_BACK_MM && turn.is_none() && !backed_long_enough {
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -UNDOCK_MM_S, right_mm_s: -UNDOCK_MM_S }));
                    }
                    let (last_heading, turning_since) = turn.get_or_insert((ctx.pose.heading_deg, ctx.now_ms));
                    *turned_deg += heading_difference_deg(*last_heading, ctx.pose.heading_deg).abs();
                    *last_heading = ctx.pose.heading_deg;
                    if *turned_deg < UNDOCK_TURN_DEG - 2.0 && ctx.now_ms - *turning_since <= UNDOCK_TURN_LIMIT_MS {
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -100.0, right_mm_s: 100.0 }));
                    }
                    self.explore.resumed(ctx);
                    self.state = State::Exploring;
                    return Ok(TaskStep::Drive(WheelSpeeds::default()));
                }
                State::Done(_) => return Ok(TaskStep::Finished),
                State::Failed(r) => return Err(TaskError::Failed(r.clone())),
            }
        }
        Ok(TaskStep::Drive(WheelSpeeds::default()))
    }
}

impl Task for MissionTask {
    fn name(&self) -> &str {
        "mission"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.started_ms.get_or_insert(ctx.now_ms);
        if let Some(b) = ctx.battery {
            self.battery_min_percent = Some(self.battery_min_percent.map_or(b.percent, |m| m.min(b.percent)));
        }
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        if let Some(p) = self.last_pos.replace(here) {
            // A re-anchor jumps the tracked pose; a jump is not driving.
            let d = (here - p).norm();
            if d < 100.0 {
                self.since_anchor_mm += d;
            }
        }
        let entering = matches!(self.state, State::Charging { .. });
        let step = self.step(ctx);
        if !entering && matches!(self.state, State::Charging { .. }) {
            self.charge_cycles += 1;
        }
        if let State::Charging { why: Why::Last } = self.state {
            if self.passes != 0 && self.pass >= self.passes {
                // Explored and docked: the mission stays on the contacts, charging; it is complete.
                if ctx.on_home_base() {
                    self.state = State::Done(format!("explored ({} pass{}); docked on the Home Base and charging", self.pass, if self.pass == 1 { "" } else { "es" }));
                }
            } else {
                // Another pass: charge like any stop on the base, then explore afresh.
                match (self.make_explore)() {
                    Ok(t) => {
                        self.explore = t;
                        self.pass += 1;
                        self.state = State::Charging { why: Why::Battery };
                    }
                    Err(e) => self.state = State::Failed(format!("next pass: {e}")),
                }
            }
        }
        self.note_phase(ctx);
        step
    }

    fn progress(&self) -> f64 {
        match self.state {
            State::Done(_) => 1.0,
            _ => self.explore.progress() * 0.95,
        }
    }

    fn figures(&self) -> serde_json::Value {
        serde_json::json!({
            "phase": self.phase().name(),
            "explore_task": self.explore.name(),
            "pass": self.pass,
            "passes": self.passes,
            "docks": self.docks,
            "anchor_docks": self.anchor_docks,
            "chance_anchors": self.chance_anchors,
            "anchors_given_up": self.anchors_given_up,
            "battery_docks": self.battery_docks,
            "driven_since_dock_m": self.since_anchor_mm / 1000.0,
            "dock_attempts": self.dock_attempts,
            "dock_misses": self.misses,
            "dock_log": self.dock_log,
            "cycles": self.charge_cycles,
            "next_return_s": self.next_return_s,
            "home_path_mm": self.home_mm,
            "battery_min_percent": self.battery_min_percent,
            "phases": self.phases,
            "explore": self.explore.figures(),
            "dock": match &self.state { State::Docking { dock, .. } => Some(dock.figures()), _ => None },
            "finished_reason": match &self.state { State::Done(r) => Some(r.clone()), _ => None },
            "reason": match &self.state { State::Failed(r) => Some(r.clone()), _ => None },
        })
    }

    fn interrupted(&mut self) {
        self.explore.interrupted();
    }

    fn exploration_map(&self) -> Option<&ExplorationMap> {
        self.explore.exploration_map()
    }

    fn handles_contacts(&self) -> bool {
        true
    }

    fn expects_dock(&self) -> bool {
        true
    }

    fn homing_on_base(&self) -> bool {
        matches!(&self.state, State::Docking { dock, .. } if dock.homing_on_base())
    }

    fn dock_now(&mut self) -> bool {
        if matches!(self.state, State::Exploring) {
            self.dock_requested = true;
        }
        true
    }

    fn take_requests(&mut self) -> Vec<TaskRequest> {
        std::mem::take(&mut self.requests)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::power::BatteryView;

    /// An exploration that drives straight on and never ends.
    struct Onward;
    impl Task for Onward {
        fn name(&self) -> &str {
            "onward"
        }
        fn tick(&mut self, _: &TaskContext) -> Result<TaskStep, TaskError> {
            Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: 200.0, right_mm_s: 200.0 }))
        }
        fn progress(&self) -> f64 {
            0.0
        }
        fn figures(&self) -> serde_json::Value {
            serde_json::json!({})
        }
    }

    fn battery(on_home_base: bool) -> BatteryView {
        BatteryView {
            percent: 90.0,
            charge_mah: 2700.0,
            capacity_mah: 3000.0,
            voltage_mv: 15_000.0,
            current_ma: -500.0,
            temperature_c: 25.0,
            charging_state: emss_oi::ChargingState::NotCharging,
            on_home_base,
            internal_charger: false,
            time_left_s: None,
            mah_per_m: 1.5,
            consumption_measured: false,
        }
    }

    #[test]
    fn driving_onto_the_contacts_while_exploring_re_anchors_the_pose_as_a_dock_does() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        let base = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        ctx.home_base = Some(base);
        ctx.battery = Some(battery(false));
        let mut m = MissionTask::new(Box::new(|| Ok(Box::new(Onward) as Box<dyn Task>)), 0).unwrap();
        // Exploring a few metres, the tracked pose drifted 300 mm and 7° by the time it crosses the base.
        for i in 0..100 {
            ctx.now_ms = f64::from(i) * 15.0;
            ctx.pose = Pose { x_mm: 3000.0 - f64::from(i) * 28.0, y_mm: 300.0, heading_deg: 187.0 };
            m.tick(&ctx).unwrap();
        }
        assert!(m.take_requests().is_empty());
        ctx.battery = Some(battery(true));
        ctx.now_ms += 15.0;
        m.tick(&ctx).unwrap();
        let reqs = m.take_requests();
        let anchor = reqs.iter().find_map(|r| match r {
            TaskRequest::Reanchor(p) => Some(*p),
            _ => None,
        });
        let p = anchor.expect("a re-anchor request");
        let docked = super::super::docked_pose_at(base);
        assert!((p.x_mm - docked.x_mm).hypot(p.y_mm - docked.y_mm) < 1e-9, "{p:?}");
        assert!(crate::geometry::heading_difference_deg(187.0, p.heading_deg).abs() < 1e-9, "the tracked heading, within the play, is kept: {p:?}");
        assert_eq!(m.figures()["chance_anchors"], 1);
        assert_eq!(m.phase(), MissionPhase::Charging);
    }

    #[test]
    fn starting_on_the_contacts_is_not_an_arrival() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        ctx.home_base = Some(Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 });
        ctx.battery = Some(battery(true));
        ctx.pose = super::super::docked_pose_at(ctx.home_base.unwrap());
        let mut m = MissionTask::new(Box::new(|| Ok(Box::new(Onward) as Box<dyn Task>)), 0).unwrap();
        m.tick(&ctx).unwrap();
        assert!(!m.take_requests().iter().any(|r| matches!(r, TaskRequest::Reanchor(_))));
        assert_eq!(m.figures()["chance_anchors"], 0);
    }
}
