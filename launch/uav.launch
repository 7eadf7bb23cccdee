<launch>
  <!-- The UAV's half of a two-host mission in simulation, on its own ROS master: the simulator
       and the UAV stack of mission.launch, with link_bridge (role uav) in place of link_node.
       The UGV's half is ugv.launch on the other host. `snow_nav mission` with its two-hosts option runs both
       in network namespaces of their own, with the radio's faults between them. On a real drone
       use uav_hardware.launch and link_bridge.launch role:=uav instead (README, "Two computers").
         roslaunch snow_nav uav.launch connect:="[tcp/10.0.0.2:7447]" user:=uav password:=... sim_listen:="[tcp/10.0.0.1:7448]" -->
  <arg name="connect"/>                       <!-- the UGV bridge's endpoint -->
  <arg name="user" default=""/>
  <arg name="password" default=""/>
  <arg name="password_file" default=""/>      <!-- or a file holding it -->
  <arg name="sim_listen" default="[]"/>       <!-- the simulator's wires to the UGV host (/clock, /ugv/cmd_vel) -->
  <arg name="seed" default="1"/>
  <arg name="scenario" default="default"/>
  <arg name="weather" default="clear"/>
  <arg name="sim_config" default=""/>
  <arg name="rate" default="1.0"/>
  <arg name="headless" default="true"/>
  <include file="$(find snow_nav)/launch/mission.launch">
    <arg name="two_hosts" value="true"/>
    <arg name="link_connect" value="$(arg connect)"/>
    <arg name="link_user" value="$(arg user)"/>
    <arg name="link_password" value="$(arg password)"/>
    <arg name="link_password_file" value="$(arg password_file)"/>
    <arg name="sim_wires_listen" value="$(arg sim_listen)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="weather" value="$(arg weather)"/>
    <arg name="sim_config" value="$(arg sim_config)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="headless" value="$(arg headless)"/>
  </include>
</launch>
