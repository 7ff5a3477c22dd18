add_subdirectory(accelcal)
