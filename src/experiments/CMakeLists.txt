cmake_minimum_required(VERSION 3.0.2)
project(experiments)

find_package(catkin REQUIRED COMPONENTS rospy teleop_msgs)

catkin_python_setup()
catkin_package(CATKIN_DEPENDS rospy teleop_msgs)

# Every executable in nodes/ (the thesis's node names) is installed with a rewritten shebang.
file(GLOB EXPERIMENTS_NODES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} nodes/*.py)
if(EXPERIMENTS_NODES)
  catkin_install_python(PROGRAMS ${EXPERIMENTS_NODES}
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

install(DIRECTORY config
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Integration tests with simulated drivers; unit tests (test/unit) run under pytest.
  file(GLOB EXPERIMENTS_ROSTESTS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${EXPERIMENTS_ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
