# Parallax: firmware for a stereo-camera diff-drive robot with a frozen DQN policy.
#
# Targets are grouped the way the architecture is: hal/ (interfaces + Linux backends),
# firmware/ (the controller, depends on hal/ interfaces only), sim_hal/ (simulated
# hardware), tools/ (host-only programs) and tests/. A cross build (toolchain/) sets
# PARALLAX_FIRMWARE_ONLY so that only what runs on the robot is built and tested.
cmake_minimum_required(VERSION 3.25)
project(parallax VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PARALLAX_FIRMWARE_ONLY "Build only the firmware libraries and their unit tests" OFF)
option(PARALLAX_BUILD_TESTS "Build the test suites" ON)
option(PARALLAX_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PARALLAX_STATIC_VM_TESTS "Build the static test binary that runs inside the vcan VM" ON)
option(PARALLAX_GTEST_FROM_SOURCE "Build GoogleTest from /usr/src/googletest (cross builds)" OFF)
# Warnings are errors in the code that ships (firmware/, hal/; set in their CMakeLists). Off
# by default in the sanitizer and fuzz builds: instrumentation makes the compiler's flow
# analysis report what the release and cross builds do not, and those lanes look for
# run-time faults.
if(PARALLAX_SANITIZE OR PARALLAX_TSAN OR PARALLAX_FUZZ)
  set(PARALLAX_WERROR_DEFAULT OFF)
else()
  set(PARALLAX_WERROR_DEFAULT ON)
endif()
option(PARALLAX_WERROR "Treat compiler warnings as errors in firmware/ and hal/"
       ${PARALLAX_WERROR_DEFAULT})
# Telemetry and commands over Cyclone DDS (firmware/telemetry/dds), ON when CycloneDDS is
# found (Debian: cyclonedds-dev cyclonedds-tools; in the aarch64 cross build
# cyclonedds-dev:arm64, the multiarch package, with the host's idlc, which
# ParallaxRosIdl.cmake takes when cross). The cross build then also builds parallax-monitor
# for the robot's package.
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  set(PARALLAX_WITH_DDS_DEFAULT ON)
else()
  set(PARALLAX_WITH_DDS_DEFAULT OFF)
endif()
option(PARALLAX_WITH_DDS "Build the Cyclone DDS telemetry (ROS 2 wire-compatible)"
       ${PARALLAX_WITH_DDS_DEFAULT})
if(PARALLAX_WITH_DDS AND NOT CycloneDDS_FOUND)
  find_package(CycloneDDS REQUIRED)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# PARALLAX_SANITIZE (ASan + UBSan), PARALLAX_TSAN, PARALLAX_FUZZ (libFuzzer harnesses only)
include(${PROJECT_SOURCE_DIR}/cmake/ParallaxSanitizers.cmake)
if(CMAKE_CROSSCOMPILING)
  set(PARALLAX_STATIC_VM_TESTS OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

if(PARALLAX_BUILD_TESTS)
  enable_testing()
  if(PARALLAX_GTEST_FROM_SOURCE)
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
    if(NOT TARGET GTest::gtest)
      add_library(GTest::gtest ALIAS gtest)
      add_library(GTest::gtest_main ALIAS gtest_main)
    endif()
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)
endif()

# Where installed programs find their data. The cross build is the robot's: its programs
# look where the package puts the models and the DDS configuration (tools/package/); host
# builds use the repository's files.
if(CMAKE_CROSSCOMPILING)
  set(PARALLAX_INSTALLED_DATA_DIR /usr/share/parallax)
endif()
# The Debian package's maintainer (tools/package/) and its changelog's signature; the build's
# version stamp (firmware/main writes them, tools/package/ reads them).
set(PARALLAX_MAINTAINER "Parallax maintainers <maintainers@users.noreply.parallax.example>")
set(PARALLAX_VERSION_TXT ${PROJECT_BINARY_DIR}/parallax_version.txt)
set(PARALLAX_CHANGELOG ${PROJECT_BINARY_DIR}/parallax_changelog.txt)

add_subdirectory(hal)
add_subdirectory(firmware)
if(PARALLAX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

if(PARALLAX_FIRMWARE_ONLY AND PARALLAX_WITH_DDS)
  # The robot's build: of the tools only parallax-monitor, the terminal view over DDS that
  # the package ships beside the firmware.
  find_package(CLI11 REQUIRED)
  add_subdirectory(tools/cli)
  add_subdirectory(tools/monitor)
endif()
if(NOT PARALLAX_FIRMWARE_ONLY)
  find_package(nlohmann_json 3 REQUIRED)
  # The tools' and parallax-sim's command lines (tools/cli).
  find_package(CLI11 REQUIRED)
  # The simulator and tools may write images; the firmware uses core + imgproc only.
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
  # Gazebo SDF worlds (sim_hal/world/sdf_scene.cpp): Debian's libsdformat-dev, and the
  # tinyxml2 and console_bridge it parses and logs with (libtinyxml2-dev,
  # libconsole-bridge-dev). Host tools only: the cross build never configures sim_hal/.
  find_package(sdformat12 REQUIRED)
  find_package(tinyxml2 REQUIRED)
  find_package(console_bridge REQUIRED)
  add_subdirectory(sim_hal)
  if(NOT PARALLAX_FUZZ)
    add_subdirectory(tools)
  endif()
endif()
if(PARALLAX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(PARALLAX_BUILD_TESTS)
  add_subdirectory(tests)
endif()
# install() rules and CPack DEB: the robot's package (tools/parallax package, from the aarch64
# cross build; docs/deployment.md), after the programs it installs.
add_subdirectory(tools/package)
# After every target: the sources the sanitizer presets' unity builds compile on their own.
include(${PROJECT_SOURCE_DIR}/cmake/ParallaxUnity.cmake)
