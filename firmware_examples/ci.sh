#!/bin/sh
# SPDX-License-Identifier: MIT
# What CI runs for the firmware: the arm-none-eabi toolchain, newlib(-nano),
# the C++ library for newlib and QEMU, then the cortex-m4 workflow (configure
# with the toolchain file, build the images, run the checks: forbidden
# symbols, size budgets, the images under qemu-system-arm -M mps2-an386
# against the host's expected output). Eigen (libeigen3-dev) and CMake ≥ 3.25
# and Ninja are the project's usual build dependencies.
#
#   firmware_examples/ci.sh            (as root, or with sudo available)
set -eu
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
packages="gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi qemu-system-arm libeigen3-dev cmake ninja-build"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
fi

rm -rf build/cortex-m4
cmake --workflow --preset cortex-m4
