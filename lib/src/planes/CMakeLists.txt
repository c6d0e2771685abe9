# The CPU backend of the pixel front: reference and optimized implementations,
# both computing through include/zynqtag/pixel.h.
target_sources(zynqtag PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/planes_args.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/planes_reference.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/planes_optimized.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/gray_raw.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/error.cpp)
# The optimized backend is written for the compiler's vectorizer (the pixel
# header's functions are branch-free); -O3 turns it on at every build type.
# tests/planes checks with -fopt-info-vec that the hot loops really vectorize.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/planes_optimized.cpp
  PROPERTIES COMPILE_OPTIONS "-O3")
