# Cross-compiles bapbench for aarch64 on a Debian x86-64 host with multiarch :arm64 libraries
# (scripts/setup --arch arm64 installs them):
#   cmake -S . -B build-arm64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64.cmake
# Libraries, their CMake configs and .pc files come from /usr/lib/aarch64-linux-gnu; the
# architecture-independent headers (Eigen, CLI11, nlohmann-json, Catch2) from /usr/include as on the host.
# Tests and catch_discover_tests run the aarch64 binaries through qemu-aarch64-static.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(_bap_triplet aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${_bap_triplet}-gcc)
set(CMAKE_CXX_COMPILER ${_bap_triplet}-g++)

# find_library/find_package look in the multiarch directory first (CMAKE_LIBRARY_ARCHITECTURE);
# the host's own x86-64 libraries must never satisfy a search.
set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/cmake)
# Programs (git, valgrind) are the host's.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# pkg-config: only the target's .pc files (and the arch-independent ones).
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${_bap_triplet}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "")

# -L /: the :arm64 packages' loader, glibc, libstdc++ and libgomp (/lib/aarch64-linux-gnu), as on an
# arm64 Debian machine. Not the cross toolchain's copies in /usr/aarch64-linux-gnu: under
# qemu-user 7.2, a program loaded with that glibc (2.36-8cross1) spins in its first pthread_create.
find_program(BAP_QEMU_AARCH64 qemu-aarch64-static REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${BAP_QEMU_AARCH64} -L /)
