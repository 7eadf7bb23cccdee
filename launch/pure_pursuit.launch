<launch>
  <!-- The UGV's controller: pure_pursuit_node follows `path` (default /ugv/global_path) on
       /ugv/odometry with regulated pure pursuit and publishes /ugv/cmd_vel (cmd_vel:=) at 10 Hz; zero within
       0.5 s when the odometry, the path or (need_link) the link go stale, or /ugv/tracking says
       the track is lost. Parameters: config/pure_pursuit.yaml. -->
  <arg name="config" default="$(find snow_nav)/config/pure_pursuit.yaml"/>
  <arg name="path" default="/ugv/global_path"/>
  <arg name="cmd_vel" default="/ugv/cmd_vel"/>  <!-- where the commands go: /cmd_vel for most UGV drivers -->
  <node pkg="snow_nav" type="pure_pursuit_node" name="pure_pursuit" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="path" to="$(arg path)"/>
    <remap from="/ugv/cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
