# firmware/perception/stereo: stereo depth (library parallax_stereo): calibration +
# rectification (cv::remap), the census block matcher, per-box distances, the dense coarse
# obstacle band, the sector fusion and the occupancy grid's readings
# (camera_readings.hpp). OpenCV core + imgproc only.
#
# Wire in with (from firmware/perception/CMakeLists.txt or firmware/CMakeLists.txt):
#   add_subdirectory(stereo)        # or add_subdirectory(perception/stereo)
#
# Finding OpenCV: on the host, find_package(OpenCV COMPONENTS core imgproc). In a cross
# build (and whenever the config package is absent) it falls back to find_path/find_library
# for opencv4/opencv2/core.hpp, opencv_core and opencv_imgproc, which find Debian's arm64
# multiarch packages (libopencv-core-dev:arm64, libopencv-imgproc-dev:arm64) under
# /usr/lib/aarch64-linux-gnu without needing libopencv-dev:arm64's OpenCVConfig.cmake.
# If neither works the library is skipped with a warning (the tests check TARGET
# parallax_stereo), so a cross build without those packages still configures.
get_filename_component(PARALLAX_STEREO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)

if(NOT TARGET parallax::opencv_core_imgproc)
  set(_pstereo_cv_ok OFF)
  if(NOT CMAKE_CROSSCOMPILING)
    find_package(OpenCV 4 QUIET COMPONENTS core imgproc)
    if(OpenCV_FOUND)
      add_library(parallax::opencv_core_imgproc INTERFACE IMPORTED)
      target_link_libraries(parallax::opencv_core_imgproc INTERFACE opencv_core opencv_imgproc)
      target_include_directories(parallax::opencv_core_imgproc INTERFACE ${OpenCV_INCLUDE_DIRS})
      set(_pstereo_cv_ok ON)
    endif()
  endif()
  if(NOT _pstereo_cv_ok)
    find_path(PARALLAX_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
    find_library(PARALLAX_OPENCV_CORE_LIBRARY opencv_core)
    find_library(PARALLAX_OPENCV_IMGPROC_LIBRARY opencv_imgproc)
    if(PARALLAX_OPENCV_INCLUDE_DIR AND PARALLAX_OPENCV_CORE_LIBRARY AND PARALLAX_OPENCV_IMGPROC_LIBRARY)
      add_library(parallax::opencv_core_imgproc INTERFACE IMPORTED)
      target_link_libraries(parallax::opencv_core_imgproc INTERFACE
                            ${PARALLAX_OPENCV_IMGPROC_LIBRARY} ${PARALLAX_OPENCV_CORE_LIBRARY})
      target_include_directories(parallax::opencv_core_imgproc INTERFACE
                                 ${PARALLAX_OPENCV_INCLUDE_DIR})
      set(_pstereo_cv_ok ON)
    endif()
  endif()
  if(NOT _pstereo_cv_ok)
    message(WARNING "parallax_stereo skipped: OpenCV core/imgproc not found for "
                    "${CMAKE_SYSTEM_PROCESSOR}. For aarch64 install "
                    "libopencv-core-dev:arm64 libopencv-imgproc-dev:arm64.")
    return()
  endif()
endif()

add_library(parallax_stereo STATIC
  census_matcher.cpp
  census_neon.cpp
  calibration.cpp
  box_occlusion.cpp
  stereo_depth.cpp
  camera_readings.cpp)
target_include_directories(parallax_stereo PUBLIC ${PARALLAX_STEREO_ROOT})
target_compile_features(parallax_stereo PUBLIC cxx_std_20)
target_link_libraries(parallax_stereo PUBLIC parallax::opencv_core_imgproc)
# The sector fusion uses the state builder's SectorAccumulator, the grid's readings
# mapping::CameraReadings (both resolved at generate time).
target_link_libraries(parallax_stereo PUBLIC parallax_control parallax_config parallax_mapping)

# The matcher's loops need -O3 to vectorise (measured on Cones: 29 ms at -O3 vs 75 ms at
# -O2) and popcnt; on x86-64 it is built for x86-64-v2 (SSE4.2 + POPCNT, every x86 CPU
# since 2009). aarch64: NEON and CNT are baseline, nothing to add.
set_source_files_properties(census_matcher.cpp census_neon.cpp PROPERTIES COMPILE_OPTIONS "-O3")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  option(PARALLAX_STEREO_X86_64_V2 "Build the stereo matcher for x86-64-v2 (POPCNT, SSE4.2)" ON)
  if(PARALLAX_STEREO_X86_64_V2)
    set_source_files_properties(census_matcher.cpp PROPERTIES COMPILE_OPTIONS "-O3;-march=x86-64-v2")
  endif()
  # The AVX2 census and costs: only this file gets -mavx2; the matcher checks the CPU at
  # run time (__builtin_cpu_supports) and keeps the scalar path for CPUs without it.
  # The costs with AVX-512's byte popcount get a file of their own with those flags, called
  # only when the CPU has AVX512BW, AVX512VL and AVX512_BITALG; so are the AVX-512 window sums
  # and winner selection (census_x86_avx512_select.cpp), the same flags.
  target_sources(parallax_stereo PRIVATE census_x86_avx2.cpp census_x86_avx512.cpp
                 census_x86_avx512_select.cpp remap_avx2.cpp)
  # The rectifier's AVX2 rows, the same arrangement (calibration.cpp checks the CPU).
  set_source_files_properties(remap_avx2.cpp PROPERTIES COMPILE_OPTIONS "-O3;-mavx2")
  set_source_files_properties(census_x86_avx2.cpp PROPERTIES COMPILE_OPTIONS "-O3;-mavx2")
  set_source_files_properties(census_x86_avx512.cpp census_x86_avx512_select.cpp
                              PROPERTIES COMPILE_OPTIONS
                              "-O3;-mavx2;-mavx512f;-mavx512bw;-mavx512vl;-mavx512bitalg")
endif()
