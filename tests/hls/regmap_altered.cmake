# Writes a copy of the HLS source with the HEIGHT register moved from 0x18 to
# 0x1c and runs the register-map check on it: the check must fail, and must say
# which argument disagrees. Run by ctest as hls.regmap_catches_altered_copy.
file(READ ${HLS} src)
string(REGEX REPLACE "(port = height bundle = control offset = )0x18" "\\10x1c" altered "${src}")
if(altered STREQUAL src)
  message(FATAL_ERROR "could not alter ${HLS}: the height pragma was not found")
endif()
file(WRITE ${OUT} "${altered}")
execute_process(COMMAND ${CHECK} --hls ${OUT} --regs ${REGS} --tcl ${TCL}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "the check passed on an altered copy (height at 0x1c):\n${out}${err}")
endif()
if(NOT "${out}${err}" MATCHES "height")
  message(FATAL_ERROR "the check failed but did not name the height argument:\n${out}${err}")
endif()
message(STATUS "the check rejects the altered copy, as it must:\n${out}${err}")
