<?xml version="1.0"?>
<package format="3">
  <name>experiments</name>
  <version>0.1.0</version>
  <description>System level of the iiwa teleoperation platform, above kuka, omni and camera: the simulated operator, the task report, material removal, the hole scan and the experiment runner (thesis chapter 7).</description>
  <maintainer email="maintainers@example.org">iiwa teleoperation maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <depend>rospy</depend>
  <depend>teleop_msgs</depend>
  <depend>kuka</depend>
  <depend>omni</depend>
  <depend>camera</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>python3-numpy</depend>
  <depend>python3-yaml</depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
