# SPDX-License-Identifier: BSD-3-Clause
# pilqr_ros: the ROS 1 node (Debian's roscpp and message packages), a thin
# adapter over pilqr::Planner. Included by the top-level CMakeLists.txt only
# when those packages are found; the binary lands at build/pilqr_ros.
add_executable(pilqr_ros pilqr_ros.cpp planner_node.cpp master_watch.cpp node_settings.cpp odometry_mapping.cpp
               measured_states.cpp stop_signals.cpp)
target_link_libraries(pilqr_ros PRIVATE pilqr PkgConfig::PILQR_ROSCPP nlohmann_json::nlohmann_json)
target_include_directories(pilqr_ros PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(pilqr_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# ROS 1's generated message headers use std::allocator<void>::rebind, which
# C++20 removed: the node (not the library) is C++17.
set_target_properties(pilqr_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)

# roslaunch finds a node through its package (docs/ros.md, "roslaunch"):
# build/ros_package/pilqr holds the package manifest, the launch files and
# the node, all as links, for ROS_PACKAGE_PATH=build/ros_package.
set(PILQR_ROS_PACKAGE_DIR ${CMAKE_BINARY_DIR}/ros_package/pilqr)
add_custom_command(TARGET pilqr_ros POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PILQR_ROS_PACKAGE_DIR}
  COMMAND ${CMAKE_COMMAND} -E create_symlink ${CMAKE_CURRENT_SOURCE_DIR}/package.xml ${PILQR_ROS_PACKAGE_DIR}/package.xml
  COMMAND ${CMAKE_COMMAND} -E create_symlink ${CMAKE_CURRENT_SOURCE_DIR}/launch ${PILQR_ROS_PACKAGE_DIR}/launch
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:pilqr_ros> ${PILQR_ROS_PACKAGE_DIR}/pilqr_ros
  VERBATIM)

# The node's ROS-free parts, tested without a master.
if(PILQR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  foreach(name odometry_mapping measured_states command_gate stop_signals)
    add_executable(test_${name} ${PROJECT_SOURCE_DIR}/tests/ros/test_${name}.cpp)
    target_link_libraries(test_${name} PRIVATE pilqr GTest::gtest GTest::gtest_main)
    target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60)
  endforeach()
  target_sources(test_odometry_mapping PRIVATE odometry_mapping.cpp)
  target_sources(test_measured_states PRIVATE measured_states.cpp)
  target_sources(test_stop_signals PRIVATE stop_signals.cpp)
  # The settings need roscpp to link (the parameter server), not a master; C++17 as the node.
  add_executable(test_node_settings ${PROJECT_SOURCE_DIR}/tests/ros/test_node_settings.cpp node_settings.cpp)
  target_link_libraries(test_node_settings PRIVATE pilqr PkgConfig::PILQR_ROSCPP GTest::gtest GTest::gtest_main)
  target_include_directories(test_node_settings PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_node_settings PRIVATE PILQR_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  set_target_properties(test_node_settings PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  gtest_discover_tests(test_node_settings DISCOVERY_TIMEOUT 60)
endif()
