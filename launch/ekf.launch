<launch>
  <!-- UAV localisation, wired as with robot_localization: navsat_transform_node turns
       /uav/gps/fix into /uav/odometry/gps (config/navsat.yaml: local ENU at the datum), and
       ekf_node (robot_localization's ekf_localization_node interface) fuses it with
       /uav/imu/data into /uav/odometry/filtered and TF odom -> uav/base_link (config/ekf.yaml,
       loaded into the node's namespace as robot_localization's parameters are). config:= and
       navsat_config:= take yours (docs/ekf.md); imu:= and gps_fix:= the sensors' topics. The IMU's messages are in uav/imu_link: its
       mounting comes from static_tf.launch. -->
  <arg name="imu" default="/uav/imu/data"/>      <!-- the IMU (sensor_msgs/Imu): navsat's imu/data and ekf_node's imu0 -->
  <arg name="gps_fix" default="/uav/gps/fix"/>   <!-- the GPS (sensor_msgs/NavSatFix): navsat's gps/fix -->
  <arg name="config" default="$(find snow_nav)/config/ekf.yaml"/>
  <arg name="navsat_config" default="$(find snow_nav)/config/navsat.yaml"/>
  <arg name="datum" default=""/>  <!-- "[latitude, longitude, heading, altitude]": the odom frame's origin in place of navsat_config's; "" = its own -->
  <node pkg="snow_nav" type="navsat_transform_node" name="navsat" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg navsat_config)"/>
    <rosparam if="$(eval datum != '')" param="datum" subst_value="true">$(arg datum)</rosparam>
    <remap from="imu/data" to="$(arg imu)"/>
    <remap from="gps/fix" to="$(arg gps_fix)"/>
    <remap from="odometry/filtered" to="/uav/odometry/filtered"/>
    <remap from="odometry/gps" to="/uav/odometry/gps"/>
    <remap from="gps/filtered" to="/uav/gps/filtered"/>
  </node>
  <node pkg="snow_nav" type="ekf_node" name="ekf" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="imu0" value="$(arg imu)"/>
    <remap from="odometry/filtered" to="/uav/odometry/filtered"/>
    <remap from="accel/filtered" to="/uav/accel/filtered"/>
  </node>
</launch>
