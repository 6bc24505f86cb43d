cmake_minimum_required(VERSION 3.0.2)
project(teleop_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)

add_message_files(FILES
  HapticState.msg
  WorkspaceStatus.msg
  KukaState.msg
  MarkerPose.msg
  MarkerPoseArray.msg
  SampleDrops.msg
  CommandLog.msg
)

add_service_files(FILES
  Calibrate.srv
  SaveCloud.srv
)

generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)
