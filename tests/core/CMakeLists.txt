accelcal_add_test(test_status CORE SOURCES test_status.cpp)
