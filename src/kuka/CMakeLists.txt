cmake_minimum_required(VERSION 3.0.2)
project(kuka)

find_package(catkin REQUIRED COMPONENTS rospy teleop_msgs)

catkin_python_setup()
# Local by default: devel/setup.bash sources this hook (loopback unless ROS_IP/ROS_HOSTNAME).
catkin_add_env_hooks(50.loopback SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)
catkin_package(CATKIN_DEPENDS rospy teleop_msgs)

# Every executable in nodes/ (the thesis's node names) is installed with a rewritten shebang.
file(GLOB KUKA_NODES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} nodes/*.py)
if(KUKA_NODES)
  catkin_install_python(PROGRAMS ${KUKA_NODES}
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

install(DIRECTORY launch config rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Integration tests with simulated drivers; unit tests (test/unit) run under pytest.
  file(GLOB KUKA_ROSTESTS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${KUKA_ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
