# pilqr_ros: the ROS 1 node (Debian's roscpp and message packages), a thin
# adapter over pilqr::Planner. Included by the top-level CMakeLists.txt only
# when those packages are found; the binary lands at build/pilqr_ros.
add_executable(pilqr_ros pilqr_ros.cpp node_settings.cpp odometry_mapping.cpp)
target_link_libraries(pilqr_ros PRIVATE pilqr PkgConfig::PILQR_ROSCPP nlohmann_json::nlohmann_json)
target_include_directories(pilqr_ros PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(pilqr_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# ROS 1's generated message headers use std::allocator<void>::rebind, which
# C++20 removed: the node (not the library) is C++17.
set_target_properties(pilqr_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)

# The odometry table's unit test (ROS-free code, built with the node).
if(PILQR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(test_odometry_mapping ${PROJECT_SOURCE_DIR}/tests/ros/test_odometry_mapping.cpp odometry_mapping.cpp)
  target_link_libraries(test_odometry_mapping PRIVATE pilqr GTest::gtest GTest::gtest_main)
  target_include_directories(test_odometry_mapping PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(test_odometry_mapping DISCOVERY_TIMEOUT 60)
endif()
