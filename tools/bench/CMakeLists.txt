# zynqtag-bench: every bench_<mode>.cpp in this folder is one mode; modes
# register themselves (ZT_BENCH_MODE), so adding a mode touches only its file.
# It needs OpenCV and libapriltag (for armhf: the sysroot of `make armhf`, and
# libapriltag3:armhf as lib/src/detect links it).
if(NOT OpenCV_FOUND)
  return()
endif()
file(GLOB zt_bench_modes CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(zynqtag-bench bench.cpp ${zt_bench_modes})
target_link_libraries(zynqtag-bench PRIVATE zynqtag zt_cli zt_media zt_warnings ${OpenCV_LIBS})
target_include_directories(zynqtag-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
# Other parts add the libraries their mode needs from their own CMakeLists
# (tools/detect, tools/render and tests/ are configured after this folder):
#   target_link_libraries(zynqtag-bench PRIVATE <their target>)
