//! The tick budget as a deterministic test: on the largest bundled floor plan (nav2_depot, 420 m²),
//! no single Core tick of an exploration task may do more planning work than the task's per-tick
//! budget (`planner::Work`, counted in cell expansions). Times are measured by `emss-bench --ticks`,
//! never asserted here; this fails when a change brings back a whole-map plan done in one tick.

use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;
use emss_sim::fixture::ClosedLoop;

const DEPOT_PNG: &[u8] = include_bytes!("../../../public/maps/nav2_depot.png");

/// Runs `task` on nav2_depot (noise on, seed 1) for `sim_s` simulated seconds; its figures at the end.
fn run_depot(task: &str, params: &[(&str, &str)], sim_s: f64) -> serde_json::Value {
    let map = PhysicalMap::from_png(DEPOT_PNG, 50.0).unwrap();
    let mut lp = ClosedLoop::at(Pose { x_mm: 14675.0, y_mm: 7475.0, heading_deg: 0.0 }).map(map).noise(true).seed(1).build().unwrap();
    lp.start_streaming();
    let params: Vec<(String, String)> = params.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let id = lp.core.add_task(task, &params, &[]).unwrap();
    lp.core.tasks_mut().start();
    lp.run_until(sim_s * 1000.0, |lp| lp.core.tasks().running().is_none());
    lp.core.tasks().figures(id).unwrap()
}

fn figure(f: &serde_json::Value, key: &str) -> u64 {
    f[key].as_u64().unwrap_or_else(|| panic!("no {key} in {f}"))
}

#[test]
fn spline_discovery_keeps_every_tick_within_its_planning_budget_on_the_depot() {
    // 600 s: past the first whole-map looks (the local window says explored), the largest plans —
    // those of the height map's cut level, which mode `map_then_sweep` starts with.
    let f = run_depot("spline-discovery", &[("mode", "map_then_sweep")], 600.0);
    let (most, budget) = (figure(&f, "max_tick_expansions"), figure(&f, "plan_budget"));
    assert!(most <= budget, "a tick did {most} expansions, budget {budget}: {f}");
    // The depot's re-plans are larger than one tick's budget: the slicing is what keeps them in it.
    assert!(figure(&f, "sliced_plans") > 0 && figure(&f, "plan_ticks") > figure(&f, "replans"), "{f}");
}

#[test]
fn the_coverage_sweep_keeps_every_tick_within_its_planning_budget_on_the_depot() {
    // The default mode: coverage runs, frontier trips and the bridges between them.
    let f = run_depot("spline-discovery", &[], 600.0);
    let (most, budget) = (figure(&f, "max_tick_expansions"), figure(&f, "plan_budget"));
    assert!(most <= budget, "a tick did {most} expansions, budget {budget}: {f}");
    assert!(figure(&f, "sweep_runs") > 10, "{f}");
}

#[test]
fn frontier_keeps_every_tick_within_its_planning_budget_on_the_depot() {
    let f = run_depot("frontier", &[], 600.0);
    let (most, budget) = (figure(&f, "max_tick_expansions"), figure(&f, "plan_budget"));
    assert!(most <= budget, "a tick did {most} expansions, budget {budget}: {f}");
    assert!(figure(&f, "plans") > 100, "{f}");
}
