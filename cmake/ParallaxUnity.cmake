# Unity builds for the sanitizer presets (asan and tsan: CMAKE_UNITY_BUILD=ON in
# CMakePresets.json; tests/SANITIZERS.md). A unity build compiles up to
# CMAKE_UNITY_BUILD_BATCH_SIZE sources of a target as one translation unit, so the headers
# they share (gtest, Eigen, nlohmann-json, OpenCV, CLI11) are parsed, and their templates
# instantiated and instrumented, once per batch instead of once per file. The release and
# aarch64 builds stay one unit per file: clang-tidy reads build/release/compile_commands.json,
# and per-file units catch a missing #include that a batch would hide.
#
# The sources below define a helper, constant or type alias of the same name as another source
# of their target (each in its own anonymous namespace, or an internal-linkage constant),
# which one unit cannot hold twice: they stay units of their own. The list comes from a scan
# of every target's sources (universal-ctags); the builds of the lanes' programs (ASAN_TARGETS
# and TSAN_TESTS in tools/parallax) are what prove it complete, the other targets of the tree
# were only scanned. A new collision shows as a "redefinition" error in the asan or tsan build
# only: add the file here or give the helper a distinct name.
if(NOT CMAKE_UNITY_BUILD)
  return()
endif()
function(parallax_unity_exclude target)
  if(TARGET ${target})
    set_source_files_properties(${ARGN} TARGET_DIRECTORY ${target}
                                PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endfunction()
parallax_unity_exclude(parallax_exec_tests
  ${PROJECT_SOURCE_DIR}/tests/unit/exec/deadline_monitor_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/exec/exec_heap_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/exec/executive_events_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/exec/executive_threaded_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/exec/safety_supervisor_test.cpp)
parallax_unity_exclude(parallax_fw_support
  ${PROJECT_SOURCE_DIR}/firmware/main/fw_params.cpp)
parallax_unity_exclude(parallax_hal_linux
  ${PROJECT_SOURCE_DIR}/hal/linux/key_file.cpp)
parallax_unity_exclude(parallax_hal_sim_link
  ${PROJECT_SOURCE_DIR}/hal/sim_link/lockstep_client.cpp)
parallax_unity_exclude(parallax_mapping
  ${PROJECT_SOURCE_DIR}/firmware/mapping/occupancy_grid.cpp
  ${PROJECT_SOURCE_DIR}/firmware/mapping/subgoal_planner.cpp)
parallax_unity_exclude(parallax_mapping_tests
  ${PROJECT_SOURCE_DIR}/tests/unit/mapping/grid_bad_input_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/mapping/grid_sectors_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/mapping/subgoal_planner_test.cpp)
parallax_unity_exclude(parallax_perception
  ${PROJECT_SOURCE_DIR}/firmware/perception/engine.cpp
  ${PROJECT_SOURCE_DIR}/firmware/perception/kernels/optimised_kernels.cpp
  ${PROJECT_SOURCE_DIR}/firmware/perception/model_layers.cpp)
parallax_unity_exclude(parallax_perception_tests
  ${PROJECT_SOURCE_DIR}/tests/unit/perception/optimised_bitexact_test.cpp)
parallax_unity_exclude(parallax_sim_camera_tests
  ${PROJECT_SOURCE_DIR}/tests/sim/camera/camera_channel_trust_test.cpp)
parallax_unity_exclude(parallax_sim_clock_tests
  ${PROJECT_SOURCE_DIR}/tests/sim/clock/lockstep_clock_test.cpp)
parallax_unity_exclude(parallax_sim_lockstep_tests
  ${PROJECT_SOURCE_DIR}/tests/sim/lockstep/lockstep_client_loss_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/sim/lockstep/lockstep_reattach_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/sim/lockstep/lockstep_trust_test.cpp)
parallax_unity_exclude(parallax_sim_motor_tests
  ${PROJECT_SOURCE_DIR}/tests/sim/motor/motor_controller_test.cpp)
parallax_unity_exclude(parallax_sim_render_tests
  ${PROJECT_SOURCE_DIR}/tests/sim/render/caster_agreement_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/sim/render/depth_truth_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/sim/render/instance_truth_test.cpp)
parallax_unity_exclude(parallax_sim_world
  ${PROJECT_SOURCE_DIR}/sim_hal/world/clutter_world.cpp
  ${PROJECT_SOURCE_DIR}/sim_hal/world/contact.cpp
  ${PROJECT_SOURCE_DIR}/sim_hal/world/crowd_world.cpp
  ${PROJECT_SOURCE_DIR}/sim_hal/world/grid_planner.cpp
  ${PROJECT_SOURCE_DIR}/sim_hal/world/map_image.cpp
  ${PROJECT_SOURCE_DIR}/sim_hal/world/sdf_scene.cpp
  ${PROJECT_SOURCE_DIR}/sim_hal/world/walkers.cpp)
parallax_unity_exclude(parallax_sim_world_tests
  ${PROJECT_SOURCE_DIR}/tests/sim/world/clutter_world_test.cpp)
parallax_unity_exclude(parallax_stereo_tests
  ${PROJECT_SOURCE_DIR}/tests/unit/stereo/box_depth_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/stereo/box_occlusion_test.cpp)
parallax_unity_exclude(parallax_unit_tests
  ${PROJECT_SOURCE_DIR}/tests/unit/can/secoc_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/control/action_shield_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/control/odometry_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/control/reward_test.cpp)
