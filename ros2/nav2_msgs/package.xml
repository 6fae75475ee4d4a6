<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Part of ROS 2 Jazzy's nav2_msgs 1.3.13 (ros-navigation/navigation2, branch jazzy): the two
     actions BIRS hands a route to Nav2 with, and MissedWaypoint, built by BIRS where no system
     ROS 2 or wheel provides nav2_msgs (ros2/README.md). A sourced Nav2 is used instead. -->
<package format="3">
  <name>nav2_msgs</name>
  <version>1.3.13</version>
  <description>The NavigateThroughPoses and FollowWaypoints actions of the Nav2 stack</description>
  <maintainer email="stevenmacenski@gmail.com">Steve Macenski</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>action_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
