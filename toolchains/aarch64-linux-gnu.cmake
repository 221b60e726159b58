# 64-bit ARM: Raspberry Pi 3, 4, 5, Zero 2 W on 64-bit Raspberry Pi OS / Debian arm64.
#   cmake --preset aarch64            (Debian multiarch :arm64 packages)
#   cmake --preset aarch64 -DMYOFACE_SYSROOT=/path/to/pi-rootfs
# Tune the CPU with -DMYOFACE_ARM_FLAGS="-mcpu=cortex-a72" (Pi 4) or "-mcpu=cortex-a76" (Pi 5);
# the default is generic armv8-a, which runs on every 64-bit Pi.
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(MYOFACE_TRIPLE aarch64-linux-gnu)
set(MYOFACE_QEMU qemu-aarch64)
if(NOT MYOFACE_ARM_FLAGS)
  set(MYOFACE_ARM_FLAGS "-march=armv8-a")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/common-linux-cross.cmake)
