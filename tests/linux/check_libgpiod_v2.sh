#!/bin/sh
# SPDX-License-Identifier: MIT
# Builds accelcal::linux_drivers against libgpiod 2.x WITHOUT installing it:
# downloads Debian bookworm-backports' libgpiod-dev and libgpiod3 with a
# private apt configuration (the system's sources and state are untouched),
# unpacks them with dpkg-deb -x, points pkg-config at the copy, builds, and
# runs the GPIO tests (their real-libgpiod cases fail cleanly: no chips).
#
#   tests/linux/check_libgpiod_v2.sh [WORKDIR]     (default /tmp/accelcal-gpiod2)
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
work=${1:-/tmp/accelcal-gpiod2}
apt_dir=$work/apt
root=$work/root
mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" "$apt_dir/parts" "$root"
# The machine's own Debian mirror (the first URI serving the bookworm suite),
# with the backports suite added: no host is named here.
mirror=$(awk '/^URIs:/ {u=$2} /^Suites:/ && / bookworm( |$)/ {print u; exit}' \
  /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
[ -n "$mirror" ] || mirror=$(awk '$1 == "deb" && $3 == "bookworm" {print $2; exit}' \
  /etc/apt/sources.list 2>/dev/null || true)
[ -n "$mirror" ] || { echo "no bookworm mirror in the apt configuration" >&2; exit 1; }
cat >"$apt_dir/sources.list" <<LIST
deb [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $mirror bookworm-backports main
LIST
apt_opts="-o Dir::Etc::SourceList=$apt_dir/sources.list -o Dir::Etc::SourceParts=$apt_dir/parts \
 -o Dir::State::Lists=$apt_dir/lists -o Dir::Cache=$apt_dir/cache"
# shellcheck disable=SC2086
apt-get $apt_opts update
# shellcheck disable=SC2086
version=$(apt-cache $apt_opts madison libgpiod-dev | awk '/bookworm-backports/ {print $3; exit}')
[ -n "$version" ] || { echo "no libgpiod-dev in bookworm-backports" >&2; exit 1; }
cd "$work"
# shellcheck disable=SC2086
apt-get $apt_opts download "libgpiod-dev=$version" "libgpiod3=$version"
for deb in "$work"/libgpiod*.deb; do dpkg-deb -x "$deb" "$root"; done

pc=$(dirname "$(find "$root" -name libgpiod.pc | head -n 1)")
export PKG_CONFIG_SYSROOT_DIR="$root" PKG_CONFIG_LIBDIR="$pc"
cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DACCELCAL_WITH_CERES=OFF \
  -DACCELCAL_WITH_IO=OFF -DACCELCAL_WERROR=ON
cmake --build "$work/build" -j2 --target accelcal_linux_drivers test_linux_gpio
"$work/build/tests/linux/test_linux_gpio"
