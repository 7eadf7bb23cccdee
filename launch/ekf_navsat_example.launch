<launch>
  <!-- GPS fused the standard way, as with robot_localization: navsat_transform_node turns
       each fix into odometry/gps in the EKF's world frame (UTM, or use_local_cartesian), and
       ekf_node fuses it as odom0 (x, y, z) beside an IMU (its orientation, rates and
       accelerations). The node elements name snow_nav's nodes; the parameters are
       robot_localization's (docs/ekf.md). -->
  <arg name="imu_topic" default="imu/data"/>
  <arg name="gps_topic" default="gps/fix"/>
  <arg name="base_link_frame" default="base_link"/>
  <arg name="magnetic_declination_radians" default="0"/>
  <node pkg="snow_nav" type="ekf_node" name="ekf_se" clear_params="true" output="screen">
    <param name="frequency" value="30"/>
    <param name="two_d_mode" value="false"/>
    <param name="odom_frame" value="odom"/>
    <param name="base_link_frame" value="$(arg base_link_frame)"/>
    <param name="world_frame" value="odom"/>
    <param name="odom0" value="odometry/gps"/>
    <rosparam param="odom0_config">[true,  true,  true,
                                    false, false, false,
                                    false, false, false,
                                    false, false, false,
                                    false, false, false]</rosparam>
    <param name="odom0_queue_size" value="10"/>
    <param name="imu0" value="$(arg imu_topic)"/>
    <rosparam param="imu0_config">[false, false, false,
                                   true,  true,  true,
                                   false, false, false,
                                   true,  true,  true,
                                   true,  true,  true]</rosparam>
    <param name="imu0_queue_size" value="50"/>
    <param name="imu0_remove_gravitational_acceleration" value="true"/>
    <!-- the position is unknown at the start: the first fix sets it -->
    <param name="initialize_each_variable" value="true"/>
    <rosparam param="initial_estimate_covariance">[1, 1, 1, 0.1, 0.1, 0.3, 1, 1, 1, 0.1, 0.1, 0.1, 1, 1, 1]</rosparam>
  </node>
  <node pkg="snow_nav" type="navsat_transform_node" name="navsat_transform" clear_params="true" output="screen">
    <param name="frequency" value="30"/>
    <param name="magnetic_declination_radians" value="$(arg magnetic_declination_radians)"/>
    <param name="yaw_offset" value="0"/>
    <param name="zero_altitude" value="false"/>
    <param name="broadcast_cartesian_transform" value="true"/>
    <param name="publish_filtered_gps" value="true"/>
    <remap from="imu/data" to="$(arg imu_topic)"/>
    <remap from="gps/fix" to="$(arg gps_topic)"/>
  </node>
</launch>
