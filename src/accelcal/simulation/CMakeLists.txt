# SPDX-License-Identifier: MIT
accelcal_add_host_library(
  simulation
  SOURCES virtual_accelerometer.cpp
          sim_chip.cpp
          sim_adxl345.cpp
          sim_mpu6050.cpp
          sim_lis3dh.cpp
          sim_chip_factory.cpp
          recording_bus.cpp
  HEADERS virtual_accelerometer.hpp
          sim_chip.hpp
          sim_adxl345.hpp
          sim_mpu6050.hpp
          sim_lis3dh.hpp
          recording_bus.hpp)
