# SPDX-License-Identifier: MIT
# The chip drivers (header-only, core) against the simulated chips: one test
# file per chip for its register-level details, and one conformance suite
# that every driver passes on every bus it has. driver_test_support.hpp is
# the scaffolding they share.
foreach(chip adxl345 mpu6050 lis3dh)
  accelcal_add_test(test_${chip} SOURCES test_${chip}.cpp LIBS accelcal::simulation)
endforeach()
accelcal_add_test(test_conformance SOURCES test_conformance.cpp LIBS accelcal::simulation)
# A driver and a bus written in the test get every interface check for free.
accelcal_add_test(test_interface_checks CORE SOURCES test_interface_checks.cpp)
