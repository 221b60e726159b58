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
  # The target's libwebsockets-dev, unpacked aside by tools/install-cross-deps.sh
  # (Debian 12's package cannot be installed for two architectures at once).
  set(_myoface_cross_stage "/usr/local/lib/myoface-cross/${MYOFACE_TRIPLE}/pkgconfig")
  if(EXISTS "${_myoface_cross_stage}")
    set(ENV{PKG_CONFIG_LIBDIR} "${_myoface_cross_stage}:$ENV{PKG_CONFIG_LIBDIR}")
  endif()
  # QEMU's -L prefix decides which dynamic loader runs the target program, and that
  # loader must come from the same glibc build as the libc.so.6 it then loads: ld.so and
  # libc share the private struct _rtld_global. The multiarch directories hold the
  # target's own libc6:<arch> (a dependency of every :<arch> library package), which the
  # loader finds there before the cross toolchain's copy; so when it is installed, QEMU
  # must use its loader too, i.e. -L / (the multiarch /lib/ld-linux-*.so.*). The cross
  # toolchain's loader (libc6-<arch>-cross, -L /usr/<triple>) with Debian 12's libc6:arm64
  # (2.36-8cross1 vs 2.36-9+deb12u15) walks a garbage stack-cache list in
  # pthread_create forever: every program that starts a thread — lttng-ust's constructor
  # in libcamera-base, std::thread — spun at 100 % CPU before or in main. Without the
  # target's libc6 (e.g. the armhf core build) the cross toolchain's loader and libc are
  # used together.
  if(EXISTS "/lib/${MYOFACE_TRIPLE}/libc.so.6" OR EXISTS "/usr/lib/${MYOFACE_TRIPLE}/libc.so.6")
    set(MYOFACE_QEMU_PREFIX "/")
  else()
    set(MYOFACE_QEMU_PREFIX "/usr/${MYOFACE_TRIPLE}")
  endif()
endif()

# GNUInstallDirs picks the Debian multiarch library directory (lib/<triple>) only for
# native builds; a cross build for Debian/Raspberry Pi OS wants it too, so that the .deb
# and `cmake --install` put libraries, CMake and pkg-config files where the target's
# multiarch linker and pkg-config look. A -DCMAKE_INSTALL_LIBDIR=... still wins.
set(CMAKE_INSTALL_LIBDIR "lib/${MYOFACE_TRIPLE}" CACHE PATH "Object code libraries (multiarch)")

set(CMAKE_C_FLAGS_INIT "${MYOFACE_ARM_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${MYOFACE_ARM_FLAGS}")

# ctest runs cross-built tests through QEMU. -L gives the target's loader and libc (see
# MYOFACE_QEMU_PREFIX above); the target libraries themselves (multiarch) are found by
# that loader in /usr/lib/<triple>.
find_program(MYOFACE_QEMU_BIN ${MYOFACE_QEMU})
if(MYOFACE_QEMU_BIN)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${MYOFACE_QEMU_BIN};-L;${MYOFACE_QEMU_PREFIX}")
endif()
