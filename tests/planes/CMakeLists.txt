# Tests of the pixel front's one definition and its CPU backends.
if(ZT_CROSS_ARMHF)
  return()
endif()
add_executable(zt_test_planes test_pixel_math.cpp test_backends.cpp test_accuracy_opencv.cpp)
target_link_libraries(zt_test_planes PRIVATE zynqtag zt_warnings GTest::gtest_main ${OpenCV_LIBS})
target_include_directories(zt_test_planes PRIVATE ${OpenCV_INCLUDE_DIRS})
# The exhaustive sweeps run at -O2 even in debug builds: 66.6 million gradient pairs.
target_compile_options(zt_test_planes PRIVATE -O2)
include(GoogleTest)
gtest_discover_tests(zt_test_planes PROPERTIES TIMEOUT 600)

# The optimized backend is "code the compiler provably vectorizes": compile it
# with the vectorizer's report and require every marked loop to be vectorized.
add_test(NAME planes.optimized_loops_vectorize
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorized.sh ${CMAKE_CXX_COMPILER}
          ${PROJECT_SOURCE_DIR}/lib/src/planes/planes_optimized.cpp
          -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/lib/include)
