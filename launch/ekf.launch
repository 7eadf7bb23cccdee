<launch>
  <!-- UAV localisation: ekf_node (robot_localization's ekf_localization_node interface)
       fusing /uav/imu/data and /uav/gps/fix into /uav/odometry/filtered and TF
       odom -> uav/base_link. Parameters: config/ekf.yaml, loaded into the node's namespace as
       robot_localization's are; config:=your.yaml to use yours (docs/ekf.md). -->
  <arg name="config" default="$(find snow_nav)/config/ekf.yaml"/>
  <node pkg="snow_nav" type="ekf_node" name="ekf" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="odometry/filtered" to="/uav/odometry/filtered"/>
    <remap from="accel/filtered" to="/uav/accel/filtered"/>
  </node>
</launch>
