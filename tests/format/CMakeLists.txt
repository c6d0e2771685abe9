# C++ (and the library's C header) follow the repo's .clang-format. Kernel code
# keeps the kernel's style (checked by checkpatch in make kernel-check), and
# include/zynqtag/*.h, shared with the kernel, follows the kernel's style too.
if(ZT_CROSS_ARMHF)
  return()
endif()
find_program(ZT_CLANG_FORMAT clang-format REQUIRED)
add_test(NAME format.clang_format
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${ZT_CLANG_FORMAT}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
