# libFuzzer targets for every parser of outside input, plus the detector and
# the C API's argument checks (docs/testing.md):
#   calib     OpenCV calibration YAML/XML      zt::parse_opencv_calibration
#   bundle    bundle layout files               zt::parse_bundle
#   camera    --camera strings                  zt::CameraModel::parse
#   gray_raw  --gray-raw WxH and the raw bytes  zt::read_gray_raw
#   c_api     the C API's argument checks       zynqtag.h on the CPU backend
#   detect    images and planes                 zt::Detector
#   jpeg      camera MJPEG / JPEG frames        zt::JpegGrayDecoder
# Each runs a fixed number of inputs (-runs) from its committed seed corpus
# (corpus/<target>/) with a fixed seed, so the result does not depend on the
# machine's speed. Host only.
#
# The targets need clang (libFuzzer): the test fuzz.build configures and builds
# a second, clang build of the library and the targets in build/fuzz/
# (-DZT_FUZZ=ON, cmake/sanitize.cmake: libFuzzer + ASan + UBSan); the fuzz.*
# tests need it (a ctest fixture). Without clang every fuzz test is reported
# as skipped (exit 77).
set(zt_fuzz_targets calib bundle camera gray_raw c_api detect jpeg)

if(ZT_FUZZ)
  # ---- inside the fuzz build: the targets themselves
  foreach(t ${zt_fuzz_targets})
    add_executable(zt-fuzz-${t} fuzz_${t}.cpp)
    target_link_libraries(zt-fuzz-${t} PRIVATE zynqtag zt_warnings)
    target_link_options(zt-fuzz-${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  list(TRANSFORM zt_fuzz_targets PREPEND zt-fuzz- OUTPUT_VARIABLE zt_fuzz_exes)
  add_custom_target(zt-fuzz DEPENDS ${zt_fuzz_exes})
  return()
endif()
if(ZT_CROSS_ARMHF OR ZT_SANITIZE)
  return()
endif()

# inputs per target: a few seconds each on one core of the 2-core CI machine
# (detect runs whole detections: 1000 inputs take 5 to 25 s there)
set(zt_fuzz_runs_calib 30000)
set(zt_fuzz_runs_bundle 30000)
set(zt_fuzz_runs_camera 30000)
set(zt_fuzz_runs_gray_raw 5000)
set(zt_fuzz_runs_c_api 5000)
set(zt_fuzz_runs_detect 1000)
set(zt_fuzz_max_len_detect 16400)  # the 128x128 tag seeds
set(zt_fuzz_runs_jpeg 20000)
set(zt_fuzz_max_len_jpeg 2048)  # the 64x48 seeds (colour, gray, truncated)

find_program(ZT_CLANGXX NAMES clang++ clang++-14)
find_program(ZT_CLANG NAMES clang clang-14)
if(NOT ZT_CLANGXX OR NOT ZT_CLANG OR NOT EXISTS "${ZT_CLANGXX}" OR NOT EXISTS "${ZT_CLANG}")
  message(STATUS "clang not found: the fuzz tests are reported as skipped (scripts/setup.sh installs clang)")
  foreach(t ${zt_fuzz_targets})
    add_test(NAME fuzz.${t} COMMAND sh -c "echo 'SKIP: clang not found, fuzz target ${t} not built'; exit 77")
    set_tests_properties(fuzz.${t} PROPERTIES SKIP_RETURN_CODE 77 LABELS fuzz)
  endforeach()
  return()
endif()

set(ZT_FUZZ_DIR ${CMAKE_BINARY_DIR}/fuzz)
add_test(NAME fuzz.build COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_fuzz.sh ${CMAKE_COMMAND}
  ${PROJECT_SOURCE_DIR} ${ZT_FUZZ_DIR} ${ZT_CLANG} ${ZT_CLANGXX} "${CMAKE_CXX_COMPILER_LAUNCHER}")
set_tests_properties(fuzz.build PROPERTIES FIXTURES_SETUP zt_fuzz_build LABELS fuzz
  TIMEOUT 3600)
foreach(t ${zt_fuzz_targets})
  if(NOT DEFINED zt_fuzz_max_len_${t})
    set(zt_fuzz_max_len_${t} 1024)
  endif()
  add_test(NAME fuzz.${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh
    ${ZT_FUZZ_DIR}/bin/zt-fuzz-${t} ${zt_fuzz_runs_${t}} ${zt_fuzz_max_len_${t}}
    ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_BINARY_DIR}/${t})
  set_tests_properties(fuzz.${t} PROPERTIES FIXTURES_REQUIRED zt_fuzz_build LABELS fuzz
    TIMEOUT 300)
endforeach()
