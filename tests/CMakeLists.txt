cmake_minimum_required(VERSION 3.0.2)
project(teleop_tests)

find_package(catkin REQUIRED)
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB TELEOP_ROSTESTS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *.test)
  foreach(t ${TELEOP_ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
