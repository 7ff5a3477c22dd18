# SPDX-License-Identifier: MIT
# accelcal::io: recording CSV, safe output and calibration JSON.
# nlohmann-json is PUBLIC: calibration_json.hpp exposes nlohmann::ordered_json
# (CalibrationFile::extra); the package config finds it for consumers.
# failure.hpp is internal (not installed): the exception the parsers throw.
find_package(nlohmann_json 3 REQUIRED)

accelcal_add_host_library(
  io
  SOURCES errors.cpp input.cpp recording.cpp output.cpp csv_writer.cpp calibration_json.cpp
  HEADERS errors.hpp input.hpp recording.hpp output.hpp csv_writer.hpp calibration_json.hpp)
target_sources(accelcal_io PRIVATE failure.hpp)
target_link_libraries(accelcal_io PUBLIC nlohmann_json::nlohmann_json)
