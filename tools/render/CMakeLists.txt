# zynqtag-render and zt_render, the scene renderer the tests and benches call
# directly; zt_apriltag_ref, libapriltag's detector and pose as the reference;
# zt_pose_eval, the pose evaluation shared by tests/pose and `zynqtag-bench
# pose`. They need libapriltag (the families' bits) and OpenCV (image files,
# blur, solvePnP): for armhf, libapriltag3:armhf as lib/src/detect links it
# (its -dev package cannot be co-installed with the amd64 one, so no
# pkg-config file) and OpenCV from the sysroot of `make armhf`.
if(NOT OpenCV_FOUND)
  return()
endif()
add_library(zt_apriltag INTERFACE)
if(ZT_CROSS_ARMHF)
  target_link_libraries(zt_apriltag INTERFACE ${ZT_APRILTAG_LIB})
else()
  pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)
  target_link_libraries(zt_apriltag INTERFACE PkgConfig::APRILTAG)
endif()
add_library(zt_render STATIC render.cpp families.cpp truth_json.cpp)
target_include_directories(zt_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(zt_render PUBLIC zynqtag zt_apriltag
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs zt_warnings)
add_executable(zynqtag-render main.cpp)
target_link_libraries(zynqtag-render PRIVATE zt_render zt_cli zt_warnings)

add_library(zt_apriltag_ref STATIC apriltag_ref.cpp)
target_link_libraries(zt_apriltag_ref PUBLIC zt_render PRIVATE opencv_core opencv_imgproc
  zt_warnings)

# zt_image_sets: the real frames of ../shared/real and the degraded rendered
# sets, with the matching rules, for `zynqtag-bench real` and tests/detect.
add_library(zt_image_sets STATIC image_sets.cpp)
target_link_libraries(zt_image_sets PUBLIC zt_render PRIVATE opencv_core opencv_imgproc
  opencv_imgcodecs zt_warnings)
target_compile_definitions(zt_image_sets PRIVATE
  ZT_REAL_DIR="${PROJECT_SOURCE_DIR}/../shared/real"
  ZT_NEGATIVES_DIR="${CMAKE_BINARY_DIR}/negatives")

add_library(zt_pose_eval STATIC pose_eval.cpp)
target_link_libraries(zt_pose_eval PUBLIC zt_apriltag_ref zynqtag
  PRIVATE opencv_core opencv_calib3d zt_warnings)

if(TARGET zynqtag-bench)
  target_link_libraries(zynqtag-bench PRIVATE zt_pose_eval zt_image_sets)
endif()
if(TARGET zynqtag-bench)
  target_compile_definitions(zynqtag-bench PRIVATE
    ZT_THESIS_CASES="${PROJECT_SOURCE_DIR}/tests/pose/thesis_cases.txt")
  target_link_libraries(zynqtag-bench PRIVATE opencv_calib3d)
endif()
