//! Rosbag replay through a Rust node under a private roscore: the camera fixture bag played
//! with --clock through otsu_node, its output recorded with rosbag record and checked against
//! the input and the bag's ground truth; bad input on the image topic must not stop the node.
use snow_msgs::convert::mono_from_msg;
use snow_msgs::msg::sensor_msgs::Image;
use snow_nav_tests::{fixture, read_topic, Ros, BAD_IMAGE_ENCODING, BAD_IMAGE_SIZE};
use snow_seg::metrics::Confusion;
use std::time::Duration;

#[test]
fn camera_bag_through_otsu_node() {
    let mut ros = Ros::start().unwrap();
    ros.set_param("/use_sim_time", "true").unwrap();
    let node = ros.node("otsu", "snow_nav", "otsu_node", &["image:=/uav/camera/rgb/image_raw", "__name:=otsu"]).unwrap();
    let out = ros.dir.join("out.bag");
    ros.record(&out, &["/road_mask_otsu"]).unwrap();
    ros.wait_for("/uav/camera/rgb/image_raw", false, Some("/otsu"), Duration::from_secs(30)).unwrap();
    ros.wait_for("/road_mask_otsu", true, None, Duration::from_secs(30)).unwrap();
    std::thread::sleep(Duration::from_secs(2)); // rosbag record subscribes after discovering the topic

    // bad input first: wrong encoding, and a data length that does not match the size
    for bad in [BAD_IMAGE_ENCODING, BAD_IMAGE_SIZE] {
        ros.publish_once("/uav/camera/rgb/image_raw", "sensor_msgs/Image", bad).unwrap();
    }
    assert!(ros.is_running(node), "otsu_node died on bad input: {}", ros.log_tail("otsu"));

    let bag = fixture("camera_10s.bag");
    ros.play(&bag, &[]).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    assert!(ros.is_running(node), "otsu_node exited: {}", ros.log_tail("otsu"));
    let rec = ros.record_pid();
    ros.stop(rec);
    let log = ros.log_tail("otsu");
    assert!(log.contains("unsupported encoding 'mono16'"), "no clear error for the bad encoding:\n{log}");
    assert!(log.contains("image size does not match"), "no clear error for the bad size:\n{log}");

    let inputs: Vec<(u64, Image)> = read_topic(&bag, "/uav/camera/rgb/image_raw").unwrap();
    let truth: Vec<(u64, Image)> = read_topic(&bag, "/sim/road_mask").unwrap();
    let masks: Vec<(u64, Image)> = read_topic(&out, "/road_mask_otsu").unwrap();
    assert_eq!(inputs.len(), 20);
    // every frame of a 2 Hz camera is segmented (Otsu takes well under a millisecond)
    assert_eq!(masks.len(), inputs.len(), "one mask per input frame");
    let mut conf = Confusion::default();
    for ((_, m), (_, i)) in masks.iter().zip(&inputs) {
        assert_eq!(m.header.stamp, i.header.stamp, "mask keeps the input's stamp");
        assert_eq!(m.header.frame_id, "uav/camera_optical");
        assert_eq!((m.width, m.height, m.encoding.as_str()), (i.width, i.height, "mono8"));
        let t = truth.iter().find(|(_, t)| t.header.stamp == i.header.stamp).expect("truth for the frame");
        conf.add(&Confusion::of(&mono_from_msg(m).unwrap(), &mono_from_msg(&t.1).unwrap()));
    }
    let iou = conf.iou();
    eprintln!("otsu_node on the replayed bag: road IoU {iou:.3}");
    assert!(iou < 0.6, "Otsu should fail on snow (IoU {iou:.3})");
}
