# The HLS core proven without the Xilinx tools: its C simulation (the top function
# compiled by g++ against the project's stand-ins for hls::stream and ap_uint,
# compared bit for bit with the CPU reference) and the register-map agreement
# check between the HLS source's s_axilite pragmas and include/zynqtag/regs.h.
# `make hls-csim` runs only these (ctest label "hls"). Host only.
if(ZT_CROSS_ARMHF)
  return()
endif()

find_package(apriltag CONFIG REQUIRED)

# The HLS source carries `#pragma HLS ...` and loop labels for Vitis HLS; g++
# does not know those pragmas and sees the labels as unused. Linked after
# zt_warnings so these two switches win over its -Wall; every other warning of
# zt_warnings stays an error in the HLS code too.
add_library(zt_hls_pragmas INTERFACE)
target_compile_options(zt_hls_pragmas INTERFACE -Wno-unknown-pragmas -Wno-unused-label)

# The core as plain C++ (csim build). Optimized at every build type: the
# largest frame runs 4 million pixels through every stage.
add_library(zt_hls_core STATIC ${PROJECT_SOURCE_DIR}/hls/zt_core.cpp)
target_include_directories(zt_hls_core PUBLIC ${PROJECT_SOURCE_DIR}/hls)
target_link_libraries(zt_hls_core PUBLIC zt_shared PRIVATE zt_warnings zt_hls_pragmas)
target_compile_options(zt_hls_core PRIVATE -O2)

# Vitis HLS synthesizes the core as C++14 (run_hls.tcl): build it that way too,
# so a C++17-only construct in hls/ breaks the build here, not in synthesis.
add_library(zt_hls_core_cxx14 OBJECT ${PROJECT_SOURCE_DIR}/hls/zt_core.cpp)
set_target_properties(zt_hls_core_cxx14 PROPERTIES CXX_STANDARD 14)
target_include_directories(zt_hls_core_cxx14 PRIVATE ${PROJECT_SOURCE_DIR}/hls)
target_link_libraries(zt_hls_core_cxx14 PRIVATE zt_shared zt_warnings zt_hls_pragmas)

# The testbench is C++14, as Vitis HLS's csim compiles it; it reaches the C++17
# reference and renderer only through tb_bridge.hpp (tb_bridge.cpp is C++17).
add_library(zt_hls_tb_bridge STATIC tb_bridge.cpp)
target_include_directories(zt_hls_tb_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(zt_hls_tb_bridge PUBLIC zt_shared PRIVATE zynqtag zt_render zt_warnings)
target_compile_definitions(zt_hls_tb_bridge PUBLIC ZT_TB_RENDER=1)

add_executable(zt_hls_csim zt_core_tb.cpp)
set_target_properties(zt_hls_csim PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS OFF)
target_link_libraries(zt_hls_csim PRIVATE zt_hls_core zt_hls_tb_bridge apriltag::apriltag
                      zt_warnings zt_hls_pragmas)
target_compile_options(zt_hls_csim PRIVATE -O2)
target_compile_definitions(zt_hls_csim PRIVATE
                           ZT_HLS_SOURCE="${PROJECT_SOURCE_DIR}/hls/zt_core.cpp")

# Two entries so ctest -j2 runs the two 2048x2048 frames beside the rest.
add_test(NAME hls.csim COMMAND zt_hls_csim --skip max)
add_test(NAME hls.csim_max_frame COMMAND zt_hls_csim --only max)
# The co-simulation set (what run_hls.tcl's cosim runs), as C simulation.
add_test(NAME hls.csim_cosim_set COMMAND zt_hls_csim --quick)
# DATAFLOW with every process in its own thread over FIFOs of the STREAM
# pragmas' depths (deadlock detector armed): the depths are proven sufficient.
# And with every FIFO 1 deep: the process graph needs no depth at all.
add_test(NAME hls.csim_threaded COMMAND zt_hls_csim --threaded --quick)
add_test(NAME hls.csim_threaded_640x480
  COMMAND zt_hls_csim --threaded --only "scene 640x480 sigma" --only "render 640x480")
add_test(NAME hls.csim_fifo_depth_1
  COMMAND zt_hls_csim --fifo-depth 1 --only "random 23x19" --only "random 97x61"
          --only "planes 5 canary" --only "impulses")
set_tests_properties(hls.csim hls.csim_max_frame hls.csim_threaded_640x480
  PROPERTIES LABELS hls TIMEOUT 900)
# Under sanitizers the co-simulation set (every stage of the core, sequential
# and threaded) and the 1-deep FIFOs; the threads under TSan too. hls.csim and
# the larger frames run the same code over more pixels, for minutes.
set_tests_properties(hls.csim_cosim_set PROPERTIES LABELS "hls;asan" TIMEOUT 900)
set_tests_properties(hls.csim_threaded hls.csim_fifo_depth_1
  PROPERTIES LABELS "hls;asan;tsan" TIMEOUT 900)
add_dependencies(zt_asan_tests zt_hls_csim)
add_dependencies(zt_tsan_tests zt_hls_csim)

# The stand-ins declare what Xilinx's C simulation headers declare: the probe
# prints every observable declaration and behaviour; its output must equal
# hls_decls.expected, the same facts written down from Xilinx's open-source
# hls_stream.h, ap_int.h and ap_int_base.h (Xilinx/HLS_arbitrary_Precision_Types).
add_executable(zt_hls_decls_standins hls_decls_probe.cpp)
set_target_properties(zt_hls_decls_standins PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS OFF)
target_include_directories(zt_hls_decls_standins PRIVATE ${PROJECT_SOURCE_DIR}/hls)
target_compile_definitions(zt_hls_decls_standins PRIVATE ZT_PROBE_STANDINS=1)
target_link_libraries(zt_hls_decls_standins PRIVATE zt_warnings)
add_test(NAME hls.standins_declare_as_xilinx
  COMMAND ${CMAKE_COMMAND} -DPROBE=$<TARGET_FILE:zt_hls_decls_standins>
          -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/hls_decls.expected
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/hls_decls_standins.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_probe.cmake)
set_tests_properties(hls.standins_declare_as_xilinx PROPERTIES LABELS hls TIMEOUT 60)

# With Xilinx's own headers: the whole C simulation built against them instead
# of the stand-ins. ZT_XILINX_HLS_INCLUDE=<a checkout of
# Xilinx/HLS_arbitrary_Precision_Types>/include, the open-source headers the
# record was written from, also runs the probe against them, whose output must
# equal the record. Without it, $XILINX_HLS/include of a Vitis HLS installation
# is used for the C simulation only: Vitis's own headers are a later version,
# whose declarations may legitimately differ from the record (the probe still
# runs as zt_hls_decls_xilinx, to compare by hand).
set(ZT_XILINX_HLS_INCLUDE "" CACHE PATH
    "Xilinx/HLS_arbitrary_Precision_Types/include (default for the csim: $XILINX_HLS/include)")
set(zt_xilinx_record_check FALSE)
if(ZT_XILINX_HLS_INCLUDE)
  # Asked for by name: a wrong path is an error, not a quiet skip.
  foreach(zt_header hls_stream.h ap_int.h)
    if(NOT EXISTS "${ZT_XILINX_HLS_INCLUDE}/${zt_header}")
      message(FATAL_ERROR "ZT_XILINX_HLS_INCLUDE=${ZT_XILINX_HLS_INCLUDE} has no ${zt_header}: "
                          "give the include/ directory of a checkout of "
                          "Xilinx/HLS_arbitrary_Precision_Types (or clear it)")
    endif()
  endforeach()
  set(zt_xilinx_record_check TRUE)
elseif(DEFINED ENV{XILINX_HLS})
  set(ZT_XILINX_HLS_INCLUDE "$ENV{XILINX_HLS}/include")
endif()
if(ZT_XILINX_HLS_INCLUDE AND EXISTS "${ZT_XILINX_HLS_INCLUDE}/hls_stream.h")
  # The headers as they are first. The open-source snapshot the record was
  # written from does not compile with g++ as it is: it declares assignments
  # from `half` without declaring `half` (xilinx_half_prelude.hpp says how).
  # Only headers that fail alone and compile with that prelude get it; a Vitis
  # installation (hls_half.h) compiles alone and never does.
  include(CheckCXXSourceCompiles)
  set(zt_xilinx_check_src
      "#include <ap_int.h>\n#include <hls_stream.h>\nint main() { ap_uint<12> a = 4097; hls::stream<int> s; s.write(a.to_uint()); return s.read() - 1; }\n")
  set(zt_xilinx_half_prelude ${CMAKE_CURRENT_SOURCE_DIR}/xilinx_half_prelude.hpp)
  set(CMAKE_REQUIRED_QUIET TRUE)
  set(CMAKE_REQUIRED_FLAGS "-std=c++14 -isystem ${ZT_XILINX_HLS_INCLUDE}")
  unset(ZT_XILINX_HEADERS_COMPILE CACHE)
  check_cxx_source_compiles("${zt_xilinx_check_src}" ZT_XILINX_HEADERS_COMPILE)
  set(zt_xilinx_prelude_option "")
  if(NOT ZT_XILINX_HEADERS_COMPILE)
    set(CMAKE_REQUIRED_FLAGS "${CMAKE_REQUIRED_FLAGS} -include ${zt_xilinx_half_prelude}")
    unset(ZT_XILINX_HEADERS_COMPILE_WITH_HALF CACHE)
    check_cxx_source_compiles("${zt_xilinx_check_src}" ZT_XILINX_HEADERS_COMPILE_WITH_HALF)
    if(NOT ZT_XILINX_HEADERS_COMPILE_WITH_HALF)
      message(FATAL_ERROR "Xilinx's headers in ${ZT_XILINX_HLS_INCLUDE} do not compile "
                          "(#include <ap_int.h> and <hls_stream.h>, -std=c++14), not even "
                          "with ${zt_xilinx_half_prelude}")
    endif()
    set(zt_xilinx_prelude_option "SHELL:-include ${zt_xilinx_half_prelude}")
    message(STATUS "Xilinx's headers in ${ZT_XILINX_HLS_INCLUDE} use `half` without declaring "
                   "it: built with tests/hls/xilinx_half_prelude.hpp")
  endif()
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_QUIET)

  # Xilinx's headers are third-party code: included as system headers, so the
  # project's warning flags apply to the project's code only.
  add_executable(zt_hls_decls_xilinx hls_decls_probe.cpp)
  set_target_properties(zt_hls_decls_xilinx PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS OFF)
  target_include_directories(zt_hls_decls_xilinx SYSTEM PRIVATE ${ZT_XILINX_HLS_INCLUDE})
  target_compile_options(zt_hls_decls_xilinx PRIVATE ${zt_xilinx_prelude_option})
  target_link_libraries(zt_hls_decls_xilinx PRIVATE zt_warnings)
  if(zt_xilinx_record_check)
    add_test(NAME hls.xilinx_headers_declare_as_recorded
      COMMAND ${CMAKE_COMMAND} -DPROBE=$<TARGET_FILE:zt_hls_decls_xilinx>
              -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/hls_decls.expected
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/hls_decls_xilinx.txt
              -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_probe.cmake)
    set_tests_properties(hls.xilinx_headers_declare_as_recorded
      PROPERTIES LABELS hls TIMEOUT 60)
  else()
    add_test(NAME hls.xilinx_headers_declare_as_recorded COMMAND ${CMAKE_COMMAND} -E echo
      "Vitis's headers are not the recorded version: compare zt_hls_decls_xilinx by hand")
    set_tests_properties(hls.xilinx_headers_declare_as_recorded
      PROPERTIES LABELS hls DISABLED TRUE)
  endif()

  add_executable(zt_hls_csim_xilinx zt_core_tb.cpp ${PROJECT_SOURCE_DIR}/hls/zt_core.cpp)
  set_target_properties(zt_hls_csim_xilinx PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS OFF)
  target_include_directories(zt_hls_csim_xilinx SYSTEM BEFORE PRIVATE ${ZT_XILINX_HLS_INCLUDE})
  target_include_directories(zt_hls_csim_xilinx PRIVATE ${PROJECT_SOURCE_DIR}/hls)
  target_compile_options(zt_hls_csim_xilinx PRIVATE ${zt_xilinx_prelude_option})
  # Xilinx's C model reads an uninitialized word: hls::stream<T>::read()
  # default-constructs its element, and ap_private's default constructor runs
  # clearUnusedBits() on its own indeterminate value (then the element is
  # assigned). g++ reports it after inlining into the core's stream reads, past
  # the system-header exemption. Only this diagnostic, only in this target: the
  # same core source builds with every zt_warnings error against the stand-ins.
  target_compile_options(zt_hls_csim_xilinx PRIVATE -Wno-error=maybe-uninitialized
                         -Wno-maybe-uninitialized)
  target_link_libraries(zt_hls_csim_xilinx PRIVATE zt_shared zt_hls_tb_bridge
                        apriltag::apriltag zt_warnings zt_hls_pragmas)
  target_compile_options(zt_hls_csim_xilinx PRIVATE -O2)
  # The same cases and the same bit-exact comparison as hls.csim and
  # hls.csim_max_frame.
  add_test(NAME hls.csim_xilinx_headers COMMAND zt_hls_csim_xilinx --skip max)
  add_test(NAME hls.csim_xilinx_headers_max_frame COMMAND zt_hls_csim_xilinx --only max)
  set_tests_properties(hls.csim_xilinx_headers hls.csim_xilinx_headers_max_frame
    PROPERTIES LABELS hls TIMEOUT 900)
else()
  # Listed as not run (disabled), never as passed.
  foreach(zt_test hls.csim_xilinx_headers hls.csim_xilinx_headers_max_frame
          hls.xilinx_headers_declare_as_recorded)
    add_test(NAME ${zt_test} COMMAND ${CMAKE_COMMAND} -E echo
      "Xilinx's headers are not installed (XILINX_HLS unset, ZT_XILINX_HLS_INCLUDE empty): skipped")
    set_tests_properties(${zt_test} PROPERTIES LABELS hls DISABLED TRUE)
  endforeach()
endif()

# The stand-ins behave as the Xilinx types in what the core relies on.
add_executable(zt_hls_standin_test standin_test.cpp)
target_link_libraries(zt_hls_standin_test PRIVATE zt_hls_core GTest::gtest_main zt_warnings
                      zt_hls_pragmas)
add_test(NAME hls.standins COMMAND zt_hls_standin_test)
set_tests_properties(hls.standins PROPERTIES LABELS "hls;asan" TIMEOUT 60)
add_dependencies(zt_asan_tests zt_hls_standin_test)

# Register map: the real sources must agree; the self-test proves the check
# catches every kind of disagreement (altered copies of the same sources).
add_executable(zt_hls_regmap_check regmap_check.cpp)
target_link_libraries(zt_hls_regmap_check PRIVATE zt_shared zt_warnings)
set(ZT_HLS_REGMAP_FILES
  --hls ${PROJECT_SOURCE_DIR}/hls/zt_core.cpp
  --regs ${PROJECT_SOURCE_DIR}/include/zynqtag/regs.h
  --tcl ${PROJECT_SOURCE_DIR}/hls/run_hls.tcl)
add_test(NAME hls.regmap COMMAND zt_hls_regmap_check ${ZT_HLS_REGMAP_FILES})
add_test(NAME hls.regmap_selftest COMMAND zt_hls_regmap_check --self-test ${ZT_HLS_REGMAP_FILES})
# And once from outside the program: a copy of the HLS source with one offset
# moved must make the check fail.
add_test(NAME hls.regmap_catches_altered_copy
  COMMAND ${CMAKE_COMMAND} -DCHECK=$<TARGET_FILE:zt_hls_regmap_check>
          -DHLS=${PROJECT_SOURCE_DIR}/hls/zt_core.cpp
          -DREGS=${PROJECT_SOURCE_DIR}/include/zynqtag/regs.h
          -DTCL=${PROJECT_SOURCE_DIR}/hls/run_hls.tcl
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/zt_core_altered.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/regmap_altered.cmake)
set_tests_properties(hls.regmap hls.regmap_selftest hls.regmap_catches_altered_copy
  PROPERTIES LABELS hls TIMEOUT 60)
set_tests_properties(hls.regmap hls.regmap_selftest PROPERTIES LABELS "hls;asan")
add_dependencies(zt_asan_tests zt_hls_regmap_check)

# The Xilinx flows, dry-run in plain tclsh with recording stand-ins for the tool
# commands (parts, clocks, steps, block-design wiring and addresses, names).
find_program(ZT_TCLSH NAMES tclsh tclsh8.6)
if(ZT_TCLSH)
  add_test(NAME hls.tcl_flow_dry_run
    COMMAND ${CMAKE_COMMAND} -DTCLSH=${ZT_TCLSH} -DCXX=${CMAKE_CXX_COMPILER}
            -DCC=${CMAKE_C_COMPILER} -DROOT=${PROJECT_SOURCE_DIR}
            -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tcl_flow_check.cmake)
else()
  add_test(NAME hls.tcl_flow_dry_run
    COMMAND ${CMAKE_COMMAND} -E echo "tclsh not found: scripts/setup.sh must install tcl")
  set_tests_properties(hls.tcl_flow_dry_run PROPERTIES WILL_FAIL TRUE)
endif()
# The cycle model behind docs/hls.md's cycle budget runs the loops the source
# has: iteration counts against each loop's `total` and LOOP_TRIPCOUNT, the
# modelled cycles against the documented formula.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME hls.cycle_model
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/hls/scripts/cycle_model.py --check
          ${PROJECT_SOURCE_DIR}/hls/zt_core.cpp)
set_tests_properties(hls.cycle_model PROPERTIES LABELS hls TIMEOUT 120)

# Without the tools, make -C hls ip|bitstream fail and say what is missing.
add_test(NAME hls.make_without_tools
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_without_tools.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(hls.make_without_tools PROPERTIES SKIP_RETURN_CODE 77)
set_tests_properties(hls.tcl_flow_dry_run hls.make_without_tools
  PROPERTIES LABELS hls TIMEOUT 60)

# Everything the "hls" tests run, for `make hls-csim`.
add_custom_target(zt_hls_all)
add_dependencies(zt_hls_all zt_hls_csim zt_hls_regmap_check zt_hls_standin_test
                 zt_hls_core_cxx14 zt_hls_decls_standins)
if(TARGET zt_hls_csim_xilinx)
  add_dependencies(zt_hls_all zt_hls_csim_xilinx zt_hls_decls_xilinx)
endif()
