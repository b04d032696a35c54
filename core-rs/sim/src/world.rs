//! A minimal world for testing exploration tasks: the ground-truth map, exact kinematics, the IR as
//! a ray cast from the bumper, and bumps when the next step would overlap a wall (the robot then
//! stays put). The task only ever sees the TaskContext. Used by the exploration tests.

use emss_emulator::physical::PhysicalMap;
use emss_engine::config::Config;
use emss_engine::geometry::{forward, heading_difference_deg, heading_of, Pose};
use emss_engine::kinematics::exact_step;
use emss_engine::sensing::TaskContext;
use emss_engine::tasks::{Task, TaskStep};

pub struct Outcome {
    pub finished: bool,
    pub sim_s: f64,
    pub trail: Vec<Pose>,
    pub overlaps: u32,
    pub bumps: u32,
}

pub fn run(task: &mut dyn Task, world: &PhysicalMap, start: Pose, max_s: f64, cfg: &Config) -> Outcome {
    let dt = 15.0;
    let radius = 165.0;
    let mut pose = start;
    let mut bump = (false, false);
    let mut out = Outcome { finished: false, sim_s: 0.0, trail: vec![start], overlaps: 0, bumps: 0 };
    let mut t = 0.0;
    while t < max_s * 1000.0 {
        let mut ctx = TaskContext::new(cfg);
        ctx.now_ms = t;
        ctx.dt_ms = dt;
        // Odometry = truth here: the tasks' logic is under test, not the tracker.
        ctx.pose = Pose { x_mm: pose.x_mm - start.x_mm, y_mm: pose.y_mm - start.y_mm, heading_deg: pose.heading_deg };
        let front = forward(pose.heading_deg) * radius;
        ctx.ir_range_mm = world.ray_cast(pose.x_mm + front.x, pose.y_mm + front.y, pose.heading_deg, 800.0);
        ctx.bump_left = bump.0;
        ctx.bump_right = bump.1;
        let cmd = match task.tick(&ctx) {
            Ok(TaskStep::Drive(w)) => w,
            Ok(TaskStep::Finished) => {
                out.finished = true;
                break;
            }
            Err(e) => panic!("task error {e}"),
        };
        let next = exact_step(pose, cmd, dt, 258.0);
        if world.disc_collides(next.x_mm, next.y_mm, radius) {
            // Which half of the bumper: contact direction relative to the heading.
            let pts = world.contact_points(next.x_mm, next.y_mm, radius + 2.0);
            let (mut l, mut r) = (false, false);
            for p in pts {
                let rel = heading_difference_deg(pose.heading_deg, heading_of(p - nalgebra::Vector2::new(pose.x_mm, pose.y_mm)));
                if rel.abs() <= 100.0 {
                    if rel > 10.0 { l = true } else if rel < -10.0 { r = true } else { l = true; r = true }
                }
            }
            if !(l || r) { l = true; r = true; }
            if !bump.0 && !bump.1 { out.bumps += 1; }
            bump = (l, r);
            // Turning in place is still allowed (the Create can rotate against a wall).
            let turned = Pose { heading_deg: next.heading_deg, ..pose };
            if !world.disc_collides(turned.x_mm, turned.y_mm, radius) { pose = turned; }
        } else {
            bump = (false, false);
            pose = next;
        }
        if world.disc_collides(pose.x_mm, pose.y_mm, radius - 1.0) { out.overlaps += 1; }
        out.trail.push(pose);
        t += dt;
    }
    out.sim_s = t / 1000.0;
    out
}
