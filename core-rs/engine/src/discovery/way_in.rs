//! The way the robot came in: its recent path with the loops taken out, and whether it has been
//! confined to one small spot for a while.
//!
//! A robot that squeezed through a gap a few centimetres wider than its body (between a chair's legs)
//! may find its map closing that gap once it is inside: the legs seen from within mark a cell more.
//! The planners then see no way out, and the bounce, turning at every contact, rarely lines up with
//! the gap. The trail of the escape does not help either: jostling inside fills it with the pocket.
//! With the loops erased, what is left of the path is the pocket, then the way in.

use std::collections::VecDeque;

use nalgebra::Vector2;

use crate::geometry::{heading_difference_deg, heading_of};
use crate::motion::{Plan, Segment};

/// A point is kept every this far along the path, mm; a new point this close to an older one closes a
/// loop and erases it.
const SPACING_MM: f64 = 100.0;
/// Points kept at most (the oldest go first): 30 m of loop-free path.
const MAX_POINTS: usize = 300;
/// The robot is confined when it has stayed within this distance of one spot…
const CONFINED_MM: f64 = 600.0;
/// …for this long, ms.
const CONFINED_MS: f64 = 60_000.0;
/// The way out ends at the first point this far from where the robot stands, mm…
const OUT_MM: f64 = 1000.0;
/// …or where the path ends, or after `MAX_BACK_MM` of it, if that is at least this far, mm. (A sweep
/// crosses its own path again and again, so little of it is left loop-free: what is left is a short
/// way from the start to here.)
const MIN_OUT_MM: f64 = 500.0;
const MAX_BACK_MM: f64 = 4000.0;
/// Way points of the way out, at least this far apart, mm.
const OUT_SPACING_MM: f64 = 200.0;
/// The way out turns on the spot to face its next leg when that is this far off the heading, deg: a
/// curve would swing the body into what it squeezed past.
const TURN_FIRST_DEG: f64 = 20.0;

#[derive(Debug, Clone, Default)]
pub struct WayIn {
    path: VecDeque<Vector2<f64>>,
    /// The spot the robot has not left by `CONFINED_MM`, and since when, ms.
    spot: Option<(Vector2<f64>, f64)>,
}

impl WayIn {
    pub fn new() -> Self {
        Self::default()
    }

    /// The robot stands at `here` at `now_ms`.
    pub fn visit(&mut self, here: Vector2<f64>, now_ms: f64) {
        if !(here.x.is_finite() && here.y.is_finite() && now_ms.is_finite()) {
            return;
        }
        match self.spot {
            Some((p, _)) if (here - p).norm() <= CONFINED_MM => {}
            _ => self.spot = Some((here, now_ms)),
        }
        if self.path.back().is_some_and(|p| (here - p).norm() < SPACING_MM) {
            return;
        }
        // The newest point at most a spacing away (the last point is farther, or we returned above)
        // closes a loop: all that came after it is erased.
        if let Some(i) = self.path.iter().rposition(|p| (here - p).norm() < SPACING_MM) {
            self.path.truncate(i + 1);
            return;
        }
        if self.path.len() >= MAX_POINTS {
            self.path.pop_front();
        }
        self.path.push_back(here);
    }

    /// The robot has not left a `CONFINED_MM` spot for `CONFINED_MS`.
    pub fn confined(&self, now_ms: f64) -> bool {
        self.spot.is_some_and(|(_, since)| now_ms - since >= CONFINED_MS)
    }

    /// Way points back along the loop-free path from `here`, newest first, until one `OUT_MM` away
    /// (or the path's first point, when that is `MIN_OUT_MM` away); empty when the path does not lead
    /// that far.
    pub fn way_out(&self, here: Vector2<f64>) -> Vec<Vector2<f64>> {
        let mut out: Vec<Vector2<f64>> = Vec::new();
        let mut walked = 0.0;
        let mut prev = here;
        let mut whole_path = true;
        for &p in self.path.iter().rev() {
            walked += (p - prev).norm();
            prev = p;
            if walked > MAX_BACK_MM {
                whole_path = false;
                break;
            }
            let far = (p - here).norm() >= OUT_MM;
            if far || out.last().map_or((p - here).norm() >= OUT_SPACING_MM, |l| (p - l).norm() >= OUT_SPACING_MM) {
                out.push(p);
            }
            if far {
                return out;
            }
        }
        // Walked to the path's start: it ends the way out, if it is far enough. Cut short by
        // `MAX_BACK_MM`, the way out ends where it got to, never at a point farther back along the path.
        if whole_path {
            if let Some(&first) = self.path.front() {
                if out.last() != Some(&first) {
                    out.push(first);
                }
            }
        }
        match out.last() {
            Some(last) if (last - here).norm() >= MIN_OUT_MM => out,
            _ => Vec::new(),
        }
    }

    /// The way out as straight legs through `points` from `here`, turning on the spot first where a leg
    /// is more than `TURN_FIRST_DEG` off the heading.
    pub fn plan(here: Vector2<f64>, heading_deg: f64, points: &[Vector2<f64>], speed_mm_s: f64) -> Plan {
        let mut segments = Vec::new();
        let (mut from, mut heading, mut turned) = (here, heading_deg, 0.0);
        for &to in points {
            if (to - from).norm() < 1.0 {
                continue;
            }
            let leg = heading_of(to - from);
            let turn = heading_difference_deg(heading, leg);
            if turn.abs() > TURN_FIRST_DEG {
                turned += turn;
                segments.push(Segment::Turn { heading_deg: turned, speed_mm_s });
                heading = leg;
            }
            segments.push(Segment::Line { from, to, speed_mm_s });
            from = to;
        }
        Plan::new(segments)
    }

    /// Forget the path and the spot (the robot was carried, or docked).
    pub fn clear(&mut self) {
        self.path.clear();
        self.spot = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    /// In along x to 3 m, then round and round a 200 mm pocket for ten minutes.
    fn into_a_pocket() -> WayIn {
        let mut w = WayIn::new();
        let mut t = 0.0;
        for i in 0..=30 {
            w.visit(v(f64::from(i) * 100.0, 0.0), t);
            t += 500.0;
        }
        for k in 0..1200 {
            let a = f64::from(k) * 0.7;
            w.visit(v(3000.0 + 150.0 * a.cos() - 150.0, 150.0 * a.sin()), t);
            t += 500.0;
        }
        w
    }

    #[test]
    fn jostling_in_a_pocket_leaves_the_way_in() {
        let w = into_a_pocket();
        assert!(w.path.len() < 40, "the loops are erased: {} points", w.path.len());
        let here = v(2900.0, 100.0);
        let out = w.way_out(here);
        let last = *out.last().expect("a way out");
        assert!((last - here).norm() >= OUT_MM, "it leads {OUT_MM} mm away: {last:?}");
        assert!(out.iter().all(|p| p.y.abs() <= 150.0 && p.x <= 3000.0), "along the way in: {out:?}");
        assert!(out.windows(2).all(|p| p[1].x < p[0].x + 1.0), "back the way it came: {out:?}");
    }

    #[test]
    fn confined_after_a_minute_in_one_spot_not_while_driving_on() {
        let w = into_a_pocket();
        assert!(w.confined(30.0 * 500.0 + 600_000.0));
        let mut d = WayIn::new();
        for i in 0..600 {
            d.visit(v(f64::from(i) * 50.0, 0.0), f64::from(i) * 500.0);
        }
        assert!(!d.confined(600.0 * 500.0), "driving on at 100 mm/s is not confined");
        let mut s = WayIn::new();
        s.visit(v(0.0, 0.0), 0.0);
        s.visit(v(10.0, 0.0), 59_000.0);
        assert!(!s.confined(59_000.0), "not yet a minute");
        assert!(s.confined(60_000.0));
    }

    #[test]
    fn a_way_out_cut_short_ends_where_it_got_to_not_at_the_paths_start() {
        // 10 m straight in, then lanes 0.8 m long and 150 mm apart (loop-free, every point within 1 m
        // of the end) for more than `MAX_BACK_MM`.
        let mut w = WayIn::new();
        let mut t = 0.0;
        let mut visit = |w: &mut WayIn, x: f64, y: f64| {
            w.visit(v(x, y), t);
            t += 500.0;
        };
        for i in 0..=100 {
            visit(&mut w, -10_000.0 + f64::from(i) * 100.0, 0.0);
        }
        let mut end = v(0.0, 0.0);
        for lane in 0..6 {
            let y = f64::from(lane) * 150.0;
            for i in 0..=8 {
                let x = if lane % 2 == 0 { f64::from(i) * 100.0 } else { 800.0 - f64::from(i) * 100.0 };
                visit(&mut w, x, y);
                end = v(x, y);
            }
        }
        let out = w.way_out(end);
        assert!(out.iter().all(|p| p.x >= -1.0), "no leg back to the path's start 10 m away: {out:?}");
        if let Some(last) = out.last() {
            assert!((last - end).norm() >= MIN_OUT_MM, "{out:?}");
        }
    }

    #[test]
    fn no_way_out_when_the_path_is_short_and_garbage_is_ignored() {
        let mut w = WayIn::new();
        w.visit(v(0.0, 0.0), 0.0);
        w.visit(v(300.0, 0.0), 1000.0);
        w.visit(v(f64::NAN, 0.0), 2000.0);
        w.visit(v(0.0, f64::INFINITY), 2000.0);
        assert_eq!(w.path.len(), 2);
        assert!(w.way_out(v(400.0, 0.0)).is_empty(), "nothing leads 1.2 m away");
        w.clear();
        assert!(!w.confined(1e9));
    }
}
