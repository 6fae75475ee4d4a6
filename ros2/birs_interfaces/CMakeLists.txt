# BIRS's own ROS 2 interfaces: the GoToRoom action `birs robot` serves (robot/ros2_goto.py).
# Built by scripts/build_interfaces.sh, as tf2_msgs and nav2_msgs are.
cmake_minimum_required(VERSION 3.21)
project(birs_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(action_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/birs_wheels.cmake)

rosidl_generate_interfaces(${PROJECT_NAME}
  "action/GoToRoom.action"
  DEPENDENCIES builtin_interfaces action_msgs
)
birs_use_local_python()

ament_package()
