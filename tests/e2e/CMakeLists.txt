# End-to-end: the built accelcal executable against the contract.
accelcal_add_test(test_cli SOURCES test_cli.cpp LIBS accelcal::io)
target_compile_definitions(test_cli PRIVATE ACCELCAL_TOOL="$<TARGET_FILE:accelcal>")
add_dependencies(test_cli accelcal)
