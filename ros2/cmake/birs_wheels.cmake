# Building ROS 2 interface packages against the ROS 2 wheels of the package index (ros2/README.md).
#
# The wheels were built on a manylinux machine and their exported CMake targets name that
# machine's Python headers (/opt/python/cp311-cp311/include/python3.11 and its numpy): CMake
# refuses a target naming a directory that does not exist, and the generated C extension would
# not find Python.h. birs_use_local_python() replaces every missing directory of an imported
# target by this machine's Python and numpy headers. Against a system ROS 2, whose directories
# exist, it changes nothing. Call it after rosidl_generate_interfaces(), which imports the
# last of the targets.

find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)

function(birs_use_local_python)
  get_directory_property(targets IMPORTED_TARGETS)
  foreach(target ${targets})
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT dirs)
      continue()
    endif()
    set(kept "")
    set(missing FALSE)
    foreach(dir ${dirs})
      if(EXISTS "${dir}" OR dir MATCHES "^\\$<")
        list(APPEND kept "${dir}")
      else()
        set(missing TRUE)
      endif()
    endforeach()
    if(missing)
      list(APPEND kept ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
      list(REMOVE_DUPLICATES kept)
      set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
    endif()
  endforeach()
endfunction()
