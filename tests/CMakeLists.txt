find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per test file (tests/test_*.cpp), all sharing the
# test data folder and the scenario folder by absolute path.
file(GLOB PILQR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${PILQR_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE pilqr nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PILQR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    PILQR_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
    PILQR_CLI="$<TARGET_FILE:pilqr_cli>")
  add_dependencies(${name} pilqr_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
