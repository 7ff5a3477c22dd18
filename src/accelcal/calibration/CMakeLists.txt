# SPDX-License-Identifier: MIT
find_package(Ceres 2.1 REQUIRED)

accelcal_add_host_library(
  calibration
  SOURCES transient_fit.cpp
          creep_fit.cpp
          segmentation.cpp
          robust_fit.cpp
          util.cpp
          reading_frame.cpp
          gravity_norm.cpp
          known_orientation.cpp
          axis2_ellipse.cpp
          pose_guidance.cpp
          guided_session.cpp
  HEADERS transient_fit.hpp
          creep_fit.hpp
          segmentation.hpp
          robust_fit.hpp
          util.hpp
          reading_frame.hpp
          gravity_norm.hpp
          known_orientation.hpp
          axis2_ellipse.hpp
          pose_guidance.hpp
          guided_session.hpp)
# Ceres types stay inside the sources; the public headers need only Eigen.
target_link_libraries(accelcal_calibration PRIVATE Ceres::ceres)
