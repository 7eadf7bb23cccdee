<launch>
  <!-- One robot's end of the UAV-UGV link: link_bridge on Zenoh (rust_nodes/link). role uav
       takes the link's channels from this master and sends them (control > map updates >
       telemetry, as Zenoh priorities); role ugv publishes what arrives under /link/... with the
       same names and types link_node gives them. Parameters: config/link_bridge.yaml. -->
  <arg name="role"/>                          <!-- uav or ugv -->
  <arg name="listen" default="[]"/>           <!-- Zenoh endpoints to listen on: the radio's address, never 0.0.0.0 -->
  <arg name="connect" default="[]"/>          <!-- the peer's endpoints, e.g. [tcp/10.0.0.2:7447] -->
  <arg name="user" default=""/>               <!-- user/password: the connecting side's -->
  <arg name="password" default=""/>
  <arg name="password_file" default=""/>      <!-- or a file holding it (not shown in roslaunch's output) -->
  <arg name="dictionary_file" default=""/>    <!-- the listening side's accepted users (user:password lines) -->
  <arg name="sim_listen" default="[]"/>       <!-- simulation only: the /clock and /ugv/cmd_vel wires -->
  <arg name="sim_connect" default="[]"/>
  <arg name="controller_input" default="/ugv/local_trajectory"/>  <!-- ugv: what pure pursuit follows; its latency is the control latency -->
  <arg name="config" default="$(find snow_nav)/config/link_bridge.yaml"/>
  <node pkg="snow_nav" type="link_bridge" name="link_bridge" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="role" value="$(arg role)"/>
    <rosparam param="zenoh/listen" subst_value="true">$(arg listen)</rosparam>
    <rosparam param="zenoh/connect" subst_value="true">$(arg connect)</rosparam>
    <param name="auth/user" value="$(arg user)"/>
    <param name="auth/password" value="$(arg password)"/>
    <param name="auth/password_file" value="$(arg password_file)"/>
    <param name="auth/dictionary_file" value="$(arg dictionary_file)"/>
    <param name="controller_input" value="$(arg controller_input)"/>
    <rosparam param="sim_wires/listen" subst_value="true">$(arg sim_listen)</rosparam>
    <rosparam param="sim_wires/connect" subst_value="true">$(arg sim_connect)</rosparam>
  </node>
</launch>
