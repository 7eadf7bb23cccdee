<launch>
  <!-- The UAV's stack on a real drone: no simulator. The drivers' topics are the args, with
       MAVROS's and realsense2_camera's names as defaults (rs_camera.launch align_depth:=true:
       colour and depth aligned to it, 16UC1 mm); the sensors' mountings on the UAV are static
       transforms from args. What it starts is mission.launch's UAV side
       (launch/include/uav_stack.launch); the mission's setpoints for the drone (/uav/setpoint,
       odom) are relayed to MAVROS's setpoint_position/local, whose local frame must be odom
       (the datum below at the flight controller's local origin). README, "On your robots".
         roslaunch snow_nav uav_hardware.launch datum:="[46.55, 8.05, 0.0, 2400.0]"
       and the goal on /mission/goal (geometry_msgs/PoseStamped, odom). With link_connect the
       UGV has its own computer and master (ugv_hardware.launch link_listen:=...): link_bridge
       (role uav) sends it the link's channels over the radio (README, "Two computers"). -->
  <arg name="datum"/>  <!-- "[latitude deg, longitude deg, heading rad (0 = east), altitude m]": the odom frame's origin and x axis -->
  <arg name="imu" default="/mavros/imu/data"/>
  <arg name="gps_fix" default="/mavros/global_position/raw/fix"/>
  <arg name="rgb" default="/camera/color/image_raw"/>
  <arg name="depth" default="/camera/aligned_depth_to_color/image_raw"/>
  <arg name="camera_info" default="/camera/color/camera_info"/>
  <arg name="setpoint" default="/mavros/setpoint_position/local"/>  <!-- "" = none: /uav/setpoint only -->
  <!-- the IMU's frame (the frame_id of its messages; MAVROS: base_link) and its mounting on
       uav/base_link: x y z (m) yaw pitch roll (rad), as static_transform_publisher takes them -->
  <arg name="imu_frame" default="base_link"/>
  <arg name="imu_mount" default="0 0 0 0 0 0"/>
  <!-- the camera's body frame (realsense2_camera: camera_link, x forward, z up, its optical
       frames under it from the driver) and its mounting on uav/base_link; the default points it
       straight down, 10 cm ahead of and 8 cm below the body's centre -->
  <arg name="camera_frame" default="camera_link"/>
  <arg name="camera_mount" default="0.10 0 -0.08 0 1.5707963267948966 0"/>
  <!-- a driver that publishes no optical frame: the frame of its images, put under
       camera_frame with REP-103's optical rotation (z forward, x right, y down); "" = the
       driver's own TF -->
  <arg name="camera_optical_frame" default=""/>
  <arg name="ekf_config" default="$(find snow_nav)/config/ekf.yaml"/>
  <arg name="navsat_config" default="$(find snow_nav)/config/navsat.yaml"/>
  <arg name="model_threads" default="1"/>
  <arg name="mapper_config" default="$(find snow_nav)/config/mapper.yaml"/>
  <arg name="tracker_config" default="$(find snow_nav)/config/tracker.yaml"/>
  <arg name="octomap" default=""/>
  <!-- two computers: the UGV bridge's Zenoh endpoints ("[tcp/10.0.0.2:7447, udp/10.0.0.2:7447]"); "[]" = none, the
       UGV's controller on this master (one network you trust) -->
  <arg name="link_connect" default="[]"/>
  <arg name="link_user" default="uav"/>
  <arg name="link_password_file" default=""/>  <!-- a file holding the password (user:password lines on the UGV's side) -->
  <arg name="link_config" default="$(find snow_nav)/config/link_bridge.yaml"/>

  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_map_odom" args="0 0 0 0 0 0 map odom"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_imu" args="$(arg imu_mount) uav/base_link $(arg imu_frame)"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_camera" args="$(arg camera_mount) uav/base_link $(arg camera_frame)"/>
  <node if="$(eval camera_optical_frame != '')" pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_camera_optical"
        args="0 0 0 -1.5707963267948966 0 -1.5707963267948966 $(arg camera_frame) $(arg camera_optical_frame)"/>
  <include file="$(find snow_nav)/launch/include/uav_stack.launch">
    <arg name="imu" value="$(arg imu)"/>
    <arg name="gps_fix" value="$(arg gps_fix)"/>
    <arg name="rgb" value="$(arg rgb)"/>
    <arg name="depth" value="$(arg depth)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="ekf_config" value="$(arg ekf_config)"/>
    <arg name="navsat_config" value="$(arg navsat_config)"/>
    <arg name="datum" value="$(arg datum)"/>
    <arg name="model_threads" value="$(arg model_threads)"/>
    <arg name="mapper_config" value="$(arg mapper_config)"/>
    <arg name="tracker_config" value="$(arg tracker_config)"/>
    <arg name="octomap" value="$(arg octomap)"/>
    <arg name="exit_after_done" value="-1"/>
  </include>
  <node if="$(eval setpoint != '')" pkg="topic_tools" type="relay" name="setpoint_relay" args="/uav/setpoint $(arg setpoint)"/>
  <include if="$(eval link_connect.strip() not in ('', '[]'))" file="$(find snow_nav)/launch/link_bridge.launch">
    <arg name="role" value="uav"/>
    <arg name="connect" value="$(arg link_connect)"/>
    <arg name="user" value="$(arg link_user)"/>
    <arg name="password_file" value="$(arg link_password_file)"/>
    <arg name="config" value="$(arg link_config)"/>
  </include>
</launch>
