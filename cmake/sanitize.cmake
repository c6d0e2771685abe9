# Sanitizer and fuzzing builds (mk/sanitize.mk drives them; docs/testing.md).
#
#   -DZT_SANITIZE=address,undefined   every target with ASan + UBSan (build/asan)
#   -DZT_SANITIZE=thread              every target with TSan (build/tsan)
#   -DZT_FUZZ=ON                      clang only: the library instrumented for
#                                     libFuzzer (+ ASan, UBSan) and the fuzz
#                                     targets of tests/fuzz, nothing else
#                                     (build/fuzz, made by the fuzz.build test)
# A sanitizer report ends the process with an error (-fno-sanitize-recover=all),
# so a test with a report fails. Host builds only.
set(ZT_SANITIZE "" CACHE STRING "build with -fsanitize=<list>, e.g. address,undefined or thread")
option(ZT_FUZZ "build the libFuzzer targets of tests/fuzz (clang) instead of the project" OFF)

if(ZT_SANITIZE AND ZT_FUZZ)
  message(FATAL_ERROR "ZT_SANITIZE and ZT_FUZZ are separate builds: give one")
endif()
if(ZT_SANITIZE OR ZT_FUZZ)
  if(ZT_CROSS_ARMHF)
    message(FATAL_ERROR "sanitizer and fuzz builds are host builds")
  endif()
  # frame pointers and line tables for readable reports
  add_compile_options(-fno-omit-frame-pointer -g1)
endif()
if(ZT_SANITIZE)
  add_compile_options(-fsanitize=${ZT_SANITIZE} -fno-sanitize-recover=all)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's manual: sanitizers raise the rate of false -Wmaybe-uninitialized
    # warnings (here in libstdc++'s <regex> at -O1). Every other warning stays
    # an error; the plain build keeps this one too.
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=${ZT_SANITIZE})
  message(STATUS "zynqtag: sanitizers ${ZT_SANITIZE}")
endif()
if(ZT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ZT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
