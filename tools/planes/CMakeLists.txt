# zynqtag-planes: the pixel front on one image, planes written as pictures
# (OpenCV: for armhf, from the sysroot of `make armhf`).
if(NOT OpenCV_FOUND)
  return()
endif()
add_executable(zynqtag-planes main.cpp)
target_link_libraries(zynqtag-planes PRIVATE zynqtag zt_cli zt_media zt_warnings ${OpenCV_LIBS})
target_include_directories(zynqtag-planes PRIVATE ${OpenCV_INCLUDE_DIRS})
zt_install_program(zynqtag-planes "the zynqtag pixel front (blur, gradient magnitude, theta) on pictures")
