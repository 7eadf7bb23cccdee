<launch>
  <!-- The perception and mapping part of the stack on a recorded bag: Debian's tf2_ros static
       transforms, ekf_node, segmentation_node, tracker_node and mapper_node (no exploration),
       fed by rosbag play (with the clock). The same nodes run against a real robot's topics with only
       remaps (the args below).
         roslaunch snow_nav replay.launch bag:=$PWD/tests/fixtures/survey_14s.bag
         roslaunch snow_nav replay.launch bag:=/data/flight.bag rate:=0.5 record:=/tmp/out.bag -->
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="start" default="0"/>                      <!-- s into the bag -->
  <arg name="rgb" default="/uav/camera/rgb/image_raw"/>
  <arg name="depth" default="/uav/camera/depth/image_raw"/>
  <arg name="camera_info" default="/uav/camera/rgb/camera_info"/>
  <arg name="octomap" default=""/>                     <!-- .bt written on shutdown -->
  <arg name="record" default=""/>                      <!-- a bag of the stack's outputs; "" = none -->
  <arg name="headless" default="true"/>
  <param name="/use_sim_time" value="true"/>
  <include file="$(find snow_nav)/launch/include/static_tf.launch"/>
  <include file="$(find snow_nav)/launch/ekf.launch"/>
  <include file="$(find snow_nav)/launch/segmentation.launch">
    <arg name="image" value="$(arg rgb)"/>
    <arg name="overlay" value="true"/>
  </include>
  <include file="$(find snow_nav)/launch/tracker.launch">
    <arg name="rgb" value="$(arg rgb)"/>
    <arg name="depth" value="$(arg depth)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
  </include>
  <include file="$(find snow_nav)/launch/mapper.launch">
    <arg name="depth" value="$(arg depth)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="save_path" value="$(arg octomap)"/>
    <arg name="explore" value="false"/>
  </include>
  <!-- the bag's own outputs of these nodes (if it has any) are left out, so they do not clash -->
  <node pkg="rosbag" type="play" name="play" required="true"
        args="--clock -r $(arg rate) -s $(arg start) -d 3 $(arg bag) --topics /uav/imu/data /uav/gps/fix $(arg rgb) $(arg depth) $(arg camera_info) /uav/camera/depth/camera_info /sim/uav/odometry /sim/ugv/odometry /sim/road_mask"/>
  <node if="$(eval record != '')" pkg="rosbag" type="record" name="record_replay"
        args="-O $(arg record) /uav/odometry/filtered /uav/road_mask /ugv/odometry /ugv/tracking /map/semantic_grid /map/costmap /map/updates /sim/uav/odometry /sim/ugv/odometry /sim/road_mask"/>
  <node unless="$(arg headless)" pkg="rviz" type="rviz" name="rviz" args="-d $(find snow_nav)/rviz/snow_nav.rviz"/>
</launch>
