//! config/ekf.yaml documents the defaults: it must parse and equal EkfConfig::default().
use snow_ekf::EkfConfig;

#[test]
fn config_file_lists_the_defaults() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/ekf.yaml");
    snow_common::config::check_documents_defaults::<EkfConfig>(std::path::Path::new(path), "snow_nav config ekf").unwrap();
}
