# SPDX-License-Identifier: MIT
accelcal_add_test(test_status CORE SOURCES test_status.cpp)
accelcal_add_test(test_core CORE SOURCES test_axis1.cpp test_axis2.cpp test_axis3.cpp
                  test_blob.cpp test_symmetric_eigen.cpp)
# ceres::Jet through the core's models: wherever the Ceres-based parts are built.
if(ACCELCAL_WITH_CERES)
  find_package(Ceres 2.1 REQUIRED)
  accelcal_add_test(test_core_jet SOURCES test_jet.cpp LIBS Ceres::ceres)
endif()

# The core as a firmware build uses it: no exceptions, no RTTI, and Eigen's
# heap guard armed (asserts kept, so an allocation aborts the check).
add_executable(core_freestanding_check core_freestanding_check.cpp)
target_link_libraries(core_freestanding_check PRIVATE accelcal::core)
target_compile_options(core_freestanding_check PRIVATE -fno-exceptions -fno-rtti -UNDEBUG)
target_compile_definitions(core_freestanding_check PRIVATE EIGEN_RUNTIME_NO_MALLOC)
accelcal_core_warnings(core_freestanding_check)
add_test(NAME core_freestanding_check COMMAND core_freestanding_check)
set_tests_properties(core_freestanding_check PROPERTIES LABELS core_freestanding_check)
