# SPDX-License-Identifier: MIT
# Runs PROG and requires that it died (non-zero exit or signal) after printing the
# assertion message of S3GAZE_ASSERT_MODE_ABORT.
# EMU: the cross-compiling emulator, its arguments separated by '|' (empty natively).
string(REPLACE "|" ";" emu "${EMU}")
execute_process(COMMAND ${emu} ${PROG} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected the failing assert to abort, but the program exited 0")
endif()
if(NOT err MATCHES "assertion failed: argc == 2 \\(expected failure\\) at .*assert_abort.cpp:[0-9]+")
  message(FATAL_ERROR "abort message missing or wrong (rc=${rc}): ${err}")
endif()
message(STATUS "aborted as expected (${rc}): ${err}")
