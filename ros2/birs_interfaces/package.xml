<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- BIRS's own interfaces (no release to copy: BIRS defines them), built by
     scripts/build_interfaces.sh into the virtual environment (ros2/README.md) -->
<package format="3">
  <name>birs_interfaces</name>
  <version>0.1.0</version>
  <description>The GoToRoom action of BIRS (Building Information Robotic System)</description>
  <maintainer email="birs@example.org">the BIRS contributors</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>action_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
