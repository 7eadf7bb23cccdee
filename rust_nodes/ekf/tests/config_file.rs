//! config/ekf.yaml documents the defaults: it must parse and equal EkfConfig::default().
use snow_ekf::EkfConfig;

#[test]
fn config_file_lists_the_defaults() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/ekf.yaml");
    let text = std::fs::read_to_string(path).unwrap();
    let file: EkfConfig = serde_yaml::from_str(&text).unwrap();
    assert_eq!(file, EkfConfig::default(), "config/ekf.yaml is out of date: regenerate with `snow_nav config ekf`");
}
