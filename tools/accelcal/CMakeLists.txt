# SPDX-License-Identifier: MIT
find_package(CLI11 2 REQUIRED)

# The parts the tests also link (the device-spec parser, the guide's text,
# the pose table), compiled once for both.
add_library(accelcal_tool_parts OBJECT device.cpp validators.cpp guide_text.cpp poses.cpp)
target_include_directories(accelcal_tool_parts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accelcal_tool_parts PUBLIC accelcal::core accelcal::io accelcal::simulation
                                                 accelcal::calibration accelcal::linux_drivers
                                                 CLI11::CLI11 fmt::fmt)
accelcal_host_warnings(accelcal_tool_parts)
accelcal_host_cxx20(accelcal_tool_parts)

# One source file per subcommand; main.cpp registers them.
add_executable(
  accelcal
  main.cpp
  cmd_simulate.cpp
  cmd_calibrate.cpp
  calibrate_summary.cpp
  cmd_apply.cpp
  cmd_fit_transient.cpp
  cmd_report.cpp
  cmd_capture.cpp
  sampler.cpp
  partial_recording.cpp
  interrupt.cpp
  cmd_guide.cpp
  gravity_norm_output.cpp
  progress.cpp
  recording_input.cpp
  truth.cpp
  svg.cpp)
# build/<preset>/bin/accelcal: the path the README and the end-to-end tests use.
set_target_properties(accelcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(accelcal PRIVATE accelcal_tool_parts)
accelcal_host_warnings(accelcal)
accelcal_host_cxx20(accelcal)
# Debian's Ceres is a static library whose CMake target hands its whole
# dependency list to the link; --as-needed keeps only the shared libraries
# the tool really calls into, which the Debian package then depends on.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(accelcal PRIVATE LINKER:--as-needed)
endif()
install(TARGETS accelcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
