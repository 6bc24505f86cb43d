<?xml version="1.0"?>
<package format="3">
  <name>teleop_tests</name>
  <version>0.1.0</version>
  <description>Integration tests (rostest) across the kuka, omni and camera packages, with
    simulated drivers. Linked into the source space as src/teleop_tests.</description>
  <maintainer email="maintainers@example.org">iiwa teleoperation maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>rostest</test_depend>
  <test_depend>teleop_msgs</test_depend>
  <test_depend>kuka</test_depend>
  <test_depend>omni</test_depend>
  <test_depend>experiments</test_depend>
  <test_depend>camera</test_depend>
</package>
