# SPDX-License-Identifier: MIT
# Recordings with their truth, generated from the physics alone: no accelcal headers, by
# design, so that the project's simulator and calibrators cannot share a mistake with it.
add_library(accelcal_testbed STATIC physics_recording.cpp)
target_include_directories(accelcal_testbed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accelcal_testbed PUBLIC Eigen3::Eigen)
accelcal_core_warnings(accelcal_testbed)

accelcal_add_test(test_testbed CORE SOURCES test_physics_recording.cpp LIBS accelcal_testbed)
