find_package(Ceres 2.1 REQUIRED)

accelcal_add_host_library(
  calibration
  SOURCES transient_fit.cpp segmentation.cpp gravity_norm.cpp
  HEADERS transient_fit.hpp segmentation.hpp gravity_norm.hpp)
# Ceres types stay inside the sources; the public headers need only Eigen.
target_link_libraries(accelcal_calibration PRIVATE Ceres::ceres)
