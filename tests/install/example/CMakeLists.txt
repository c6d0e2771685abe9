# An integrator's program built against an installed libzynqtag, outside the
# source tree: find_package(zynqtag) by default, pkg-config with
# -DEXAMPLE_USE_PKGCONFIG=ON.
cmake_minimum_required(VERSION 3.16)
project(zynqtag_example LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(EXAMPLE_USE_PKGCONFIG "use pkg-config instead of the CMake package" OFF)

if(EXAMPLE_USE_PKGCONFIG)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(ZYNQTAG REQUIRED IMPORTED_TARGET zynqtag)
  set(zt_target PkgConfig::ZYNQTAG)
  message(STATUS "zynqtag ${ZYNQTAG_VERSION} from pkg-config: ${ZYNQTAG_LIBRARY_DIRS}")
else()
  find_package(zynqtag 0.1 REQUIRED)
  set(zt_target zynqtag::zynqtag)
  message(STATUS "zynqtag ${zynqtag_VERSION} from ${zynqtag_DIR}")
endif()

add_executable(example_cpp example.cpp)
target_link_libraries(example_cpp PRIVATE ${zt_target})
add_executable(example_c example.c)
target_link_libraries(example_c PRIVATE ${zt_target})
