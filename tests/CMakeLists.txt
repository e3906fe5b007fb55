# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per test file (tests/test_*.cpp; or several files per
# binary, PILQR_TESTS_PER_BINARY below), all sharing the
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
# The instrumented builds (scripts/sanitizers.sh) spend most of their time
# generating the same Eigen, GoogleTest and pilqr template code once per test
# file: with PILQR_TESTS_PER_BINARY = N > 1, N test files make one binary,
# compiled as one unity source. Test files then share a translation unit, so a
# helper in one file's anonymous namespace must not repeat another's name (the
# same rule as the library's unity batches). A file that replaces the global
# operator new (allocation_counter.hpp) keeps a binary of its own.
set(PILQR_TESTS_PER_BINARY 1 CACHE STRING "Test files per test binary (> 1: compiled as one unity source)")
file(GLOB PILQR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(SORT PILQR_TEST_SOURCES)

# pilqr_add_test(NAME SOURCES...): one GoogleTest binary of SOURCES.
function(pilqr_add_test name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${PILQR_TEST_CXX_FLAGS})
  target_link_libraries(${name} PRIVATE pilqr nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PILQR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    PILQR_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
    PILQR_CLI="$<TARGET_FILE:pilqr_cli>")
  set(text "")
  foreach(source ${ARGN})
    file(READ ${source} source_text)
    string(APPEND text "${source_text}")
  endforeach()
  if(PILQR_TESTS_BUILD_CLI AND text MATCHES "runCli|PILQR_CLI")
    add_dependencies(${name} pilqr_cli)
  endif()
  # The solution export's test reads the written XML back with the reader the library writes it with.
  if(text MATCHES "pugixml")
    target_link_libraries(${name} PRIVATE pugixml::pugixml)
  endif()
  list(LENGTH ARGN count)
  if(count GREATER 1)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${count})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

set(grouped "")
foreach(source ${PILQR_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  file(READ ${source} text)
  if(PILQR_TESTS_PER_BINARY GREATER 1 AND NOT text MATCHES "allocation_counter")
    list(APPEND grouped ${source})
  else()
    pilqr_add_test(${name} ${source})
  endif()
endforeach()
# Consecutive files (sorted by name) make a binary test_group_1, test_group_2, ...
list(LENGTH grouped count)
set(index 0)
foreach(begin RANGE 0 ${count} ${PILQR_TESTS_PER_BINARY})
  if(begin LESS count)
    list(SUBLIST grouped ${begin} ${PILQR_TESTS_PER_BINARY} group)
    math(EXPR index "${index} + 1")
    pilqr_add_test(test_group_${index} ${group})
  endif()
endforeach()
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
