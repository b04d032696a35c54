//! The Dock task and the mission through the real OI bytes against the emulated Create: success is the
//! emulator's contact state (its truth), never the task's own claim.

use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;
use emss_engine::tasks::TaskState;
use emss_sim::fixture::ClosedLoop;
use emss_sim::headless::{run_on_map, RunOptions};

/// On the test room's west wall, beams pointing east into the room.
const BASE: Pose = Pose { x_mm: 60.0, y_mm: 1500.0, heading_deg: 0.0 };

fn base_setting(b: Pose) -> (String, String) {
    ("home_base.pose".into(), format!("{},{},{}", b.x_mm, b.y_mm, b.heading_deg))
}

fn dock_from(start: Pose, noise: bool, seed: u64) -> emss_sim::headless::RunResult {
    let mut o = RunOptions::new("dock", start);
    o.dock = Some(BASE);
    o.noise = noise;
    o.seed = seed;
    o.max_sim_s = 400.0;
    o.settings.push(base_setting(BASE));
    run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).expect("run")
}

#[test]
fn docks_from_in_view_of_the_beams() {
    for (i, start) in [
        Pose { x_mm: 1500.0, y_mm: 1500.0, heading_deg: 180.0 },
        Pose { x_mm: 1200.0, y_mm: 2200.0, heading_deg: 90.0 },
        Pose { x_mm: 1300.0, y_mm: 800.0, heading_deg: -45.0 },
    ]
    .into_iter()
    .enumerate()
    {
        let r = dock_from(start, true, 3 + i as u64);
        let s = r.sustain.as_ref().expect("sustain figures");
        assert!(s.docked, "start {start:?}: not on the contacts: {} ({:?})", r.stop_reason, r.figures);
        assert_eq!(r.state, TaskState::Finished, "{start:?}");
        assert_eq!(r.overlap_steps, 0);
        let (d, a) = s.pose_error_after_dock[0];
        assert!(d <= 50.0 && a <= 5.0, "start {start:?}: pose error after the dock {d:.0} mm {a:.1}° {:?}", r.figures);
    }
}

#[test]
fn docks_from_behind_the_box_out_of_view() {
    // East of the box, facing away: the way back goes around it.
    let r = dock_from(Pose { x_mm: 3600.0, y_mm: 1000.0, heading_deg: 0.0 }, true, 7);
    assert!(r.sustain.as_ref().unwrap().docked, "{} {:?}", r.stop_reason, r.figures);
}

#[test]
fn docks_despite_a_drifted_belief_of_where_the_base_is() {
    // The robot believes the base 250 mm north and 6° turned from where it stands.
    let believed = Pose { x_mm: 60.0, y_mm: 1250.0, heading_deg: 6.0 };
    let mut o = RunOptions::new("dock", Pose { x_mm: 2000.0, y_mm: 2000.0, heading_deg: 0.0 });
    o.dock = Some(BASE);
    o.max_sim_s = 400.0;
    o.settings.push(base_setting(believed));
    let r = run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).unwrap();
    assert!(r.sustain.as_ref().unwrap().docked, "{} {:?}", r.stop_reason, r.figures);
    // On the contacts the tracked pose is re-anchored to the believed base's docked pose (the robot's
    // frame), not left where odometry had it (the truth, 250 mm away in that frame).
    let f = emss_engine::geometry::forward(believed.heading_deg) * 200.0;
    let (x, y) = (believed.x_mm + f.x, believed.y_mm + f.y);
    let t = r.final_tracked_pose;
    assert!((t.x_mm - x).hypot(t.y_mm - y) < 60.0, "tracked {t:?}, believed docked pose ({x:.0}, {y:.0})");
}

#[test]
fn docks_when_the_belief_of_where_the_base_is_is_out_by_more_than_a_metre() {
    // The robot believes the base 1.2 m north of where it stands (and turned 4°): from the believed
    // approach point it sees only the red buoy, at about 50° on the base's left, which says the
    // emitter cannot be where it believes. It moves its belief to agree with the beams and docks.
    let believed = Pose { x_mm: 60.0, y_mm: 300.0, heading_deg: 4.0 };
    for seed in [1, 2] {
        let mut o = RunOptions::new("dock", Pose { x_mm: 2000.0, y_mm: 700.0, heading_deg: 0.0 });
        o.dock = Some(BASE);
        o.noise = true;
        o.seed = seed;
        o.max_sim_s = 600.0;
        o.settings.push(base_setting(believed));
        let r = run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).unwrap();
        assert!(r.sustain.as_ref().unwrap().docked, "seed {seed}: {} {:?}", r.stop_reason, r.figures);
        assert_eq!(r.figures["attempts"].as_u64(), Some(1), "seed {seed}: docked at the first approach: {:?}", r.figures);
    }
}

#[test]
fn every_dock_measures_the_centre_line_and_re_anchors_within_5_degrees() {
    // From several starts and seeds, noise on: the heading the re-anchor gives comes from the measured
    // centre line (not the tracked heading clamped into the contacts' play), so it is within 5° of the
    // truth, and the robot arrives square enough to dock at the first approach.
    for (i, start) in [
        Pose { x_mm: 900.0, y_mm: 1500.0, heading_deg: 180.0 },
        Pose { x_mm: 2400.0, y_mm: 600.0, heading_deg: 90.0 },
        Pose { x_mm: 1800.0, y_mm: 2600.0, heading_deg: 30.0 },
        Pose { x_mm: 1100.0, y_mm: 1150.0, heading_deg: -120.0 },
        // Inside the force field on the line, facing the base: backs out of the field to measure.
        Pose { x_mm: 480.0, y_mm: 1500.0, heading_deg: 180.0 },
    ]
    .into_iter()
    .enumerate()
    {
        let r = dock_from(start, true, 11 + i as u64);
        let s = r.sustain.as_ref().expect("sustain figures");
        assert!(s.docked, "start {start:?}: {} {:?}", r.stop_reason, r.figures);
        assert_eq!(r.figures["line_measured"].as_bool(), Some(true), "start {start:?}: {:?}", r.figures);
        assert_eq!(r.figures["attempts"].as_u64(), Some(1), "start {start:?}: {:?}", r.figures);
        let (d, a) = s.pose_error_after_dock[0];
        assert!(d <= 50.0 && a <= 5.0, "start {start:?}: pose error after the dock {d:.0} mm {a:.1}°");
    }
}

#[test]
fn a_battery_that_runs_out_off_the_base_is_a_stranding() {
    // Bounce Discovery does not watch the battery: 20 mAh last about a minute.
    let mut o = RunOptions::new("discovery", Pose { x_mm: 1500.0, y_mm: 1500.0, heading_deg: 0.0 });
    o.dock = Some(BASE);
    o.battery_mah = Some(20.0);
    o.max_sim_s = 300.0;
    let r = run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).unwrap();
    let s = r.sustain.as_ref().unwrap();
    assert_eq!(s.strandings, 1, "{s:?}");
    assert_eq!(s.battery_min_percent, 0.0);
    assert!(!s.docked);
}

#[test]
fn a_base_that_is_not_there_fails_with_its_reason_robot_stopped() {
    let mut o = RunOptions::new("dock", Pose { x_mm: 2000.0, y_mm: 1500.0, heading_deg: 0.0 });
    o.dock = None; // no base on the floor, but the robot believes in one
    o.battery_mah = Some(3000.0);
    o.max_sim_s = 2400.0;
    o.settings.push(base_setting(BASE));
    let r = run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).unwrap();
    let TaskState::Failed(reason) = &r.state else { panic!("expected a failure, got {:?} ({})", r.state, r.stop_reason) };
    assert!(reason.contains("no Home Base beams"), "{reason}");
}

#[test]
fn re_anchoring_docks_that_fail_are_given_up_while_the_charge_lasts_then_the_mission_ends() {
    // No base on the floor, but the robot believes in one; a full battery, so only re-anchoring (every
    // 5 m driven) sends it looking. Every try fails: the first re-anchoring is given up whatever the
    // charge, further ones while the charge is at least mission.anchor_charge_below_percent (set to
    // 60 % here); the first to fail below that ends the mission, robot stopped, not stranded.
    let mut o = RunOptions::new("mission", Pose { x_mm: 1000.0, y_mm: 1500.0, heading_deg: 0.0 });
    o.dock = None;
    o.max_sim_s = 14_400.0;
    o.battery_mah = Some(3000.0); // full, and watched (strandings, the lowest charge)
    o.settings.push(base_setting(BASE));
    o.settings.push(("mission.anchor_every_m".into(), "5".into()));
    o.settings.push(("mission.anchor_charge_below_percent".into(), "60".into()));
    let r = run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).unwrap();
    let given_up = r.figures["anchors_given_up"].as_u64().unwrap();
    assert!(given_up >= 2, "more than the first re-anchoring given up: {}", r.figures);
    assert_eq!(r.figures["docks"].as_u64(), Some(0));
    let TaskState::Failed(reason) = &r.state else { panic!("expected a re-anchoring below 60 % to end it, got {:?} ({})", r.state, r.stop_reason) };
    assert!(reason.contains("docking failed 3 times"), "{reason}");
    let s = r.sustain.as_ref().unwrap();
    assert_eq!(s.strandings, 0);
    assert!(s.battery_min_percent < 60.0 && s.battery_min_percent > 10.0, "ended below 60 % with charge to spare: {s:?}");
    let phases: Vec<&str> = r.figures["phases"].as_array().unwrap().iter().map(|p| p["phase"].as_str().unwrap()).collect();
    assert!(phases.windows(2).filter(|w| *w == ["docking", "exploring"]).count() >= 2, "{phases:?}");
}

#[test]
fn a_mission_explores_goes_home_charges_and_resumes() {
    // A small battery: 400 mAh, 100 above the 10 % reserve, sends it home long before the room is explored.
    let mut o = RunOptions::new("mission", Pose { x_mm: 1000.0, y_mm: 1500.0, heading_deg: 0.0 });
    o.dock = Some(BASE);
    o.noise = true;
    o.battery_mah = Some(400.0);
    o.max_sim_s = 3.0 * 3600.0;
    o.params.push(("passes".into(), "2".into()));
    o.settings.push(base_setting(BASE));
    // Only the battery sends it home here: no re-anchoring trips.
    o.settings.push(("mission.anchor_every_m".into(), "0".into()));
    let r = run_on_map(PhysicalMap::test_room(), &o, &mut |_| {}).unwrap();
    let s = r.sustain.as_ref().unwrap();
    let phases: Vec<String> = r.figures["phases"].as_array().unwrap().iter().map(|p| p["phase"].as_str().unwrap().to_string()).collect();
    assert_eq!(s.strandings, 0);
    assert_eq!(s.falls, 0);
    assert!(s.docks >= 2, "docks {} phases {phases:?} {}", s.docks, r.stop_reason);
    assert!(s.charge_cycles >= 2, "{s:?}");
    assert!(r.figures["battery_docks"].as_u64().is_some_and(|n| n >= 1), "the battery sent it home: {}", r.figures);
    for want in ["exploring", "returning", "docking", "charging", "undocking"] {
        assert!(phases.iter().any(|p| p == want), "no {want} in {phases:?}");
    }
    // Each dock re-anchors the pose: what is left is the contacts' own play (40 mm across, 15° of
    // square). The tighter 50 mm / 5° of a clean approach is checked by `docks_from_in_view_of_the_beams`.
    for &(d, a) in &s.pose_error_after_dock {
        assert!(d <= 60.0 && a <= 15.0, "pose error after a dock {d:.0} mm {a:.1}°");
    }
    assert_eq!(r.overlap_steps, 0);
}

#[test]
fn the_robot_dropping_to_passive_on_the_base_is_no_emergency_stop_for_a_dock() {
    let mut lp = ClosedLoop::at(Pose { x_mm: 1200.0, y_mm: 1500.0, heading_deg: 180.0 })
        .dock(Some(BASE))
        .settings(serde_json::json!({ "home_base.pose": "60,1500,0" }))
        .build()
        .unwrap();
    lp.start_streaming();
    lp.core.add_task("dock", &[], &[]).unwrap();
    lp.core.tasks_mut().start();
    let docked = lp.run_until(200_000.0, |lp| lp.emu.state().docked);
    assert!(docked);
    lp.run_ms(1000.0, |_| {});
    let log: Vec<String> = lp.core.snapshot().log.iter().map(|e| e.message.clone()).collect();
    assert!(lp.core.controller().emergency_stop_reason().is_none(), "{:?} {log:#?}", lp.core.controller().emergency_stop_reason());
    let b = lp.core.battery().expect("battery packets");
    assert!(b.on_home_base);
}



#[test]
fn an_undock_blocked_behind_goes_on_exploring_instead_of_backing_until_the_battery_is_flat() {
    // A post 150 mm behind the robot as it sits on the contacts (centre 260 mm east of the emitter,
    // facing it): backing off the 450 mm hits it with the rear, which has no bumper, and the wheels
    // stop without a word.
    let map = emss_emulator::physical::test_room_with_boxes(&[(575.0, 1380.0, 700.0, 1620.0)]).unwrap();
    // On the contacts with more than the resume level: it undocks at once.
    let mut o = RunOptions::new("mission", Pose { x_mm: 260.0, y_mm: 1500.0, heading_deg: 180.0 });
    o.dock = Some(BASE);
    o.battery_mah = Some(2700.0);
    o.max_sim_s = 300.0;
    o.settings.push(base_setting(BASE));
    o.settings.push(("battery.resume_percent".into(), "80".into()));
    let r = run_on_map(map, &o, &mut |_| {}).unwrap();
    let phases: Vec<&str> = r.figures["phases"].as_array().unwrap().iter().map(|p| p["phase"].as_str().unwrap()).collect();
    let undock = phases.iter().position(|p| *p == "undocking").unwrap_or_else(|| panic!("no undocking in {phases:?}"));
    assert_eq!(phases.get(undock + 1), Some(&"exploring"), "the undock ends and the exploration goes on: {phases:?} ({})", r.stop_reason);
    let p = &r.figures["phases"][undock];
    let took_s = p["end_s"].as_f64().unwrap() - p["start_s"].as_f64().unwrap();
    assert!(took_s < 40.0, "the undock took {took_s:.0} s");
    assert_eq!(r.sustain.as_ref().unwrap().strandings, 0);
}

#[test]
fn a_robot_in_the_force_field_turned_from_the_line_backs_out_onto_it_and_measures_it() {
    // It came in at an angle: its receiver (140 mm ahead of its centre) on the centre line inside the
    // force field, the robot turned 35° from facing the base. Backing straight out at that angle left
    // the wedge at once (and the buoys' flicker at its edge ended each retreat in a frame, so every try
    // was gone in a fraction of a second); it backs out turning onto the line, then measures it.
    for (i, turned_deg) in [35.0, -35.0].into_iter().enumerate() {
        let heading_deg = 180.0 + turned_deg;
        let f = emss_engine::geometry::forward(heading_deg) * 140.0;
        let start = Pose { x_mm: 420.0 - f.x, y_mm: 1500.0 - f.y, heading_deg };
        let r = dock_from(start, true, 21 + i as u64);
        let s = r.sustain.as_ref().expect("sustain figures");
        assert!(s.docked, "turned {turned_deg}°: {} {:?}", r.stop_reason, r.figures);
        assert_eq!(r.figures["line_measured"].as_bool(), Some(true), "turned {turned_deg}°: {:?}", r.figures);
        let (d, a) = s.pose_error_after_dock[0];
        assert!(d <= 50.0 && a <= 5.0, "turned {turned_deg}°: pose error after the dock {d:.0} mm {a:.1}°");
    }
}
