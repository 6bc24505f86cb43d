<?xml version="1.0"?>
<package format="3">
  <name>teleop_msgs</name>
  <version>0.1.0</version>
  <description>Messages and services shared by the kuka, omni and camera packages of the
    iiwa haptic teleoperation workspace. Definitions only, no code.</description>
  <maintainer email="maintainers@example.org">iiwa teleoperation maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
