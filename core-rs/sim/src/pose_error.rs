//! How far the Core's tracked pose is from the truth over a run (issue 12's figures): the judge's
//! side, like `metrics`. The tracked pose lives in the odometry frame; it is laid over the floor
//! through the start pose (`OdomToFloor`) before it is compared.

use serde::Serialize;

use emss_engine::geometry::{normalize_deg, Pose};
use emss_engine::localisation::PositionUncertainty;

use crate::metrics::OdomToFloor;

/// Mean, 95th percentile, worst and final error of the tracked pose, in mm and degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseErrorFigures {
    pub mean_mm: f64,
    pub p95_mm: f64,
    pub max_mm: f64,
    pub final_mm: f64,
    pub mean_deg: f64,
    pub p95_deg: f64,
    pub max_deg: f64,
    pub final_deg: f64,
    /// How many samples the figures are over.
    pub samples: usize,
    /// Share of the samples with an uncertainty whose true position lay inside the tracked one's 2σ
    /// ellipse (0.86 for an honest Gaussian); `None` when the localisation gave no uncertainty.
    pub within_2sd_share: Option<f64>,
}

/// Collects one (distance, angle) error per sample.
#[derive(Debug, Clone)]
pub struct PoseErrorLog {
    frame: OdomToFloor,
    heading_offset_deg: f64,
    dist_mm: Vec<f32>,
    angle_deg: Vec<f32>,
    /// Samples with a position uncertainty, and of those the ones inside its 2σ ellipse.
    with_sd: usize,
    within_2sd: usize,
}

impl PoseErrorLog {
    /// `odom_start` is the tracked pose the run began with, `true_start` where the robot really stood.
    pub fn new(odom_start: Pose, true_start: Pose) -> Self {
        PoseErrorLog {
            frame: OdomToFloor::new(odom_start, true_start),
            heading_offset_deg: true_start.heading_deg - odom_start.heading_deg,
            dist_mm: Vec::new(),
            angle_deg: Vec::new(),
            with_sd: 0,
            within_2sd: 0,
        }
    }

    /// The error of `tracked` (odometry frame) against `truth` (floor frame).
    pub fn error(&self, truth: Pose, tracked: Pose) -> (f64, f64) {
        let (x, y) = self.frame.to_floor(tracked.x_mm, tracked.y_mm);
        let d = (truth.x_mm - x).hypot(truth.y_mm - y);
        let a = normalize_deg(tracked.heading_deg + self.heading_offset_deg - truth.heading_deg).abs();
        (d, a)
    }

    /// `sd`: the position uncertainty the tracker gave with `tracked` (odometry frame), if any.
    pub fn record(&mut self, truth: Pose, tracked: Pose, sd: Option<PositionUncertainty>) {
        if let Some(m2) = sd.and_then(|u| self.mahalanobis2(truth, tracked, u)) {
            self.with_sd += 1;
            self.within_2sd += usize::from(m2 <= 4.0);
        }
        let (d, a) = self.error(truth, tracked);
        // A non-finite pose is the worst error there is, not a sample to skip.
        self.dist_mm.push(if d.is_finite() { d as f32 } else { f32::MAX });
        self.angle_deg.push(if a.is_finite() { a as f32 } else { 180.0 });
    }

    /// The squared Mahalanobis distance of the truth from `tracked` under `u`, in the odometry frame
    /// where `u` is; `None` when `u` is not a proper covariance.
    fn mahalanobis2(&self, truth: Pose, tracked: Pose, u: PositionUncertainty) -> Option<f64> {
        let (tx, ty) = self.frame.to_odom(truth.x_mm, truth.y_mm);
        let (ex, ey) = (tx - tracked.x_mm, ty - tracked.y_mm);
        let (vxx, vyy, vxy) = (u.sd_x_mm * u.sd_x_mm, u.sd_y_mm * u.sd_y_mm, u.cov_xy_mm2);
        let det = vxx * vyy - vxy * vxy;
        let m2 = (vyy * ex * ex - 2.0 * vxy * ex * ey + vxx * ey * ey) / det;
        (det > 0.0 && m2.is_finite()).then_some(m2)
    }

    pub fn figures(&self) -> Option<PoseErrorFigures> {
        let (d, a) = (summary(&self.dist_mm)?, summary(&self.angle_deg)?);
        Some(PoseErrorFigures {
            mean_mm: d.mean,
            p95_mm: d.p95,
            max_mm: d.max,
            final_mm: d.last,
            mean_deg: a.mean,
            p95_deg: a.p95,
            max_deg: a.max,
            final_deg: a.last,
            samples: self.dist_mm.len(),
            within_2sd_share: (self.with_sd > 0).then(|| self.within_2sd as f64 / self.with_sd as f64),
        })
    }
}

struct Summary {
    mean: f64,
    p95: f64,
    max: f64,
    last: f64,
}

/// The nearest-rank 95th percentile: the smallest sample that at least 95 % of samples do not exceed.
fn summary(v: &[f32]) -> Option<Summary> {
    let last = f64::from(*v.last()?);
    let mut sorted = v.to_vec();
    sorted.sort_by(f32::total_cmp);
    let rank = ((0.95 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    Some(Summary {
        mean: v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64,
        p95: f64::from(sorted[rank - 1]),
        max: f64::from(sorted[sorted.len() - 1]),
        last,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x_mm: f64, y_mm: f64, heading_deg: f64) -> Pose {
        Pose { x_mm, y_mm, heading_deg }
    }

    #[test]
    fn a_tracker_that_follows_the_truth_through_the_start_frame_has_no_error() {
        // The odometry frame starts at the origin facing 0°; the robot really stands at (1000, 2000)
        // facing 90° (up the screen, y down). One metre forward in odometry is (1000, 1000) on the floor.
        let mut log = PoseErrorLog::new(pose(0.0, 0.0, 0.0), pose(1000.0, 2000.0, 90.0));
        log.record(pose(1000.0, 1000.0, 90.0), pose(1000.0, 0.0, 0.0), None);
        let f = log.figures().unwrap();
        assert!(f.max_mm < 1e-6 && f.max_deg < 1e-6, "{f:?}");
    }

    #[test]
    fn percentile_mean_and_final_are_those_of_the_samples() {
        let mut log = PoseErrorLog::new(pose(0.0, 0.0, 0.0), pose(0.0, 0.0, 0.0));
        // Errors 1..=100 mm along x and 0.1..=10° in heading; the last sample is 50 mm / 5°.
        for k in (1..=100).filter(|&k| k != 50).chain([50]) {
            log.record(pose(k as f64, 0.0, k as f64 / 10.0), pose(0.0, 0.0, 0.0), None);
        }
        let f = log.figures().unwrap();
        assert_eq!(f.samples, 100);
        assert!((f.mean_mm - 50.5).abs() < 1e-3, "{f:?}");
        assert!((f.p95_mm - 95.0).abs() < 1e-3, "{f:?}");
        assert!((f.max_mm - 100.0).abs() < 1e-3 && (f.final_mm - 50.0).abs() < 1e-3, "{f:?}");
        assert!((f.p95_deg - 9.5).abs() < 1e-3 && (f.final_deg - 5.0).abs() < 1e-3, "{f:?}");
    }

    #[test]
    fn the_share_inside_the_ellipse_is_taken_in_the_odometry_frame() {
        // The robot really faced 45°: odometry x is the floor's (1, −1)/√2, odometry y its (1, 1)/√2.
        // The tracked position is sure across odometry y (10 mm) and not along odometry x (100 mm).
        let mut log = PoseErrorLog::new(pose(0.0, 0.0, 0.0), pose(0.0, 0.0, 45.0));
        let sd = Some(PositionUncertainty { sd_x_mm: 100.0, sd_y_mm: 10.0, cov_xy_mm2: 0.0 });
        let h = 150.0 / 2f64.sqrt();
        // 150 mm off along odometry x: inside 2σ.
        log.record(pose(h, -h, 45.0), pose(0.0, 0.0, 0.0), sd);
        assert_eq!(log.figures().unwrap().within_2sd_share, Some(1.0));
        // 150 mm off along odometry y: 15σ out.
        log.record(pose(h, h, 45.0), pose(0.0, 0.0, 0.0), sd);
        // No uncertainty given: not counted.
        log.record(pose(h, h, 45.0), pose(0.0, 0.0, 0.0), None);
        assert_eq!(log.figures().unwrap().within_2sd_share, Some(0.5));
        let mut none = PoseErrorLog::new(pose(0.0, 0.0, 0.0), pose(0.0, 0.0, 0.0));
        none.record(pose(1.0, 0.0, 0.0), pose(0.0, 0.0, 0.0), None);
        assert_eq!(none.figures().unwrap().within_2sd_share, None);
    }

    #[test]
    fn heading_error_wraps_and_an_empty_log_has_no_figures() {
        let mut log = PoseErrorLog::new(pose(0.0, 0.0, 0.0), pose(0.0, 0.0, 0.0));
        assert!(log.figures().is_none());
        log.record(pose(0.0, 0.0, 179.0), pose(0.0, 0.0, -179.0), None);
        assert!((log.figures().unwrap().final_deg - 2.0).abs() < 1e-9);
    }
}
