<?xml version="1.0"?>
<package format="2">
  <name>snow_nav_msgs</name>
  <version>0.1.0</version>
  <description>Custom messages of snow_nav (simulator ground truth: drift events).</description>
  <maintainer email="dev@snow-nav.example.org">snow_nav developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
