//! Seeking the base when the robot's map cannot lead there. Drift bends the map, so a planned way
//! home can run into walls that are not where the map has them; the base itself is still near where
//! the robot believes it (drift is metres, the buoys reach 2.5 m).
//!
//! Two ways of going about it:
//! - **bounce** (`after_bump`, what a `Detour` round a chair leg needs): back off, turn away by an
//!   angle that changes from one bounce to the next, drive a stretch, aim at the goal again;
//! - **search** (`new`, what a dock whose map failed needs): aim at the believed spot; on meeting an
//!   obstacle follow it, wall on one side, as a Roomba follows walls with only a bumper (arc toward
//!   the wall, on each touch back off a little and turn away a little), until the robot is
//!   `LEAVE_GAIN_MM` nearer the goal than where it met the obstacle and the goal lies on the open side;
//!   then aim again (the "bug" way of reaching a goal among unknown obstacles). A wall between the
//!   robot and a base in another room is followed round the room and through its door, where aiming
//!   again finds the base's side of the wall. A follow that gets no nearer in `FOLLOW_MAX_MM` of wall
//!   ends, and the next one keeps the wall on the other side (the other way round the room). The
//!   spot itself reached without a beam, the robot follows the walls from there (a base stands
//!   against one).
//!
//! The caller stops it as soon as a beam is received, and bounds it in time.

use crate::config::keys;
use crate::geometry::{heading_difference_deg, heading_of};
use crate::kinematics::WheelSpeeds;
use crate::motion::wheels_for;
use crate::sensing::TaskContext;
use nalgebra::Vector2;

const SPEED_MM_S: f64 = 200.0;
const TURN_WHEEL_MM_S: f64 = 100.0;
/// Longest straight toward the goal before turning away to try another line (bounce), mm.
const AIM_LEG_MM: f64 = 3000.0;
/// The stretch driven after turning away from an obstacle (bounce), mm.
const AWAY_LEG_MM: f64 = 900.0;
const BACK_MS: f64 = 700.0;
const BACK_MM_S: f64 = 150.0;
/// An obstacle this close ahead on the range finder counts as a bump, mm.
const AHEAD_MM: f64 = 120.0;
/// Turn-away angles, tried in turn (alternating sides), degrees.
const TURNS_DEG: [f64; 4] = [70.0, -110.0, 130.0, -80.0];
/// Nearer the goal than this, without a beam, the spot is searched from (bounce: another line;
/// search: following the walls round it), mm.
const AT_GOAL_MM: f64 = 300.0;

/// Following an obstacle: the arc toward it (a turn radius of about 380 mm at `SPEED_MM_S`: round a
/// door's jamb into the doorway, not round a whole room), deg/s.
const ARC_DEG_S: f64 = 30.0;
/// Backing off a touch while following, ms (about 45 mm), and the turns away from it: touched on the
/// wall's side only (the wall met at a glancing angle), on both, or on the open side only (a corner
/// or something ahead), degrees.
const FOLLOW_BACK_MS: f64 = 300.0;
const GLANCE_TURN_DEG: f64 = 20.0;
const HEAD_ON_TURN_DEG: f64 = 45.0;
const CORNER_TURN_DEG: f64 = 70.0;
/// Turned this far arcing without touching anything: the wall was lost in open floor; drive straight
/// until something is met, degrees.
const LOST_WALL_DEG: f64 = 330.0;
/// A follow ends (aim again) once the robot is this much nearer the goal than where the follow began
/// and the goal lies on the open side, mm; or, getting no nearer, after this much wall, mm.
const LEAVE_GAIN_MM: f64 = 500.0;
const FOLLOW_MAX_MM: f64 = 25_000.0;
/// The goal counts as on the open side when its bearing, turned toward the open side, is within
/// this of straight ahead... up to nearly behind, degrees.
const OPEN_SIDE_MIN_DEG: f64 = 0.0;
const OPEN_SIDE_MAX_DEG: f64 = 150.0;

#[derive(Debug, Clone, Copy)]
enum Touch {
    None,
    WallSide,
    Both,
    OpenSide,
}

#[derive(Debug, Clone, Copy)]
enum Along {
    /// Arcing toward the wall; `turned_deg` since the last touch.
    Arc { turned_deg: f64, last_heading: f64 },
    Back { left_ms: f64, turn_deg: f64 },
    Turn { target_deg: f64 },
    /// The wall was lost: straight on until something is met.
    Straight,
}

#[derive(Debug, Clone, Copy)]
struct Follow {
    /// How far from the goal the follow began, mm; it may end only nearer by `LEAVE_GAIN_MM`.
    from_goal_mm: f64,
    /// Wall followed since the last gain, mm, and where the robot last was.
    along_mm: f64,
    last: Vector2<f64>,
    step: Along,
}

#[derive(Debug, Clone, Copy)]
enum Leg {
    Aim { from: Vector2<f64> },
    Back { left_ms: f64 },
    Turn { target_deg: f64 },
    Away { from: Vector2<f64> },
    Follow(Follow),
}

pub struct Seek {
    goal: Vector2<f64>,
    leg: Option<Leg>,
    bounces: usize,
    /// Following walls when aiming meets an obstacle (a search), rather than bouncing (a detour).
    follows_walls: bool,
    /// +1: the wall on the robot's right (arcing clockwise); -1: on its left.
    side: f64,
    /// Follows begun, for the figures.
    pub follows: u32,
    /// Where the robot ran into something since the last `take_touched` (tracked frame).
    touched: Vec<Vector2<f64>>,
}

impl Seek {
    /// A search for the base from here: aim at `goal`, follow what is met.
    pub fn new(goal: Vector2<f64>) -> Self {
        Seek { goal, leg: None, bounces: 0, follows_walls: true, side: 1.0, follows: 0, touched: Vec::new() }
    }

    /// A bounce off an obstacle just bumped (back off, turn away, a stretch), then aim at `goal`.
    pub fn after_bump(goal: Vector2<f64>) -> Self {
        Seek { goal, leg: Some(Leg::Back { left_ms: BACK_MS }), bounces: 0, follows_walls: false, side: 1.0, follows: 0, touched: Vec::new() }
    }

    /// Done bouncing off the last obstacle: aiming at the goal again after at least one bounce.
    pub fn bounced(&self) -> bool {
        self.bounces > 0 && matches!(self.leg, Some(Leg::Aim { .. }))
    }

    /// Following a wall now.
    pub fn following(&self) -> bool {
        matches!(self.leg, Some(Leg::Follow(_)))
    }

    /// Where the robot ran into something since the last call (tracked frame): a re-plan on the
    /// map keeps clear of them.
    pub fn take_touched(&mut self) -> Vec<Vector2<f64>> {
        std::mem::take(&mut self.touched)
    }

    /// Where on the robot's outline the bumper (or the range finder) says it met something.
    fn contact(ctx: &TaskContext, pos: Vector2<f64>) -> Vector2<f64> {
        let radius = ctx.settings.f64(keys::ROBOT_RADIUS_MM);
        let (side_deg, beyond_mm) = match (ctx.bump_left, ctx.bump_right) {
            (true, false) => (40.0, 0.0),
            (false, true) => (-40.0, 0.0),
            (true, true) => (0.0, 0.0),
            (false, false) => (0.0, ctx.ir_range_mm.unwrap_or(0.0)),
        };
        pos + crate::geometry::forward(ctx.pose.heading_deg + side_deg) * (radius + beyond_mm)
    }

    fn start_follow(&mut self, pos: Vector2<f64>, touch: Touch) -> Leg {
        self.follows += 1;
        // Met head-on: turn the open side's way before arcing back toward what was met.
        let turn_deg = match touch {
            Touch::None => 0.0,
            _ => HEAD_ON_TURN_DEG + 15.0,
        };
        let step = if matches!(touch, Touch::None) {
            Along::Straight
        } else {
            Along::Back { left_ms: BACK_MS, turn_deg }
        };
        Leg::Follow(Follow { from_goal_mm: (self.goal - pos).norm(), along_mm: 0.0, last: pos, step })
    }

    pub fn tick(&mut self, ctx: &TaskContext) -> WheelSpeeds {
        let pos = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let wheel_base = 2.0 * ctx.settings.f64(keys::ROBOT_WHEEL_OFFSET_MM);
        let ahead = ctx.ir_range_mm.is_some_and(|r| r < AHEAD_MM);
        let blocked = ctx.bumped() || ahead;
        // Which side was touched, seen from the side the wall is kept on.
        let (wall_bump, open_bump) = if self.side > 0.0 { (ctx.bump_right, ctx.bump_left) } else { (ctx.bump_left, ctx.bump_right) };
        let touch = match (wall_bump, open_bump) {
            (true, true) => Touch::Both,
            (true, false) => Touch::WallSide,
            (false, true) => Touch::OpenSide,
            // Something right ahead on the range finder, not yet touched: as if met head-on.
            (false, false) if ahead => Touch::Both,
            (false, false) => Touch::None,
        };
        let leg = *self.leg.get_or_insert(Leg::Aim { from: pos });
        match leg {
            Leg::Aim { .. } | Leg::Away { .. } if blocked => {
                self.touched.push(Self::contact(ctx, pos));
                let next = if self.follows_walls && matches!(leg, Leg::Aim { .. }) {
                    self.start_follow(pos, Touch::Both)
                } else {
                    Leg::Back { left_ms: BACK_MS }
                };
                self.leg = Some(next);
                return self.tick_leg(ctx, pos, wheel_base, touch);
            }
            _ => {}
        }
        self.tick_leg(ctx, pos, wheel_base, touch)
    }

    fn tick_leg(&mut self, ctx: &TaskContext, pos: Vector2<f64>, wheel_base: f64, touch: Touch) -> WheelSpeeds {
        let Some(leg) = self.leg.as_mut() else { return WheelSpeeds::default() };
        match *leg {
            Leg::Back { left_ms } => {
                if left_ms > 0.0 {
                    *leg = Leg::Back { left_ms: left_ms - ctx.dt_ms.max(1.0) };
                    return WheelSpeeds { left_mm_s: -BACK_MM_S, right_mm_s: -BACK_MM_S };
                }
                let turn = TURNS_DEG[self.bounces % TURNS_DEG.len()];
                self.bounces += 1;
                *leg = Leg::Turn { target_deg: ctx.pose.heading_deg + turn };
                WheelSpeeds::default()
            }
            Leg::Turn { target_deg } => {
                let err = heading_difference_deg(ctx.pose.heading_deg, target_deg);
                if err.abs() <= 3.0 {
                    *leg = Leg::Away { from: pos };
                    return WheelSpeeds::default();
                }
                let w = TURN_WHEEL_MM_S * err.signum();
                WheelSpeeds { left_mm_s: -w, right_mm_s: w }
            }
            Leg::Away { from } => {
                if (pos - from).norm() >= AWAY_LEG_MM {
                    *leg = Leg::Aim { from: pos };
                    return WheelSpeeds::default();
                }
                WheelSpeeds { left_mm_s: SPEED_MM_S, right_mm_s: SPEED_MM_S }
            }
            Leg::Aim { from } => {
                let to = self.goal - pos;
                if to.norm() < AT_GOAL_MM || (!self.follows_walls && (pos - from).norm() >= AIM_LEG_MM) {
                    // At the believed spot (or a long way along one line) without a beam: try another
                    // line, or search the walls round the spot.
                    if !self.follows_walls {
                        *leg = Leg::Back { left_ms: 0.0 };
                        return WheelSpeeds::default();
                    }
                    let mut next = self.start_follow(pos, Touch::None);
                    if let Leg::Follow(f) = &mut next {
                        // Only the wall's length ends this follow: the goal is already here.
                        f.from_goal_mm = 0.0;
                    }
                    self.leg = Some(next);
                    return WheelSpeeds::default();
                }
                let err = heading_difference_deg(ctx.pose.heading_deg, heading_of(to));
                if err.abs() > 40.0 {
                    let w = TURN_WHEEL_MM_S * err.signum();
                    return WheelSpeeds { left_mm_s: -w, right_mm_s: w };
                }
                wheels_for(SPEED_MM_S, (err * 2.0).clamp(-45.0, 45.0), wheel_base)
            }
            Leg::Follow(mut f) => {
                let w = self.follow(ctx, pos, wheel_base, touch, &mut f);
                if let Some(l) = self.leg.as_mut() {
                    if matches!(l, Leg::Follow(_)) {
                        *l = Leg::Follow(f);
                    }
                }
                w
            }
        }
    }

    fn follow(&mut self, ctx: &TaskContext, pos: Vector2<f64>, wheel_base: f64, touch: Touch, f: &mut Follow) -> WheelSpeeds {
        let side = self.side;
        f.along_mm += (pos - f.last).norm();
        f.last = pos;
        let to = self.goal - pos;
        let dist = to.norm();
        // Turned toward the open side, where the goal lies: positive.
        let bearing_open = heading_difference_deg(ctx.pose.heading_deg, heading_of(to)) * side;
        let moving = matches!(f.step, Along::Arc { .. } | Along::Straight);
        if moving && dist < f.from_goal_mm - LEAVE_GAIN_MM && (OPEN_SIDE_MIN_DEG..=OPEN_SIDE_MAX_DEG).contains(&bearing_open) {
            // Nearer the goal, and it lies away from the wall: aim at it again.
            self.leg = Some(Leg::Aim { from: pos });
            return WheelSpeeds::default();
        }
        if f.along_mm > FOLLOW_MAX_MM {
            // No nearer along this much wall: the other way round next time.
            self.side = -self.side;
            self.leg = Some(Leg::Aim { from: pos });
            return WheelSpeeds::default();
        }
        // Only driving on reacts to a touch: while backing off or turning away the bumper (or the
        // range finder, which still sees the wall a moment) says nothing new, and reacting again
        // would back off forever without ever turning.
        if !matches!(touch, Touch::None) && moving {
            self.touched.push(Self::contact(ctx, pos));
            let turn_deg = match touch {
                Touch::WallSide => GLANCE_TURN_DEG,
                Touch::Both => HEAD_ON_TURN_DEG,
                _ => CORNER_TURN_DEG,
            };
            f.step = Along::Back { left_ms: FOLLOW_BACK_MS, turn_deg };
        }
        match f.step {
            Along::Back { left_ms, turn_deg } => {
                if left_ms > 0.0 {
                    f.step = Along::Back { left_ms: left_ms - ctx.dt_ms.max(1.0), turn_deg };
                    return WheelSpeeds { left_mm_s: -BACK_MM_S, right_mm_s: -BACK_MM_S };
                }
                // Away from the wall: toward the open side.
                f.step = Along::Turn { target_deg: ctx.pose.heading_deg + turn_deg * side };
                WheelSpeeds::default()
            }
            Along::Turn { target_deg } => {
                let err = heading_difference_deg(ctx.pose.heading_deg, target_deg);
                if err.abs() <= 3.0 {
                    f.step = Along::Arc { turned_deg: 0.0, last_heading: ctx.pose.heading_deg };
                    return WheelSpeeds::default();
                }
                let w = TURN_WHEEL_MM_S * err.signum();
                WheelSpeeds { left_mm_s: -w, right_mm_s: w }
            }
            Along::Arc { turned_deg, last_heading } => {
                let turned = turned_deg + heading_difference_deg(last_heading, ctx.pose.heading_deg).abs();
                if turned > LOST_WALL_DEG {
                    f.step = Along::Straight;
                    return WheelSpeeds::default();
                }
                f.step = Along::Arc { turned_deg: turned, last_heading: ctx.pose.heading_deg };
                // Toward the wall's side: clockwise with the wall on the right.
                wheels_for(SPEED_MM_S, -ARC_DEG_S * side, wheel_base)
            }
            Along::Straight => WheelSpeeds { left_mm_s: SPEED_MM_S, right_mm_s: SPEED_MM_S },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::geometry::{forward, Pose};

    #[test]
    fn a_bounce_backs_off_then_turns_away_then_aims_again() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        ctx.dt_ms = 15.0;
        ctx.pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        let mut s = Seek::after_bump(Vector2::new(2000.0, 0.0));
        let w = s.tick(&ctx);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "a bump backs off: {w:?}");
        for _ in 0..60 {
            s.tick(&ctx);
        }
        let w = s.tick(&ctx);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s > 0.0, "then turns away (counter-clockwise first): {w:?}");
        assert!(!s.following(), "a bounce never follows walls");
    }

    #[test]
    fn a_search_aims_at_the_goal_and_follows_what_it_meets_with_the_wall_on_its_right() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        ctx.dt_ms = 15.0;
        ctx.pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        let mut s = Seek::new(Vector2::new(2000.0, 0.0));
        let w = s.tick(&ctx);
        assert!(w.left_mm_s > 0.0 && (w.left_mm_s - w.right_mm_s).abs() < 1e-9, "straight at the goal ahead: {w:?}");
        ctx.bump_left = true;
        ctx.bump_right = true;
        let w = s.tick(&ctx);
        assert!(s.following() && s.follows == 1);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "met head-on: backs off: {w:?}");
        ctx.bump_left = false;
        ctx.bump_right = false;
        for _ in 0..60 {
            s.tick(&ctx);
        }
        let w = s.tick(&ctx);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s > 0.0, "turns to its left, away from the wall: {w:?}");
        ctx.pose.heading_deg = 60.0;
        s.tick(&ctx);
        let w = s.tick(&ctx);
        assert!(w.left_mm_s > w.right_mm_s && w.right_mm_s > 0.0, "arcs back toward the wall on its right: {w:?}");
        // Touching it on the right only (a glancing touch): a small turn away, and on along it.
        ctx.bump_right = true;
        let w = s.tick(&ctx);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "{w:?}");
        assert!(s.following());
    }

    /// A floor of axis-aligned boxes (x0, y0, x1, y1, mm) the robot (a disc) cannot enter.
    struct Floor(Vec<(f64, f64, f64, f64)>);

    impl Floor {
        /// The nearest point of any box within `radius_mm` of `p`, if one is.
        fn touch(&self, p: Vector2<f64>, radius_mm: f64) -> Option<Vector2<f64>> {
            self.0
                .iter()
                .map(|&(x0, y0, x1, y1)| Vector2::new(p.x.clamp(x0, x1), p.y.clamp(y0, y1)))
                .filter(|q| (q - p).norm() < radius_mm)
                .min_by(|a, b| (a - p).norm().total_cmp(&(b - p).norm()))
        }
    }

    /// Drives a search on `floor` from `start` toward `goal` (a disc robot, bumper across its front
    /// half) until within `reach_mm` of `target` (where the beams would be seen); the simulated ms
    /// that took, or None within `max_ms`.
    fn search(floor: &Floor, start: Pose, goal: Vector2<f64>, target: Vector2<f64>, reach_mm: f64, max_ms: f64) -> Option<f64> {
        let cfg = Config::new();
        let radius = cfg.f64(keys::ROBOT_RADIUS_MM);
        let wheel_base = 2.0 * cfg.f64(keys::ROBOT_WHEEL_OFFSET_MM);
        let mut ctx = TaskContext::new(&cfg);
        ctx.dt_ms = 15.0;
        ctx.pose = start;
        let mut s = Seek::new(goal);
        while ctx.now_ms < max_ms {
            let p = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
            if (p - target).norm() < reach_mm {
                return Some(ctx.now_ms);
            }
            // The bumper is pressed by anything touching the front half, left or right of ahead.
            let ahead = p + forward(ctx.pose.heading_deg) * 2.0;
            let (mut left, mut right) = (false, false);
            if let Some(q) = floor.touch(ahead, radius) {
                let bearing = heading_difference_deg(ctx.pose.heading_deg, heading_of(q - p));
                if bearing.abs() < 90.0 {
                    left = bearing > -10.0;
                    right = bearing < 10.0;
                }
            }
            ctx.bump_left = left;
            ctx.bump_right = right;
            let w = s.tick(&ctx);
            let dt_s = ctx.dt_ms / 1000.0;
            let v = (w.left_mm_s + w.right_mm_s) / 2.0;
            let turn_deg = ((w.right_mm_s - w.left_mm_s) / wheel_base).to_degrees() * dt_s;
            let heading = ctx.pose.heading_deg + turn_deg;
            let next = p + forward(heading) * v * dt_s;
            ctx.pose.heading_deg = crate::geometry::normalize_deg(heading);
            if floor.touch(next, radius).is_none() {
                ctx.pose.x_mm = next.x;
                ctx.pose.y_mm = next.y;
            }
            ctx.now_ms += ctx.dt_ms;
        }
        None
    }

    /// Two 4 m × 4 m rooms side by side with an 800 mm door in the wall between them.
    fn two_rooms(door_y: (f64, f64)) -> Floor {
        Floor(vec![
            (-100.0, -100.0, 8100.0, 0.0),
            (-100.0, 4000.0, 8100.0, 4100.0),
            (-100.0, -100.0, 0.0, 4100.0),
            (8000.0, -100.0, 8100.0, 4100.0),
            (3960.0, 0.0, 4040.0, door_y.0),
            (3960.0, door_y.1, 4040.0, 4000.0),
        ])
    }

    #[test]
    fn a_search_leaves_the_room_through_its_door_for_a_goal_behind_the_wall() {
        // The goal 1.6 m into the east room, straight through the wall from the robot (at least 1.8 m
        // from anywhere in the west room); the door at either end of the wall or in its middle.
        let goal = Vector2::new(5600.0, 1000.0);
        for door in [(3000.0, 3800.0), (200.0, 1000.0), (1800.0, 2600.0)] {
            for start in [Pose { x_mm: 2000.0, y_mm: 1000.0, heading_deg: 0.0 }, Pose { x_mm: 1000.0, y_mm: 3000.0, heading_deg: 135.0 }] {
                let t = search(&two_rooms(door), start, goal, goal, 1000.0, 600_000.0);
                assert!(t.is_some(), "door {door:?}, start {start:?}: not within 1 m of the goal in 10 min");
            }
        }
    }

    #[test]
    fn a_search_reaching_the_spot_without_the_base_there_follows_the_walls_round_it() {
        // The believed spot is in the middle of a room; the base (where the beams would be seen)
        // stands against the far wall's corner, 2.9 m from the spot.
        let floor = Floor(vec![(-100.0, -100.0, 6100.0, 0.0), (-100.0, 5000.0, 6100.0, 5100.0), (-100.0, -100.0, 0.0, 5100.0), (6000.0, -100.0, 6100.0, 5100.0)]);
        let goal = Vector2::new(3000.0, 2500.0);
        let base = Vector2::new(5500.0, 4500.0);
        let t = search(&floor, Pose { x_mm: 1000.0, y_mm: 1000.0, heading_deg: 0.0 }, goal, base, 1000.0, 600_000.0);
        assert!(t.is_some(), "never came within 1 m of the base in 10 min");
    }
}
