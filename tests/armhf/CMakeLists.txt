# The detector on armhf: zt-detect-scenes is built by both the host build and
# `make armhf` (build-armhf/); the host test renders scenes, runs the host
# program and the armhf one under qemu-arm (user mode) and requires the same
# detections (ids and hamming equal, corners within 1e-3 px: libm's last bits
# may differ between the two C libraries).
add_executable(zt-detect-scenes detect_scenes.cpp)
target_link_libraries(zt-detect-scenes PRIVATE zynqtag zt_warnings)
if(ZT_CROSS_ARMHF)
  return()
endif()
set(ZT_ARMHF_BUILD_DIR ${PROJECT_SOURCE_DIR}/build-armhf CACHE PATH "the `make armhf` build directory")
find_program(ZT_QEMU_ARM qemu-arm)
add_test(NAME armhf.detect_same_as_host COMMAND ${CMAKE_COMMAND}
  -DHOST=$<TARGET_FILE:zt-detect-scenes> -DARM=${ZT_ARMHF_BUILD_DIR}/bin/zt-detect-scenes
  -DARMLIB=${ZT_ARMHF_BUILD_DIR}/lib -DQEMU=${ZT_QEMU_ARM} -DRENDER=$<TARGET_FILE:zynqtag-render>
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scenes -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
set_tests_properties(armhf.detect_same_as_host PROPERTIES LABELS "detect;armhf" TIMEOUT 600)
