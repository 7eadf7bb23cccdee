<launch>
  <!-- UAV localisation: ekf_node fusing /uav/imu/data and /uav/gps/fix into
       /uav/odometry/filtered and TF odom -> uav/base_link. Parameters: config/ekf.yaml. -->
  <arg name="config" default="$(find snow_nav)/config/ekf.yaml"/>
  <node pkg="snow_nav" type="ekf_node" name="ekf" output="screen">
    <param name="config" value="$(arg config)"/>
  </node>
</launch>
