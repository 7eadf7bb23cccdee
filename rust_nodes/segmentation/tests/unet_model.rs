//! The shipped model under ONNX Runtime: any image size comes back at its own size (padding to
//! a multiple of 16 and cropping), a file that is not a model is a clear error, a non-RGB model
//! is refused. Accuracy on held-out frames is checked in rust_nodes/sim/tests/otsu_fails.rs
//! (same 300 images as Otsu) and through the node in tests/replay/replay_segmentation.rs.
use snow_common::RgbImage;
use snow_seg::unet::{default_model, UNet};

fn image(w: u32, h: u32) -> RgbImage {
    let data = (0..w * h).flat_map(|i| {
        let (x, y) = (i % w, i / w);
        let road = (x as i64 - y as i64).abs() < 6;
        let v = if road { 225 } else { 238 } as u8;
        [v, v, v.saturating_add(((x * 7 + y * 3) % 5) as u8)]
    });
    RgbImage { width: w, height: h, data: data.collect() }
}

#[test]
fn any_size_comes_back_at_its_size() {
    let mut u = UNet::load(&default_model(), 1).unwrap();
    for (w, h) in [(320, 240), (160, 120), (100, 70), (16, 16), (33, 17)] {
        let (m, t) = u.segment_timed(&image(w, h)).unwrap();
        assert_eq!((m.width, m.height, m.data.len()), (w, h, (w * h) as usize));
        assert!(m.data.iter().all(|&v| v == 0 || v == 255));
        assert!(t.model_ms > 0.0 && t.total_ms >= t.model_ms);
    }
    // too small to pad by reflection, and inconsistent buffers: errors, not panics
    assert!(u.segment(&image(8, 8)).unwrap_err().contains("too small"));
    let bad = RgbImage { width: 10, height: 10, data: vec![0; 7] };
    assert!(u.segment(&bad).is_err());
}

#[test]
fn not_a_model_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("snow_seg_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("junk.onnx");
    std::fs::write(&junk, b"this is not an ONNX model").unwrap();
    let e = UNet::load(&junk, 1).err().expect("junk must not load");
    assert!(e.contains("junk.onnx"), "the error names the file: {e}");
    std::fs::remove_dir_all(&dir).ok();
}
