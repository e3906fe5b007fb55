# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.20)
project(pilqr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PILQR_BUILD_TESTS "Build the GoogleTest suite" ON)
set(PILQR_SANITIZE "" CACHE STRING "Sanitizers for every target: e.g. address,undefined or thread")
option(PILQR_FUZZ "Build the libFuzzer targets (clang; implies address,undefined)" OFF)
if(PILQR_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(PILQR_SANITIZE)
  add_compile_options(-fsanitize=${PILQR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PILQR_SANITIZE})
endif()
# The instruction set everything is compiled for. portable (the default):
# the x86-64 baseline; x86-64-v3: AVX2, FMA, BMI2 (x86 CPUs since about
# 2015), for binaries meant for machines like the one that builds them
# (Eigen's products run four doubles wide: the intersection's Monte Carlo
# mean about 9 % faster, measured when the level was added: docs/benchmarks.md's
# git history); auto: x86-64-v3 when the building machine runs it. FMA contraction stays off at v3, so the code
# paths that must agree bit for bit (tests/test_kernels.cpp,
# test_separable_tail.cpp) do. Eigen lays out its fixed-size types and
# allocates its matrices differently with AVX, so the level is part of the
# interface: users of a v3 library compile for v3 too (the exported target
# and pkg-config carry the flag).
set(PILQR_CPU_LEVEL portable CACHE STRING "Instruction set: portable, auto or x86-64-v3")
set_property(CACHE PILQR_CPU_LEVEL PROPERTY STRINGS portable auto x86-64-v3)
if(NOT PILQR_CPU_LEVEL MATCHES "^(auto|portable|x86-64-v3)$")
  message(FATAL_ERROR "PILQR_CPU_LEVEL must be portable, auto or x86-64-v3, not '${PILQR_CPU_LEVEL}'")
endif()
set(PILQR_CPU_FLAGS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(PILQR_CPU_LEVEL STREQUAL "auto")
    try_run(PILQR_HOST_V3_RUN PILQR_HOST_V3_COMPILE ${CMAKE_BINARY_DIR}/cpu_level
      ${CMAKE_CURRENT_SOURCE_DIR}/cmake/host_is_x86_64_v3.cpp COMPILE_DEFINITIONS -march=x86-64-v3)
    if(PILQR_HOST_V3_COMPILE AND PILQR_HOST_V3_RUN EQUAL 0)
      set(PILQR_CPU_FLAGS -march=x86-64-v3)
    endif()
  elseif(PILQR_CPU_LEVEL STREQUAL "x86-64-v3")
    set(PILQR_CPU_FLAGS -march=x86-64-v3)
  endif()
endif()
if(PILQR_CPU_FLAGS)
  add_compile_options(${PILQR_CPU_FLAGS} -ffp-contract=off)
  message(STATUS "pilqr: compiling for x86-64-v3 (PILQR_CPU_LEVEL=${PILQR_CPU_LEVEL})")
else()
  message(STATUS "pilqr: compiling for the portable baseline (PILQR_CPU_LEVEL=${PILQR_CPU_LEVEL})")
endif()
# Defines EIGEN_RUNTIME_NO_MALLOC so that the solver's hot loop asserts on any
# Eigen heap allocation; the no-allocation test also counts operator new.
option(PILQR_CHECK_NO_MALLOC "Assert that solve() performs no Eigen heap allocation" OFF)
# Static by default: one self-contained libpilqr.a, nothing to find at run time
# (the CLI, the Python module and downstream programs each carry their copy).
option(BUILD_SHARED_LIBS "Build libpilqr as a shared library" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml 1.11 REQUIRED)  # Debian's libpugixml-dev: the CommonRoad reader
find_package(CLI11 CONFIG QUIET)
find_package(Threads REQUIRED)

add_library(pilqr
  src/dynamics/dynamics_model.cpp
  src/dynamics/discrete_dynamics.cpp
  src/dynamics/heading_trig.cpp
  src/dynamics/registry.cpp
  src/shapes/polyline.cpp
  src/shapes/polygon.cpp
  src/shapes/oriented_box.cpp
  src/game/game.cpp
  src/game/agent_blocks.cpp
  src/game/constraint_set.cpp
  src/game/augmented_lagrangian.cpp
  src/game/constraint_report.cpp
  src/game/objective.cpp
  src/game/trajectory.cpp
  src/lq/lq_game.cpp
  src/lq/lq_game_separable.cpp
  src/mpc/closed_loop.cpp
  src/mpc/noisy_plant.cpp
  src/mpc/planner.cpp
  src/mpc/topology_consistency.cpp
  src/mpc/decomposed_replanner.cpp src/geometry/interaction_partition.cpp
  src/bench/monte_carlo.cpp
  src/bench/scaling.cpp
  src/bench/statistics.cpp
  src/bench/certified_time.cpp
  src/bench/equilibria_bench.cpp
  src/ilqr/ilqr.cpp
  src/ilqr/constrained_ilqr.cpp
  src/solver/iterate_recorder.cpp
  src/games/ilqgames.cpp
  src/games/nash_certificate.cpp
  src/games/nash_certifier.cpp
  src/games/feedback_certificate.cpp
  src/solve/solve_game.cpp
  src/sensitivity/parameter_path.cpp
  src/sensitivity/parameter_set.cpp
  src/sensitivity/trajectory_dynamics.cpp
  src/sensitivity/objective_derivatives.cpp
  src/sensitivity/cross_terms.cpp
  src/sensitivity/riccati_lq.cpp
  src/sensitivity/kkt_system.cpp
  src/sensitivity/equilibrium_solve.cpp
  src/sensitivity/equilibrium_sensitivity.cpp
  src/sensitivity/observations.cpp
  src/sensitivity/partly_nonnegative_least_squares.cpp
  src/sensitivity/inverse_kkt.cpp
  src/sensitivity/observation_guess.cpp
  src/sensitivity/game_fit.cpp
  src/sensitivity/online_estimator.cpp
  src/sensitivity/online_estimation_settings.cpp
  src/sensitivity/prior_width_flags.cpp
  src/decomposition/decomposed_solve.cpp
  src/decomposition/decomposition_option_table.cpp
  src/core/parallel_for.cpp
  src/games/local_certificate.cpp
  src/geometry/broad_phase.cpp
  src/geometry/coupling_culling.cpp
  src/geometry/culled_costs.cpp
  src/decomposition/decentralized.cpp
  src/decomposition/decentralized_neighbours.cpp
  src/equilibria/topology.cpp
  src/equilibria/position_guide.cpp
  src/equilibria/topology_seeds.cpp
  src/equilibria/guided_start.cpp
  src/equilibria/found_equilibrium.cpp
  src/equilibria/equilibrium_selection.cpp
  src/equilibria/equilibrium_certificate.cpp
  src/equilibria/enumerate_equilibria.cpp
  src/equilibria/topology_memory.cpp
  src/equilibria/obstacle_sides.cpp
  src/kernels/negative_curvature.cpp
  src/kernels/box_qp.cpp
  src/ilqr/block_diagonal_step.cpp
  src/ilqr/separable_step.cpp
  src/kernels/avx2_agent_step.cpp
  src/kernels/avx2_chain_propagation.cpp
  src/kernels/avx2_gram.cpp
  src/geometry/agent_partitioner.cpp
  src/solver/solver_status.cpp
  src/solver/deadline.cpp
  src/mpc/fallback_plan.cpp
  src/mpc/path_pursuit.cpp
  src/mpc/plant_report.cpp
  src/solver/solver_option_table.cpp
  src/io/scenario_loader.cpp
  src/io/scenario_constraints.cpp
  src/io/scenario_warnings.cpp
  src/io/yaml_fields.cpp
  src/io/term_fields.cpp
  src/io/scenario_map.cpp
  src/io/commonroad_import.cpp
  src/io/commonroad_edge_window.cpp
  src/io/commonroad_ego_start.cpp
  src/io/commonroad_lane_choice.cpp
  src/io/result_json.cpp
  src/io/equilibria_json.cpp
  src/io/run_json.cpp
  src/io/constraint_entries.cpp
  src/io/result_reader.cpp
  src/io/observations_reader.cpp
  src/io/fitted_scenario.cpp
  src/io/fit_report_json.cpp
  src/io/commonroad_xml.cpp
  src/io/commonroad_reader.cpp
  src/io/commonroad_scenario.cpp
  src/io/commonroad_planned_scene.cpp
  src/io/commonroad_evaluation.cpp
  src/io/commonroad_solution.cpp
  src/io/scene_origin_fields.cpp
  src/core/version.cpp
  src/core/closest_name.cpp
  src/core/term_arguments.cpp
  src/core/data_directory.cpp
  src/viewer/viewer_page.cpp
)
# Every cost term type is one file in src/costs/ (docs/extending.md): the
# folder is built whole, so a new term needs no line here.
file(GLOB PILQR_COST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/costs/*.cpp)
target_sources(pilqr PRIVATE ${PILQR_COST_SOURCES})
# Every constraint type is one file in src/constraints/ (docs/constraints.md,
# "Adding a constraint type"): the folder is built whole, so a new type needs
# no line here.
file(GLOB PILQR_CONSTRAINT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/constraints/*.cpp)
target_sources(pilqr PRIVATE ${PILQR_CONSTRAINT_SOURCES})
# The sanitizer, no-malloc and fuzz builds (scripts/) compile the library as
# unity batches (-DCMAKE_UNITY_BUILD=ON; the Release build/ does not): names in
# anonymous namespaces must then differ between the sources of one batch, so
# shared ones live in headers (kInf in types.hpp, detail::nowMs in solver_common.hpp).
# A clean build (scripts/build.sh: the README's commands, CI) compiles the
# library in unity batches too, which costs less than one source at a time;
# development builds leave it off, where a changed source recompiles alone.
option(PILQR_UNITY_LIBRARY "Compile the library in unity batches" OFF)
if(PILQR_UNITY_LIBRARY)
  set_target_properties(pilqr PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
endif()
set_source_files_properties(src/core/version.cpp PROPERTIES COMPILE_DEFINITIONS PILQR_VERSION="${PROJECT_VERSION}")
# The browser viewer's template (three.js inlined by npm + node; skipped, with
# a message, when npm or its registry is unreachable).
add_subdirectory(viewer)
target_include_directories(pilqr PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# Users of the installed package need C++20 for the headers; inside this build
# CMAKE_CXX_STANDARD sets it, and the ROS node alone stays C++17 (ros/).
target_compile_features(pilqr INTERFACE $<INSTALL_INTERFACE:cxx_std_20>)
# nlohmann_json is header-only and used by src/ alone: nothing of it is exported.
target_link_libraries(pilqr PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE yaml-cpp pugixml::pugixml $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_options(pilqr PRIVATE -Wall -Wextra -Wpedantic)
# A v3 library's users compile for v3 too, without contraction (see
# PILQR_CPU_LEVEL): installed, through pkg-config, or by add_subdirectory.
if(PILQR_CPU_FLAGS)
  target_compile_options(pilqr INTERFACE ${PILQR_CPU_FLAGS} -ffp-contract=off)
  set(PILQR_PC_CFLAGS " ${PILQR_CPU_FLAGS} -ffp-contract=off")
endif()
# glibc's vector math library (part of libc6 on x86-64): four unicycle
# headings' sines and cosines per call (src/dynamics/heading_trig.cpp).
find_library(PILQR_LIBMVEC mvec)
if(PILQR_LIBMVEC AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_definitions(pilqr PRIVATE PILQR_HAVE_LIBMVEC)
  target_link_libraries(pilqr PRIVATE mvec)
  set(PILQR_USES_LIBMVEC ON)
endif()
set_target_properties(pilqr PROPERTIES POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
if(PILQR_CHECK_NO_MALLOC)
  target_compile_definitions(pilqr PUBLIC EIGEN_RUNTIME_NO_MALLOC PILQR_CHECK_NO_MALLOC)
endif()

add_executable(pilqr_cli apps/pilqr/main.cpp apps/pilqr/mpc_command.cpp apps/pilqr/bench_command.cpp apps/pilqr/solve_command.cpp apps/pilqr/check_command.cpp
  apps/pilqr/verify_command.cpp apps/pilqr/figure.cpp apps/pilqr/interrupts.cpp apps/pilqr/solver_flags.cpp
  apps/pilqr/view_command.cpp)
target_sources(pilqr_cli PRIVATE apps/pilqr/result_gains.cpp apps/pilqr/output_paths.cpp apps/pilqr/evaluate_command.cpp
  apps/pilqr/fit_command.cpp
  apps/pilqr/import_command.cpp
  apps/pilqr/export_command.cpp
  apps/pilqr/selection_flag.cpp apps/pilqr/bench_equilibria.cpp)
set_target_properties(pilqr_cli PROPERTIES OUTPUT_NAME pilqr RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(pilqr_cli PRIVATE pilqr nlohmann_json::nlohmann_json)
if(TARGET CLI11::CLI11)
  target_link_libraries(pilqr_cli PRIVATE CLI11::CLI11)
endif()
target_compile_options(pilqr_cli PRIVATE -Wall -Wextra)
if(TARGET pilqr_viewer)
  add_dependencies(pilqr_cli pilqr_viewer)
endif()

if(PILQR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The ROS 1 node (ros/, build/pilqr_ros): only when Debian's roscpp and the
# nav_msgs / geometry_msgs / std_msgs headers are found; the core never needs them.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PILQR_ROSCPP QUIET IMPORTED_TARGET roscpp)
endif()
find_path(PILQR_ROS_MSGS_DIR nav_msgs/Odometry.h)
find_path(PILQR_ROS_GEOMETRY_MSGS_DIR geometry_msgs/Twist.h)
find_path(PILQR_ROS_STD_MSGS_DIR std_msgs/String.h)
if(PILQR_ROSCPP_FOUND AND PILQR_ROS_MSGS_DIR AND PILQR_ROS_GEOMETRY_MSGS_DIR AND PILQR_ROS_STD_MSGS_DIR)
  option(PILQR_BUILD_ROS "Build the ROS 1 node pilqr_ros" ON)
else()
  option(PILQR_BUILD_ROS "Build the ROS 1 node pilqr_ros" OFF)
endif()
if(PILQR_BUILD_ROS)
  if(NOT PILQR_ROSCPP_FOUND)
    message(FATAL_ERROR "PILQR_BUILD_ROS needs ROS 1 (Debian: libroscpp-dev libnav-msgs-dev libgeometry-msgs-dev libstd-msgs-dev)")
  endif()
  add_subdirectory(ros)
endif()

# The Python package (pybind11): build/python/pilqr, importable with
# PYTHONPATH=build/python. On by default when Debian's pybind11 is found.
find_package(Python3 COMPONENTS Interpreter Development QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(pybind11_FOUND)
  option(PILQR_BUILD_PYTHON "Build the Python package (pybind11) into build/python" ON)
else()
  option(PILQR_BUILD_PYTHON "Build the Python package (pybind11) into build/python" OFF)
endif()
if(PILQR_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "PILQR_BUILD_PYTHON needs pybind11 (Debian: pybind11-dev python3-dev)")
  endif()
  add_subdirectory(python)
  # `pilqr bench` draws its figures with this package (found next to the CLI at run time: apps/pilqr/figure.cpp).
  target_compile_definitions(pilqr_cli PRIVATE PILQR_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")
endif()

# The benchmark programs: built by default, left out of the sanitizer builds
# (scripts/sanitizers.sh), which run tests only. (Body not indented, so that
# one-line additions merge.)
option(PILQR_BUILD_BENCHMARKS "Build the benchmark programs (bench/)" ON)
if(PILQR_BUILD_BENCHMARKS)
add_executable(pilqr_warm_start_study bench/warm_start_study.cpp)
set_target_properties(pilqr_warm_start_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(pilqr_warm_start_study PRIVATE pilqr)
add_executable(pilqr_solve_instances bench/solve_instances.cpp)  # instructions per solve (scripts/bench-report.sh)
set_target_properties(pilqr_solve_instances PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(pilqr_solve_instances PRIVATE pilqr)
add_executable(pilqr_fit_study bench/fit_study.cpp)  # issue 29's synthetic fit targets (docs/inverse.md)
set_target_properties(pilqr_fit_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(pilqr_fit_study PRIVATE pilqr)
add_executable(pilqr_decentralized_bench bench/decentralized_bench.cpp)
set_target_properties(pilqr_decentralized_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(pilqr_decentralized_bench PRIVATE pilqr)

# Google Benchmark microbenchmarks (Debian's libbenchmark-dev).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(pilqr_micro_benchmarks bench/micro_benchmarks.cpp)
  set_target_properties(pilqr_micro_benchmarks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_link_libraries(pilqr_micro_benchmarks PRIVATE pilqr benchmark::benchmark)
  target_compile_definitions(pilqr_micro_benchmarks PRIVATE PILQR_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
endif()
endif()  # PILQR_BUILD_BENCHMARKS

if(PILQR_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# cmake --install (headers, library, CLI, CMake package, pkg-config) and cpack -G DEB.
include(cmake/install.cmake)
include(cmake/packaging.cmake)
