# libFuzzer target over the detector, built with clang (-fsanitize=fuzzer,
# address, undefined) from the library's detector and CPU-planes sources, and
# run briefly by ctest. Host only; skipped when clang is missing.
if(ZT_CROSS_ARMHF)
  return()
endif()
find_program(ZT_CLANGXX NAMES clang++ clang++-14)
if(NOT ZT_CLANGXX)
  message(WARNING "clang++ not found: the detector fuzz test is not built")
  return()
endif()
file(GLOB zt_fuzz_lib_sources CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/lib/src/detect/*.cpp
  ${PROJECT_SOURCE_DIR}/lib/src/planes/*.cpp)
set(zt_fuzz_bin ${CMAKE_BINARY_DIR}/bin/zt-fuzz-detect)
add_custom_command(OUTPUT ${zt_fuzz_bin}
  COMMAND ${ZT_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -pthread
    -I${PROJECT_SOURCE_DIR}/lib/include -I${PROJECT_SOURCE_DIR}/lib/src
    -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/kernel/uapi
    -isystem /usr/include/apriltag
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_detect.cpp ${zt_fuzz_lib_sources}
    -lapriltag -o ${zt_fuzz_bin}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_detect.cpp ${zt_fuzz_lib_sources}
  COMMENT "Building the detector fuzz target with clang (libFuzzer)"
  VERBATIM)
add_custom_target(zt-fuzz-detect ALL DEPENDS ${zt_fuzz_bin})
# 20 s of fuzzing; any input taking over 10 s fails (no unbounded time).
add_test(NAME fuzz.detect
  COMMAND ${zt_fuzz_bin} -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -seed=1
    -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/)
set_tests_properties(fuzz.detect PROPERTIES LABELS "detect;fuzz" TIMEOUT 120)
