# 32-bit ARM hard-float (armhf): Raspberry Pi 2/3/Zero 2 W on 32-bit Raspberry Pi OS,
# Cortex-A7/A53 with NEON. (Debian's armhf is ARMv7; the original Pi 1/Zero, ARMv6, is
# not supported by Debian armhf.)
#   cmake --preset armhf
# Tune with -DMYOFACE_ARM_FLAGS="-mcpu=cortex-a53 -mfpu=neon-fp-armv8 -mfloat-abi=hard".
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(MYOFACE_TRIPLE arm-linux-gnueabihf)
set(MYOFACE_QEMU qemu-arm)
if(NOT MYOFACE_ARM_FLAGS)
  set(MYOFACE_ARM_FLAGS "-mcpu=cortex-a7 -mfpu=neon-vfpv4 -mfloat-abi=hard")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/common-linux-cross.cmake)
