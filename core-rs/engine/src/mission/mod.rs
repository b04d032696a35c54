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
pub use mission_task::{ExploreFactory, MissionPhase, MissionTask};
