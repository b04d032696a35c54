//! Wheel nodes and wheel speeds along a navigation curve (report 4.5.1, Code 4-2, 5-14, 5-15).

use nalgebra::Vector2;

use super::{NavError, NavigationPath, NavigationSettings, WheelSpeedStep, INTERVAL_RANGE_MS, MAX_TICKS};
use crate::geometry::{self, forward, heading_difference_deg, left_of, normalize_deg};
use crate::kinematics::WheelSpeeds;

/// Way points closer than this to the robot are the robot's own position (automatic start points).
const SAME_PLACE_MM: f64 = 1.0;

/// Where the robot's centre and wheels are at the start of a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelNode {
    /// Arc length along the navigation curve, mm.
    pub s_mm: f64,
    /// The robot's heading at this node (the curve's, except while turning on the spot).
    pub heading_deg: f64,
    pub center: Vector2<f64>,
    pub left: Vector2<f64>,
    pub right: Vector2<f64>,
}

/// One tick: from node k to node k + 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelStep {
    pub s_start_mm: f64,
    pub s_end_mm: f64,
    /// Heading change over the tick, rad, counter-clockwise on screen positive.
    pub turn_rad: f64,
    /// The interval this tick was planned for.
    pub interval_ms: f64,
    pub speeds: WheelSpeeds,
}

/// The report's wheel splines: the navigation curve, the wheel nodes for every tick and the wheel
/// speeds between them. Built once; `wheel_speed` answers per tick and may re-plan the rest of the
/// path when the dynamic interval drifts.
#[derive(Debug, Clone)]
pub struct WheelSplines {
    settings: NavigationSettings,
    path: NavigationPath,
    start_heading_deg: f64,
    steps: Vec<WheelStep>,
    nodes: Vec<WheelNode>,
    rebuilds: u32,
    /// The interval the rest of the path is still to be planned for, while the plan has not reached
    /// the end of the curve (a lazy plan: see `build_lazy`); `None` once the last node is planned.
    pending_interval_ms: Option<f64>,
    /// Built by `build_lazy`: a re-plan (dynamic interval) is planned lazily too; else to the end.
    lazy: bool,
}

impl WheelSplines {
    /// Builds the navigation curve through `points_mm` and plans every tick.
    pub fn build(points_mm: &[Vector2<f64>], settings: NavigationSettings) -> Result<WheelSplines, NavError> {
        WheelSplines::build_planned(points_mm, settings, false)
    }

    /// Builds the navigation curve through `points_mm` and plans its ticks only as far as they are
    /// asked for: `wheel_speed` plans up to the tick it answers, `plan_through_node` and
    /// `plan_past_arc` further. A path that is cut short (a re-plan, an obstacle) costs only the ticks
    /// driven, and each tick is the one `build` plans (the same step from the same node). Until the
    /// plan is complete, `steps`, `nodes`, `tick_count` and the figures from them cover the ticks
    /// planned so far; a plan that would exceed `MAX_TICKS` ticks part-way (turns on the spot beyond
    /// the estimate) is found when planning gets there, and `wheel_speed` answers Finished from then on.
    pub fn build_lazy(points_mm: &[Vector2<f64>], settings: NavigationSettings) -> Result<WheelSplines, NavError> {
        WheelSplines::build_planned(points_mm, settings, true)
    }

    fn build_planned(points_mm: &[Vector2<f64>], settings: NavigationSettings, lazy: bool) -> Result<WheelSplines, NavError> {
        settings.validate()?;
        let points = with_start_points(points_mm, &settings)?;
        let kernel = settings.kernel.curve_kernel(settings.start_pose.map(|p| p.heading_deg));
        let path = NavigationPath::new(&points, kernel, settings.chord_length)?;
        let start_heading_deg = path.heading_at_arc_deg(0.0);
        let nominal_mm = settings.target_speed_mm_s * settings.interval_ms / 1000.0;
        let estimate = (path.length_mm() / nominal_mm).ceil();
        if estimate > MAX_TICKS as f64 {
            return Err(NavError::TooManyTicks { ticks: estimate as usize, max: MAX_TICKS });
        }
        let mut ws = WheelSplines {
            settings,
            path,
            start_heading_deg,
            steps: Vec::new(),
            nodes: Vec::new(),
            rebuilds: 0,
            pending_interval_ms: None,
            lazy,
        };
        ws.nodes.push(ws.node_at(0.0, start_heading_deg));
        ws.plan_from(0, settings.interval_ms)?;
        // The node driving starts from (`alignment_angle_deg` reads it).
        ws.plan_through_node(settings.tick_offset as usize)?;
        Ok(ws)
    }

    /// Whether every tick to the end of the curve is planned.
    pub fn fully_planned(&self) -> bool {
        self.pending_interval_ms.is_none()
    }

    /// Plans ticks until node `k` exists or the plan is complete.
    pub fn plan_through_node(&mut self, k: usize) -> Result<(), NavError> {
        self.plan_while(|ws| ws.nodes.len() <= k)
    }

    /// Plans ticks until the last planned node lies more than `ahead_mm` of arc length beyond node
    /// `from` (which must be planned), or the plan is complete: so every node up to `ahead_mm` past
    /// `from`, and the first one beyond, is there. The comparison is `s − s_from > ahead_mm`, as a
    /// caller scanning the nodes writes it, so the two agree to the last bit.
    pub fn plan_past_arc(&mut self, from: usize, ahead_mm: f64) -> Result<(), NavError> {
        let Some(s0) = self.nodes.get(from).map(|n| n.s_mm) else { return Ok(()) };
        self.plan_while(|ws| ws.nodes.last().is_some_and(|n| n.s_mm - s0 <= ahead_mm))
    }

    /// Wheel speeds for `tick` (counted from the tick offset), or Finished after the last node.
    ///
    /// `interval_ms` is the interval the caller actually runs at. Fixed interval: anything but the
    /// planned interval returns Finished (the report's rule: never drive a plan at the wrong pace).
    /// Dynamic interval: when it differs from the plan by more than the flexibility, the rest of the
    /// path is re-planned from this node for the new interval, so the speeds stay right.
    pub fn wheel_speed(&mut self, tick: u32, interval_ms: f64) -> WheelSpeedStep {
        let (lo, hi) = INTERVAL_RANGE_MS;
        if !(interval_ms >= lo && interval_ms <= hi) {
            return WheelSpeedStep::Finished;
        }
        let node = self.settings.tick_offset as usize + tick as usize;
        if self.plan_through_node(node + 1).is_err() {
            return WheelSpeedStep::Finished;
        }
        let Some(step) = self.steps.get(node) else {
            return WheelSpeedStep::Finished;
        };
        if !self.settings.dynamic_interval {
            if (interval_ms - self.settings.interval_ms).abs() > 1e-6 {
                return WheelSpeedStep::Finished;
            }
        } else if (interval_ms - step.interval_ms).abs() > self.settings.interval_flexibility_ms {
            if self.plan_from(node, interval_ms).and_then(|()| self.plan_through_node(node + 1)).is_err() {
                return WheelSpeedStep::Finished;
            }
            self.rebuilds += 1;
        }
        match self.steps.get(node) {
            Some(step) => WheelSpeedStep::Speeds(step.speeds),
            None => WheelSpeedStep::Finished,
        }
    }

    /// NAVIGATION_DYNAMIC_SPLINE_NODE_ADJUST: a new plan for the rest of this path that starts where
    /// the robot really is. `tick` is the tick the robot is at (counted like `wheel_speed`'s); the
    /// way points not yet passed are kept and the robot's position and heading become the
    /// automatic start points. The caller restarts its tick count at 0 for the new plan.
    /// The new plan is built like this one (`build` or `build_lazy`).
    pub fn rebuilt_from_pose(&mut self, pose: crate::geometry::Pose, tick: u32) -> Result<WheelSplines, NavError> {
        self.plan_through_node(self.settings.tick_offset as usize + tick as usize)?;
        let node = (self.settings.tick_offset as usize + tick as usize).min(self.nodes.len() - 1);
        let s_now = self.nodes[node].s_mm;
        let points = self.path.points();
        let remaining: Vec<Vector2<f64>> = (0..points.len())
            .filter(|&i| self.path.arc_at_point_mm(i) > s_now + SAME_PLACE_MM)
            .map(|i| points[i])
            .collect();
        let settings =
            NavigationSettings { auto_start_points: true, start_pose: Some(pose), tick_offset: 0, ..self.settings };
        WheelSplines::build_planned(&remaining, settings, self.lazy)
    }

    /// The signed turn, degrees, that aligns a robot heading `current_heading_deg` with the curve
    /// where driving starts — node `tick_offset`, node 0 unless resuming (the report's
    /// getAngleForSplineAlignment, already minus the current heading as its task does).
    pub fn alignment_angle_deg(&self, current_heading_deg: f64) -> f64 {
        let node = (self.settings.tick_offset as usize).min(self.nodes.len() - 1);
        heading_difference_deg(current_heading_deg, self.nodes[node].heading_deg)
    }

    pub fn start_heading_deg(&self) -> f64 {
        self.start_heading_deg
    }
    pub fn settings(&self) -> &NavigationSettings {
        &self.settings
    }
    pub fn path(&self) -> &NavigationPath {
        &self.path
    }
    /// The way points the curve passes through, including automatic start points.
    pub fn navigation_points(&self) -> &[Vector2<f64>] {
        self.path.points()
    }
    pub fn path_length_mm(&self) -> f64 {
        self.path.length_mm()
    }
    /// Ticks in the plan (nodes − 1).
    pub fn tick_count(&self) -> usize {
        self.steps.len()
    }
    pub fn tick_offset(&self) -> u32 {
        self.settings.tick_offset
    }
    /// Start answering `wheel_speed(0)` at node `offset` (the report's setTickOffset).
    pub fn set_tick_offset(&mut self, offset: u32) {
        self.settings.tick_offset = offset;
        // `alignment_angle_deg` reads the node driving starts from; a failure here shows up as
        // Finished at the first `wheel_speed`.
        let _ = self.plan_through_node(offset as usize);
    }
    /// How often the dynamic interval re-planned.
    pub fn rebuild_count(&self) -> u32 {
        self.rebuilds
    }
    pub fn steps(&self) -> &[WheelStep] {
        &self.steps
    }
    pub fn nodes(&self) -> &[WheelNode] {
        &self.nodes
    }
    pub fn speeds(&self) -> Vec<WheelSpeeds> {
        self.steps.iter().map(|s| s.speeds).collect()
    }
    pub fn left_nodes(&self) -> Vec<Vector2<f64>> {
        self.nodes.iter().map(|n| n.left).collect()
    }
    pub fn right_nodes(&self) -> Vec<Vector2<f64>> {
        self.nodes.iter().map(|n| n.right).collect()
    }
    /// Largest |wheel speed| of the plan, mm/s.
    pub fn max_wheel_speed_mm_s(&self) -> f64 {
        self.steps.iter().map(|s| s.speeds.left_mm_s.abs().max(s.speeds.right_mm_s.abs())).fold(0.0, f64::max)
    }
    /// The navigation curve, `per_segment` points per segment.
    pub fn curve_samples(&self, per_segment: u32) -> Vec<Vector2<f64>> {
        self.path.sample(per_segment)
    }
    /// The left wheel's curve c(s) + b·left(θ(s)), sampled every `step_mm` of arc length (at least
    /// 0.5 mm, at most 100 000 samples).
    pub fn left_curve_samples(&self, step_mm: f64) -> Vec<Vector2<f64>> {
        self.offset_samples(step_mm, self.settings.wheel_offset_mm)
    }
    pub fn right_curve_samples(&self, step_mm: f64) -> Vec<Vector2<f64>> {
        self.offset_samples(step_mm, -self.settings.wheel_offset_mm)
    }

    fn offset_samples(&self, step_mm: f64, offset_mm: f64) -> Vec<Vector2<f64>> {
        let total = self.path.length_mm();
        let step = if step_mm.is_finite() { step_mm.max(0.5).max(total / 100_000.0) } else { 10.0 };
        let n = (total / step).ceil().max(1.0) as usize;
        (0..=n)
            .map(|k| {
                let s = total * k as f64 / n as f64;
                self.path.at_arc(s).pos + offset_mm * left_of(self.path.heading_at_arc_deg(s))
            })
            .collect()
    }

    fn node_at(&self, s_mm: f64, heading_deg: f64) -> WheelNode {
        self.node_at_param(s_mm, heading_deg, self.path.param_at_arc(s_mm))
    }

    /// `node_at` where the curve parameter of `s_mm` is already known (`param_at_arc(s_mm)`).
    fn node_at_param(&self, s_mm: f64, heading_deg: f64, u: f64) -> WheelNode {
        let center = self.path.curve().at(u).pos;
        let side = self.settings.wheel_offset_mm * left_of(heading_deg);
        WheelNode { s_mm, heading_deg, center, left: center + side, right: center - side }
    }

    /// Replaces the plan from node `from` on with one for `interval_ms`: planned to the end, or for a
    /// lazy plan tick by tick as `plan_while` is asked. Refuses a plan whose estimate alone is over
    /// `MAX_TICKS`.
    fn plan_from(&mut self, from: usize, interval_ms: f64) -> Result<(), NavError> {
        let s_from = self.nodes[from].s_mm;
        let st = &self.settings;
        let dt_s = interval_ms / 1000.0;
        let budget_mm = st.max_wheel_speed_mm_s * dt_s;
        let nominal_mm = st.target_speed_mm_s * dt_s;
        let remaining_ticks = ((self.path.length_mm() - s_from) / nominal_mm.min(budget_mm)).ceil();
        if from as f64 + remaining_ticks > MAX_TICKS as f64 {
            return Err(NavError::TooManyTicks { ticks: from + remaining_ticks as usize, max: MAX_TICKS });
        }
        self.steps.truncate(from);
        self.nodes.truncate(from + 1);
        self.pending_interval_ms = Some(interval_ms);
        if !self.lazy {
            self.plan_while(|_| true)?;
        }
        Ok(())
    }

    /// Plans one tick after another while the plan is incomplete and `more(self)` holds. On an error
    /// (over `MAX_TICKS`) the ticks planned so far stay and the rest is dropped.
    fn plan_while(&mut self, mut more: impl FnMut(&WheelSplines) -> bool) -> Result<(), NavError> {
        while let Some(interval_ms) = self.pending_interval_ms {
            if !more(self) {
                break;
            }
            let Some((step, heading, u)) = self.next_step(interval_ms) else {
                self.pending_interval_ms = None;
                break;
            };
            if self.steps.len() >= MAX_TICKS {
                self.pending_interval_ms = None;
                return Err(NavError::TooManyTicks { ticks: MAX_TICKS + 1, max: MAX_TICKS });
            }
            let node = self.node_at_param(step.s_end_mm, heading, u);
            self.steps.push(step);
            self.nodes.push(node);
        }
        Ok(())
    }

    /// The tick after the last planned node, for `interval_ms`, with the heading and the curve
    /// parameter of the node it ends at; `None` at the end of the curve.
    fn next_step(&self, interval_ms: f64) -> Option<(WheelStep, f64, f64)> {
        let last = self.nodes.last()?;
        let st = &self.settings;
        let total = self.path.length_mm();
        let dt_s = interval_ms / 1000.0;
        let b = st.wheel_offset_mm;
        let budget_mm = st.max_wheel_speed_mm_s * dt_s; // farthest a wheel may roll in one tick
        let nominal_mm = st.target_speed_mm_s * dt_s;
        let max_turn_rad = budget_mm / b;
        // Progress that counts as moving on; below it a cusp is turned on the spot.
        let min_progress_mm = (1e-3 * nominal_mm).max(1e-3);
        let path = &self.path;
        let (s, heading) = (last.s_mm, last.heading_deg);
        if total - s <= 1e-6 {
            return None;
        }
        // The turn to the curve's heading ds further on, and the curve parameter there: the node is
        // placed at that parameter, so it needs no second arc-length inversion.
        let turn_to = |ds: f64| {
            let (u, h) = path.param_and_heading_at_arc(s + ds);
            (heading_difference_deg(heading, h).to_radians(), u)
        };
        // The faster wheel of an arc with centre distance ds and turn Δθ rolls ds + b·|Δθ|.
        let fits = |ds: f64, turn: f64| ds + b * turn.abs() <= budget_mm * (1.0 + 1e-12);
        let ds_max = nominal_mm.min(total - s);
        let (turn_max, u_max) = turn_to(ds_max);
        let (ds, turn, u) = if fits(ds_max, turn_max) {
            (ds_max, turn_max, u_max)
        } else {
            // Too tight for the target speed: the longest tick that keeps the wheels in limit, by
            // halving. 16 halvings put it within ds_max / 65 536 (a third of a micrometre at the
            // Create's top speed); more only cost time on the tick that builds the spline (the
            // tick budget, docs/BENCHMARKS.md). Halving on purpose: a regula-falsi search, tried
            // here, picked other tick lengths on hairpins, where the limit is not monotonic, and
            // made Spline Discovery stall on aws_small_house (all three seeds).
            let (mut lo, mut hi) = (0.0, ds_max);
            // The turn and parameter at `lo` once a halving step has accepted it.
            let mut at_lo: Option<(f64, f64)> = None;
            for _ in 0..16 {
                let mid = 0.5 * (lo + hi);
                let (t, u) = turn_to(mid);
                if fits(mid, t) {
                    lo = mid;
                    at_lo = Some((t, u));
                } else {
                    hi = mid;
                }
            }
            if lo >= min_progress_mm.min(ds_max) {
                let (t, u) = at_lo.unwrap_or_else(|| turn_to(lo));
                (lo, t, u)
            } else {
                // The curve turns faster than the wheels can follow (a cusp, or a hairpin much
                // tighter than b): turn on the spot towards the heading a little further on.
                let ahead = min_progress_mm.min(ds_max);
                let (turn, u) = turn_to(ahead);
                if fits(ahead, turn) {
                    (ahead, turn, u)
                } else {
                    (0.0, turn.clamp(-max_turn_rad, max_turn_rad), path.param_at_arc(s))
                }
            }
        };
        let step = WheelStep {
            s_start_mm: s,
            s_end_mm: s + ds,
            turn_rad: turn,
            interval_ms,
            speeds: WheelSpeeds { left_mm_s: (ds - b * turn) / dt_s, right_mm_s: (ds + b * turn) / dt_s },
        };
        Some((step, normalize_deg(heading + turn.to_degrees()), u))
    }
}

/// The way points, preceded by the robot's position and a point a little ahead of it along its
/// heading when automatic start points are on.
fn with_start_points(points_mm: &[Vector2<f64>], st: &NavigationSettings) -> Result<Vec<Vector2<f64>>, NavError> {
    if !st.auto_start_points {
        if points_mm.len() < 2 {
            return Err(NavError::TooFewPoints { count: points_mm.len() });
        }
        return Ok(points_mm.to_vec());
    }
    let pose = st.start_pose.ok_or(NavError::MissingStartPose)?;
    let robot = Vector2::new(pose.x_mm, pose.y_mm);
    // A way point where the robot already stands is the start point itself.
    let rest: Vec<Vector2<f64>> =
        points_mm.iter().copied().skip_while(|p| geometry::distance_mm(*p, robot) < SAME_PLACE_MM).collect();
    let Some(first) = rest.first() else {
        return Err(NavError::TooFewPoints { count: points_mm.len() });
    };
    let d = geometry::distance_mm(*first, robot);
    if !d.is_finite() {
        return Ok(rest); // the curve reports the non-finite way point with its index
    }
    // Close enough that the curve leaves along the heading, far enough from the first way point
    // that the curve has room to bend towards it.
    let lead = st.wheel_offset_mm.min(d / 3.0);
    let mut out = Vec::with_capacity(rest.len() + 2);
    out.push(robot);
    out.push(robot + lead * forward(pose.heading_deg));
    out.extend(rest);
    Ok(out)
}
