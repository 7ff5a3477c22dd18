# SPDX-License-Identifier: MIT
# End-to-end: the built accelcal executable against the contract.

# The tests start the tool through /bin/sh, as ACCELCAL_TOOL_COMMAND: its path,
# shell-quoted, after the emulator in a cross build (qemu-user), since the
# host's shell cannot execute a foreign binary itself.
set(_accelcal_tool_command "")
foreach(word IN LISTS CMAKE_CROSSCOMPILING_EMULATOR)
  string(APPEND _accelcal_tool_command "'${word}' ")
endforeach()
string(APPEND _accelcal_tool_command "'$<TARGET_FILE:accelcal>'")
function(accelcal_uses_tool name)
  target_compile_definitions(${name} PRIVATE "ACCELCAL_TOOL_COMMAND=\"${_accelcal_tool_command}\"")
  add_dependencies(${name} accelcal)
endfunction()

accelcal_add_test(test_cli SOURCES test_cli.cpp LIBS accelcal::io)
accelcal_uses_tool(test_cli)

# Recordings as users have them: other column names, metadata, no t column.
accelcal_add_test(test_input_layouts SOURCES test_input_layouts.cpp LIBS accelcal::io)
accelcal_uses_tool(test_input_layouts)

# accelcal report, and its rendering in a real headless browser (Debian's chromium; installed by
# tools/install-deps.sh --dev). CI requires the browser so the rendering test cannot drop out.
accelcal_add_test(test_report SOURCES test_report.cpp)
accelcal_uses_tool(test_report)
find_program(ACCELCAL_CHROMIUM NAMES chromium chromium-browser)
if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(_require_browser ON)
else()
  set(_require_browser OFF)
endif()
option(ACCELCAL_REQUIRE_BROWSER "fail to configure without chromium for the report test"
       ${_require_browser})
if(ACCELCAL_CHROMIUM)
  target_compile_definitions(test_report PRIVATE ACCELCAL_CHROMIUM="${ACCELCAL_CHROMIUM}")
elseif(ACCELCAL_REQUIRE_BROWSER)
  message(FATAL_ERROR "chromium not found: the report's rendering test needs it "
                      "(tools/install-deps.sh --dev installs it)")
endif()

# accelcal capture against the simulated chips, and the device-spec parser.
find_package(CLI11 2 REQUIRED)
accelcal_add_test(test_capture SOURCES test_capture.cpp LIBS accelcal::io)
accelcal_uses_tool(test_capture)
accelcal_add_test(test_device_spec SOURCES test_device_spec.cpp LIBS accelcal_tool_parts)

# accelcal guide on the simulated device, and the prompts' snapshot.
accelcal_add_test(test_guide SOURCES test_guide.cpp LIBS accelcal_tool_parts)
accelcal_uses_tool(test_guide)

# Raw counts, the study's tables, six-side sessions through the tool.
accelcal_add_test(test_calibrate_any SOURCES test_calibrate_any.cpp LIBS accelcal::io)
accelcal_uses_tool(test_calibrate_any)

# Real sensors' recordings from ../shared/real (skipped without it, failing under CI).
accelcal_add_test(test_real_recordings SOURCES test_real_recordings.cpp LIBS accelcal::io)
accelcal_uses_tool(test_real_recordings)

# Quantised still readings are still.
accelcal_add_test(test_still SOURCES test_still.cpp LIBS accelcal::io)
accelcal_uses_tool(test_still)

# The guide as a person sees it in a terminal: run in tmux, its screen read
# back with capture-pane (tmux: tools/install-deps.sh --dev; required in CI).
add_test(NAME e2e.GuideInATerminal
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/guide_in_a_terminal.sh "${_accelcal_tool_command}"
                 ${CMAKE_CURRENT_BINARY_DIR}/guide_in_a_terminal)
set_tests_properties(e2e.GuideInATerminal PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
