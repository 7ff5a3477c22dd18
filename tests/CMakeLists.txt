# SPDX-License-Identifier: MIT
find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# accelcal_add_test(NAME SOURCES a.cpp ... [LIBS lib ...] [CORE])
# One GoogleTest executable; every TEST becomes a CTest test. CORE adds the
# core's strict warnings (-Wconversion -Wdouble-promotion).
function(accelcal_add_test name)
  cmake_parse_arguments(ARG "CORE" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE accelcal::core ${ARG_LIBS} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ACCELCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_CORE)
    accelcal_core_warnings(${name})
  else()
    accelcal_host_warnings(${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

# Every public core header compiles on its own: one translation unit each,
# with the core's strict warnings, so a header that forgets an include or
# leans on another header's includes fails here.
if(ACCELCAL_HEADER_CHECKS)
  file(GLOB_RECURSE ACCELCAL_CORE_HEADERS CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/include/accelcal/*.hpp)
  set(_header_tus)
  foreach(header ${ACCELCAL_CORE_HEADERS})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/include ${header})
    string(MAKE_C_IDENTIFIER ${rel} id)
    set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_compile/${id}.cpp)
    file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"${rel}\"\n#include \"${rel}\"\nint accelcal_header_${id}();\nint accelcal_header_${id}() { return 0; }\n")
    list(APPEND _header_tus ${tu})
  endforeach()
  add_library(accelcal_header_compile OBJECT ${_header_tus})
  target_link_libraries(accelcal_header_compile PRIVATE accelcal::core)
  target_compile_options(accelcal_header_compile PRIVATE -fno-exceptions -fno-rtti)
  accelcal_core_warnings(accelcal_header_compile)
endif()

add_test(NAME core.includes_only_core_headers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/core_includes.cmake)

# The host parts' Error / Expected<T> (src/accelcal/expected.hpp), header-only:
# built as C++17 like every test, which checks that the public header is.
if(ACCELCAL_WITH_CERES OR ACCELCAL_WITH_IO OR ACCELCAL_WITH_SIMULATION OR ACCELCAL_WITH_LINUX_DRIVERS)
  accelcal_add_test(test_expected SOURCES test_expected.cpp)
  target_include_directories(test_expected PRIVATE ${PROJECT_SOURCE_DIR}/src)
endif()

# One folder per unit; the host folders only when their library is built.
add_subdirectory(core)
if(ACCELCAL_WITH_IO AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/io/CMakeLists.txt)
  add_subdirectory(io)
endif()
if(ACCELCAL_WITH_SIMULATION)
  add_subdirectory(simulation)
  add_subdirectory(drivers)
endif()
if(ACCELCAL_WITH_CERES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/calibration/CMakeLists.txt)
  add_subdirectory(calibration)
endif()
if(ACCELCAL_WITH_LINUX_DRIVERS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt)
  add_subdirectory(linux)
endif()
if(ACCELCAL_WITH_TOOL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()

add_subdirectory(testbed)
if(ACCELCAL_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# The fuzz harnesses' corpora replayed as ordinary tests in every build;
# with ACCELCAL_FUZZ also the libFuzzer executables.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

add_subdirectory(install)
