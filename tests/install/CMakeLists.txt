# SPDX-License-Identifier: MIT
# Installs this build into a throwaway prefix, then configures, builds and
# runs tests/consumer against it, once through find_package(accelcal CONFIG)
# and once through pkg-config. This is what a user of the package does.
add_test(
  NAME install.consumer
  COMMAND
    ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONSUMER=${PROJECT_SOURCE_DIR}/tests/consumer -DCXX=${CMAKE_CXX_COMPILER}
    -DGENERATOR=${CMAKE_GENERATOR} -DWITH_TOOL=${ACCELCAL_WITH_TOOL}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -DWITH_IO=${ACCELCAL_WITH_IO} -DWITH_CERES=${ACCELCAL_WITH_CERES}
    -DWITH_LINUX=${ACCELCAL_WITH_LINUX_DRIVERS} -DWITH_SIMULATION=${ACCELCAL_WITH_SIMULATION}
    -DVERSION=${PROJECT_VERSION} -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE}
    -DCROSS_LIBS=${ACCELCAL_CROSS_LIBS} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS install RUN_SERIAL TRUE TIMEOUT 600)

# The Debian package (CPack): contents, Depends against the tool's shared
# libraries, the unpacked tool run (under the emulator in a cross build), and
# natively an installation with dpkg into a throwaway root.
# Not for a sanitized build: its tool needs the sanitizer runtimes, and such a
# package is never shipped.
if(ACCELCAL_WITH_TOOL AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  find_program(ACCELCAL_DPKG_DEB dpkg-deb)
  if(ACCELCAL_DPKG_DEB)
    if(CMAKE_CROSSCOMPILING)
      set(_native OFF)
    else()
      set(_native ON)
    endif()
    add_test(
      NAME install.deb
      COMMAND
        ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/deb
        -DVERSION=${PROJECT_VERSION} -DARCH=${ACCELCAL_DEB_ARCH} -DNATIVE=${_native}
        "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DCONSUMER=${PROJECT_SOURCE_DIR}/tests/consumer
        -DCXX=${CMAKE_CXX_COMPILER} -DGENERATOR=${CMAKE_GENERATOR}
        "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.cmake)
    set_tests_properties(install.deb PROPERTIES LABELS install RUN_SERIAL TRUE TIMEOUT 600)
  endif()
endif()
