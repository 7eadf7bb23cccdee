//! The shipped UGV detector under ONNX Runtime, through the library: on held-out simulator
//! frames (seeds of the test set, never trained on) it finds the UGV where the labels say and
//! the robust pose lands near the truth; other image sizes are letterboxed; a file that is not a
//! model and a model of the wrong layout are clear errors. The full held-out figures (300
//! images) come from `snow_nav eval track`; the node is tested in tests/replay/replay_tracker.rs.
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2};
use snow_common::{PinholeCamera, RgbImage};
use snow_sim::dataset::{frames_for_seeds, DatasetConfig};
use snow_track::metrics::ApAccumulator;
use snow_track::pose::PoseConfig;
use snow_track::yolo::{default_model, iou};
use snow_track::{best_detection, observe, Detection, Detector};

#[test]
fn finds_the_ugv_on_held_out_frames_and_locates_it() {
    let mut det = Detector::load(&default_model(), 2).unwrap();
    assert_eq!((det.size, det.classes), (320, 1));
    det.nms.conf = 0.001;
    let cfg = DatasetConfig { weather: "test".into(), frames_per_seed: 4, ..Default::default() };
    let seeds: Vec<u64> = (10_000..10_020).collect();
    let frames = frames_for_seeds(&seeds, &cfg, &|| {}).unwrap();
    let cam = PinholeCamera::from_k(320, 240, &frames[0].meta.k).unwrap();
    let mut ap = ApAccumulator::default();
    let mut err = Vec::new();
    for f in &frames {
        let dets = det.detect(&f.rgb).unwrap();
        let truth: Vec<Detection> = f.meta.ugv_box.iter().filter(|b| b.visible >= 0.4).map(|b| Detection { x0: b.x0, y0: b.y0, x1: b.x1, y1: b.y1, score: 1.0, class: 0 }).collect();
        ap.add_image(&dets, &truth);
        let kept: Vec<Detection> = dets.into_iter().filter(|d| d.score >= 0.25).collect();
        if let (Some(b), Some(g), Some(u)) = (best_detection(&kept), truth.first(), f.meta.ugv) {
            if iou(&b, g) >= 0.5 {
                let [x, y, z] = f.meta.camera_position;
                let [qx, qy, qz, qw] = f.meta.camera_orientation;
                let m = Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz)));
                let o = observe(&b, &f.depth, Some(&f.rgb), &cam, &m, &PoseConfig::default()).unwrap();
                err.push((o.ground.position.xy() - Vector2::new(u[0], u[1])).norm());
            }
        }
    }
    let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
    eprintln!("80 held-out frames: {} UGVs, mAP@0.5 {:.3}, mAP@0.5:0.95 {:.3}; pose RMS {rms:.3} m over {}", ap.n_truth, ap.map50(), ap.map50_95(), err.len());
    // floors well under the measured figures (docs/tracking.md), so that a broken model, decode
    // or letterbox fails here
    assert!(ap.n_truth >= 20);
    assert!(ap.map50() >= 0.85, "mAP@0.5 {:.3}", ap.map50());
    assert!(ap.map50_95() >= 0.5, "mAP@0.5:0.95 {:.3}", ap.map50_95());
    assert!(err.len() >= ap.n_truth * 2 / 3 && rms <= 0.25, "pose RMS {rms:.3} m over {}", err.len());
}

#[test]
fn other_sizes_are_letterboxed_and_bad_images_are_errors() {
    let mut det = Detector::load(&default_model(), 1).unwrap();
    for (w, h) in [(640, 480), (160, 120), (100, 300), (2, 2)] {
        let img = RgbImage { width: w, height: h, data: vec![235; (w * h * 3) as usize] };
        let d = det.detect(&img).unwrap();
        assert!(d.iter().all(|d| d.x0 >= 0.0 && d.y0 >= 0.0 && d.x1 <= w as f64 && d.y1 <= h as f64));
    }
    let bad = RgbImage { width: 10, height: 10, data: vec![0; 7] };
    assert!(det.detect(&bad).is_err());
}

#[test]
fn not_a_detector_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("snow_track_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("junk.onnx");
    std::fs::write(&junk, b"this is not an ONNX model").unwrap();
    let e = Detector::load(&junk, 1).err().expect("junk must not load");
    assert!(e.contains("junk.onnx"), "the error names the file: {e}");
    // the road U-Net has the wrong output layout ([1, 1, H, W]) for a detector
    let unet = snow_onnx::repo_root().join("models/road_unet.onnx");
    let e = Detector::load(&unet, 1).err().expect("a segmentation model is not a detector");
    assert!(e.contains("expected YOLOv5") || e.contains("raw-grid"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
    // YOLOv5's older raw-grid layout (per-level [1, 3, H, W, 5 + nc]): refused, saying so. The
    // file is a 4x4 grid head in miniature (tests/data/make_raw_grid_head.py).
    let raw = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/raw_grid_head.onnx");
    let e = Detector::load(std::path::Path::new(raw), 1).err().expect("raw grids are not decoded");
    assert!(e.contains("raw-grid layout") && e.contains("export.py --include onnx"), "{e}");
}
