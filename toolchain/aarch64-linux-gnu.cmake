# Cross toolchain for the robot's aarch64 Linux computer, using Debian's cross g++ and the
# arm64 multiarch -dev packages (dpkg --add-architecture arm64). Tests run under
# qemu-aarch64-static through CMAKE_CROSSCOMPILING_EMULATOR, so plain ctest runs them.
# Do not pass -L /usr/aarch64-linux-gnu to qemu: with multiarch libraries installed the
# loader is at /lib/ld-linux-aarch64.so.1 and that flag makes qemu hang (measured here).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Headers and libraries come from the multiarch tree (/usr/lib/aarch64-linux-gnu and the
# arch-independent /usr/include); programs (idlc, protoc-like tools) from the host.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

find_program(PARALLAX_QEMU_AARCH64 qemu-aarch64-static REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${PARALLAX_QEMU_AARCH64})
