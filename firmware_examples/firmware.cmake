# SPDX-License-Identifier: MIT
# Firmware examples for a Cortex-M4F (QEMU mps2-an386), built by the
# cortex-m4 preset (toolchain cmake/arm-none-eabi.cmake, option
# ACCELCAL_FIRMWARE_EXAMPLES). Included by the top-level CMakeLists, so every
# path here is explicit. See docs/firmware.md.
#
# Images (ELF, with a .map beside each):
#   fw_inclinometer          example 1: ADXL345 → blob calibration → tilt
#   fw_inclinometer_timing   the same, measuring instructions per sample
#   fw_inclinometer_bad_blob the same with one bit of the blob flipped
#   fw_calibration           example 2: static poses → gravity-norm and
#                            six-position fits on the device
#   fw_least_squares         the core's least-squares fits (symbol check)
#   fw_baseline_inclinometer, fw_baseline_calibration
#                            the board code alone (size budget reference)
# Checks (CTest, run_checks.sh): forbidden symbols, size budgets, and the
# images' output under QEMU against the host computation (data/*.expected).
if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "firmware_examples needs the arm-none-eabi toolchain (preset cortex-m4)")
endif()

enable_testing()
set(_fw ${CMAKE_CURRENT_LIST_DIR})
set(_fw_bin ${PROJECT_BINARY_DIR}/firmware_examples)
set(_ld ${_fw}/board/mps2_an386.ld)

# accelcal_fw_image(name SOURCES ... SAMPLES <table> [BAD_BLOB])
function(accelcal_fw_image name)
  cmake_parse_arguments(ARG "BAD_BLOB;TIMING" "SAMPLES" "SOURCES" ${ARGN})
  list(TRANSFORM ARG_SOURCES PREPEND ${_fw}/)
  add_executable(${name} ${ARG_SOURCES} ${_fw}/board/startup.cpp ${_fw}/board/emulated_board.cpp)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld}
                                           RUNTIME_OUTPUT_DIRECTORY ${_fw_bin})
  target_include_directories(${name} PRIVATE ${_fw})
  target_link_libraries(${name} PRIVATE accelcal::core m)
  target_compile_definitions(${name} PRIVATE "ACCELCAL_FW_SAMPLES=\"data/${ARG_SAMPLES}\"")
  if(ARG_TIMING)
    target_compile_definitions(${name} PRIVATE ACCELCAL_FW_TIMING)
  endif()
  if(ARG_BAD_BLOB)
    target_compile_definitions(${name} PRIVATE ACCELCAL_FW_BAD_BLOB)
  endif()
  accelcal_core_warnings(${name})
  target_link_options(${name} PRIVATE -T${_ld} -Wl,-Map=$<TARGET_FILE:${name}>.map
                      -Wl,--print-memory-usage)
endfunction()

accelcal_fw_image(fw_inclinometer SOURCES inclinometer/main.cpp SAMPLES inclinometer_samples.inc)
accelcal_fw_image(fw_inclinometer_timing SOURCES inclinometer/main.cpp
                  SAMPLES inclinometer_samples.inc TIMING)
accelcal_fw_image(fw_inclinometer_bad_blob SOURCES inclinometer/main.cpp
                  SAMPLES inclinometer_samples.inc BAD_BLOB)
accelcal_fw_image(fw_calibration SOURCES calibration/main.cpp SAMPLES calibration_samples.inc)
accelcal_fw_image(fw_baseline_inclinometer SOURCES baseline/main.cpp
                  SAMPLES inclinometer_samples.inc)
accelcal_fw_image(fw_baseline_calibration SOURCES baseline/main.cpp SAMPLES calibration_samples.inc)
# The least-squares fits linked in, for the symbol check only.
accelcal_fw_image(fw_least_squares SOURCES least_squares/main.cpp SAMPLES inclinometer_samples.inc)

set(_check ${_fw}/run_checks.sh)
foreach(check symbols sizes inclinometer timing bad_blob calibration)
  add_test(NAME firmware.${check} COMMAND ${_check} ${check} ${_fw_bin}
                                          ${_fw}/data)
  set_tests_properties(firmware.${check} PROPERTIES LABELS firmware TIMEOUT 300)
endforeach()
