# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
# Run by CTest: the core (include/accelcal/**) includes only Eigen, other core
# headers and C++ standard headers that need neither heap nor exceptions.
# A host header (io, calibration, linux, simulation, Ceres, nlohmann, ...)
# or an allocating standard header fails the test, naming file and line.
set(allowed_std
    algorithm array cfloat chrono climits cmath cstddef cstdint cstring initializer_list iterator
    limits new numeric type_traits utility)
file(GLOB_RECURSE headers ${SOURCE_DIR}/include/accelcal/*.hpp)
set(bad "")
foreach(h ${headers})
  file(STRINGS ${h} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    string(REGEX MATCH "[<\"]([^>\"]+)[>\"]" _ "${line}")
    set(inc "${CMAKE_MATCH_1}")
    if(inc MATCHES "^Eigen/")
      continue()
    endif()
    if(inc MATCHES "^accelcal/" AND NOT inc MATCHES "^accelcal/(io|calibration|linux|simulation)/")
      continue()
    endif()
    if(inc IN_LIST allowed_std)
      continue()
    endif()
    file(RELATIVE_PATH rel ${SOURCE_DIR} ${h})
    string(APPEND bad "  ${rel}: ${line}\n")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "core headers include what the core must not:\n${bad}")
endif()
