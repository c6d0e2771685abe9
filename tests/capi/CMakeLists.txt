# The detection and pose C API (zynqtag.h) compiled as C, on a rendered scene:
# detections, tag and bundle poses against the renderer's truth, the
# struct_size rules, errors as status codes.
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(zt_test_c_detect test_c_detect.c)
target_link_libraries(zt_test_c_detect PRIVATE zynqtag m)
target_compile_options(zt_test_c_detect PRIVATE -std=c99 -Wall -Wextra -Wshadow -Werror)
add_test(NAME capi.detect_pose COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_c_detect.sh
  $<TARGET_FILE:zynqtag-render> $<TARGET_FILE:zt_test_c_detect> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(capi.detect_pose PROPERTIES LABELS "capi;asan"
  PASS_REGULAR_EXPRESSION "PASS: detection and pose C API")
add_dependencies(zt_asan_tests zt_test_c_detect zynqtag-render)
