//! A tiny ideal kinematic loop (exact arc step, perfect odometry, one tick of command latency)
//! to test task geometry without the emulator.
use crate::config::Config;
use crate::geometry::Pose;
use crate::kinematics::WheelSpeeds;
use crate::kinematics::exact_step;
use super::{Task, TaskContext, TaskStep};

pub struct Run {
    pub pose: Pose,
    pub ticks: u32,
    pub finished: bool,
    pub max_wheel_mm_s: f64,
    pub trail: Vec<Pose>,
}

pub fn run(task: &mut dyn Task, start: Pose, max_s: f64) -> Run {
    let cfg = Config::new();
    let dt = 15.0;
    let mut pose = start;
    let mut cmd = WheelSpeeds::default();
    let mut out = Run { pose, ticks: 0, finished: false, max_wheel_mm_s: 0.0, trail: vec![] };
    while (out.ticks as f64) * dt / 1000.0 < max_s {
        let mut ctx = TaskContext::new(&cfg);
        ctx.now_ms = out.ticks as f64 * dt;
        ctx.dt_ms = dt;
        ctx.pose = pose;
        // The command decided on this tick takes effect for the next interval; the one before
        // moves the robot now (the Create's one-frame latency).
        pose = exact_step(pose, cmd, dt, 258.0);
        out.trail.push(pose);
        match task.tick(&ctx) {
            Ok(TaskStep::Drive(w)) => {
                out.max_wheel_mm_s = out.max_wheel_mm_s.max(w.left_mm_s.abs()).max(w.right_mm_s.abs());
                cmd = w
            }
            Ok(TaskStep::Finished) => {
                out.finished = true;
                cmd = WheelSpeeds::default();
                break;
            }
            Err(e) => panic!("task error {e}"),
        }
        out.ticks += 1;
    }
    // Let the last command's tick play out.
    pose = exact_step(pose, cmd, dt, 258.0);
    out.pose = pose;
    out
}
