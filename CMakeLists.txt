# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(
  accelcal
  VERSION 0.1.0
  DESCRIPTION "Calibration and orientation for 1-, 2- and 3-axis MEMS accelerometers"
  HOMEPAGE_URL "https://example.invalid/accelcal"
  LANGUAGES CXX)

include(CMakeDependentOption)
include(GNUInstallDirs)

# Each host part can be switched off; with all of them off only Eigen and a
# compiler are needed (the header-only core, as a firmware build uses it).
option(ACCELCAL_WITH_CERES "Build accelcal::calibration (needs Ceres 2.1+)" ON)
option(ACCELCAL_WITH_IO "Build accelcal::io, CSV and JSON (needs nlohmann-json)" ON)
option(ACCELCAL_WITH_SIMULATION "Build accelcal::simulation, the virtual accelerometer" ON)
option(ACCELCAL_WITH_LINUX_DRIVERS "Build accelcal::linux_drivers (i2c-dev, spidev, libgpiod)" ON)
cmake_dependent_option(ACCELCAL_WITH_TOOL "Build the accelcal tool (needs CLI11)" ON
                       "ACCELCAL_WITH_CERES;ACCELCAL_WITH_IO;ACCELCAL_WITH_SIMULATION;ACCELCAL_WITH_LINUX_DRIVERS" OFF)
option(ACCELCAL_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(ACCELCAL_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
# libFuzzer harnesses (preset fuzz, clang only): tests/fuzz/.
option(ACCELCAL_FUZZ "Build the libFuzzer harnesses fuzz_<target> (clang)" OFF)
# Each public header compiled on its own (tests/): one build is enough, so the
# sanitizer and cross presets leave it to the release one.
option(ACCELCAL_HEADER_CHECKS "Compile every public header on its own" ON)
# CI sets CI=true; there every warning fails the build.
if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(_accelcal_werror_default ON)
else()
  set(_accelcal_werror_default OFF)
endif()
option(ACCELCAL_WERROR "Treat warnings as errors" ${_accelcal_werror_default})
# ccache, where installed: an unchanged file is not compiled again, in any
# build folder or clone (CI keeps its cache between runs: docs/development.md).
option(ACCELCAL_CCACHE "Compile through ccache when it is installed" ON)
if(ACCELCAL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(ACCELCAL_CCACHE_PROGRAM ccache)
  if(ACCELCAL_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${ACCELCAL_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${ACCELCAL_CCACHE_PROGRAM})
  endif()
endif()

if(NOT CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 17)
endif()
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(AccelcalWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Every host part formats its messages with {fmt} (Debian's libfmt-dev); the
# core builds no strings and needs only Eigen.
if(ACCELCAL_WITH_CERES OR ACCELCAL_WITH_IO OR ACCELCAL_WITH_SIMULATION OR ACCELCAL_WITH_LINUX_DRIVERS)
  find_package(fmt 9 REQUIRED)
endif()

# --- accelcal::core: header-only, Eigen only ---------------------------------
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/accelcal/version.hpp @ONLY)
add_library(accelcal_core INTERFACE)
add_library(accelcal::core ALIAS accelcal_core)
set_target_properties(accelcal_core PROPERTIES EXPORT_NAME core)
target_include_directories(
  accelcal_core
  INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
            $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(accelcal_core INTERFACE Eigen3::Eigen)
target_compile_features(accelcal_core INTERFACE cxx_std_17)
set_property(GLOBAL APPEND PROPERTY ACCELCAL_EXPORTED_TARGETS accelcal_core)

add_subdirectory(src)
if(ACCELCAL_WITH_TOOL)
  add_subdirectory(tools)
endif()
# Debian packages (CPack); before the tests, which check the package.
include(AccelcalPackage)
if(ACCELCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Cortex-M firmware examples (preset cortex-m4, with the arm-none-eabi
# toolchain file): images, size and symbol checks, runs under QEMU.
option(ACCELCAL_FIRMWARE_EXAMPLES "Build firmware_examples/ (cross-compiling for Cortex-M4F)" OFF)
if(ACCELCAL_FIRMWARE_EXAMPLES)
  include(firmware_examples/firmware.cmake)
endif()

include(AccelcalInstall)
