//! The wall localisation in the closed loop: the Core drives the emulated Create through the OI bytes
//! with odometry noise on (table 7-1), and its tracked pose is judged against the emulator's truth.

use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;
use emss_engine::localisation::LocalisationStatus;
use emss_sim::headless::{run_on_map, RunOptions, RunResult};
use emss_sim::pose_error::PoseErrorFigures;

const MM_PER_PX: f64 = 20.0;
const LOCALISATION: &str = "walls";

/// A right-angled flat: a 7 m × 5 m box split by a wall with a door, and a cupboard.
fn flat() -> PhysicalMap {
    let (w, h) = (350u32, 250u32);
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    for row in 0..h {
        for col in 0..w {
            let (x, y) = ((f64::from(col) + 0.5) * MM_PER_PX, (f64::from(row) + 0.5) * MM_PER_PX);
            let outer = x < 60.0 || y < 60.0 || x > 6940.0 || y > 4940.0;
            let split = (4000.0..4100.0).contains(&x) && !(2000.0..2900.0).contains(&y);
            let cupboard = (1200.0..1800.0).contains(&x) && (3900.0..4940.0).contains(&y);
            if outer || split || cupboard {
                rgba[((row * w + col) * 4 + 3) as usize] = 255;
            }
        }
    }
    PhysicalMap::from_rgba(w, h, &rgba, MM_PER_PX).expect("the flat is a valid map")
}

fn run(localisation: &str, seed: u64) -> RunResult {
    let mut o = RunOptions::new("spline-discovery", Pose { x_mm: 2000.0, y_mm: 2500.0, heading_deg: 0.0 });
    o.noise = true;
    o.seed = seed;
    o.max_sim_s = 1200.0;
    // The path these figures were measured on: the height map first, then the sweep phase on the cut
    // level (the coverage sweep's lanes are another workload; issue 12's benchmark measures it).
    o.settings = vec![("tracker.localisation".into(), localisation.into()), ("spline_discovery.sweep_planner".into(), "cut_level".into())];
    o.params = vec![("mode".into(), "map_then_sweep".into())];
    run_on_map(flat(), &o, &mut |_| {}).expect("the run starts")
}

/// One seed with odometry alone and with `localisation`: both runs' pose errors and the localiser's
/// status.
fn against_odometry_alone(localisation: &str, seed: u64) -> (PoseErrorFigures, PoseErrorFigures, LocalisationStatus) {
    let alone = run("none", seed).pose_error.expect("figures");
    let with = run(localisation, seed);
    let status = with.localisation.expect("localisation status");
    let figures = with.pose_error.expect("figures");
    eprintln!("seed {seed}: odometry alone {alone:?}\n  {localisation} {figures:?}\n  {status:?}");
    (alone, figures, status)
}

/// `walls` (the default, a fixed share of each line's disagreement) and `walls-filter` (the Kalman heading
/// filter), 20 min, seeds 1–4, against odometry alone. Asserted: the prior is on and corrects on every run,
/// and the heading p95 is below odometry alone's on at least 3 of the 4 seeds and on their sum (one seed
/// alone is rerouted by any change to the exploration; see the scan matcher's test). Measured: heading
/// p95 odometry alone 8.1 / 8.5 / 25.0 / 9.1° (seeds 1–4), walls 4.9 / 2.8 / 4.2 / 3.2°, walls-filter
/// 4.9 / 3.0 / 4.0 / 3.0°; the 3° bound is held on one seed only.
#[test]
fn walls_keep_the_tracked_heading_where_odometry_alone_drifts() {
    for localisation in [LOCALISATION, "walls-filter"] {
        let (mut alone_deg, mut walls_deg, mut better) = (0.0, 0.0, 0);
        for seed in 1..=4 {
            let (alone, walls, status) = against_odometry_alone(localisation, seed);
            assert!(status.heading.right_angled && status.heading.corrections >= 5, "{localisation}, seed {seed}: {status:?}");
            better += usize::from(walls.p95_deg < alone.p95_deg);
            alone_deg += alone.p95_deg;
            walls_deg += walls.p95_deg;
        }
        assert!(better >= 3, "{localisation}: heading p95 below odometry alone's on only {better} of 4 seeds");
        assert!(walls_deg < alone_deg, "{localisation}: heading p95 summed over 4 seeds {walls_deg:.1}° vs {alone_deg:.1}° alone");
    }
}

/// The scan matcher in the same flat, 20 min, seeds 1–4, against odometry alone. One seed is not enough:
/// any change to how the robot explores reroutes it, and a single run's figures then move by more than
/// the matcher's effect (measured on seeds 1–8 before and after the wall sensor's cells entered the
/// robot map: "lost" on 3 / 8 and 2 / 8 runs, on different seeds). Measured (seeds 1–4): heading p95
/// 5.3 / 5.5 / 5.4 / 3.0° against 8.1 / 8.5 / 25.0 / 9.1° alone; position p95 468 / 586 / 660 / 341 mm
/// against 415 / 682 / 1556 / 588 mm — issue 12's bound (150 mm, 3°) is NOT reached, see
/// docs/BENCHMARKS.md. What is asserted is what holds: it matches on every run, thinks itself lost on at
/// most one, and keeps the heading closer than odometry alone does on the seeds' mean.
#[test]
fn scan_matching_keeps_the_heading_closer_than_odometry_alone() {
    let (mut alone_deg, mut matched_deg, mut lost) = (0.0, 0.0, 0);
    for seed in 1..=4 {
        let (alone, matched, status) = against_odometry_alone("scan-match", seed);
        let scan = status.scan.expect("scan matcher status");
        assert!(scan.matches >= 50, "seed {seed}: {scan:?}");
        lost += usize::from(scan.lost);
        alone_deg += alone.p95_deg;
        matched_deg += matched.p95_deg;
    }
    assert!(lost <= 1, "lost on {lost} of 4 runs");
    assert!(matched_deg < 0.8 * alone_deg, "heading p95 summed over 4 seeds {matched_deg:.1}° with scan-match vs {alone_deg:.1}° alone");
}

/// `tracker.unread_turn` reports the heading with the half degree the angle packet has not yet carried,
/// but the controller must go on steering by the integrated heading: steering by an estimate that jumps
/// a degree whenever a turn reverses made every turn onto a heading hunt for ever (measured: 3.8 m driven
/// in 2 simulated hours). With it on, the robot explores as far as without.
#[test]
fn the_unread_turn_allowance_does_not_stop_the_robot_exploring() {
    let path_m = |unread: &str| {
        let mut o = RunOptions::new("spline-discovery", Pose { x_mm: 2000.0, y_mm: 2500.0, heading_deg: 0.0 });
        o.noise = true;
        o.seed = 1;
        o.max_sim_s = 300.0;
        o.settings = vec![("tracker.localisation".into(), "none".into()), ("tracker.unread_turn".into(), unread.into())];
        run_on_map(flat(), &o, &mut |_| {}).expect("the run starts").path_mm / 1000.0
    };
    let (off, on) = (path_m("false"), path_m("true"));
    eprintln!("driven in 5 minutes: {off:.1} m without the allowance, {on:.1} m with");
    assert!(off > 20.0 && on > 0.7 * off, "{on:.1} m with the allowance against {off:.1} m without");
}

/// The particle filter (`tracker.localisation = particles`) in the same flat, 20 min, seeds 1–4, against
/// odometry alone. Issue 12's bound (150 mm, 3°) is NOT asserted: it is not reached (see
/// docs/BENCHMARKS.md, "Monte Carlo localisation"). What is asserted is what the figures show holds: the
/// cloud is weighed and resampled, it never thinks itself lost, and the position p95 is below odometry
/// alone's on at least 3 of the 4 seeds and on their mean (one seed alone is rerouted by any change to the
/// exploration; see the scan matcher's test). Measured: position p95 453 / 400 / 452 / 272 mm against
/// 415 / 682 / 1556 / 588 mm alone, heading p95 5.6 / 4.1 / 4.6 / 3.1° against 8.1 / 8.5 / 25.0 / 9.1°.
/// Most of that position gain comes through the heading: with the cloud's position corrections zeroed
/// (its heading kept) this test still passes, so it guards the filter as a whole, not its position part.
#[test]
fn particles_keep_the_position_closer_than_odometry_alone() {
    let (mut alone_mm, mut pf_mm, mut better) = (0.0, 0.0, 0);
    for seed in 1..=4 {
        let (alone, pf, status) = against_odometry_alone("particles", seed);
        let cloud = status.scan.expect("the cloud's status");
        assert!(cloud.tries >= 500 && cloud.matches >= 10 && cloud.reference_hits >= 500 && !cloud.lost, "seed {seed}: {cloud:?}");
        assert!(cloud.sd_x_mm.is_finite() && cloud.sd_x_mm > 0.0, "{cloud:?}");
        better += usize::from(pf.p95_mm < alone.p95_mm);
        alone_mm += alone.p95_mm;
        pf_mm += pf.p95_mm;
    }
    assert!(better >= 3, "position p95 below odometry alone's on only {better} of 4 seeds");
    assert!(pf_mm < alone_mm, "position p95 summed over 4 seeds {pf_mm:.0} mm with particles vs {alone_mm:.0} mm alone");
}
