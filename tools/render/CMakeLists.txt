# zynqtag-render and zt_render, the scene renderer the tests and benches call
# directly. Host only: it needs libapriltag (the families' bits) and OpenCV
# (image files, blur), neither of which is installed for armhf.
if(ZT_CROSS_ARMHF)
  return()
endif()
pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)
add_library(zt_render STATIC render.cpp families.cpp truth_json.cpp)
target_include_directories(zt_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(zt_render PUBLIC zynqtag PkgConfig::APRILTAG
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs zt_warnings)
add_executable(zynqtag-render main.cpp)
target_link_libraries(zynqtag-render PRIVATE zt_render zt_warnings)
