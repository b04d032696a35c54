//! Spline Navigation Task (report 5.3.7.4, Code 5-13): follow the wheel splines through the
//! navigation points.
//!
//! As in the report: an optional alignment turn before starting (SPLINENAVIGATIONTASK_ALIGN_ROBOT_
//! WITH_SPLINE), then the planned wheel speeds tick by tick; when done the points are reset, or the
//! tick offset kept (SPLINENAVIGATIONTASK_RESET_NAV_POINTS_WHEN_DONE).
//!
//! Better than the report (its NAVIGATION_DYNAMIC_SPLINE_NODE_ADJUST idea): the planned wheel
//! speeds are only the feed-forward. Every tick the tracked pose is compared with where the plan's
//! wheel node says the robot should be at that moment, and a trajectory-tracking law (Kanayama et al.
//! 1990: v = v_r·cos eθ + k_x·e_x, ω = ω_r + v_r·(k_y·e_y + k_θ·sin eθ), errors in the robot frame)
//! pulls it back onto the curve, so a slipping wheel or a late command does not let it wander off.
//! And when the IR sees an obstacle on the curve ahead inside the critical area, the rest of the path
//! is re-planned from the robot's pose through a detour point beside the obstacle.

use crate::motion::{limit_keep_ratio, Plan, Segment, SegmentStep};
use super::{Task, TaskContext, TaskError, TaskStep};
use crate::config::{keys, Config};
use crate::geometry::{forward, heading_difference_deg, left_of, Pose};
use crate::kinematics::WheelSpeeds;
use crate::navigation::{NavKernel, NavigationSettings, WheelSpeedStep, WheelSplines};
use nalgebra::Vector2;

/// Tracking gains (see the module comment): per second, per mm², per mm.
const K_X_PER_S: f64 = 2.0;
const K_Y_PER_MM2: f64 = 3.0e-5;
const K_THETA_PER_MM: f64 = 0.012;
/// Re-plans allowed per task, and the pause between two, so a wall at the end of the path cannot
/// make the robot re-plan forever.
const MAX_REPLANS: u32 = 6;
const REPLAN_COOLDOWN_MS: f64 = 1500.0;
/// How far beside an obstacle the detour point goes, beyond the robot's radius.
const DETOUR_CLEARANCE_MM: f64 = 250.0;
/// An obstacle counts as on the curve when the planned centre passes closer than radius + this.
const OBSTACLE_MARGIN_MM: f64 = 10.0;
/// An obstacle seen this close (from the bumper) leaves no room to curve away from it: the robot turns
/// on the spot toward the detour first when the new curve starts more than `DETOUR_TURN_FIRST_DEG` off
/// its heading. A short-range sensor (the Create 2's light bumper sees 150 mm) always gets here.
const DETOUR_CLOSE_MM: f64 = 200.0;
const DETOUR_TURN_FIRST_DEG: f64 = 20.0;
/// A way point counts as passed when the plan's reference comes this close.
const PASSED_MM: f64 = 15.0;

enum Phase {
    Start,
    Align(Plan),
    Follow { t0_ms: f64 },
    Done,
}

pub struct SplineNavigationTask {
    /// The user's way points still ahead.
    points: Vec<Vector2<f64>>,
    total_points: usize,
    speed_mm_s: Option<f64>,
    splines: Option<WheelSplines>,
    phase: Phase,
    tick: u32,
    replans: u32,
    last_replan_ms: f64,
    /// Largest |tracked − reference| distance seen, mm.
    max_tracking_error_mm: f64,
    last_tracking_error_mm: f64,
    max_command_mm_s: f64,
    nav_points_reset: bool,
    kept_tick_offset: Option<u32>,
    /// Detour points waiting for the turn on the spot that comes before them (see `DETOUR_CLOSE_MM`).
    pending_detour: Vec<Vector2<f64>>,
    last_reference: Option<Pose>,
    /// Plan the wheel ticks only as far as they are driven (`WheelSplines::build_lazy`).
    lazy_plan: bool,
}

/// The navigation settings the Spline Navigation task plans with (and the editor's curve preview
/// shows): `speed_mm_s` overrides `navigation.target_speed_mm_s`. The task picks the tick from
/// elapsed time at the fixed interval, so the plan never re-plans for a jittery interval
/// (`dynamic_interval` off, the report's NAVIGATION_DYNAMIC_INTERVAL_* are not settings here).
pub fn navigation_settings(s: &Config, speed_mm_s: Option<f64>, start: Option<Pose>) -> NavigationSettings {
    NavigationSettings {
        target_speed_mm_s: speed_mm_s.unwrap_or_else(|| s.f64(keys::NAV_TARGET_SPEED_MM_S)),
        interval_ms: s.i64(keys::SPLINE_NAV_INTERVAL_MS) as f64,
        wheel_offset_mm: s.f64(keys::ROBOT_WHEEL_OFFSET_MM),
        max_wheel_speed_mm_s: s.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S),
        kernel: NavKernel::from_name(s.choice(keys::NAV_POINTS_KERNEL)).unwrap_or_default(),
        chord_length: s.bool(keys::NAV_CHORD_LENGTH),
        dynamic_interval: false,
        auto_start_points: s.bool(keys::NAV_AUTO_START_POINTS),
        start_pose: start,
        tick_offset: 0,
        ..NavigationSettings::default()
    }
}

impl SplineNavigationTask {
    /// `speed_mm_s: None` uses `navigation.target_speed_mm_s`.
    pub fn new(points_mm: Vec<Vector2<f64>>, speed_mm_s: Option<f64>) -> Result<Self, TaskError> {
        if points_mm.is_empty() {
            return Err(TaskError::BadParameter {
                name: "nav".into(),
                value: "no points".into(),
                allowed: "at least one navigation point".into(),
            });
        }
        if let Some(p) = points_mm.iter().find(|p| !(p.x.is_finite() && p.y.is_finite())) {
            return Err(TaskError::BadParameter { name: "nav".into(), value: format!("{p:?}"), allowed: "finite mm".into() });
        }
        Ok(SplineNavigationTask {
            total_points: points_mm.len(),
            points: points_mm,
            speed_mm_s,
            splines: None,
            phase: Phase::Start,
            tick: 0,
            replans: 0,
            last_replan_ms: f64::NEG_INFINITY,
            max_tracking_error_mm: 0.0,
            last_tracking_error_mm: 0.0,
            max_command_mm_s: 0.0,
            nav_points_reset: false,
            pending_detour: Vec::new(),
            kept_tick_offset: None,
            last_reference: None,
            lazy_plan: false,
        })
    }

    /// The same task, planning its wheel ticks only as far as it drives them: it drives exactly as
    /// the eager one, but a path abandoned part-way (Spline Discovery re-plans long before most of
    /// its paths end) costs only the ticks driven. `progress` is then the share of the curve's
    /// length driven, and the `ticks` figure counts the ticks planned so far.
    pub fn planning_lazily(mut self) -> Self {
        self.lazy_plan = true;
        self
    }

    fn nav_settings(&self, s: &Config, start: Pose) -> NavigationSettings {
        navigation_settings(s, self.speed_mm_s, Some(start))
    }

    fn build(&mut self, s: &Config, start: Pose, points: &[Vector2<f64>]) -> Result<(), TaskError> {
        let settings = self.nav_settings(s, start);
        let built = if self.lazy_plan { WheelSplines::build_lazy(points, settings) } else { WheelSplines::build(points, settings) };
        let ws = built.map_err(|e| TaskError::Failed(format!("navigation: {e}")))?;
        self.splines = Some(ws);
        Ok(())
    }

    /// The reference pose at `t_ms` after the start of the plan (between two wheel nodes).
    fn reference_at(&mut self, t_ms: f64, interval_ms: f64) -> Option<(Pose, usize)> {
        let ws = self.splines.as_mut()?;
        let k_f = (t_ms / interval_ms).max(0.0);
        // The two nodes read below (a lazy plan; `wheel_speed` has planned them already for this
        // tick, so this only keeps the method right on its own; an error shows as Finished next tick).
        let _ = ws.plan_through_node((k_f.floor() as usize).saturating_add(1));
        let nodes = ws.nodes();
        let k = (k_f.floor() as usize).min(nodes.len().saturating_sub(1));
        let a = nodes.get(k)?;
        let b = nodes.get(k + 1).unwrap_or(a);
        let f = (k_f - k as f64).clamp(0.0, 1.0);
        let c = a.center + (b.center - a.center) * f;
        let h = a.heading_deg + heading_difference_deg(a.heading_deg, b.heading_deg) * f;
        Some((Pose { x_mm: c.x, y_mm: c.y, heading_deg: h }, k))
    }

    /// Drops way points the reference has already passed.
    fn mark_passed(&mut self, reference: &Pose) {
        let r = Vector2::new(reference.x_mm, reference.y_mm);
        if let Some(first) = self.points.first() {
            if (first - r).norm() <= PASSED_MM {
                self.points.remove(0);
            }
        }
    }

    /// If the IR sees an obstacle on the remaining curve inside the critical area, the detour points:
    /// one beside the obstacle before its near face and one five body radii further on, so the new
    /// curve runs past the obstacle parallel to the old heading (a single forward beam cannot see how
    /// deep the obstacle is; if it is deeper, the beam sees it again and the task re-plans again).
    fn detour_points(&mut self, ctx: &TaskContext, from_node: usize) -> Option<[Vector2<f64>; 2]> {
        let s = ctx.settings;
        let range = ctx.ir_range_mm?;
        if !s.bool(keys::SPLINE_NAV_REPLAN) || range > s.f64(keys::SPLINE_NAV_CRITICAL_AREA_MM) {
            return None;
        }
        if self.replans >= MAX_REPLANS || ctx.now_ms - self.last_replan_ms < REPLAN_COOLDOWN_MS {
            return None;
        }
        let radius = s.f64(keys::ROBOT_RADIUS_MM);
        let p = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let ahead = forward(ctx.pose.heading_deg);
        // The IR reads from the robot's front; the obstacle surface is that far beyond the bumper.
        let obstacle = p + ahead * (radius + range);
        let ws = self.splines.as_mut()?;
        let horizon_mm = radius + range + 2.0 * radius;
        // Every node the scan below reads (a lazy plan).
        let _ = ws.plan_past_arc(from_node, horizon_mm);
        let nodes = ws.nodes();
        let s0 = nodes.get(from_node)?.s_mm;
        let on_curve = nodes[from_node..]
            .iter()
            .take_while(|n| n.s_mm - s0 <= horizon_mm)
            .any(|n| (n.center - obstacle).norm() < radius + OBSTACLE_MARGIN_MM);
        if !on_curve {
            return None;
        }
        // Go around on the side the path continues toward (the next way point), left if level.
        let side = match self.points.first() {
            Some(next) => {
                if (next - p).dot(&left_of(ctx.pose.heading_deg)) >= 0.0 { 1.0 } else { -1.0 }
            }
            None => 1.0,
        };
        // Beside the obstacle a body radius before its face, so the robot is already clear of the
        // face's corner when it gets there; the second point is far enough on to clear an obstacle
        // as deep as two body diameters.
        let beside = obstacle + left_of(ctx.pose.heading_deg) * side * (radius + DETOUR_CLEARANCE_MM) - ahead * radius;
        Some([beside, beside + ahead * (5.0 * radius)])
    }
}

impl Task for SplineNavigationTask {
    fn name(&self) -> &str {
        "spline-navigation"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        let s = ctx.settings;
        let interval = (s.i64(keys::SPLINE_NAV_INTERVAL_MS) as f64).max(1.0);
        loop {
            match &mut self.phase {
                Phase::Start => {
                    let pts = self.points.clone();
                    self.build(s, ctx.pose, &pts)?;
                    let turn = self.splines.as_ref().map_or(0.0, |w| w.alignment_angle_deg(ctx.pose.heading_deg));
                    self.phase = if s.bool(keys::SPLINE_NAV_ALIGN) && turn.abs() > 1.0 {
                        Phase::Align(Plan::new(vec![Segment::Turn {
                            heading_deg: turn,
                            speed_mm_s: s.f64(keys::SPLINE_NAV_ALIGN_SPEED_MM_S),
                        }]))
                    } else {
                        Phase::Follow { t0_ms: ctx.now_ms }
                    };
                }
                Phase::Align(plan) => match plan.tick(&ctx.pose, s) {
                    SegmentStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                    SegmentStep::Done => {
                        // Re-plan from the aligned pose so the curve starts where the robot now faces.
                        let mut pts = std::mem::take(&mut self.pending_detour);
                        pts.extend(self.points.iter().copied());
                        self.build(s, ctx.pose, &pts)?;
                        self.phase = Phase::Follow { t0_ms: ctx.now_ms };
                    }
                },
                Phase::Follow { t0_ms } => {
                    let t_ms = ctx.now_ms - *t0_ms;
                    let tick = (t_ms / interval).floor().max(0.0) as u32;
                    self.tick = tick;
                    let step = match self.splines.as_mut() {
                        Some(ws) => ws.wheel_speed(tick, interval),
                        None => WheelSpeedStep::Finished,
                    };
                    let ff = match step {
                        WheelSpeedStep::Speeds(w) => w,
                        WheelSpeedStep::Finished => {
                            if s.bool(keys::SPLINE_NAV_RESET_WHEN_DONE) {
                                self.points.clear();
                                self.nav_points_reset = true;
                            } else {
                                self.kept_tick_offset = Some(tick);
                                if let Some(ws) = self.splines.as_mut() {
                                    ws.set_tick_offset(tick);
                                }
                            }
                            self.phase = Phase::Done;
                            return Ok(TaskStep::Finished);
                        }
                    };
                    let Some((reference, node)) = self.reference_at(t_ms, interval) else {
                        return Ok(TaskStep::Drive(ff));
                    };
                    self.last_reference = Some(reference);
                    self.mark_passed(&reference);
                    if let Some(detour) = self.detour_points(ctx, node) {
                        let mut pts = detour.to_vec();
                        pts.extend(self.points.iter().copied());
                        self.replans += 1;
                        self.last_replan_ms = ctx.now_ms;
                        self.build(s, ctx.pose, &pts)?;
                        // The detour point itself is not one of the user's points.
                        // The curve leaves along the heading, so it cannot bend away in time when the
                        // obstacle is this close: face the detour point first, then curve from there.
                        let to_detour = detour[0] - Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
                        let turn = heading_difference_deg(ctx.pose.heading_deg, (-to_detour.y).atan2(to_detour.x).to_degrees());
                        let close = ctx.ir_range_mm.is_some_and(|r| r <= DETOUR_CLOSE_MM);
                        self.phase = if close && turn.abs() > DETOUR_TURN_FIRST_DEG {
                            self.pending_detour = detour.to_vec();
                            Phase::Align(Plan::new(vec![Segment::Turn { heading_deg: turn, speed_mm_s: s.f64(keys::SPLINE_NAV_ALIGN_SPEED_MM_S) }]))
                        } else {
                            Phase::Follow { t0_ms: ctx.now_ms }
                        };
                        continue;
                    }
                    let w = if s.bool(keys::NAV_DYNAMIC_NODE_ADJUST) {
                        let d = Vector2::new(reference.x_mm - ctx.pose.x_mm, reference.y_mm - ctx.pose.y_mm);
                        let e_x = d.dot(&forward(ctx.pose.heading_deg));
                        let e_y = d.dot(&left_of(ctx.pose.heading_deg));
                        let e_th = heading_difference_deg(ctx.pose.heading_deg, reference.heading_deg).to_radians();
                        self.last_tracking_error_mm = d.norm();
                        self.max_tracking_error_mm = self.max_tracking_error_mm.max(d.norm());
                        let b = s.f64(keys::ROBOT_WHEEL_OFFSET_MM);
                        let v_r = (ff.left_mm_s + ff.right_mm_s) / 2.0;
                        let w_r = (ff.right_mm_s - ff.left_mm_s) / (2.0 * b);
                        let v = v_r * e_th.cos() + K_X_PER_S * e_x;
                        let w = w_r + v_r.abs() * (K_Y_PER_MM2 * e_y + K_THETA_PER_MM * e_th.sin());
                        WheelSpeeds { left_mm_s: v - w * b, right_mm_s: v + w * b }
                    } else {
                        ff
                    };
                    let w = limit_keep_ratio(w, s.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S));
                    self.max_command_mm_s = self.max_command_mm_s.max(w.left_mm_s.abs()).max(w.right_mm_s.abs());
                    return Ok(TaskStep::Drive(w));
                }
                Phase::Done => return Ok(TaskStep::Finished),
            }
        }
    }

    fn progress(&self) -> f64 {
        match (&self.phase, self.splines.as_ref()) {
            (Phase::Done, _) => 1.0,
            (Phase::Follow { .. }, Some(ws)) if !ws.fully_planned() => {
                let s_mm = ws.nodes().get(self.tick as usize).or(ws.nodes().last()).map_or(0.0, |n| n.s_mm);
                (s_mm / ws.path_length_mm()).clamp(0.0, 1.0)
            }
            (Phase::Follow { .. }, Some(ws)) if ws.tick_count() > 0 => (self.tick as f64 / ws.tick_count() as f64).min(1.0),
            _ => 0.0,
        }
    }

    fn figures(&self) -> serde_json::Value {
        serde_json::json!({
            "nav_points": self.total_points,
            "nav_points_left": self.points.len(),
            "path_length_mm": self.splines.as_ref().map(|w| w.path_length_mm()),
            "ticks": self.splines.as_ref().map(|w| w.tick_count()),
            "tick": self.tick,
            "replans": self.replans,
            "max_tracking_error_mm": self.max_tracking_error_mm,
            "tracking_error_mm": self.last_tracking_error_mm,
            "max_command_mm_s": self.max_command_mm_s,
            "nav_points_reset": self.nav_points_reset,
            "kept_tick_offset": self.kept_tick_offset,
            "reference": self.last_reference,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::tasks::sim;
    use super::*;

    fn min_dist(trail: &[Pose], p: Vector2<f64>) -> f64 {
        trail.iter().map(|q| (Vector2::new(q.x_mm, q.y_mm) - p).norm()).fold(f64::MAX, f64::min)
    }

    #[test]
    fn passes_five_points_in_ideal_kinematics_within_limits() {
        let pts: Vec<Vector2<f64>> =
            [(1000.0, 0.0), (1800.0, 600.0), (1200.0, 1400.0), (300.0, 1200.0), (0.0, 400.0)].iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let mut t = SplineNavigationTask::new(pts.clone(), None).unwrap();
        let r = sim::run(&mut t, Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 }, 200.0);
        assert!(r.finished);
        for p in &pts {
            let d = min_dist(&r.trail, *p);
            assert!(d < 20.0, "{p:?} passed at {d} mm");
        }
        assert!(r.max_wheel_mm_s <= 500.0 + 1e-9);
    }

    #[test]
    fn correction_pulls_back_after_a_disturbance() {
        // Start 80 mm off to the side of where the curve begins but facing along it: with the
        // automatic start points off, the plan starts at the first point and the tracker error is
        // real; the correction must bring the robot onto the curve.
        let pts = vec![Vector2::new(0.0, 0.0), Vector2::new(3000.0, 0.0)];
        let mut cfg_off = Config::new();
        cfg_off.set(keys::NAV_AUTO_START_POINTS, crate::config::Value::Bool(false)).unwrap();
        let mut t = SplineNavigationTask::new(pts, None).unwrap();
        // Drive the task by hand with this config.
        let mut pose = Pose { x_mm: 0.0, y_mm: 80.0, heading_deg: 0.0 };
        let mut cmd = WheelSpeeds::default();
        let mut last_err = f64::MAX;
        for k in 0..2000 {
            let mut ctx = TaskContext::new(&cfg_off);
            ctx.now_ms = k as f64 * 15.0;
            ctx.dt_ms = 15.0;
            ctx.pose = pose;
            pose = crate::kinematics::exact_step(pose, cmd, 15.0, 258.0);
            match t.tick(&ctx).unwrap() {
                TaskStep::Drive(w) => cmd = w,
                TaskStep::Finished => break,
            }
            if pose.x_mm > 2000.0 {
                last_err = pose.y_mm.abs();
            }
        }
        assert!(last_err < 5.0, "still {last_err} mm off the line");
    }

    /// Planned lazily, the task commands what the eager one does, bit for bit, through obstacle
    /// detours (which scan the nodes ahead) and the Align phase they bring.
    #[test]
    fn a_lazily_planned_task_drives_exactly_as_the_eager_one() {
        let pts: Vec<Vector2<f64>> =
            [(1500.0, 0.0), (2500.0, 900.0), (1600.0, 2000.0), (300.0, 1600.0), (0.0, 600.0)].iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let cfg = Config::new();
        let mut eager = SplineNavigationTask::new(pts.clone(), None).unwrap();
        let mut lazy = SplineNavigationTask::new(pts, None).unwrap().planning_lazily();
        let mut pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 20.0 };
        let (mut detours, mut ticks) = (0, 0);
        for k in 0..6000 {
            let mut ctx = TaskContext::new(&cfg);
            ctx.now_ms = k as f64 * 15.0;
            ctx.dt_ms = 15.0;
            ctx.pose = pose;
            // An obstacle seen now and then, near (a detour with a turn first) or farther.
            ctx.ir_range_mm = match k % 700 {
                200..=203 => Some(120.0),
                450..=452 => Some(300.0),
                _ => None,
            };
            let (a, b) = (eager.tick(&ctx).unwrap(), lazy.tick(&ctx).unwrap());
            ticks += 1;
            match (a, b) {
                (TaskStep::Drive(a), TaskStep::Drive(b)) => {
                    assert_eq!((a.left_mm_s.to_bits(), a.right_mm_s.to_bits()), (b.left_mm_s.to_bits(), b.right_mm_s.to_bits()), "tick {k}");
                    pose = crate::kinematics::exact_step(pose, a, 15.0, 258.0);
                }
                (TaskStep::Finished, TaskStep::Finished) => break,
                (a, b) => panic!("tick {k}: eager {a:?}, lazy {b:?}"),
            }
            detours = eager.replans;
            assert_eq!(lazy.replans, eager.replans);
        }
        assert!(detours >= 2, "{detours} detours");
        assert!(ticks > 500 && ticks < 6000, "{ticks} ticks");
        assert!(!lazy.splines.as_ref().unwrap().fully_planned() || eager.splines.as_ref().unwrap().tick_count() == lazy.splines.as_ref().unwrap().tick_count());
    }
}
