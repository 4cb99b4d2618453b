cmake_minimum_required(VERSION 3.25)
project(bioloid_gait VERSION 0.1.0 LANGUAGES C CXX)

# GAIT_TARGET picks what this build tree makes: "host" (gaitc, the POSIX firmware, tests) or
# "stm32f103" (the CM-530 firmware, cross-compiled through cmake/toolchain-arm-none-eabi.cmake).
set(GAIT_TARGET "host" CACHE STRING "host or stm32f103")
set_property(CACHE GAIT_TARGET PROPERTY STRINGS host stm32f103)

# A compiler cache makes rebuilds of unchanged sources (a second tree, a fresh clone on the same machine)
# cheap. tools/run sets CCACHE_BASEDIR to the checkout so that clones in other folders share entries.
option(GAIT_USE_CCACHE "compile through ccache when it is installed" ON)
find_program(GAIT_CCACHE_PROGRAM ccache)
if(GAIT_USE_CCACHE AND GAIT_CCACHE_PROGRAM)
  foreach(lang C CXX)
    if(NOT CMAKE_${lang}_COMPILER_LAUNCHER)
      set(CMAKE_${lang}_COMPILER_LAUNCHER "${GAIT_CCACHE_PROGRAM}")
    endif()
  endforeach()
endif()

# Reference material and test data live beside the checkout, never inside it.
set(GAIT_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "the reference folder beside the checkout")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_subdirectory(shared)

if(GAIT_TARGET STREQUAL "stm32f103")
  add_subdirectory(firmware)
  return()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(NLopt REQUIRED)
# Bullet: found by host/physics (the double-precision libraries).
find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

enable_testing()
add_subdirectory(models)
add_subdirectory(host)
add_subdirectory(firmware)
add_subdirectory(tests)
# Benchmarks measure the optimised host build; the sanitizer tree leaves them out.
option(GAIT_BUILD_BENCH "build the benchmarks under bench/" ON)
if(GAIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
