# firmware/perception: the int8 inference engine (model loader, arena planner, reference
# and optimised kernels, detection decode + NMS). Wired in by firmware/CMakeLists.txt.
#
# Include paths are rooted at the repository; computed from this directory so that the
# library also builds inside a private CMake project (add_subdirectory from elsewhere).
get_filename_component(PARALLAX_PERCEPTION_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

add_library(parallax_perception STATIC
  status.cpp
  arena_plan.cpp
  model.cpp
  model_layers.cpp
  engine.cpp
  kernels/reference_kernels.cpp
  kernels/optimised_kernels.cpp
  portable_exp.cpp
  detection_decoder.cpp)
target_include_directories(parallax_perception PUBLIC ${PARALLAX_PERCEPTION_ROOT})
target_compile_features(parallax_perception PUBLIC cxx_std_20)

# The AVX2 kernels: only this file gets -mavx2 -mfma; the dispatcher checks the CPU at run
# time. On aarch64 NEON is baseline, so its file needs no flags.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(parallax_perception PRIVATE kernels/optimised_avx2.cpp kernels/optimised_vnni.cpp
                 kernels/table_lookup_vbmi.cpp)
  set_source_files_properties(kernels/optimised_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  # The VNNI convolution: the same arrangement, for CPUs with AVX-512 VNNI and VBMI.
  set_source_files_properties(kernels/optimised_vnni.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx2;-mfma;-mavx512f;-mavx512vl;-mavx512bw;-mavx512vnni;-mavx512vbmi")
  set_source_files_properties(kernels/table_lookup_vbmi.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512bw;-mavx512vbmi")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  target_sources(parallax_perception PRIVATE kernels/optimised_neon.cpp kernels/neon_conv_s8.cpp)
endif()

# Float decode must round identically on x86-64 and aarch64: no fused multiply-add.
set_source_files_properties(portable_exp.cpp detection_decoder.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off")

# Host-side writer of the model format (allocates): tests, benchmarks, the exporter.
add_library(parallax_perception_writer STATIC model_writer.cpp)
target_link_libraries(parallax_perception_writer PUBLIC parallax_perception)
add_subdirectory(stereo)

# Frame → detections with distances → camera sectors (the perception task's stages, shared
# with the DQN tool's rendered observation). Needs the stereo library.
if(TARGET parallax_stereo)
  add_library(parallax_frame_pipeline STATIC frame_pipeline.cpp)
  target_link_libraries(parallax_frame_pipeline PUBLIC parallax_perception parallax_stereo
                        parallax_control)
endif()
