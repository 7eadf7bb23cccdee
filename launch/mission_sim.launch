<launch>
  <!-- What scripts/mission.sh runs headless today: the simulator, static TF, the road U-Net
       (segmentation_node, with its overlay) and the Otsu baseline on the live camera, the EKF, the
       UGV tracker (tracker_node),
       and rosbag record of everything; ends when the scenario does.
       The stack's nodes are added here as their issues land (mission.launch, issue 8). -->
  <arg name="seed" default="1"/>
  <arg name="duration" default="60"/>
  <arg name="weather" default="clear"/>
  <arg name="bag" default="$(env HOME)/.ros/snow_mission.bag"/>
  <arg name="octomap" default="$(env HOME)/.ros/snow_mission.bt"/>
  <include file="$(find snow_nav)/launch/sim.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="weather" value="$(arg weather)"/>
    <arg name="rate" value="2.0"/>
    <arg name="exit_at_end" value="true"/>
    <arg name="record" value="true"/>
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <include file="$(find snow_nav)/launch/segmentation.launch">
    <arg name="overlay" value="true"/>
  </include>
  <include file="$(find snow_nav)/launch/otsu.launch"/>
  <include file="$(find snow_nav)/launch/ekf.launch"/>
  <include file="$(find snow_nav)/launch/tracker.launch"/>
  <include file="$(find snow_nav)/launch/mapper.launch">
    <arg name="save_path" value="$(arg octomap)"/>
  </include>
</launch>
