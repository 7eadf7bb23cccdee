<launch>
  <!-- The UGV's half of a two-host mission, on the vehicle's own computer and ROS master:
       link_bridge (role ugv: what the UAV sends arrives under /link/...) and pure_pursuit_node,
       which stops the vehicle when the link's heartbeat stops. The UAV's half is uav.launch;
       rust_nodes/link/README.md and the README ("Two computers") say how to start both.
         roslaunch snow_nav ugv.launch listen:="[tcp/10.0.0.2:7447]" dictionary_file:=$HOME/.snow_nav/link_users -->
  <arg name="listen"/>                        <!-- the radio's address on this computer, never 0.0.0.0 -->
  <arg name="dictionary_file" default=""/>    <!-- the UAV bridges accepted (user:password lines); "" = anyone -->
  <arg name="cmd_vel" default="/ugv/cmd_vel"/> <!-- /cmd_vel for most UGV drivers -->
  <arg name="local_planner" default="teb"/>
  <arg name="config" default="$(find snow_nav)/config/pure_pursuit.yaml"/>  <!-- your vehicle's speeds -->
  <arg name="bridge_config" default="$(find snow_nav)/config/link_bridge.yaml"/>
  <arg name="sim_listen" default="[]"/>       <!-- simulation only: the simulator's /clock and /ugv/cmd_vel wires -->
  <arg name="sim_connect" default="[]"/>
  <arg name="use_sim_time" default="false"/>  <!-- simulation: the simulator's /clock, over the wires -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <include file="$(find snow_nav)/launch/link_bridge.launch">
    <arg name="role" value="ugv"/>
    <arg name="listen" value="$(arg listen)"/>
    <arg name="dictionary_file" value="$(arg dictionary_file)"/>
    <arg name="config" value="$(arg bridge_config)"/>
    <arg name="sim_listen" value="$(arg sim_listen)"/>
    <arg name="sim_connect" value="$(arg sim_connect)"/>
    <arg name="controller_input" value="$(eval '/ugv/local_trajectory' if local_planner == 'teb' else '/ugv/global_path')"/>
  </include>
  <include file="$(find snow_nav)/launch/include/ugv_stack.launch">
    <arg name="local_planner" value="$(arg local_planner)"/>
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="config" value="$(arg config)"/>
  </include>
</launch>
