# Shared part of the myoface ARM toolchain files. Expects MYOFACE_TRIPLE (GNU triple,
# also the Debian multiarch directory name) and MYOFACE_QEMU (user-mode emulator) set by
# the including file.
#
# Two ways to find target libraries:
#  * Debian multiarch (default): `dpkg --add-architecture arm64` + the `:arm64` -dev
#    packages put headers in /usr/include and libraries in /usr/lib/<triple>; CMake and
#    pkg-config are pointed at those directories only, so no host library can leak in.
#  * A sysroot (e.g. a Raspberry Pi's root file system copied to the PC): pass
#    -DMYOFACE_SYSROOT=/path (or set the environment variable MYOFACE_SYSROOT).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${MYOFACE_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${MYOFACE_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${MYOFACE_TRIPLE})

if(NOT DEFINED MYOFACE_SYSROOT AND DEFINED ENV{MYOFACE_SYSROOT})
  set(MYOFACE_SYSROOT "$ENV{MYOFACE_SYSROOT}")
endif()
# Toolchain files are re-read by try_compile(); forward our variables to it.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES MYOFACE_SYSROOT MYOFACE_ARM_FLAGS)

if(MYOFACE_SYSROOT)
  set(CMAKE_SYSROOT "${MYOFACE_SYSROOT}")
  set(CMAKE_FIND_ROOT_PATH "${MYOFACE_SYSROOT}")
  set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
  set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
  set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
  set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
  set(ENV{PKG_CONFIG_SYSROOT_DIR} "${MYOFACE_SYSROOT}")
  set(ENV{PKG_CONFIG_LIBDIR}
      "${MYOFACE_SYSROOT}/usr/lib/${MYOFACE_TRIPLE}/pkgconfig:${MYOFACE_SYSROOT}/usr/share/pkgconfig")
  set(MYOFACE_QEMU_PREFIX "${MYOFACE_SYSROOT}")
else()
  # Multiarch: the target's packages live beside the host's. Keep CMake away from the
  # host's architecture directory so an amd64 library can never be picked.
  set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/cmake
      /lib/x86_64-linux-gnu)
  set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${MYOFACE_TRIPLE}/pkgconfig:/usr/share/pkgconfig")
  # The cross toolchain's own libc/libstdc++ (libc6-<arch>-cross) for QEMU's loader.
  set(MYOFACE_QEMU_PREFIX "/usr/${MYOFACE_TRIPLE}")
endif()

# GNUInstallDirs picks the Debian multiarch library directory (lib/<triple>) only for
# native builds; a cross build for Debian/Raspberry Pi OS wants it too, so that the .deb
# and `cmake --install` put libraries, CMake and pkg-config files where the target's
# multiarch linker and pkg-config look. A -DCMAKE_INSTALL_LIBDIR=... still wins.
set(CMAKE_INSTALL_LIBDIR "lib/${MYOFACE_TRIPLE}" CACHE PATH "Object code libraries (multiarch)")

set(CMAKE_C_FLAGS_INIT "${MYOFACE_ARM_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${MYOFACE_ARM_FLAGS}")

# ctest runs cross-built tests through QEMU. -L gives the target's loader and libc; the
# target libraries themselves (multiarch) are found by that loader in /usr/lib/<triple>.
find_program(MYOFACE_QEMU_BIN ${MYOFACE_QEMU})
if(MYOFACE_QEMU_BIN)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${MYOFACE_QEMU_BIN};-L;${MYOFACE_QEMU_PREFIX}")
endif()
