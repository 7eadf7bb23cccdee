//! Rosbag replay through segmentation_node (the shipped road U-Net, ONNX Runtime) under a
//! private roscore, launched with launch/segmentation.launch as a user would: the camera fixture
//! bag played with --clock, the masks recorded with rosbag record and checked against the bag's
//! ground truth (/sim/road_mask, read by this test only); bad input must not stop the node.
use snow_msgs::convert::mono_from_msg;
use snow_msgs::msg::sensor_msgs::Image;
use snow_nav_tests::{fixture, read_topic, Ros, BAD_IMAGE_ENCODING, BAD_IMAGE_SIZE, BAD_IMAGE_ZERO_STAMP};
use snow_seg::metrics::Confusion;
use std::time::Duration;

/// Road IoU the shipped model must reach on the fixture bag (160x120 frames in falling snow,
/// half the training resolution); measured 0.866 with the shipped model and its threshold.
const MIN_IOU: f64 = 0.8;

#[test]
fn camera_bag_through_segmentation_node() {
    let mut ros = Ros::start().unwrap();
    ros.set_param("/use_sim_time", "true").unwrap();
    let node = ros.launch("segmentation", "snow_nav", "segmentation.launch", &["overlay:=true"]).unwrap();
    let out = ros.dir.join("out.bag");
    ros.record(&out, &["/uav/road_mask", "/uav/road_mask/overlay"]).unwrap();
    ros.wait_for("/uav/camera/rgb/image_raw", false, Some("/segmentation"), Duration::from_secs(60)).unwrap();
    ros.wait_for("/uav/road_mask", true, None, Duration::from_secs(30)).unwrap();
    std::thread::sleep(Duration::from_secs(2)); // rosbag record subscribes after discovering the topic

    // bad input first: a wrong encoding, a data length that does not match the size, a zero stamp
    for bad in [BAD_IMAGE_ENCODING, BAD_IMAGE_SIZE, BAD_IMAGE_ZERO_STAMP] {
        ros.publish_once("/uav/camera/rgb/image_raw", "sensor_msgs/Image", bad).unwrap();
    }
    std::thread::sleep(Duration::from_millis(500));
    assert!(ros.is_running(node), "segmentation_node died on bad input: {}", ros.log_tail("segmentation"));

    let bag = fixture("camera_10s.bag");
    ros.play(&bag, &[]).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    assert!(ros.is_running(node), "segmentation_node exited: {}", ros.log_tail("segmentation"));
    let rec = ros.record_pid();
    ros.stop(rec);
    let log = ros.log_tail("segmentation");
    assert!(log.contains("unsupported encoding 'mono16'"), "no clear error for the bad encoding:\n{log}");
    assert!(log.contains("image size does not match"), "no clear error for the bad size:\n{log}");
    assert!(log.contains("zero stamp"), "no clear error for the zero stamp:\n{log}");

    let inputs: Vec<(u64, Image)> = read_topic(&bag, "/uav/camera/rgb/image_raw").unwrap();
    let truth: Vec<(u64, Image)> = read_topic(&bag, "/sim/road_mask").unwrap();
    let masks: Vec<(u64, Image)> = read_topic(&out, "/uav/road_mask").unwrap();
    let overlays: Vec<(u64, Image)> = read_topic(&out, "/uav/road_mask/overlay").unwrap();
    assert_eq!(inputs.len(), 20);
    // 2 Hz camera, inference in tens of ms: every frame is segmented
    assert_eq!(masks.len(), inputs.len(), "one mask per input frame");
    assert_eq!(overlays.len(), masks.len(), "one overlay per mask");
    let mut conf = Confusion::default();
    for ((_, m), (_, i)) in masks.iter().zip(&inputs) {
        assert_eq!(m.header.stamp, i.header.stamp, "mask keeps the input's stamp");
        assert_eq!(m.header.frame_id, i.header.frame_id);
        assert_eq!((m.width, m.height, m.encoding.as_str()), (i.width, i.height, "mono8"));
        let t = truth.iter().find(|(_, t)| t.header.stamp == i.header.stamp).expect("truth for the frame");
        conf.add(&Confusion::of(&mono_from_msg(m).unwrap(), &mono_from_msg(&t.1).unwrap()));
    }
    let o = &overlays[0].1;
    assert_eq!((o.width, o.height, o.encoding.as_str()), (inputs[0].1.width, inputs[0].1.height, "rgb8"));
    let iou = conf.iou();
    eprintln!("segmentation_node on the replayed bag: road IoU {iou:.3}, pixel accuracy {:.4}", conf.accuracy());
    assert!(iou >= MIN_IOU, "road IoU {iou:.3} below {MIN_IOU}");
}
