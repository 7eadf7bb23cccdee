//! Every world of the short mission (config/sim_short_mission.yaml, the batch's seeds 1..=20)
//! can be done, and without a long detour: round the drift that forms on the road there is a
//! way about as long as the road itself (the scenario keeps detour_clearance_m round each drift
//! on the road clear of trees and rocks), for a disc 0.5 m wider than the UGV over snow
//! shallower than the costmap's lethal height.
use snow_sim::scenario::{ScenarioConfig, Sim};

fn short() -> ScenarioConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/sim_short_mission.yaml");
    snow_common::config::load_yaml(std::path::Path::new(path)).unwrap()
}

/// The shortest way to the goal (m, 4-connected cells) with the drifts at full height, and the
/// bound it must keep: the road's length times sqrt 2 (a 4-connected way along a curve is up
/// to that much longer) + 5 m for going round the drift.
fn way(seed: u64, cfg: &ScenarioConfig) -> (Option<f64>, f64) {
    let mut sim = Sim::new(seed, cfg.clone()).unwrap();
    sim.set_render(false);
    let s = &sim.ugv.state;
    let road = sim.world.roads[0].length() * (cfg.ugv_route.1 - cfg.ugv_route.0);
    // 0.45 m: config/mapper.yaml cost.lethal_height_m
    (sim.world.route_length([s.x, s.y], sim.goal.0, cfg.ugv.radius + 0.5, 0.45, 0.25), road * std::f64::consts::SQRT_2 + 5.0)
}

#[test]
fn the_short_missions_twenty_worlds_have_a_way_round_their_drift() {
    let cfg = short();
    let mut bad = Vec::new();
    for seed in 1..=20 {
        let (w, bound) = way(seed, &cfg);
        eprintln!("seed {seed}: way {w:?} m, bound {bound:.1} m");
        if !w.is_some_and(|w| w <= bound) {
            bad.push(seed);
        }
    }
    assert!(bad.is_empty(), "no way to the goal about as long as the road in worlds {bad:?}");
}

#[test]
fn without_the_clearance_seed_5_has_only_a_long_detour() {
    // in a batch this world had no path for the whole run (the planner's 2-8 s retries found
    // 62-93 m paths through the forest now and then, each blocked by the next map update)
    let cfg = ScenarioConfig { detour_clearance_m: 0.0, ..short() };
    let (w, bound) = way(5, &cfg);
    assert!(w.is_some_and(|w| w > bound + 20.0), "{w:?} vs {bound}");
}
