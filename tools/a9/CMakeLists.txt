# The A9 cost model's programs (docs/a9-model.md): not user-facing, so they land
# in build*/a9/ rather than bin/. zt-a9-frames is built for the host and for
# armhf (the model runs the armhf one under qemu-arm; the host one checks that
# both find the same tags); zt-a9-prepare needs OpenCV, host only.
add_executable(zt-a9-frames a9_frames.cpp)
target_link_libraries(zt-a9-frames PRIVATE zynqtag zt_warnings)
set_target_properties(zt-a9-frames PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/a9)
if(NOT ZT_CROSS_ARMHF)
  add_executable(zt-a9-prepare a9_prepare.cpp)
  target_link_libraries(zt-a9-prepare PRIVATE zt_warnings ${OpenCV_LIBS})
  target_include_directories(zt-a9-prepare PRIVATE ${OpenCV_INCLUDE_DIRS})
  set_target_properties(zt-a9-prepare PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/a9)
endif()
