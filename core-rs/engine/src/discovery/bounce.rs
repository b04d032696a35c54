//! Discovery Task (report 5.3.7.5): the classic bounce. Drive straight until a bump or an IR
//! obstacle within range, back off a little after a bump, turn away by the detour angle until the
//! way ahead is free, go on. It finds walls well and, as the report says, soon loops on one path.

use crate::motion::{Plan, SegmentStep, Segment};
use crate::sensing::TaskContext;
use crate::tasks::{Task, TaskError, TaskStep};
use crate::config::keys;
use crate::sensing::Senses;
use crate::maps::exploration::ExplorationMap;
use crate::geometry::Pose;
use crate::kinematics::WheelSpeeds;

/// How near the IR range the controller holds forward motion back (its emergency-stop buffer, with
/// 10 mm to spare), mm; 0 with the emergency stop off. A task that waits for the way ahead to clear
/// must turn from before this, or it asks to go ahead for ever.
pub(crate) fn forward_held_back_within_mm(s: &crate::config::Config) -> f64 {
    if s.bool(keys::EMSS_EMERGENCY_STOP_ENABLED) {
        s.f64(keys::EMSS_IR_EMERGENCY_STOP_BUFFER_MM) + 10.0
    } else {
        0.0
    }
}

/// A back-off ends after this many times the time its distance takes, moved or not. The bumper is at
/// the front only: backing into a chair leg or a table behind stalls the wheels with nothing pressed,
/// and a back-off that waited for its distance reversed into it for the rest of the run (an
/// exploration of aws_small_house stood between a table's legs from 1000 s to 7200 s). Turning on
/// the spot is always possible for a round body.
const BACKUP_TIME_ALLOWANCE: f64 = 2.0;
/// And never less than this, ms (a short distance at full speed still needs the wheels to spin up).
const MIN_BACKUP_MS: f64 = 1000.0;

#[derive(Debug, Clone)]
enum Phase {
    Forward,
    /// Reversing after a bump: where and when it started, and which way to turn afterwards (+1 = left).
    Backup { from: Pose, since_ms: f64, turn_sign: f64 },
    Turn { plan: Plan, turn_sign: f64 },
}

pub struct DiscoveryTask {
    phase: Phase,
    bumps: u32,
    ir_stops: u32,
    turns: u32,
    /// Back-offs that ran out of time before their distance (something behind the robot).
    backups_cut_short: u32,
    path_mm: f64,
    last_pose: Option<Pose>,
    /// Optional limit so a queued discovery can end by itself; `None` runs until stopped.
    max_s: Option<f64>,
    started_ms: Option<f64>,
    elapsed_s: f64,
    /// The bounce steers by its sensors alone, but it keeps the robot's map with the same sensing rules
    /// as the other explorers (tracked pose + IR + bumps) so the three can be scored alike. Built on
    /// the first tick, when the settings (cell size, radius) are known; `None` if they are unusable.
    senses: Option<Senses>,
}

impl DiscoveryTask {
    pub fn new(max_s: Option<f64>) -> Self {
        DiscoveryTask {
            phase: Phase::Forward,
            bumps: 0,
            ir_stops: 0,
            turns: 0,
            backups_cut_short: 0,
            path_mm: 0.0,
            last_pose: None,
            max_s,
            started_ms: None,
            elapsed_s: 0.0,
            senses: None,
        }
    }

    fn turn_plan(detour_deg: f64, sign: f64, speed: f64) -> Plan {
        Plan::new(vec![Segment::Turn { heading_deg: sign * detour_deg, speed_mm_s: speed }])
    }
}

impl Task for DiscoveryTask {
    fn name(&self) -> &str {
        "discovery"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        let s = ctx.settings;
        let start = *self.started_ms.get_or_insert(ctx.now_ms);
        self.elapsed_s = (ctx.now_ms - start) / 1000.0;
        if let Some(last) = self.last_pose {
            self.path_mm += ((ctx.pose.x_mm - last.x_mm).powi(2) + (ctx.pose.y_mm - last.y_mm).powi(2)).sqrt();
        }
        self.last_pose = Some(ctx.pose);
        if self.senses.is_none() {
            self.senses = Senses::new(s.f64(keys::SPLINE_DISCOVERY_GRID_SIZE_MM), s.f64(keys::ROBOT_RADIUS_MM)).ok();
        }
        if let Some(senses) = self.senses.as_mut() {
            // A map update can only fail on a non-finite pose; the bounce itself does not need the map.
            let _ = senses.update(ctx);
        }
        if self.max_s.is_some_and(|m| self.elapsed_s >= m) {
            return Ok(TaskStep::Finished);
        }
        if ctx.wheel_drop {
            return Err(TaskError::Failed("wheel drop: the robot was lifted or hit a cliff".into()));
        }
        let range = s.f64(keys::DISCOVERY_RANGE_MM);
        let detour = s.f64(keys::DISCOVERY_DETOUR_ANGLE_DEG);
        let turn_speed = s.f64(keys::DISCOVERY_TURN_SPEED_MM_S);
        // A range set below the IR stop's buffer would leave the task asking to go ahead forever:
        // turn there too.
        let ir_blocked = ctx.ir_range_mm.is_some_and(|d| d < range.max(forward_held_back_within_mm(s)));
        // Turn away from the bumped side; the IR sees straight ahead, so turn left by default.
        let away = if ctx.bump_left && !ctx.bump_right { -1.0 } else { 1.0 };
        loop {
            match &mut self.phase {
                Phase::Forward => {
                    if ctx.bumped() {
                        self.bumps += 1;
                        self.phase = Phase::Backup { from: ctx.pose, since_ms: ctx.now_ms, turn_sign: away };
                        continue;
                    }
                    if ir_blocked {
                        self.ir_stops += 1;
                        self.turns += 1;
                        self.phase = Phase::Turn { plan: Self::turn_plan(detour, away, turn_speed), turn_sign: away };
                        continue;
                    }
                    let v = s.f64(keys::DISCOVERY_SPEED_MM_S);
                    // Ease off as the IR reading closes in so the stop at `range` is gentle.
                    let v = match ctx.ir_range_mm {
                        Some(d) => v.min(((d - range) * 2.0).max(50.0)),
                        None => v,
                    };
                    return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: v, right_mm_s: v }));
                }
                Phase::Backup { from, since_ms, turn_sign } => {
                    let moved = ((ctx.pose.x_mm - from.x_mm).powi(2) + (ctx.pose.y_mm - from.y_mm).powi(2)).sqrt();
                    let backup_mm = s.f64(keys::DISCOVERY_BACKUP_MM);
                    let v = turn_speed;
                    let allowed_ms = (BACKUP_TIME_ALLOWANCE * backup_mm / v.max(1.0) * 1000.0).max(MIN_BACKUP_MS);
                    if moved >= backup_mm || ctx.now_ms - *since_ms >= allowed_ms {
                        // Out of time short of the distance: something behind the robot.
                        self.backups_cut_short += u32::from(moved < backup_mm);
                        let sign = *turn_sign;
                        self.turns += 1;
                        self.phase = Phase::Turn { plan: Self::turn_plan(detour, sign, turn_speed), turn_sign: sign };
                        continue;
                    }
                    return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -v, right_mm_s: -v }));
                }
                Phase::Turn { plan, turn_sign } => match plan.tick(&ctx.pose, s) {
                    SegmentStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                    SegmentStep::Done => {
                        if ir_blocked || ctx.bumped() {
                            // Still not free: keep turning the same way.
                            let sign = *turn_sign;
                            self.turns += 1;
                            self.phase = Phase::Turn { plan: Self::turn_plan(detour, sign, turn_speed), turn_sign: sign };
                            continue;
                        }
                        self.phase = Phase::Forward;
                        continue;
                    }
                },
            }
        }
    }

    fn progress(&self) -> f64 {
        match self.max_s {
            Some(m) if m > 0.0 => (self.elapsed_s / m).clamp(0.0, 1.0),
            _ => 0.0,
        }
    }

    fn handles_contacts(&self) -> bool {
        // Bouncing off walls is the task: it backs off and turns by itself after a bump.
        true
    }

    fn figures(&self) -> serde_json::Value {
        serde_json::json!({
            "bumps": self.bumps,
            "ir_stops": self.ir_stops,
            "turns": self.turns,
            "backups_cut_short": self.backups_cut_short,
            "tracked_path_mm": self.path_mm,
            "elapsed_s": self.elapsed_s,
        })
    }

    fn exploration_map(&self) -> Option<&ExplorationMap> {
        self.senses.as_ref().map(|s| &s.map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::kinematics::exact_step;

    /// Ideal loop in a square box 0..4000 mm with a perfect forward IR and a bumper that trips at
    /// contact; the robot must never get its body through a wall.
    #[test]
    fn bounces_inside_a_box_without_leaving_it() {
        let cfg = Config::new();
        let mut t = DiscoveryTask::new(Some(300.0));
        let mut pose = Pose { x_mm: 2000.0, y_mm: 2000.0, heading_deg: 20.0 };
        let mut cmd = WheelSpeeds::default();
        let (lo, hi, r) = (0.0, 4000.0, 165.0);
        let mut min_clear = f64::MAX;
        for k in 0..20000 {
            let next = exact_step(pose, cmd, 15.0, 258.0);
            // A wall stops the body: refuse the step (as the emulator's collision does).
            let blocked = next.x_mm - r < lo || next.x_mm + r > hi || next.y_mm - r < lo || next.y_mm + r > hi;
            if !blocked {
                pose = next;
            } else {
                pose.heading_deg = next.heading_deg;
            }
            let clear = (pose.x_mm - lo).min(hi - pose.x_mm).min(pose.y_mm - lo).min(hi - pose.y_mm) - r;
            min_clear = min_clear.min(clear);
            let f = crate::geometry::forward(pose.heading_deg);
            let tx = if f.x > 1e-9 { (hi - pose.x_mm) / f.x } else if f.x < -1e-9 { (lo - pose.x_mm) / f.x } else { f64::MAX };
            let ty = if f.y > 1e-9 { (hi - pose.y_mm) / f.y } else if f.y < -1e-9 { (lo - pose.y_mm) / f.y } else { f64::MAX };
            let ir = tx.min(ty) - r;
            let mut ctx = crate::tasks::TaskContext::new(&cfg);
            ctx.now_ms = k as f64 * 15.0;
            ctx.dt_ms = 15.0;
            ctx.pose = pose;
            ctx.ir_range_mm = if ir < 800.0 { Some(ir) } else { None };
            ctx.bump_left = blocked;
            ctx.bump_right = blocked;
            match t.tick(&ctx).unwrap() {
                TaskStep::Drive(w) => cmd = w,
                TaskStep::Finished => break,
            }
        }
        assert!(min_clear >= -1e-9, "body crossed a wall by {min_clear}");
        let f = t.figures();
        assert!(f["ir_stops"].as_u64().unwrap_or(0) >= 5, "{f}");
        assert!(f["tracked_path_mm"].as_f64().unwrap_or(0.0) > 10000.0, "{f}");
    }

    /// Bumped at the front with something right behind: reversing moves nothing (a Create has no
    /// bumper at the back; its wheels just stall). The back-off must give up and turn.
    #[test]
    fn a_back_off_blocked_from_behind_ends_in_a_turn() {
        let cfg = Config::new();
        let mut t = DiscoveryTask::new(None);
        let pose = Pose { x_mm: 1000.0, y_mm: 1000.0, heading_deg: 90.0 };
        let mut reversing_ticks = 0;
        let mut turned = false;
        for k in 0..2000 {
            let mut ctx = crate::tasks::TaskContext::new(&cfg);
            ctx.now_ms = k as f64 * 15.0;
            ctx.dt_ms = 15.0;
            ctx.pose = pose;
            ctx.bump_left = k == 1;
            let TaskStep::Drive(w) = t.tick(&ctx).unwrap() else { panic!("the bounce runs until stopped") };
            if w.left_mm_s < 0.0 && w.right_mm_s < 0.0 {
                reversing_ticks += 1;
            } else if k > 1 && (w.left_mm_s - w.right_mm_s).abs() > 1.0 {
                turned = true;
                break;
            }
        }
        assert!(turned, "never turned after {reversing_ticks} ticks of reversing into the obstacle behind");
        let allowed_ticks = (MIN_BACKUP_MS / 15.0).ceil() as usize + 1;
        assert!(reversing_ticks <= allowed_ticks, "reversed {reversing_ticks} ticks, at most {allowed_ticks}");
        assert_eq!(t.figures()["backups_cut_short"], 1);
    }
}
