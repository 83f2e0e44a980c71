# Sanitizer and fuzzing builds (tests/SANITIZERS.md, tests/fuzz/README.md). At most one of:
#   PARALLAX_SANITIZE  AddressSanitizer + UndefinedBehaviorSanitizer on everything (preset asan)
#   PARALLAX_TSAN      ThreadSanitizer on everything (preset tsan)
#   PARALLAX_FUZZ      clang only: libraries with -fsanitize=fuzzer-no-link,address,undefined,
#                      the libFuzzer harnesses of tests/fuzz linked with -fsanitize=fuzzer
#                      (preset fuzz; only hal/, firmware/ and sim_hal/ are configured)
# Every one defines PARALLAX_SANITIZED, which switches firmware/core/heap_monitor from
# replacing malloc (which would bypass the sanitizer's allocator) to the sanitizers'
# allocation hooks. A sanitizer report is always fatal: a test or fuzz run that triggers
# one fails.
option(PARALLAX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PARALLAX_TSAN "Build with ThreadSanitizer" OFF)
option(PARALLAX_FUZZ "Build only the libFuzzer harnesses (tests/fuzz); needs clang" OFF)

set(_parallax_sanitizer_modes 0)
foreach(_mode PARALLAX_SANITIZE PARALLAX_TSAN PARALLAX_FUZZ)
  if(${_mode})
    math(EXPR _parallax_sanitizer_modes "${_parallax_sanitizer_modes} + 1")
  endif()
endforeach()
if(_parallax_sanitizer_modes GREATER 1)
  message(FATAL_ERROR "PARALLAX_SANITIZE, PARALLAX_TSAN and PARALLAX_FUZZ exclude each other")
endif()

if(PARALLAX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(PARALLAX_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(PARALLAX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PARALLAX_FUZZ needs clang (libFuzzer); configure with the fuzz preset "
                        "or -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Every library gets coverage instrumentation and ASan/UBSan; only the harnesses link
  # libFuzzer's main (tests/fuzz/CMakeLists.txt adds -fsanitize=fuzzer to them).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  set(PARALLAX_BUILD_TESTS OFF)
  set(PARALLAX_BUILD_BENCH OFF)
  set(PARALLAX_WITH_DDS OFF)
endif()
if(_parallax_sanitizer_modes GREATER 0)
  add_compile_definitions(PARALLAX_SANITIZED=1)
  set(PARALLAX_STATIC_VM_TESTS OFF)
endif()
