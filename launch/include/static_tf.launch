<launch>
  <!-- Fixed transforms of REP-105 and the UAV's sensor mounts (Debian's tf2_ros).
       Values must match rust_nodes/common/src/frames.rs (a test checks it).
       args: x y z yaw pitch roll parent child -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_map_odom"
        args="0 0 0 0 0 0 map odom"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_camera_link"
        args="0.10 0 -0.08 0 1.5707963267948966 0 uav/base_link uav/camera_link"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_camera_optical"
        args="0 0 0 -1.5707963267948966 0 -1.5707963267948966 uav/camera_link uav/camera_optical"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_imu"
        args="0 0 0 0 0 0 uav/base_link uav/imu_link"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tf_uav_gps"
        args="0 0 0 0 0 0 uav/base_link uav/gps_link"/>
</launch>
