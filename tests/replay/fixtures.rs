//! The fixture bags: under 5 MB, readable by Debian's `rosbag info` and by the rosbag crate,
//! and regenerating them (`snow_nav fixtures`) gives the same messages, bit for bit.
use snow_nav_tests::{fixture, read_messages};
use snow_sim_node::{FixtureSpec, FIXTURES};
use std::process::Command;

#[test]
fn fixtures_regenerate_identically() {
    let dir = std::env::temp_dir().join(format!("snow_nav_fixture_check_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in FIXTURES {
        let committed = fixture(f.file);
        let size = std::fs::metadata(&committed).unwrap().len();
        assert!(size < 5_000_000, "{} is {size} bytes", f.file);
        let fresh = dir.join(f.file);
        f.write(&fresh).unwrap();
        let (n, diff) = FixtureSpec::first_difference(&committed, &fresh).unwrap();
        assert!(n > 0);
        assert_eq!(diff, None, "{}: run `snow_nav fixtures` if the change is intended", f.file);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fixtures_are_read_by_rosbag_info() {
    for f in FIXTURES {
        let out = Command::new("rosbag").args(["info", "--yaml", "--key=messages"]).arg(fixture(f.file)).output()
            .expect("rosbag not on PATH: source env.sh");
        assert!(out.status.success(), "{}: {}", f.file, String::from_utf8_lossy(&out.stderr));
        let n: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
        assert_eq!(n, read_messages(&fixture(f.file), None).unwrap().len());
    }
}

#[test]
fn truncated_bag_is_a_clear_error_not_a_panic() {
    let src = std::fs::read(fixture("imu_gps_40s.bag")).unwrap();
    let path = std::env::temp_dir().join(format!("snow_nav_truncated_{}.bag", std::process::id()));
    for cut in [10usize, 4000, src.len() / 2, src.len() - 10] {
        std::fs::write(&path, &src[..cut]).unwrap();
        let msg = match read_messages(&path, None) {
            Ok(m) => panic!("a bag cut at {cut} of {} bytes was read ({} messages)", src.len(), m.len()),
            Err(e) => format!("{e:#}"),
        };
        assert!(msg.contains("truncated") || msg.contains("not a rosbag") || msg.contains("corrupt"), "unclear error: {msg}");
    }
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_truncated_bag_does_not_play_as_if_it_were_whole() {
    let src = std::fs::read(fixture("imu_gps_40s.bag")).unwrap();
    let ros = snow_nav_tests::Ros::start().unwrap();
    let cut = ros.dir.join("cut.bag");
    std::fs::write(&cut, &src[..src.len() / 2]).unwrap();
    let e = ros.play(&cut, &["-r", "50"]).unwrap_err();
    assert!(format!("{e:#}").contains("truncated"), "{e:#}");
    let whole = ros.play(&fixture("imu_gps_40s.bag"), &["-r", "50"]).unwrap();
    assert_eq!(whole, read_messages(&fixture("imu_gps_40s.bag"), None).unwrap().len());
}

#[test]
fn fixtures_decode_in_python_rosbag_as_in_rust() {
    use snow_msgs::msg::sensor_msgs::{Image, Imu};
    let bag = fixture("camera_10s.bag");
    let script = format!(
        "import rosbag\nb = rosbag.Bag('{}')\nimg = next(m for _, m, _ in b.read_messages(topics=['/uav/camera/rgb/image_raw']))\nimu = next(m for _, m, _ in b.read_messages(topics=['/uav/imu/data']))\nprint(img.width, img.height, img.encoding, img.header.frame_id, len(img.data), repr(imu.linear_acceleration.z))\n",
        bag.display()
    );
    let out = Command::new("/usr/bin/python3").args(["-c", &script]).output().expect("python3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let py = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let img: Vec<(u64, Image)> = snow_nav_tests::read_topic(&bag, "/uav/camera/rgb/image_raw").unwrap();
    let imu: Vec<(u64, Imu)> = snow_nav_tests::read_topic(&bag, "/uav/imu/data").unwrap();
    let i = &img[0].1;
    let rust = format!("{} {} {} {} {} {:?}", i.width, i.height, i.encoding, i.header.frame_id, i.data.len(), imu[0].1.linear_acceleration.z);
    assert_eq!(py, rust);
}
