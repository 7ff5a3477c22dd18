# SPDX-License-Identifier: MIT
# Shared part of the Raspberry Pi toolchain files (aarch64-linux-gnu.cmake,
# arm-linux-gnueabihf.cmake): Debian's cross compilers, the target's libraries
# from Debian's arm64 / armhf packages unpacked into a folder by
# tools/cross/make-sysroot.sh (made here on first use), and qemu-user to run
# what was built. The including file sets ACCELCAL_CROSS_TRIPLET,
# ACCELCAL_CROSS_DEBIAN_ARCH, ACCELCAL_CROSS_QEMU and CMAKE_SYSTEM_PROCESSOR.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${ACCELCAL_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${ACCELCAL_CROSS_TRIPLET}-g++)
# GCC notes on ARM that passing std::pair<double, double> changed ABI in
# GCC 10.1; everything here is built by one GCC 12, so the note is noise.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")

get_filename_component(_accelcal_source_dir "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
# The folder of target libraries; try_compile projects inherit it.
if(NOT ACCELCAL_CROSS_LIBS)
  if(DEFINED ENV{ACCELCAL_CROSS_LIBS})
    set(ACCELCAL_CROSS_LIBS "$ENV{ACCELCAL_CROSS_LIBS}")
  else()
    set(ACCELCAL_CROSS_LIBS "${_accelcal_source_dir}/build/sysroot-${ACCELCAL_CROSS_DEBIAN_ARCH}")
  endif()
endif()
set(ACCELCAL_CROSS_LIBS "${ACCELCAL_CROSS_LIBS}" CACHE PATH
    "Folder of the target's Debian libraries (tools/cross/make-sysroot.sh)")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ACCELCAL_CROSS_LIBS)

if(NOT EXISTS "${ACCELCAL_CROSS_LIBS}/.complete-${ACCELCAL_CROSS_DEBIAN_ARCH}")
  message(STATUS "Unpacking Debian's ${ACCELCAL_CROSS_DEBIAN_ARCH} libraries into ${ACCELCAL_CROSS_LIBS}")
  execute_process(
    COMMAND "${_accelcal_source_dir}/tools/cross/make-sysroot.sh" ${ACCELCAL_CROSS_DEBIAN_ARCH}
            "${ACCELCAL_CROSS_LIBS}"
    RESULT_VARIABLE _accelcal_sysroot_result)
  if(NOT _accelcal_sysroot_result EQUAL 0)
    message(FATAL_ERROR "tools/cross/make-sysroot.sh failed (${_accelcal_sysroot_result})")
  endif()
endif()

# Libraries, headers and CMake packages come from the folder only, programs
# from the host. The C and C++ runtime come with the compiler (/usr/<triplet>).
set(CMAKE_FIND_ROOT_PATH "${ACCELCAL_CROSS_LIBS}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(_accelcal_libdirs
    "${ACCELCAL_CROSS_LIBS}/usr/lib/${ACCELCAL_CROSS_TRIPLET}:${ACCELCAL_CROSS_LIBS}/lib/${ACCELCAL_CROSS_TRIPLET}")
# libceres.so's own dependencies (glog, gflags, SuiteSparse, BLAS) are found
# at link time through -rpath-link, as ld would find them under /usr.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_accelcal_libdirs}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_accelcal_libdirs}")
# libgpiod is found through pkg-config: the target's .pc files only.
set(ENV{PKG_CONFIG_LIBDIR}
    "${ACCELCAL_CROSS_LIBS}/usr/lib/${ACCELCAL_CROSS_TRIPLET}/pkgconfig:${ACCELCAL_CROSS_LIBS}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${ACCELCAL_CROSS_LIBS}")

# Tests (and gtest_discover_tests) run under qemu-user: -L gives it the
# compiler's loader and C/C++ runtime, LD_LIBRARY_PATH the folder's libraries.
find_program(ACCELCAL_CROSS_QEMU_PATH ${ACCELCAL_CROSS_QEMU} REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR "${ACCELCAL_CROSS_QEMU_PATH};-L;/usr/${ACCELCAL_CROSS_TRIPLET};-E;LD_LIBRARY_PATH=${_accelcal_libdirs}")
