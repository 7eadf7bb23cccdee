//! config/sim.yaml documents the defaults: it must parse, and equal ScenarioConfig::default().
use snow_sim::scenario::ScenarioConfig;

#[test]
fn config_file_lists_the_defaults() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/sim.yaml");
    let file: ScenarioConfig = snow_common::config::load_yaml(std::path::Path::new(path)).unwrap();
    let a = serde_json::to_value(&file).unwrap();
    let b = serde_json::to_value(ScenarioConfig::default()).unwrap();
    assert_eq!(a, b, "config/sim.yaml is out of date: regenerate it with `snow_nav sim config`");
}

#[test]
fn a_partial_config_keeps_the_other_defaults() {
    let c: ScenarioConfig = snow_common::config::from_yaml_str("weather: heavy_snow\ncamera:\n  width: 160\n").unwrap();
    assert_eq!(c.weather, "heavy_snow");
    assert_eq!(c.camera.width, 160);
    assert_eq!(c.camera.height, 240);
    assert_eq!(c.imu.rate_hz, 100.0);
}
