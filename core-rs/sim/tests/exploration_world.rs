//! The exploration tasks in an ideal kinematic world on the test room (`emss_sim::world`), scored
//! against the ground truth (`emss_sim::metrics`): the task only ever sees its TaskContext.

use emss_emulator::physical::PhysicalMap;
use emss_engine::config::Config;
use emss_engine::discovery::bounce::DiscoveryTask;
use emss_engine::discovery::frontier_task::{FrontierTask, FrontierTaskSettings};
use emss_engine::discovery::height_map::Discovered;
use emss_engine::discovery::spline_discovery::{SplineDiscoverySettings, SplineDiscoveryTask};
use emss_engine::geometry::Pose;
use emss_engine::maps::exploration::ExplorationMap;
use emss_engine::sensing::{Senses, TaskContext};
use emss_engine::tasks::{Task, TaskError, TaskStep};
use emss_sim::metrics::{exploration_figures, ExplorationFigures};
use emss_sim::world;

#[test]
fn explores_the_test_room_without_overlapping_a_wall() {
    // Measured (map, then sweep): swept 0.87, mapped 0.93, walls 1.00, done in 413 s (mapped at 249 s).
    let f = run_room(SplineDiscoverySettings::default(), "map");
    assert!(f.mapped_coverage > 0.85 && f.swept_coverage > 0.5 && f.wall_recall > 0.9, "{f:?}");
}

#[test]
fn sweeps_the_test_room_when_only_swept_cells_count() {
    let mut s = SplineDiscoverySettings::default();
    s.plan.discovered = Discovered::OpenOnly;
    // Measured: swept 0.78, mapped 0.93 in 200 s; on the bundled turtlebot3_world and aws_small_house
    // plans 0.77 both. 0.7 leaves room for noise while still failing a strategy that only maps.
    let f = run_room(s, "sweep");
    assert!(f.swept_coverage > 0.7, "{f:?}");
}

#[test]
fn map_then_sweep_sweeps_more_than_mapping_alone() {
    let mut map_only = SplineDiscoverySettings::default();
    map_only.then_sweep = false;
    let (mapped, mapped_task) = run_room_task(map_only, "map only");
    let (both, both_task) = run_room_task(SplineDiscoverySettings::default(), "map then sweep");
    let figs = both_task.figures();
    assert_eq!(figs["phase"], "sweep", "{figs}");
    assert!(figs["mapped_at_s"].as_f64().is_some_and(|s| s > 0.0), "{figs}");
    assert_eq!(mapped_task.figures()["phase"], "map");
    assert!(both.swept_coverage > mapped.swept_coverage + 0.05, "{both:?} vs {mapped:?}");
    assert!(both.mapped_coverage >= mapped.mapped_coverage - 0.02, "{both:?} vs {mapped:?}");
}


fn run_room(s: SplineDiscoverySettings, label: &str) -> ExplorationFigures {
    run_room_task(s, label).0
}

fn run_room_task(s: SplineDiscoverySettings, label: &str) -> (ExplorationFigures, SplineDiscoveryTask) {
    let room = PhysicalMap::test_room();
    let cfg = Config::new();
    let start = Pose { x_mm: 1000.0, y_mm: 1500.0, heading_deg: 0.0 };
    let mut task = SplineDiscoveryTask::new(s).unwrap();
    let out = world::run(&mut task, &room, start, 1800.0, &cfg);
    let f = exploration_figures(&room, start, Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 }, task.map(), &out.trail, 165.0, 50.0);
    eprintln!("spline discovery {label}: finished={} sim_s={:.0} bumps={} overlaps={} {:?} {}", out.finished, out.sim_s, out.bumps, out.overlaps, f, task.figures());
    assert!(out.finished, "must terminate: {}", task.figures());
    assert_eq!(out.overlaps, 0, "the body never overlaps a wall");
    assert!(f.map_accuracy > 0.98, "{f:?}");
    (f, task)
}

// The three strategies on the same room, same start, same world: the figures the benchmark reports,
// at test scale. The bounce Discovery has no map of its own; a wrapper builds one from its senses
// exactly as the exploration tasks do, so mapped coverage is comparable.

struct Mapped<T: Task> {
    inner: T,
    senses: Senses,
}
impl<T: Task> Task for Mapped<T> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.senses.update(ctx).map_err(|e| TaskError::Failed(e.to_string()))?;
        self.inner.tick(ctx)
    }
    fn progress(&self) -> f64 {
        self.inner.progress()
    }
    fn handles_contacts(&self) -> bool {
        self.inner.handles_contacts()
    }
    fn figures(&self) -> serde_json::Value {
        self.inner.figures()
    }
}

fn score(room: &PhysicalMap, start: Pose, map: &ExplorationMap, trail: &[Pose]) -> ExplorationFigures {
    exploration_figures(room, start, Pose::default(), map, trail, 165.0, 50.0)
}

#[test]
fn spline_discovery_sweeps_more_than_bounce_in_the_same_time() {
    let room = PhysicalMap::test_room();
    let cfg = Config::new();
    let start = Pose { x_mm: 1000.0, y_mm: 1500.0, heading_deg: 0.0 };
    let mut sweep = SplineDiscoverySettings::default();
    sweep.plan.discovered = Discovered::OpenOnly;
    let mut sd = SplineDiscoveryTask::new(sweep).unwrap();
    let sd_out = world::run(&mut sd, &room, start, 1800.0, &cfg);
    let sd_f = score(&room, start, sd.map(), &sd_out.trail);

    let mut sdm = SplineDiscoveryTask::new(SplineDiscoverySettings::default()).unwrap();
    let sdm_out = world::run(&mut sdm, &room, start, 1800.0, &cfg);
    let sdm_f = score(&room, start, sdm.map(), &sdm_out.trail);

    let mut fr = FrontierTask::new(FrontierTaskSettings::default()).unwrap();
    let fr_out = world::run(&mut fr, &room, start, 1800.0, &cfg);
    let fr_f = score(&room, start, fr.map(), &fr_out.trail);

    // Bounce gets exactly the sweeping Spline Discovery's time.
    let mut b = Mapped { inner: DiscoveryTask::new(None), senses: Senses::new(100.0, 165.0).unwrap() };
    let b_out = world::run(&mut b, &room, start, sd_out.sim_s, &cfg);
    let b_f = score(&room, start, &b.senses.map, &b_out.trail);

    for (name, o, f) in [("spline-discovery (sweep)", &sd_out, &sd_f), ("spline-discovery (map)", &sdm_out, &sdm_f), ("frontier", &fr_out, &fr_f), ("bounce", &b_out, &b_f)] {
        eprintln!(
            "| {name} | swept {:.3} | mapped {:.3} | accuracy {:.3} | walls {:.3} | path {:.1} m | {:.0} s | bumps {} | finished {} |",
            f.swept_coverage, f.mapped_coverage, f.map_accuracy, f.wall_recall, f.true_path_mm / 1000.0, o.sim_s, o.bumps, o.finished
        );
    }
    assert!(sd_f.swept_coverage > b_f.swept_coverage, "sweep {sd_f:?} vs bounce {b_f:?}");
    assert!(sdm_f.mapped_coverage > 0.85 && fr_f.mapped_coverage > 0.85);
}


#[test]
fn explores_the_test_room_and_stops() {
    let room = PhysicalMap::test_room();
    let cfg = Config::new();
    let start = Pose { x_mm: 1000.0, y_mm: 1500.0, heading_deg: 0.0 };
    let mut task = FrontierTask::new(FrontierTaskSettings::default()).unwrap();
    let out = world::run(&mut task, &room, start, 1800.0, &cfg);
    let f = exploration_figures(&room, start, Pose::default(), task.map(), &out.trail, 165.0, 50.0);
    eprintln!("frontier: finished={} sim_s={:.0} bumps={} overlaps={} {:?} {}", out.finished, out.sim_s, out.bumps, out.overlaps, f, task.figures());
    assert!(out.finished, "{}", task.figures());
    assert_eq!(out.overlaps, 0);
    assert!(f.mapped_coverage > 0.8, "{f:?}");
}

