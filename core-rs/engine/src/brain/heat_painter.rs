//! Painting the heat map (report 5.3.6.2) from what the robot does: an open-area trail along the
//! tracked path, collision heat where a bumper touched, object heat where the IR saw something.

use crate::config::{keys, Config};
use crate::geometry::{forward, Pose};
use crate::maps::heat::{HeatChannel, HeatMap};
use crate::tracker::TrackerMove;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatSettings {
    pub spot_mm: f64,
    pub open_opacity: f64,
    pub collision_opacity: f64,
    pub object_opacity: f64,
    pub open_rgb: [u8; 3],
    pub collision_rgb: [u8; 3],
}

impl HeatSettings {
    pub fn from_config(c: &Config) -> Self {
        HeatSettings {
            spot_mm: c.f64(keys::HEAT_SPOT_SIZE_MM),
            open_opacity: c.f64(keys::HEAT_OPACITY_OPEN_AREA) / 100.0,
            collision_opacity: c.f64(keys::HEAT_OPACITY_COLLISION) / 100.0,
            object_opacity: c.f64(keys::HEAT_OPACITY_OBJECT) / 100.0,
            // Colours are validated on set and import (`Kind::Color`): no fallback needed here.
            open_rgb: c.color(keys::HEAT_OPEN_AREA_COLOR),
            collision_rgb: c.color(keys::HEAT_COLLISION_AREA_COLOR),
        }
    }
}

#[derive(Debug)]
pub struct HeatPainter {
    pub settings: HeatSettings,
    last_trail: Option<(f64, f64)>,
}

impl HeatPainter {
    pub fn new(settings: HeatSettings) -> Self {
        HeatPainter { settings, last_trail: None }
    }

    /// Open-area heat along the tracked path: a spot whenever the robot moved a quarter spot.
    pub fn paint_trail(&mut self, heat: &mut HeatMap, moves: &[TrackerMove]) {
        let h = self.settings;
        let spacing = (h.spot_mm / 4.0).max(1.0);
        for m in moves {
            let (lx, ly) = *self.last_trail.get_or_insert((m.from.x_mm, m.from.y_mm));
            let (dx, dy) = (m.to.x_mm - lx, m.to.y_mm - ly);
            let dist = (dx * dx + dy * dy).sqrt();
            if dist < spacing {
                continue;
            }
            // At most 64 spots per move so a wild reading cannot stall a tick.
            let n = ((dist / spacing).floor() as usize).min(64);
            for k in 1..=n {
                let t = k as f64 / n as f64;
                let _ = heat.register_heat(HeatChannel::OpenArea, lx + dx * t, ly + dy * t, h.open_opacity, h.spot_mm);
            }
            self.last_trail = Some((m.to.x_mm, m.to.y_mm));
        }
    }

    /// Collision heat where the bumper touched: `reach_mm` ahead, turned towards the side hit.
    pub fn collision(&self, heat: &mut HeatMap, pose: Pose, left: bool, right: bool, reach_mm: f64) {
        let side_deg = match (left, right) {
            (true, false) => 30.0,
            (false, true) => -30.0,
            _ => 0.0,
        };
        self.spot(heat, pose, side_deg, reach_mm, self.settings.collision_opacity);
    }

    /// Object heat straight ahead, `reach_mm` from the centre (the IR's obstacle).
    pub fn object(&self, heat: &mut HeatMap, pose: Pose, reach_mm: f64) {
        self.spot(heat, pose, 0.0, reach_mm, self.settings.object_opacity);
    }

    fn spot(&self, heat: &mut HeatMap, pose: Pose, angle_deg: f64, reach_mm: f64, opacity: f64) {
        let at = forward(pose.heading_deg + angle_deg) * reach_mm;
        let _ = heat.register_heat(HeatChannel::CollisionArea, pose.x_mm + at.x, pose.y_mm + at.y, opacity, self.settings.spot_mm);
    }
}
