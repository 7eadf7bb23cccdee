<?xml version="1.0"?>
<package format="2">
  <name>snow_nav</name>
  <version>0.1.0</version>
  <description>
    UAV-guided navigation of a sensor-less UGV through snow: simulator, perception, mapping,
    planning and control. Building this package also builds the Rust nodes (cargo, release)
    into its devel space.
  </description>
  <maintainer email="dev@snow-nav.example.org">snow_nav developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>snow_nav_msgs</depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <test_depend>rostest</test_depend>
</package>
