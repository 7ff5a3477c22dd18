# SPDX-License-Identifier: MIT
accelcal_add_test(test_virtual_accelerometer SOURCES test_virtual_accelerometer.cpp LIBS
                  accelcal::simulation)
