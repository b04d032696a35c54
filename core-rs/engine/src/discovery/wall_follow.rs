//! Wall following, as cleaning robots do their edges: keep the wall sensor (on the Create's right) on
//! the wall. The sensor says only "a wall close on the right", so the follower edges left while it
//! sees one and curves back right, tighter the longer it has been lost; a wall ahead (the IR range)
//! or a bump turns it left on the spot until the way ahead is clear. It needs no map, so drift cannot
//! mislead it; it sweeps the strip along walls that lanes planned on the map leave; and the wall it
//! holds is a straight line seen from a known side, which the localisation uses
//! (`localisation::WallLocaliser`).

use nalgebra::Vector2;

use super::bounce::forward_held_back_within_mm;
use crate::config::keys;
use crate::geometry::{distance_mm, heading_difference_deg, Pose};
use crate::kinematics::WheelSpeeds;
use crate::sensing::TaskContext;
use crate::tasks::{TaskError, TaskStep};

/// Forward speed while following, mm/s.
const FOLLOW_SPEED_MM_S: f64 = 200.0;
/// The turn away while the wall is sensed, as half the wheel speed difference, mm/s (about 9°/s at
/// the Create's 258 mm wheel base): gentle, so a straight wall is held in long stretches.
const AWAY_MM_S: f64 = 20.0;
/// Once the wall is lost, the turn back grows by this much per mm driven since (mm/s per mm), up to
/// `MAX_TOWARD_MM_S`: about a 260 mm radius, tight enough to round an outside corner or a leg.
/// Measured on 72 runs against 2 and 0.4 per mm, and 10 or 30 mm/s away: this pair mapped best.
const TOWARD_PER_MM: f64 = 0.8;
const MAX_TOWARD_MM_S: f64 = 100.0;
/// Driving this far without the wall means there is none to follow here: straight on, to find one.
const LOST_MM: f64 = 1200.0;
/// A wall ahead closer than this, from the bumper, is a corner: turn left.
const CORNER_MM: f64 = 120.0;
/// A bump backs off this far, or for at most `BACKUP_MS` (the bumper is at the front only, and
/// something behind stalls the wheels), before the turn.
const BACKUP_MM: f64 = 30.0;
const BACKUP_MS: f64 = 800.0;
/// A turn goes on until the way ahead is clear, and at least this far.
const MIN_TURN_DEG: f64 = 15.0;
/// A turn this long without clearing gives the wall up and seeks another.
const MAX_TURN_DEG: f64 = 300.0;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Straight ahead until a wall is sensed, ahead or on the right.
    Seek,
    /// Along the wall; `lost_at`: where the sensor last lost it (`None` while it sees it).
    Follow { lost_at: Option<Pose> },
    Backup { from: Pose, since_ms: f64 },
    /// Turning left on the spot, `turned_deg` so far; `fresh` on the tick it began (whose heading
    /// change was the phase before's).
    Turn { turned_deg: f64, fresh: bool },
}

/// Follows the wall on the robot's right for `max_s` seconds.
#[derive(Debug, Clone)]
pub struct WallFollow {
    phase: Phase,
    max_s: f64,
    started_ms: Option<f64>,
    last_heading_deg: Option<f64>,
    /// Time with the wall sensor on, s.
    on_wall_s: f64,
    bumps: u32,
}

impl WallFollow {
    pub fn new(max_s: f64) -> Self {
        WallFollow { phase: Phase::Seek, max_s, started_ms: None, last_heading_deg: None, on_wall_s: 0.0, bumps: 0 }
    }

    /// Time so far with the wall sensor on, s.
    pub fn on_wall_s(&self) -> f64 {
        self.on_wall_s
    }

    pub fn bumps(&self) -> u32 {
        self.bumps
    }

    /// The turn since the last tick, deg (positive = left).
    fn turned_deg(&mut self, pose: Pose) -> f64 {
        let d = self.last_heading_deg.map_or(0.0, |h| heading_difference_deg(h, pose.heading_deg));
        self.last_heading_deg = Some(pose.heading_deg).filter(|h| h.is_finite());
        if d.is_finite() {
            d
        } else {
            0.0
        }
    }

    pub fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        let start = *self.started_ms.get_or_insert(ctx.now_ms);
        if ctx.wheel_drop {
            return Err(TaskError::Failed("wheel drop: the robot was lifted or hit a cliff".into()));
        }
        if (ctx.now_ms - start) / 1000.0 >= self.max_s {
            return Ok(TaskStep::Finished);
        }
        let turned = self.turned_deg(ctx.pose);
        if ctx.wall && ctx.dt_ms.is_finite() {
            self.on_wall_s += ctx.dt_ms.max(0.0) / 1000.0;
        }
        let s = ctx.settings;
        let blocked = ctx.ir_range_mm.is_some_and(|d| d < CORNER_MM.max(forward_held_back_within_mm(s)));
        let turn_speed = s.f64(keys::DISCOVERY_TURN_SPEED_MM_S);
        let at = |p: Pose| Vector2::new(p.x_mm, p.y_mm);
        let gone_mm = |p: Pose| distance_mm(at(ctx.pose), at(p));
        let v = FOLLOW_SPEED_MM_S;
        // Each arm either drives or moves to another phase; the phases after a bump or a corner
        // drive on this same tick, so the loop ends within three turns.
        loop {
            self.phase = match self.phase {
                Phase::Seek | Phase::Follow { .. } if ctx.bumped() => {
                    self.bumps += 1;
                    Phase::Backup { from: ctx.pose, since_ms: ctx.now_ms }
                }
                Phase::Seek | Phase::Follow { .. } if blocked => Phase::Turn { turned_deg: 0.0, fresh: true },
                Phase::Seek if ctx.wall => Phase::Follow { lost_at: None },
                Phase::Seek => return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: v, right_mm_s: v })),
                Phase::Follow { .. } if ctx.wall => {
                    self.phase = Phase::Follow { lost_at: None };
                    return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: v - AWAY_MM_S, right_mm_s: v + AWAY_MM_S }));
                }
                Phase::Follow { lost_at } => {
                    let from = lost_at.unwrap_or(ctx.pose);
                    let gone = gone_mm(from);
                    if gone > LOST_MM {
                        Phase::Seek
                    } else {
                        self.phase = Phase::Follow { lost_at: Some(from) };
                        let toward = (TOWARD_PER_MM * gone).min(MAX_TOWARD_MM_S);
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: v + toward, right_mm_s: v - toward }));
                    }
                }
                Phase::Backup { from, since_ms } => {
                    if gone_mm(from) >= BACKUP_MM || ctx.now_ms - since_ms >= BACKUP_MS {
                        Phase::Turn { turned_deg: 0.0, fresh: true }
                    } else {
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -turn_speed, right_mm_s: -turn_speed }));
                    }
                }
                Phase::Turn { turned_deg, fresh } => {
                    let turned_deg = if fresh { turned_deg } else { turned_deg + turned.max(0.0) };
                    if !blocked && !ctx.bumped() && turned_deg >= MIN_TURN_DEG {
                        Phase::Follow { lost_at: None }
                    } else if turned_deg >= MAX_TURN_DEG {
                        Phase::Seek
                    } else {
                        self.phase = Phase::Turn { turned_deg, fresh: false };
                        return Ok(TaskStep::Drive(WheelSpeeds { left_mm_s: -turn_speed, right_mm_s: turn_speed }));
                    }
                }
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::geometry::{forward, normalize_deg};
    use crate::kinematics::exact_step;
    use nalgebra::Vector2;

    const R: f64 = 165.0;

    /// Rooms of axis-aligned boxes (`[x0, y0, x1, y1]`, mm): the walls the test robot meets.
    struct Room {
        boxes: Vec<[f64; 4]>,
        /// Everything outside this box is wall too.
        bounds: [f64; 4],
    }

    impl Room {
        /// The distance from `p` to the nearest surface.
        fn clearance(&self, p: Vector2<f64>) -> f64 {
            let [x0, y0, x1, y1] = self.bounds;
            let mut d = (p.x - x0).min(x1 - p.x).min(p.y - y0).min(y1 - p.y);
            for [a, b, c, e] in &self.boxes {
                let dx = (a - p.x).max(p.x - c).max(0.0);
                let dy = (b - p.y).max(p.y - e).max(0.0);
                d = d.min(dx.hypot(dy));
            }
            d
        }

        /// How far a ray from `p` along `heading_deg` goes before a surface, if within `reach_mm`
        /// (marched in 1 mm steps: plenty for a test).
        fn ray(&self, p: Vector2<f64>, heading_deg: f64, reach_mm: f64) -> Option<f64> {
            let f = forward(heading_deg);
            (0..=reach_mm as usize).map(|i| i as f64).find(|t| self.clearance(p + f * *t) <= 0.0)
        }
    }

    struct Run {
        poses: Vec<Pose>,
        /// Where the bumper was pressed.
        bumps: Vec<Pose>,
        min_clearance_mm: f64,
        follow: WallFollow,
    }

    /// Drives the follower in `room` with exact odometry for `seconds`: a step into a wall is
    /// refused (as the emulator's collision does) and presses the bumper; the IR looks ahead from the
    /// bumper, the wall sensor (as `sensing::wall_sensor` places it) 50 mm to the right.
    fn drive(room: &Room, start: Pose, seconds: f64) -> Run {
        let cfg = Config::new();
        let mut follow = WallFollow::new(seconds);
        let mut pose = start;
        let mut cmd = WheelSpeeds::default();
        let mut run = Run { poses: Vec::new(), bumps: Vec::new(), min_clearance_mm: f64::MAX, follow: WallFollow::new(0.0) };
        for k in 0.. {
            let next = exact_step(pose, cmd, 15.0, 258.0);
            let bumped = room.clearance(Vector2::new(next.x_mm, next.y_mm)) < R;
            pose = if bumped { Pose { heading_deg: next.heading_deg, ..pose } } else { next };
            let c = Vector2::new(pose.x_mm, pose.y_mm);
            run.min_clearance_mm = run.min_clearance_mm.min(room.clearance(c) - R);
            run.poses.push(pose);
            let sensor = c + forward(pose.heading_deg - 60.0) * (R - 5.0);
            let mut ctx = TaskContext::new(&cfg);
            ctx.now_ms = k as f64 * 15.0;
            ctx.dt_ms = 15.0;
            ctx.pose = pose;
            ctx.ir_range_mm = room.ray(c + forward(pose.heading_deg) * R, pose.heading_deg, 800.0);
            ctx.wall = room.ray(sensor, pose.heading_deg - 90.0, 50.0).is_some();
            ctx.bump_left = bumped;
            ctx.bump_right = bumped;
            if bumped {
                run.bumps.push(pose);
            }
            match follow.tick(&ctx).unwrap() {
                TaskStep::Drive(w) => cmd = w,
                TaskStep::Finished => break,
            }
        }
        run.follow = follow;
        run
    }

    /// The share of the stretch `from`..`to` (mm along the wall) that the body's edge came within
    /// `gap_mm` of, in 50 mm pieces; `along(p)` and `off(p)` give a pose's place along and its
    /// centre's distance from the wall.
    fn hugged_share(run: &Run, from: f64, to: f64, gap_mm: f64, along: impl Fn(&Pose) -> f64, off: impl Fn(&Pose) -> f64) -> f64 {
        let pieces = ((to - from) / 50.0) as usize;
        let hugged = (0..pieces)
            .filter(|i| {
                let a = from + *i as f64 * 50.0 + 25.0;
                run.poses.iter().any(|p| (along(p) - a).abs() <= 25.0 && off(p) - R <= gap_mm)
            })
            .count();
        hugged as f64 / pieces as f64
    }

    #[test]
    fn in_a_square_room_it_finds_a_wall_and_goes_round_the_room_along_all_four() {
        let room = Room { boxes: vec![], bounds: [0.0, 0.0, 4000.0, 4000.0] };
        let run = drive(&room, Pose { x_mm: 2000.0, y_mm: 1500.0, heading_deg: 30.0 }, 180.0);
        assert!(run.min_clearance_mm >= -1e-9, "the body crossed a wall by {:.1} mm", -run.min_clearance_mm);
        // Each wall but its last 400 mm at either end (the corners a round body cannot fill).
        let walls: [(&str, Box<dyn Fn(&Pose) -> f64>, Box<dyn Fn(&Pose) -> f64>); 4] = [
            ("x = 0", Box::new(|p: &Pose| p.y_mm), Box::new(|p: &Pose| p.x_mm)),
            ("x = 4000", Box::new(|p: &Pose| p.y_mm), Box::new(|p: &Pose| 4000.0 - p.x_mm)),
            ("y = 0", Box::new(|p: &Pose| p.x_mm), Box::new(|p: &Pose| p.y_mm)),
            ("y = 4000", Box::new(|p: &Pose| p.x_mm), Box::new(|p: &Pose| 4000.0 - p.y_mm)),
        ];
        for (name, along, off) in walls {
            let share = hugged_share(&run, 400.0, 3600.0, 60.0, along, off);
            assert!(share >= 0.9, "the wall {name} was hugged along {:.0} % of its length", share * 100.0);
        }
        // Once it has a wall, the sensor is on it most of the time.
        // Along a straight wall the sensor holds it, not the bumper: every bump is at a corner.
        assert!(run.follow.bumps() > 0 && run.follow.on_wall_s() > 20.0, "it met the walls: {} bumps, {:.0} s on the wall", run.follow.bumps(), run.follow.on_wall_s());
        for b in &run.bumps {
            let to_corner = (b.x_mm.min(4000.0 - b.x_mm)).hypot(b.y_mm.min(4000.0 - b.y_mm));
            assert!(to_corner <= 700.0, "a bump {to_corner:.0} mm from the nearest corner: {b:?}");
        }
    }

    #[test]
    fn it_rounds_an_outside_corner_and_goes_round_a_pillar_close_to_it() {
        // A 1 m square pillar in the middle of a large room; the robot starts beside its west face,
        // the face on its right (heading 90° is up, −y), 20 mm off.
        let room = Room { boxes: vec![[3500.0, 3500.0, 4500.0, 4500.0]], bounds: [0.0, 0.0, 8000.0, 8000.0] };
        let start = Pose { x_mm: 3500.0 - R - 20.0, y_mm: 4300.0, heading_deg: 90.0 };
        let run = drive(&room, start, 60.0);
        assert!(run.min_clearance_mm >= -1e-9, "the body crossed a wall by {:.1} mm", -run.min_clearance_mm);
        // The angle about the pillar's centre, unwrapped: a full turn means it went all the way round.
        let centre = Vector2::new(4000.0, 4000.0);
        let mut total_deg = 0.0;
        let mut last: Option<f64> = None;
        let mut farthest_mm: f64 = 0.0;
        for p in &run.poses {
            let d = Vector2::new(p.x_mm, p.y_mm) - centre;
            let a = d.y.atan2(d.x).to_degrees();
            if let Some(l) = last {
                total_deg += normalize_deg(a - l);
            }
            last = Some(a);
            let surface_gap = room.clearance(Vector2::new(p.x_mm, p.y_mm)) - R;
            farthest_mm = farthest_mm.max(surface_gap);
        }
        assert!(total_deg.abs() >= 360.0, "went {total_deg:.0}° round the pillar in 60 s");
        assert!(farthest_mm <= 250.0, "strayed {farthest_mm:.0} mm from the pillar");
    }

    #[test]
    fn a_bump_backs_off_then_turns_left_and_the_spell_ends_on_time() {
        let cfg = Config::new();
        let mut f = WallFollow::new(10.0);
        let mut ctx = TaskContext::new(&cfg);
        ctx.dt_ms = 15.0;
        ctx.bump_right = true;
        let TaskStep::Drive(w) = f.tick(&ctx).unwrap() else { panic!("drives") };
        assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "backs off first: {w:?}");
        ctx.bump_right = false;
        ctx.now_ms = BACKUP_MS + 1.0;
        let TaskStep::Drive(w) = f.tick(&ctx).unwrap() else { panic!("drives") };
        assert!(w.right_mm_s > 0.0 && w.left_mm_s < 0.0, "then turns left on the spot: {w:?}");
        assert_eq!(f.bumps(), 1);
        ctx.now_ms = 10_000.0;
        assert!(matches!(f.tick(&ctx), Ok(TaskStep::Finished)));
        let mut g = WallFollow::new(10.0);
        ctx.now_ms = 0.0;
        ctx.wheel_drop = true;
        assert!(g.tick(&ctx).is_err(), "a wheel drop ends it");
    }
}
