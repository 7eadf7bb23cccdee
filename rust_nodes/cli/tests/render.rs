//! The offline render: rviz under Xvfb with rviz/snow_nav.rviz against a fixture bag; the
//! screenshot's image panels (camera, depth) must show the bag's images, not blank panels.
use std::path::Path;
use std::process::Command;

#[test]
fn rviz_renders_a_bag_to_a_non_blank_png() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap();
    let out = std::env::temp_dir().join(format!("snow_nav_render_{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_snow_nav"))
        .args(["render", "--bag", "tests/fixtures/survey_14s.bag", "--at", "8", "--json", "--out"])
        .arg(&out)
        .current_dir(&root)
        .output()
        .expect("snow_nav runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    eprintln!("{r}");
    let s = &r["screenshots"][0];
    let png = Path::new(s["png"].as_str().unwrap());
    assert!(png.exists() && std::fs::metadata(png).unwrap().len() > 10_000);
    // rviz's chrome and "No Image" panels have a few dozen colours; the camera and depth
    // images of the bag, hundreds
    assert!(s["panel_colours"].as_u64().unwrap() > 300, "image panels blank: {s}");
    assert!(s["non_background"].as_f64().unwrap() > 0.1, "{s}");
    let _ = std::fs::remove_dir_all(&out);
}
