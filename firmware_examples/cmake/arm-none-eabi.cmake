# SPDX-License-Identifier: MIT
# Toolchain: GNU Arm Embedded (Debian gcc-arm-none-eabi, libnewlib-arm-none-eabi,
# libstdc++-arm-none-eabi-newlib) for a Cortex-M4F.
#
#   cmake --preset cortex-m4        (or -DCMAKE_TOOLCHAIN_FILE=<this file>)
#
# Flags: -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16, no
# exceptions, no RTTI, -Os, newlib-nano, --gc-sections. -fsingle-precision-constant
# is NOT used (it would change the meaning of double code); the core is built
# with -Wdouble-promotion instead.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "nm")

# No hosted link for the compiler checks (there is no crt0 of ours yet).
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(ACCELCAL_CM4_ARCH_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${ACCELCAL_CM4_ARCH_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${ACCELCAL_CM4_ARCH_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -fno-math-errno -flto")
set(CMAKE_ASM_FLAGS_INIT "${ACCELCAL_CM4_ARCH_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${ACCELCAL_CM4_ARCH_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections -flto")

# Libraries and headers from the target's sysroot only; packages (Eigen's
# CMake config, header-only and architecture-independent) from the host too.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
