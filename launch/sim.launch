<launch>
  <!-- The snow_sim simulator alone, headless, on sim time (/clock).
       roslaunch snow_nav sim.launch seed:=3 weather:=heavy_snow rate:=2
       Rates: camera 10 Hz (rgb, depth, camera_info), IMU 100 Hz, GPS 5 Hz, /clock 100 Hz. -->
  <arg name="seed" default="1"/>
  <arg name="scenario" default="default"/>   <!-- default | static | gps_outage | track (UGV drives the road, UAV above it) | survey (UAV flies the road, drifts form early) -->
  <arg name="weather" default="clear"/>      <!-- clear overcast low_sun overexposed snowfall heavy_snow whiteout mixed -->
  <arg name="rate" default="1.0"/>           <!-- sim seconds per wall second; 0 = as fast as possible -->
  <arg name="duration" default="0"/>         <!-- s; 0 = the scenario's (120 s) -->
  <arg name="config" default=""/>            <!-- YAML overriding config/sim.yaml's fields -->
  <arg name="camera_width" default="320"/>
  <arg name="camera_height" default="240"/>
  <arg name="camera_rate" default="10"/>
  <arg name="exit_at_end" default="false"/>  <!-- end the launch when the duration is reached -->
  <arg name="rviz" default="false"/>         <!-- rviz with rviz/sim.rviz (needs a display) -->
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/.ros/snow_sim.bag"/>
  <arg name="record_exclude" default="/rosout(.*)"/>  <!-- regex of topics left out of the bag -->

  <param name="/use_sim_time" value="true"/>
  <node pkg="snow_nav" type="sim_node" name="snow_sim" output="screen" required="true">
    <param name="seed" value="$(arg seed)"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="weather" value="$(arg weather)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="config" value="$(arg config)"/>
    <param name="camera_width" value="$(arg camera_width)"/>
    <param name="camera_height" value="$(arg camera_height)"/>
    <param name="camera_rate" value="$(arg camera_rate)"/>
    <param name="exit_at_end" value="$(arg exit_at_end)"/>
  </node>
  <include file="$(find snow_nav)/launch/include/static_tf.launch"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find snow_nav)/rviz/sim.rviz"/>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record_sim"
        args="-O $(arg bag) -a -x '$(arg record_exclude)'"/>
</launch>
