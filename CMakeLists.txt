cmake_minimum_required(VERSION 3.25)
project(hairsim VERSION 0.1.0 LANGUAGES CXX)

# Build options. Every option carries the HAIRSIM_ prefix.
option(HAIRSIM_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
set(HAIRSIM_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")
option(HAIRSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HAIRSIM_BUILD_BENCH "Build Google Benchmark micro-benchmarks and hairbench" ON)
option(HAIRSIM_FUZZ "Build the libFuzzer targets (clang), everything with ASan and UBSan" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings for hairsim's own targets only (not for generated protobuf code).
add_library(hairsim_warnings INTERFACE)
target_compile_options(hairsim_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(HAIRSIM_WERROR)
  target_compile_options(hairsim_warnings INTERFACE -Werror)
endif()

# Floating point: no contraction into FMA, so results do not depend on which
# instructions the compiler picks (determinism tests hash the state bitwise).
add_compile_options(-ffp-contract=off)
# Nothing here unmasks floating-point exceptions, so no operation can trap:
# -fno-trapping-math lets GCC vectorise loops holding floor and selects
# (FastSin over a wisp's nodes, sim/src/trig.h). Results are the same IEEE
# operations, bit for bit.
add_compile_options(-fno-trapping-math)

# x86-64-v3 (AVX2) without FMA: the same bits as the baseline x86-64 build
# (golden hash and images), ~17% faster simulation and ~8% faster render
# (docs/PERFORMANCE.md). -mno-fma because Eigen's packet code calls fused
# multiply-adds itself when FMA is enabled, which changes the state's bits.
# AUTO: on when the machine building it has x86-64-v3; a binary built so
# stops with a clear message on a machine without it (see cpu_check.h).
set(HAIRSIM_X86_64_V3 AUTO CACHE STRING "Compile for x86-64-v3 without FMA: ON, OFF or AUTO")
if(HAIRSIM_X86_64_V3 STREQUAL "AUTO")
  set(HAIRSIM_V3_ON OFF)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$" AND NOT CMAKE_CROSSCOMPILING)
    try_run(hairsim_v3_run hairsim_v3_compiled ${CMAKE_BINARY_DIR}/x86_64_v3_check
            ${CMAKE_SOURCE_DIR}/cmake/x86_64_v3_check.cc)
    if(hairsim_v3_compiled AND hairsim_v3_run EQUAL 0)
      set(HAIRSIM_V3_ON ON)
    endif()
  endif()
else()
  set(HAIRSIM_V3_ON ${HAIRSIM_X86_64_V3})
endif()
if(HAIRSIM_V3_ON)
  add_compile_options(-march=x86-64-v3 -mno-fma)
endif()
message(STATUS "hairsim: x86-64-v3 without FMA: ${HAIRSIM_V3_ON}")

if(HAIRSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HAIRSIM_FUZZ needs clang (CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(HAIRSIM_SANITIZE)
  add_compile_options(-fsanitize=${HAIRSIM_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${HAIRSIM_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

add_subdirectory(sim)
add_subdirectory(renderer)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)
if(HAIRSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(HAIRSIM_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

if(HAIRSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
