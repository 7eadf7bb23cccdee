<launch>
  <!-- The UGV's controller on a real ground vehicle that takes geometry_msgs/Twist on /cmd_vel:
       pure_pursuit_node follows the trajectory the UAV's stack plans (teb_node's
       /ugv/local_trajectory) on the tracked odometry (/ugv/odometry) and stops the vehicle within
       0.5 s when they go stale or /ugv/tracking says the track is lost. Its speeds and yaw rate
       are `pursuit.max_speed`, `desired_speed`, `reverse_speed` and `max_yaw_rate` in config
       (config/pure_pursuit.yaml; pass your vehicle's). README, "On your robots".
       One master (link_listen empty): both computers on the UAV's master, on a network you trust
       (ROS 1 has no authentication).
         roslaunch snow_nav ugv_hardware.launch cmd_vel:=/cmd_vel config:=$HOME/my_ugv.yaml
       Two computers (link_listen set): this computer's own master, link_bridge (role ugv)
       listening on the radio's address for the UAV's bridge (uav_hardware.launch link_connect:=),
       pure pursuit following what crosses the link (/link/...) and stopping when its heartbeat
       stops (README, "Two computers"; rust_nodes/link/README.md).
         roslaunch snow_nav ugv_hardware.launch link_listen:="[tcp/10.0.0.2:7447, udp/10.0.0.2:7447]" dictionary_file:=$HOME/.snow_nav/link_users -->
  <arg name="cmd_vel" default="/cmd_vel"/>
  <arg name="path" default="/ugv/local_trajectory"/>  <!-- one master: the trajectory followed -->
  <arg name="config" default="$(find snow_nav)/config/pure_pursuit.yaml"/>
  <arg name="link_listen" default=""/>           <!-- two computers: the radio's address on this one (tcp/, and udp/ for the fast lane), never 0.0.0.0 -->
  <arg name="dictionary_file" default=""/>       <!-- the UAV bridges accepted (user:password lines); "" = anyone -->
  <arg name="local_planner" default="teb"/>      <!-- two computers: teb follows /link/ugv/local_trajectory, global the global path -->
  <arg name="link_config" default="$(find snow_nav)/config/link_bridge.yaml"/>
  <include unless="$(eval link_listen.strip() not in ('', '[]'))" file="$(find snow_nav)/launch/pure_pursuit.launch">
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="path" value="$(arg path)"/>
    <arg name="config" value="$(arg config)"/>
  </include>
  <include if="$(eval link_listen.strip() not in ('', '[]'))" file="$(find snow_nav)/launch/ugv.launch">
    <arg name="listen" value="$(arg link_listen)"/>
    <arg name="dictionary_file" value="$(arg dictionary_file)"/>
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="bridge_config" value="$(arg link_config)"/>
  </include>
</launch>
