//! Where the robot keeps bumping: a spot that has stopped it again and again within a short time.
//!
//! Backing off and turning after a bump is right once. When the map disagrees with the floor (a chair
//! leg the IR ray passes beside, a wall the drifted pose draws a hand's width away, a corner that wedges
//! the body), the next plan leads straight back into the same contact, and the robot hammers it until a
//! stall guard minutes later notices. When the robot has been stopped `REPEATS` times within
//! `WINDOW_MS` standing in nearly the same place, the spot is reported once, so the task stops planning
//! into it. The test is on where the robot stood, not where it was
//! touched: a sweep that goes round a pillar touches it from every side, one bump at each stand.

use std::collections::VecDeque;

use nalgebra::Vector2;

use crate::geometry::{forward, Pose};

/// Bumps made standing this close together are made at one spot, mm: less than a lane, so an edge pass
/// that bumps its way along a wall moves on to new spots.
pub const STAND_RADIUS_MM: f64 = 150.0;
/// How far the spot reaches from its contacts' mean, mm (for what the task gives up around it).
pub const SPOT_RADIUS_MM: f64 = 250.0;
/// Bumps at one spot that make it a spot to leave.
pub const REPEATS: usize = 3;
/// How long a bump counts towards its spot, ms: a loop of back off, turn and drive back takes 2–5 s a
/// round; the same wall met again minutes later is the sweep passing by.
pub const WINDOW_MS: f64 = 30_000.0;
/// Bumps remembered; older ones fall out whatever their age.
const KEPT: usize = 16;

/// Where a bumper half touches the body's outline, relative to the heading (left positive): the
/// middle of the half's arc, or straight ahead for both.
fn contact_deg(left: bool, right: bool) -> f64 {
    match (left, right) {
        (true, false) => 45.0,
        (false, true) => -45.0,
        _ => 0.0,
    }
}

/// A spot the robot has bumped into `REPEATS` times: the contacts' mean, mm in the map's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spot {
    pub centre_mm: Vector2<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct BumpSpots {
    /// (time, where the robot stood, where it was touched).
    recent: VecDeque<(f64, Vector2<f64>, Vector2<f64>)>,
    found: u32,
}

impl BumpSpots {
    /// A bump at `pose` (the tracked pose) on the pressed side(s), at `now_ms`. Returns the spot when
    /// this bump is the `REPEATS`-th made standing within `STAND_RADIUS_MM` in `WINDOW_MS`; the bumps
    /// it is made of are then forgotten, so the same spot is reported again only after as many new ones.
    pub fn bumped(&mut self, now_ms: f64, pose: Pose, radius_mm: f64, left: bool, right: bool) -> Option<Spot> {
        if !(now_ms.is_finite() && pose.x_mm.is_finite() && pose.y_mm.is_finite() && pose.heading_deg.is_finite() && radius_mm.is_finite()) {
            return None;
        }
        let stand = Vector2::new(pose.x_mm, pose.y_mm);
        let contact = stand + forward(pose.heading_deg + contact_deg(left, right)) * radius_mm;
        self.recent.retain(|(t, _, _)| now_ms - *t <= WINDOW_MS);
        if self.recent.len() >= KEPT {
            self.recent.pop_front();
        }
        self.recent.push_back((now_ms, stand, contact));
        let here = |s: &Vector2<f64>| (s - stand).norm() <= STAND_RADIUS_MM;
        let near: Vec<Vector2<f64>> = self.recent.iter().filter(|(_, s, _)| here(s)).map(|(_, _, c)| *c).collect();
        if near.len() < REPEATS {
            return None;
        }
        self.recent.retain(|(_, s, _)| !here(s));
        self.found += 1;
        let centre_mm = near.iter().sum::<Vector2<f64>>() / near.len() as f64;
        Some(Spot { centre_mm })
    }

    /// Spots reported so far (a figure of the run).
    pub fn found(&self) -> u32 {
        self.found
    }

    /// A new stretch of work (after charging, say): old contacts say nothing about the way ahead.
    pub fn clear(&mut self) {
        self.recent.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, h: f64) -> Pose {
        Pose { x_mm: x, y_mm: y, heading_deg: h }
    }

    #[test]
    fn a_pinched_body_turning_on_the_spot_is_a_spot() {
        // Touching a wall on its left and a table behind its right, the robot turns and is pressed
        // by one, then the other: it stands still, and that is what counts.
        let mut s = BumpSpots::default();
        assert_eq!(s.bumped(0.0, at(415.0, 4795.0, -90.0), 165.0, false, true), None);
        assert_eq!(s.bumped(1600.0, at(415.0, 4795.0, -55.0), 165.0, true, false), None);
        assert!(s.bumped(3200.0, at(415.0, 4795.0, -90.0), 165.0, false, true).is_some());
    }

    #[test]
    fn the_third_bump_at_one_spot_reports_it_and_starts_the_count_again() {
        let mut s = BumpSpots::default();
        // A corner: the robot hits it head-on, turns a little, hits it with one side, and so on.
        assert_eq!(s.bumped(0.0, at(1000.0, 1000.0, 0.0), 165.0, true, true), None);
        assert_eq!(s.bumped(2000.0, at(1010.0, 990.0, 20.0), 165.0, true, false), None);
        let spot = s.bumped(4000.0, at(1000.0, 1005.0, -30.0), 165.0, false, true).expect("a spot");
        // The contacts are ahead of the body (head-on at x = 1165, the sides' 45° off), so the spot is.
        assert!((1050.0..1170.0).contains(&spot.centre_mm.x) && (spot.centre_mm.y - 1000.0).abs() < 80.0, "{spot:?}");
        assert_eq!(s.found(), 1);
        // Its bumps are used up: the next two there are not yet a spot.
        assert_eq!(s.bumped(6000.0, at(1000.0, 1000.0, 0.0), 165.0, true, true), None);
        assert_eq!(s.bumped(8000.0, at(1000.0, 1000.0, 0.0), 165.0, true, true), None);
        assert!(s.bumped(10_000.0, at(1000.0, 1000.0, 0.0), 165.0, true, true).is_some());
    }

    #[test]
    fn bumps_far_apart_in_place_or_in_time_are_no_spot() {
        let mut s = BumpSpots::default();
        // Walls of a room met one after another.
        for (i, x) in [0.0, 1000.0, 2000.0, 3000.0, 4000.0].iter().enumerate() {
            assert_eq!(s.bumped(i as f64 * 1000.0, at(*x, 0.0, 0.0), 165.0, true, true), None);
        }
        // The same chair leg three times, but a minute apart: the sweep passing by, not a loop.
        let mut s = BumpSpots::default();
        for i in 0..3 {
            assert_eq!(s.bumped(f64::from(i) * (WINDOW_MS + 1.0), at(0.0, 0.0, 0.0), 165.0, true, true), None);
        }
        // A pillar of 100 mm radius swept round: touched from four sides within seconds, but from
        // stands 530 mm apart.
        let mut s = BumpSpots::default();
        for (i, h) in [0.0_f64, 90.0, 180.0, -90.0].iter().enumerate() {
            let d = forward(*h) * -265.0;
            assert_eq!(s.bumped(i as f64 * 3000.0, at(d.x, d.y, *h), 165.0, true, true), None);
        }
        // An edge pass bumping its way along a wall, 200 mm on between bumps.
        let mut s = BumpSpots::default();
        for i in 0..8 {
            assert_eq!(s.bumped(f64::from(i) * 2000.0, at(f64::from(i) * 200.0, 0.0, 80.0), 165.0, false, true), None);
        }
    }

    #[test]
    fn garbage_poses_are_ignored_without_a_panic() {
        let mut s = BumpSpots::default();
        for _ in 0..5 {
            assert_eq!(s.bumped(0.0, at(f64::NAN, 0.0, 0.0), 165.0, true, true), None);
            assert_eq!(s.bumped(f64::INFINITY, at(0.0, 0.0, 0.0), 165.0, true, true), None);
            assert_eq!(s.bumped(0.0, at(0.0, 0.0, f64::NAN), 165.0, true, false), None);
        }
        assert_eq!(s.found(), 0);
    }
}
