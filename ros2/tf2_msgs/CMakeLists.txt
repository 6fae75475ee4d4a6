# tf2_msgs as ROS 2 Jazzy publishes it (ros2/geometry2, branch jazzy): the same four interfaces,
# so the type hashes match the graph's. Built by scripts/build_interfaces.sh.
cmake_minimum_required(VERSION 3.21)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/birs_wheels.cmake)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  "srv/FrameGraph.srv"
  "action/LookupTransform.action"
  DEPENDENCIES builtin_interfaces geometry_msgs
)
birs_use_local_python()

ament_package()
