# The robot's Debian package: parallax-fw, the models it loads, a default configuration
# under /etc/parallax/ (conffiles), the systemd unit, the man page and the Debian
# documents. `tools/parallax package` runs cpack in the aarch64 cross build
# (parallax_<version>_arm64.deb); docs/deployment.md is the user's side of it.
if(NOT TARGET parallax-fw)
  return()
endif()

include(GNUInstallDirs)
set(PARALLAX_PKG_MODELS ${CMAKE_INSTALL_DATADIR}/parallax/models)
set(PARALLAX_PKG_DOC ${CMAKE_INSTALL_DATADIR}/doc/parallax)

install(TARGETS parallax-fw RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# With DDS (cyclonedds-dev:arm64 in the cross build): the terminal view of the robot, and
# the loopback configuration that parallax-fw --dds and parallax-monitor default to.
set(PARALLAX_PKG_MONITOR "")
if(TARGET parallax-monitor)
  install(TARGETS parallax-monitor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set(PARALLAX_PKG_MONITOR parallax-monitor)
endif()
if(TARGET parallax_dds)
  install(FILES ${PROJECT_SOURCE_DIR}/firmware/telemetry/dds/config/cyclonedds-loopback.xml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/parallax)
endif()
# What parallax-fw loads (ModelStore): the int8 detector, the three policies (sector memory,
# occupancy grid, occupancy grid with the motion state) and the simulator's stereo calibration. Training reports, plots and the
# fp32 detector are the repository's, not the robot's.
install(FILES ${PROJECT_SOURCE_DIR}/models/detector_int8.pxq8
              ${PROJECT_SOURCE_DIR}/models/policy_dqn.pxpl
              ${PROJECT_SOURCE_DIR}/models/policy_dqn_grid.pxpl
              ${PROJECT_SOURCE_DIR}/models/policy_dqn_motion.pxpl
              ${PROJECT_SOURCE_DIR}/models/camera_sim.yaml
        DESTINATION ${PARALLAX_PKG_MODELS})
# Absolute destinations: /etc and /lib do not move with the install prefix.
install(FILES parallax.json parallax.env DESTINATION /etc/parallax)
install(FILES parallax.service DESTINATION /lib/systemd/system)
install(FILES copyright ${PROJECT_SOURCE_DIR}/docs/deployment.md DESTINATION ${PARALLAX_PKG_DOC})
# Debian wants the changelog and the man page compressed with gzip -9n (no name, no time:
# the same bytes on every build).
install(CODE "
  set(root \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}\")
  file(MAKE_DIRECTORY \"\${root}/${PARALLAX_PKG_DOC}\" \"\${root}/${CMAKE_INSTALL_MANDIR}/man1\")
  execute_process(COMMAND gzip -9nc \"${PARALLAX_CHANGELOG}\"
                  OUTPUT_FILE \"\${root}/${PARALLAX_PKG_DOC}/changelog.gz\" COMMAND_ERROR_IS_FATAL ANY)
  foreach(page parallax-fw ${PARALLAX_PKG_MONITOR})
    execute_process(COMMAND gzip -9nc \"${CMAKE_CURRENT_SOURCE_DIR}/\${page}.1\"
                    OUTPUT_FILE \"\${root}/${CMAKE_INSTALL_MANDIR}/man1/\${page}.1.gz\"
                    COMMAND_ERROR_IS_FATAL ANY)
  endforeach()")

# ---- CPack DEB ------------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME parallax)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_CONTACT "${PARALLAX_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${PARALLAX_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "firmware for a stereo-camera diff-drive robot")
# The extended description (CPack puts the summary above it and indents it): lines of at
# most 80 characters.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "parallax-fw drives a differential-drive robot from a stereo camera: an int8
object detector, stereo depth and a frozen DQN policy decide, a safety
supervisor gates the wheels, and the motor controllers are commanded over
CAN with authenticated (SecOC) wheel commands. The package holds the
program, its models, a default configuration in /etc/parallax and a systemd
unit (SCHED_FIFO, locked memory, started in SAFE_STOP until an operator
reset).")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "")
# Depends from the program's ELF (dpkg-shlibdeps, against the arm64 multiarch libraries'
# shlibs and symbols files: libc6:arm64, libstdc++6:arm64, libopencv-*:arm64, libmbedcrypto7:arm64).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/conffiles
    ${CMAKE_CURRENT_SOURCE_DIR}/postinst ${CMAKE_CURRENT_SOURCE_DIR}/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/postrm)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
# The version and file name come from the build's version stamp when cpack runs (not from
# configure time, which a later commit would leave stale).
configure_file(ParallaxCPackProject.cmake.in ${PROJECT_BINARY_DIR}/ParallaxCPackProject.cmake @ONLY)
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_BINARY_DIR}/ParallaxCPackProject.cmake)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
include(CPack)
