<launch>
  <!-- The UAV side of the mission, on whatever publishes the sensors (the simulator:
       mission.launch; the drivers: uav_hardware.launch): navsat_transform_node + ekf_node,
       segmentation_node, mapper_node + explorer_node, tracker_node, planner_node, teb_node and
       mission_node. The sensors' topics are the args; the static transforms of the sensor
       mounts come from the including file. -->
  <arg name="imu" default="/uav/imu/data"/>
  <arg name="gps_fix" default="/uav/gps/fix"/>
  <arg name="rgb" default="/uav/camera/rgb/image_raw"/>
  <arg name="depth" default="/uav/camera/depth/image_raw"/>
  <arg name="camera_info" default="/uav/camera/rgb/camera_info"/>
  <arg name="ekf_config" default="$(find snow_nav)/config/ekf.yaml"/>
  <arg name="navsat_config" default="$(find snow_nav)/config/navsat.yaml"/>
  <arg name="datum" default=""/>
  <arg name="model_threads" default="1"/>
  <arg name="mapper_config" default="$(find snow_nav)/config/mapper.yaml"/>
  <arg name="tracker_config" default="$(find snow_nav)/config/tracker.yaml"/>
  <arg name="octomap" default=""/>
  <arg name="exit_after_done" default="3.0"/>

  <include file="$(find snow_nav)/launch/ekf.launch">
    <arg name="imu" value="$(arg imu)"/>
    <arg name="gps_fix" value="$(arg gps_fix)"/>
    <arg name="config" value="$(arg ekf_config)"/>
    <arg name="navsat_config" value="$(arg navsat_config)"/>
    <arg name="datum" value="$(arg datum)"/>
  </include>
  <include file="$(find snow_nav)/launch/segmentation.launch">
    <arg name="image" value="$(arg rgb)"/>
    <arg name="respawn" value="true"/>
    <arg name="threads" value="$(arg model_threads)"/>
  </include>
  <include file="$(find snow_nav)/launch/mapper.launch">
    <arg name="depth" value="$(arg depth)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="config" value="$(arg mapper_config)"/>
    <arg name="save_path" value="$(arg octomap)"/>
    <arg name="setpoint" value="/explore/setpoint"/>
  </include>
  <!-- the mission plans on a map made with the EKF's and the tracker's errors (0.2-0.3 m RMS
       each): the costmap's cost falls off over a wider band round obstacles than
       config/mapper.yaml's (1.8 m); the inscribed radius is config/mapper.yaml's 0.8 m (the
       simulated UGV collides within 0.8 m of its centre; the planner checks a circle there,
       and the two at +-0.45 m) -->
  <param name="mapper/mapper/cost/inflation_radius_m" value="2.0"/>
  <include file="$(find snow_nav)/launch/tracker.launch">
    <arg name="rgb" value="$(arg rgb)"/>
    <arg name="depth" value="$(arg depth)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="respawn" value="true"/>
    <arg name="threads" value="$(arg model_threads)"/>
    <arg name="config" value="$(arg tracker_config)"/>
  </include>
  <!-- the controller stops the UGV while it is not tracked: a lost track is restarted only near
       where it was lost (false detections on the terrain far away are not the UGV) -->
  <param name="tracker/track/reacquire_speed" value="0.3"/>
  <include file="$(find snow_nav)/launch/planner.launch"/>
  <include file="$(find snow_nav)/launch/teb.launch"/>
  <!-- the same berth for the TEB's band (config/teb.yaml's 0.7 m from lethal cells is less than
       the simulated UGV's 0.8 m body): the band is what pure pursuit follows -->
  <param name="teb/teb/min_obstacle_dist" value="0.9"/>
  <node pkg="snow_nav" type="mission_node" name="mission" output="screen" required="true">
    <rosparam command="load" file="$(find snow_nav)/config/mission.yaml"/>
    <param name="exit_after_done_s" value="$(arg exit_after_done)"/>
  </node>
</launch>
