//! Self-sustaining work (issue 11; the report's glossary: a robot that "realizes if its job is
//! finished or the battery status is low and reacts correspondingly"): the Dock task brings the robot
//! home onto the Home Base's contacts, the mission explores, goes home when the battery says so,
//! charges and carries on.

pub mod axis;
pub mod beams;
pub mod dock;
pub mod mission_task;
pub mod route;
pub mod seek;

pub use dock::DockTask;

use crate::geometry::{forward, normalize_deg, Pose};

/// On the Home Base's contacts the robot's centre is this far in front of the emitter, facing it.
pub const HOME_BASE_CONTACT_OFFSET_MM: f64 = 200.0;

/// The robot's pose on the contacts of a Home Base whose emitter is at `base`.
pub fn docked_pose_at(base: Pose) -> Pose {
    let f = forward(base.heading_deg) * HOME_BASE_CONTACT_OFFSET_MM;
    Pose { x_mm: base.x_mm + f.x, y_mm: base.y_mm + f.y, heading_deg: normalize_deg(base.heading_deg + 180.0) }
}

/// The emitter pose of a Home Base whose contacts a robot at `docked` sits on.
pub fn home_base_from_docked(docked: Pose) -> Pose {
    let f = forward(docked.heading_deg) * HOME_BASE_CONTACT_OFFSET_MM;
    Pose { x_mm: docked.x_mm + f.x, y_mm: docked.y_mm + f.y, heading_deg: normalize_deg(docked.heading_deg + 180.0) }
}
pub use mission_task::{ExploreFactory, MissionPhase, MissionTask};
