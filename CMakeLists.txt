cmake_minimum_required(VERSION 3.16)
project(zynqtag VERSION 0.1.0 LANGUAGES C CXX)

# C++ parts of zynqtag: lib/ (libzynqtag), tools/, tests/. The kernel module,
# device tree and HLS flows are driven by the top-level Makefile.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(ZT_CROSS_ARMHF "cross build for armhf (library and tools only)" OFF)
# armhf: the root of Debian's armhf packages with OpenCV (`make armhf` unpacks it,
# tests/vm/fetch.sh sysroot); without it the cross build has the library,
# zynqtag-track and the test programs, not the programs that read pictures.
set(ZT_ARMHF_SYSROOT "" CACHE PATH "armhf: the sysroot with OpenCV (make armhf sets it)")
option(ZT_WERROR "treat warnings as errors in project code" ON)
# The programs of tools/ (OpenCV); OFF with BUILD_TESTING=OFF builds the library
# alone, which needs neither OpenCV nor GoogleTest (tests/install checks it).
option(ZT_TOOLS "build the command-line programs (tools/)" ON)
if(BUILD_TESTING AND NOT ZT_TOOLS)
  message(FATAL_ERROR "the tests use the programs' libraries: -DBUILD_TESTING=OFF with -DZT_TOOLS=OFF")
endif()

include(GNUInstallDirs)
include(CTest)
include(cmake/sanitize.cmake)

# Warnings for project code only: add zt_warnings to every project target.
add_library(zt_warnings INTERFACE)
target_compile_options(zt_warnings INTERFACE -Wall -Wextra -Wshadow
  -Wnon-virtual-dtor $<$<BOOL:${ZT_WERROR}>:-Werror>)

# The shared definitions: pixel arithmetic, register map, V4L2 uapi.
add_library(zt_shared INTERFACE)
target_include_directories(zt_shared INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/kernel/uapi>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The fuzz build (cmake/sanitize.cmake): the library and the fuzz targets only.
if(ZT_FUZZ)
  find_package(PkgConfig REQUIRED)
  add_subdirectory(lib)
  add_subdirectory(tests/fuzz)
  return()
endif()

# Host-only dependencies (not installed for armhf); OpenCV for armhf from the sysroot.
if(NOT ZT_CROSS_ARMHF)
  if(ZT_TOOLS)
    find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  endif()
  if(BUILD_TESTING)
    find_package(GTest REQUIRED)
  endif()
elseif(ZT_TOOLS AND ZT_ARMHF_SYSROOT)
  include(cmake/armhf-opencv.cmake)
endif()
find_package(PkgConfig REQUIRED)

add_subdirectory(lib)
if(ZT_TOOLS)
  add_subdirectory(tools)
endif()
# The Python module (pybind11), host builds only: Debian's armhf Python is
# not in the cross sysroot.
if(NOT ZT_CROSS_ARMHF)
  add_subdirectory(python)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
