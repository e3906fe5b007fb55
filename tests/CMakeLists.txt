# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per test file (tests/test_*.cpp), all sharing the
# test data folder and the scenario folder by absolute path.
# Only the tests that run the pilqr executable (test::runCli or PILQR_CLI in
# their source) build it first: the no-malloc build then compiles the library
# and its four tests alone. The TSan build (scripts/sanitizers.sh) runs none of
# the CLI tests and turns the dependency off altogether.
option(PILQR_TESTS_BUILD_CLI "Tests that run the pilqr executable build it first" ON)
# Extra compile options for the test binaries alone, after the build type's:
# scripts/sanitizers.sh compiles them at -O0 (the library stays at -O1), since
# their own code is assertions and set-up, and the instrumented build is the
# suite's longest stage.
set(PILQR_TEST_CXX_FLAGS "" CACHE STRING "Compile options for the test binaries only (a ;-list)")
file(GLOB PILQR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${PILQR_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${PILQR_TEST_CXX_FLAGS})
  target_link_libraries(${name} PRIVATE pilqr nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PILQR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    PILQR_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
    PILQR_CLI="$<TARGET_FILE:pilqr_cli>")
  file(READ ${source} text)
  if(PILQR_TESTS_BUILD_CLI AND text MATCHES "runCli|PILQR_CLI")
    add_dependencies(${name} pilqr_cli)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# The solution export's test reads the written XML back with the reader the library writes it with.
if(TARGET test_commonroad_solution)
  target_link_libraries(test_commonroad_solution PRIVATE pugixml::pugixml)
endif()
# scripts/ build a few tests of a build as one target, pilqr_test_group
# (cmake --build with several --target options builds them one at a time).
set(PILQR_TEST_GROUP "" CACHE STRING "Test targets that the target pilqr_test_group builds, in parallel")
if(PILQR_TEST_GROUP)
  add_custom_target(pilqr_test_group)
  add_dependencies(pilqr_test_group ${PILQR_TEST_GROUP})
endif()

# No include of the library points up a layer (the layer list and why: cmake/check_layers.cmake).
add_test(NAME IncludeLayers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)

# The licence line: scripts/add-spdx.sh adds it to every tracked source file. SpdxScript proves the script on a
# throwaway copy of the tree (the check passes afterwards, a second run changes nothing); SpdxLines checks the tree
# itself, and is registered once the tree carries the lines (-DPILQR_CHECK_SPDX=ON, the default).
option(PILQR_CHECK_SPDX "Register the ctest SpdxLines: every tracked source file carries its licence line" ON)
add_test(NAME SpdxScript COMMAND bash ${PROJECT_SOURCE_DIR}/tests/check_add_spdx.sh ${PROJECT_SOURCE_DIR})
if(PILQR_CHECK_SPDX)
  add_test(NAME SpdxLines COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_spdx.cmake)
endif()
