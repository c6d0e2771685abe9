# hls.tcl_flow_dry_run: lists the pixel.h functions the compiled core calls
# (pixel_calls.sh), then dry-runs the Xilinx Tcl flows (tcl_flow_check.tcl).
execute_process(COMMAND ${SRC}/pixel_calls.sh ${CXX} ${CC} ${ROOT} ${WORK}/pixel_calls
                OUTPUT_FILE ${WORK}/pixel_calls.txt RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pixel_calls.sh failed (${rc})")
endif()
execute_process(COMMAND ${TCLSH} ${SRC}/tcl_flow_check.tcl ${ROOT} ${WORK}/tcl_flow
                        ${WORK}/pixel_calls.txt RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tcl_flow_check.tcl failed (${rc})")
endif()
