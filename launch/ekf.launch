<launch>
  <!-- UAV localisation, wired as with robot_localization: navsat_transform_node turns
       /uav/gps/fix into /uav/odometry/gps (config/navsat.yaml: local ENU at the datum), and
       ekf_node (robot_localization's ekf_localization_node interface) fuses it with
       /uav/imu/data into /uav/odometry/filtered and TF odom -> uav/base_link (config/ekf.yaml,
       loaded into the node's namespace as robot_localization's parameters are). config:= and
       navsat_config:= take yours (docs/ekf.md). The IMU's messages are in uav/imu_link: its
       mounting comes from static_tf.launch. -->
  <arg name="config" default="$(find snow_nav)/config/ekf.yaml"/>
  <arg name="navsat_config" default="$(find snow_nav)/config/navsat.yaml"/>
  <node pkg="snow_nav" type="navsat_transform_node" name="navsat" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg navsat_config)"/>
    <remap from="imu/data" to="/uav/imu/data"/>
    <remap from="gps/fix" to="/uav/gps/fix"/>
    <remap from="odometry/filtered" to="/uav/odometry/filtered"/>
    <remap from="odometry/gps" to="/uav/odometry/gps"/>
    <remap from="gps/filtered" to="/uav/gps/filtered"/>
  </node>
  <node pkg="snow_nav" type="ekf_node" name="ekf" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="odometry/filtered" to="/uav/odometry/filtered"/>
    <remap from="accel/filtered" to="/uav/accel/filtered"/>
  </node>
</launch>
