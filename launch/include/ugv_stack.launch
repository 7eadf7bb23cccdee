<launch>
  <!-- The UGV side of the mission: pure_pursuit_node, which hears only what crossed the link
       (/link/...), needs its heartbeat, and stops the UGV within node/timeout_s (0.5 s) of the
       last one when the link, the track or its inputs go stale. Included by mission.launch (one
       host, link_node) and ugv.launch (the UGV's own host, link_bridge). -->
  <arg name="local_planner" default="teb"/>  <!-- teb: follow the TEB's trajectory; global: the global path -->
  <arg name="cmd_vel" default="/ugv/cmd_vel"/>
  <arg name="config" default="$(find snow_nav)/config/pure_pursuit.yaml"/>
  <node pkg="snow_nav" type="pure_pursuit_node" name="pure_pursuit" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="node/need_link" value="true"/>
    <remap if="$(eval local_planner == 'teb')" from="path" to="/link/ugv/local_trajectory"/>
    <remap unless="$(eval local_planner == 'teb')" from="path" to="/link/ugv/global_path"/>
    <remap from="/ugv/odometry" to="/link/ugv/odometry"/>
    <remap from="/ugv/tracking" to="/link/ugv/tracking"/>
    <remap from="/map/costmap" to="/link/map/costmap"/>
    <remap from="/map/updates" to="/link/map/updates"/>
    <remap from="/ugv/cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
