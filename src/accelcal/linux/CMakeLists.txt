# SPDX-License-Identifier: MIT
# accelcal::linux_drivers: i2c-dev and spidev register buses, the host clock,
# and the data-ready GPIO line through libgpiod.
find_package(PkgConfig REQUIRED)
# The prefix accelcal_gpiod is load-bearing: cmake/accelcalConfig.cmake.in
# re-creates PkgConfig::accelcal_gpiod for consumers of the installed package.
pkg_check_modules(accelcal_gpiod REQUIRED IMPORTED_TARGET libgpiod)

# libgpiod 2.0 replaced the whole API; pick the implementation that matches
# the version pkg-config reports (Debian 12 / Raspberry Pi OS bookworm ship
# 1.6.3, bookworm-backports and later releases 2.x).
if(accelcal_gpiod_VERSION VERSION_LESS 2.0)
  set(_gpiod_major 1)
  set(_gpiod_source gpiod_v1.cpp)
else()
  string(REGEX MATCH "^[0-9]+" _gpiod_major "${accelcal_gpiod_VERSION}")
  set(_gpiod_source gpiod_v2.cpp)
endif()
message(STATUS "accelcal: libgpiod ${accelcal_gpiod_VERSION} (v${_gpiod_major} API, ${_gpiod_source})")

set(_linux_headers
    sys_calls.hpp
    host_clock.hpp
    linux_bus.hpp
    i2c_bus.hpp
    spi_bus.hpp
    gpiod_api.hpp
    gpio_data_ready.hpp)

# The headers install to include/accelcal/linux/, where "accelcal/linux/x.hpp"
# finds them.
accelcal_add_host_library(
  linux_drivers
  HEADER_DIR linux
  SOURCES sys_calls.cpp
          host_clock.cpp
          linux_bus.cpp
          i2c_bus.cpp
          spi_bus.cpp
          gpio_data_ready.cpp
          ${_gpiod_source}
  HEADERS ${_linux_headers})
target_link_libraries(accelcal_linux_drivers PRIVATE PkgConfig::accelcal_gpiod)
target_compile_definitions(
  accelcal_linux_drivers PRIVATE ACCELCAL_LIBGPIOD_VERSION="${accelcal_gpiod_VERSION}"
                                 ACCELCAL_LIBGPIOD_MAJOR=${_gpiod_major})
