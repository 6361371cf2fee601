cmake_minimum_required(VERSION 3.20)
project(sbw LANGUAGES C CXX VERSION 0.3.0)  # C: the Cyclone DDS interop listener (tests/tools)

# Steer-by-wire component system. See README.md.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# No -ffast-math anywhere: bit-identical runs need strict IEEE arithmetic.
# Aggregates initialised in part (RunOptions{dir, {}}) are intended: the rest keep their defaults.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)

option(SBW_BUILD_TESTS "Build the test suite" ON)
option(SBW_BUILD_BENCHMARKS "Build the benchmarks" ON)
# scripts/sanitize.sh and scripts/fuzz.sh: everything built with sanitizers
# ("address,undefined" or "thread"); SBW_FUZZ adds the libFuzzer targets of the
# deployment loader and of the MCAP reader (clang only).
set(SBW_SANITIZE "" CACHE STRING "Sanitizers to build with (address,undefined | thread)")
option(SBW_FUZZ "Build the libFuzzer targets tests/fuzz/fuzz_deployment and fuzz_mcap_reader (clang)" OFF)
if(SBW_SANITIZE)
  add_compile_options(-fsanitize=${SBW_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${SBW_SANITIZE})
endif()
if(SBW_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)

include(cmake/FastDdsGen.cmake)

# Topic types, generated from idl/ at build time (never committed).
sbw_generate_idl(sbw_msgs ${CMAKE_SOURCE_DIR}/idl/sbw_topics.idl)

add_subdirectory(components)

if(SBW_FUZZ)
  add_executable(fuzz_deployment tests/fuzz/fuzz_deployment.cc)
  target_link_libraries(fuzz_deployment PRIVATE sbw_builtin sbw_run)
  target_link_options(fuzz_deployment PRIVATE -fsanitize=fuzzer)
  add_executable(fuzz_mcap_reader tests/fuzz/fuzz_mcap_reader.cc)
  target_link_libraries(fuzz_mcap_reader PRIVATE sbw_recording)
  target_link_options(fuzz_mcap_reader PRIVATE -fsanitize=fuzzer)
endif()

if(SBW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
