//! The Dock task: from wherever the robot is onto the Home Base's contacts.
//!
//! 1. **Route**: along a path planned on the Core's robot map to an approach point `APPROACH_MM` in
//!    front of the base the robot remembers (its own frame; drift makes that approximate).
//! 2. **Home** on the beams: red alone says the robot is on the base's left, green alone on its right,
//!    both mean the centre line, the force field means close. The robot steers for the emitter it
//!    believes in, turned toward the centre line while off it; on the centre line the believed emitter
//!    is moved onto the line through the robot, so drift in the remembered position fades as it homes.
//!    Slow onto the base; success is packet 34's Home Base bit (never a guess from the pose).
//!    What the buoys say also keeps the believed emitter honest (`consistent_emitter`): red alone puts
//!    the robot on the base's left beyond the overlap, both inside it, a buoy without the force field
//!    beyond the field's reach; a belief that contradicts them is moved to agree, so a pose drifted
//!    by a metre or two still homes. The centre line is measured once on it (`axis`, at most
//!    `LINE_TRIES` tries, each nearer); a robot that reaches the force field unmeasured backs out
//!    along the line to measure it, so the re-anchor's heading comes from the line.
//! 3. **Search** when the beams are not where the map says: turn on the spot at the approach point,
//!    then at wider spots around the base; when the map's way fails or the spots see nothing, seek
//!    (`seek.rs`): aim at the believed base and follow the walls met on the way (out of the room by
//!    its door when the base is in another), for at most ten minutes; then fail, robot stopped.
//! 4. A bump inside the force field spoils an approach: back off and home again, at most
//!    `dock.max_attempts` times; then fail with the reason (the Task Manager stops the robot). A bump
//!    outside it is something between the robot and the base: bounce round it (`Detour`) and home on.
//!    Beams lost twice in the same place are a shadow (a pillar, a table leg between emitter and
//!    receiver): bounce off sideways too, so the next try (and its line measurement) starts elsewhere.
//!
//! Docked, the task asks the Core to re-anchor the tracked pose to the base's docked pose: each dock
//! wipes out the drift since the last one, and the maps keep their frame. The heading is the base's
//! docked heading turned by how far the robot is turned from the measured centre line, or, with no
//! line measured, its own tracked heading; the three (square, line, tracked) are voted on by their median
//! (`super::reanchor_pose`), and the result is clamped into the contacts' play.

use super::axis::{receiver, AxisFinder, AxisStep};
use super::beams::Beams;
use super::route::{Route, RouteStep};
use super::seek::Seek;
use crate::config::keys;
use crate::discovery::planner::Work;
use crate::geometry::{forward, heading_difference_deg, heading_of, normalize_deg, Pose};
use crate::kinematics::WheelSpeeds;
use crate::motion::wheels_for;
use crate::tasks::{Task, TaskContext, TaskError, TaskRequest, TaskStep};
use nalgebra::Vector2;

/// The approach point's distance in front of the emitter, mm: inside the buoys' 2.5 m, outside the
/// force field, with room to turn.
pub const APPROACH_MM: f64 = 1000.0;
/// Heading offset toward the centre line while only one buoy is received, degrees: far out, and on
/// the last half metre (where the wedge is a few centimetres wide and a small turn is enough).
const SIDE_CORRECTION_FAR_DEG: f64 = 35.0;
const SIDE_CORRECTION_NEAR_DEG: f64 = 12.0;
/// Speed of the sideways step onto the centre line beside the base, mm/s.
const SIDESTEP_MM_S: f64 = 60.0;
/// Closer than this to the believed emitter the robot holds the line's heading, mm.
const NEAR_MM: f64 = 500.0;
/// On the measured line, the beams' side correction, degrees.
const FINAL_SIDE_DEG: f64 = 6.0;
/// Turn-rate gain, (deg/s) per degree of heading error, and its limit.
const TURN_GAIN_PER_S: f64 = 2.5;
const MAX_TURN_DEG_S: f64 = 60.0;
/// Heading error beyond which the robot turns on the spot first.
const TURN_IN_PLACE_DEG: f64 = 50.0;
/// Share of the lateral offset removed from the believed emitter per centred frame.
const LINE_CORRECTION: f64 = 0.15;
/// Beams lost this long while homing: search.
const LOST_MS: f64 = 2500.0;
/// Back off after a bump, ms at mm/s (about 300 mm).
const BACKOFF_MS: f64 = 2500.0;
const BACKOFF_MM_S: f64 = 120.0;
/// Each approach may take this long before it counts as a miss, ms.
const APPROACH_TIMEOUT_MS: f64 = 150_000.0;
/// The centre line is measured (two cuts across the wedge, `axis`) when the robot is on it this far
/// from the believed emitter, mm.
const FIND_LINE_FROM_MM: f64 = 650.0;
const FIND_LINE_TO_MM: f64 = 1100.0;
/// Line measurements tried per approach before homing on the beams alone (each that gives up leaves
/// the robot nearer, where the wedge is narrower and the cuts shorter).
const LINE_TRIES: u32 = 3;
/// Backing out of the force field to measure the line: speed, mm/s, and at most how far, mm, and how
/// long, ms.
const RETREAT_MM_S: f64 = 100.0;
const RETRY_NEARER_MM: f64 = 150.0;
const RETREAT_MAX_MM: f64 = 700.0;
const RETREAT_MAX_MS: f64 = 12_000.0;
/// Off the line this long in a row while backing out: the retreat has left the wedge, ms.
const RETREAT_OFF_LINE_MS: f64 = 600.0;
/// A retreat backs out turning onto the line's heading, so it starts only with the robot facing the
/// base to within this, degrees (crossing the wedge sideways, as the step beside the base does, it
/// would back off the line).
const RETREAT_FACING_DEG: f64 = 45.0;
/// Retreats out of the force field to measure the line, per dock.
const MAX_RETREATS: u32 = 2;
/// Share of the way to a position consistent with what the buoys say that the believed emitter is
/// moved per frame (a few frames in a row agree before it has moved far: one stray reading does not
/// throw it).
const BEAM_CORRECTION: f64 = 0.2;
/// Cross-track look-ahead of the last approach down the measured line, mm, and its steering limit.
const FINAL_LOOKAHEAD_MM: f64 = 250.0;
const FINAL_MAX_STEER_DEG: f64 = 25.0;
/// Farther than this off the measured line (outside the force field), the robot first drives back
/// onto it square, mm; on it within `REJOIN_DONE_MM`, then turns to face the base to within
/// `REJOIN_FACING_DEG`.
const REJOIN_LATERAL_MM: f64 = 150.0;
const REJOIN_DONE_MM: f64 = 40.0;
const REJOIN_FACING_DEG: f64 = 4.0;
/// Bounces round obstacles met while homing, per allowed attempt, and the longest one may take, ms.
const DETOURS_PER_ATTEMPT: u32 = 4;
const DETOUR_MS: f64 = 20_000.0;
/// Beams lost again within this of where they were last lost: a shadow on the way; bounce off it, mm.
const LOSS_REPEAT_MM: f64 = 500.0;
/// Beams lost this many times per allowed attempt fail the task.
const LOSSES_PER_ATTEMPT: u32 = 4;
/// An approach that gets no `PROGRESS_MM` nearer the base in `NO_PROGRESS_MS` is spoiled.
const PROGRESS_MM: f64 = 30.0;
const NO_PROGRESS_MS: f64 = 20_000.0;
/// Longest search for a beam (`Wander`) before the task fails, ms.
const WANDER_MS: f64 = 600_000.0;
/// While searching, the map's way is tried again from where the robot got to after this long, ms,
/// at most `WANDER_ROUTES` times per search; places run into are remembered, at most `MAX_TOUCHED`.
const WANDER_REPLAN_MS: f64 = 60_000.0;
const WANDER_ROUTES: u32 = 4;
const MAX_TOUCHED: usize = 400;
/// Longest wait on the contacts for the robot's drop to Passive, ms.
const SETTLE_MS: f64 = 1000.0;
/// Spots searched around the base: (ahead of the emitter mm, to its left mm).
const SEARCH_SPOTS: [(f64, f64); 5] = [(1000.0, 0.0), (1500.0, 700.0), (1500.0, -700.0), (2000.0, 0.0), (600.0, 0.0)];
const ROUTE_SPEED_MM_S: f64 = 200.0;
/// What a Create's Home Base reaches (its published behaviour, as the emulator models it): the buoys
/// overlap this far either side of the centre line and each covers this far to its side, degrees; the
/// buoys reach this far, and the force field this far, mm. Used only to keep the believed emitter
/// consistent with what is received, so a little generous.
const BUOY_OVERLAP_DEG: f64 = 6.0;
const BUOY_SECTOR_DEG: f64 = 60.0;
const BUOY_RANGE_MM: f64 = 2500.0;
const FIELD_RANGE_MM: f64 = 650.0;
const FIELD_MIN_MM: f64 = 550.0;
/// Planning work per tick (cell expansions, see `planner::Work`).
const PLAN_BUDGET: u64 = 8_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DockPhase {
    Route,
    Home,
    Search,
    BackOff,
    Docked,
    Failed,
}

impl DockPhase {
    pub fn name(self) -> &'static str {
        match self {
            DockPhase::Route => "returning",
            DockPhase::Home => "homing",
            DockPhase::Search => "searching",
            DockPhase::BackOff => "backing off",
            DockPhase::Docked => "docked",
            DockPhase::Failed => "failed",
        }
    }
}

enum State {
    Start,
    Route(Route),
    /// `best`: the nearest the robot has come to the believed emitter in this approach, and when.
    Home { lost_ms: f64, started_ms: f64, best: (f64, f64) },
    /// Turning on the spot at search spot `spot` (or driving there first).
    Search { spot: usize, route: Option<Route>, turned_deg: f64, last_heading: f64 },
    BackOff { left_ms: f64 },
    /// The map's way home failed (drift bent it) or the search spots saw nothing: aim at where the
    /// base should be and follow the walls met (`seek.rs`) until a beam is seen.
    /// Every `WANDER_REPLAN_MS` of it the way is planned again on the map from where the robot got to,
    /// clear of every place it ran into (`route`, while it runs).
    Wander { seek: Box<Seek>, since_ms: f64, why: &'static str, route: Option<Route>, replan_ms: f64 },
    /// Bumped into something while homing, outside the force field (so not the base): bounce off it
    /// (back, turn away, a stretch; `seek.rs`) and home again, without spoiling the approach.
    Detour { seek: Box<Seek>, since_ms: f64 },
    Docked { since_ms: f64 },
    Failed(String),
}

/// Backing out of the force field along the centre line to measure it: from where, since when, and
/// for how long in a row the omni receiver has been off the line.
#[derive(Debug, Clone, Copy)]
struct Retreat {
    from: Vector2<f64>,
    since_ms: f64,
    off_line_ms: f64,
}

pub struct DockTask {
    state: State,
    /// Where the robot believes the emitter is; moved onto the centre line while homing.
    emitter: Option<Vector2<f64>>,
    base: Option<Pose>,
    pub attempts: u32,
    /// Times the beams were lost while homing.
    losses: u32,
    bumps: u32,
    searches: u32,
    max_attempts: u32,
    /// Set once the re-anchor request went out.
    anchored: bool,
    requests: Vec<TaskRequest>,
    route_mm: f64,
    /// Measuring the centre line, while it runs.
    finder: Option<AxisFinder>,
    /// The measured centre line: a point on it and its heading toward the base (tracked frame).
    axis: Option<(Vector2<f64>, f64)>,
    /// Line measurements given up (stuck, no clean edges) or retreats to make one; after `LINE_TRIES`
    /// home on the beams alone.
    line_tries: u32,
    /// Backing out of the force field along the line to measure it.
    retreat: Option<Retreat>,
    /// Driving back onto the measured line, to this point on it (tracked frame).
    rejoin: Option<Vector2<f64>>,
    /// Retreats made in this dock, and whether the next measurement is the one a retreat made room for.
    retreats: u32,
    measure_after_retreat: bool,
    /// Measurements begun on the way in (before any retreat), at most `LINE_TRIES`.
    far_tries: u32,
    /// How far from the believed emitter the last line measurement began, mm.
    last_try_mm: Option<f64>,
    /// Bounces round obstacles (and beam shadows) met while homing (each a `Detour`).
    detours: u32,
    /// Where (tracked) the beams were last lost while homing.
    last_loss: Option<Vector2<f64>>,
    /// Walls followed while searching (`Wander`), and routes re-planned during the searches.
    wall_follows: u32,
    wander_routes: u32,
    /// Where the robot ran into something on the way home or searching (tracked frame): routes
    /// planned while searching keep clear of them.
    touched: Vec<Vector2<f64>>,
    /// Spoiled approaches by reason (what `miss` was told), for the figures.
    pub misses: std::collections::BTreeMap<&'static str, u32>,
}

impl Default for DockTask {
    fn default() -> Self {
        Self::new()
    }
}

impl DockTask {
    pub fn new() -> Self {
        DockTask {
            state: State::Start,
            emitter: None,
            base: None,
            attempts: 0,
            losses: 0,
            bumps: 0,
            searches: 0,
            max_attempts: 5,
            anchored: false,
            requests: Vec::new(),
            route_mm: 0.0,
            finder: None,
            axis: None,
            line_tries: 0,
            retreat: None,
            retreats: 0,
            rejoin: None,
            measure_after_retreat: false,
            far_tries: 0,
            last_try_mm: None,
            detours: 0,
            last_loss: None,
            wall_follows: 0,
            wander_routes: 0,
            touched: Vec::new(),
            misses: std::collections::BTreeMap::new(),
        }
    }

    pub fn phase(&self) -> DockPhase {
        match self.state {
            State::Start | State::Route(_) => DockPhase::Route,
            State::Home { .. } => DockPhase::Home,
            State::Search { .. } | State::Wander { .. } => DockPhase::Search,
            State::Detour { .. } => DockPhase::Home,
            State::BackOff { .. } => DockPhase::BackOff,
            State::Docked { .. } => DockPhase::Docked,
            State::Failed(_) => DockPhase::Failed,
        }
    }

    /// Whether the centre line was measured (the re-anchor's heading then comes from it).
    pub fn line_measured(&self) -> bool {
        self.axis.is_some()
    }

    /// Line measurements that gave up.
    pub fn line_tries(&self) -> u32 {
        self.line_tries
    }

    pub fn failure(&self) -> Option<&str> {
        match &self.state {
            State::Failed(r) => Some(r),
            _ => None,
        }
    }

    fn spot(base: Pose, (ahead, left): (f64, f64)) -> Vector2<f64> {
        let e = Vector2::new(base.x_mm, base.y_mm);
        e + forward(base.heading_deg) * ahead + crate::geometry::left_of(base.heading_deg) * left
    }

    /// A search from here for a base believed near `goal` (see `State::Wander`).
    fn wander(goal: Vector2<f64>, now_ms: f64, why: &'static str) -> State {
        State::Wander { seek: Box::new(Seek::new(goal)), since_ms: now_ms, why, route: None, replan_ms: now_ms }
    }

    /// Round an obstacle met on the way in: bounce off it, then home again toward the approach point.
    fn detour(base: Pose, now_ms: f64) -> State {
        State::Detour { seek: Box::new(Seek::after_bump(Self::spot(base, (APPROACH_MM, 0.0)))), since_ms: now_ms }
    }

    /// A spoiled approach: back off and try again, or fail when the attempts are used up.
    fn miss(&mut self, why: &'static str) -> State {
        self.finder = None;
        self.retreat = None;
        self.rejoin = None;
        *self.misses.entry(why).or_default() += 1;
        self.attempts += 1;
        if self.attempts >= self.max_attempts {
            State::Failed(format!("{why}; gave up after {} approaches (dock.max_attempts)", self.attempts))
        } else {
            State::BackOff { left_ms: BACKOFF_MS }
        }
    }

    /// Steering toward `desired` at the docking speed (on the spot when far off).
    fn steer(ctx: &TaskContext, desired: f64, beams: Beams) -> WheelSpeeds {
        let err = heading_difference_deg(ctx.pose.heading_deg, desired);
        let speed = ctx.settings.f64(keys::DOCK_SPEED_MM_S);
        let v = if err.abs() > TURN_IN_PLACE_DEG { 0.0 } else if beams.field { speed * 0.75 } else { speed };
        if v == 0.0 {
            return Self::turn_to(ctx, desired);
        }
        let turn = (err * TURN_GAIN_PER_S).clamp(-MAX_TURN_DEG_S, MAX_TURN_DEG_S);
        wheels_for(v, turn, 2.0 * ctx.settings.f64(keys::ROBOT_WHEEL_OFFSET_MM))
    }

    /// Turning on the spot toward `heading_deg` at the homing turn rate.
    fn turn_to(ctx: &TaskContext, heading_deg: f64) -> WheelSpeeds {
        let err = heading_difference_deg(ctx.pose.heading_deg, heading_deg);
        let turn = (err * TURN_GAIN_PER_S).clamp(-MAX_TURN_DEG_S, MAX_TURN_DEG_S);
        let wheel_base = 2.0 * ctx.settings.f64(keys::ROBOT_WHEEL_OFFSET_MM);
        let w = (turn.abs().max(20.0) * turn.signum()).to_radians() * wheel_base / 2.0;
        WheelSpeeds { left_mm_s: -w, right_mm_s: w }
    }

    /// Beam homing for one tick: measure the centre line once on it, then drive down the measured
    /// line; until then (or when measuring fails) steer by the buoys.
    fn home(&mut self, ctx: &TaskContext, beams: Beams) -> WheelSpeeds {
        // The geometry (the wedge's edges, where a reading puts the emitter) is the omnidirectional
        // receiver's, on the bumper's front; a Create 2's side receivers, merged into `beams` for
        // steering, would see "both buoys" off the line.
        let omni = Beams::decode(&ctx.home_base_codes, ctx.ir_byte);
        let pos = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        if let Some((point, toward)) = self.axis {
            let lateral = (pos - point).dot(&crate::geometry::left_of(toward));
            if self.rejoin.is_none() && lateral.abs() > REJOIN_LATERAL_MM && !beams.field {
                // Far off the measured line (a detour round something on it, or a back-off): steering
                // back onto it at the final approach's angle would arrive beside the base, so first
                // drive square across onto the line, level with where the robot is, and face the base.
                let along = (pos - point).dot(&forward(toward));
                self.rejoin = Some(point + forward(toward) * along);
            }
            if let Some(target) = self.rejoin {
                let to = target - pos;
                let passed = to.norm() < 2.0 * REJOIN_DONE_MM && to.dot(&forward(ctx.pose.heading_deg)) < 0.0;
                if to.norm() > REJOIN_DONE_MM && !passed {
                    return Self::steer(ctx, heading_of(to), beams);
                }
                if heading_difference_deg(ctx.pose.heading_deg, toward).abs() > REJOIN_FACING_DEG {
                    return Self::turn_to(ctx, toward);
                }
                self.rejoin = None;
            }
            let steer = (lateral / FINAL_LOOKAHEAD_MM).atan().to_degrees().clamp(-FINAL_MAX_STEER_DEG, FINAL_MAX_STEER_DEG);
            // The beams still have the last word on the side: the measured line may be a little off.
            return Self::steer(ctx, toward - steer + f64::from(beams.side()) * FINAL_SIDE_DEG, beams);
        }
        if let Some(f) = self.finder.as_mut() {
            match f.tick(ctx.now_ms, ctx.pose, omni) {
                AxisStep::Drive(w) => return w,
                AxisStep::Found { point, toward_base_deg } => {
                    self.axis = Some((point, toward_base_deg));
                    self.finder = None;
                    return WheelSpeeds::default();
                }
                AxisStep::GiveUp => {
                    self.finder = None;
                    self.line_tries += 1;
                }
            }
        }
        let base = self.base.unwrap_or_default();
        let line_deg = normalize_deg(base.heading_deg + 180.0);
        let emitter = self.emitter.get_or_insert(Vector2::new(base.x_mm, base.y_mm));
        if let Some(consistent) = consistent_emitter(*emitter, receiver(ctx.pose), base.heading_deg, omni) {
            *emitter += (consistent - *emitter) * BEAM_CORRECTION;
        }
        let dist_est = (*emitter - pos).norm();
        if let Some(r) = self.retreat.as_mut() {
            // Backing out of the force field to where the line can be measured, turning back onto the
            // line's heading as it goes (it may have come in at an angle). One frame without a buoy is
            // the IR's noise, not the robot out of the beams: only `RETREAT_OFF_LINE_MS` of none in a
            // row ends the retreat early. (Ending it as soon as one buoy dropped out started a fresh
            // retreat on the next frame, and that flicker used up every try in a fraction of a second.)
            r.off_line_ms = if omni.red || omni.green { 0.0 } else { r.off_line_ms + ctx.dt_ms.max(1.0) };
            let out = (pos - r.from).norm();
            let far_enough = !omni.field && dist_est >= FIND_LINE_FROM_MM + 50.0;
            if far_enough || out > RETREAT_MAX_MM || ctx.now_ms - r.since_ms > RETREAT_MAX_MS || r.off_line_ms > RETREAT_OFF_LINE_MS {
                self.retreat = None;
            } else {
                let err = heading_difference_deg(ctx.pose.heading_deg, line_deg);
                let wheel_base = 2.0 * ctx.settings.f64(keys::ROBOT_WHEEL_OFFSET_MM);
                return wheels_for(-RETREAT_MM_S, (err * TURN_GAIN_PER_S).clamp(-MAX_TURN_DEG_S, MAX_TURN_DEG_S), wheel_base);
            }
        }
        // A try that gave up is not repeated on the spot (it would meet the same obstacle): the next
        // starts `RETRY_NEARER_MM` nearer the base. Right after a retreat the belief's distance is
        // fresh from the force field's edge, so the measurement starts there, in the wedge or beside it
        // (the finder looks for it on both sides).
        let fresh_spot = self.last_try_mm.is_none_or(|d| dist_est < d - RETRY_NEARER_MM);
        let far_try = self.far_tries < LINE_TRIES && fresh_spot && omni.centred();
        let after_retreat = self.measure_after_retreat && (omni.red || omni.green);
        if (far_try || after_retreat) && !omni.field && (FIND_LINE_FROM_MM..=FIND_LINE_TO_MM).contains(&dist_est) {
            if !after_retreat {
                self.far_tries += 1;
            }
            self.measure_after_retreat = false;
            self.last_try_mm = Some(dist_est);
            self.finder = Some(AxisFinder::new(line_deg));
            return WheelSpeeds::default();
        }
        let facing_base = heading_difference_deg(ctx.pose.heading_deg, line_deg).abs() < RETREAT_FACING_DEG;
        if self.retreats < MAX_RETREATS && omni.centred() && omni.field && facing_base {
            // Reached the force field unmeasured (came in from the side, the belief put the base
            // nearer than it is, or the measurements farther out met a shadow): the tracked heading
            // alone is too loose for the re-anchor (and the arrival). Back out of the field and
            // measure there, where the force field's edge has just fixed the distance to the base and
            // nothing stands between it and the robot. At most `MAX_RETREATS` per dock.
            self.retreats += 1;
            self.line_tries += 1;
            self.measure_after_retreat = true;
            self.retreat = Some(Retreat { from: pos, since_ms: ctx.now_ms, off_line_ms: 0.0 });
            return WheelSpeeds::default();
        }
        if beams.centred() {
            // The robot is on the centre line: the emitter lies straight down the line from here.
            let along = forward(line_deg);
            let to = *emitter - pos;
            let lateral = to - along * to.dot(&along);
            *emitter -= lateral * LINE_CORRECTION;
        }
        let to = *emitter - pos;
        let dist = to.norm();
        if beams.field && beams.side() != 0 {
            // Inside the force field yet off the centre line: beside the base, where turning toward
            // the line while driving on would run into the wall it stands against. Step sideways,
            // square to the line, until both buoys are received.
            let across = line_deg + 90.0 * f64::from(beams.side());
            let err = heading_difference_deg(ctx.pose.heading_deg, across);
            if err.abs() > TURN_IN_PLACE_DEG / 2.0 {
                return Self::steer(ctx, across, beams);
            }
            let wheel_base = 2.0 * ctx.settings.f64(keys::ROBOT_WHEEL_OFFSET_MM);
            return wheels_for(SIDESTEP_MM_S, (err * TURN_GAIN_PER_S).clamp(-MAX_TURN_DEG_S, MAX_TURN_DEG_S), wheel_base);
        }
        // Far out: toward the believed emitter. Close in, where a believed emitter a little off would
        // turn the robot sideways, along the believed line: the contacts want it square.
        let ahead = if dist > NEAR_MM && !beams.field { heading_of(to) } else { line_deg };
        // Turned toward the centre line while off it: the wedge narrows toward the base, so steering
        // by it brings the robot onto the contacts whatever the belief.
        let desired = ahead + f64::from(beams.side()) * side_correction_deg(dist);
        Self::steer(ctx, desired, beams)
    }

    fn step(&mut self, ctx: &TaskContext, work: &mut Work) -> Result<TaskStep, TaskError> {
        let beams = Beams::of(ctx);
        if ctx.on_home_base() && !matches!(self.state, State::Failed(_)) {
            if !self.anchored {
                self.anchored = true;
                self.attempts += 1;
                if let Some(b) = self.base {
                    // On the contacts the robot faces the base up to the contacts' play; how far it is
                    // turned within it is voted on by square, the centre line it measured (in its own
                    // frame) and its tracked heading (`reanchor_pose`).
                    let line_off = self.axis.map(|(_, toward)| heading_difference_deg(toward, ctx.pose.heading_deg));
                    self.requests.push(TaskRequest::Reanchor(super::reanchor_pose(b, ctx.pose.heading_deg, line_off)));
                }
            }
            let since = match self.state {
                State::Docked { since_ms } => since_ms,
                _ => ctx.now_ms,
            };
            self.state = State::Docked { since_ms: since };
            // A Create in Safe drops to Passive a moment after the contacts close; done once it has
            // (or after `SETTLE_MS` in Full mode, which does not drop), so the drop is still ours.
            let passive = matches!(ctx.oi_mode, Some(emss_oi::OiMode::Passive | emss_oi::OiMode::Off));
            if passive || ctx.now_ms - since >= SETTLE_MS {
                return Ok(TaskStep::Finished);
            }
            return Ok(TaskStep::Drive(WheelSpeeds::default()));
        }
        let pos = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        for _ in 0..3 {
            let base = self.base.unwrap_or_default(); // set by `tick` before this runs
            let emitter = self.emitter.unwrap_or(Vector2::new(base.x_mm, base.y_mm));
            // The search spots around the emitter as the beams have corrected it.
            let spot_at = |k: usize| Self::spot(Pose { x_mm: emitter.x, y_mm: emitter.y, ..base }, SEARCH_SPOTS[k]);
            match &mut self.state {
                State::Docked { .. } => return Ok(TaskStep::Finished),
                State::Failed(r) => return Err(TaskError::Failed(r.clone())),
                State::Start => {
                    let close = (emitter - pos).norm() <= APPROACH_MM * 1.8;
                    self.state = if beams.any() && close {
                        State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) }
                    } else {
                        State::Route(Route::new(spot_at(0), ROUTE_SPEED_MM_S, ctx.settings.f64(keys::ROBOT_RADIUS_MM)))
                    };
                }
                State::Route(route) => {
                    // Beams in view at the approach point: home from there.
                    if beams.any() && (route.goal() - pos).norm() < 300.0 {
                        self.route_mm += route.planned_mm;
                        self.state = State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) };
                        continue;
                    }
                    match route.tick(ctx, work) {
                        RouteStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                        RouteStep::Arrived => {
                            self.route_mm += route.planned_mm;
                            self.state = if beams.any() {
                                State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) }
                            } else {
                                self.searches += 1;
                                State::Search { spot: 0, route: None, turned_deg: 0.0, last_heading: ctx.pose.heading_deg }
                            };
                        }
                        RouteStep::GaveUp => {
                            self.route_mm += route.planned_mm;
                            self.searches += 1;
                            self.touched.extend_from_slice(route.touched());
                            self.state = Self::wander(spot_at(0), ctx.now_ms, "the way home on the robot's map kept running into obstacles");
                        }
                    }
                }
                State::Wander { seek, since_ms, why, route, replan_ms } => {
                    if beams.any() {
                        self.state = State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) };
                        continue;
                    }
                    if ctx.now_ms - *since_ms > WANDER_MS {
                        self.state = State::Failed(format!(
                            "no Home Base beams seen: {why}, and {:.0} min of searching (following the walls out of the room, re-planning from where it got to) found none; is home_base.pose right ({:.0}, {:.0}) mm, and the base powered?",
                            WANDER_MS / 60_000.0, base.x_mm, base.y_mm
                        ));
                        continue;
                    }
                    if let Some(r) = route {
                        match r.tick(ctx, work) {
                            RouteStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                            step => {
                                self.touched.clear();
                                self.touched.extend_from_slice(r.touched());
                                *route = None;
                                *replan_ms = ctx.now_ms;
                                if step == RouteStep::Arrived {
                                    // At the approach point, and still no beam: search the walls round it.
                                    **seek = Seek::new(spot_at(0));
                                }
                            }
                        }
                    }
                    let before = seek.follows;
                    let w = seek.tick(ctx);
                    self.wall_follows += seek.follows - before;
                    self.touched.extend(seek.take_touched());
                    if self.touched.len() > MAX_TOUCHED {
                        let extra = self.touched.len() - MAX_TOUCHED;
                        self.touched.drain(..extra);
                    }
                    if ctx.now_ms - *replan_ms > WANDER_REPLAN_MS && self.wander_routes < WANDER_ROUTES * self.max_attempts {
                        // The robot may have left the room the map's way failed in: from here the map
                        // may lead on, clear of everything run into so far.
                        self.wander_routes += 1;
                        *replan_ms = ctx.now_ms;
                        *route = Some(Route::avoiding(spot_at(0), ROUTE_SPEED_MM_S, ctx.settings.f64(keys::ROBOT_RADIUS_MM), self.touched.clone()));
                    }
                    return Ok(TaskStep::Drive(w));
                }
                State::Home { lost_ms, started_ms, best } => {
                    // Progress toward the believed emitter, outside the line measurement's sideways cuts.
                    let d = (self.emitter.unwrap_or(Vector2::new(base.x_mm, base.y_mm)) - pos).norm();
                    if self.finder.is_some() || self.retreat.is_some() || self.rejoin.is_some() || d < best.0 - PROGRESS_MM {
                        *best = (d, ctx.now_ms);
                    } else if ctx.now_ms - best.1 > NO_PROGRESS_MS {
                        self.state = self.miss("no nearer the base in 20 s (short of the contacts, or beside them)");
                        continue;
                    }
                    if ctx.bumped() {
                        self.bumps += 1;
                        // Outside the force field the bump is not the base but something between the
                        // robot and it (a table leg, a chair): go round it, a bounded number of times.
                        // A line measurement that runs into it (its advance toward the base meets what
                        // stands on the line) is given up, not the approach.
                        if !beams.field && self.detours < DETOURS_PER_ATTEMPT * self.max_attempts {
                            if self.finder.take().is_some() {
                                self.line_tries += 1;
                            }
                            self.detours += 1;
                            self.state = Self::detour(base, ctx.now_ms);
                            continue;
                        }
                        self.finder = None;
                        self.state = self.miss("bumped while homing on the beams");
                        continue;
                    }
                    if ctx.now_ms - *started_ms > APPROACH_TIMEOUT_MS {
                        self.state = self.miss("an approach took longer than 150 s");
                        continue;
                    }
                    if beams.any() {
                        *lost_ms = 0.0;
                    } else {
                        *lost_ms += ctx.dt_ms.max(1.0);
                        if *lost_ms > LOST_MS {
                            self.searches += 1;
                            self.losses += 1;
                            // Losing the beams is cheap to recover from (turn and look); only a robot
                            // that keeps losing them has a reason to give up.
                            let again_here = self.last_loss.is_some_and(|p| (p - pos).norm() < LOSS_REPEAT_MM);
                            self.last_loss = Some(pos);
                            self.state = if self.losses > LOSSES_PER_ATTEMPT * self.max_attempts {
                                State::Failed(format!("lost the beams {} times while homing (dock.max_attempts × {LOSSES_PER_ATTEMPT})", self.losses))
                            } else if again_here {
                                // Lost again where they were lost before: the way from here toward the
                                // base runs into a shadow (something between the emitter and the
                                // receiver), and turning on the spot only finds the beams to lose them
                                // the same way. Bounce off sideways first, as off an obstacle.
                                self.finder = None;
                                self.detours += 1;
                                Self::detour(base, ctx.now_ms)
                            } else {
                                self.finder = None;
                                State::Search { spot: 0, route: None, turned_deg: 0.0, last_heading: ctx.pose.heading_deg }
                            };
                            continue;
                        }
                    }
                    return Ok(TaskStep::Drive(self.home(ctx, beams)));
                }
                State::Detour { seek, since_ms } => {
                    if seek.bounced() || ctx.now_ms - *since_ms > DETOUR_MS {
                        self.state = State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) };
                        continue;
                    }
                    return Ok(TaskStep::Drive(seek.tick(ctx)));
                }
                State::BackOff { left_ms } => {
                    if *left_ms > 0.0 {
                        *left_ms -= ctx.dt_ms.max(1.0);
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -BACKOFF_MM_S, right_mm_s: -BACKOFF_MM_S }));
                    }
                    if self.axis.is_some() {
                        // The measured line still holds: down it again.
                        self.state = State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) };
                    } else {
                        // Beside the base or against something: start over from the approach point,
                        // in front of the base where the beams can be read cleanly.
                        let approach = self.emitter.unwrap_or(Vector2::new(base.x_mm, base.y_mm)) + forward(base.heading_deg) * APPROACH_MM;
                        self.state = State::Route(Route::new(approach, ROUTE_SPEED_MM_S, ctx.settings.f64(keys::ROBOT_RADIUS_MM)));
                    }
                }
                State::Search { spot, route, turned_deg, last_heading } => {
                    // A glimpse on the way to a search spot where the beams were just lost is the
                    // same shadow's edge again: drive on to the spot and look from there.
                    let glimpse = route.is_some() && self.last_loss.is_some_and(|p| (p - pos).norm() < LOSS_REPEAT_MM);
                    if beams.any() && !glimpse {
                        self.state = State::Home { lost_ms: 0.0, started_ms: ctx.now_ms, best: (f64::INFINITY, ctx.now_ms) };
                        continue;
                    }
                    if let Some(r) = route {
                        match r.tick(ctx, work) {
                            RouteStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                            // A spot the map cannot lead to is searched from as near as it got.
                            RouteStep::Arrived | RouteStep::GaveUp => {
                                *route = None;
                                *turned_deg = 0.0;
                                *last_heading = ctx.pose.heading_deg;
                            }
                        }
                    }
                    *turned_deg += heading_difference_deg(*last_heading, ctx.pose.heading_deg).abs();
                    *last_heading = ctx.pose.heading_deg;
                    if *turned_deg < 360.0 {
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -80.0, right_mm_s: 80.0 }));
                    }
                    *spot += 1;
                    if *spot >= SEARCH_SPOTS.len() {
                        self.state = Self::wander(spot_at(0), ctx.now_ms, "none at the 5 spots around where the base should be");
                        continue;
                    }
                    *route = Some(Route::new(spot_at(*spot), ROUTE_SPEED_MM_S, ctx.settings.f64(keys::ROBOT_RADIUS_MM)));
                    return Ok(TaskStep::Drive(WheelSpeeds::default()));
                }
            }
        }
        Ok(TaskStep::Drive(WheelSpeeds::default()))
    }
}

/// Where the believed emitter must move (the nearest such place, the base's heading taken as
/// known) for a receiver at `rx` to read `beams` from it, or None when it already could: a buoy
/// reaches `BUOY_RANGE_MM`, red alone is received only on the base's left beyond the overlap, green
/// alone on its right, both only inside the overlap, the force field only within its range. The
/// tracked position drifts far more than the heading between docks, and with the belief out by a
/// metre or two the robot would otherwise steer for a place the beams contradict (and the cuts of the
/// line measurement would never start).
fn consistent_emitter(emitter: Vector2<f64>, rx: Vector2<f64>, base_heading_deg: f64, beams: Beams) -> Option<Vector2<f64>> {
    if !beams.any() {
        return None;
    }
    let v = rx - emitter;
    let dist = v.norm().max(1.0);
    let phi = normalize_deg(heading_of(v) - base_heading_deg);
    let (lo, hi) = match (beams.red, beams.green) {
        (true, false) => (BUOY_OVERLAP_DEG + 2.0, BUOY_SECTOR_DEG - 2.0),
        (false, true) => (-(BUOY_SECTOR_DEG - 2.0), -(BUOY_OVERLAP_DEG + 2.0)),
        (true, true) => (-BUOY_OVERLAP_DEG, BUOY_OVERLAP_DEG),
        (false, false) => (-90.0, 90.0), // the force field alone: in front of the base
    };
    // A buoy without the force field: the receiver is beyond the field's reach (the same line of
    // sight carries both).
    let (min_mm, max_mm) = if beams.field { (0.0, FIELD_RANGE_MM) } else { (FIELD_MIN_MM, BUOY_RANGE_MM) };
    let phi_ok = phi.clamp(lo, hi);
    let dist_ok = dist.clamp(min_mm, max_mm);
    if phi_ok == phi && dist_ok == dist {
        return None;
    }
    Some(rx - forward(base_heading_deg + phi_ok) * dist_ok)
}

/// The side correction at `dist_mm` from the believed emitter: from the near to the far value
/// between 300 and 800 mm.
fn side_correction_deg(dist_mm: f64) -> f64 {
    let t = ((dist_mm - 300.0) / 500.0).clamp(0.0, 1.0);
    SIDE_CORRECTION_NEAR_DEG + t * (SIDE_CORRECTION_FAR_DEG - SIDE_CORRECTION_NEAR_DEG)
}

impl Task for DockTask {
    fn name(&self) -> &str {
        "dock"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        if self.base.is_none() {
            self.max_attempts = ctx.settings.i64(keys::DOCK_MAX_ATTEMPTS).clamp(1, 100) as u32;
            self.base = Some(ctx.home_base.ok_or_else(|| {
                TaskError::Failed("no Home Base known: set home_base.pose (x_mm,y_mm,heading_deg) or start the robot on the base".into())
            })?);
        }
        let mut work = Work::new(PLAN_BUDGET);
        self.step(ctx, &mut work)
    }

    fn progress(&self) -> f64 {
        match self.phase() {
            DockPhase::Docked => 1.0,
            DockPhase::Route => 0.1,
            DockPhase::Search => 0.3,
            DockPhase::Home | DockPhase::BackOff => 0.6,
            DockPhase::Failed => 0.0,
        }
    }

    fn figures(&self) -> serde_json::Value {
        serde_json::json!({
            "phase": self.phase().name(),
            "attempts": self.attempts,
            "bumps": self.bumps,
            "detours": self.detours,
            "beams_lost": self.losses,
            "searches": self.searches,
            "wall_follows": self.wall_follows,
            "search_routes": self.wander_routes,
            "docked": self.phase() == DockPhase::Docked,
            "route_mm": self.route_mm,
            "line_measured": self.axis.is_some(),
            "line_tries_given_up": self.line_tries,
            "misses": self.misses,
            "reason": self.failure(),
            "finished_reason": (self.phase() == DockPhase::Docked).then_some("docked: packet 34 reports the Home Base"),
        })
    }

    fn handles_contacts(&self) -> bool {
        // Touching the base is how a dock ends; bumps on the way back off and try again.
        true
    }

    fn expects_dock(&self) -> bool {
        true
    }

    fn homing_on_base(&self) -> bool {
        matches!(self.state, State::Home { .. })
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

    /// The heading the task re-anchors to on arriving on the contacts with the tracked `heading_deg`
    /// (no centre line measured), for a base whose beams point along 30°.
    fn reanchored_heading(heading_deg: f64) -> f64 {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        let base = Pose { x_mm: 100.0, y_mm: 200.0, heading_deg: 30.0 };
        ctx.home_base = Some(base);
        ctx.pose = Pose { heading_deg, ..super::super::docked_pose_at(base) };
        ctx.battery = Some(BatteryView {
            percent: 50.0,
            charge_mah: 1500.0,
            capacity_mah: 3000.0,
            voltage_mv: 15_000.0,
            current_ma: 0.0,
            temperature_c: 25.0,
            charging_state: emss_oi::ChargingState::NotCharging,
            on_home_base: true,
            internal_charger: false,
            time_left_s: None,
            mah_per_m: 1.5,
            consumption_measured: false,
        });
        let mut dock = DockTask::new();
        dock.tick(&ctx).expect("docked");
        match dock.take_requests().as_slice() {
            [TaskRequest::Reanchor(p)] => {
                let docked = super::super::docked_pose_at(base);
                assert!((p.x_mm - docked.x_mm).hypot(p.y_mm - docked.y_mm) < 1e-9, "position: {p:?}");
                heading_difference_deg(docked.heading_deg, p.heading_deg)
            }
            r => panic!("one re-anchor request expected, got {r:?}"),
        }
    }

    /// The Create's packet-17 code for what the omni receiver gets.
    fn ir_code(red: bool, green: bool, field: bool) -> u8 {
        (0..=255u8).find(|&c| Beams::from_ir_byte(c) == Beams { red, green, field }).expect("a Home Base code")
    }

    /// A base at the origin with its beams along 90°, and a context with the robot `ahead_mm` out on
    /// its centre line (`left_mm` to its left, seen from the base), facing it.
    fn near_base(cfg: &Config, ahead_mm: f64, left_mm: f64) -> TaskContext<'_> {
        let base = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 90.0 };
        let mut ctx = TaskContext::new(cfg);
        ctx.home_base = Some(base);
        ctx.dt_ms = 15.0;
        let at = DockTask::spot(base, (ahead_mm, left_mm));
        ctx.pose = Pose { x_mm: at.x, y_mm: at.y, heading_deg: normalize_deg(base.heading_deg + 180.0) };
        ctx
    }

    #[test]
    fn a_retreat_out_of_the_force_field_rides_out_one_buoy_flickering_and_costs_one_try() {
        let cfg = Config::new();
        let mut ctx = near_base(&cfg, 400.0, 0.0);
        let mut dock = DockTask::new();
        ctx.ir_byte = ir_code(true, true, true);
        dock.tick(&ctx).expect("homing");
        assert!(dock.retreat.is_some(), "centred in the field, facing the base, unmeasured: back out to measure");
        assert_eq!(dock.line_tries(), 1);
        // The wedge's edge flickers: every other frame has the red buoy alone. The retreat goes on
        // backing out, and no fresh retreat (another try) starts on the next centred frame.
        for k in 0..40 {
            ctx.now_ms += ctx.dt_ms;
            ctx.ir_byte = if k % 2 == 0 { ir_code(true, false, true) } else { ir_code(true, true, true) };
            let TaskStep::Drive(w) = dock.tick(&ctx).expect("homing") else { panic!("still docking") };
            assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "frame {k}: backing out, got {w:?}");
        }
        assert_eq!(dock.line_tries(), 1, "one retreat, not one per flicker");
        // No buoy at all for longer than the grace: the retreat has left the beams and ends.
        for _ in 0..60 {
            ctx.now_ms += ctx.dt_ms;
            ctx.ir_byte = 255;
            dock.tick(&ctx).expect("homing");
        }
        assert!(dock.retreat.is_none());
    }

    #[test]
    fn far_off_the_measured_line_the_robot_drives_back_onto_it_square_before_the_last_approach() {
        let cfg = Config::new();
        let mut ctx = near_base(&cfg, 1000.0, 0.0);
        ctx.ir_byte = ir_code(true, true, false);
        let mut dock = DockTask::new();
        dock.tick(&ctx).expect("homing");
        let base = ctx.home_base.unwrap();
        let on_line = DockTask::spot(base, (1000.0, 0.0));
        dock.finder = None;
        dock.axis = Some((on_line, -90.0));
        // 400 mm to the base's left of the measured line, 900 mm out, facing the base, red alone.
        let off = DockTask::spot(base, (900.0, 400.0));
        ctx.pose = Pose { x_mm: off.x, y_mm: off.y, heading_deg: -90.0 };
        ctx.ir_byte = ir_code(true, false, false);
        ctx.now_ms += 15.0;
        let TaskStep::Drive(w) = dock.tick(&ctx).expect("homing") else { panic!("still docking") };
        let target = dock.rejoin.expect("rejoining the line");
        assert!((target - DockTask::spot(base, (900.0, 0.0))).norm() < 1e-6, "square across, level with the robot: {target:?}");
        assert!((w.left_mm_s + w.right_mm_s).abs() < 1e-9 && w.left_mm_s != 0.0, "turns on the spot to cross: {w:?}");
        // On the line, still turned across: it faces the base before going on.
        ctx.pose = Pose { x_mm: target.x, y_mm: target.y, heading_deg: 0.0 };
        let TaskStep::Drive(w) = dock.tick(&ctx).expect("homing") else { panic!("still docking") };
        assert!(w.left_mm_s > 0.0 && w.right_mm_s < 0.0, "turning clockwise to face the base (-90°): {w:?}");
        // Facing it: the final approach takes over.
        ctx.pose.heading_deg = -90.0;
        ctx.ir_byte = ir_code(true, true, false);
        let TaskStep::Drive(w) = dock.tick(&ctx).expect("homing") else { panic!("still docking") };
        assert!(dock.rejoin.is_none());
        assert!(w.left_mm_s > 0.0 && w.right_mm_s > 0.0, "down the line: {w:?}");
    }

    #[test]
    fn the_believed_emitter_moves_to_agree_with_the_buoys() {
        // Base heading 0° (beams along +x); a receiver at (1000, 0) relative to a believed emitter at
        // the origin is straight down the centre line, phi 0.
        let e = Vector2::new(0.0, 0.0);
        let rx = Vector2::new(1000.0, 0.0);
        let red = Beams { red: true, green: false, field: false };
        let green = Beams { red: false, green: true, field: false };
        let both = Beams { red: true, green: true, field: false };
        // Centred, on the line: nothing to correct. Nothing received: no evidence either way.
        assert_eq!(consistent_emitter(e, rx, 0.0, both), None);
        assert_eq!(consistent_emitter(e, rx, 0.0, Beams::default()), None);
        // Red alone says the receiver is on the base's left, at least 8° off the line (6° overlap + 2°):
        // the emitter moves so, at the same distance.
        let moved = consistent_emitter(e, rx, 0.0, red).expect("moved");
        let v = rx - moved;
        assert!((v.norm() - 1000.0).abs() < 1e-6);
        assert!((normalize_deg(heading_of(v)) - 8.0).abs() < 1e-6, "phi {}", heading_of(v));
        let v = rx - consistent_emitter(e, rx, 0.0, green).expect("moved");
        assert!((normalize_deg(heading_of(v)) + 8.0).abs() < 1e-6);
        // Already consistent (red at 30° on the left): left alone.
        let rx30 = forward(30.0) * 1500.0;
        assert_eq!(consistent_emitter(e, rx30, 0.0, red), None);
        // A buoy received 3 m out: the emitter is within 2.5 m.
        let far = Vector2::new(3000.0, 0.0);
        let m = consistent_emitter(e, far, 0.0, both).expect("moved");
        assert!(((far - m).norm() - BUOY_RANGE_MM).abs() < 1e-6);
        // The force field is received only close: 650 mm at most.
        let field = Beams { red: true, green: true, field: true };
        let m = consistent_emitter(e, rx, 0.0, field).expect("moved");
        assert!(((rx - m).norm() - FIELD_RANGE_MM).abs() < 1e-6);
        // Both buoys but no field: beyond the field's reach, so not 300 mm away.
        let near = Vector2::new(300.0, 0.0);
        let m = consistent_emitter(e, near, 0.0, both).expect("moved");
        assert!(((near - m).norm() - FIELD_MIN_MM).abs() < 1e-6);
        assert!((m.y).abs() < 1e-6, "along the line: {m:?}");
    }

    /// 4 m from the base, its route begun, then searching (the map's way failed) toward the approach point.
    fn searching(cfg: &Config) -> (TaskContext<'_>, DockTask) {
        let ctx = near_base(cfg, 4000.0, 0.0);
        let mut dock = DockTask::new();
        dock.tick(&ctx).expect("routing");
        dock.state = DockTask::wander(DockTask::spot(ctx.home_base.unwrap(), (APPROACH_MM, 0.0)), ctx.now_ms, "test");
        (ctx, dock)
    }

    #[test]
    fn a_search_after_the_maps_way_failed_follows_the_walls_and_ends_in_a_failure_stopped() {
        let cfg = Config::new();
        let (mut ctx, mut dock) = searching(&cfg);
        let base = ctx.home_base.unwrap();
        // Aiming at the approach point, it meets something head-on: a wall follow begins.
        ctx.bump_left = true;
        ctx.bump_right = true;
        ctx.now_ms += 15.0;
        let TaskStep::Drive(w) = dock.tick(&ctx).expect("searching") else { panic!("still docking") };
        assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "backs off first: {w:?}");
        assert_eq!(dock.figures()["wall_follows"], 1);
        assert_eq!(dock.phase(), DockPhase::Search);
        ctx.bump_left = false;
        ctx.bump_right = false;
        // No beam in ten minutes: a failure with its reason (the Task Manager stops the robot).
        ctx.now_ms += WANDER_MS + 15.0;
        let r = dock.tick(&ctx);
        match r {
            Err(TaskError::Failed(why)) => assert!(why.contains("no Home Base beams seen: test"), "{why}"),
            other => panic!("expected a failure, got {other:?}"),
        }
        assert_eq!(dock.phase(), DockPhase::Failed);
        // A beam in view during the search hands over to homing instead.
        let mut dock = DockTask::new();
        let mut ctx = near_base(&cfg, 2000.0, 0.0);
        dock.tick(&ctx).expect("routing");
        dock.state = DockTask::wander(DockTask::spot(base, (APPROACH_MM, 0.0)), ctx.now_ms, "test");
        ctx.ir_byte = ir_code(true, true, false);
        ctx.now_ms += 15.0;
        dock.tick(&ctx).expect("homing");
        assert_eq!(dock.phase(), DockPhase::Home);
    }

    #[test]
    fn a_search_tries_the_maps_way_again_from_where_it_got_to_clear_of_what_it_ran_into() {
        let cfg = Config::new();
        let (mut ctx, mut dock) = searching(&cfg);
        // Something met while searching is remembered for the next plan.
        ctx.bump_left = true;
        ctx.now_ms += 15.0;
        dock.tick(&ctx).expect("searching");
        ctx.bump_left = false;
        assert_eq!(dock.touched.len(), 1);
        assert_eq!(dock.figures()["search_routes"], 0);
        // A minute on, the map's way is planned again from here.
        for _ in 0..2 {
            ctx.now_ms += WANDER_REPLAN_MS / 2.0 + 15.0;
            dock.tick(&ctx).expect("searching");
        }
        assert_eq!(dock.figures()["search_routes"], 1);
        assert!(matches!(&dock.state, State::Wander { route: Some(r), .. } if r.touched().len() == 1));
        assert_eq!(dock.phase(), DockPhase::Search);
    }

    #[test]
    fn the_reanchor_keeps_the_tracked_heading_within_the_contacts_play() {
        // Facing the base (beams along 30°: the docked heading is 210°) turned by less than the play:
        // the tracked heading is kept, not overwritten by "square".
        assert!((reanchored_heading(218.0) - 8.0).abs() < 1e-9);
        assert!((reanchored_heading(203.5) + 6.5).abs() < 1e-9);
        // Turned beyond what the contacts allow: the tracked heading has drifted; clamp to the play.
        assert!((reanchored_heading(240.0) - super::super::CONTACT_PLAY_DEG).abs() < 1e-9);
        assert!((reanchored_heading(170.0) + super::super::CONTACT_PLAY_DEG).abs() < 1e-9);
    }
}
