cmake_minimum_required(VERSION 3.25)
project(nook VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: planning, ray casting and rendering are all hot loops.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(NOOK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NOOK_BUILD_BENCHMARKS "Build the benchmarks in bench/" OFF)
option(NOOK_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang; scripts/fuzz.sh)" OFF)

# -Wno-restrict: GCC 12 false positive in std::string concatenation (GCC bug 105329); clang
# (scripts/sanitize.sh, scripts/fuzz.sh) has no such warning.
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

include(cmake/NookHelpers.cmake)
include(cmake/NookDependencies.cmake)

# Where the real data of ../shared/data lives; tests that need it skip with a message when absent.
set(NOOK_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Real test data")
set(NOOK_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

add_subdirectory(core)
add_subdirectory(evaluation)
add_subdirectory(planner)
add_subdirectory(refinement)  # above planner and evaluation: gap filling measures plans with the evaluation
add_subdirectory(preflight)  # the independent preflight of plans (nook check)
add_subdirectory(renderer)
add_subdirectory(ortho)
add_subdirectory(apps)

# Unity builds (scripts/sanitize.sh configures build-asan with CMAKE_UNITY_BUILD=ON) halve the
# sanitizer build's compile time. These folders' .cc files share internal names (planner: kInf,
# Cross; renderer: SrgbToLinear; procedural: kPi, WrapIndex), so they are compiled file by file.
foreach(target nook_planner nook_renderer nook_procedural)
  if(CMAKE_UNITY_BUILD AND TARGET ${target})
    set_target_properties(${target} PROPERTIES UNITY_BUILD OFF)
  endif()
endforeach()

if(NOOK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOOK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(NOOK_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
