<launch>
  <!-- The whole mission in simulation: snow_sim, Debian's tf2_ros static transforms, and the
       stack. UAV side: ekf_node, segmentation_node, mapper_node + explorer_node, tracker_node,
       planner_node, teb_node, mission_node (the UAV's behaviour: explore towards the UGV's goal,
       return over the UGV, escort it), link_node (the radio: control > map updates > telemetry).
       UGV side: pure_pursuit_node, which hears only what the link delivers (/link/...), needs its
       heartbeat, and stops the UGV when the link, the track or its inputs go stale.
       No node of the stack reads /sim/ (ground truth is recorded for the report only).
         roslaunch snow_nav mission.launch seed:=3
         roslaunch snow_nav mission.launch seed:=3 headless:=false     (with rviz/snow_nav.rviz)
       `snow_nav mission` runs this under a private roscore and writes the report. -->
  <arg name="seed" default="1"/>
  <arg name="scenario" default="default"/>   <!-- default | static | gps_outage (sim.launch) -->
  <arg name="weather" default="clear"/>
  <arg name="duration" default="400"/>       <!-- s of sim time at most; the mission ends when done -->
  <arg name="rate" default="1.0"/>           <!-- sim seconds per wall second -->
  <arg name="camera_rate" default="5"/>      <!-- Hz: the simulator's camera (RGB, depth, camera_info); at 10 the stack keeps up but missions re-plan and rock more (docs/benchmarks.md) -->
  <arg name="model_threads" default="1"/>    <!-- ONNX Runtime threads of segmentation_node and tracker_node each: with one each the two run side by side on 2 cores (docs/benchmarks.md) -->
  <arg name="sim_config" default=""/>        <!-- YAML overriding the scenario (sim.launch's config) -->
  <arg name="headless" default="true"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/snow_mission.bag"/>
  <arg name="record_exclude" default="/rosout(.*)"/>  <!-- regex of topics left out of the bag -->
  <arg name="octomap" default=""/>           <!-- .bt written on shutdown; "" = none -->
  <arg name="mapper_config" default="$(find snow_nav)/config/mapper.yaml"/>
  <arg name="tracker_config" default="$(find snow_nav)/config/tracker.yaml"/>  <!-- tracker_node parameters (a changed one tried in a batch: arg tracker_config:=FILE) -->
  <arg name="link_config" default="$(find snow_nav)/config/link.yaml"/>
  <arg name="link_outages" default="[]"/>    <!-- [[start_s, duration_s], ...] in sim time -->
  <arg name="local_planner" default="teb"/>  <!-- teb: pure pursuit follows the TEB's trajectory; global: the global path -->
  <arg name="exit_after_done" default="3.0"/> <!-- s after the UGV reaches the goal; < 0 keep running -->
  <!-- two_hosts: this is the UAV's host; link_bridge (role uav) in place of link_node, and the
       UGV side runs on its own host (ugv.launch). uav.launch sets it. -->
  <arg name="two_hosts" default="false"/>
  <arg name="link_connect" default="[]"/>     <!-- two_hosts: the UGV bridge's endpoint (or the radio relay's) -->
  <arg name="link_user" default=""/>
  <arg name="link_password" default=""/>
  <arg name="link_password_file" default=""/>
  <arg name="sim_wires_listen" default="[]"/> <!-- two_hosts: where the UGV host's bridge takes /clock and gives /ugv/cmd_vel -->

  <include file="$(find snow_nav)/launch/sim.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="weather" value="$(arg weather)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="camera_rate" value="$(arg camera_rate)"/>
    <arg name="config" value="$(arg sim_config)"/>
    <arg name="exit_at_end" value="true"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="record_exclude" value="$(arg record_exclude)"/>
  </include>

  <!-- UAV side -->
  <include file="$(find snow_nav)/launch/include/uav_stack.launch">
    <arg name="model_threads" value="$(arg model_threads)"/>
    <arg name="mapper_config" value="$(arg mapper_config)"/>
    <arg name="tracker_config" value="$(arg tracker_config)"/>
    <arg name="octomap" value="$(arg octomap)"/>
    <arg name="exit_after_done" value="$(arg exit_after_done)"/>
  </include>
  <group unless="$(arg two_hosts)">
    <node pkg="snow_nav" type="link_node" name="link" output="screen">
      <rosparam command="load" file="$(arg link_config)"/>
      <rosparam param="link/outages" subst_value="true">$(arg link_outages)</rosparam>
    </node>

    <!-- UGV side: only what crossed the link -->
    <include file="$(find snow_nav)/launch/include/ugv_stack.launch">
      <arg name="local_planner" value="$(arg local_planner)"/>
    </include>
  </group>
  <include if="$(arg two_hosts)" file="$(find snow_nav)/launch/link_bridge.launch">
    <arg name="role" value="uav"/>
    <arg name="connect" value="$(arg link_connect)"/>
    <arg name="user" value="$(arg link_user)"/>
    <arg name="password" value="$(arg link_password)"/>
    <arg name="password_file" value="$(arg link_password_file)"/>
    <arg name="sim_listen" value="$(arg sim_wires_listen)"/>
  </include>

  <node unless="$(arg headless)" pkg="rviz" type="rviz" name="rviz" args="-d $(find snow_nav)/rviz/snow_nav.rviz"/>
</launch>
