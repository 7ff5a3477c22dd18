accelcal_add_host_library(simulation SOURCES virtual_accelerometer.cpp HEADERS
                          virtual_accelerometer.hpp)
