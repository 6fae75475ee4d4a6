# The part of nav2_msgs BIRS speaks, as ROS 2 Jazzy's Nav2 1.3.13 publishes it
# (ros-navigation/navigation2, branch jazzy): the NavigateThroughPoses and FollowWaypoints
# actions and the one message they use. Each definition is field for field the release's, so
# the type hashes match a Nav2 graph's. Built by scripts/build_interfaces.sh.
cmake_minimum_required(VERSION 3.21)
project(nav2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(action_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/birs_wheels.cmake)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/MissedWaypoint.msg"
  "action/NavigateThroughPoses.action"
  "action/FollowWaypoints.action"
  DEPENDENCIES builtin_interfaces geometry_msgs action_msgs
)
birs_use_local_python()

ament_package()
