# SPDX-License-Identifier: MIT
# 64-bit Raspberry Pi OS (Pi 3, 4, 5, Zero 2): Debian's g++-aarch64-linux-gnu.
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(ACCELCAL_CROSS_TRIPLET aarch64-linux-gnu)
set(ACCELCAL_CROSS_DEBIAN_ARCH arm64)
set(ACCELCAL_CROSS_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
