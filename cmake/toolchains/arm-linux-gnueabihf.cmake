# SPDX-License-Identifier: MIT
# 32-bit Raspberry Pi OS on older boards and the Zero: Debian's
# g++-arm-linux-gnueabihf (ARMv7, hard float; Debian's armhf baseline).
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(ACCELCAL_CROSS_TRIPLET arm-linux-gnueabihf)
set(ACCELCAL_CROSS_DEBIAN_ARCH armhf)
set(ACCELCAL_CROSS_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
