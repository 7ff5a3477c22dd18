# SPDX-License-Identifier: MIT
# Tests of the driver interfaces (core, header-only) and of the Linux back
# ends through a fake system-call layer: this machine, like CI, has no I2C,
# SPI or GPIO devices.
accelcal_add_test(test_bus_interfaces CORE SOURCES test_bus_interfaces.cpp)
accelcal_add_test(test_linux_i2c SOURCES test_i2c_bus.cpp LIBS accelcal::linux_drivers)
accelcal_add_test(test_linux_spi SOURCES test_spi_bus.cpp LIBS accelcal::linux_drivers)
accelcal_add_test(test_linux_gpio SOURCES test_gpio_data_ready.cpp LIBS accelcal::linux_drivers)

# Every public header of accelcal::linux_drivers compiles on its own (the
# core's headers are checked the same way in tests/CMakeLists.txt).
if(ACCELCAL_HEADER_CHECKS)
  file(GLOB _linux_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/accelcal/linux/*.hpp)
  set(_linux_header_tus)
  foreach(header ${_linux_headers})
    get_filename_component(name ${header} NAME_WE)
    set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_compile/linux_${name}.cpp)
    file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"accelcal/linux/${name}.hpp\"\n#include \"accelcal/linux/${name}.hpp\"\nint accelcal_linux_header_${name}();\nint accelcal_linux_header_${name}() { return 0; }\n")
    list(APPEND _linux_header_tus ${tu})
  endforeach()
  add_library(accelcal_linux_header_compile OBJECT ${_linux_header_tus})
  target_link_libraries(accelcal_linux_header_compile PRIVATE accelcal::linux_drivers)
  accelcal_core_warnings(accelcal_linux_header_compile)
endif()
