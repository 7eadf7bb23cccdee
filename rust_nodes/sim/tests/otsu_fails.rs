//! The paper's premise, measured: Otsu thresholding of the grey image cannot find the road
//! under snow. On the default held-out test set (300 images, seeds 10000..10075 x 4 frames,
//! harder weather) its road IoU must stay below 0.6, even with the polarity chosen per image
//! in Otsu's favour. On the same images the shipped road U-Net must keep its measured held-out
//! figures (docs/segmentation.md), so a worse model or a broken input contract fails here.
use snow_seg::metrics::Confusion;
use snow_seg::otsu::best_polarity_confusion;
use snow_sim::dataset::{frames_for_seeds, DatasetConfig, TEST_FRAMES_PER_SEED, TEST_SEEDS};

#[test]
fn otsu_road_iou_below_0_6_on_default_held_out_set() {
    let cfg = DatasetConfig { frames_per_seed: TEST_FRAMES_PER_SEED, weather: "test".into(), ..Default::default() };
    let seeds: Vec<u64> = TEST_SEEDS.collect();
    let frames = frames_for_seeds(&seeds, &cfg, &|| {}).unwrap();
    assert_eq!(frames.len(), 300);
    let mut total = Confusion::default();
    let mut road_px = 0u64;
    for f in &frames {
        total.add(&best_polarity_confusion(&f.rgb, &f.mask));
        road_px += f.mask.data.iter().filter(|&&m| m == 255).count() as u64;
    }
    let iou = total.iou();
    eprintln!("otsu road IoU {iou:.3} over {} images ({} road pixels)", frames.len(), road_px);
    assert!(road_px > 300 * 320 * 240 / 20, "the test set must show the road");
    assert!(iou < 0.6, "Otsu road IoU {iou:.3} >= 0.6: the simulator makes the task too easy");
    assert!(iou > 0.02, "IoU {iou} suspiciously low: masks or images broken?");

    let mut unet = snow_seg::unet::UNet::load(&snow_seg::unet::default_model(), 2).unwrap();
    unet.set_probability_threshold(snow_seg::unet::DEFAULT_MODEL_THRESHOLD);
    let mut u = Confusion::default();
    for f in &frames {
        u.add(&Confusion::of(&unet.segment(&f.rgb).unwrap(), &f.mask));
    }
    eprintln!("road U-Net: road IoU {:.3}, pixel accuracy {:.4} over the same images", u.iou(), u.accuracy());
    assert!(u.iou() >= UNET_MIN_IOU && u.accuracy() >= UNET_MIN_ACCURACY, "the shipped U-Net fell below its measured figures");
}

/// The shipped model's held-out figures (docs/segmentation.md), less a small margin.
const UNET_MIN_IOU: f64 = 0.815;
const UNET_MIN_ACCURACY: f64 = 0.97;
