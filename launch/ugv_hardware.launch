<launch>
  <!-- The UGV's controller on a real ground vehicle that takes geometry_msgs/Twist on /cmd_vel:
       pure_pursuit_node follows the trajectory the UAV's stack plans (teb_node's
       /ugv/local_trajectory) on the tracked odometry (/ugv/odometry) and stops the vehicle within
       0.5 s when they go stale or /ugv/tracking says the track is lost. Its speeds and yaw rate
       are `pursuit.max_speed`, `desired_speed`, `reverse_speed` and `max_yaw_rate` in config
       (config/pure_pursuit.yaml; pass your vehicle's). Until the robots have their own link
       (the two-host design in docs/), the two computers share one ROS master on a network you
       trust: ROS 1 has no authentication. README, "On your robots".
         roslaunch snow_nav ugv_hardware.launch cmd_vel:=/cmd_vel config:=$HOME/my_ugv.yaml -->
  <arg name="cmd_vel" default="/cmd_vel"/>
  <arg name="path" default="/ugv/local_trajectory"/>
  <arg name="config" default="$(find snow_nav)/config/pure_pursuit.yaml"/>
  <include file="$(find snow_nav)/launch/pure_pursuit.launch">
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="path" value="$(arg path)"/>
    <arg name="config" value="$(arg config)"/>
  </include>
</launch>
